"""The result tables of docs/replication.md, written from the campaign's committed files.

Reads DIR/summary.json (``stats summary --json``), DIR/runs.csv, DIR/costs.json, DIR/nonviable.csv
and DIR/inherited.json (all written by studies/replication/replicate.sh) and prints the tables as
Markdown; with ``--update FILE`` it replaces the part of FILE between the markers
``<!-- tables:begin -->`` and ``<!-- tables:end -->`` instead, so every number in that part comes
from the files and can be regenerated:

    .venv/bin/python -m studies.replication.tables docs/replication --update docs/replication.md

With ``--against OTHER`` (and ``--first-form RUNS.csv``) it writes the ``against`` block instead:
the campaign next to another computation of the same design, and its rows against an earlier
computation of the same seeds, bit by bit.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import statistics
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from studies.blocks import markers, write_block

if TYPE_CHECKING:
    from lamarckctl.config import ExperimentConfig

BEGIN, END = markers("tables")

#: The paper's four comparisons of final-generation mean fitness (20 runs per condition,
#: Welch's t-test): (a, b, the direction the paper reports, its p).
PAPER = [
    ("lamarck,no-novelty", "darwin,no-novelty", "a > b", 0.039),
    ("lamarck,novelty", "darwin,novelty", "a > b (n.s.)", 0.136),
    ("lamarck,no-novelty", "lamarck,novelty", "a > b", 0.016),
    ("darwin,no-novelty", "darwin,novelty", "a > b (n.s.)", 0.071),
]
PAPER_N = 20

#: What the paper reports (in words; it gives no p-values) for the similarity analyses.
PAPER_SIMILARITY = {
    ("darwin,no-novelty:more", "darwin,no-novelty:less"): "no difference (insensitive)",
    ("darwin,novelty:more", "darwin,novelty:less"): "no difference (insensitive)",
    ("lamarck,no-novelty:more", "lamarck,no-novelty:less"): "more > less (strong)",
    ("lamarck,novelty:more", "lamarck,novelty:less"): "more > less",
    ("darwin,no-novelty:more", "darwin,novelty:more"): "not stated",
    ("darwin,no-novelty:less", "darwin,novelty:less"): "not stated",
    ("lamarck,no-novelty:more", "lamarck,novelty:more"): "no-novelty > novelty (significant)",
    ("lamarck,no-novelty:less", "lamarck,novelty:less"): "not significant",
}
PAPER_CAPPED = {
    "darwin": "no difference",
    "lamarck": "no-novelty > novelty (significant)",
}

CONDITIONS = ["darwin,no-novelty", "darwin,novelty", "lamarck,no-novelty", "lamarck,novelty"]


def _f(x: Any, digits: int = 3) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "n/a"
    x = float(x)
    if x != 0 and abs(x) < 10**-(digits):
        return f"{x:.1e}"
    return f"{x:.{digits}f}"


def _p(x: Any) -> str:
    if x is None:
        return "n/a"
    x = float(x)
    return f"{x:.3f}" if x >= 0.001 else f"{x:.1e}"


def _ci(t: dict[str, Any], key: str, digits: int = 3) -> str:
    lo, hi = t.get(f"{key}_low"), t.get(f"{key}_high")
    if lo is None or hi is None:
        return "n/a"
    return f"[{_f(lo, digits)}, {_f(hi, digits)}]"


def _find(tests: list[dict[str, Any]], test: str, a: str, b: str) -> dict[str, Any] | None:
    for t in tests:
        if t["test"] == test and t["a"] == a and t["b"] == b:
            return t
    return None


def _sign(x: float | None) -> str:
    if x is None:
        return "n/a"
    return "a > b" if x > 0 else "a < b" if x < 0 else "a = b"


def fitness_table(summary: dict[str, Any]) -> str:
    tests = summary["tests"]
    out = [
        "| a vs b | paper: direction, p (n = 20 + 20) | ours: mean a, mean b (n) | Welch p "
        "| a − b [95 % CI] | Hedges' g [95 % CI] | paired t p | d_z [95 % CI] | Wilcoxon p "
        "| direction agrees |",
        "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for a, b, direction, p in PAPER:
        w = _find(tests, "welch", a, b)
        pt = _find(tests, "paired-t", a, b)
        wx = _find(tests, "wilcoxon", a, b)
        if w is None:
            out.append(f"| {a} vs {b} | {direction}, {p} | missing | | | | | | | |")
            continue
        ours = _sign(w.get("difference"))
        agrees = "yes" if direction.startswith(ours) else "no"
        out.append(
            f"| {a} vs {b} | {direction}, {p} | {_f(w['center_a'])}, {_f(w['center_b'])} "
            f"({w['n_a']} + {w['n_b']}) | {_p(w['p'])} | {_f(w.get('difference'))} "
            f"{_ci(w, 'difference')} | {_f(w.get('effect'), 2)} {_ci(w, 'effect', 2)} "
            f"| {_p(pt['p']) if pt else 'n/a'} "
            f"| {(_f(pt.get('effect'), 2) + ' ' + _ci(pt, 'effect', 2)) if pt else 'n/a'} "
            f"| {_p(wx['p']) if wx else 'n/a'} | {agrees} ({ours}) |"
        )
    return "\n".join(out)


def _rank_row(t: dict[str, Any], paper: str) -> str:
    """One Mann–Whitney comparison next to the paper's words: medians, n, p, r with its CI."""
    return (
        f"| {t['a']} vs {t['b']} | {paper} | {_f(t['center_a'])} | {_f(t['center_b'])} "
        f"| {t['n_a']}, {t['n_b']} | {_p(t['p'])} | {_f(t.get('effect'), 2)} "
        f"{_ci(t, 'effect', 2)} |"
    )


#: What every Mann–Whitney row of these tables assumes, said where they are shown.
POOLED = (
    "Mann–Whitney treats every offspring as independent, but the offspring of one run share "
    "lineages and a population; pooled over {n} runs per condition, its p-values overstate the "
    "evidence (a test clustered by run would be the honest one; per-offspring rows are not in "
    "these files)."
)


#: The capped comparison's, where the summary has the similarity tests over runs (none is
#: computed over runs for the capped comparison).
POOLED_CAPPED = (
    "Mann–Whitney treats every offspring as independent, but the offspring of one run share "
    "lineages and a population; pooled over {n} runs per condition, its p-values overstate the "
    "evidence, and no test over runs is computed for the capped comparison (the similarity "
    "table's *by run* columns show how much the unit matters there)."
)
#: The same, where the summary has the tests over runs (``stats summary``'s
#: ``similarity-runs`` rows).
BY_RUN = (
    "Mann–Whitney treats every offspring as independent, but the offspring of one run share "
    "lineages and a population, so its p-values overstate the evidence. The *by run* columns "
    "take the run as the unit: each run's mean initial fitness in the group, the two halves "
    "of a condition paired by run (paired t), the same half of two conditions compared over "
    "their {n} runs each (Welch); a − b is the mean of the per-run means' difference."
)


def _runs_per_condition(summary: dict[str, Any]) -> str:
    """Runs per condition of the paper's four (``runs_analysed`` counts them all)."""
    n = summary.get("runs_analysed")
    return str(n // len(CONDITIONS)) if isinstance(n, int) and n else "the"


def _by_run(t: dict[str, Any] | None) -> str:
    """A ``similarity-runs`` row's cells: a − b over runs with its CI (n), and its p."""
    if t is None:
        return "| n/a | n/a |"
    pairs = "pair" if t["n_a"] == 1 else "pairs"
    n = f"{t['n_a']} {pairs}" if t["test"] == "paired-t" else f"{t['n_a']} + {t['n_b']} runs"
    return f"| {_f(t.get('difference'))} {_ci(t, 'difference')} ({n}) | {_p(t['p'])} |"


def similarity_table(summary: dict[str, Any]) -> str:
    by_run = [t for t in summary["tests"] if t["section"] == "similarity-runs"]
    head = (
        "| group a vs group b | paper (in words) | median a | median b | n a, n b | "
        "Mann–Whitney p | rank-biserial r [95 % CI] |"
    )
    rule = "| --- | --- | --- | --- | --- | --- | --- |"
    if by_run:
        head += " by run: a − b [95 % CI] | by run: p |"
        rule += " --- | --- |"
    out = [head, rule]
    for t in summary["tests"]:
        if t["section"] != "similarity":
            continue
        row = _rank_row(t, PAPER_SIMILARITY.get((t["a"], t["b"]), ""))
        if by_run:
            match = next((r for r in by_run if (r["a"], r["b"]) == (t["a"], t["b"])), None)
            row += _by_run(match)[1:]
        out.append(row)
    out.append("")
    note = (
        f"Groups split at the median parent–offspring descriptor distance of all offspring "
        f"({_f(summary.get('median_distance'))}); `more` = at most the median (more similar). "
    )
    if by_run:
        note += BY_RUN.format(n=_runs_per_condition(summary))
    else:
        note += POOLED.format(n=_runs_per_condition(summary))
    out.append(note)
    return "\n".join(out)


def capped_table(summary: dict[str, Any]) -> str:
    out = [
        "| comparison | paper (in words) | median a | median b | n a, n b | Mann–Whitney p "
        "| rank-biserial r [95 % CI] | note |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for t in summary["tests"]:
        if t["section"] != "capped":
            continue
        paper = PAPER_CAPPED["lamarck" if t["a"].startswith("lamarck") else "darwin"]
        out.append(_rank_row(t, paper) + f" {t.get('note', '')} |")
    notes = [str(t.get("note", "")) for t in summary["tests"] if t["section"] == "capped"]
    out.append("")
    if notes and all(n.endswith(" 0 dropped") for n in notes):
        out.append(
            "The cap drops nobody here (no offspring of a locomotion-only condition learned more "
            "than the best of its novelty condition), so each row is the uncapped comparison: "
            "it cannot test what the cap was for. "
        )
    pooled = (
        POOLED_CAPPED
        if any(t["section"] == "similarity-runs" for t in summary["tests"])
        else POOLED
    ).format(n=_runs_per_condition(summary))
    if out[-1]:  # after the sentence on the cap
        out[-1] += pooled
    else:  # a paragraph of its own, after the table's blank line
        out.append(pooled)
    return "\n".join(out)


def runs_table(runs: list[dict[str, str]]) -> str:
    out = [
        "| condition | runs | final mean fitness: mean (sd) | per seed | final max: mean |",
        "| --- | --- | --- | --- | --- |",
    ]
    for c in CONDITIONS:
        mine = sorted((r for r in runs if r["condition"] == c), key=lambda r: int(r["seed"]))
        if not mine:
            continue
        means = [float(r["final_mean_fitness"]) for r in mine]
        maxes = [float(r["final_max_fitness"]) for r in mine]
        sd = statistics.stdev(means) if len(means) > 1 else float("nan")
        per_seed = ", ".join(_f(m) for m in means)
        out.append(
            f"| {c} | {len(mine)} | {_f(statistics.fmean(means))} ({_f(sd)}) | {per_seed} "
            f"| {_f(statistics.fmean(maxes))} |"
        )
    return "\n".join(out)


def power_table(n: int, n_pairs: int) -> str:
    from scipy import stats as sps

    from lamarckctl.analysis.power import detectable_effect, runs_needed

    if n < 2:  # a campaign's first seed: no test has a variance to work with yet
        return f"{n} seed per condition so far: power needs at least 2."
    d_min = detectable_effect(n)
    dz_min = detectable_effect(n_pairs, paired=True)
    out = [
        f"With {n} runs per condition the two-sided Welch/t comparison has 80 % power "
        f"(α = 0.05) only for effects of d ≥ {_f(d_min, 2)}; the paired t-test over "
        f"{n_pairs} seeds for d_z ≥ {_f(dz_min, 2)}. The paper's effects, as implied by its "
        f"p-values with 20 + 20 runs (d = t·√(2/20), t the two-sided quantile of p at "
        f"df = 38), are far smaller:",
        "",
        "| comparison | paper p | implied d | runs per condition for 80 % power "
        f"| power with our {n} + {n} |",
        "| --- | --- | --- | --- | --- |",
    ]
    from lamarckctl.analysis.power import power

    for a, b, _direction, p in PAPER:
        t = float(sps.t.ppf(1 - p / 2, 2 * PAPER_N - 2))
        d = t * math.sqrt(2 / PAPER_N)
        out.append(f"| {a} vs {b} | {p} | {_f(d, 2)} | {runs_needed(d)} | {_f(power(d, n), 2)} |")
    return "\n".join(out)


def darwinian_note(config: ExperimentConfig | None = None) -> str:
    """What a Darwinian start is under ``config``'s rules (the paper text's by default)."""
    from lamarckctl.config import ExperimentConfig

    cfg = config or ExperimentConfig()
    if cfg.learning.start_mean == "random":
        text = (
            f"Darwinian starts are a U(−1, 1) mean per individual, σ₀ = {cfg.learning.sigma0:g}, "
            "C = I: max abs(C − I) = 0"
        )
    else:
        text = (
            f"Darwinian starts are mean 0, σ₀ = {cfg.learning.sigma0:g}, C = I: abs(μ) = 0 and "
            "max abs(C − I) = 0"
        )
    if cfg.learning.first_candidate == "lineage":
        text += (
            "; their first candidate is a vector apart from the mean, the lineage's weights "
            "(U(−1, 1) in generation 0), and so is a Lamarckian child's (its donor's best)"
        )
    if cfg.inheritance.covariance == "identity":
        text += "; no start inherits C under these rules (C = I)"
    return text + "."


def seed_config(d: Path) -> ExperimentConfig | None:
    """The experiment config stored with a campaign's first seed export (None without one)."""
    from lamarckctl.config import config_from_json

    found = sorted(d.glob("seeds/seed-*/*/experiment.csv"))
    if not found:
        return None
    with found[0].open(newline="") as f:
        row = next(csv.DictReader(f))
    return config_from_json(json.loads(row["config"]))


def inherited_table(
    inherited: dict[str, Any],
    conditions: list[str] | None = None,
    config: ExperimentConfig | None = None,
) -> str:
    """What each condition's inherited starts carried (the paper's two by default).

    ``config`` is the campaign's (:func:`seed_config`): the note says what a Darwinian start
    is under its rules.
    """
    shown = [c for c in (conditions or CONDITIONS) if c in inherited]
    out = [
        "| condition | inherited starts | mapped share | mean abs(μ) | mean abs(μ) over mapped "
        "| σ | max abs(C − I) | initial fitness |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]

    def cell(d: dict[str, Any], digits: int = 3) -> str:
        return (
            f"{_f(d['mean'], digits)} (median {_f(d['median'], digits)}, "
            f"{_f(d['min'], digits)}–{_f(d['max'], digits)})"
        )

    for c in shown:
        d = inherited[c]
        out.append(
            f"| {c} | {d['offspring']} | {cell(d['mapped_share'], 2)} | {cell(d['mean_abs_mu'])} "
            f"| {cell(d['mean_abs_mu_mapped'])} | {cell(d['sigma'])} "
            f"| {cell(d['max_abs_c_minus_i'], 6)} | {cell(d['initial_fitness'])} |"
        )
    out.append("")
    out.append(
        darwinian_note(config)
        + " Means over the Lamarckian offspring whose donor learned (median, min–max)."
    )
    return "\n".join(out)


def nonviable_table(rows: list[dict[str, str]]) -> str:
    gens = sorted({int(r["generation"]) for r in rows})
    out = [
        "| condition | " + " | ".join(f"gen {g}" for g in gens) + " |",
        "| --- | " + " | ".join("---" for _ in gens) + " |",
    ]
    for c in CONDITIONS:
        mine = {int(r["generation"]): r for r in rows if r["condition"] == c}
        if not mine:
            continue
        cells = []
        for g in gens:
            r = mine.get(g)
            if r is None:
                cells.append("")
                continue
            cells.append(
                f"{int(r['nonviable_born'])}/{int(r['born'])} "
                f"({100 * float(r['nonviable_share_born']):.0f} %), "
                f"{int(r['nonviable_members'] or 0)} in P"
            )
        out.append(f"| {c} | " + " | ".join(cells) + " |")
    out.append("")
    out.append(
        "Each cell: non-viable bodies among those born in the generation (generation 0: the "
        "initial population), summed over seeds, and how many non-viable bodies the "
        "population P_g kept."
    )
    return "\n".join(out)


def costs_text(costs: list[dict[str, Any]] | dict[str, Any], runs: list[dict[str, str]]) -> str:
    c = costs[0] if isinstance(costs, list) else costs
    core_h = float(c["core_s"]) / 3600.0
    text = (
        f"{c['runs']} runs, {c['individuals']} individuals: {c['lifetimes']} lifetimes learned, "
        f"{c['nonviable']} non-viable bodies (not simulated), {c['failed']} failed. The "
        f"lifetimes took {core_h:.2f} core-hours (the sum of their wall times on a core shared "
        f"with other work)."
    )
    if c.get("active_s") is not None:
        text += (
            f" The campaign was active for {float(c['active_s']) / 3600.0:.2f} hours of wall "
            f"time (gaps between individuals written, shorter than 30 minutes, summed)"
        )
        if c.get("span_s") is not None:
            text += f" within a span of {float(c['span_s']) / 3600.0:.2f} hours"
        text += "."
    return text


def novelty_sign_table(rows: list[dict[str, str]] | None, conditions: list[str]) -> str:
    """Novelty's sign per generation (DIR/novelty_sign.csv of novelty_sign.py)."""
    if rows is None:
        return (
            "Not measured for these files: they hold no fitness per individual. "
            "`studies/replication/novelty_sign.py` writes `novelty_sign.csv` from the store "
            "(the campaign script runs it), and this table then shows it."
        )
    gens = sorted({int(r["generation"]) for r in rows})
    out = [
        "| condition | " + " | ".join(f"g{g}" for g in gens) + " |",
        "| --- | " + " | ".join("---" for _ in gens) + " |",
    ]
    cell = {(r["condition"], int(r["generation"])): r for r in rows}
    for c in [c for c in conditions if any(r["condition"] == c for r in rows)]:
        parts = []
        for g in gens:
            r = cell.get((c, g))
            if r is None or not r["learned"]:
                parts.append("")
                continue
            text = f"{float(r['negative_share']):.0%} of {r['learned']}"
            rho = [r.get("rho_novelty_combined"), r.get("rho_novelty_survived")]
            if any(rho):
                text += " (ρ " + " / ".join(x if x else "–" for x in rho) + ")"
            parts.append(text)
        out.append(f"| {c} | " + " | ".join(parts) + " |")
    out.append("")
    out.append(
        "Per generation g: the share of the individuals born at g (g0: the initial population) "
        "that learned and have negative locomotion fitness, of how many; in brackets Spearman's "
        "ρ among those negative ones between novelty and combined fitness (−1: the combined "
        "fitness ranks the more novel lower) / between novelty and surviving into P_g (novelty "
        "conditions). Seeds pooled."
    )
    return "\n".join(out)


def load_novelty_sign(d: Path) -> list[dict[str, str]] | None:
    """DIR/novelty_sign.csv, or None where the study's files do not have it."""
    path = d / "novelty_sign.csv"
    return list(csv.DictReader(path.open())) if path.exists() else None


def _verdict(t: dict[str, Any], a: str, b: str) -> str:
    lo, hi = t.get("difference_low"), t.get("difference_high")
    if lo is None or hi is None:
        return "not computable"
    if lo > 0:
        return f"{a} above {b}"
    if hi < 0:
        return f"{a} below {b}"
    return "no difference shown"


def sign_summary(rows: list[dict[str, str]]) -> dict[str, dict[str, Any]]:
    """Per condition, over the generations ≥ 1: the pooled share of negative locomotion fitness
    among the learned offspring, and the median over generations of ρ(novelty, combined) and
    ρ(novelty, survived) among the negative ones (None where never measured)."""

    def median(values: list[str]) -> float | None:
        got = [float(v) for v in values if v not in ("", None)]
        return statistics.median(got) if got else None

    out: dict[str, dict[str, Any]] = {}
    for c in CONDITIONS:
        mine = [r for r in rows if r["condition"] == c and int(r["generation"]) >= 1]
        learned = sum(int(r["learned"] or 0) for r in mine)
        if not learned:
            continue
        out[c] = {
            "learned": learned,
            "negative_share": sum(int(r["negative"] or 0) for r in mine) / learned,
            "rho_combined": median([r.get("rho_novelty_combined", "") for r in mine]),
            "rho_survived": median([r.get("rho_novelty_survived", "") for r in mine]),
        }
    return out


def in_short(summary: dict[str, Any], novelty_sign: list[dict[str, str]] | None) -> str:
    """The findings in words, from the same rows as the tables: a direction only where the 95 %
    interval excludes 0 (else "no difference shown", which is absence of evidence)."""
    lines = []
    for a, b, direction, p in PAPER:
        w = _find(summary["tests"], "welch", a, b)
        pt = _find(summary["tests"], "paired-t", a, b)
        if w is None:
            continue
        text = (
            f"- **{a} − {b}** (final mean fitness): {_f(w.get('difference'))} "
            f"{_ci(w, 'difference')}, Welch p = {_p(w['p'])}: {_verdict(w, a, b)}"
        )
        if pt is not None:
            text += (
                f"; paired over seeds {_f(pt.get('difference'))} {_ci(pt, 'difference')}, "
                f"p = {_p(pt['p'])}: {_verdict(pt, a, b)}"
            )
        lines.append(text + f". The paper: {direction}, p = {p}.")
    for t in summary["tests"]:
        if t["section"] != "similarity-runs" or t["test"] != "paired-t":
            continue
        if not t["a"].startswith("lamarck"):
            continue
        paper = PAPER_SIMILARITY.get((t["a"], t["b"]), "")
        lines.append(
            f"- **{t['a']} − {t['b']}** (initial fitness, the run as the unit): "
            f"{_f(t.get('difference'))} {_ci(t, 'difference')} over {t['n_a']} "
            f"run{'' if t['n_a'] == 1 else 's'}, "
            f"p = {_p(t['p'])}: {_verdict(t, 'the more similar', 'the less similar')}. "
            f"The paper: {paper}."
        )
    signs = sign_summary(novelty_sign) if novelty_sign else {}
    for c in ("darwin,novelty", "lamarck,novelty"):
        if c in signs:
            lines.append(
                f"- **{c}:** {signs[c]['negative_share']:.0%} of its {signs[c]['learned']} "
                "learned offspring have negative locomotion fitness, for which locomotion × "
                "novelty ranks the more novel lower."
            )
    return "\n".join(lines)


def render(d: Path) -> str:
    summary = json.loads((d / "summary.json").read_text())
    runs = list(csv.DictReader((d / "runs.csv").open()))
    costs = json.loads((d / "costs.json").read_text())
    nonviable = list(csv.DictReader((d / "nonviable.csv").open()))
    inherited = json.loads((d / "inherited.json").read_text())
    n = min(sum(1 for r in runs if r["condition"] == c) for c in CONDITIONS if any(runs))
    parts = [
        "### In short",
        "",
        in_short(summary, load_novelty_sign(d)),
        "",
        "### Final fitness per condition",
        "",
        runs_table(runs),
        "",
        "### The paper's four comparisons",
        "",
        fitness_table(summary),
        "",
        "### Initial fitness by parent–offspring similarity (Fig. 4)",
        "",
        similarity_table(summary),
        "",
        "### The capped comparison (Fig. 5)",
        "",
        capped_table(summary),
        "",
        "### What Lamarckian inheritance carried",
        "",
        inherited_table(inherited, config=seed_config(d)),
        "",
        "### Non-viable bodies per condition and generation",
        "",
        nonviable_table(nonviable),
        "",
        "### Novelty's sign: negative locomotion fitness per generation",
        "",
        novelty_sign_table(load_novelty_sign(d), CONDITIONS),
        "",
        "### Power",
        "",
        power_table(n, n),
        "",
        "### Cost",
        "",
        costs_text(costs, runs),
    ]
    return "\n".join(parts) + "\n"


def _final_rows(runs: list[dict[str, str]]) -> dict[tuple[str, str], dict[str, str]]:
    return {(r["condition"], r["seed"]): r for r in runs if r["status"] == "done"}


def same_bits_table(runs: list[dict[str, str]], earlier: list[dict[str, str]]) -> str:
    """The campaign's rows against an earlier computation of the same runs (same seeds): the
    final mean and max locomotion fitness, and whether both are equal as written (repr)."""
    mine, theirs = _final_rows(runs), _final_rows(earlier)
    keys = sorted(mine.keys() & theirs.keys(), key=lambda k: (k[0], int(k[1])))
    same = [
        k
        for k in keys
        if (mine[k]["final_mean_fitness"], mine[k]["final_max_fitness"])
        == (theirs[k]["final_mean_fitness"], theirs[k]["final_max_fitness"])
    ]
    out = [
        "| condition | seed | final mean: this campaign | earlier | final max: this campaign "
        "| earlier | same bits |",
        "| --- | ---: | ---: | ---: | ---: | ---: | --- |",
    ]
    for k in keys:
        a, b = mine[k], theirs[k]
        out.append(
            f"| {k[0]} | {k[1]} | {a['final_mean_fitness']} | {b['final_mean_fitness']} "
            f"| {a['final_max_fitness']} | {b['final_max_fitness']} "
            f"| {'yes' if k in same else 'no'} |"
        )
    out.append("")
    out.append(f"{len(same)} of {len(keys)} runs have the same final mean and max, to the bit.")
    return "\n".join(out)


def against_table(summary: dict[str, Any], other: dict[str, Any], label: str) -> str:
    """The paper's four comparisons in this campaign and in ``other`` (another computation of
    the same design): a − b with Welch's interval and p, and the paired p."""
    out = [
        f"| a vs b | paper | this campaign: a − b [95 % CI] | Welch p | paired p | {label}: "
        "a − b [95 % CI] | Welch p | paired p |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for a, b, direction, p in PAPER:
        line = f"| {a} vs {b} | {direction}, {p} |"
        for s in (summary, other):
            w = _find(s["tests"], "welch", a, b)
            pt = _find(s["tests"], "paired-t", a, b)
            if w is None:
                line += " missing | | |"
                continue
            line += (
                f" {_f(w.get('difference'))} {_ci(w, 'difference')} | {_p(w['p'])} "
                f"| {_p(pt['p']) if pt else 'n/a'} |"
            )
        out.append(line)
    return "\n".join(out)


def render_against(d: Path, other: Path, first_form: Path | None) -> str:
    """The block comparing the campaign in ``d`` with the same design computed otherwise: the
    four comparisons next to ``other``'s (another campaign's folder), and, with
    ``first_form``, the rows of an earlier computation of the same seeds, bit by bit."""
    summary = json.loads((d / "summary.json").read_text())
    theirs = json.loads((other / "summary.json").read_text())
    runs = list(csv.DictReader((d / "runs.csv").open()))
    parts = []
    if first_form is not None:
        earlier = list(csv.DictReader(first_form.open()))
        parts += [
            "### The same runs computed before, on another machine",
            "",
            same_bits_table(runs, earlier),
            "",
        ]
    parts += [
        "### The same design, computed with the machines' own arithmetic",
        "",
        "| condition | this campaign: final mean (sd), runs | unpinned: final mean (sd), runs |",
        "| --- | --- | --- |",
    ]
    other_runs = list(csv.DictReader((other / "runs.csv").open()))
    for c in CONDITIONS:
        cells = []
        for rows in (runs, other_runs):
            means = [float(r["final_mean_fitness"]) for r in rows if r["condition"] == c]
            sd = statistics.stdev(means) if len(means) > 1 else float("nan")
            cells.append(f"{_f(statistics.fmean(means))} ({_f(sd)}), {len(means)}" if means else "")
        parts.append(f"| {c} | {cells[0]} | {cells[1]} |")
    parts += ["", against_table(summary, theirs, "unpinned")]
    return "\n".join(parts) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dir", type=Path, help="the campaign's output folder")
    ap.add_argument("--update", type=Path, help="rewrite the marked part of this file")
    ap.add_argument(
        "--against",
        type=Path,
        help="another campaign's folder of the same design: write the `against` block instead",
    )
    ap.add_argument(
        "--first-form", type=Path, help="with --against: an earlier runs.csv of the same seeds"
    )
    args = ap.parse_args(argv)
    if args.against is not None:
        text, block = render_against(args.dir, args.against, args.first_form), "against"
    else:
        text, block = render(args.dir), "tables"
    if args.update is None:
        sys.stdout.write(text)
        return 0
    return write_block(args.update, text, block)


if __name__ == "__main__":
    sys.exit(main())
