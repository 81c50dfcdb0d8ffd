"""A synthetic experiment store with its ground truth, for the analysis and CLI tests.

Importable from every test directory (pytest puts ``tests/`` on ``sys.path`` for its
``conftest.py``); the fixtures ``store_truth`` and ``make_store`` are in ``tests/conftest.py``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

# lamarckctl first, numpy only inside build_store: tests/conftest.py imports this module, and
# lamarckctl must fix the floating-point kernels before numpy loads (lamarckctl.arithmetic), or
# the test process would compute with other kernels than the workers it spawns.
from lamarckctl.conditions import CONDITIONS


@dataclass
class StoreTruth:
    """What a synthetic store holds, computed while it was written (the tests' ground truth)."""

    path: Path
    experiment: str
    run_ids: dict[str, list[int]] = field(default_factory=dict)  # condition label -> runs
    final_mean: dict[int, float] = field(default_factory=dict)  # run -> mean fitness of P_G
    final_max: dict[int, float] = field(default_factory=dict)
    mean_fitness: dict[tuple[int, int], float] = field(default_factory=dict)  # (run, g)
    offspring: list[tuple[int, int, int, float, float, float]] = field(default_factory=list)
    unfinished_run: int | None = None
    viable_id: int | None = None  # an individual with a real body and best parameters


def build_store(
    path: Path,
    runs: int = 2,
    generations: int = 2,
    seed: int = 1,
    name: str = "synthetic",
    budget: int | None = None,
) -> StoreTruth:
    """Write a small but complete experiment: every condition, ``runs`` done runs each, plus one
    interrupted run of lamarck,novelty stopped after generation 1, with made-up fitness.

    The experiment's config is the ``test`` preset (mu = lambda = 6, 300 active steps) with
    ``generations`` generations (and ``learning.budget`` when given); bodies are the reference
    bodies with random parameters. A store that exists gets the experiment ``name`` added."""
    import numpy as np

    from lamarckctl.body import EXAMPLE_NAMES, example
    from lamarckctl.brain.layout import n_params as count_params
    from lamarckctl.store.api import Store
    from lamarckctl.store.records import NewIndividual, NewParentLink, PopulationEntry

    rng = np.random.default_rng(seed)
    bodies = [example(n) for n in EXAMPLE_NAMES]
    truth = StoreTruth(path=path, experiment=name)
    from lamarckctl.config import config_from_mapping

    keys: dict = {"evolution": {"generations": generations}}
    if budget is not None:
        keys["learning"] = {"budget": budget}
    config = config_from_mapping(keys, "test").to_dict()
    mu, lam = config["evolution"]["mu"], config["evolution"]["lambda"]
    store = Store.open(path, create=True)
    exp = store.create_experiment(name, config)

    def individual(run_id, gen, slot, parents, nonviable=False):
        body = bodies[int(rng.integers(len(bodies)))]
        desc = rng.uniform(0, 1, 8)
        if nonviable:
            return NewIndividual(
                run_id, gen, slot, "mutation" if parents else "init", body.to_json(), body.hash,
                body.n_modules, body.n_hinges, 0, desc, viable=False, status="nonviable",
                fitness=0.0, parents=parents,
            )  # fmt: skip
        n = count_params(body.n_hinges)
        init = float(rng.normal(0.1, 0.05))
        return NewIndividual(
            run_id, gen, slot, "mutation" if parents else "init", body.to_json(), body.hash,
            body.n_modules, body.n_hinges, n, desc, viable=True, initial_fitness=init,
            fitness=init + float(rng.uniform(0.1, 1.0)), parents=parents,
            best_params=rng.normal(0, 0.3, n),
        )  # fmt: skip

    def write_run(cond, r, stop_after=None):
        run = store.create_run(exp.id, cond.inheritance, cond.novelty, 100 + r)
        fitness = {}
        pop = []
        for slot in range(mu):
            ind = individual(run.id, 0, slot, (), nonviable=slot == mu - 1)
            fitness[store.add_individual(ind)] = ind.fitness
        pop = sorted(fitness, key=lambda i: (-fitness[i], i))[:mu]
        last = generations if stop_after is None else stop_after
        for gen in range(0, last + 1):
            if gen > 0:
                new = {}
                for slot in range(lam):
                    parent = pop[int(rng.integers(len(pop)))]
                    dist = float(rng.uniform(0, 0.5))
                    link = NewParentLink(parent, "mutation", True, 1, dist)
                    ind = individual(run.id, gen, slot, (link,), nonviable=slot == lam - 1)
                    iid = store.add_individual(ind)
                    new[iid] = ind.fitness
                    if ind.viable:
                        truth.offspring.append(
                            (iid, run.id, gen, ind.initial_fitness, ind.fitness, dist)
                        )
                        truth.viable_id = iid
                fitness.update(new)
                pop = sorted(pop + list(new), key=lambda i: (-fitness[i], i))[:mu]
            entries = [
                PopulationEntry(i, k, 0.5 if cond.novelty else None,
                                0.5 * fitness[i] if cond.novelty else None)
                for k, i in enumerate(pop)
            ]  # fmt: skip
            store.commit_generation(run.id, gen, entries)
            truth.mean_fitness[(run.id, gen)] = float(np.mean([fitness[i] for i in pop]))
        if stop_after is None:
            store.set_run_status(run.id, "done")
            truth.final_mean[run.id] = truth.mean_fitness[(run.id, generations)]
            truth.final_max[run.id] = float(max(fitness[i] for i in pop))
        else:
            # offspring of the generation in progress, whose boundary never got committed
            parent = pop[0]
            link = NewParentLink(parent, "mutation", True, 1, 0.1)
            store.add_individual(individual(run.id, last + 1, 0, (link,)))
            store.set_run_status(run.id, "interrupted")
            truth.unfinished_run = run.id
        return run.id

    for cond in CONDITIONS:
        truth.run_ids[cond.label] = [write_run(cond, r) for r in range(runs)]
    write_run(CONDITIONS[3], runs, stop_after=1)
    store.close()
    return truth
