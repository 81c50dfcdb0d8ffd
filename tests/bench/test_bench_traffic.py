"""The traffic benchmark: what a task and a result carry at P = 2172 (no timing assertions)."""

from __future__ import annotations

import pytest

from lamarckctl.bench.traffic import TrafficPlan, measure_traffic


@pytest.mark.slow
def test_an_encoded_result_carries_the_final_state_alone() -> None:
    rows = {(r.condition, r.way): r for r in measure_traffic(TrafficPlan(40, 10, 10, repeats=1))}
    assert set(rows) == {(c, w) for c in ("darwin", "lamarck") for w in ("dense", "encoded")}
    n = 2172
    for condition in ("darwin", "lamarck"):
        dense, encoded = rows[(condition, "dense")], rows[(condition, "encoded")]
        assert dense.n_params == encoded.n_params == n
        assert dense.result_bytes > 2 * 8 * n * n  # both covariances, float64
        # Two CMA generations of 20 candidates: 42 float32 vectors and three vectors of the
        # final state (the best parameters and curve aside), far below one dense C.
        assert encoded.result_bytes < 60 * 4 * n + 5 * 8 * n
        assert encoded.final_codec == "lowrank-f32" and encoded.worker_encode_s is not None
    assert rows[("darwin", "encoded")].start_codec == "identity"
    assert rows[("lamarck", "encoded")].start_codec == "inherited"
    # The inherited start C still travels dense in the task, as before.
    assert rows[("lamarck", "dense")].task_bytes > 8 * n * n
    assert rows[("darwin", "dense")].task_bytes < 10_000
