"""Inheritance of the learned search distribution (SPEC §6), and the modes beyond the paper.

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

Beyond the paper (docs/inheritance.md, "The modes"), each mode a pure function of the donor's
stored state and the donor–child descriptor distance (SPEC §8, as on the parent link):

- ``lamarck-mean`` (:func:`inherit_mean`): the mapped mean and the sigma blend, C = I.
- ``lamarck-best`` (:func:`inherit_best`): ``lamarck`` with the donor's best parameters (the
  best-scoring controller of its lifetime) mapped in place of its final mean.
- ``lamarck-gated`` (:func:`inherit_gated`): ``lamarck`` when the distance is at most a
  threshold, else the default start.
- ``lamarck-scaled`` (:func:`inherit_scaled`): with ``w = exp(-distance / scale)``, mean
  ``w * mapped mean``, sigma ``w * sigma_o + (1 - w) * sigma0``, C as in ``lamarck``; ``w = 0``
  (nothing transferred) is the default start, C = I included.

Every start C is therefore the identity or ``lamarck``'s mapped C (:func:`inherited_cov`), which
the store rebuilds from the donor's stored final instead of storing it
(:mod:`lamarckctl.store.covariance`).

Pure functions: no store access; the caller reads the donor's state from the store (SPEC §6).
"""

from __future__ import annotations

import math
from typing import Literal

import numpy as np

from lamarckctl.body.tree import Body
from lamarckctl.brain.layout import BrainLayout
from lamarckctl.conditions import INHERITANCES
from lamarckctl.errors import ConfigError
from lamarckctl.learn.state import CmaState, default_state

__all__ = [
    "INHERITANCE_MODES",
    "DISTANCE_MODES",
    "InheritanceMode",
    "choose_donor",
    "correspondence",
    "mapped_vector",
    "inherited_cov",
    "inherit",
    "inherit_lamarck",
    "inherit_mean",
    "inherit_best",
    "inherit_gated",
    "inherit_scaled",
    "scaled_start",
    "sigma_blend",
    "transfer_weight",
]

InheritanceMode = Literal[
    "darwin", "lamarck", "lamarck-mean", "lamarck-best", "lamarck-gated", "lamarck-scaled"
]
#: The inheritance modes: the conditions' inheritances, one list for the whole package.
INHERITANCE_MODES: tuple[str, ...] = INHERITANCES
#: The modes whose start depends on the donor–child descriptor distance.
DISTANCE_MODES: tuple[str, ...] = ("lamarck-gated", "lamarck-scaled")


def choose_donor(child: Body, parent_a: Body, parent_b: Body) -> Literal["a", "b"]:
    """The crossover parent whose state a Lamarckian child inherits (SPEC §6).

    The parent with the smaller tree edit distance to the child; a tie goes to parent A.
    """
    from lamarckctl.body.distance import tree_edit_distance

    d_a = tree_edit_distance(child, parent_a)
    d_b = tree_edit_distance(child, parent_b)
    return "a" if d_a <= d_b else "b"


def correspondence(
    child: Body,
    donor: Body,
    *,
    joint_velocity_inputs: bool = False,
    rule: str = "signature",
) -> tuple[np.ndarray, np.ndarray]:
    """Pairs of corresponding parameter indices between a child's and a donor's controller.

    Args:
        child: the offspring body (at least one hinge).
        donor: the donor body (at least one hinge).
        joint_velocity_inputs: the controller variant both brains use.
        rule: ``signature`` (SPEC §6: hinges matched by path signature) or ``positional``
            (the authors' index prefix, :mod:`lamarckctl.evolve.positional`).

    Returns:
        ``(child_idx, donor_idx)``: equal-length int arrays; parameter ``child_idx[k]`` of the
        child corresponds to ``donor_idx[k]`` of the donor. Sorted by ``child_idx``.

    Raises:
        ConfigError: an unknown rule.
    """
    if rule == "positional":
        from lamarckctl.evolve.positional import positional_correspondence

        return positional_correspondence(child.n_hinges, donor.n_hinges, joint_velocity_inputs)
    if rule != "signature":
        raise ConfigError(
            f"inheritance.correspondence must be 'signature' or 'positional', got {rule!r}"
        )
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


def _check_distance(distance: float | None, mode: str) -> float:
    if distance is None:
        raise ValueError(f"{mode} needs the donor–child descriptor distance")
    d = float(distance)
    if not (d >= 0.0 and math.isfinite(d)):
        raise ValueError(f"the donor–child descriptor distance must be finite and >= 0, got {d}")
    return d


def _check_threshold(threshold: float) -> float:
    t = float(threshold)
    if not (t >= 0.0 and math.isfinite(t)):
        raise ConfigError(f"inheritance.threshold must be a finite number >= 0, got {threshold!r}")
    return t


def _check_scale(scale: float) -> float:
    c = float(scale)
    if not (c > 0.0 and math.isfinite(c)):
        raise ConfigError(f"inheritance.scale must be a finite number > 0, got {scale!r}")
    return c


def transfer_weight(
    mode: str, distance: float | None = None, *, threshold: float, scale: float
) -> float:
    """How much of the donor's learned state an offspring receives, w in [0, 1].

    ``darwin``: 0. ``lamarck``, ``lamarck-mean``, ``lamarck-best``: 1. ``lamarck-gated``: 1 when
    ``distance <= threshold`` (the boundary inherits), else 0. ``lamarck-scaled``:
    ``exp(-distance / scale)`` (0 only where it underflows). A weight of 0 means the default
    start (the caller then starts the lifetime as a Darwinian one).

    Args:
        mode: one of :data:`INHERITANCE_MODES`.
        distance: the donor–child descriptor distance (SPEC §8); needed by the distance modes.
        threshold: the gate of ``lamarck-gated`` (``inheritance.threshold``), >= 0.
        scale: the distance scale of ``lamarck-scaled`` (``inheritance.scale``), > 0.

    Raises:
        ConfigError: an unknown mode, a negative threshold or a non-positive scale.
        ValueError: a distance mode without a finite, non-negative distance.
    """
    _check_mode(mode)
    t, c = _check_threshold(threshold), _check_scale(scale)
    if mode == "darwin":
        return 0.0
    if mode == "lamarck-gated":
        return 1.0 if _check_distance(distance, mode) <= t else 0.0
    if mode == "lamarck-scaled":
        return math.exp(-_check_distance(distance, mode) / c)
    return 1.0


def _check_mode(mode: str) -> None:
    if mode not in INHERITANCE_MODES:
        raise ConfigError(
            f"unknown inheritance mode {mode!r}; use one of {', '.join(INHERITANCE_MODES)}"
        )


def mapped_vector(
    child: Body,
    donor: Body,
    values: np.ndarray,
    *,
    joint_velocity_inputs: bool = False,
    rule: str = "signature",
) -> np.ndarray:
    """A donor parameter vector mapped onto the child: ``v_o[i] = v_p[i_p]``, else 0 (SPEC §6).

    Args:
        child: the offspring body (at least one hinge).
        donor: the donor body (at least one hinge).
        values: a vector over the donor's parameters (its final mean, or its best parameters).
        joint_velocity_inputs: the controller variant both brains use.
        rule: the correspondence rule (:func:`correspondence`).

    Returns:
        A new (d_child,) float64 vector.
    """
    d_child = BrainLayout(child.n_hinges, joint_velocity_inputs).n_params
    idx_c, idx_d = correspondence(
        child, donor, joint_velocity_inputs=joint_velocity_inputs, rule=rule
    )
    out = np.zeros(d_child)
    out[idx_c] = values[idx_d]
    return out


def inherited_cov(
    child: Body,
    donor: Body,
    donor_cov: np.ndarray,
    *,
    joint_velocity_inputs: bool = False,
    rule: str = "signature",
) -> np.ndarray:
    """``C_o[i, j] = C_p[i_p, j_p]`` when both correspond, ``delta_ij`` otherwise (SPEC §6).

    The one start C besides the identity that any mode hands over; symmetric positive definite
    when ``donor_cov`` is (a principal submatrix of it and an identity block, up to a
    permutation). The store rebuilds a start C with this function, bit for bit.
    """
    if child.n_hinges < 1 or donor.n_hinges < 1:
        raise ValueError("a body without hinges has no controller to inherit from or into")
    d_child = BrainLayout(child.n_hinges, joint_velocity_inputs).n_params
    d_donor = BrainLayout(donor.n_hinges, joint_velocity_inputs).n_params
    if np.shape(donor_cov) != (d_donor, d_donor):
        raise ValueError(
            f"the donor covariance has shape {np.shape(donor_cov)} but the donor's controller "
            f"has {d_donor} parameters; check joint_velocity_inputs"
        )
    idx_c, idx_d = correspondence(
        child, donor, joint_velocity_inputs=joint_velocity_inputs, rule=rule
    )
    cov = np.eye(d_child)
    cov[np.ix_(idx_c, idx_c)] = donor_cov[np.ix_(idx_d, idx_d)]
    return cov


def _check_donor(donor: Body, donor_state: CmaState, joint_velocity_inputs: bool) -> int:
    d_donor = BrainLayout(donor.n_hinges, joint_velocity_inputs).n_params
    if donor_state.dim != d_donor or donor_state.cov.shape != (d_donor, d_donor):
        raise ValueError(
            f"donor state has dimension {donor_state.dim} (cov {donor_state.cov.shape}) but the "
            f"donor's controller has {d_donor} parameters; check joint_velocity_inputs"
        )
    return d_donor


def _start(mean: np.ndarray, sigma: float, cov: np.ndarray) -> CmaState:
    """A fresh start: zero paths, generation 0, no rng state."""
    n = mean.shape[0]
    return CmaState(
        mean=mean,
        sigma=sigma,
        cov=cov,
        p_sigma=np.zeros(n),
        p_c=np.zeros(n),
        generation=0,
        rng_state=None,
    )


def inherit_lamarck(
    child: Body,
    donor: Body,
    donor_state: CmaState,
    *,
    sigma0: float = 0.5,
    joint_velocity_inputs: bool = False,
    mean_from: np.ndarray | None = None,
    identity_cov: bool = False,
    rule: str = "signature",
    sigma_target: float | None = None,
) -> CmaState:
    """``lamarck``: the donor's final distribution mapped onto the child (SPEC §6).

    Args:
        child: the offspring body (at least one hinge).
        donor: the donor body, viable.
        donor_state: the donor's final state as stored.
        sigma0: the default step size.
        joint_velocity_inputs: the controller variant (both brains use the same).
        mean_from: a donor vector to map as the mean in place of the final mean
            (``lamarck-best``).
        identity_cov: start from C = I instead of the mapped C (``lamarck-mean``, and every
            mode under ``inheritance.covariance = "identity"``).
        rule: the correspondence rule (:func:`correspondence`).
        sigma_target: what sigma is blended towards; None = ``sigma0`` (SPEC §6), 1.0 in the
            authors' code (SPEC §12.1).

    Raises:
        ValueError: a donor state (or ``mean_from``) whose dimension does not match the donor's
            controller.
    """
    d_child = BrainLayout(child.n_hinges, joint_velocity_inputs).n_params
    d_donor = _check_donor(donor, donor_state, joint_velocity_inputs)
    source = donor_state.mean if mean_from is None else np.asarray(mean_from, dtype=float)
    if source.shape != (d_donor,):
        raise ValueError(
            f"the donor vector to inherit has shape {source.shape}, expected ({d_donor},)"
        )
    jv = joint_velocity_inputs
    mean = mapped_vector(child, donor, source, joint_velocity_inputs=jv, rule=rule)
    cov = (
        np.eye(d_child)
        if identity_cov
        else inherited_cov(child, donor, donor_state.cov, joint_velocity_inputs=jv, rule=rule)
    )
    target = sigma0 if sigma_target is None else sigma_target
    return _start(mean, sigma_blend(donor_state.sigma, d_child, d_donor, target), cov)


def inherit_mean(
    child: Body,
    donor: Body,
    donor_state: CmaState,
    *,
    sigma0: float = 0.5,
    joint_velocity_inputs: bool = False,
) -> CmaState:
    """``lamarck-mean``: the mapped final mean and the sigma blend of SPEC §6, with C = I."""
    return inherit_lamarck(
        child,
        donor,
        donor_state,
        sigma0=sigma0,
        joint_velocity_inputs=joint_velocity_inputs,
        identity_cov=True,
    )


def inherit_best(
    child: Body,
    donor: Body,
    donor_state: CmaState,
    best_params: np.ndarray,
    *,
    sigma0: float = 0.5,
    joint_velocity_inputs: bool = False,
) -> CmaState:
    """``lamarck-best``: ``lamarck`` with the donor's best parameters mapped as the mean.

    ``best_params`` is the controller that reached the donor's locomotion fitness: the best
    episode of its lifetime, its start mean when no sample beat that (SPEC §5). Sigma and C are
    those of ``lamarck`` (from the donor's final state).
    """
    return inherit_lamarck(
        child,
        donor,
        donor_state,
        sigma0=sigma0,
        joint_velocity_inputs=joint_velocity_inputs,
        mean_from=best_params,
    )


def scaled_start(start: CmaState, w: float, sigma0: float) -> CmaState:
    """A ``lamarck`` start weighted by ``w``: mean ``w mu``, sigma ``w sigma + (1 - w) sigma0``.

    C is the start's own. ``w = 1`` returns the start's values unchanged (bit for bit);
    ``w = 0`` the default start (mean 0, sigma0, C = I): nothing is transferred.

    Raises:
        ValueError: ``w`` outside [0, 1].
    """
    if not 0.0 <= w <= 1.0:
        raise ValueError(f"the transfer weight must be in [0, 1], got {w!r}")
    if w == 0.0:
        return default_state(start.dim, sigma0)
    return _start(w * start.mean, float(w * start.sigma + (1.0 - w) * sigma0), start.cov.copy())


def _default_for(child: Body, sigma0: float, joint_velocity_inputs: bool) -> CmaState:
    """The default start of the child's controller: nothing of the donor is transferred."""
    return default_state(BrainLayout(child.n_hinges, joint_velocity_inputs).n_params, sigma0)


def inherit_gated(
    child: Body,
    donor: Body,
    donor_state: CmaState,
    distance: float,
    *,
    threshold: float,
    sigma0: float = 0.5,
    joint_velocity_inputs: bool = False,
) -> CmaState:
    """``lamarck-gated``: ``lamarck`` when ``distance <= threshold``, else the default start."""
    w = transfer_weight("lamarck-gated", distance, threshold=threshold, scale=1.0)
    if w == 0.0:
        return _default_for(child, sigma0, joint_velocity_inputs)
    return inherit_lamarck(
        child, donor, donor_state, sigma0=sigma0, joint_velocity_inputs=joint_velocity_inputs
    )


def inherit_scaled(
    child: Body,
    donor: Body,
    donor_state: CmaState,
    distance: float,
    *,
    scale: float,
    sigma0: float = 0.5,
    joint_velocity_inputs: bool = False,
) -> CmaState:
    """``lamarck-scaled``: :func:`scaled_start` of ``lamarck`` with ``w = exp(-distance/scale)``."""
    w = transfer_weight("lamarck-scaled", distance, threshold=0.0, scale=scale)
    if w == 0.0:
        return _default_for(child, sigma0, joint_velocity_inputs)
    full = inherit_lamarck(
        child, donor, donor_state, sigma0=sigma0, joint_velocity_inputs=joint_velocity_inputs
    )
    return scaled_start(full, w, sigma0)


def inherit(
    child: Body,
    donor: Body | None,
    donor_state: CmaState | None,
    *,
    mode: str,
    sigma0: float = 0.5,
    joint_velocity_inputs: bool = False,
    best_params: np.ndarray | None = None,
    distance: float | None = None,
    threshold: float = 0.0,
    scale: float = 1.0,
    rule: str = "signature",
    identity_cov: bool = False,
    sigma_target: float | None = None,
) -> CmaState:
    """The starting distribution of an offspring's lifetime (SPEC §6, docs/inheritance.md).

    Args:
        child: the offspring body; it needs at least one hinge (a controller).
        donor: the donor parent (see :func:`choose_donor`), or None.
        donor_state: the donor's final distribution as stored, or None (e.g. a non-viable
            donor that never learned).
        mode: one of :data:`INHERITANCE_MODES`.
        sigma0: the default step size (SPEC §5: 0.5).
        joint_velocity_inputs: the controller variant (both brains use the same).
        best_params: the donor's best parameters (``lamarck-best``; None: the default start).
        distance: the donor–child descriptor distance (``lamarck-gated``, ``lamarck-scaled``).
        threshold: the gate of ``lamarck-gated`` (``inheritance.threshold``).
        scale: the distance scale of ``lamarck-scaled`` (``inheritance.scale``).
        rule: the correspondence rule (``inheritance.correspondence``).
        identity_cov: every Lamarckian start with C = I (``inheritance.covariance``).
        sigma_target: what sigma is blended towards (``inheritance.sigma_blend``); None =
            ``sigma0``. A Lamarckian child of a donor without a state then starts with sigma
            ``sigma_target`` (nothing inherited: the blend's weight is 1).

    Returns:
        A fresh :class:`CmaState` of the child's dimension: zero paths, generation 0, no rng
        state.

    Raises:
        ConfigError: an unknown mode, a non-positive sigma0, a negative threshold or a
            non-positive scale.
        ValueError: a child without hinges, a donor state whose dimension does not match the
            donor's controller, or a distance mode without a distance.
    """
    _check_mode(mode)
    if not sigma0 > 0:
        raise ConfigError(f"sigma0 must be positive, got {sigma0!r}")
    if child.n_hinges < 1:
        raise ValueError("the child has no hinges and so no controller to inherit")
    d_child = BrainLayout(child.n_hinges, joint_velocity_inputs).n_params
    if mode == "darwin":
        return default_state(d_child, sigma0)
    if donor is None or donor_state is None or not donor.viable:
        return default_state(d_child, sigma0 if sigma_target is None else sigma_target)

    def full(mean_from: np.ndarray | None = None, identity: bool = identity_cov) -> CmaState:
        assert donor is not None and donor_state is not None
        return inherit_lamarck(
            child,
            donor,
            donor_state,
            sigma0=sigma0,
            joint_velocity_inputs=joint_velocity_inputs,
            mean_from=mean_from,
            identity_cov=identity,
            rule=rule,
            sigma_target=sigma_target,
        )

    if mode == "lamarck":
        return full()
    if mode == "lamarck-mean":
        return full(identity=True)
    if mode == "lamarck-best":
        return default_state(d_child, sigma0) if best_params is None else full(best_params)
    w = transfer_weight(mode, distance, threshold=threshold, scale=scale)
    if w == 0.0:
        return default_state(d_child, sigma0)
    return full() if mode == "lamarck-gated" else scaled_start(full(), w, sigma0)
