"""The tables of docs/transfer.md, from the campaign's committed files, with one command.

    python -m studies.transfer.tables docs/transfer --figures --update docs/transfer.md
    python -m studies.transfer.tables docs/transfer/pilot --pilot --update docs/transfer.md

Reads DIR/donors/*.csv (the rows), DIR/costs/*.json and DIR/design.json (written by
:mod:`studies.transfer.campaign`) and prints Markdown; with ``--update FILE`` it replaces the part
of FILE between ``<!-- tables:begin -->`` and ``<!-- tables:end -->`` (``--pilot``: between
``<!-- pilot:begin -->`` and ``<!-- pilot:end -->``, the pilot's rows and costs, never results).
Every estimate is clustered by donor (:mod:`studies.transfer.stats`); its bootstrap generator is
seeded by the estimate's name, so the numbers regenerate exactly.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import zlib
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from studies.blocks import write_block
from studies.transfer.campaign import read_rows
from studies.transfer.design import Design, stratum
from studies.transfer.stats import Estimate, cluster_mean, cluster_slope

__all__ = [
    "FIRST_LIFETIME", "first_lifetime", "render", "render_pilot", "costs", "projection",
    "write_block", "main",
]  # fmt: skip

Row = dict[str, str]

#: The starts evaluated on every child, against the Darwinian (zero-mean) start.
STARTS = [
    ("initial_random", "U(−1, 1) random"),
    ("initial_mean", "donor's final mean, mapped (text's Lamarckian)"),
    ("initial_best", "donor's best, mapped (code's first candidate)"),
]
LONG_STARTS = [
    ("initial_mean_long", "final mean of the long donor, mapped"),
    ("initial_best_long", "best of the long donor, mapped"),
]
#: The inherited starts against a random one, same child: the authors' code starts a Darwinian
#: child's first candidate from its lineage's U(−1, 1) weights (SPEC §12.1), so this is the
#: head start a Lamarckian child has over a Darwinian one *in the code*.
AGAINST_RANDOM = [
    ("initial_best", "initial_random", "donor's best, mapped − U(−1, 1) (the code's two firsts)"),
    ("initial_mean", "initial_random", "donor's final mean, mapped − U(−1, 1)"),
]
#: What survives learning: (a, b, label), a − b of the same child.
LEARNED = [
    ("learned_lamarck", "learned_darwin", "text's Lamarckian − Darwinian"),
    ("learned_code", "learned_darwin", "code's pair − Darwinian"),
    ("learned_code", "learned_lamarck", "code's pair − text's Lamarckian"),
]
#: The longer donor lifetime: (long, short, label), same child.
BUDGET = [
    ("initial_mean_long", "initial_mean", "initial: mapped final mean"),
    ("initial_best_long", "initial_best", "initial: mapped best"),
    ("learned_lamarck_long", "learned_lamarck", "learned: text's Lamarckian"),
    ("learned_code_long", "learned_code", "learned: code's pair"),
]


def _f(row: Row, key: str) -> float | None:
    v = row.get(key, "")
    return None if v in ("", None) else float(v)


def _rng(name: str) -> np.random.Generator:
    return np.random.default_rng(zlib.crc32(name.encode()))


def _diffs(rows: Sequence[Row], a: str, b: str) -> tuple[list[float], list[str]]:
    vals, donors = [], []
    for r in rows:
        x, y = _f(r, a), _f(r, b)
        if x is not None and y is not None and math.isfinite(x) and math.isfinite(y):
            vals.append(x - y)
            donors.append(r["donor"])
    return vals, donors


def _cell(e: Estimate | None, digits: int = 4, sign: str = "+") -> str:
    if e is None:
        return "—"
    f = f"{sign}.{digits}f"
    if e.g < 2:  # one donor: its children are one observation, no interval
        return f"{e.value:{f}} (one donor)"
    return f"{e.value:{f}} [{e.lo:{f}}, {e.hi:{f}}]"


def _p(e: Estimate | None) -> str:
    if e is None or e.p is None or not math.isfinite(e.p):
        return "—"
    return f"{e.p:.3f}" if e.p >= 0.001 else "< 0.001"


def _mde(e: Estimate | None, digits: int = 4) -> str:
    return "—" if e is None or e.mde is None else f"{e.mde:.{digits}f}"


def _mean(name: str, vals: Sequence[float], donors: Sequence[str]) -> Estimate | None:
    return cluster_mean(vals, donors, _rng(name)) if vals else None


def _slope(name: str, rows: Sequence[Row], a: str, b: str) -> tuple[Estimate, float] | None:
    xs, ys, ds = [], [], []
    for r in rows:
        x, y = _f(r, a), _f(r, b)
        if x is not None and y is not None and math.isfinite(x) and math.isfinite(y):
            xs.append(float(r["distance"]))
            ys.append(x - y)
            ds.append(r["donor"])
    if len(xs) < 3 or len(set(ds)) < 2 or len(set(xs)) < 2:
        return None
    return cluster_slope(xs, ys, ds, _rng(name))


def _bin_labels(edges: Sequence[float]) -> list[str]:
    out, lo = [], 0.0
    for e in edges:
        out.append(f"{lo:.2f}–{e:.2f}" if lo else f"≤ {e:.2f}")
        lo = e
    out.append(f"> {lo:.2f}")
    return out


def _estimate_table(pairs: Sequence[tuple[str, str, str]], rows: Sequence[Row], what: str) -> str:
    lines = [
        f"| {what} | children (donors) | mean difference [95 % CI] | p | detectable (80 %) |",
        "| --- | --- | --- | --- | --- |",
    ]
    for a, b, label in pairs:
        vals, donors = _diffs(rows, a, b)
        e = _mean(f"{a}-{b}", vals, donors)
        n = f"{e.n} ({e.g})" if e else "0"
        lines.append(f"| {label} | {n} | {_cell(e)} | {_p(e)} | {_mde(e)} |")
    return "\n".join(lines)


def _bins_table(
    pairs: Sequence[tuple[str, str, str]], rows: Sequence[Row], edges: Sequence[float]
) -> str:
    labels = _bin_labels(edges)
    lines = [
        "| difference | " + " | ".join(f"D {x}" for x in labels) + " |",
        "| --- |" + " --- |" * len(labels),
    ]
    for a, b, label in pairs:
        cells = []
        for k in range(len(labels)):
            sub = [r for r in rows if stratum(float(r["distance"]), tuple(edges)) == k]
            vals, donors = _diffs(sub, a, b)
            e = _mean(f"{a}-{b}-bin{k}", vals, donors)
            cells.append(f"{_cell(e, 3)} (n {e.n}, {_n(e.g, 'donor')})" if e else "—")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _slopes_table(pairs: Sequence[tuple[str, str, str]], rows: Sequence[Row]) -> str:
    lines = [
        "| difference | slope per unit D [95 % CI] | p | detectable (80 %) | at D = 0 |",
        "| --- | --- | --- | --- | --- |",
    ]
    for a, b, label in pairs:
        got = _slope(f"slope-{a}-{b}", rows, a, b)
        if got is None:
            lines.append(f"| {label} | — | — | — | — |")
            continue
        e, intercept = got
        lines.append(f"| {label} | {_cell(e)} | {_p(e)} | {_mde(e)} | {intercept:+.4f} |")
    return "\n".join(lines)


def _by_distance(
    pairs: Sequence[tuple[str, str, str]],
    rows: Sequence[Row],
    edges: Sequence[float],
    what: str = "difference",
) -> list[str]:
    """A section's three tables: overall, by bin of D, and the slope on D (blank-separated)."""
    return [
        _estimate_table(pairs, rows, what), "",
        _bins_table(pairs, rows, edges), "",
        _slopes_table(pairs, rows), "",
    ]  # fmt: skip


def _beats_table(rows: Sequence[Row]) -> str:
    lines = [
        "| the child's | beats its donor's fitness [95 % CI] | children (donors) |",
        "| --- | --- | --- |",
    ]
    checks: list[tuple[str, str, str]] = [
        (k, "donor_fitness", f"initial fitness, {label} start") for k, label in STARTS
    ]
    checks += [
        ("initial_zero", "donor_fitness", "initial fitness from the zero mean"),
        ("learned_darwin", "donor_fitness", "learned fitness, Darwinian start"),
        ("learned_lamarck", "donor_fitness", "learned fitness, text's Lamarckian start"),
        ("learned_code", "donor_fitness", "learned fitness, code's pair"),
        ("learned_lamarck_long", "donor_fitness_long", "learned, long donor's Lamarckian"),
        ("learned_code_long", "donor_fitness_long", "learned, long donor's code pair"),
    ]
    for a, b, label in checks:
        vals, donors = _diffs(rows, a, b)
        flags = [1.0 if v > 0 else 0.0 for v in vals]
        e = _mean(f"beats-{a}-{b}", flags, donors)
        n = f"{e.n} ({e.g})" if e else "0"
        lines.append(f"| {label} | {_cell(e, 2, sign='')} | {n} |")
    return "\n".join(lines)


def _first_candidate_table(rows: Sequence[Row]) -> str:
    lines = [
        "| code's pair | mean [95 % CI] | p | children (donors) |",
        "| --- | --- | --- | --- |",
    ]
    flags = [1.0 if r["code_best_generation"] == "0" else 0.0 for r in rows]
    donors = [r["donor"] for r in rows]
    parts: list[tuple[str, Estimate | None]] = [
        ("share whose locomotion fitness is the first candidate's", _mean("first", flags, donors)),
    ]
    for a, b, label in (
        ("code_first", "initial_zero", "first candidate over the zero mean (inherited part)"),
        ("learned_code", "code_first", "learned over the first candidate (learning's part)"),
        ("learned_code", "initial_zero", "learned over the zero mean (the sum)"),
        ("learned_darwin", "initial_zero", "for comparison: Darwinian, learned over zero mean"),
    ):
        vals, ds = _diffs(rows, a, b)
        parts.append((label, _mean(f"part-{a}-{b}", vals, ds)))
    for k, (label, e) in enumerate(parts):
        n = f"{e.n} ({e.g})" if e else "0"
        # The share is a proportion: no test against 0.
        cell, p = (_cell(e, 2, sign=""), "—") if k == 0 else (_cell(e), _p(e))
        lines.append(f"| {label} | {cell} | {p} | {n} |")
    return "\n".join(lines)


def _sample_text(rows: Sequence[Row], design: Design) -> str:
    donors = sorted({int(r["donor"]) for r in rows})
    long = sorted({int(r["donor"]) for r in rows if r["long"] == "1"})
    dist = [float(r["distance"]) for r in rows]
    labels = _bin_labels(design.edges)
    per_bin = [sum(stratum(x, design.edges) == k for x in dist) for k in range(len(labels))]
    keys = sorted({r["fingerprint"] for r in rows})
    ops = {op: sum(r["operator"] == op for r in rows) for op in ("mutation", "crossover")}
    return (
        f"{len(rows)} child pairs from {_n(len(donors), 'donor')} ({len(long)} of them also "
        f"learned {design.long_budget} episodes); D from {min(dist):.3f} to {max(dist):.3f} "
        f"(median {statistics.median(dist):.3f}), children per D bin: "
        + ", ".join(f"{lab}: {n}" for lab, n in zip(labels, per_bin, strict=True))
        + f"; {ops['mutation']} by mutation chains, {ops['crossover']} by crossover; "
        f"arithmetic {', '.join(keys)}."
    )


def _verdict(e: Estimate | None, what: str, digits: int = 4) -> str:
    """A sentence part for one estimate, worded within its interval: a direction only where
    the 95 % CI excludes 0, else what the sample could have detected."""
    if e is None or not all(math.isfinite(x) for x in (e.value, e.lo, e.hi)):
        return f"{what}: no data"
    f = f"+.{digits}f"
    ci = f"{e.value:{f}} [{e.lo:{f}}, {e.hi:{f}}]"
    if e.g < 2:
        return f"{what}: {e.value:{f}} (one donor, no interval)"
    if e.lo > 0:
        return f"{what}: {ci}, above 0"
    if e.hi < 0:
        return f"{what}: {ci}, below 0"
    mde = (
        f"; the sample could detect ±{e.mde:.{digits}f}"
        if e.mde is not None and math.isfinite(e.mde)
        else ""
    )
    return f"{what}: {ci}, an interval that spans 0 (no difference shown{mde})"


def _findings(rows: Sequence[Row], design: Design) -> str:
    """The answers in short, each generated from the same estimates as the tables below."""

    def mean(a: str, b: str, sub: Sequence[Row] = rows, prefix: str = "") -> Estimate | None:
        vals, donors = _diffs(sub, a, b)
        return _mean(f"{prefix}{a}-{b}", vals, donors)  # the tables' names: the same intervals

    def near_far(a: str, b: str) -> str:
        first = [r for r in rows if stratum(float(r["distance"]), tuple(design.edges)) == 0]
        last_k = len(design.edges)
        last = [r for r in rows if stratum(float(r["distance"]), tuple(design.edges)) == last_k]
        vn, dn = _diffs(first, a, b)
        vf, df = _diffs(last, a, b)
        en = _mean(f"{a}-{b}-bin0", vn, dn)
        ef = _mean(f"{a}-{b}-bin{last_k}", vf, df)
        labels = _bin_labels(design.edges)
        got = _slope(f"slope-{a}-{b}", rows, a, b)
        slope = _verdict(got[0], "slope per unit D") if got else "slope: no data"
        return f"{_verdict(en, f'D {labels[0]}', 3)}; {_verdict(ef, f'D {labels[-1]}', 3)}; {slope}"

    long_rows = [r for r in rows if r["long"] == "1"]
    n_long = _n(len({r["donor"] for r in long_rows}), "donor")
    flags = [1.0 if r["code_best_generation"] == "0" else 0.0 for r in rows]
    first = _mean("first", flags, [r["donor"] for r in rows])
    beats = []
    for a, b, label in (
        ("learned_darwin", "donor_fitness", "Darwinian"),
        ("learned_lamarck", "donor_fitness", "text's Lamarckian"),
        ("learned_code", "donor_fitness", "code's pair"),
    ):
        vals, donors = _diffs(rows, a, b)
        e = _mean(f"beats-{a}-{b}", [1.0 if v > 0 else 0.0 for v in vals], donors)
        beats.append(f"{label} {_cell(e, 2, sign='')}")
    items = [
        "**Head start over the Darwinian (zero-mean) start**, same child — "
        + _verdict(mean("initial_mean", "initial_zero"), "the text's Lamarckian start")
        + "; "
        + _verdict(mean("initial_best", "initial_zero"), "the code's first candidate")
        + ".",
        "**As a function of D**, the text's Lamarckian start over the zero mean — "
        + near_far("initial_mean", "initial_zero")
        + ".",
        "**Over a random U(−1, 1) start** (the code's Darwinian first candidate) — "
        + _verdict(mean("initial_best", "initial_random"), "the code's first candidate")
        + "; by D: "
        + near_far("initial_best", "initial_random")
        + ". The random start itself, over the zero mean: "
        + near_far("initial_random", "initial_zero")
        + ".",
        "**After learning**, same child — "
        + _verdict(mean("learned_lamarck", "learned_darwin"), "text's Lamarckian − Darwinian")
        + "; "
        + _verdict(mean("learned_code", "learned_darwin"), "code's pair − Darwinian")
        + ".",
        f"**A donor that learned {design.long_budget} episodes** ({n_long}), "
        "long minus short, same child — "
        + _verdict(mean("initial_mean_long", "initial_mean", long_rows), "initial, mapped mean")
        + "; "
        + _verdict(
            mean("learned_lamarck_long", "learned_lamarck", long_rows), "learned, text's start"
        )
        + ".",
        "**A child beats its donor's fitness** after learning, share [95 % CI]: "
        + "; ".join(beats)
        + ".",
        "**The code's pair**: the first candidate is the lifetime's best in a share of "
        + _cell(first, 2, sign="")
        + " of children; "
        + _verdict(
            mean("learned_code", "code_first", prefix="part-"), "learning's part (learned − first)"
        )
        + " (the inherited part is the first candidate's head start, above).",
    ]
    return "\n".join(f"- {x}" for x in items)


#: The first lifetime's differences of the authors' code, one rule at a time, same child:
#: (key, a, b, what a − b measures). The estimates carry the tables' names (``a-b``), so an
#: interval the tables also show is theirs; ``elitist`` (best − final mean) is not in them.
FIRST_LIFETIME = [
    ("elitist", "initial_best", "initial_mean",
     "Lamarckian first candidate: the donor's best instead of its final mean"),
    ("lamarck_first", "initial_best", "initial_zero",
     "Lamarckian first candidate (donor's best) over the text's Darwinian start (mean 0)"),
    ("darwin_first", "initial_random", "initial_zero",
     "Darwinian first candidate: U(−1, 1) weights instead of mean 0"),
    ("code_firsts", "initial_best", "initial_random",
     "the code's two first candidates, Lamarckian − Darwinian"),
]  # fmt: skip


def first_lifetime(d: Path) -> dict[str, Estimate | None]:
    """The estimates of :data:`FIRST_LIFETIME` from the campaign in ``d`` (empty without rows).

    Each is the mean difference over children, clustered by donor, with the same generator
    (named by ``a-b``) as the tables of docs/transfer.md, so an interval here is the one there.
    """
    rows = read_rows(d) if (d / "donors").exists() else []
    if not rows:
        return {}
    out: dict[str, Estimate | None] = {}
    for key, a, b, _what in FIRST_LIFETIME:
        vals, donors = _diffs(rows, a, b)
        out[key] = _mean(f"{a}-{b}", vals, donors)
    return out


def _n(k: int, noun: str, plural: str | None = None) -> str:
    return f"{k} {noun if k == 1 else plural or noun + 's'}"


def _design(d: Path) -> Design:
    return Design.from_json(json.loads((d / "design.json").read_text()))


def render(d: Path) -> str:
    """The results block of docs/transfer.md, or the line saying the campaign is pending."""
    rows = read_rows(d) if (d / "donors").exists() else []
    if not rows:
        return (
            "The study is pending its campaign: no donor's rows are committed yet. Run it "
            "with `COMMIT=1 nice -n 19 studies/transfer/transfer.sh` (40 donors × 4 children; "
            "rerun the same command to resume).\n"
        )
    design = _design(d)
    heads = [(k, "initial_zero", label) for k, label in STARTS]
    heads_long = [(k, "initial_zero", label) for k, label in LONG_STARTS]
    long_rows = [r for r in rows if r["long"] == "1"]
    failed = [r for r in read_rows(d, failed=True) if r.get("failed")]
    parts = [
        "### In short",
        "",
        "Generated from the files with the tables below; every interval is a 95 % cluster "
        "bootstrap over donors, and one that spans 0 is absence of evidence, said with what the "
        "sample could have detected (80 % power).",
        "",
        _findings(rows, design),
        "",
        "### The sample",
        "",
        _sample_text(rows, design)
        + (
            f" {_n(len(failed), 'child', 'children')} could not be simulated (`failed`)."
            if failed
            else ""
        ),
        "",
        "### Head start: a start's initial fitness minus the zero mean's, same child",
        "",
        *_by_distance(heads + heads_long, rows, design.edges, "start"),
        "### Against a random start: the code's Darwinian first candidate, same child",
        "",
        *_by_distance(AGAINST_RANDOM, rows, design.edges),
        "### After learning: learned fitness, same child",
        "",
        *_by_distance(LEARNED, rows, design.edges),
        "### The donor's longer lifetime: long minus short donor, same child",
        "",
        _estimate_table(BUDGET, long_rows, "difference"),
        "",
        "### How often a child beats its donor",
        "",
        _beats_table(rows),
        "",
        "### The code's pair: its first candidate against its learning",
        "",
        _first_candidate_table(rows),
        "",
        "### Cost",
        "",
        costs_text(d),
    ]
    return "\n".join(parts) + "\n"


def costs(d: Path) -> dict[str, Any]:
    """What the campaign in ``d`` cost, from its costs/*.json (CPU seconds are core-seconds)."""
    files = sorted((d / "costs").glob("d*.json"))
    recs = [json.loads(p.read_text()) for p in files]
    short_children = [c for r in recs if not r["long"] for c in r["child_cpu_s"]]
    long_children = [c for r in recs if r["long"] for c in r["child_cpu_s"]]
    total = sum(r["donor_cpu_s"] + r["donor_long_cpu_s"] + sum(r["child_cpu_s"]) for r in recs)
    loads = [x for r in recs for x in (r["load_start"][0], r["load_end"][0])]

    def mean(xs: Sequence[float]) -> float | None:
        return statistics.fmean(xs) if xs else None

    return {
        "donors": len(recs),
        "children": len(short_children) + len(long_children),
        "donor_cpu_s": mean([r["donor_cpu_s"] for r in recs]),
        "donor_long_cpu_s": mean([r["donor_long_cpu_s"] for r in recs if r["long"]]),
        "child_cpu_s": mean(short_children),
        "long_child_cpu_s": mean(long_children),
        "total_cpu_s": total,
        "wall_s": [r["wall_s"] for r in recs],
        "load": (min(loads), max(loads)) if loads else None,
    }


def projection(c: dict[str, Any], design: Design) -> float | None:
    """Core-seconds of ``design`` at the measured per-donor and per-child means, or None."""
    need = ("donor_cpu_s", "child_cpu_s")
    if any(c[k] is None for k in need):
        return None
    n_long = sum(design.is_long(d) for d in range(design.n_donors))
    long_donor = c["donor_long_cpu_s"] or 0.0
    # A long donor's child learns twice more (the long donor's two starts); without a measured
    # one, scale a short donor's child by 5/3 lifetimes.
    long_child = c["long_child_cpu_s"] or c["child_cpu_s"] * 5 / 3
    return float(
        design.n_donors * c["donor_cpu_s"]
        + n_long * long_donor
        + (design.n_donors - n_long) * design.children * c["child_cpu_s"]
        + n_long * design.children * long_child
    )


def _s(x: float | None) -> str:
    return "—" if x is None else f"{x:.0f} s"


def costs_text(d: Path, full: Design | None = None) -> str:
    c = costs(d)
    if not c["donors"]:
        return "No costs recorded."
    lo, hi = c["load"]
    text = (
        f"{_n(c['donors'], 'donor')} and {_n(c['children'], 'child', 'children')} took "
        f"{c['total_cpu_s']:.0f} "
        f"core-seconds ({c['total_cpu_s'] / 3600:.2f} core-hours; CPU time of the worker "
        f"processes): per donor {_s(c['donor_cpu_s'])} at the preset's budget, "
        f"{_s(c['donor_long_cpu_s'])} more for a long donor; per child "
        f"{_s(c['child_cpu_s'])} (three lifetimes and four episodes), "
        f"{_s(c['long_child_cpu_s'])} for a long donor's child (five lifetimes). Wall time per "
        f"donor {min(c['wall_s']):.0f}–{max(c['wall_s']):.0f} s; the machine's 1-minute load "
        f"average was {lo:.1f}–{hi:.1f} meanwhile."
    )
    if full is not None:
        proj = projection(c, full)
        n_long = sum(full.is_long(d) for d in range(full.n_donors))
        if proj is not None:
            text += (
                f" At these means the full design ({full.n_donors} donors × {full.children} "
                f"children, {n_long} long donors) costs {proj:.0f} core-seconds "
                f"= {proj / 3600:.2f} core-hours: {proj / 7200:.2f} h of 2 idle cores."
            )
    return text


def render_pilot(d: Path, full: Design) -> str:
    """The pilot's block: its rows (not results) and its costs, projected to ``full``."""
    rows = read_rows(d)
    lines = [
        "| donor | child | D | initial: zero | mean | best | learned: Darwinian | Lamarckian "
        "| code's pair | donor fitness |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        vals = [
            _f(r, k)
            for k in (
                "distance",
                "initial_zero",
                "initial_mean",
                "initial_best",
                "learned_darwin",
                "learned_lamarck",
                "learned_code",
                "donor_fitness",
            )
        ]
        lines.append(
            f"| {r['donor']} | {r['child']} | "
            + " | ".join("—" if v is None else f"{v:.3f}" for v in vals)
            + " |"
        )
    return (
        "**Pilot (not results)**: "
        + _sample_text(rows, _design(d))
        + "\n\n"
        + "\n".join(lines)
        + "\n\n"
        + costs_text(d, full)
        + "\n"
    )


def figures(d: Path) -> list[Path]:
    """DIR/head_start.png: each start's head start against D, with the bins' means."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = read_rows(d)
    design = _design(d)
    fig, axes = plt.subplots(1, 2, figsize=(10, 4), sharex=True)
    panels: list[tuple[Any, Sequence[tuple[str, str, str]], str]] = [
        (axes[0], [(k, "initial_zero", lab) for k, lab in STARTS], "initial − zero mean's"),
        (axes[1], LEARNED[:2], "learned − Darwinian's"),
    ]
    for ax, pairs, title in panels:
        for k, (a, b, label) in enumerate(pairs):
            pts = [(float(r["distance"]), _f(r, a), _f(r, b)) for r in rows]
            xy = [(x, ya - yb) for x, ya, yb in pts if ya is not None and yb is not None]
            if not xy:
                continue
            ax.scatter(*zip(*xy, strict=True), s=9, alpha=0.6, color=f"C{k}", label=label)
        ax.axhline(0.0, color="0.6", lw=0.8)
        for e in design.edges:
            ax.axvline(e, color="0.85", lw=0.8)
        ax.set_xlabel("donor–child descriptor distance D")
        ax.set_title(title, fontsize=10)
        ax.legend(fontsize=7)
    fig.suptitle("Transfer study: what an inherited start gives a child, by similarity")
    fig.tight_layout()
    path = d / "head_start.png"
    fig.savefig(path, dpi=150)
    plt.close(fig)
    return [path]


def main(argv: list[str] | None = None, out: Callable[[str], Any] = sys.stdout.write) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dir", type=Path, help="the campaign's folder")
    ap.add_argument("--update", type=Path, help="rewrite the marked part of this file")
    ap.add_argument("--pilot", action="store_true", help="the pilot's block (rows and costs)")
    ap.add_argument("--figures", action="store_true", help="write DIR/head_start.png")
    args = ap.parse_args(argv)
    if args.figures and (args.dir / "donors").exists():
        for path in figures(args.dir):
            print(f"wrote {path}", file=sys.stderr)
    text = render_pilot(args.dir, Design()) if args.pilot else render(args.dir)
    if args.update is None:
        out(text)
        return 0
    return write_block(args.update, text, "pilot" if args.pilot else "tables")


if __name__ == "__main__":
    sys.exit(main())
