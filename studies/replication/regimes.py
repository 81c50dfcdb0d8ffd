"""The two regimes side by side: the paper text's replication and the authors' code's.

    python -m studies.replication.regimes docs/replication docs/replication-code \\
        --transfer docs/transfer --update docs/replication-code.md

Reads, from each campaign's folder (written by ``replicate.sh`` / ``replicate-code.sh``),
``summary.json``, ``runs.csv``, ``novelty_sign.csv`` and the seeds' exports
(``seeds/seed-N/EXPERIMENT/individual.csv``), and prints Markdown; with ``--update FILE`` it
replaces the part of FILE between ``<!-- regimes:begin -->`` and ``<!-- regimes:end -->``.
The two campaigns are compared, never pooled: every number is one regime's.

- The paper's four comparisons of final mean fitness in both regimes, next to the paper's.
- The first lifetime: generation-1 *twins* (one offspring of the Lamarckian and one of the
  Darwinian run of the same seed and objective, in the same slot with the same body and so
  the same donor: every condition of a seed with one objective breeds the same generation-1
  bodies). Lamarckian − Darwinian initial fitness (the first candidate's, before learning) and
  learned fitness, per regime; this is where the code's first-candidate rules act.
- Novelty's sign in both regimes: the share of learned offspring with negative locomotion
  fitness, and what the combined fitness rewards among them.
- Which difference of the code could carry an advantage (``--transfer``): each rule where the
  data take it apart (C from the inherited states; the first candidates from the transfer
  study's children, each started from every start), then all together in the code campaign.

Twins of one seed share their initial population and lineages, so the unit is the **seed**:
each estimate has the cluster-robust (CR1) standard error over seeds and its t interval and
test with seeds − 1 degrees of freedom (:mod:`studies.transfer.stats`). With 5 seeds or fewer a
bootstrap over seeds cannot reach beyond the seeds' own means (it excludes 0 whenever they
share a sign), so the t interval is the one shown; each row says how many seeds and twins it
has.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import statistics
import sys
import zlib
from pathlib import Path
from typing import Any

import numpy as np
from scipy import stats as st

from studies.blocks import write_block
from studies.inheritance.tables import twins
from studies.replication import tables as rt
from studies.transfer.stats import Estimate, cluster_mean

__all__ = [
    "Campaign", "attribution_table", "load", "render", "t_interval", "twin_estimates", "main",
]  # fmt: skip

Row = dict[str, str]
#: The markers of the part of the write-up these tables fill.
BLOCK = "regimes"
#: The regimes, in the order the tables show them: (key, label).
REGIMES = [("text", "paper text"), ("code", "authors' code")]
OBJECTIVES = ["no-novelty", "novelty"]
#: Individual columns the twin tables read, from the seeds' ``individual.csv``.
FIELDS = ["condition", "seed", "birth_generation", "slot", "genotype_hash", "status"]


class Campaign:
    """One campaign's committed files (any of them may be missing: a campaign in progress).

    Attributes:
        folder: the campaign's output folder.
        experiment: the experiment's name, the folder of each seed's export.
        summary: ``summary.json`` or None.
        runs: ``runs.csv`` rows or None.
        novelty_sign: ``novelty_sign.csv`` rows or None.
        offspring: the seeds' individuals born in generation ≥ 1, as rows with ``condition``,
            ``seed``, ``generation``, ``slot``, ``genotype_hash``, ``status``,
            ``initial_fitness`` and ``fitness`` (empty when no seed folder is in).
        seeds: the seeds whose folders are in.
    """

    def __init__(self, folder: Path, experiment: str) -> None:
        self.folder = folder
        self.experiment = experiment
        self.summary = _json(folder / "summary.json")
        self.runs = _rows(folder / "runs.csv")
        self.novelty_sign = _rows(folder / "novelty_sign.csv")
        self.offspring, self.seeds = _offspring(folder / "seeds", experiment)


def _json(path: Path) -> Any:
    return json.loads(path.read_text()) if path.exists() else None


def _rows(path: Path) -> list[Row] | None:
    if not path.exists():
        return None
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


def _offspring(seeds: Path, experiment: str) -> tuple[list[Row], list[int]]:
    rows: list[Row] = []
    done: list[int] = []
    for folder in sorted(seeds.glob("seed-*")) if seeds.is_dir() else []:
        export = folder / experiment / "individual.csv"
        if not export.exists():
            raise ValueError(
                f"{folder} has no {experiment}/individual.csv: not a seed of experiment "
                f"{experiment!r} (give the campaign's experiment name)"
            )
        done.append(int(folder.name.removeprefix("seed-")))
        with export.open(newline="") as fh:
            for r in csv.DictReader(fh):
                if r["birth_generation"] == "0":
                    continue
                row = {k: r[k] for k in FIELDS}
                row["generation"] = row.pop("birth_generation")
                row["initial_fitness"] = r["initial_fitness"]
                row["fitness"] = r["fitness"]
                row["height_penalty"] = r.get("height_penalty") or ""
                rows.append(row)
    return rows, sorted(done)


def load(
    text: Path, code: Path, experiments: tuple[str, str] = ("replication", "replication-code")
) -> dict[str, Campaign]:
    """The two campaigns by regime key (``experiments``: their experiments' names)."""
    return {"text": Campaign(text, experiments[0]), "code": Campaign(code, experiments[1])}


def _rng(name: str) -> np.random.Generator:
    return np.random.default_rng(zlib.crc32(name.encode()))


def t_interval(e: Estimate, level: float = 0.95) -> tuple[float, float]:
    """The estimate ± the t quantile with G − 1 degrees of freedom times its CR1 error."""
    half = float(st.t.ppf(1 - (1 - level) / 2, e.g - 1)) * e.se
    return e.value - half, e.value + half


def _est(e: Estimate | None, digits: int = 4) -> str:
    if e is None:
        return "n/a"
    lo, hi = t_interval(e)
    return f"{rt._f(e.value, digits)} [{rt._f(lo, digits)}, {rt._f(hi, digits)}]"


def _n_seeds(c: Campaign) -> str:
    return f"{len(c.seeds)} seed{'s' if len(c.seeds) != 1 else ''}"


def comparisons_table(campaigns: dict[str, Campaign]) -> str:
    """The paper's four comparisons (final-generation mean fitness) in both regimes."""
    head = "| a vs b | paper: direction, p (20 + 20) |"
    rule = "| --- | --- |"
    for _key, label in REGIMES:
        head += f" {label}: a − b [95 % CI] (n) | Welch p | paired p |"
        rule += " --- | --- | --- |"
    out = [head, rule]
    for a, b, direction, p in rt.PAPER:
        line = f"| {a} vs {b} | {direction}, {p} |"
        for key, _label in REGIMES:
            s = campaigns[key].summary
            w = rt._find(s["tests"], "welch", a, b) if s else None
            pt = rt._find(s["tests"], "paired-t", a, b) if s else None
            if w is None:
                line += " not yet | | |"
                continue
            line += (
                f" {rt._f(w.get('difference'))} {rt._ci(w, 'difference')} "
                f"({w['n_a']} + {w['n_b']}) | {rt._p(w['p'])} "
                f"| {rt._p(pt['p']) if pt else 'n/a'} |"
            )
        out.append(line)
    out.append("")
    out.append(
        "Welch's t-test over runs (the paper's test) and the paired t-test over seeds (runs of "
        "one seed share their initial population); a − b with the Welch interval. A regime "
        "marked *not yet* has no `summary.json` yet (no seed exports)."
    )
    return "\n".join(out)


def finals_table(campaigns: dict[str, Campaign]) -> str:
    """Final-generation mean fitness per condition: mean (sd) over runs, in both regimes."""
    head = "| condition |" + "".join(f" {label}: mean (sd), runs |" for _k, label in REGIMES)
    out = [head, "| --- |" + " --- |" * len(REGIMES)]
    for c in rt.CONDITIONS:
        line = f"| {c} |"
        for key, _label in REGIMES:
            runs = campaigns[key].runs or []
            means = [
                float(r["final_mean_fitness"])
                for r in runs
                if r["condition"] == c and r["status"] == "done" and r["final_mean_fitness"]
            ]
            if not means:
                line += " not yet |"
                continue
            sd = statistics.stdev(means) if len(means) > 1 else math.nan
            line += f" {rt._f(statistics.fmean(means))} ({rt._f(sd)}), {len(means)} |"
        out.append(line)
    return "\n".join(out)


def twin_estimates(offspring: list[Row], regime: str, objective: str) -> dict[str, Any] | None:
    """Lamarckian − Darwinian generation-1 twins of one objective: initial and learned fitness.

    Returns None without twins; else ``twins``, ``seeds``, ``better`` (the share of twins whose
    Lamarckian start is the better one), ``initial`` and ``learned`` (:class:`Estimate` of the
    mean difference, clustered by seed, whose :func:`t_interval` the tables show; None with
    fewer than 2 seeds).
    """
    pairs = twins(offspring, f"lamarck,{objective}", f"darwin,{objective}")
    if not pairs:
        return None
    seeds = [x["seed"] for x, _ in pairs]
    out: dict[str, Any] = {"twins": len(pairs), "seeds": len(set(seeds))}
    ini = [float(x["initial_fitness"]) - float(y["initial_fitness"]) for x, y in pairs]
    fit = [float(x["fitness"]) - float(y["fitness"]) for x, y in pairs]
    out["better"] = sum(1 for d in ini if d > 0) / len(ini)
    for name, values in (("initial", ini), ("learned", fit)):
        out[name] = (
            cluster_mean(values, seeds, _rng(f"{regime}:{objective}:{name}"))
            if out["seeds"] >= 2
            else None
        )
        out[f"{name}_mean"] = statistics.fmean(values)
    return out


def twins_table(campaigns: dict[str, Campaign]) -> str:
    """Generation-1 twins, Lamarckian − Darwinian, per regime and objective."""
    out = [
        "| regime | objective | twins (seeds) | Lamarckian starts better | initial L − D "
        "[95 % CI] | p | learned L − D [95 % CI] | p |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for key, label in REGIMES:
        for objective in OBJECTIVES:
            t = twin_estimates(campaigns[key].offspring, key, objective)
            if t is None:
                out.append(f"| {label} | {objective} | not yet | | | | | |")
                continue
            i, f = t["initial"], t["learned"]
            out.append(
                f"| {label} | {objective} | {t['twins']} ({t['seeds']}) | {t['better']:.0%} "
                f"| {_est(i) if i else rt._f(t['initial_mean'], 4)} | {_p(i)} "
                f"| {_est(f) if f else rt._f(t['learned_mean'], 4)} | {_p(f)} |"
            )
    out.append("")
    out.append(
        "A twin pair: the generation-1 offspring of the Lamarckian and the Darwinian run of one "
        "seed and objective in the same slot, with the same body and so the same donor, both "
        "learned. Initial fitness is the first candidate's (paper text: the start mean; the "
        "code: the donor's best parameters mapped for the Lamarckian child, the lineage's "
        "initial random weights mapped for the Darwinian one), learned fitness the lifetime's "
        "best episode. Intervals and p: the cluster-robust t over seeds (seeds − 1 degrees of "
        "freedom); with one seed, the mean alone."
    )
    return "\n".join(out)


def _p(e: Estimate | None) -> str:
    return rt._p(e.p) if e is not None and e.p is not None else "n/a"


def best_fitness(offspring: list[Row], condition: str) -> tuple[float | None, float | None]:
    """A condition's highest locomotion fitness among learned offspring, and its highest
    fitness before the height penalty (None where the export has no ``height_penalty``)."""
    got = [r for r in offspring if r["condition"] == condition and r["status"] == "ok"]
    if not got:
        return None, None
    best = max(float(r["fitness"]) for r in got)
    before = [float(r["fitness"]) + float(r["height_penalty"]) for r in got if r["height_penalty"]]
    return best, max(before) if before else None


def sign_table(campaigns: dict[str, Campaign]) -> str:
    """Novelty's sign in both regimes (from each campaign's ``novelty_sign.csv``)."""
    out = [
        "| regime | condition | learned offspring | negative locomotion fitness "
        "| median ρ(novelty, combined) | median ρ(novelty, survived) | best fitness "
        "| best before the height penalty |",
        "| --- | --- | --- | --- | --- | --- | --- | --- |",
    ]
    for key, label in REGIMES:
        rows = campaigns[key].novelty_sign
        summary = rt.sign_summary(rows) if rows else {}
        if not summary:
            out.append(f"| {label} | all | not yet | | | | | |")
            continue
        for c, s in summary.items():
            best, before = best_fitness(campaigns[key].offspring, c)
            out.append(
                f"| {label} | {c} | {s['learned']} | {s['negative_share']:.0%} "
                f"| {rt._f(s['rho_combined'], 2)} | {rt._f(s['rho_survived'], 2)} "
                f"| {rt._f(best)} | {rt._f(before)} |"
            )
    out.append("")
    out.append(
        "Offspring born in generations ≥ 1 that learned, seeds pooled; ρ: Spearman's, among the "
        "offspring with negative locomotion fitness, per generation, then the median over "
        "generations (−1 for the combined fitness: the more novel, the lower it ranks; "
        "survived: into the next population, novelty conditions only). Best fitness: the "
        "highest locomotion fitness of those offspring; before the height penalty: the highest "
        "fitness plus its height penalty (the distance less the hinge-contact cost)."
    )
    return "\n".join(out)


def in_short(campaigns: dict[str, Campaign]) -> str:
    """The findings in words, from the same estimates as the tables: a direction is stated
    only where the interval excludes 0."""
    lines = []
    for key, label in REGIMES:
        c = campaigns[key]
        if not c.seeds and c.summary is None:
            runs = [r for r in c.runs or [] if r["status"] == "done"]
            earlier = (
                f" (its runs.csv has {len(runs)} runs of an earlier form, without the seeds' "
                "exports: the final fitness table shows them)"
                if runs
                else ""
            )
            lines.append(f"- **{label}:** no seed export in yet{earlier}.")
            continue
        parts = [f"{_n_seeds(c)} exported"]
        s = c.summary
        w = rt._find(s["tests"], "welch", *rt.PAPER[0][:2]) if s else None
        if w is not None and w.get("difference_low") is not None:
            lo, hi = float(w["difference_low"]), float(w["difference_high"])
            verdict = (
                "Lamarckian above Darwinian"
                if lo > 0
                else "Lamarckian below Darwinian"
                if hi < 0
                else "no difference shown"
            )
            parts.append(
                f"final mean fitness without novelty, Lamarckian − Darwinian "
                f"{rt._f(w['difference'])} {rt._ci(w, 'difference')}: {verdict} "
                f"(the paper: Lamarckian above, p = 0.039)"
            )
        t = twin_estimates(c.offspring, key, "no-novelty")
        if t is not None and t["initial"] is not None:
            e = t["initial"]
            lo, hi = t_interval(e)
            verdict = (
                "the Lamarckian child starts better"
                if lo > 0
                else "the Lamarckian child starts worse"
                if hi < 0
                else "no difference shown"
            )
            parts.append(
                f"generation-1 twins without novelty start {_est(e)} apart "
                f"(Lamarckian − Darwinian): {verdict}"
            )
        lines.append(f"- **{label}:** " + "; ".join(parts) + ".")
    return "\n".join(lines)


def _shows(lo: float | None, hi: float | None, p: float | None = None) -> str:
    """What an interval shows; with ``p``, an interval and a test that disagree say so (a
    direction is stated only where both exclude 0)."""
    if lo is None or hi is None or not (math.isfinite(lo) and math.isfinite(hi)):
        return "n/a"
    tested = p is not None and math.isfinite(p)
    if lo <= 0 <= hi:
        if tested and p < 0.05:  # type: ignore[operator]
            return "at the edge: the interval spans 0, the test's p is below 0.05"
        return "spans 0 (no difference shown)"
    side = "above 0" if lo > 0 else "below 0"
    if tested and p >= 0.05:  # type: ignore[operator]
        return f"at the edge: the interval is {side}, the test's p is not below 0.05"
    return side


def _largest_c(c: Campaign) -> tuple[float, int] | None:
    """The largest max abs(C − I) of any inherited start in a campaign, and how many starts."""
    inherited = _json(c.folder / "inherited.json")
    if not inherited:
        return None
    found = [d for d in inherited.values() if d.get("offspring")]
    if not found:
        return None
    return (
        max(float(d["max_abs_c_minus_i"]["max"]) for d in found),
        sum(int(d["offspring"]) for d in found),
    )


def first_kept(offspring: list[Row], condition: str) -> tuple[int, int]:
    """Of a condition's learned offspring with a first candidate, how many ended with its
    fitness (the first candidate was the lifetime's best episode), and how many there are."""
    got = [
        r
        for r in offspring
        if r["condition"] == condition and r["status"] == "ok" and r["initial_fitness"]
    ]
    same = sum(1 for r in got if float(r["fitness"]) == float(r["initial_fitness"]))
    return same, len(got)


def attribution_table(
    campaigns: dict[str, Campaign], first: dict[str, Estimate | None] | None
) -> str:
    """Which difference of the code could carry a Lamarckian advantage: each rule where it can
    be measured alone (the transfer study's first lifetime, same child), then all of them
    together in the code campaign (generation-1 twins, final fitness)."""
    from studies.transfer.tables import FIRST_LIFETIME

    out = [
        "| the code's difference | measured in | difference [95 % CI] | p | shows | sample |",
        "| --- | --- | --- | --- | --- | --- |",
    ]
    got = _largest_c(campaigns["text"])
    value = "not yet" if got is None else f"largest max abs(C − I): {got[0]:.2e}"
    sample = "" if got is None else f"{got[1]} inherited starts"
    out.append(
        "| C not inherited (C = I): what it withholds, an inherited C's distance from I "
        f"| paper-text campaign | {value} | | | {sample} |"
    )
    for key, _a, _b, what in FIRST_LIFETIME:
        e = (first or {}).get(key)
        where = "transfer study (the text's other rules), first lifetime"
        if e is None:
            given = "not yet" if first else "not given (`--transfer`)"
            out.append(f"| {what} | {where} | {given} | | | |")
            continue
        if e.g < 2:  # one donor: its children are one observation
            out.append(
                f"| {what} | {where} | {rt._f(e.value, 4)} | n/a | one donor: no interval "
                f"| {e.n} children (1 donor) |"
            )
            continue
        out.append(
            f"| {what} | {where} | {rt._f(e.value, 4)} "
            f"[{rt._f(e.lo, 4)}, {rt._f(e.hi, 4)}] | {_p(e)} | {_shows(e.lo, e.hi, e.p)} "
            f"| {e.n} children ({e.g} donors) |"
        )
    code = campaigns["code"]
    for objective in OBJECTIVES:
        t = twin_estimates(code.offspring, "code", objective)
        for name, what in (("initial", "first candidates"), ("learned", "after learning")):
            row = f"| every rule: {what}, Lamarckian − Darwinian ({objective}) | code campaign, "
            row += "generation-1 twins |"
            e = None if t is None else t[name]
            if t is None:
                out.append(row + " not yet | | | |")
                continue
            if e is None:  # one seed: its mean, no interval
                out.append(
                    row + f" {rt._f(t[f'{name}_mean'], 4)} | n/a | one seed: no interval "
                    f"| {t['twins']} twins (1 seed) |"
                )
                continue
            lo, hi = t_interval(e)
            out.append(
                row + f" {_est(e)} | {_p(e)} | {_shows(lo, hi)} "
                f"| {t['twins']} twins ({t['seeds']} seeds) |"
            )
    for objective in OBJECTIVES:
        kept = {i: first_kept(code.offspring, f"{i},{objective}") for i in ("lamarck", "darwin")}
        row = (
            f"| every rule: offspring whose locomotion fitness is their first candidate's "
            f"(the first candidate kept), Lamarckian vs Darwinian ({objective}) "
            "| code campaign, generations ≥ 1 |"
        )
        if not kept["lamarck"][1] or not kept["darwin"][1]:
            out.append(row + " not yet | | | |")
            continue
        (kl, nl), (kd, nd) = kept["lamarck"], kept["darwin"]
        out.append(
            row + f" {kl} of {nl} ({kl / nl:.0%}) vs {kd} of {nd} ({kd / nd:.0%}) | | "
            f"| {_n_seeds(code)}, pooled |"
        )
    for a, b, _direction, _p_paper in rt.PAPER[:2]:
        objective = a.split(",")[1]
        row = f"| every rule: final mean fitness, Lamarckian − Darwinian ({objective}) "
        row += "| code campaign, generation 5 |"
        w = rt._find(code.summary["tests"], "welch", a, b) if code.summary else None
        if w is None:
            out.append(row + " not yet | | | |")
            continue
        if w.get("difference_low") is None:  # one run each: the difference, no interval
            out.append(
                row + f" {rt._f(w.get('difference'))} | n/a | {w['n_a']} + {w['n_b']} runs: "
                f"no interval | {w['n_a']} + {w['n_b']} runs |"
            )
            continue
        lo, hi = float(w["difference_low"]), float(w["difference_high"])
        out.append(
            row + f" {rt._f(w['difference'])} {rt._ci(w, 'difference')} | {rt._p(w['p'])} "
            f"| {_shows(lo, hi)} | {w['n_a']} + {w['n_b']} runs |"
        )
    out.append("")
    out.append(
        "Each rule alone where the data can take it apart: C from the paper-text campaign's "
        "inherited states (`inherited.json`; the code never inherits C, so its starts have "
        "C = I); the first candidates from the transfer study ([transfer.md](transfer.md)), "
        "where each child was started from every start in turn under the paper text's other "
        "rules, so a row there is one rule alone (interval: cluster bootstrap over donors; p: "
        "the CR1 t-test; a direction only where both exclude 0); then every rule of the code "
        "together, in this "
        "campaign (t over seeds; Welch over runs). The code's two first candidates differ by "
        "the Lamarckian row minus the Darwinian one (both against mean 0, same child); in "
        "evolution the two parts can only be taken apart by an ablation "
        "(`studies/replication/first-mean.toml`)."
    )
    return "\n".join(out)


def render(campaigns: dict[str, Campaign], first: dict[str, Estimate | None] | None = None) -> str:
    parts = [
        in_short(campaigns),
        "",
        "### The paper's four comparisons in both regimes",
        "",
        comparisons_table(campaigns),
        "",
        "### Final fitness per condition",
        "",
        finals_table(campaigns),
        "",
        "### The first lifetime: generation-1 twins",
        "",
        twins_table(campaigns),
        "",
        "### Novelty's sign in both regimes",
        "",
        sign_table(campaigns),
        "",
        "### Which difference of the code could carry it",
        "",
        attribution_table(campaigns, first),
    ]
    return "\n".join(parts) + "\n"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=(__doc__ or "").split("\n\n")[0])
    ap.add_argument("text", type=Path, help="the paper-text campaign's folder")
    ap.add_argument("code", type=Path, help="the code-regime campaign's folder")
    ap.add_argument(
        "--transfer", type=Path, help="the transfer study's folder (the first lifetime's rows)"
    )
    ap.add_argument("--update", type=Path, help="rewrite the marked part of this file")
    ap.add_argument("--text-experiment", default="replication", help="the text campaign's name")
    ap.add_argument("--code-experiment", default="replication-code", help="the code's name")
    args = ap.parse_args(argv)
    for folder in (args.text, args.code, *([args.transfer] if args.transfer else [])):
        if not folder.is_dir():
            print(
                f"error: {folder} is not a folder (give a campaign's output folder)",
                file=sys.stderr,
            )
            return 2
    try:
        campaigns = load(args.text, args.code, (args.text_experiment, args.code_experiment))
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    first = None
    if args.transfer is not None:
        from studies.transfer.tables import first_lifetime

        first = first_lifetime(args.transfer)
    text = render(campaigns, first)
    if args.update is None:
        sys.stdout.write(text)
        return 0
    return write_block(args.update, text, BLOCK)


if __name__ == "__main__":
    sys.exit(main())
