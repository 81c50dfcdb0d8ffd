"""Inheritance of the learned search distribution (SPEC §6): Darwinian or Lamarckian.

Darwinian offspring start every lifetime from the default distribution (mean 0, sigma0, C = I).
Lamarckian offspring start from their donor's *final* distribution, mapped parameter by
parameter onto their own controller:

- *Correspondence.* The shared parameters (the 9 body-state input rows of the first layer and
  every hidden-to-hidden weight and hidden bias) always correspond. A child hinge corresponds to
  the donor hinge with the same path signature (``Body.hinge_signatures``); it brings its input
  row(s), its output column and its output bias. The index sets come from
  :class:`~lamarckctl.brain.BrainLayout`.
- ``mu_o[i] = mu_p[i_p]`` for a corresponding parameter, 0 otherwise.
- ``C_o[i, j] = C_p[i_p, j_p]`` when both correspond, ``delta_ij`` otherwise. Up to a
  permutation C_o is block-diagonal with a principal submatrix of C_p (positive definite) and an
  identity block, so it stays symmetric positive definite.
- ``sigma_o = (1 - a) sigma_p + a sigma0`` with ``a = |d_o - d_p| / d_o`` (d = parameter count),
  the real sigma0 (SPEC §12). ``a`` is capped at 1, which the body limits never reach
  (at most 0.32 for 4 to 12 hinges, 0.44 with joint-velocity inputs).
- The evolution paths restart at zero and the generation counter at 0: the paths describe the
  donor's recent steps in the donor's own coordinates, and the h_sigma test assumes paths that
  started at zero when the counter did.
- A missing or non-viable donor, or no donor state, gives the default start.

Pure functions: no store access; the caller reads the donor's state from the store (SPEC §6).
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from lamarckctl.body.tree import Body
from lamarckctl.brain.layout import BrainLayout
from lamarckctl.conditions import INHERITANCES
from lamarckctl.errors import ConfigError
from lamarckctl.learn.state import CmaState, default_state

__all__ = [
    "INHERITANCE_MODES",
    "InheritanceMode",
    "choose_donor",
    "correspondence",
    "inherit",
    "sigma_blend",
]

InheritanceMode = Literal["darwin", "lamarck"]
#: The inheritance modes: the conditions' inheritances, one list for the whole package.
INHERITANCE_MODES: tuple[str, ...] = INHERITANCES


def choose_donor(child: Body, parent_a: Body, parent_b: Body) -> Literal["a", "b"]:
    """The crossover parent whose state a Lamarckian child inherits (SPEC §6).

    The parent with the smaller tree edit distance to the child; a tie goes to parent A.
    """
    from lamarckctl.body.distance import tree_edit_distance

    d_a = tree_edit_distance(child, parent_a)
    d_b = tree_edit_distance(child, parent_b)
    return "a" if d_a <= d_b else "b"


def correspondence(
    child: Body, donor: Body, *, joint_velocity_inputs: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Pairs of corresponding parameter indices between a child's and a donor's controller.

    Args:
        child: the offspring body (at least one hinge).
        donor: the donor body (at least one hinge).
        joint_velocity_inputs: the controller variant both brains use.

    Returns:
        ``(child_idx, donor_idx)``: equal-length int arrays; parameter ``child_idx[k]`` of the
        child corresponds to ``donor_idx[k]`` of the donor. Sorted by ``child_idx``.
    """
    lay_c = BrainLayout(child.n_hinges, joint_velocity_inputs)
    lay_d = BrainLayout(donor.n_hinges, joint_velocity_inputs)
    shared_c = lay_c.shared_param_indices()
    shared_d = lay_d.shared_param_indices()
    # Shared blocks have the same shape for every h, listed in the same order.
    assert shared_c.shape == shared_d.shape
    parts_c = [shared_c]
    parts_d = [shared_d]
    donor_hinge = {sig: j for j, sig in enumerate(donor.hinge_signatures())}
    for j, sig in enumerate(child.hinge_signatures()):
        jd = donor_hinge.get(sig)
        if jd is None:
            continue
        # Both lists are in the layout's canonical order: input row(s), output column, bias.
        idx_c = lay_c.hinge_param_indices(j)
        idx_d = lay_d.hinge_param_indices(jd)
        assert idx_c.shape == idx_d.shape
        parts_c.append(idx_c)
        parts_d.append(idx_d)
    child_idx = np.concatenate(parts_c)
    donor_idx = np.concatenate(parts_d)
    order = np.argsort(child_idx, kind="stable")
    return child_idx[order], donor_idx[order]


def sigma_blend(sigma_donor: float, d_child: int, d_donor: int, sigma0: float) -> float:
    """``(1 - a) sigma_donor + a sigma0`` with ``a = min(1, |d_child - d_donor| / d_child)``."""
    alpha = min(1.0, abs(d_child - d_donor) / d_child)
    return float((1.0 - alpha) * sigma_donor + alpha * sigma0)


def inherit(
    child: Body,
    donor: Body | None,
    donor_state: CmaState | None,
    *,
    mode: str,
    sigma0: float = 0.5,
    joint_velocity_inputs: bool = False,
) -> CmaState:
    """The starting distribution of an offspring's lifetime (SPEC §6).

    Args:
        child: the offspring body; it needs at least one hinge (a controller).
        donor: the donor parent (see :func:`choose_donor`), or None.
        donor_state: the donor's final distribution as stored, or None (e.g. a non-viable
            donor that never learned).
        mode: ``"darwin"`` (always the default start) or ``"lamarck"``.
        sigma0: the default step size (SPEC §5: 0.5).
        joint_velocity_inputs: the controller variant (both brains use the same).

    Returns:
        A fresh :class:`CmaState` of the child's dimension: zero paths, generation 0, no rng
        state.

    Raises:
        ConfigError: an unknown mode or a non-positive sigma0.
        ValueError: a child without hinges, or a donor state whose dimension does not match the
            donor's controller.
    """
    if mode not in INHERITANCE_MODES:
        raise ConfigError(
            f"unknown inheritance mode {mode!r}; use one of {', '.join(INHERITANCE_MODES)}"
        )
    if not sigma0 > 0:
        raise ConfigError(f"sigma0 must be positive, got {sigma0!r}")
    if child.n_hinges < 1:
        raise ValueError("the child has no hinges and so no controller to inherit")
    d_child = BrainLayout(child.n_hinges, joint_velocity_inputs).n_params
    if mode == "darwin" or donor is None or donor_state is None or not donor.viable:
        return default_state(d_child, sigma0)

    d_donor = BrainLayout(donor.n_hinges, joint_velocity_inputs).n_params
    if donor_state.dim != d_donor or donor_state.cov.shape != (d_donor, d_donor):
        raise ValueError(
            f"donor state has dimension {donor_state.dim} (cov {donor_state.cov.shape}) but the "
            f"donor's controller has {d_donor} parameters; check joint_velocity_inputs"
        )
    idx_c, idx_d = correspondence(child, donor, joint_velocity_inputs=joint_velocity_inputs)
    mean = np.zeros(d_child)
    mean[idx_c] = donor_state.mean[idx_d]
    cov = np.eye(d_child)
    cov[np.ix_(idx_c, idx_c)] = donor_state.cov[np.ix_(idx_d, idx_d)]
    return CmaState(
        mean=mean,
        sigma=sigma_blend(donor_state.sigma, d_child, d_donor, sigma0),
        cov=cov,
        p_sigma=np.zeros(d_child),
        p_c=np.zeros(d_child),
        generation=0,
        rng_state=None,
    )
