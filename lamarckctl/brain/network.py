"""The controller's forward pass for a batch of parameter vectors (SPEC §3).

Every row of a batch runs its own network: ``k`` parameter vectors and ``k`` input vectors give
``k`` output vectors. Hidden layers use tanh; the output is ``tanh · π/2``, a target angle within
the servo's range.

The products are computed as an element-wise multiply followed by a sum over the input axis. That
fixes the order of the floating-point additions for every output element, whatever the batch size
or memory alignment, so a candidate evaluated alone gives bit for bit the same outputs as in a
batch (a BLAS kernel gives no such promise). At these sizes (k ≈ 20, width ≤ 33) the cost is tens
of microseconds per control update, against tens of milliseconds of physics.
"""

from __future__ import annotations

import math

import numpy as np

from lamarckctl.brain.layout import N_BODY_INPUTS, BrainLayout
from lamarckctl.errors import ConfigError

__all__ = ["Brain", "forward", "layout_for"]

#: The output scale: targets lie within the servo's control range ±π/2.
OUTPUT_SCALE = math.pi / 2


class Brain:
    """The networks of a batch of parameter vectors, unpacked once for many forward passes.

    Args:
        layout: the controller layout.
        params: parameter vectors (k, P) or one vector (P,).
    """

    __slots__ = ("layout", "k", "_layers")

    def __init__(self, layout: BrainLayout, params: np.ndarray) -> None:
        self.layout = layout
        self._layers = layout.unpack(params)
        self.k = int(self._layers[0][0].shape[0])

    def __call__(self, inputs: np.ndarray) -> np.ndarray:
        """Outputs (k, h) in [-π/2, π/2] for inputs (k, n_in), row i through network i."""
        x = np.asarray(inputs, dtype=np.float64)
        if x.shape != (self.k, self.layout.n_inputs):
            raise ConfigError(
                f"inputs have shape {x.shape}, expected ({self.k}, {self.layout.n_inputs})"
            )
        last = len(self._layers) - 1
        for i, (w, b) in enumerate(self._layers):
            # (k, n_in, 1) * (k, n_in, n_out) summed over n_in: a fixed addition order per output.
            x = (x[:, :, None] * w).sum(axis=1) + b
            x = np.tanh(x)
            if i == last:
                x *= OUTPUT_SCALE
        return x


def layout_for(n_params: int, n_inputs: int) -> BrainLayout:
    """The layout with ``n_params`` parameters and ``n_inputs`` inputs.

    Raises:
        ConfigError: no layout of SPEC §3 has that shape.
    """
    extra = n_inputs - N_BODY_INPUTS
    for h, velocities in ((extra, False), (extra // 2, True)):
        if h >= 1 and (not velocities or extra == 2 * h):
            layout = BrainLayout(h, velocities)
            if layout.n_params == n_params:
                return layout
    raise ConfigError(
        f"no controller has {n_params} parameters and {n_inputs} inputs; "
        "expected P = 1392 + 65·h with 9 + h inputs (or 1392 + 97·h with 9 + 2h)"
    )


def forward(
    params: np.ndarray, inputs: np.ndarray, layout: BrainLayout | None = None
) -> np.ndarray:
    """Run a batch of controllers once.

    Args:
        params: parameter vectors (k, P); row i is network i.
        inputs: input vectors (k, n_in); row i goes through network i.
        layout: the layout; inferred from the shapes when omitted.

    Returns:
        Target angles (k, h) in radians, within ±π/2.

    Raises:
        ConfigError: the shapes do not fit a controller of SPEC §3.
    """
    p = np.atleast_2d(np.asarray(params, dtype=np.float64))
    x = np.atleast_2d(np.asarray(inputs, dtype=np.float64))
    if layout is None:
        layout = layout_for(p.shape[-1], x.shape[-1])
    if p.shape[0] != x.shape[0]:
        raise ConfigError(f"{p.shape[0]} parameter vectors but {x.shape[0]} input vectors")
    return Brain(layout, p)(x)
