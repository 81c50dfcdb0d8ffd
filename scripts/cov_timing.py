"""Encode + decode seconds of a paper-scale final covariance (docs/store.md).

Learns a lineage of 3 covariances at P = 2172 with the paper's budget (1000 episodes in 50
CMA-ES generations of 20; synthetic fitness, as `lamarckctl bench store`), each lifetime
starting from the previous final as the store hands it on, then times `triu-q10-zlib` encode
(with its error measurement, as the store writes it) and decode, best of 5, on one BLAS thread.
Learning takes minutes; the timing a few seconds, so it can run while the machine is quiet.

    OPENBLAS_NUM_THREADS=1 .venv/bin/python scripts/cov_timing.py
"""

from __future__ import annotations

import json
import time

import numpy as np

from lamarckctl.bench.store import _learned
from lamarckctl.learn.state import CmaState, default_state
from lamarckctl.store.codecs import decode_cov, encode_cov_measured

N, BUDGET, POPSIZE, LIFETIMES, REPEATS = 2172, 1000, 20, 3, 5
CODEC = "triu-q10-zlib"


def main() -> None:
    start, covs = default_state(N), []
    for k in range(LIFETIMES):
        final = _learned(start, BUDGET, POPSIZE, seed=k)
        data, _ = encode_cov_measured(final.cov, CODEC)
        covs.append(final.cov)
        start = CmaState(
            final.mean, final.sigma, decode_cov(data, N, CODEC), np.zeros(N), np.zeros(N)
        )
    out = []
    for cov in covs:
        enc = dec = float("inf")
        for _ in range(REPEATS):
            t0 = time.perf_counter()
            data, err = encode_cov_measured(cov, CODEC)
            t1 = time.perf_counter()
            decode_cov(data, N, CODEC)
            t2 = time.perf_counter()
            enc, dec = min(enc, t1 - t0), min(dec, t2 - t1)
        out.append(
            {
                "n": N,
                "max_abs_c_minus_i": float(np.abs(cov - np.eye(N)).max()),
                "bytes": len(data),
                "error": err,
                "encode_s": round(enc, 4),
                "decode_s": round(dec, 4),
                "encode_plus_decode_s": round(enc + dec, 4),
            }
        )
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
