"""Covariances in the store: starts rebuilt bit for bit, factored finals, chains and pruning."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from store_bodies import body_fields, short_lifetime

from lamarckctl.body import example, mutate
from lamarckctl.brain.layout import BrainLayout
from lamarckctl.config import ExperimentConfig
from lamarckctl.errors import StoreError
from lamarckctl.evolve import inherit
from lamarckctl.learn.state import CmaState, default_state
from lamarckctl.store import NewIndividual, NewParentLink, PopulationEntry, Store
from lamarckctl.store import encoding as encmod
from lamarckctl.store.codecs import update_tolerance


class _Family:
    """A Lamarckian lineage A > B > C (one per generation), each learned for a short lifetime."""

    def __init__(self, store: Store, policy: str | None = None, codec: str | None = None) -> None:
        self.store = store
        config = ExperimentConfig().to_dict()
        if codec is not None:
            config["store"]["codec"] = codec
        exp = store.create_experiment("fam", config)
        self.run = store.create_run(exp.id, "lamarck", False, seed=1).id
        rng = np.random.default_rng(7)
        self.bodies = [example("gecko")]
        for _ in range(2):
            self.bodies.append(mutate(self.bodies[-1], rng))
        self.ids: list[int] = []
        self.used: list[tuple[CmaState, CmaState]] = []  # (start, final) each lifetime had
        for g, body in enumerate(self.bodies):
            n = BrainLayout(body.n_hinges).n_params
            if g == 0:
                start, links = default_state(n, 0.5), []
            else:
                donor = self.ids[-1]
                donor_final = store.get_cma_state(donor, "final")
                start = inherit(body, self.bodies[g - 1], donor_final, mode="lamarck")
                links = [NewParentLink(donor, "mutation", True, 1, 0.1)]
            final = short_lifetime(start, seed=g)
            self.used.append((start, final))
            self.ids.append(self._add(g, body, start, final, links))
            store.commit_generation(self.run, g, [PopulationEntry(self.ids[-1], rank=0)])
            if policy is not None:
                store.prune_covariances(self.run, policy)

    def _add(self, g, body, start, final, links) -> int:  # type: ignore[no-untyped-def]
        return self.store.add_individual(
            NewIndividual(
                run_id=self.run,
                generation=g,
                slot=0,
                origin="init" if g == 0 else "mutation",
                fitness=1.0,
                parents=links,
                start_state=start,
                final_state=final,
                **body_fields(body),
            )
        )

    def row(self, iid: int, phase: str) -> tuple:
        return self.store.query(
            "SELECT cov_codec, cov_bytes, cov_error FROM cma_state "
            "WHERE individual_id = :i AND phase = :p",
            {"i": iid, "p": phase},
        ).rows[0]


@pytest.fixture(scope="module")
def family():
    with Store.open(":memory:") as store:
        yield _Family(store)


def test_starts_are_rebuilt_exactly_and_not_stored(family):
    for iid, (start, _) in zip(family.ids, family.used, strict=True):
        back = family.store.get_cma_state(iid, "start")
        assert back.cov.tobytes() == start.cov.tobytes()
        assert back.mean.tobytes() == start.mean.tobytes() and back.sigma == start.sigma
    assert [family.row(i, "start") for i in family.ids] == [
        ("identity", 0, 0.0),
        ("inherited", 0, 0.0),
        ("inherited", 0, 0.0),
    ]


def test_finals_are_the_factored_update_through_the_whole_chain(family):
    for iid, (_, final) in zip(family.ids, family.used, strict=True):
        codec, size, err = family.row(iid, "final")
        back = family.store.get_cma_state(iid, "final")
        assert codec == "lowrank-f32"
        assert float(np.abs(back.cov - final.cov).max()) == err
        assert err <= update_tolerance(final.cov_update, final.cov) < 1e-11
        # 2 generations of 4 candidates and p_c: 10 float32 vectors (deflated a little).
        assert size < 10 * 4 * final.dim
        np.testing.assert_array_equal(back.cov, back.cov.T)
    # The last C really carries what A and B learned: its change from I is not just its own.
    own = family.used[2][1].cov_update
    assert (
        own is not None
        and family.used[2][0].cov.tobytes() != np.eye(own.vectors.shape[1]).tobytes()
    )


def test_a_start_the_store_cannot_rebuild_is_stored():
    with Store.open(":memory:") as store:
        fam = _Family(store)
        body = fam.bodies[2]
        start, final = fam.used[2]
        odd = dataclasses.replace(start, cov=start.cov * (1 + 1e-9))  # not what inherit gives
        iid = store.add_individual(
            NewIndividual(
                run_id=fam.run,
                generation=3,
                slot=0,
                origin="mutation",
                fitness=1.0,
                parents=[NewParentLink(fam.ids[1], "mutation", True, 1, 0.1)],
                start_state=odd,
                final_state=final,
                **body_fields(body),
            )
        )
        codec, size, err = fam.row(iid, "start")
        assert codec == "triu-q10-zlib" and size > 0
        back = store.get_cma_state(iid, "start")
        assert float(np.abs(back.cov - odd.cov).max()) == err
        # A factored final would be rebuilt on the start as stored, 10-bit rounding and all:
        # not within its 1e-12 bound, so the final is stored dense.
        assert err > 1e-11 and fam.row(iid, "final")[0] == "triu-q10-zlib"


def test_pruning_keeps_the_donors_a_kept_factored_final_is_rebuilt_from():
    with Store.open(":memory:") as store:
        fam = _Family(store, policy="none")  # P_g holds only the newest individual
        a, b, c = fam.ids
        # A and B left the population, but C's final is rebuilt from B's, and B's from A's.
        for iid in (a, b, c):
            assert fam.row(iid, "final")[1] > 0
            assert store.get_cma_state(iid, "final") is not None


def test_without_a_factored_chain_donors_are_pruned_and_starts_say_why():
    with Store.open(":memory:") as store:
        fam = _Family(store, policy="none", codec="triu-delta-f32-zlib")
        a, b, c = fam.ids
        assert [fam.row(i, "final")[0] for i in fam.ids] == ["triu-delta-f32-zlib"] * 3
        assert [fam.row(i, "start")[0] for i in fam.ids] == ["identity", "inherited", "inherited"]
        assert store.get_cma_state(c, "final") is not None
        with pytest.raises(StoreError, match="final covariance was pruned|was pruned"):
            store.get_cma_state(a, "final")
        with pytest.raises(StoreError) as exc:
            store.get_cma_state(c, "start")
        assert str(exc.value) == (
            f"the start covariance of individual {c} is rebuilt from the final covariance of "
            f"its donor {b}, which was pruned by the covariance retention setting; keep it "
            "with covariance = all"
        )
        assert store.get_cma_state(a, "start").cov.tobytes() == np.eye(1782).tobytes()


def test_a_chain_is_cut_when_it_grows_too_deep(monkeypatch):
    monkeypatch.setattr(encmod, "MAX_CHAIN_DEPTH", 2)
    with Store.open(":memory:") as store:
        fam = _Family(store)
        assert [fam.row(i, "final")[0] for i in fam.ids] == [
            "lowrank-f32",
            "lowrank-f32",
            "triu-q10-zlib",
        ]
        # The dense final is within the 10-bit bound, and C's children would start from it.
        _, final = fam.used[2]
        back = store.get_cma_state(fam.ids[2], "final")
        off = np.abs(final.cov - np.diag(np.diagonal(final.cov))).max()
        assert np.abs(back.cov - final.cov).max() <= 2.0**-10 * off
        np.testing.assert_array_equal(np.diagonal(back.cov), np.diagonal(final.cov))
