"""Who is born: the initial population and each generation's offspring (SPEC §1.4, §7).

A :class:`Plan` is everything evolution decides about a new individual before it lives: its key,
its body, how it was made, its parents and its donor. Plans are pure functions of the run seed
and the previous population, so a resumed run plans exactly the same individuals; every random
draw comes from :func:`lamarckctl.seeding.rng_for` with the individual's own stream name.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from lamarckctl.body.descriptors import descriptor_distance, descriptors
from lamarckctl.body.distance import tree_edit_distance
from lamarckctl.body.operators import crossover, mutate, random_tree
from lamarckctl.body.tree import Body
from lamarckctl.evolve.inheritance import choose_donor
from lamarckctl.evolve.selection import Contestant, Key, tournaments
from lamarckctl.origins import Origin, Role
from lamarckctl.seeding import Purpose, rng_for

__all__ = ["Origin", "Role", "ParentLink", "Plan", "initial_plans", "make_offspring"]


@dataclass(frozen=True)
class ParentLink:
    """One parent of an offspring.

    Attributes:
        parent: the parent's key.
        role: ``mutation`` (the single parent), ``crossover_a`` (gives the body) or
            ``crossover_b`` (gives the branch).
        donor: whether this parent is the child's inheritance donor (SPEC §6).
        tree_edit_distance: tree edit distance between parent and child bodies (SPEC §1.6).
        descriptor_distance: Euclidean distance between their descriptor vectors (SPEC §8).
    """

    parent: Key
    role: Role
    donor: bool
    tree_edit_distance: int
    descriptor_distance: float


@dataclass(frozen=True)
class Plan:
    """A new individual, decided and not yet evaluated.

    Attributes:
        key: its place in the run.
        origin: ``init``, ``mutation`` or ``crossover``.
        body: its body (within the limits; possibly non-viable).
        parents: its parent links (empty for the initial population).
        init_depth: the depth its random tree was drawn with (initial population only).
    """

    key: Key
    origin: Origin
    body: Body
    parents: tuple[ParentLink, ...] = ()
    init_depth: int | None = None

    @property
    def donor(self) -> Key | None:
        """The parent whose final learned state a Lamarckian child starts from."""
        for link in self.parents:
            if link.donor:
                return link.parent
        return None


def initial_plans(root_seed: int, depths: Sequence[int], per_depth: int) -> list[Plan]:
    """P0: ``per_depth`` random trees of each depth, in order (SPEC §1.4, §7 step 1).

    The paper's population is 10 trees of depth 2, then 10 of depth 3, then 10 of depth 4;
    slot i draws its tree from its own stream ``(seed, 0, i, INIT_BODY)``.
    """
    plans: list[Plan] = []
    for depth in depths:
        for _ in range(per_depth):
            slot = len(plans)
            body = random_tree(int(depth), rng_for(root_seed, 0, slot, Purpose.INIT_BODY))
            plans.append(Plan(Key(0, slot), Origin.INIT, body, (), int(depth)))
    return plans


def _link(parent: Key, body: Body, child: Body, role: Role, donor: bool) -> ParentLink:
    return ParentLink(
        parent=parent,
        role=role,
        donor=donor,
        tree_edit_distance=int(tree_edit_distance(body, child)),
        descriptor_distance=float(descriptor_distance(descriptors(body), descriptors(child))),
    )


def make_offspring(
    generation: int,
    population: Sequence[Contestant],
    bodies: Mapping[Key, Body],
    root_seed: int,
    n_mutation: int,
    n_crossover: int,
    tournament_size: int,
) -> list[Plan]:
    """O(g): the offspring of one generation (SPEC §7 step 2).

    ``n_mutation`` tournaments pick one parent each for the mutation offspring (slots
    0..n_mutation-1); ``2 × n_crossover`` further tournaments pick the crossover pairs, A then B
    (slots n_mutation.. onwards). All tournaments of a generation draw from the stream
    ``(seed, g, 0, SELECTION)``; each offspring's operator from ``(seed, g, slot, MUTATION)`` or
    ``(seed, g, slot, CROSSOVER)``.

    The donor of a mutation child is its parent; of a crossover child, the parent with the
    smaller tree edit distance to the child, parent A on a tie (SPEC §6).

    Args:
        generation: g >= 1.
        population: P(g-1) with the selection fitness it was ranked by.
        bodies: the body of every member of ``population``.
        root_seed: the run's seed.
        n_mutation: offspring by mutation.
        n_crossover: offspring by crossover (then mutation).
        tournament_size: contestants per tournament.

    Returns:
        The plans in slot order.
    """
    if generation < 1:
        raise ValueError(f"offspring are born in generation 1 or later, got {generation}")
    rng = rng_for(root_seed, generation, 0, Purpose.SELECTION)
    winners = tournaments(population, n_mutation + 2 * n_crossover, tournament_size, rng)
    plans: list[Plan] = []
    for slot in range(n_mutation):
        parent = winners[slot].key
        child = mutate(bodies[parent], rng_for(root_seed, generation, slot, Purpose.MUTATION))
        link = _link(parent, bodies[parent], child, Role.MUTATION, donor=True)
        plans.append(Plan(Key(generation, slot), Origin.MUTATION, child, (link,)))
    for j in range(n_crossover):
        slot = n_mutation + j
        a = winners[n_mutation + 2 * j].key
        b = winners[n_mutation + 2 * j + 1].key
        rng_x = rng_for(root_seed, generation, slot, Purpose.CROSSOVER)
        child = crossover(bodies[a], bodies[b], rng_x)
        a_is_donor = choose_donor(child, bodies[a], bodies[b]) == "a"
        links = (
            _link(a, bodies[a], child, Role.CROSSOVER_A, a_is_donor),
            _link(b, bodies[b], child, Role.CROSSOVER_B, not a_is_donor),
        )
        plans.append(Plan(Key(generation, slot), Origin.CROSSOVER, child, links))
    return plans
