"""A small hand-made store: two runs (lamarck, darwin) of three generations each.

The family tree of each run (generation: individuals; ``x > y`` means x is y's donor)::

    0:  A  B  C  D(non-viable)
    1:  E = mutation(B)              B > E
        F = crossover(A, B)          A > F   (A is parent A and the donor)
        G = mutation(A)              A > G
    2:  H = crossover(E, F)          F > H   (parent B, F, is the donor)
        I = mutation(E)              E > I
        J = crossover(F, F)          F > J   (the same parent twice)

Every viable individual has start and final CMA states, a learning curve and best parameters.
A and I, and B and J, have the same body (genotype): each run holds two pairs of clones.
Used by the lineage tests, the docs-queries test and the CLI tests.
"""

from __future__ import annotations

import hashlib
import json
from dataclasses import dataclass

import numpy as np

from lamarckctl.learn.state import CmaState
from lamarckctl.store import (
    NewIndividual,
    NewParentLink,
    PopulationEntry,
    Store,
)

N_PARAMS = 6

# name: (generation, origin, [(parent, role, donor, ted, descriptor distance)], fitness)
TREE: dict[str, tuple[int, str, list[tuple[str, str, bool, int, float]], float]] = {
    "A": (0, "init", [], 1.0),
    "B": (0, "init", [], 2.0),
    "C": (0, "init", [], 0.5),
    "D": (0, "init", [], 0.0),
    "E": (1, "mutation", [("B", "mutation", True, 2, 0.10)], 2.5),
    "F": (
        1,
        "crossover",
        [("A", "crossover_a", True, 1, 0.05), ("B", "crossover_b", False, 3, 0.2)],
        1.5,
    ),
    "G": (1, "mutation", [("A", "mutation", True, 4, 0.30)], -0.2),
    "H": (
        2,
        "crossover",
        [("E", "crossover_a", False, 3, 0.25), ("F", "crossover_b", True, 2, 0.15)],
        3.0,
    ),
    "I": (2, "mutation", [("E", "mutation", True, 1, 0.05)], 2.0),
    "J": (
        2,
        "crossover",
        [("F", "crossover_a", True, 0, 0.0), ("F", "crossover_b", False, 0, 0.0)],
        1.6,
    ),
}
# P_g members, best first (mu = 4).
POPULATIONS = {
    0: ["B", "A", "C", "D"],
    1: ["E", "B", "F", "A"],
    2: ["H", "E", "I", "B"],
}


@dataclass(frozen=True)
class Family:
    """Ids of the built store: ``ids[run_id][name]`` is an individual id."""

    experiment_id: int
    run_ids: tuple[int, ...]
    ids: dict[int, dict[str, int]]


def genotype(name: str) -> str:
    """A canonical genotype JSON per name (every body distinct except D's trivial core)."""
    if name == "D":
        return '{"type":"core"}'
    rotation = 45 * (ord(name) - ord("A")) % 360
    hinge = {"children": [], "face": "front", "rotation": rotation, "type": "hinge"}
    return json.dumps({"children": [hinge], "type": "core"}, sort_keys=True, separators=(",", ":"))


def state(seed: int, generation: int) -> CmaState:
    """A small, valid CMA state that differs per individual (C = I + a tiny symmetric delta)."""
    rng = np.random.default_rng(seed)
    a = rng.normal(scale=1e-5, size=(N_PARAMS, N_PARAMS))
    return CmaState(
        mean=rng.normal(size=N_PARAMS),
        sigma=0.5 - 0.01 * generation,
        cov=np.eye(N_PARAMS) + a @ a.T,
        p_sigma=rng.normal(size=N_PARAMS),
        p_c=rng.normal(size=N_PARAMS),
        generation=generation,
        rng_state=np.random.default_rng(seed).bit_generator.state,
    )


def build_family(st: Store, name: str = "family") -> Family:
    """Write the family above into ``st`` for a lamarck and a darwin run."""
    from lamarckctl.store import LearningCurve

    exp = st.create_experiment(name, {"preset": "test", "evolution": {"mu": 4}})
    run_ids: list[int] = []
    all_ids: dict[int, dict[str, int]] = {}
    for k, inheritance in enumerate(("lamarck", "darwin")):
        run = st.create_run(exp.id, inheritance, False, seed=7)
        run_ids.append(run.id)
        ids: dict[str, int] = {}
        slots: dict[int, int] = {}
        for gen in sorted(POPULATIONS):
            for nm, (g, origin, links, fit) in TREE.items():
                if g != gen:
                    continue
                slot = slots.get(g, 0)
                slots[g] = slot + 1
                viable = nm != "D"
                seed = 100 * k + ord(nm)
                offset = 0.25 * k  # the darwin run is a little worse
                ids[nm] = st.add_individual(
                    NewIndividual(
                        run_id=run.id,
                        generation=g,
                        slot=slot,
                        origin=origin,
                        genotype=genotype(nm),
                        genotype_hash=hashlib.sha256(genotype(nm).encode()).hexdigest(),
                        n_modules=2 if viable else 1,
                        n_hinges=4 if viable else 0,
                        n_params=N_PARAMS if viable else 0,
                        descriptors=[(ord(nm) - 64) / 10 + j / 100 for j in range(8)],
                        viable=viable,
                        status="ok" if viable else "nonviable",
                        initial_fitness=(fit / 4 - offset) if viable else 0.0,
                        fitness=(fit - offset) if viable else 0.0,
                        contacts=3 if viable else None,
                        height_penalty=0.01 if viable else None,
                        wall_s=1.5,
                        parents=[NewParentLink(ids[p], r, d, t, dd) for p, r, d, t, dd in links],
                        start_state=state(seed, 0) if viable else None,
                        final_state=state(seed + 1, 3) if viable else None,
                        curve=LearningCurve(
                            best=np.array([fit / 2, fit * 0.8, fit]) - offset,
                            mean=np.array([fit / 4, fit / 2, fit * 0.7]) - offset,
                        )
                        if viable
                        else None,
                        best_params=np.linspace(-1, 1, N_PARAMS) * (ord(nm) - 64)
                        if viable
                        else None,
                    )
                )
            members = [PopulationEntry(ids[nm], rank) for rank, nm in enumerate(POPULATIONS[gen])]
            born = [i for nm, i in ids.items() if TREE[nm][0] == gen]
            st.commit_generation(run.id, gen, members, archive=born)
        all_ids[run.id] = ids
    return Family(exp.id, tuple(run_ids), all_ids)
