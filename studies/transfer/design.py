"""The transfer study's design: its donors, its children, their starts and random streams (pure).

Everything here is a function of a :class:`Design` and a donor's index ``d`` (and a child's
index ``j``): every random draw comes from a stream named by (root seed, d, j, purpose) through
:func:`lamarckctl.seeding.rng_for` (SPEC §11), so a donor's rows do not depend on which worker
computes them, in which order, or on how many donors the campaign has.

- **Donors** (:func:`donor_body`): a random body of the initial population's kind (SPEC §1.4:
  depth 2, 3 or 4, uniformly, as P₀ holds ten of each), redrawn from the same stream until it is
  viable — a draw from P₀'s viable members.
- **Candidates** (:func:`candidates`): what the real operators breed from the donor —
  ``chains`` chains of ``chain_steps`` successive mutations (SPEC §1.5; every step of a chain is
  a candidate, so step k is k mutations away), and ``crossovers`` crossover children with a
  fresh P₀ body as parent B (the donor is parent A: the child is the donor's body with one of
  B's branches, then mutated). Non-viable candidates and repeats of a body are dropped.
- **Children** (:func:`choose_children`): one candidate per D stratum (``edges``), drawn
  uniformly among the candidates whose donor–child descriptor distance D falls in it, so that
  D spans its range evenly instead of crowding at the operators' median; an empty stratum takes
  a candidate of the nearest stratum that still has one.
- **Starts** (:func:`mapped_starts`): the donor's final distribution mapped by SPEC §6 (the
  text's Lamarckian start) and its best parameters mapped the same way (hinge path signature).
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from lamarckctl.body.descriptors import descriptor_distance, descriptors
from lamarckctl.body.distance import tree_edit_distance
from lamarckctl.body.operators import crossover, mutate, random_tree
from lamarckctl.body.tree import Body
from lamarckctl.brain.layout import BrainLayout
from lamarckctl.evolve.inheritance import correspondence, inherit_lamarck, mapped_vector
from lamarckctl.evolve.selection import Key
from lamarckctl.learn.loop import start_mean
from lamarckctl.learn.state import CmaState
from lamarckctl.seeding import Purpose, rng_for

__all__ = [
    "Design",
    "Candidate",
    "Child",
    "P0_DEPTHS",
    "donor_key",
    "child_key",
    "p0_body",
    "donor_body",
    "candidates",
    "stratum",
    "choose_children",
    "mapped_starts",
    "mapped_share",
    "random_start",
]

#: The depths of the initial population's random trees (SPEC §1.4), drawn uniformly.
P0_DEPTHS = (2, 3, 4)

#: The study's own stream purposes (the library's names stay the library's).
_DONOR = "transfer_donor"
_PARTNER = "transfer_partner"
_MUTATION = "transfer_mutation"
_CROSSOVER = "transfer_crossover"
_CHOICE = "transfer_choice"


@dataclass(frozen=True)
class Design:
    """The study's parameters: what a campaign is, and what its files must agree on.

    Attributes:
        root_seed: the root of every random stream.
        n_donors: donors 0..n_donors - 1.
        children: children per donor (one per stratum, cycling when there are more).
        edges: the upper edges of the D strata but the last (closed on the right).
        long_every: donor d also learns ``long_budget`` episodes when d % long_every == 0
            (0: no donor does).
        long_budget: the longer donor lifetime, in episodes.
        chains: mutation chains per donor.
        chain_steps: mutations per chain.
        crossovers: crossover candidates per donor.
        preset: the preset whose learning and episode settings donors and children use.
    """

    root_seed: int = 1
    n_donors: int = 40
    children: int = 4
    edges: tuple[float, ...] = (0.15, 0.3, 0.45)
    long_every: int = 3
    long_budget: int = 1000
    chains: int = 6
    chain_steps: int = 8
    crossovers: int = 4
    preset: str = "replication"

    def __post_init__(self) -> None:
        if self.root_seed < 0:
            raise ValueError(f"root_seed must be >= 0, got {self.root_seed}")
        if self.n_donors < 1 or self.children < 1:
            raise ValueError(
                f"n_donors and children must be >= 1, got {self.n_donors} and {self.children}"
            )
        if list(self.edges) != sorted(self.edges) or any(e <= 0 for e in self.edges):
            raise ValueError(f"edges must be positive and increasing, got {self.edges}")
        if self.long_every < 0 or self.long_budget < 1:
            raise ValueError(
                f"long_every must be >= 0 and long_budget >= 1, got {self.long_every} and "
                f"{self.long_budget}"
            )
        if self.chains < 0 or self.chain_steps < 1 or self.crossovers < 0:
            raise ValueError("chains and crossovers must be >= 0 and chain_steps >= 1")
        if self.chains * self.chain_steps + self.crossovers < self.children:
            raise ValueError("fewer candidates than children: raise chains or crossovers")

    @property
    def n_strata(self) -> int:
        """The number of D strata: one more than the edges."""
        return len(self.edges) + 1

    def is_long(self, d: int) -> bool:
        """Whether donor ``d`` also learns the longer lifetime."""
        return self.long_every > 0 and d % self.long_every == 0

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready mapping (the campaign's ``design.json``)."""
        out = dataclasses.asdict(self)
        out["edges"] = list(self.edges)
        return out

    @classmethod
    def from_json(cls, data: dict[str, Any]) -> Design:
        """The design of a ``design.json`` mapping."""
        data = dict(data)
        data["edges"] = tuple(float(e) for e in data["edges"])
        return cls(**data)

    def same_rows(self, other: Design) -> bool:
        """Whether two designs give the same rows for the donors both have (n_donors aside)."""
        mine = {k: v for k, v in self.to_json().items() if k != "n_donors"}
        theirs = {k: v for k, v in other.to_json().items() if k != "n_donors"}
        return json.dumps(mine, sort_keys=True) == json.dumps(theirs, sort_keys=True)


@dataclass(frozen=True)
class Candidate:
    """A body bred from the donor by the real operators, with how it was bred."""

    body: Body
    operator: Literal["mutation", "crossover"]
    steps: int  # mutations applied (a crossover child: 1, the crossover's own)
    chain: int  # the chain (or crossover) index


@dataclass(frozen=True)
class Child:
    """A chosen child: its candidate, its index and its distances to the donor."""

    index: int
    candidate: Candidate
    distance: float  # D: descriptor distance to the donor (SPEC §8)
    tree_distance: int  # tree edit distance to the donor (SPEC §1.6)
    stratum: int  # the stratum it was drawn for

    @property
    def body(self) -> Body:
        return self.candidate.body


def donor_key(d: int) -> Key:
    """The learning stream of donor ``d``: (d, 0). Its long lifetime uses the same stream."""
    return Key(d, 0)


def child_key(d: int, j: int) -> Key:
    """The stream of child ``j`` of donor ``d``: (d, 1 + j), shared by its three lifetimes."""
    return Key(d, 1 + j)


def p0_body(rng: np.random.Generator) -> Body:
    """A viable random body of the initial population's kind (SPEC §1.4), redrawn until viable."""
    while True:
        depth = P0_DEPTHS[int(rng.integers(len(P0_DEPTHS)))]
        body = random_tree(depth, rng)
        if body.viable:
            return body


def donor_body(design: Design, d: int) -> Body:
    """Donor ``d``'s body."""
    return p0_body(rng_for(design.root_seed, d, 0, _DONOR))


def candidates(design: Design, d: int, donor: Body) -> list[Candidate]:
    """The viable, distinct bodies the real operators breed from ``donor`` (see the module).

    Chains come first (chain 0 step 1, 2, ..., chain 1 ...), then the crossover children; a body
    equal to an earlier candidate is dropped, the donor's own body is kept (a clone is a child
    too: SPEC §1.5's mutation can give it back).
    """
    out: list[Candidate] = []
    seen: set[str] = set()

    def add(c: Candidate) -> None:
        if c.body.viable and c.body.hash not in seen:
            seen.add(c.body.hash)
            out.append(c)

    for c in range(design.chains):
        rng = rng_for(design.root_seed, d, c, _MUTATION)
        body = donor
        for k in range(1, design.chain_steps + 1):
            body = mutate(body, rng)
            add(Candidate(body, "mutation", k, c))
    for c in range(design.crossovers):
        partner = p0_body(rng_for(design.root_seed, d, c, _PARTNER))
        child = crossover(donor, partner, rng_for(design.root_seed, d, c, _CROSSOVER))
        add(Candidate(child, "crossover", 1, c))
    return out


def stratum(distance: float, edges: tuple[float, ...]) -> int:
    """The D stratum of ``distance``: 0 for D <= edges[0], ..., len(edges) above the last."""
    for s, edge in enumerate(edges):
        if distance <= edge:
            return s
    return len(edges)


def choose_children(design: Design, d: int, donor: Body) -> list[Child]:
    """Donor ``d``'s children: child j is drawn for stratum j mod n_strata (see the module).

    Raises:
        ValueError: fewer viable candidates than children (raise ``chains``).
    """
    pool = candidates(design, d, donor)
    if len(pool) < design.children:
        raise ValueError(
            f"donor {d} has {len(pool)} viable candidates for {design.children} children; "
            "raise chains or crossovers"
        )
    desc = descriptors(donor)
    dist = [descriptor_distance(desc, descriptors(c.body)) for c in pool]
    strata = [stratum(x, design.edges) for x in dist]
    rng = rng_for(design.root_seed, d, 0, _CHOICE)
    used: set[int] = set()
    chosen: list[Child] = []
    for j in range(design.children):
        want = j % design.n_strata
        # The wanted stratum, else the nearest with an unused candidate (the lower on ties).
        order = sorted(range(design.n_strata), key=lambda s: (abs(s - want), s))  # noqa: B023
        for s in order:
            free = [i for i in range(len(pool)) if strata[i] == s and i not in used]
            if free:
                i = free[int(rng.integers(len(free)))]
                break
        used.add(i)
        chosen.append(Child(j, pool[i], dist[i], tree_edit_distance(donor, pool[i].body), want))
    return chosen


def mapped_starts(
    child: Body, donor: Body, final: CmaState, best: np.ndarray, sigma0: float
) -> tuple[CmaState, np.ndarray]:
    """The text's Lamarckian start and the donor's best parameters, both mapped (SPEC §6).

    Returns:
        ``(start, best_mapped)``: the donor's final (mean, σ, C) mapped onto the child with the
        σ blend, and its best parameters mapped by the same correspondence (0 elsewhere).
    """
    start = inherit_lamarck(child, donor, final, sigma0=sigma0)
    return start, mapped_vector(child, donor, np.asarray(best, dtype=float))


def mapped_share(child: Body, donor: Body) -> float:
    """The share of the child's parameters that correspond to a donor parameter (SPEC §6)."""
    idx_c, _ = correspondence(child, donor)
    return float(len(idx_c)) / float(BrainLayout(child.n_hinges).n_params)


def random_start(design: Design, d: int, j: int, dim: int) -> np.ndarray:
    """Child ``j``'s U(−1, 1) start: the library's random start mean of its key (SPEC §5)."""
    key = child_key(d, j)
    return start_mean(dim, rng_for(design.root_seed, key.generation, key.slot, Purpose.START_MEAN))
