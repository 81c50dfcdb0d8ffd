"""``lamarckctl inspect``: look at experiments, runs, generations, individuals, lineages, bodies.

Every command opens the store read-only (a read-only copy will do), prints a table (or a tree)
on stdout, and prints JSON instead with ``--json``. ``runs`` and ``best`` show one experiment,
chosen by the rule every command follows (see ``--experiment``).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

import typer

from lamarckctl.cli import checks
from lamarckctl.cli.command import LamarckTyper
from lamarckctl.cli.options import EXPERIMENT, JSON

if TYPE_CHECKING:
    from lamarckctl.config import ExperimentConfig
    from lamarckctl.store.api import Store
    from lamarckctl.store.arithmetic import RunArithmetic
    from lamarckctl.store.glance import Glance
    from lamarckctl.store.records import ExperimentRecord, IndividualRecord, RunRecord

__all__ = ["app", "MAX_LINEAGE_DEPTH", "open_readonly"]

#: The most generations of ancestors ``inspect lineage`` walks (its tree is built recursively).
MAX_LINEAGE_DEPTH = 200

app = LamarckTyper(
    help="Look at experiments, runs, individuals, lineages and the best bodies.",
    no_args_is_help=True,
)


def _existing(ctx: typer.Context) -> Path:
    """The store file of ``--db``; a missing one is an error saying how to make one."""
    from lamarckctl.cli.options import db_path
    from lamarckctl.errors import NotFoundError

    path = db_path(ctx)
    if not path.exists():
        raise NotFoundError(
            f"no store at {path}; create one with `lamarckctl --db {path} init` "
            "(or `lamarckctl run ...`, which creates it)"
        )
    return path


@contextmanager
def open_readonly(ctx: typer.Context) -> Iterator[Store]:
    """The store of ``--db``, open read-only; a missing one is an error saying how to make one."""
    from lamarckctl.store.api import Store

    with Store.open(_existing(ctx), readonly=True) as store:
        yield store


@contextmanager
def _glance(ctx: typer.Context) -> Iterator[Glance]:
    """The store of ``--db`` for a glance at its experiments and runs: read with sqlite3 alone,
    without the import of SQLAlchemy and numpy that a Store costs (``inspect runs`` polls)."""
    from lamarckctl.store.glance import Glance

    with Glance(_existing(ctx)) as glance:
        yield glance


_store = open_readonly


def _num(value: float | None, digits: int = 4) -> str:
    return "-" if value is None else f"{value:.{digits}g}"


def _table(columns: list[str], rows: list[list[str]], right: set[str] | None = None) -> None:
    from lamarckctl.cli.console import print_table, table

    t = table(columns, right=right or ())
    for row in rows:
        t.add_row(*row)
    print_table(t)


def _experiment_runs(
    store: Store | Glance, experiment: str | None
) -> tuple[ExperimentRecord, list[RunRecord]]:
    """The experiment ``--experiment`` means (the one rule, said on stderr) and its runs; an
    experiment without runs is an error."""
    from lamarckctl.cli.data import experiment_of

    exp = experiment_of(store, experiment, require_runs=True)
    return exp, store.list_runs(exp.id)


@app.command("runs")
def runs_cmd(
    ctx: typer.Context,
    experiment: str | None = EXPERIMENT,
    every: bool = typer.Option(False, "--all", help="The runs of every experiment."),
    as_json: bool = JSON,
    watching: bool = typer.Option(
        False,
        "--watch",
        "-w",
        help="Keep the table on screen and refresh it in place until Ctrl-C (exit 130); "
        "into a pipe, print it again every interval.",
    ),
    interval: float = typer.Option(
        2.0,
        "--interval",
        help="Seconds between refreshes of --watch (0.2 to 3600).",
    ),
) -> None:
    """The runs of an experiment: status, generation, max and mean fitness of its last P_g.

    For an unfinished run also the generation in progress and how many of its individuals
    are committed; for a running one its driver's heartbeat age and an ETA at the pace of its
    latest lifetimes (the ETA the progress bars of `run` show). A running run whose driver is
    gone shows as dead (`resume` continues it). --watch refreshes the table in place.
    Tags show when a run has any. An experiment without runs is an error that says how to
    start one.
    """
    from lamarckctl.cli.console import err, print_json, print_table
    from lamarckctl.cli.data import read_config
    from lamarckctl.cli.runsview import WATCH_INTERVAL_S, dead_note, runs_rows, runs_table, watch
    from lamarckctl.errors import ConfigError, NotFoundError

    if not WATCH_INTERVAL_S[0] <= interval <= WATCH_INTERVAL_S[1]:
        raise ConfigError(
            f"--interval: must be between {WATCH_INTERVAL_S[0]:g} and {WATCH_INTERVAL_S[1]:g} "
            f"seconds, got {interval:g}"
        )
    if watching and as_json:
        raise ConfigError("give at most one of --watch and --json")
    if every and experiment is not None:
        raise ConfigError("use either --experiment or --all, not both")
    if every and watching:
        raise ConfigError("--watch follows one experiment; give --experiment instead of --all")
    with _glance(ctx) as store:
        if every:
            experiments = store.list_experiments()
            if not any(store.list_runs(e.id) for e in experiments):
                where = "no experiment" if not experiments else "no runs"
                raise NotFoundError(
                    f"{store.label} has {where}; start a run with "
                    "`lamarckctl run --inheritance darwin --preset test`"
                )
        else:
            experiments = [_experiment_runs(store, experiment)[0]]
        rows, dead = [], []
        for exp in experiments:
            more, gone = runs_rows(store, exp, read_config(ctx, exp))
            rows += more
            dead += gone
        if watching:
            watch(store, experiments[0], interval, read_config(ctx, experiments[0]))
            return
    if as_json:
        print_json(rows)
        return
    print_table(runs_table(rows))
    for r in dead:
        err.print(dead_note(r), markup=False)


@app.command("experiments")
def experiments_cmd(ctx: typer.Context, as_json: bool = JSON) -> None:
    """The experiments of the store: name, id, preset and scale, runs by status, created.

    The default of --experiment (the newest) is marked with *; tags and notes show when an
    experiment has any.
    """
    from lamarckctl.cli.console import err, print_json
    from lamarckctl.cli.data import read_config
    from lamarckctl.errors import NotFoundError

    with _store(ctx) as store:
        counts = store.run_counts()
        experiments = store.list_experiments()
    if not experiments:
        raise NotFoundError(
            f"{store.label} has no experiment; add one with `lamarckctl init --preset test`"
        )
    rows: list[dict[str, Any]] = []
    for i, e in enumerate(experiments):
        config = read_config(ctx, e)
        rows.append(
            {
                "id": e.id,
                "name": e.name,
                "preset": _preset_of(config),
                "scale": _scale(config),
                "runs": dict(sorted(counts.get(e.id, {}).items())),
                "created": e.created_at.strftime("%Y-%m-%d %H:%M UTC"),
                "default": i == len(experiments) - 1,
                "tags": list(e.tags),
                "note": e.note,
            }
        )
    if as_json:
        print_json(rows)
        return
    tagged = any(r["tags"] for r in rows)
    noted = any(r["note"] for r in rows)
    _table(
        [
            "id",
            "name",
            "preset",
            "scale",
            "runs",
            "created",
            *(["tags"] if tagged else []),
            *(["note"] if noted else []),
        ],  # fmt: skip
        [
            [
                str(r["id"]) + (" *" if r["default"] else ""),
                r["name"],
                r["preset"],
                r["scale"],
                ", ".join(f"{n} {st}" for st, n in r["runs"].items()) or "none",
                r["created"],
                *([", ".join(r["tags"]) or "-"] if tagged else []),
                *([r["note"] or "-"] if noted else []),
            ]
            for r in rows
        ],
        right={"id"},
    )
    err.print(
        "* the default of --experiment (the newest); choose another by name or id", markup=False
    )


def _preset_of(cfg: ExperimentConfig) -> str:
    """The preset whose config this is (workers aside), or ``custom``."""
    from lamarckctl.config import load_config
    from lamarckctl.driver.setup import same_science
    from lamarckctl.presets import PRESET_HELP

    for name in PRESET_HELP:
        if same_science(cfg, load_config(None, name)):
            return name
    return "custom"


def _scale(cfg: ExperimentConfig) -> str:
    """μ+λ, generations, and a lifetime's budget and episode length, in one short phrase."""
    ev, ep = cfg.evolution, cfg.episode
    return (
        f"{ev.mu}+{ev.lambda_}, {ev.generations} gen, {cfg.learning.budget} episodes of "
        f"{ep.settle_steps}+{ep.active_steps} steps"
    )


@app.command("run")
def run_cmd(
    ctx: typer.Context,
    run_id: int = typer.Argument(..., metavar="RUN", help="The run id.", callback=checks.store_id),
    as_json: bool = JSON,
) -> None:
    """One run, generation by generation: mean and max fitness, novelty, parent distance."""
    from lamarckctl.cli.console import err, print_json

    with _store(ctx) as store:
        run = store.get_run(run_id)
        exp = store.get_experiment(run.experiment_id)
        rows: list[dict[str, Any]] = []
        for st in store.generation_stats(run_id):
            pop = store.population(run_id, st.generation)
            nov = [e.novelty for e in pop if e.novelty is not None]
            rows.append(
                {
                    "generation": st.generation,
                    "size": st.size,
                    "mean_fitness": st.mean_fitness,
                    "max_fitness": st.max_fitness,
                    "mean_novelty": sum(nov) / len(nov) if nov else None,
                    "mean_parent_distance": st.mean_parent_distance,
                    "best_individual": pop[0].individual_id if pop else None,
                }
            )
        arith = store.run_arithmetic(run_id)
    arithmetic = {
        "fingerprint": arith.fingerprint,
        "summary": arith.summary,
        "mixed": arith.mixed,
        "unrecorded_lifetimes": arith.unrecorded,
        "workers": [
            {
                "kind": w.kind,
                "host": w.host,
                "fingerprint": w.fingerprint,
                "lifetimes": w.lifetimes,
                "first_at": w.first_at.isoformat(),
            }
            for w in arith.workers
        ],
    }
    if as_json:
        print_json(
            {
                "run": run.id,
                "experiment": exp.name,
                "experiment_id": exp.id,
                "condition": run.condition.label,
                "seed": run.seed,
                "status": run.status.value,
                "arithmetic": arithmetic,
                "tags": list(run.tags),
                "note": run.note,
                "message": run.message,
                "extended_to": run.generations,
                "generations": rows,
            }
        )
        return
    tags = f", tags {', '.join(run.tags)}" if run.tags else ""
    extended = f", extended to {run.generations} generations" if run.generations else ""
    err.print(
        f"run {run.id} of experiment {exp.name!r}: {run.condition.label}, seed {run.seed}, "
        f"{run.status.value}{extended}{tags}",
        markup=False,
    )
    for line in _arithmetic_lines(arith):
        err.print(line, markup=False)
    from lamarckctl.store.runrecords import IMPORTED

    if (run.message or "").startswith(IMPORTED):
        err.print(run.message, markup=False)
    if run.note:
        err.print(f"note: {run.note}", markup=False)
    _table(
        ["generation", "size", "mean", "max", "novelty", "parent dist", "best id"],
        [
            [
                str(r["generation"]),
                str(r["size"]),
                _num(r["mean_fitness"]),
                _num(r["max_fitness"]),
                _num(r["mean_novelty"]),
                _num(r["mean_parent_distance"]),
                "-" if r["best_individual"] is None else str(r["best_individual"]),
            ]
            for r in rows
        ],
        right={"generation", "size", "mean", "max", "novelty", "parent dist", "best id"},
    )


def _arithmetic_lines(arith: RunArithmetic) -> list[str]:
    """What ``inspect run`` says of the run's arithmetic: its own, a mix, who computed what."""
    if arith.fingerprint is None:
        return ["arithmetic: not on record (stored before lamarckctl kept it)"]
    lines = [f"arithmetic: {arith.summary or arith.fingerprint}"]
    if arith.mixed:
        others = [k for k in arith.fingerprints if k != arith.fingerprint]
        lines.append(
            f"arithmetic mixed: also computed with {', '.join(others) or 'another arithmetic'} "
            "(let in with --allow-mixed-arithmetic): its lifetimes do not all reproduce on one "
            "machine"
        )
    for w in arith.workers:
        what = f", {w.lifetimes} lifetime(s)" if w.kind == "worker" else ""
        lines.append(f"  {w.kind} on {w.host}: {w.fingerprint}{what}")
    if arith.unrecorded:
        lines.append(f"  {arith.unrecorded} lifetime(s) stored before the arithmetic was kept")
    return lines


def _individual_dict(store: Store, ind: IndividualRecord) -> dict[str, Any]:
    return {
        "id": ind.id,
        "run": ind.run_id,
        "generation": ind.generation,
        "slot": ind.slot,
        "origin": ind.origin.value,
        "status": ind.status.value,
        "reason": ind.reason,
        "viable": ind.viable,
        "modules": ind.n_modules,
        "hinges": ind.n_hinges,
        "params": ind.n_params,
        "initial_fitness": ind.initial_fitness,
        "fitness": ind.fitness,
        "contacts": ind.contacts,
        "height_penalty": ind.height_penalty,
        "wall_s": ind.wall_s,
        "descriptors": ind.descriptor_dict(),
        "genotype_hash": ind.genotype_hash,
        "novelty_history": [
            {
                "generation": m.generation,
                "rank": m.rank,
                "novelty": m.novelty,
                "combined_fitness": m.combined_fitness,
            }
            for m in store.memberships(ind.id)
        ],
        "parents": [
            {
                "id": p.parent_id,
                "role": p.role.value,
                "donor": p.donor,
                "tree_edit_distance": p.tree_edit_distance,
                "descriptor_distance": p.descriptor_distance,
            }
            for p in store.parents(ind.id)
        ],
        "children": [c.child_id for c in store.children(ind.id)],
        "cma": _cma_rows(store, ind.id),
    }


def _cma_rows(store: Store, individual_id: int) -> list[dict[str, Any]]:
    """Where learning started and ended: σ, and how the store keeps C (nothing is decoded)."""
    return [
        {
            "phase": c.phase.value,
            "sigma": c.sigma,
            "generation": c.generation,
            "codec": c.codec,
            "kept": c.stored or c.rebuilt,
            "stored_bytes": c.stored_bytes,
            "error": c.error,
        }
        for c in store.cma_storage(individual_id)
    ]


def _cma_line(c: dict[str, Any]) -> str:
    how = {
        "identity": "C = I, rebuilt (nothing stored)",
        "inherited": "C = the donor's final C mapped, rebuilt (nothing stored)",
    }.get(c["codec"])
    if how is None:
        err = "" if c["error"] is None else f", read back within {c['error']:.1e}"
        kept = f"{c['stored_bytes'] / 1e3:,.0f} kB{err}" if c["kept"] else "pruned"
        how = f"C as {c['codec']}, {kept}"
    return (
        f"cma {c['phase']:<7} σ {_num(c['sigma'])} after {c['generation']} CMA generations, {how}"
    )


@app.command("individual")
def individual_cmd(
    ctx: typer.Context,
    individual_id: int = typer.Argument(
        ..., metavar="ID", help="The individual id.", callback=checks.store_id
    ),
    genotype: bool = typer.Option(False, "--genotype", help="Print only its body as JSON."),
    as_json: bool = JSON,
) -> None:
    """One individual: body summary, fitness, novelty per generation, parents and donor."""
    from lamarckctl.cli.console import out, print_json

    with _store(ctx) as store:
        ind = store.get_individual(individual_id)
        if genotype:
            print_json(ind.genotype_dict())
            return
        info = _individual_dict(store, ind)
    if as_json:
        print_json(info)
        return
    lines = [
        f"individual {info['id']}  run {info['run']}, generation {info['generation']}, "
        f"slot {info['slot']}, {info['origin']}",
        f"status      {info['status']}" + (f" ({info['reason']})" if info["reason"] else ""),
        f"body        {info['modules']} modules, {info['hinges']} hinges, "
        f"{'viable' if info['viable'] else 'non-viable'}, {info['params']} controller parameters",
        f"fitness     {_num(info['fitness'])} (initial {_num(info['initial_fitness'])}), "
        f"contacts {info['contacts'] if info['contacts'] is not None else '-'}, "
        f"height penalty {_num(info['height_penalty'])}",
        "descriptors " + ", ".join(f"{k} {v:.3f}" for k, v in info["descriptors"].items()),
    ]
    for p in info["parents"]:
        lines.append(
            f"parent      {p['id']} ({p['role']}{', donor' if p['donor'] else ''}): "
            f"tree distance {p['tree_edit_distance']}, "
            f"descriptor distance {_num(p['descriptor_distance'], 3)}"
        )
    for h in info["novelty_history"]:
        lines.append(
            f"in P_{h['generation']:<8} rank {h['rank']}, novelty {_num(h['novelty'])}, "
            f"combined {_num(h['combined_fitness'])}"
        )
    lines.extend(_cma_line(c) for c in info["cma"])
    lines.append(f"children    {len(info['children'])}")
    for line in lines:
        out.print(line, markup=False)


def _lineage_tree(store: Store, ind_id: int, depth: int, seen: set[int]) -> dict[str, Any]:
    ind = store.get_individual(ind_id)
    node: dict[str, Any] = {
        "id": ind.id,
        "generation": ind.generation,
        "origin": ind.origin.value,
        "fitness": ind.fitness,
        "parents": [],
    }
    if depth <= 0 or ind.id in seen:
        return node
    seen = seen | {ind.id}
    for link in store.parents(ind.id):
        sub = _lineage_tree(store, link.parent_id, depth - 1, seen)
        sub["role"] = link.role.value
        sub["donor"] = link.donor
        node["parents"].append(sub)
    return node


@app.command("lineage")
def lineage_cmd(
    ctx: typer.Context,
    individual_id: int = typer.Argument(
        ..., metavar="ID", help="The individual id.", callback=checks.store_id
    ),
    depth: int = typer.Option(
        50,
        "--depth",
        help=f"Generations of ancestors to show (at most {MAX_LINEAGE_DEPTH}).",
        callback=checks.bounded(1, MAX_LINEAGE_DEPTH, "generations"),
    ),
    as_json: bool = JSON,
) -> None:
    """The ancestor tree of an individual, with roles, donors and fitness."""
    from rich.tree import Tree

    from lamarckctl.cli.console import out, print_json

    with _store(ctx) as store:
        tree = _lineage_tree(store, individual_id, depth, set())
    if as_json:
        print_json(tree)
        return

    def text(n: dict[str, Any]) -> str:
        role = f"{n['role']}{', donor' if n.get('donor') else ''}: " if "role" in n else ""
        return f"{role}{n['id']} (g{n['generation']}, {n['origin']}, fitness {_num(n['fitness'])})"

    def grow(branch: Tree, n: dict[str, Any]) -> None:
        for p in n["parents"]:
            grow(branch.add(text(p), highlight=False), p)

    root = Tree(text(tree), highlight=False)
    grow(root, tree)
    out.print(root)


@app.command("best")
def best_cmd(
    ctx: typer.Context,
    experiment: str | None = EXPERIMENT,
    run_id: int | None = typer.Option(
        None, "--run", help="Only this run.", callback=checks.store_id, show_default=False
    ),
    include_nonviable: bool = typer.Option(
        False,
        "--include-nonviable",
        help="Rank every individual by its recorded fitness, non-viable bodies (fitness 0, "
        "never simulated) included, and show which are viable.",
    ),
    as_json: bool = JSON,
) -> None:
    """The best individual of each run: the viable, learned one of highest locomotion fitness.

    A non-viable body (fewer than 4 hinges) is recorded with fitness 0 but never simulated, so
    it is not a best, even where every learned body scored below 0; --include-nonviable ranks
    it by that 0 and marks it. A run with no learned individual yet is said on stderr.
    """
    from lamarckctl.cli.console import err, print_json

    with _store(ctx) as store:
        if run_id is not None:
            runs = [store.get_run(run_id)]
            exp = store.get_experiment(runs[0].experiment_id)
        else:
            exp, runs = _experiment_runs(store, experiment)
        rows: list[dict[str, Any]] = []
        none: list[int] = []
        for r in runs:
            best = store.best_individual(r.id, include_nonviable=include_nonviable)
            if best is None:
                none.append(r.id)
                continue
            rows.append(
                {
                    "run": r.id,
                    "experiment": exp.name,
                    "condition": r.condition.label,
                    "seed": r.seed,
                    "individual": best.id,
                    "generation": best.generation,
                    "hinges": best.n_hinges,
                    "viable": best.viable,
                    "status": best.status.value,
                    "fitness": best.fitness,
                    "initial_fitness": best.initial_fitness,
                }
            )
    if as_json:
        print_json(rows)
    else:
        flag = ["viable"] if include_nonviable else []
        _table(
            ["run", "experiment", "condition", "seed", "individual", "generation", "hinges",
             *flag, "fitness", "initial"],
            [
                [
                    str(r["run"]),
                    r["experiment"],
                    r["condition"],
                    str(r["seed"]),
                    str(r["individual"]),
                    str(r["generation"]),
                    str(r["hinges"]),
                    *(["yes" if r["viable"] else "no"] if flag else []),
                    _num(r["fitness"]),
                    _num(r["initial_fitness"]),
                ]
                for r in rows
            ],
            right={"run", "seed", "individual", "generation", "hinges", "fitness", "initial"},
        )  # fmt: skip
    for run in none:
        what = "individual with a fitness" if include_nonviable else "learned individual"
        err.print(f"run {run}: no {what} yet", markup=False)
