"""The store benchmark: bytes and seconds per stored covariance; reclaiming free pages.

For each case (controller size P, learning budget and CMA-ES population) it learns a lineage of
``--chain`` lifetimes with the ``fast`` engine on a synthetic fitness (a noisy sphere: no
physics, so a lifetime takes seconds; what C looks like depends on the ranks of the samples, not
on where they come from). The first starts from the default; each next one from the previous
final state as the store hands it over (mean, σ and the decoded C, every parameter
corresponding: the most a Lamarckian child inherits). Each final C is encoded as the store would:

- ``rows``: the vectors of the lifetime's factored change, (popsize + 1) x generations, or
  none when the engine stopped tracking it (more than n / 5);
- ``lowrank_bytes``, ``q10_bytes``, ``f32_zlib_bytes``, ``dense_bytes``: the ``lowrank-f32``,
  ``triu-q10-zlib``, ``triu-delta-f32-zlib`` (the default before ``compact``) and ``dense-f64``
  encodings of that C;
- ``compact``: what the ``compact`` codec stores (the smaller of the first two) and its bytes;
- ``*_error``: the largest element-wise error of each, and ``max_delta`` = max|C − I|;
- ``*_encode_s``, ``*_decode_s``: seconds to encode (the factored form is also rebuilt and
  checked against C, as the store does) and to decode, the best of 3, on one BLAS thread; a
  factored final is rebuilt through its whole lineage (``depth`` factored levels).

Then (unless ``--quick``) what it costs to give pruned space back to the file system, in a store
that 6 ``covariance = none`` runs (12 + 12, 6 generations) fill one after another with finals
the size of the paper's (2.9 MB): incremental auto-vacuum after every generation, against a
``VACUUM`` whenever a run finishes. ``lamarckctl bench store`` prints the numbers.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

__all__ = ["CASES", "CovBench", "ReclaimBench", "bench_cov", "bench_lineage", "bench_reclaim"]

#: (P, budget, popsize): the test preset, the demo, the replication study and the paper, at 4
#: and 12 hinges.
CASES = [
    (1652, 8, 4),
    (2172, 8, 4),
    (1652, 48, 8),
    (2172, 48, 8),
    (2172, 400, 20),
    (1652, 1000, 20),
    (2172, 1000, 20),
]
REPEATS = 3


@dataclass(frozen=True)
class CovBench:
    """One learned covariance, encoded every way (see the module docstring)."""

    n: int
    budget: int
    popsize: int
    lifetime: int
    depth: int
    rows: int | None
    max_delta: float
    lowrank_bytes: int | None
    lowrank_error: float | None
    lowrank_encode_s: float | None
    lowrank_decode_s: float | None
    q10_bytes: int
    q10_error: float
    q10_encode_s: float
    q10_decode_s: float
    f32_zlib_bytes: int
    f32_zlib_error: float
    f32_zlib_encode_s: float
    f32_zlib_decode_s: float
    dense_bytes: int
    compact: str
    compact_bytes: int


def _best(fn, repeats: int = REPEATS):  # type: ignore[no-untyped-def]
    best, value = math.inf, None
    for _ in range(repeats):
        t0 = time.perf_counter()
        value = fn()
        best = min(best, time.perf_counter() - t0)
    return best, value


def _learned(start, budget: int, popsize: int, seed: int):  # type: ignore[no-untyped-def]
    from lamarckctl.learn.fast import FastEngine
    from lamarckctl.learn.loop import n_generations

    rng = np.random.default_rng(seed)
    noise = np.random.default_rng(seed + 1)
    target = np.random.default_rng(0).normal(size=start.dim)  # one goal for the lineage
    engine = FastEngine(start, popsize, rng)
    for _ in range(n_generations(budget, popsize)):
        x = engine.ask()
        engine.tell(x, -np.sum((x - target) ** 2, axis=1) + noise.normal(size=popsize))
    return engine.state()


def bench_lineage(n: int, budget: int, popsize: int, lifetimes: int) -> list[CovBench]:
    """Learn ``lifetimes`` Cs in a line at (n, budget, popsize); measure every encoding."""
    from lamarckctl.learn.state import CmaState, default_state
    from lamarckctl.store.codecs import decode_cov, decode_update
    from lamarckctl.store.covariance import MAX_CHAIN_DEPTH, MAX_CHAIN_ROWS_PER_DIM, _Factored

    out = []
    start, chain = default_state(n), _Factored.identity(n)
    for k in range(lifetimes):
        final = _learned(start, budget, popsize, seed=k)
        res, data = bench_cov(final, chain, budget, popsize, k)
        out.append(res)
        # What the store hands the next lifetime: the final as stored, decoded.
        upd = final.cov_update
        factored = (
            res.compact == "lowrank-f32"
            and upd is not None
            and chain.depth + 1 <= MAX_CHAIN_DEPTH
            and chain.rows + upd.rank <= MAX_CHAIN_ROWS_PER_DIM * n
        )
        if factored:
            chain = chain.then(decode_update(data["lowrank"], n))
        else:
            chain = _Factored.whole(decode_cov(data["q10"], n, "triu-q10-zlib"))
        cov = chain.dense()
        start = CmaState(final.mean, final.sigma, cov, np.zeros(n), np.zeros(n))
    return out


def bench_cov(final, chain, budget: int, popsize: int, lifetime: int):  # type: ignore[no-untyped-def]
    """Measure every encoding of one learned final state (its start rebuilt as ``chain``)."""
    from lamarckctl.store.codecs import (
        decode_cov,
        decode_update,
        encode_cov_measured,
        encode_update,
        update_tolerance,
    )

    state = final
    n = state.dim
    cov = state.cov
    upd = state.cov_update
    identity = chain

    def encode_lowrank() -> tuple[bytes, float]:
        assert upd is not None
        data = encode_update(upd)
        stored = decode_update(data, n)
        err = float(np.abs(identity.then(stored).dense() - cov).max())
        assert err <= update_tolerance(stored, cov)
        return data, err

    lr_enc = lr_dec = lr_err = None
    lr_bytes = None
    data = b""
    if upd is not None:
        lr_enc, (data, lr_err) = _best(encode_lowrank)
        lr_dec, _ = _best(lambda: identity.then(decode_update(data, n)).dense())
        lr_bytes = len(data)
    q_enc, (q_data, q_err) = _best(lambda: encode_cov_measured(cov, "triu-q10-zlib"))
    q_dec, _ = _best(lambda: decode_cov(q_data, n, "triu-q10-zlib"))
    f_enc, (f_data, f_err) = _best(lambda: encode_cov_measured(cov, "triu-delta-f32-zlib"))
    f_dec, _ = _best(lambda: decode_cov(f_data, n, "triu-delta-f32-zlib"))
    compact = "lowrank-f32" if lr_bytes is not None and lr_bytes < len(q_data) else "triu-q10-zlib"
    return CovBench(
        n=n,
        budget=budget,
        popsize=popsize,
        lifetime=lifetime,
        depth=chain.depth + 1,
        rows=None if upd is None else upd.rank,
        max_delta=float(np.abs(cov - np.eye(n)).max()),
        lowrank_bytes=lr_bytes,
        lowrank_error=lr_err,
        lowrank_encode_s=lr_enc,
        lowrank_decode_s=lr_dec,
        q10_bytes=len(q_data),
        q10_error=q_err,
        q10_encode_s=q_enc,
        q10_decode_s=q_dec,
        f32_zlib_bytes=len(f_data),
        f32_zlib_error=f_err,
        f32_zlib_encode_s=f_enc,
        f32_zlib_decode_s=f_dec,
        dense_bytes=8 * n * n,
        compact=compact,
        compact_bytes=lr_bytes if compact == "lowrank-f32" and lr_bytes else len(q_data),
    ), {"lowrank": data, "q10": q_data}


@dataclass(frozen=True)
class ReclaimBench:
    """Giving pruned space back, one way (see the module docstring).

    Attributes:
        strategy: ``incremental`` (after every generation) or ``vacuum`` (once, at the end).
        blob_bytes: the size of each final covariance written.
        written_bytes: everything written (every individual's final).
        seconds: time spent giving space back (all generations, or the one VACUUM).
        peak_file_bytes: the largest the file (and its log) grew.
        file_bytes: the file and its log at the end.
        live_bytes: the pages in use at the end.
    """

    strategy: str
    blob_bytes: int
    written_bytes: int
    seconds: float
    peak_file_bytes: int
    file_bytes: int
    live_bytes: int


def bench_reclaim(
    strategy: str, n: int = 600, mu: int = 12, generations: int = 6, runs: int = 6
) -> ReclaimBench:
    """``runs`` (mu + mu) runs of ``generations`` with ``covariance = none``, dense-f64 blobs."""
    import sqlite3
    import tempfile
    from pathlib import Path

    from lamarckctl.store import Store

    rng = np.random.default_rng(0)
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "reclaim.db"
        Store.open(path, create=True).close()
        if strategy == "vacuum":  # a file as stores were made before: no auto-vacuum
            con = sqlite3.connect(path, isolation_level=None)
            con.execute("PRAGMA auto_vacuum = NONE")
            con.execute("VACUUM")
            con.close()
        spent, peak = 0.0, 0
        for seed in range(1, runs + 1):
            a, b = _reclaim_run(path, strategy, n, mu, generations, seed, rng)
            spent, peak = spent + a, max(peak, b)
        from lamarckctl.store.space import store_space

        end = store_space(path)
        assert end is not None
        return ReclaimBench(
            strategy=strategy,
            blob_bytes=8 * n * n,
            written_bytes=8 * n * n * mu * (generations + 1) * runs,
            seconds=spent,
            peak_file_bytes=peak,
            file_bytes=end.total_bytes,
            live_bytes=end.file_bytes - end.free_bytes,
        )


def _reclaim_run(path, strategy, n, mu, generations, seed, rng):  # type: ignore[no-untyped-def]
    """One run of :func:`bench_reclaim`: (seconds spent giving space back, peak file bytes)."""
    import sqlite3

    from lamarckctl.learn.state import CmaState
    from lamarckctl.store import NewIndividual, PopulationEntry, Store

    eye = np.eye(n)
    spent, peak = 0.0, 0
    with Store.open(path) as st:
        exp = st.list_experiments()[0].id if st.list_experiments() else None
        if exp is None:
            exp = st.create_experiment("reclaim", {"store": {"codec": "dense-f64"}}).id
        run = st.create_run(exp, "darwin", False, seed=seed).id
        members: list[tuple[float, int]] = []
        for g in range(generations + 1):
            born = []
            for k in range(mu):
                d = rng.normal(scale=1e-5, size=(n, n))
                cov = eye + (d + d.T)
                state = CmaState(np.zeros(n), 0.5, cov, np.zeros(n), np.zeros(n))
                fit = float(rng.normal())
                iid = st.add_individual(
                    NewIndividual(
                        run_id=run,
                        generation=g,
                        slot=k,
                        origin="init",
                        genotype='{"type":"core"}',
                        genotype_hash=f"{g}-{k}",
                        n_modules=5,
                        n_hinges=4,
                        n_params=n,
                        descriptors=[0.5] * 8,
                        viable=True,
                        fitness=fit,
                        start_state=CmaState(np.zeros(n), 0.5, eye, np.zeros(n), np.zeros(n)),
                        final_state=state,
                    )
                )
                born.append((fit, iid))
            members = sorted(members + born, reverse=True)[:mu]
            st.commit_generation(
                run, g, [PopulationEntry(i, rank=r) for r, (_, i) in enumerate(members)]
            )
            st.prune_covariances(run, "none")
            space = st.space()
            assert space is not None
            peak = max(peak, space.total_bytes)
            if strategy == "incremental":
                t0 = time.perf_counter()
                st.reclaim_space()
                spent += time.perf_counter() - t0

    if strategy == "vacuum":  # when the run finishes
        con = sqlite3.connect(path, isolation_level=None)
        t0 = time.perf_counter()
        con.execute("VACUUM")
        con.execute("PRAGMA wal_checkpoint(TRUNCATE)").fetchall()
        spent += time.perf_counter() - t0
        con.close()
    return spent, peak
