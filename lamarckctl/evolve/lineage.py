"""First candidates handed down a lineage: the authors' code's first controller (SPEC §12.1).

In the authors' code an individual's first evaluated controller is not its CMA-ES mean but a
vector of its own (``learning.first_candidate = "lineage"``):

- in the initial population, uniform in [-1, 1] per weight (:func:`initial_weights`);
- for a Darwinian child, its donor's own first candidate, *adapted* to the child's controller:
  so the random vectors of generation 0 are handed down each lineage;
- for a Lamarckian child, its donor's best parameters adapted (the mean is the donor's final
  mean, kept apart from the first candidate).

*Adapted* (:func:`adapt`) = the corresponding parameters copied (by the experiment's
correspondence rule, :func:`~lamarckctl.evolve.inheritance.correspondence`), every other one
drawn uniform in [-1, 1]. The draws come from the child's own stream
``(seed, generation, slot, first_candidate)``; the whole vector is drawn before the copy, so
the stream does not depend on which parameters correspond.

A body that never learns (non-viable) has no first candidate: a child of a non-viable donor
starts a new lineage with a fresh draw (the authors' code does not say; this keeps every
vector defined by the store alone).

Pure functions; the driver walks the lineage through the store.
"""

from __future__ import annotations

import numpy as np

from lamarckctl.body.tree import Body
from lamarckctl.brain.layout import BrainLayout
from lamarckctl.evolve.inheritance import correspondence

__all__ = ["initial_weights", "adapt", "first_candidate"]


def initial_weights(dim: int, rng: np.random.Generator) -> np.ndarray:
    """A fresh first candidate: uniform in [-1, 1]^dim."""
    if dim < 1:
        raise ValueError(f"dim must be at least 1, got {dim}")
    return rng.uniform(-1.0, 1.0, size=dim)


def adapt(
    child: Body,
    donor: Body,
    values: np.ndarray,
    rng: np.random.Generator,
    *,
    joint_velocity_inputs: bool = False,
    rule: str = "signature",
) -> np.ndarray:
    """A donor's parameter vector adapted to the child: copied where it corresponds, else U(-1, 1).

    Args:
        child: the child body (at least one hinge).
        donor: the donor body (at least one hinge).
        values: a vector over the donor's parameters (its first candidate or best parameters).
        rng: the child's first-candidate stream.
        joint_velocity_inputs: the controller variant both brains use.
        rule: the correspondence rule (``inheritance.correspondence``).

    Returns:
        A new (d_child,) float64 vector.

    Raises:
        ValueError: ``values`` has another length than the donor's controller.
    """
    d_child = BrainLayout(child.n_hinges, joint_velocity_inputs).n_params
    d_donor = BrainLayout(donor.n_hinges, joint_velocity_inputs).n_params
    source = np.asarray(values, dtype=float)
    if source.shape != (d_donor,):
        raise ValueError(f"the donor vector has shape {source.shape}, expected ({d_donor},)")
    out = initial_weights(d_child, rng)
    idx_c, idx_d = correspondence(
        child, donor, joint_velocity_inputs=joint_velocity_inputs, rule=rule
    )
    out[idx_c] = source[idx_d]
    return out


def first_candidate(
    child: Body,
    rng: np.random.Generator,
    donor: Body | None = None,
    source: np.ndarray | None = None,
    *,
    joint_velocity_inputs: bool = False,
    rule: str = "signature",
) -> np.ndarray:
    """An individual's first candidate: ``source`` adapted, or a fresh draw without one.

    Args:
        child: the individual's body (at least one hinge).
        rng: its first-candidate stream.
        donor: its donor's body, when it has a source to hand on.
        source: the donor's first candidate (Darwinian) or best parameters (Lamarckian); None
            (generation 0, or a donor that never learned) gives :func:`initial_weights`.
        joint_velocity_inputs: the controller variant.
        rule: the correspondence rule.
    """
    dim = BrainLayout(child.n_hinges, joint_velocity_inputs).n_params
    if donor is None or source is None:
        return initial_weights(dim, rng)
    return adapt(child, donor, source, rng, joint_velocity_inputs=joint_velocity_inputs, rule=rule)
