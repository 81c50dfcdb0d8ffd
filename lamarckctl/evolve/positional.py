"""Positional (index-prefix) correspondence: how the authors' code adapts a controller (SPEC §12.1).

The authors' code maps a parent's weights onto a child's controller layer by layer: entry
(i, j) of a weight matrix maps when ``i < min(in_parent, in_child)`` and
``j < min(out_parent, out_child)``, entry b of a bias when ``b < min(out_parent, out_child)``.
Hidden layers have the same shape in every body, so they map fully; the first layer's rows and
the last layer's columns map by index, whatever hinge they belong to.

Its inputs come in another order than this package's (:mod:`lamarckctl.brain.layout`): hinge
angles q (h), then hinge velocities q̇ (h, with joint-velocity inputs), then the 9 body-state
inputs. A prefix in *that* order is what maps, so a change of h shifts the q̇ and body rows:
the child's body-state rows receive whatever rows of the parent sat at the same code index.
This module translates code row indices into this package's layout, so the network itself
keeps one input order and only the correspondence changes.
"""

from __future__ import annotations

import numpy as np

from lamarckctl.brain.layout import N_BODY_INPUTS, BrainLayout

__all__ = ["code_input_rows", "positional_correspondence"]


def code_input_rows(n_hinges: int, joint_velocity_inputs: bool) -> np.ndarray:
    """This layout's input row of each input in the authors' order (q, q̇, body state).

    Args:
        n_hinges: h.
        joint_velocity_inputs: whether hinge velocities are inputs.

    Returns:
        ``rows[r]`` = the row of ``W0`` in :class:`~lamarckctl.brain.layout.BrainLayout` that
        holds the input the authors' code has at index r; a permutation of ``range(n_in)``.
    """
    h = int(n_hinges)
    angles = N_BODY_INPUTS + np.arange(h)
    parts = [angles]
    if joint_velocity_inputs:
        parts.append(N_BODY_INPUTS + h + np.arange(h))
    parts.append(np.arange(N_BODY_INPUTS))
    return np.concatenate(parts).astype(np.int64)


def _matrix_prefix(
    lay_c: BrainLayout,
    lay_d: BrainLayout,
    layer: int,
    rows_c: np.ndarray,
    rows_d: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Flat indices of the (i, j) prefix of layer ``layer``'s W, child and donor."""
    n_in = min(len(rows_c), len(rows_d))
    _, out_c = lay_c.weight_shape(layer)
    _, out_d = lay_d.weight_shape(layer)
    n_out = min(out_c, out_d)
    cols = np.arange(n_out)
    start_c = lay_c.weight_slices[layer].start
    start_d = lay_d.weight_slices[layer].start
    idx_c = start_c + (rows_c[:n_in, None] * out_c + cols[None, :]).ravel()
    idx_d = start_d + (rows_d[:n_in, None] * out_d + cols[None, :]).ravel()
    return idx_c, idx_d


def positional_correspondence(
    child_hinges: int, donor_hinges: int, joint_velocity_inputs: bool = False
) -> tuple[np.ndarray, np.ndarray]:
    """Pairs of corresponding parameter indices under the authors' positional rule.

    Args:
        child_hinges: the child's h (at least 1).
        donor_hinges: the donor's h (at least 1).
        joint_velocity_inputs: the controller variant both brains use.

    Returns:
        ``(child_idx, donor_idx)`` as :func:`~lamarckctl.evolve.inheritance.correspondence`
        gives them: equal-length int arrays sorted by ``child_idx``.
    """
    lay_c = BrainLayout(child_hinges, joint_velocity_inputs)
    lay_d = BrainLayout(donor_hinges, joint_velocity_inputs)
    parts_c: list[np.ndarray] = []
    parts_d: list[np.ndarray] = []
    for layer in range(lay_c.n_layers):
        if layer == 0:
            rows_c = code_input_rows(child_hinges, joint_velocity_inputs)
            rows_d = code_input_rows(donor_hinges, joint_velocity_inputs)
        else:
            rows_c = np.arange(lay_c.weight_shape(layer)[0])
            rows_d = np.arange(lay_d.weight_shape(layer)[0])
        w_c, w_d = _matrix_prefix(lay_c, lay_d, layer, rows_c, rows_d)
        n_b = min(lay_c.sizes[layer + 1], lay_d.sizes[layer + 1])
        parts_c += [w_c, lay_c.bias_slices[layer].start + np.arange(n_b)]
        parts_d += [w_d, lay_d.bias_slices[layer].start + np.arange(n_b)]
    child_idx = np.concatenate(parts_c).astype(np.int64)
    donor_idx = np.concatenate(parts_d).astype(np.int64)
    order = np.argsort(child_idx, kind="stable")
    return child_idx[order], donor_idx[order]
