"""A store's content as one SHA-256 per row, read with plain SQL: to compare stores bit for bit.

Every column that a run computes is hashed, raw as SQLite keeps it (blobs byte for byte, reals
as their bits, JSON as its stored text); ids are replaced by what they stand for (a run by its
condition and seed, an individual by its run, birth generation and slot), and what legitimately
differs between two equal runs (times, hosts, process ids, wall times) is left out.

Imported by the tests; run as a script it prints the dump of a store as JSON
(``python tests/driver/storedump.py STORE.db``), the way the committed fixture was made.
"""

from __future__ import annotations

import hashlib
import json
import sqlite3
import struct
import sys
from pathlib import Path
from typing import Any

__all__ = ["dump"]

# Per table: the columns hashed (in this order). Ids are mapped, never hashed.
_INDIVIDUAL = (
    "origin, genotype, genotype_hash, n_modules, n_hinges, n_params, branching, limbs, "
    "length_of_limbs, coverage, joints, proportion, symmetry, size, viable, status, reason, "
    "initial_fitness, fitness, contacts, height_penalty"
)
_CMA = (
    "dim, sigma, generation, dtype, mean, p_sigma, p_c, cov_codec, cov, cov_bytes, cov_error, "
    "rng_state"
)


def _bits(value: Any) -> bytes:
    """A value's exact bits, tagged with its SQLite type."""
    if value is None:
        return b"N"
    if isinstance(value, bytes):
        return b"B" + len(value).to_bytes(8, "little") + value
    if isinstance(value, float):
        return b"R" + struct.pack("<d", value)
    if isinstance(value, int):
        return b"I" + str(value).encode()
    text = str(value).encode()
    return b"T" + len(text).to_bytes(8, "little") + text


def _digest(*values: Any) -> str:
    h = hashlib.sha256()
    for v in values:
        h.update(_bits(v))
    return h.hexdigest()


def dump(path: Path) -> dict[str, dict[str, str]]:
    """``{table: {row key: sha256 of the row's columns}}`` of the store at ``path``."""
    con = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        q = con.execute
        runs = {
            rid: f"{inh}/{'novelty' if nov else 'no-novelty'}/seed {seed}"
            for rid, inh, nov, seed in q("SELECT id, inheritance, novelty, seed FROM run")
        }
        inds = {
            iid: f"{runs[rid]}/g{gen}/s{slot}"
            for iid, rid, gen, slot in q(
                "SELECT id, run_id, birth_generation, slot FROM individual"
            )
        }
        out: dict[str, dict[str, str]] = {
            "experiment": {
                name: _digest(config) for name, config in q("SELECT name, config FROM experiment")
            },
            "run": {
                runs[rid]: _digest(status, gen)
                for rid, status, gen in q("SELECT id, status, current_generation FROM run")
            },
        }
        out["individual"] = {
            inds[row[0]]: _digest(*row[1:])
            for row in q(f"SELECT id, {_INDIVIDUAL} FROM individual")
        }
        out["parent_link"] = {
            f"{inds[child]}/{role}": _digest(inds[parent], donor, ted, dd)
            for child, role, parent, donor, ted, dd in q(
                "SELECT child_id, role, parent_id, donor, tree_edit_distance, "
                "descriptor_distance FROM parent_link"
            )
        }
        out["population"] = {
            f"{runs[rid]}/g{gen}/rank {rank}": _digest(inds[iid], nov, comb)
            for rid, gen, iid, rank, nov, comb in q(
                "SELECT run_id, generation, individual_id, rank, novelty, combined_fitness "
                "FROM population"
            )
        }
        out["archive"] = {
            f"{inds[iid]}": _digest(runs[rid], gen)
            for rid, iid, gen in q("SELECT run_id, individual_id, generation FROM archive")
        }
        out["cma_state"] = {
            f"{inds[row[0]]}/{row[1]}": _digest(*row[2:])
            for row in q(f"SELECT individual_id, phase, {_CMA} FROM cma_state")
        }
        curves: dict[str, list[Any]] = {}
        for iid, gen, best, mean in q(
            "SELECT individual_id, generation, best, mean FROM learning_curve "
            "ORDER BY individual_id, generation"
        ):
            curves.setdefault(inds[iid], []).extend((gen, best, mean))
        out["learning_curve"] = {k: _digest(*v) for k, v in curves.items()}
        out["best_params"] = {
            inds[iid]: _digest(n, dtype, params)
            for iid, n, dtype, params in q(
                "SELECT individual_id, n_params, dtype, params FROM best_params"
            )
        }
    finally:
        con.close()
    return {table: dict(sorted(rows.items())) for table, rows in out.items()}


if __name__ == "__main__":
    json.dump(dump(Path(sys.argv[1])), sys.stdout, indent=1, sort_keys=True)
    sys.stdout.write("\n")
