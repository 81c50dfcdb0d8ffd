"""``lamarckctl inspect``: look at runs, generations, individuals, lineages and the best bodies.

Every command opens the store read-only, prints a table (or a tree) on stdout, and prints JSON
instead with ``--json``.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING, Any

import typer

from lamarckctl.cli.options import EXPERIMENT, JSON

if TYPE_CHECKING:
    from lamarckctl.store.api import Store
    from lamarckctl.store.records import IndividualRecord, RunRecord

__all__ = ["app"]

app = typer.Typer(
    help="Look at runs, individuals, lineages and the best bodies.", no_args_is_help=True
)


@contextmanager
def _store(ctx: typer.Context) -> Iterator[Store]:
    from lamarckctl.cli.main import db_path
    from lamarckctl.errors import StoreError
    from lamarckctl.store.api import Store

    path = db_path(ctx)
    if not path.exists():
        raise StoreError(
            f"no store at {path}; create one with `lamarckctl --db {path} init` "
            "(or `lamarckctl run ...`, which creates it)"
        )
    with Store.open(path, readonly=True) as store:
        yield store


def _num(value: float | None, digits: int = 4) -> str:
    return "-" if value is None else f"{value:.{digits}g}"


def _label(run: RunRecord) -> str:
    return f"{run.inheritance.value},{'novelty' if run.novelty else 'no-novelty'}"


def _table(columns: list[str], rows: list[list[str]], right: set[str] | None = None) -> None:
    from rich.table import Table

    from lamarckctl.cli.console import out

    table = Table(box=None, pad_edge=False)
    for col in columns:
        table.add_column(col, justify="right" if col in (right or set()) else "left")
    for row in rows:
        table.add_row(*row)
    out.print(table)


def _experiment_runs(store: Store, experiment: str | None) -> list[RunRecord]:
    if experiment is None:
        return store.list_runs()
    exp = store.get_experiment(int(experiment) if experiment.isdigit() else experiment)
    return store.list_runs(exp.id)


@app.command("runs")
def runs_cmd(ctx: typer.Context, experiment: str | None = EXPERIMENT, as_json: bool = JSON) -> None:
    """A table of runs: condition, seed, status, generation, best and mean fitness of P_g."""
    from lamarckctl.cli.console import print_json

    with _store(ctx) as store:
        rows: list[dict[str, Any]] = []
        generations: dict[int, int] = {}
        for r in _experiment_runs(store, experiment):
            if r.experiment_id not in generations:
                cfg = store.get_experiment(r.experiment_id).config
                generations[r.experiment_id] = int(cfg["evolution"]["generations"])
            stats = store.generation_stats(r.id)
            last = stats[-1] if stats else None
            rows.append(
                {
                    "run": r.id,
                    "experiment": r.experiment_id,
                    "condition": _label(r),
                    "seed": r.seed,
                    "status": r.status.value,
                    "generation": r.current_generation,
                    "generations": generations[r.experiment_id],
                    "best_fitness": None if last is None else last.max_fitness,
                    "mean_fitness": None if last is None else last.mean_fitness,
                }
            )
    if as_json:
        print_json(rows)
        return
    _table(
        ["run", "condition", "seed", "status", "generation", "best", "mean"],
        [
            [
                str(r["run"]),
                r["condition"],
                str(r["seed"]),
                r["status"],
                f"{'-' if r['generation'] is None else r['generation']}/{r['generations']}",
                _num(r["best_fitness"]),
                _num(r["mean_fitness"]),
            ]
            for r in rows
        ],
        right={"run", "seed", "generation", "best", "mean"},
    )


@app.command("run")
def run_cmd(
    ctx: typer.Context, run_id: int = typer.Argument(..., help="The run id."), as_json: bool = JSON
) -> None:
    """One run, generation by generation: mean and max fitness, novelty, parent distance."""
    from lamarckctl.cli.console import err, print_json

    with _store(ctx) as store:
        run = store.get_run(run_id)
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
    if as_json:
        print_json(
            {
                "run": run.id,
                "condition": _label(run),
                "seed": run.seed,
                "status": run.status.value,
                "generations": rows,
            }
        )
        return
    err.print(f"run {run.id}: {_label(run)}, seed {run.seed}, {run.status.value}", markup=False)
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


def _individual_dict(store: Store, ind: IndividualRecord) -> dict[str, Any]:
    history = store.query(
        "SELECT generation, rank, novelty, combined_fitness FROM population "
        "WHERE individual_id = :id ORDER BY generation",
        {"id": ind.id},
    )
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
        "novelty_history": [dict(zip(history.columns, row, strict=True)) for row in history.rows],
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
    }


@app.command("individual")
def individual_cmd(
    ctx: typer.Context,
    individual_id: int = typer.Argument(..., help="The individual id."),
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
    individual_id: int = typer.Argument(..., help="The individual id."),
    depth: int = typer.Option(50, "--depth", min=1, help="Generations of ancestors to show."),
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
    run_id: int | None = typer.Option(None, "--run", help="Only this run."),
    as_json: bool = JSON,
) -> None:
    """The best individual (highest locomotion fitness) of each run."""
    from lamarckctl.cli.console import print_json

    with _store(ctx) as store:
        runs = (
            [store.get_run(run_id)] if run_id is not None else _experiment_runs(store, experiment)
        )
        rows: list[dict[str, Any]] = []
        for r in runs:
            found = store.query(
                "SELECT id, birth_generation, n_hinges, fitness, initial_fitness FROM individual "
                "WHERE run_id = :run AND fitness IS NOT NULL ORDER BY fitness DESC, id LIMIT 1",
                {"run": r.id},
            )
            if not found.rows:
                continue
            ind, gen, hinges, fit, init = found.rows[0]
            rows.append(
                {
                    "run": r.id,
                    "condition": _label(r),
                    "seed": r.seed,
                    "individual": ind,
                    "generation": gen,
                    "hinges": hinges,
                    "fitness": fit,
                    "initial_fitness": init,
                }
            )
    if as_json:
        print_json(rows)
        return
    _table(
        ["run", "condition", "seed", "individual", "generation", "hinges", "fitness", "initial"],
        [
            [
                str(r["run"]),
                r["condition"],
                str(r["seed"]),
                str(r["individual"]),
                str(r["generation"]),
                str(r["hinges"]),
                _num(r["fitness"]),
                _num(r["initial_fitness"]),
            ]
            for r in rows
        ],
        right={"run", "seed", "individual", "generation", "hinges", "fitness", "initial"},
    )
