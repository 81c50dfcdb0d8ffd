"""The result path's arithmetic: fixed-order products, and no dependence on BLAS threads.

The controller's forward pass adds its products in a fixed order (input 0 first), so it gives
the same bits as a plain loop and as any BLAS kernel could not promise. A lifetime holds BLAS to
one thread whatever the environment says: a two-thread eigendecomposition rounds differently
(measured: docs/reproducing.md), so without the hold the two runs below would differ.
"""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys

import numpy as np
import pytest

from lamarckctl.brain.layout import BrainLayout
from lamarckctl.brain.network import OUTPUT_SCALE, Brain


def _reference(layout: BrainLayout, params: np.ndarray, inputs: np.ndarray) -> np.ndarray:
    """The forward pass as a plain loop: each output's sum from input 0 upwards, then tanh."""
    out = []
    for p, x in zip(params, inputs, strict=True):
        vec = [float(v) for v in x]
        for layer, ((w, b),) in enumerate(zip(layout.unpack(p[None, :]), strict=True)):
            w, b = w[0], b[0]
            nxt = []
            for j in range(w.shape[1]):
                s = vec[0] * float(w[0, j])
                for i in range(1, w.shape[0]):
                    s = s + vec[i] * float(w[i, j])
                nxt.append(s + float(b[j]))
            # numpy's own tanh, element by element: the test is about the order of the sums.
            act = np.tanh(np.array(nxt))
            if layer == layout.n_layers - 1:
                act = act * OUTPUT_SCALE
            vec = [float(v) for v in act]
        out.append(vec)
    return np.array(out)


@pytest.mark.parametrize(
    ("hinges", "velocities", "k"), [(4, False, 3), (7, True, 1), (12, False, 5)]
)
def test_the_forward_pass_equals_a_fixed_order_loop_to_the_bit(hinges, velocities, k) -> None:
    layout = BrainLayout(hinges, velocities)
    rng = np.random.default_rng(hinges)
    params = rng.uniform(-1, 1, (k, layout.n_params))
    inputs = rng.normal(size=(k, layout.n_inputs)) * 3
    got = Brain(layout, params)(inputs)
    want = _reference(layout, params, inputs)
    assert got.tobytes() == want.tobytes()


def _learn(threads: str) -> dict:
    env = dict(os.environ, OPENBLAS_NUM_THREADS=threads, OMP_NUM_THREADS=threads)
    out = subprocess.run(
        [sys.executable, "-m", "lamarckctl", "learn", "gecko", "--budget", "16", "--popsize",
         "8", "--eig", "every", "--settle-steps", "20", "--active-steps", "100", "--json"],
        env=env, capture_output=True, text=True, check=True, timeout=240,
    )  # fmt: skip
    return json.loads(out.stdout)


def test_a_lifetime_gives_the_same_bits_with_one_or_two_blas_threads() -> None:
    one, two = _learn("1"), _learn("2")
    keys = ("fitness", "initial_fitness", "final_sigma", "curve_best", "curve_mean")
    assert [one[k] for k in keys] == [two[k] for k in keys]
    assert math.isfinite(one["fitness"]) and one["generations"] == 2
    assert one["arithmetic"]["fingerprint"] == two["arithmetic"]["fingerprint"]


def test_the_verdict_says_when_the_switch_is_off_but_the_cpu_computes_portably():
    from lamarckctl.cli.machine import _verdict

    assert _verdict(True, "") == "portable"
    assert _verdict(False, "LAMARCKCTL_ARITHMETIC=native") == (
        "machine-dependent (LAMARCKCTL_ARITHMETIC=native)"
    )
    # A CPU without AVX-512 runs the portable kernels as its own: the same bits, said so.
    assert _verdict(True, "LAMARCKCTL_ARITHMETIC=native") == (
        "portable (LAMARCKCTL_ARITHMETIC=native, but this CPU's own kernels are the portable ones)"
    )
