"""States encoded outside the store (a worker's final, the driver's start) are the store's bytes.

The same Lamarckian lineage is written twice: once with dense states, which the store encodes,
and once with the rows a worker and the driver encode (``Store.final_state_factored``,
``inherited_chain``, ``encode_final_state``, ``state_row``). Every ``cma_state`` column must
be equal.
"""

from __future__ import annotations

import dataclasses
import pickle

import numpy as np
import pytest
from store_bodies import body_fields, short_lifetime

from lamarckctl.body import example, mutate
from lamarckctl.brain.layout import BrainLayout
from lamarckctl.config import EpisodeSettings, ExperimentConfig
from lamarckctl.errors import StoreError
from lamarckctl.evolve import inherit
from lamarckctl.evolve.inheritance import correspondence
from lamarckctl.learn.state import CmaState, default_state
from lamarckctl.store import NewIndividual, NewParentLink, PopulationEntry, Store
from lamarckctl.store import encoding as encmod
from lamarckctl.store.codecs import IDENTITY_CODEC, INHERITED_CODEC
from lamarckctl.store.encoding import PackedChain, inherited_chain, state_row
from lamarckctl.workers.lifetime import encode_final_state
from lamarckctl.workers.tasks import Encoding

JV = EpisodeSettings().joint_velocity_inputs
_COLUMNS = (
    "phase, dim, sigma, generation, dtype, mean, p_sigma, p_c, cov_codec, cov, cov_bytes, "
    "cov_error, rng_state"
)


def _lineage(
    store: Store, codec: str, lived: list[tuple[CmaState, CmaState]] | None = None
) -> tuple[list[tuple], list[tuple[CmaState, CmaState]], list[PackedChain | None]]:
    """A > B > C > D, each learned briefly: (every cma_state row, (start, final) each had, the
    chains handed to the worker).

    Without ``lived`` the states are handed to the store dense, as before; with it (what the
    dense lineage lived: the same lifetimes, since a lifetime depends on its start alone), the
    rows are encoded the way the driver and the worker do now.
    """
    encoded = lived is not None
    config = ExperimentConfig().to_dict()
    config["store"]["codec"] = codec
    run = store.create_run(store.create_experiment("fam", config).id, "lamarck", False, 1).id
    rng = np.random.default_rng(7)
    bodies = [example("gecko")]
    for _ in range(3):
        bodies.append(mutate(bodies[-1], rng))
    ids: list[int] = []
    used: list[tuple[CmaState, CmaState]] = []
    chains: list[PackedChain | None] = []
    rng_state = dict(np.random.default_rng(0).bit_generator.state)
    for g, body in enumerate(bodies):
        n = BrainLayout(body.n_hinges).n_params
        links = [] if g == 0 else [NewParentLink(ids[-1], "mutation", True, 1, 0.1)]
        chain = None
        if g == 0:
            start = default_state(n, 0.5)
        elif not encoded:  # what the driver handed over before: the donor's final, mapped
            start = inherit(body, bodies[g - 1], store.get_cma_state(ids[-1]), mode="lamarck")
        else:
            donor_final = store.final_state_factored(ids[-1])
            assert donor_final is not None
            state, factored = donor_final
            start = inherit(body, bodies[g - 1], state, mode="lamarck")
            idx_c, idx_d = correspondence(body, bodies[g - 1], joint_velocity_inputs=JV)
            chain = PackedChain.pack(inherited_chain(factored, start.cov, idx_c, idx_d), start.cov)
            chain = pickle.loads(pickle.dumps(chain))  # as it travels to a worker
        start = dataclasses.replace(start, rng_state=rng_state)
        if lived is None:
            final = short_lifetime(start, seed=g, popsize=4, generations=2)
        else:
            assert start.cov.tobytes() == lived[g][0].cov.tobytes()  # the start handed over
            assert start.mean.tobytes() == lived[g][0].mean.tobytes()
            final = lived[g][1]
        used.append((start, final))
        chains.append(chain)
        states: dict = dict(start_state=start, final_state=final)
        if encoded:
            start_codec = IDENTITY_CODEC if g == 0 else INHERITED_CODEC
            states = dict(
                start_row=state_row(start, "start", start_codec, None, 0.0),
                final_row=encode_final_state(Encoding(codec, chain), start, final),
            )
        ids.append(
            store.add_individual(
                NewIndividual(
                    run_id=run,
                    generation=g,
                    slot=0,
                    origin="init" if g == 0 else "mutation",
                    fitness=1.0,
                    parents=links,
                    **states,
                    **body_fields(body),
                )
            )
        )
        store.commit_generation(run, g, [PopulationEntry(ids[-1], rank=0)])
    rows = [
        tuple(r)
        for i in ids
        for r in store.query(
            f"SELECT {_COLUMNS} FROM cma_state WHERE individual_id = :i ORDER BY phase DESC",
            {"i": i},
        ).rows
    ]
    return rows, used, chains


@pytest.mark.parametrize(
    ("codec", "depth", "rows", "finals"),
    [
        # The chain is cut after B: C's final is dense, so D starts from a whole matrix (which
        # is D's start C itself and stays out of the task), and D's final is factored on it.
        ("compact", 2, None, ["lowrank-f32", "lowrank-f32", "triu-q10-zlib", "lowrank-f32"]),
        # Factored finals all along: the chain's vectors travel to the worker.
        pytest.param("compact", None, None, ["lowrank-f32"] * 4, marks=pytest.mark.slow),
        # No factored chain allowed: every final dense.
        pytest.param("compact", None, 0.0, ["triu-q10-zlib"] * 4, marks=pytest.mark.slow),
        pytest.param(
            "triu-delta-f32-zlib", None, None, ["triu-delta-f32-zlib"] * 4, marks=pytest.mark.slow
        ),
    ],
)
def test_encoded_rows_are_the_rows_the_store_writes(monkeypatch, codec, depth, rows, finals):
    if depth is not None:
        monkeypatch.setattr(encmod, "MAX_CHAIN_DEPTH", depth)
    if rows is not None:
        monkeypatch.setattr(encmod, "MAX_CHAIN_ROWS_PER_DIM", rows)
    with Store.open(":memory:") as dense, Store.open(":memory:") as light:
        expected, lived, _ = _lineage(dense, codec)
        got, _, chains = _lineage(light, codec, lived)
    assert [r[8] for r in expected if r[0] == "final"] == finals
    assert [r[8] for r in expected if r[0] == "start"] == ["identity"] + ["inherited"] * 3
    assert len(got) == len(expected) == 8
    for mine, theirs in zip(got, expected, strict=True):
        assert mine == theirs
    if depth == 2:
        d = chains[3]
        assert d is not None and d.base is None and d.vectors.shape[0] == 0
        b = chains[1]  # B starts from A's factored final: A's vectors travel
        assert b is not None and b.base is not None and b.vectors.shape[0] == 10


def test_an_encoded_row_must_fit_the_individual():
    with Store.open(":memory:") as store:
        config = ExperimentConfig().to_dict()
        run = store.create_run(store.create_experiment("e", config).id, "darwin", False, 1).id
        body = example("gecko")
        n = BrainLayout(body.n_hinges).n_params
        row = state_row(default_state(n + 1), "start", IDENTITY_CODEC, None, 0.0)
        new = NewIndividual(
            run_id=run,
            generation=0,
            slot=0,
            origin="init",
            fitness=1.0,
            start_row=row,
            **body_fields(body),
        )
        with pytest.raises(StoreError, match=f"dimension {n + 1}, not {n}"):
            store.add_individual(new)
