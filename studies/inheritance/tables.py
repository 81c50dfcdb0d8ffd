"""The result tables and figures of docs/inheritance.md, from the study's committed files.

Reads DIR/runs.csv, DIR/offspring.csv and DIR/inherited.json (written by
studies/inheritance/inheritance.sh, beside DIR/summary.json, the full ``stats summary``) and the
replication campaign's runs.csv (``--baseline``, default docs/replication/runs.csv; compared, never
pooled) and prints the tables as Markdown; with ``--update FILE`` it replaces the part of FILE
between ``<!-- tables:begin -->`` and ``<!-- tables:end -->`` instead; with ``--figures`` it writes
DIR/initial_by_distance.png and DIR/twins.png. Every number in the marked part comes from the files
and can be regenerated:

    .venv/bin/python -m studies.inheritance.tables docs/inheritance --figures \\
        --update docs/inheritance.md

Comparisons of final fitness are paired by seed (the conditions of a seed share their initial
population and every random stream). The *twins* are the generation-1 offspring: their parents
are chosen by tournaments over the initial population, which every condition of a seed learns
from the same default starts, so every condition of a seed with the same objective breeds the
same generation-1 bodies from the same donors (across objectives they can differ), and a twin
pair differs only in what the child's lifetime started from. Twins are matched by seed, slot
and body, so a slot whose bodies differ is never a pair.

Every condition, baselines included, is run in the study itself, on one machine: a run is a
function of its condition, seed and config and of the machine's floating-point arithmetic
(scripts/fingerprint.py), so only runs made with the same arithmetic pair exactly. The
replication campaign's rows of the same conditions and seeds (``--baseline``) are compared with
the study's in a table of their own.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import statistics
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from studies.replication import tables as rt

BEGIN = rt.BEGIN
END = rt.END
ROOT = Path(__file__).resolve().parents[2]
BASELINE = ROOT / "docs" / "replication" / "runs.csv"

#: The study's conditions, in the order of its tables.
STUDY = [
    "darwin,novelty",
    "lamarck,novelty",
    "lamarck-mean,novelty",
    "lamarck-best,novelty",
    "lamarck-gated,novelty",
    "lamarck-scaled,novelty",
    "lamarck,no-novelty",
    "lamarck-mean,no-novelty",
]

#: The final-fitness comparisons: (a, b, the question it answers).
FINAL = [
    ("lamarck-mean,novelty", "lamarck,novelty", "1: C inherited or not (novelty)"),
    ("lamarck-mean,no-novelty", "lamarck,no-novelty", "1: C inherited or not (locomotion only)"),
    ("lamarck-best,novelty", "lamarck,novelty", "2: best parameters vs final mean"),
    ("lamarck-gated,novelty", "lamarck,novelty", "3: gated vs full transfer"),
    ("lamarck-scaled,novelty", "lamarck,novelty", "3: scaled vs full transfer"),
    ("lamarck,novelty", "darwin,novelty", "3: the paper's Lamarckian edge under novelty"),
    ("lamarck-gated,novelty", "darwin,novelty", "3: gated vs Darwinian (novelty)"),
    ("lamarck-scaled,novelty", "darwin,novelty", "3: scaled vs Darwinian (novelty)"),
    ("lamarck,no-novelty", "lamarck,novelty", "3: what novelty takes from `lamarck`"),
    (
        "lamarck-mean,no-novelty",
        "lamarck-mean,novelty",
        "3: what novelty takes from `lamarck-mean`",
    ),
]

#: Not a question but a check: the objective never touches a lifetime itself, so twins of one
#: mode with and without novelty (the same body from the same donor) must be identical.
CHECK = ("lamarck-mean,no-novelty", "lamarck-mean,novelty")

#: The twin comparisons: each mode and `darwin` against `lamarck` (novelty), then a check.
TWINS = [
    ("lamarck-mean,novelty", "lamarck,novelty"),
    ("lamarck-best,novelty", "lamarck,novelty"),
    ("lamarck-gated,novelty", "lamarck,novelty"),
    ("lamarck-scaled,novelty", "lamarck,novelty"),
    ("darwin,novelty", "lamarck,novelty"),
    CHECK,
]

#: Donor–child descriptor distance bins for the initial fitness by similarity.
BINS = [(0.0, 0.0), (0.0, 0.15), (0.15, 0.3), (0.3, 0.45), (0.45, math.inf)]


def _bin_label(lo: float, hi: float) -> str:
    if lo == hi:
        return f"D = {lo:g}"
    if math.isinf(hi):
        return f"D > {lo:g}"
    return f"{lo:g} < D ≤ {hi:g}"


def _in_bin(d: float, lo: float, hi: float) -> bool:
    return d == lo if lo == hi else lo < d <= hi


def _float(x: str | None) -> float | None:
    if x is None or x == "":
        return None
    v = float(x)
    return v if math.isfinite(v) else None


def _paired(a: Sequence[float], b: Sequence[float]) -> dict[str, Any]:
    """Paired t, Wilcoxon, mean difference and d_z with 95 % CIs, as lamarckctl computes them."""
    from lamarckctl.analysis.effects import cohens_dz, paired_mean_difference
    from lamarckctl.analysis.paired import paired_t, wilcoxon

    t = paired_t(a, b)
    w = wilcoxon(a, b)
    md = paired_mean_difference(a, b)
    dz = cohens_dz(a, b)
    return {
        "n": t.n,
        "mean_a": t.mean_a,
        "mean_b": t.mean_b,
        "difference": md.value,
        "difference_low": md.low,
        "difference_high": md.high,
        "effect": dz.value,
        "effect_low": dz.low,
        "effect_high": dz.high,
        "p_t": t.p,
        "p_wilcoxon": w.p,
        "n_zero": w.n_zero,
    }


def load_runs(d: Path) -> list[dict[str, str]]:
    return list(csv.DictReader((d / "runs.csv").open()))


def reproduced(d: Path, baseline: Path | None) -> list[dict[str, Any]] | None:
    """The runs in both the study and the replication campaign: the final fitnesses of each
    (None without the campaign's file)."""
    if baseline is None or not baseline.exists():
        return None
    theirs = {(r["condition"], r["seed"]): r for r in csv.DictReader(baseline.open())}
    out = []
    for r in load_runs(d):
        other = theirs.get((r["condition"], r["seed"]))
        if other is None or r["status"] != "done" or other["status"] != "done":
            continue
        out.append(
            {
                "condition": r["condition"],
                "seed": int(r["seed"]),
                "study": (float(r["final_mean_fitness"]), float(r["final_max_fitness"])),
                "replication": (
                    float(other["final_mean_fitness"]),
                    float(other["final_max_fitness"]),
                ),
            }
        )
    return out


def reproduced_table(rows: list[dict[str, Any]] | None) -> str:
    if rows is None:
        return "The replication campaign's runs.csv was not found; nothing to compare."
    if not rows:
        return "No run of the study is also in the replication campaign's rows."
    same = sum(1 for r in rows if r["study"] == r["replication"])
    out = [
        "| condition | seed | final mean: study, replication | final max: study, replication "
        "| largest difference |",
        "| --- | --- | --- | --- | --- |",
    ]
    for r in rows:
        (m, x), (m0, x0) = r["study"], r["replication"]
        diff = max(abs(m - m0), abs(x - x0))
        out.append(
            f"| {r['condition']} | {r['seed']} | {m!r}, {m0!r} | {x!r}, {x0!r} | {diff:.1e} |"
        )
    out.append("")
    out.append(
        f"{same} of {len(rows)} runs have the same final fitness to the bit in both. Both were "
        "made with the same seeds and config, the campaign's on an earlier commit whose "
        "results-relevant code gives the same bits as this one where it was compared "
        "([reproducing.md](reproducing.md#bit-for-bit-the-same-arithmetic)); a difference points "
        "to a machine whose floating-point arithmetic differs."
    )
    return "\n".join(out)


def _final_by_seed(runs: list[dict[str, str]], condition: str) -> dict[int, float]:
    return {
        int(r["seed"]): float(r["final_mean_fitness"])
        for r in runs
        if r["condition"] == condition and r["status"] == "done"
    }


def final_comparisons(runs: list[dict[str, str]]) -> list[dict[str, Any]]:
    out = []
    for a, b, question in FINAL:
        va, vb = _final_by_seed(runs, a), _final_by_seed(runs, b)
        seeds = sorted(set(va) & set(vb))
        if len(seeds) < 2:
            continue
        res = _paired([va[s] for s in seeds], [vb[s] for s in seeds])
        out.append({"a": a, "b": b, "question": question, **res})
    return out


def _cell(res: dict[str, Any], key: str, digits: int = 3) -> str:
    return f"{rt._f(res.get(key), digits)} {rt._ci(res, key, digits)}"


def final_table(comparisons: list[dict[str, Any]]) -> str:
    out = [
        "| question | a vs b | pairs | mean a, mean b | a − b [95 % CI] | d_z [95 % CI] "
        "| paired t p | Wilcoxon p |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for c in comparisons:
        out.append(
            f"| {c['question']} | {c['a']} vs {c['b']} | {c['n']} "
            f"| {rt._f(c['mean_a'])}, {rt._f(c['mean_b'])} | {_cell(c, 'difference')} "
            f"| {_cell(c, 'effect', 2)} | {rt._p(c['p_t'])} | {rt._p(c['p_wilcoxon'])} |"
        )
    return "\n".join(out)


def runs_table(runs: list[dict[str, str]]) -> str:
    out = [
        "| condition | runs | final mean fitness: mean (sd) | per seed | final max: mean |",
        "| --- | --- | --- | --- | --- |",
    ]
    for c in STUDY:
        mine = sorted(
            (r for r in runs if r["condition"] == c and r["status"] == "done"),
            key=lambda r: int(r["seed"]),
        )
        if not mine:
            continue
        means = [float(r["final_mean_fitness"]) for r in mine]
        maxes = [float(r["final_max_fitness"]) for r in mine]
        sd = statistics.stdev(means) if len(means) > 1 else float("nan")
        per_seed = ", ".join(f"{r['seed']}: {rt._f(float(r['final_mean_fitness']))}" for r in mine)
        out.append(
            f"| {c} | {len(mine)} | {rt._f(statistics.fmean(means))} ({rt._f(sd)}) "
            f"| {per_seed} | {rt._f(statistics.fmean(maxes))} |"
        )
    return "\n".join(out)


def twins(offspring: list[dict[str, str]], a: str, b: str) -> list[tuple[dict, dict]]:
    """Generation-1 offspring of a and b with the same seed, slot and body, both learned (with an
    initial and a learned fitness).

    The body check is a guard: every condition of a seed breeds the same generation-1 bodies.
    """
    key = {
        (r["seed"], r["slot"]): r
        for r in offspring
        if r["condition"] == b and r["generation"] == "1" and r["status"] == "ok"
    }
    pairs = []
    for r in offspring:
        if r["condition"] != a or r["generation"] != "1" or r["status"] != "ok":
            continue
        other = key.get((r["seed"], r["slot"]))
        if other is None or other["genotype_hash"] != r["genotype_hash"]:
            continue
        measured = (r["initial_fitness"], r["fitness"], other["initial_fitness"], other["fitness"])
        if all(_float(v) is not None for v in measured):
            pairs.append((r, other))
    return pairs


def twin_comparisons(offspring: list[dict[str, str]]) -> list[dict[str, Any]]:
    out = []
    for a, b in TWINS:
        pairs = twins(offspring, a, b)
        if not pairs:
            continue
        ini = [(float(x["initial_fitness"]), float(y["initial_fitness"])) for x, y in pairs]
        fit = [(float(x["fitness"]), float(y["fitness"])) for x, y in pairs]
        same_start = sum(1 for x, y in ini if x == y)
        out.append(
            {
                "a": a,
                "b": b,
                "twins": len(pairs),
                "same_initial": same_start,
                "initial": _paired([x for x, _ in ini], [y for _, y in ini]),
                "fitness": _paired([x for x, _ in fit], [y for _, y in fit]),
            }
        )
    return out


def twins_table(comparisons: list[dict[str, Any]]) -> str:
    out = [
        "| a vs b (generation-1 twins) | twins | same initial fitness | initial a − b [95 % CI] "
        "| Wilcoxon p | learned a − b [95 % CI] | d_z [95 % CI] | Wilcoxon p |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for c in comparisons:
        i, f = c["initial"], c["fitness"]
        out.append(
            f"| {c['a']} vs {c['b']} | {c['twins']} | {c['same_initial']} "
            f"| {_cell(i, 'difference', 4)} | {rt._p(i['p_wilcoxon'])} "
            f"| {_cell(f, 'difference', 4)} | {_cell(f, 'effect', 2)} "
            f"| {rt._p(f['p_wilcoxon'])} |"
        )
    out.append("")
    out.append(
        "A twin pair is one generation-1 offspring of each condition with the same seed, slot "
        "and body (and so the same donor); both learned. Initial fitness is the start "
        "controller's fitness before learning, learned fitness the lifetime's result. Where "
        "every difference is zero the tests are n/a."
    )
    return "\n".join(out)


def _learned(offspring: list[dict[str, str]], condition: str) -> list[dict[str, str]]:
    return [
        r
        for r in offspring
        if r["condition"] == condition
        and r["status"] == "ok"
        and _float(r["initial_fitness"]) is not None
        and _float(r["distance"]) is not None
    ]


def _initial_in_bin(rows: list[dict[str, str]], lo: float, hi: float) -> list[float]:
    return [float(r["initial_fitness"]) for r in rows if _in_bin(float(r["distance"]), lo, hi)]


def _mean_ci(values: Sequence[float]) -> tuple[float | None, float | None]:
    from scipy import stats as sps

    if not values:
        return None, None
    m = statistics.fmean(values)
    if len(values) < 2:
        return m, None
    half = float(
        sps.t.ppf(0.975, len(values) - 1) * statistics.stdev(values) / math.sqrt(len(values))
    )
    return m, half


def similarity_table(offspring: list[dict[str, str]]) -> str:
    head = " | ".join(_bin_label(lo, hi) for lo, hi in BINS)
    out = [
        f"| condition | offspring | {head} |",
        "| --- | --- | " + " | ".join("---" for _ in BINS) + " |",
    ]
    for c in STUDY:
        rows = _learned(offspring, c)
        if not rows:
            continue
        cells = []
        for lo, hi in BINS:
            vals = _initial_in_bin(rows, lo, hi)
            m, half = _mean_ci(vals)
            if m is None:
                cells.append("")
            elif half is None:
                cells.append(f"{rt._f(m)} (n {len(vals)})")
            else:
                cells.append(f"{rt._f(m)} ± {rt._f(half)} (n {len(vals)})")
        out.append(f"| {c} | {len(rows)} | " + " | ".join(cells) + " |")
    out.append("")
    out.append(
        "Mean initial fitness ± the 95 % t half-width, by the donor–child descriptor distance D "
        "(`parent_link.descriptor_distance`), over every learned offspring of every generation "
        "and seed (n per cell). `lamarck-gated` inherits at D ≤ `inheritance.threshold` "
        "(0.3 by default), `lamarck-scaled` weights by w = exp(−D / `inheritance.scale`) "
        "(0.43 by default)."
    )
    return "\n".join(out)


def carried_table(inherited: dict[str, Any]) -> str:
    conditions = [c for c in STUDY if c in inherited]
    text = rt.inherited_table(inherited, conditions)
    lines = [
        "",
        "| condition | offspring with a learned donor | start differs from the default |",
        "| --- | --- | --- |",
    ]
    for c in conditions:
        d = inherited[c]
        lines.append(f"| {c} | {d['offspring']} | {d['transferred']} |")
    return text + "\n" + "\n".join(lines)


def power_text(comparisons: list[dict[str, Any]], twin_rows: list[dict[str, Any]]) -> str:
    from lamarckctl.analysis.power import detectable_effect

    n = min((c["n"] for c in comparisons if c["n"]), default=0)
    parts = []
    if n >= 2:
        text = (
            f"With {n} seeds the paired t-test of final fitness has 80 % power (α = 0.05) only for "
            f"d_z ≥ {rt._f(detectable_effect(n, paired=True), 2)}."
        )
        if n <= 5:
            text += (
                f" Wilcoxon's signed-rank test over {n} pairs cannot reach p < 0.05 at all (its "
                f"smallest two-sided p is 2/2^{n} = {2 / 2**n:.4f})."
            )
        parts.append(text)
    tw = [c["twins"] for c in twin_rows if c["twins"] >= 2 and (c["a"], c["b"]) != CHECK]
    if tw:
        lo, hi = min(tw), max(tw)
        d_lo = rt._f(detectable_effect(hi, paired=True), 2)
        d_hi = rt._f(detectable_effect(lo, paired=True), 2)
        pairs = f"{lo}" if lo == hi else f"{lo}–{hi}"
        span = d_lo if lo == hi else f"{d_lo}–{d_hi}"
        parts.append(f"The twin comparisons have {pairs} pairs each: 80 % power for d_z ≥ {span}.")
    return " ".join(parts)


def costs_text(runs: list[dict[str, str]]) -> str:
    new = [r for r in runs if r["status"] == "done"]
    core_s = sum(float(r["core_s"] or 0.0) for r in new)
    per_run = core_s / len(new) if new else 0.0
    return (
        f"The study's {len(new)} runs took {core_s / 3600.0:.2f} core-hours of lifetimes "
        f"({per_run / 60.0:.1f} core-minutes per run)."
    )


def negative_table(offspring: list[dict[str, str]], d: Path) -> str:
    """The share of learned offspring with negative locomotion fitness, per generation."""
    learned = [r for r in offspring if r["status"] == "ok" and r["fitness"]]
    gens = sorted({int(r["generation"]) for r in learned})
    out = [
        "| condition | " + " | ".join(f"g{g}" for g in gens) + " |",
        "| --- | " + " | ".join("---" for _ in gens) + " |",
    ]
    for c in STUDY:
        cells = []
        for g in gens:
            rows = [r for r in learned if r["condition"] == c and int(r["generation"]) == g]
            neg = sum(1 for r in rows if float(r["fitness"]) < 0)
            cells.append(f"{neg / len(rows):.0%} of {len(rows)}" if rows else "")
        out.append(f"| {c} | " + " | ".join(cells) + " |")
    out.append("")
    out.append(
        "Per generation g, the learned offspring born at g (seeds pooled) with negative "
        "locomotion fitness, from `offspring.csv`. For them the combined fitness "
        "f_loc × novelty is lower the more novel the body: a novelty condition selects *against* "
        "novelty among them. `offspring.csv` has no novelty per individual, so what selection "
        "then did among the negative ones is not measured here; "
        "`studies/replication/novelty_sign.py` measures it from the store (`novelty_sign.csv`, "
        "written by the study script)."
    )
    sign = rt.load_novelty_sign(d)
    if sign is not None:
        out += ["", rt.novelty_sign_table(sign, STUDY)]
    return "\n".join(out)


def render(d: Path, baseline: Path | None = BASELINE) -> str:
    runs = load_runs(d)
    offspring = list(csv.DictReader((d / "offspring.csv").open()))
    inherited = json.loads((d / "inherited.json").read_text())
    finals = final_comparisons(runs)
    twin_rows = twin_comparisons(offspring)
    parts = [
        "### Final fitness per condition",
        "",
        runs_table(runs),
        "",
        "### Final fitness, paired by seed",
        "",
        final_table(finals),
        "",
        "### The replication campaign's runs of the study's conditions and seeds",
        "",
        reproduced_table(reproduced(d, baseline)),
        "",
        "### Generation-1 twins: the same child, a different start",
        "",
        twins_table(twin_rows),
        "",
        "### Initial fitness of offspring by similarity to their donor",
        "",
        similarity_table(offspring),
        "",
        "### Novelty's sign: negative locomotion fitness per generation",
        "",
        negative_table(offspring, d),
        "",
        "### What the starts carried",
        "",
        carried_table(inherited),
        "",
        "### Power",
        "",
        power_text(finals, twin_rows),
        "",
        "### Cost",
        "",
        costs_text(runs),
    ]
    return "\n".join(parts) + "\n"


def figures(d: Path) -> list[Path]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from lamarckctl.analysis.plots import COLORS
    from lamarckctl.conditions import parse_condition

    offspring = list(csv.DictReader((d / "offspring.csv").open()))
    written = []

    fig, ax = plt.subplots(figsize=(8, 4.5))
    n_cond = len(STUDY)
    for k, c in enumerate(STUDY):
        rows = _learned(offspring, c)
        if not rows:
            continue
        xs, ys, es = [], [], []
        for j, (lo, hi) in enumerate(BINS):
            vals = _initial_in_bin(rows, lo, hi)
            m, half = _mean_ci(vals)
            if m is None:
                continue
            xs.append(j + (k - (n_cond - 1) / 2) * 0.08)
            ys.append(m)
            es.append(half or 0.0)
        cond = parse_condition(c)
        ax.errorbar(xs, ys, yerr=es, marker="o", ms=4, capsize=2, lw=1.2,
                    color=COLORS[cond], label=c)  # fmt: skip
    ax.set_xticks(range(len(BINS)))
    ax.set_xticklabels([_bin_label(lo, hi) for lo, hi in BINS])
    ax.set_xlabel("donor–child descriptor distance D")
    ax.set_ylabel("initial fitness (mean, 95 % CI)")
    ax.axhline(0.0, color="0.7", lw=0.8)
    ax.legend(fontsize=7, ncol=2)
    ax.set_title("Initial fitness of offspring by similarity to their donor")
    fig.tight_layout()
    path = d / "initial_by_distance.png"
    fig.savefig(path, dpi=150)
    plt.close(fig)
    written.append(path)

    shown = [(a, b) for a, b in TWINS if twins(offspring, a, b)]
    fig, axes = plt.subplots(1, 2, figsize=(9, 4), sharey=False)
    for ax, key, title in (
        (axes[0], "initial_fitness", "initial fitness, a − b"),
        (axes[1], "fitness", "learned fitness, a − b"),
    ):
        for k, (a, b) in enumerate(shown):
            diffs = [float(x[key]) - float(y[key]) for x, y in twins(offspring, a, b)]
            if not diffs:
                continue
            jitter = [k + 0.25 * ((i * 0.618) % 1.0 - 0.5) for i in range(len(diffs))]
            ax.scatter(jitter, diffs, s=10, color=COLORS[parse_condition(a)], alpha=0.8)
            ax.hlines(statistics.fmean(diffs), k - 0.3, k + 0.3, color="k", lw=1.5)
        ax.axhline(0.0, color="0.7", lw=0.8)
        ax.set_xticks(range(len(shown)))
        ax.set_xticklabels([f"{a}\nvs {b}" for a, b in shown], fontsize=6, rotation=30, ha="right")
        ax.set_title(title, fontsize=10)
    fig.suptitle("Generation-1 twins: the same child from the same donor, a different start")
    fig.tight_layout()
    path = d / "twins.png"
    fig.savefig(path, dpi=150)
    plt.close(fig)
    written.append(path)
    return written


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dir", type=Path, help="the study's output folder")
    ap.add_argument("--update", type=Path, help="rewrite the marked part of this file")
    ap.add_argument("--figures", action="store_true", help="write the two figures into DIR")
    ap.add_argument(
        "--baseline",
        type=Path,
        default=BASELINE,
        help="the replication campaign's runs.csv, compared where it has the study's runs",
    )
    args = ap.parse_args(argv)
    if args.figures:
        for path in figures(args.dir):
            print(f"wrote {path}", file=sys.stderr)
        if args.update is None:
            return 0
    text = render(args.dir, args.baseline)
    if args.update is None:
        sys.stdout.write(text)
        return 0
    return rt.write_block(args.update, text)


if __name__ == "__main__":
    sys.exit(main())
