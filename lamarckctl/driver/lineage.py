"""The first candidates of a run's individuals, derived from the store (SPEC §11, §12.1).

Under ``learning.first_candidate = "lineage"`` an offspring's first controller is its donor's
first candidate (Darwinian) or best parameters (Lamarckian), adapted
(:mod:`lamarckctl.evolve.lineage`). First candidates are not stored: each is a function of the
run seed, the individual's key and body, and its donor's — the donor's best parameters are in
the store, and its first candidate follows the same way from *its* donor, back to generation 0
or to a donor that never learned. :class:`Lineage` walks that chain through the store (each
vector computed once per driver and kept), so a resumed run hands on exactly the vectors an
uninterrupted one did, and a crossover child's vector comes from its donor (the closer parent,
SPEC §6) like its inheritance.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lamarckctl.body.tree import Body
from lamarckctl.config import ExperimentConfig
from lamarckctl.evolve import Key, Plan, transfer_weight
from lamarckctl.evolve.lineage import first_candidate
from lamarckctl.seeding import Purpose, rng_for
from lamarckctl.store.api import Store
from lamarckctl.store.records import IndividualRecord, IndividualStatus

__all__ = ["Lineage"]


@dataclass(frozen=True)
class _Link:
    """An individual whose first candidate is wanted: body, key, donor and distance to it."""

    body: Body
    key: Key
    donor: IndividualRecord | None
    distance: float | None


class Lineage:
    """First candidates of one run's individuals, read from the store as far as needed.

    Args:
        store: the run's store.
        seed: the run's root seed.
        inheritance: the run's inheritance mode.
        config: the experiment's config.
    """

    def __init__(self, store: Store, seed: int, inheritance: str, config: ExperimentConfig):
        self._store = store
        self._seed = seed
        self._mode = inheritance
        self._config = config
        self._memo: dict[int, np.ndarray | None] = {}  # individual id -> its first candidate

    def for_plan(self, plan: Plan, donor: IndividualRecord | None) -> np.ndarray:
        """The first candidate of a planned individual (its donor's record, if it has one)."""
        distance = next((link.descriptor_distance for link in plan.parents if link.donor), None)
        return self._derive(_Link(plan.body, plan.key, donor, distance))

    def of(self, rec: IndividualRecord) -> np.ndarray | None:
        """The first candidate of a stored individual; None for a body that never learned."""
        if rec.id in self._memo:
            return self._memo[rec.id]
        # Walk up to the nearest ancestor whose vector is known or needs no donor's, then
        # derive downwards (no recursion: a lineage is as long as the run).
        chain: list[IndividualRecord] = []
        cur: IndividualRecord | None = rec
        while cur is not None and cur.id not in self._memo:
            chain.append(cur)
            cur = self._needs(cur)
        for r in reversed(chain):
            self._memo[r.id] = self._derive(self._link(r)) if r.viable else None
        return self._memo[rec.id]

    # -- internals ----------------------------------------------------------------------------
    def _uses_best(self, donor: IndividualRecord, distance: float | None) -> bool:
        """Whether a child of ``donor`` starts from the donor's best parameters (Lamarckian)."""
        if self._mode == "darwin" or donor.status is not IndividualStatus.OK or not donor.viable:
            return False
        modes = self._config.inheritance
        w = transfer_weight(self._mode, distance, threshold=modes.threshold, scale=modes.scale)
        return w > 0.0

    def _needs(self, rec: IndividualRecord) -> IndividualRecord | None:
        """The donor whose first candidate ``rec``'s derivation reads, if any."""
        if not rec.viable or rec.generation == 0:
            return None
        link = self._link(rec)
        if link.donor is None or not link.donor.viable:
            return None
        return None if self._uses_best(link.donor, link.distance) else link.donor

    def _link(self, rec: IndividualRecord) -> _Link:
        body = Body.from_json(rec.genotype)
        key = Key(rec.generation, rec.slot)
        links = [p for p in self._store.parents(rec.id) if p.donor]
        if not links:
            return _Link(body, key, None, None)
        donor = self._store.get_individual(links[0].parent_id)
        return _Link(body, key, donor, links[0].descriptor_distance)

    def _derive(self, link: _Link) -> np.ndarray:
        rng = rng_for(self._seed, link.key.generation, link.key.slot, Purpose.FIRST_CANDIDATE)
        donor = link.donor
        source: np.ndarray | None = None
        if donor is not None and donor.viable:
            if self._uses_best(donor, link.distance):
                source = self._store.best_params(donor.id)
            else:
                source = self.of(donor)
        jv = self._config.episode.joint_velocity_inputs
        return first_candidate(
            link.body,
            rng,
            None if donor is None or source is None else Body.from_json(donor.genotype),
            source,
            joint_velocity_inputs=jv,
            rule=self._config.inheritance.correspondence,
        )
