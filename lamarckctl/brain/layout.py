"""Where every controller parameter lives in the flat parameter vector (SPEC §3).

The network is fully connected, ``[n_in, 32, 16, 32, h]``, with ``n_in = 9 + h`` (or ``9 + 2h``
with joint-velocity inputs). The flat vector holds, layer after layer, the weight matrix and then
the bias:

    W0 (n_in, 32), b0 (32), W1 (32, 16), b1 (16), W2 (16, 32), b2 (32), W3 (32, h), b3 (h)

Each ``W`` has shape ``(n_in, n_out)`` stored row-major, so ``y = x @ W + b`` and input row ``i``
of a layer is one contiguous run of ``n_out`` numbers. Inputs, in order: roll, pitch, yaw of the
core; core linear velocity (3); core angular velocity (3); hinge angles in BFS order; then, in the
variant, hinge velocities in BFS order. With the paper's inputs ``P = 1392 + 65·h``; with
joint velocities ``P = 1392 + 97·h``.

Hinge ``j`` owns its input row(s) of ``W0`` (angle row ``9 + j``, velocity row ``9 + h + j``),
its output column ``W3[:, j]`` and its output bias ``b3[j]``; everything else (the 9 body-state
rows of ``W0`` and all hidden weights and biases) is shared. Lamarckian inheritance (SPEC §6) maps
parameters with exactly this split.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from lamarckctl.errors import ConfigError

if TYPE_CHECKING:
    from lamarckctl.body.tree import Body

__all__ = ["BrainLayout", "HIDDEN", "N_BODY_INPUTS", "n_params"]

#: Hidden layer widths (SPEC §3).
HIDDEN: tuple[int, ...] = (32, 16, 32)
#: Body-state inputs before the hinge inputs: Euler angles (3), linear (3) and angular (3) velocity.
N_BODY_INPUTS = 9


def n_params(n_hinges: int, joint_velocity_inputs: bool = False) -> int:
    """The parameter count of the controller for ``n_hinges`` hinges.

    Args:
        n_hinges: h, the number of hinges (outputs), at least 1.
        joint_velocity_inputs: whether hinge velocities are extra inputs (2h + 9 inputs).

    Returns:
        ``1392 + 65·h`` (paper inputs) or ``1392 + 97·h`` (with joint velocities).
    """
    return BrainLayout(n_hinges, joint_velocity_inputs).n_params


@dataclass(frozen=True)
class BrainLayout:
    """The shape of one body's controller and the place of every parameter.

    Attributes:
        n_hinges: h, the number of hinges (network outputs).
        joint_velocity_inputs: whether hinge velocities follow the hinge angles as inputs.
        sizes: layer widths ``(n_in, 32, 16, 32, h)``.
        weight_slices: per layer, the slice of the flat vector holding ``W`` (row-major).
        bias_slices: per layer, the slice holding ``b``.
        n_params: P, the length of the flat vector.
    """

    n_hinges: int
    joint_velocity_inputs: bool = False
    sizes: tuple[int, ...] = field(init=False)
    weight_slices: tuple[slice, ...] = field(init=False, repr=False)
    bias_slices: tuple[slice, ...] = field(init=False, repr=False)
    n_params: int = field(init=False)

    def __post_init__(self) -> None:
        h = self.n_hinges
        if not isinstance(h, int | np.integer) or isinstance(h, bool) or h < 1:
            raise ConfigError(f"n_hinges must be an integer >= 1, got {h!r}; a brain needs a hinge")
        n_in = N_BODY_INPUTS + (2 * h if self.joint_velocity_inputs else h)
        sizes = (n_in, *HIDDEN, int(h))
        w_slices: list[slice] = []
        b_slices: list[slice] = []
        offset = 0
        for n_a, n_b in zip(sizes[:-1], sizes[1:], strict=True):
            w_slices.append(slice(offset, offset + n_a * n_b))
            offset += n_a * n_b
            b_slices.append(slice(offset, offset + n_b))
            offset += n_b
        object.__setattr__(self, "n_hinges", int(h))
        object.__setattr__(self, "sizes", sizes)
        object.__setattr__(self, "weight_slices", tuple(w_slices))
        object.__setattr__(self, "bias_slices", tuple(b_slices))
        object.__setattr__(self, "n_params", offset)

    @classmethod
    def for_body(cls, body: Body, joint_velocity_inputs: bool = False) -> BrainLayout:
        """The layout for ``body``'s hinges (raises ``ConfigError`` for a body without one)."""
        return cls(body.n_hinges, joint_velocity_inputs)

    # -- shapes -------------------------------------------------------------------------------
    @property
    def n_inputs(self) -> int:
        """Number of network inputs: ``9 + h`` or ``9 + 2h``."""
        return self.sizes[0]

    @property
    def n_outputs(self) -> int:
        """Number of network outputs: h."""
        return self.sizes[-1]

    @property
    def n_layers(self) -> int:
        """Number of weight layers (4)."""
        return len(self.sizes) - 1

    def weight_shape(self, layer: int) -> tuple[int, int]:
        """``(n_in, n_out)`` of layer ``layer``'s weight matrix."""
        return self.sizes[layer], self.sizes[layer + 1]

    # -- index sets for inheritance ------------------------------------------------------------
    def input_rows(self, hinge: int) -> tuple[int, ...]:
        """The rows of ``W0`` that hinge ``hinge`` feeds: its angle (and velocity) input."""
        self._check_hinge(hinge)
        rows = [N_BODY_INPUTS + hinge]
        if self.joint_velocity_inputs:
            rows.append(N_BODY_INPUTS + self.n_hinges + hinge)
        return tuple(rows)

    def hinge_param_indices(self, hinge: int) -> np.ndarray:
        """Flat indices owned by hinge ``hinge`` (0-based, BFS order), sorted ascending.

        Its input row(s) of ``W0``, its output column ``W3[:, hinge]`` and its bias ``b3[hinge]``:
        ``32·(1 or 2) + 32 + 1`` indices.
        """
        n_out0 = self.sizes[1]
        start0 = self.weight_slices[0].start
        parts = [
            np.arange(start0 + r * n_out0, start0 + (r + 1) * n_out0)
            for r in self.input_rows(hinge)
        ]
        n_in3 = self.sizes[-2]
        start3 = self.weight_slices[-1].start
        parts.append(start3 + np.arange(n_in3) * self.n_hinges + hinge)
        parts.append(np.array([self.bias_slices[-1].start + hinge]))
        return np.sort(np.concatenate(parts)).astype(np.int64)

    def shared_param_indices(self) -> np.ndarray:
        """Flat indices that every body shares, sorted ascending.

        The 9 body-state rows of ``W0``, the bias ``b0`` and every hidden-to-hidden weight and
        hidden bias (``W1, b1, W2, b2``).
        """
        n_out0 = self.sizes[1]
        start0 = self.weight_slices[0].start
        parts = [
            np.arange(start0, start0 + N_BODY_INPUTS * n_out0),
            np.arange(self.bias_slices[0].start, self.weight_slices[-1].start),
        ]
        return np.concatenate(parts).astype(np.int64)

    def _check_hinge(self, hinge: int) -> None:
        if not 0 <= hinge < self.n_hinges:
            raise IndexError(f"hinge {hinge} out of range for a brain with {self.n_hinges} hinges")

    # -- unpacking ----------------------------------------------------------------------------
    def unpack(self, params: np.ndarray) -> tuple[tuple[np.ndarray, np.ndarray], ...]:
        """Per layer ``(W, b)`` for a batch: ``W (k, n_in, n_out)``, ``b (k, n_out)``.

        Args:
            params: parameter vectors (k, P) or one vector (P,).

        Returns:
            Per layer the weights and biases, as C-contiguous float64 arrays.

        Raises:
            ConfigError: ``params`` does not have P columns.
        """
        p = np.atleast_2d(np.asarray(params, dtype=np.float64))
        if p.ndim != 2 or p.shape[1] != self.n_params:
            raise ConfigError(
                f"params have shape {np.shape(params)}, expected (k, {self.n_params}) "
                f"for a brain with {self.n_hinges} hinges"
            )
        p = np.ascontiguousarray(p)
        k = p.shape[0]
        layers = []
        for layer, (ws, bs) in enumerate(zip(self.weight_slices, self.bias_slices, strict=True)):
            n_a, n_b = self.weight_shape(layer)
            w = np.ascontiguousarray(p[:, ws].reshape(k, n_a, n_b))
            b = np.ascontiguousarray(p[:, bs])
            layers.append((w, b))
        return tuple(layers)
