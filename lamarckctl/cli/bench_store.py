"""``lamarckctl bench store``: bytes and seconds per stored covariance, for learned matrices.

For each case (controller size P, learning budget and CMA-ES population) it learns one C with
the ``fast`` engine from the default start on a synthetic fitness (a noisy sphere: no physics,
so a lifetime takes seconds; what C looks like depends on the ranks of the samples, not on
where they come from), then encodes it as the store would:

- ``rows``: the vectors of the lifetime's factored change, (popsize + 1) x generations, or
  none when the engine stopped tracking it (more than n / 5);
- ``lowrank_bytes``, ``q10_bytes``, ``f32_zlib_bytes``, ``dense_bytes``: the ``lowrank-f32``,
  ``triu-q10-zlib``, ``triu-delta-f32-zlib`` (the default before ``compact``) and ``dense-f64``
  encodings of that C;
- ``compact``: what the ``compact`` codec stores (the smaller of the first two) and its bytes;
- ``*_error``: the largest element-wise error of each, and ``max_delta`` = max|C − I|;
- ``*_encode_s``, ``*_decode_s``: seconds to encode (the factored form is also rebuilt and
  checked against C, as the store does) and to decode, the best of 3, on one BLAS thread.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass

import numpy as np
import typer

__all__ = ["store_bench", "CovBench", "bench_cov"]

#: (P, budget, popsize): the test preset, the demo and the paper, at 4 and 12 hinges.
CASES = [
    (1652, 8, 4),
    (2172, 8, 4),
    (1652, 40, 8),
    (2172, 40, 8),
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


def _learned(n: int, budget: int, popsize: int, seed: int = 0):  # type: ignore[no-untyped-def]
    from lamarckctl.learn.fast import FastEngine
    from lamarckctl.learn.loop import n_generations
    from lamarckctl.learn.state import default_state

    rng = np.random.default_rng(seed)
    noise = np.random.default_rng(seed + 1)
    target = noise.normal(size=n)
    engine = FastEngine(default_state(n), popsize, rng)
    for _ in range(n_generations(budget, popsize)):
        x = engine.ask()
        engine.tell(x, -np.sum((x - target) ** 2, axis=1) + noise.normal(size=popsize))
    return engine.state()


def bench_cov(n: int, budget: int, popsize: int) -> CovBench:
    """Learn one C at (n, budget, popsize) and measure every encoding of it."""
    from lamarckctl.store.codecs import (
        decode_cov,
        decode_update,
        encode_cov_measured,
        encode_update,
        update_tolerance,
    )
    from lamarckctl.store.covariance import _Factored

    state = _learned(n, budget, popsize)
    cov = state.cov
    upd = state.cov_update
    identity = _Factored.identity(n)

    def encode_lowrank() -> tuple[bytes, float]:
        assert upd is not None
        data = encode_update(upd)
        stored = decode_update(data, n)
        err = float(np.abs(identity.then(stored).dense() - cov).max())
        assert err <= update_tolerance(stored, cov)
        return data, err

    lr_enc = lr_dec = lr_err = None
    lr_bytes = None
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
    )


def store_bench(
    json_out: bool = typer.Option(False, "--json", help="Print the results as JSON."),
    quick: bool = typer.Option(
        False, "--quick", help="Only the short budgets (the test preset's and the demo's)."
    ),
) -> None:
    """Measure bytes, errors and encode/decode seconds of learned covariances, per codec."""
    from threadpoolctl import threadpool_limits

    from lamarckctl.cli.console import err, out, print_json

    cases = [c for c in CASES if not quick or c[1] < 1000]
    results = []
    with threadpool_limits(limits=1):
        for n, budget, popsize in cases:
            err.print(f"learning a C at P = {n}, budget {budget}, popsize {popsize} ...")
            results.append(bench_cov(n, budget, popsize))
    if json_out:
        print_json({"cases": [asdict(r) for r in results]})
        return
    from rich.table import Table

    table = Table(title="bench store (1 BLAS thread; seconds are the best of 3)")
    cols = [
        ("P", "n", "{}"),
        ("budget", "budget", "{}"),
        ("pop", "popsize", "{}"),
        ("rows", "rows", "{}"),
        ("max|C-I|", "max_delta", "{:.2e}"),
        ("lowrank MB", "lowrank_bytes", "{:.3f}"),
        ("err", "lowrank_error", "{:.1e}"),
        ("enc+dec s", "lowrank_s", "{:.3f}"),
        ("q10 MB", "q10_bytes", "{:.3f}"),
        ("err", "q10_error", "{:.1e}"),
        ("enc+dec s", "q10_s", "{:.3f}"),
        ("f32-zlib MB", "f32_zlib_bytes", "{:.3f}"),
        ("enc+dec s", "f32_zlib_s", "{:.3f}"),
        ("compact", "compact", "{}"),
    ]
    for title, _, _ in cols:
        table.add_column(title, justify="right")
    for r in results:
        row = asdict(r)
        for key in ("lowrank_bytes", "q10_bytes", "f32_zlib_bytes"):
            row[key] = None if row[key] is None else row[key] / 1e6
        for key in ("lowrank", "q10", "f32_zlib"):
            enc, dec = row[f"{key}_encode_s"], row[f"{key}_decode_s"]
            row[f"{key}_s"] = None if enc is None else enc + dec
        table.add_row(*["-" if row[k] is None else fmt.format(row[k]) for _, k, fmt in cols])
    out.print(table)
