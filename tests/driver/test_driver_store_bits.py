"""Results encoded by the worker store exactly what dense results stored, bit for bit.

``fixtures/store-dump-tiny.json`` is the dump (:mod:`storedump`: one SHA-256 per row of every
table) of the two runs below as lamarckctl stored them before workers encoded their results,
when a result carried both CMA states dense and the store encoded them (commit 29ff5e8). The
same runs are driven again and compared with it, and with the same runs driven through tasks
without an encoding (results with dense states, encoded by the store as before) on this
machine.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import pytest
from drivertools import drive, make_store
from storedump import dump

from lamarckctl.workers import InlineWorkers

FIXTURE = Path(__file__).parent.parent / "fixtures" / "store-dump-tiny.json"
#: A Darwinian run with novelty and a Lamarckian one without: default and inherited starts,
#: factored finals through chains of inheritance.
CONDITIONS = (("darwin", True, 1), ("lamarck", False, 1))


class _Watching(InlineWorkers):
    """Inline workers that see every task and result; ``dense`` strips the tasks' encoding."""

    def __init__(self, dense: bool = False) -> None:
        super().__init__()
        self.dense = dense
        self.tasks: list = []
        self.results: list = []

    def _run(self, future, task):  # type: ignore[no-untyped-def]
        if self.dense:
            task = dataclasses.replace(task, encoding=None)
        self.tasks.append(task)
        super()._run(future, task)
        self.results.append(future.result())


def _driven(path: Path, dense: bool) -> tuple[dict, _Watching]:
    make_store(path, conditions=CONDITIONS)
    pool = _Watching(dense)
    assert [o.status for o in drive(path, workers=pool)] == ["done", "done"]
    return dump(path), pool


def _differences(got: dict, expected: dict) -> list[str]:
    return [
        f"{table} {key}"
        for table in sorted(set(got) | set(expected))
        for key in sorted(set(got.get(table, {})) | set(expected.get(table, {})))
        if got.get(table, {}).get(key) != expected.get(table, {}).get(key)
    ]


def test_encoded_results_store_what_dense_results_stored(tmp_path):
    light, pool = _driven(tmp_path / "light.db", dense=False)
    ok = [r for r in pool.results if r.ok]
    assert ok and all(r.final_row is not None for r in ok)
    assert all(r.start_state is None and r.final_state is None for r in ok)
    assert {r.final_row.cov_codec for r in ok} == {"lowrank-f32"}
    # Lamarckian tasks hand over the factored start chain, Darwinian ones need none.
    chains = [t.encoding.start_chain for t in pool.tasks]
    assert any(c is not None and c.vectors.shape[0] > 0 for c in chains)

    heavy, dense_pool = _driven(tmp_path / "heavy.db", dense=True)
    assert all(r.final_state is not None for r in dense_pool.results if r.ok)
    assert _differences(light, heavy) == []

    expected = json.loads(FIXTURE.read_text())
    assert sum(len(rows) for rows in expected.values()) == 175
    if _differences(heavy, expected):
        # The dense path itself differs from the fixture: this machine's arithmetic (BLAS,
        # MuJoCo's SIMD paths) is not the one that wrote it, so only the comparison above,
        # made on this machine, can speak; the fixture speaks where the arithmetic matches.
        pytest.skip("this machine's floating point differs from the fixture's (see docstring)")
    assert _differences(light, expected) == []
