"""The fast engine against ``cmaes.CMA``: the same numbers in, the same distribution out."""

from __future__ import annotations

import numpy as np
import pytest
from cmaes import CMA

from lamarckctl.errors import ConfigError
from lamarckctl.learn import (
    CmaesEngine,
    CmaState,
    FastEngine,
    default_state,
    make_engine,
    rank_best_first,
)

POP = 20
TOL = 1e-10


class _Normals:
    """Stands in for ``cmaes``' RandomState: hands out queued rows, one per ``randn(n)``."""

    def __init__(self) -> None:
        self.rows: list[np.ndarray] = []

    def randn(self, n: int) -> np.ndarray:
        return self.rows.pop(0)


def _spread_state(n: int, seed: int = 3) -> CmaState:
    """A mid-run state: random mean, nonzero paths, C with distinct eigenvalues in [0.5, 2]."""
    r = np.random.default_rng(seed)
    q, _ = np.linalg.qr(r.standard_normal((n, n)))
    cov = (q * np.linspace(0.5, 2.0, n)) @ q.T
    cov = (cov + cov.T) / 2
    return CmaState(
        mean=r.uniform(-1, 1, n),
        sigma=0.4,
        cov=cov,
        p_sigma=r.normal(0, 0.3, n),
        p_c=r.normal(0, 0.1, n),
        generation=7,
    )


def _raw_cma(state: CmaState) -> tuple[CMA, _Normals]:
    """``cmaes.CMA`` set to ``state`` by hand (independently of :class:`CmaesEngine`)."""
    opt = CMA(mean=state.mean.copy(), sigma=state.sigma, population_size=POP, cov=state.cov.copy())
    opt._p_sigma = state.p_sigma.copy()
    opt._pc = state.p_c.copy()
    opt._g = state.generation
    feed = _Normals()
    opt._rng = feed
    return opt, feed


def _sphere(x: np.ndarray) -> np.ndarray:
    return -np.sum(x**2, axis=1)


def _assert_close(a: CmaState, mean: np.ndarray, sigma: float, cov: np.ndarray) -> None:
    assert np.max(np.abs(a.mean - mean)) < TOL
    assert abs(a.sigma - sigma) < TOL
    assert np.max(np.abs(a.cov - cov)) < TOL


@pytest.mark.parametrize(
    ("n", "start", "fitness"),
    [
        (10, "default", "sphere"),
        (10, "spread", "random"),
        (60, "spread", "sphere"),
        (100, "spread", "random"),
    ],
)
def test_every_mode_matches_the_library_for_20_generations(n, start, fitness) -> None:
    state = default_state(n) if start == "default" else _spread_state(n)
    fast = FastEngine(state, POP, np.random.default_rng(0), eig_mode="every")
    ref, feed = _raw_cma(state)
    draws = np.random.default_rng(11)
    scores = np.random.default_rng(12)
    for _ in range(20):
        z = draws.standard_normal((POP, n))
        feed.rows = list(z)
        x_ref = np.stack([ref.ask() for _ in range(POP)])
        x_fast = fast.ask(z=z)
        assert np.max(np.abs(x_fast - x_ref)) < 1e-9
        f = _sphere(x_fast) if fitness == "sphere" else scores.standard_normal(POP)
        fast.tell(x_fast, f)
        ref.tell([(x_ref[k], -f[k]) for k in range(POP)])
        _assert_close(fast.state(), ref._mean, ref._sigma, ref._C)
    s = fast.state()
    assert np.max(np.abs(s.p_sigma - ref._p_sigma)) < TOL
    assert np.max(np.abs(s.p_c - ref._pc)) < TOL
    assert s.generation == ref.generation == state.generation + 20


def test_update_equations_match_from_identity_at_n60() -> None:
    # From C = I with n > popsize, C keeps a degenerate eigenvalue for a few generations, so
    # the two libraries' eigenvectors (hence samples) legitimately differ there. Feeding the
    # same candidates to both tells checks the update equations alone: C^{-1/2} is unique.
    n = 60
    state = default_state(n, mean=np.full(n, 0.3))
    fast = FastEngine(state, POP, np.random.default_rng(1), eig_mode="every")
    ref, feed = _raw_cma(state)
    for _ in range(20):
        x = fast.ask()
        f = _sphere(x)
        fast.tell(x, f)
        ref.tell([(x[k].copy(), -f[k]) for k in range(POP)])
        _assert_close(fast.state(), ref._mean, ref._sigma, ref._C)


def test_engines_agree_from_the_same_seed() -> None:
    # CmaesEngine draws its normals like FastEngine: one block per generation.
    state = _spread_state(30, seed=5)
    a = make_engine("fast", state, POP, np.random.default_rng(42), eig_mode="every")
    b = make_engine("cmaes", state, POP, np.random.default_rng(42))
    for _ in range(15):
        xa, xb = a.ask(), b.ask()
        assert np.max(np.abs(xa - xb)) < 1e-9
        a.tell(xa, _sphere(xa))
        b.tell(xb, _sphere(xb))
    sa, sb = a.state(), b.state()
    assert sa.equals(sb, atol=TOL)
    assert sa.rng_state == sb.rng_state


def test_cmaes_engine_round_trips_a_mid_run_state() -> None:
    state = _spread_state(12, seed=8)
    eng = CmaesEngine(state, POP, np.random.default_rng(0))
    out = eng.state()
    assert out.equals(state)
    assert eng.generation == 7
    opt = eng.optimizer
    assert np.array_equal(opt._p_sigma, state.p_sigma) and opt._p_sigma is not state.p_sigma
    assert np.array_equal(opt._pc, state.p_c)


def test_cmaes_engine_continues_exactly_from_its_exported_state() -> None:
    # Two halves of a run, split through state(), equal one uninterrupted run.
    state = _spread_state(8, seed=2)
    whole = CmaesEngine(state, POP, np.random.default_rng(3))
    for _ in range(6):
        x = whole.ask()
        whole.tell(x, _sphere(x))
    rng = np.random.default_rng(3)
    half = CmaesEngine(state, POP, rng)
    for _ in range(3):
        x = half.ask()
        half.tell(x, _sphere(x))
    mid = half.state()
    cont = CmaesEngine(mid, POP, rng)
    for _ in range(3):
        x = cont.ask()
        cont.tell(x, _sphere(x))
    assert cont.state().equals(whole.state(), atol=1e-12)


def test_fast_engine_every_mode_continues_from_its_exported_state() -> None:
    state = _spread_state(8, seed=4)
    whole = FastEngine(state, POP, np.random.default_rng(5), eig_mode="every")
    for _ in range(6):
        x = whole.ask()
        whole.tell(x, _sphere(x))
    rng = np.random.default_rng(5)
    half = FastEngine(state, POP, rng, eig_mode="every")
    for _ in range(3):
        x = half.ask()
        half.tell(x, _sphere(x))
    cont = FastEngine(half.state(), POP, rng, eig_mode="every")
    for _ in range(3):
        x = cont.ask()
        cont.tell(x, _sphere(x))
    assert cont.state().equals(whole.state(), atol=1e-12)


def test_lazy_mode_decomposes_on_schedule_and_skips_the_identity() -> None:
    n = 300
    eng = FastEngine(default_state(n), POP, np.random.default_rng(0))
    k = eng.eigen_interval
    assert k > 1
    gens = 2 * k + 1
    for _ in range(gens):
        x = eng.ask()
        eng.tell(x, _sphere(x))
    # Start: C = I, no decomposition. Then at generations k and 2k.
    assert eng.n_decompositions == 2
    every = FastEngine(default_state(10), POP, np.random.default_rng(0), eig_mode="every")
    for _ in range(4):
        x = every.ask()
        every.tell(x, _sphere(x))
    assert every.n_decompositions == 3  # generations 1, 2, 3 (generation 0 had C = I)


def test_lazy_mode_samples_with_the_old_decomposition_between_refreshes() -> None:
    n = 300
    state = default_state(n)
    lazy = FastEngine(state, POP, np.random.default_rng(0), eig_mode="lazy")
    x = lazy.ask()
    lazy.tell(x, _sphere(x))
    assert not lazy.state().equals(state)  # C moved ...
    z = np.random.default_rng(1).standard_normal((POP, n))
    s = lazy.state()
    # ... but B = I, D = 1 still sample: x = mean + sigma z exactly.
    assert np.array_equal(lazy.ask(z=z), s.mean + s.sigma * z)


def test_failed_candidates_rank_last_and_ties_keep_order() -> None:
    # NaN ranks as -inf: tied with a real -inf, so sampling order decides between them.
    f = np.array([1.0, np.nan, 3.0, 1.0, -np.inf, np.nan, -5.0])
    assert rank_best_first(f).tolist() == [2, 0, 3, 6, 1, 4, 5]


def test_nan_fitness_is_handled_identically_by_both_engines() -> None:
    state = _spread_state(6, seed=9)
    a = make_engine("fast", state, POP, np.random.default_rng(2), eig_mode="every")
    b = make_engine("cmaes", state, POP, np.random.default_rng(2))
    for g in range(5):
        xa, xb = a.ask(), b.ask()
        f = _sphere(xa)
        f[g : g + 7] = np.nan
        a.tell(xa, f)
        b.tell(xb, f)
        assert np.all(np.isfinite(a.state().mean))
    assert a.state().equals(b.state(), atol=TOL)


def test_state_carries_the_generator_state() -> None:
    rng = np.random.default_rng(7)
    eng = FastEngine(default_state(5), POP, rng)
    x = eng.ask()
    eng.tell(x, _sphere(x))
    st = eng.state()
    again = np.random.default_rng()
    again.bit_generator.state = st.rng_state
    assert np.array_equal(again.standard_normal(4), rng.standard_normal(4))


def test_inputs_are_checked() -> None:
    eng = FastEngine(default_state(5), POP, np.random.default_rng(0))
    with pytest.raises(ValueError, match="z has shape"):
        eng.ask(z=np.zeros((POP, 4)))
    x = eng.ask()
    with pytest.raises(ValueError, match="fitness has shape"):
        eng.tell(x, np.zeros(POP - 1))
    with pytest.raises(ValueError, match="solutions have shape"):
        eng.tell(x[:-1], np.zeros(POP))
    with pytest.raises(ValueError, match="sigma"):
        FastEngine(CmaState(np.zeros(3), 0.0, np.eye(3), np.zeros(3), np.zeros(3)), POP,
                   np.random.default_rng(0))  # fmt: skip
    with pytest.raises(ValueError, match="eig_mode"):
        FastEngine(default_state(3), POP, np.random.default_rng(0), eig_mode="never")  # type: ignore[arg-type]


def test_make_engine_rejects_unknown_names() -> None:
    with pytest.raises(ConfigError, match="unknown CMA-ES engine 'pycma'"):
        make_engine("pycma", default_state(3), POP, np.random.default_rng(0))
    with pytest.raises(ConfigError, match="eigendecomposition mode"):
        make_engine("fast", default_state(3), POP, np.random.default_rng(0), eig_mode="sometimes")
    with pytest.raises(ConfigError, match="popsize"):
        make_engine("fast", default_state(3), 3, np.random.default_rng(0))
    assert isinstance(make_engine("cmaes", default_state(3), 4, np.random.default_rng(0)),
                      CmaesEngine)  # fmt: skip


def _run_fast(start: CmaState, gens: int, eig: str = "lazy", pop: int = 8) -> FastEngine:
    engine = FastEngine(start, pop, np.random.default_rng(5), eig_mode=eig)
    target = np.random.default_rng(6).normal(size=start.dim)
    for _ in range(gens):
        x = engine.ask()
        f = -np.sum((x - target) ** 2, axis=1)
        f[-1] = np.nan  # a failed candidate ranks last and still enters the update
        engine.tell(x, f)
    return engine


@pytest.mark.parametrize("eig", ["lazy", "every"])
@pytest.mark.parametrize("start", ["default", "spread"])
def test_the_fast_engine_hands_over_c_as_scale_times_start_plus_outer_products(eig, start):
    n = 300  # room for 60 vectors: six generations of 8 candidates and p_c
    st = default_state(n) if start == "default" else _spread_state(n)
    engine = _run_fast(st, gens=6, eig=eig)
    upd = engine.state().cov_update
    assert upd is not None and upd.rank == 6 * (8 + 1)  # every candidate and p_c, per generation
    assert upd.vectors.shape == (upd.rank, n)
    assert 0 < upd.scale <= 1 and (upd.weights < 0).any()  # decay, and active CMA's negatives
    rebuilt = upd.scale * st.cov + (upd.vectors.T * upd.weights) @ upd.vectors
    cov = engine.state().cov
    assert np.abs(rebuilt - cov).max() < 1e-13
    assert np.abs(cov - st.cov).max() > 1e-4  # C really moved, so the check means something
    if eig == "every":
        assert engine.n_decompositions >= 5  # rebuilding C from B D^2 B^T keeps the identity


def test_the_engine_stops_tracking_once_the_update_outgrows_n_over_5():
    n = 100  # 20 vectors at most: two generations of 8 + 1 fit, three do not
    assert _run_fast(default_state(n), gens=2).state().cov_update.rank == 18
    assert _run_fast(default_state(n), gens=3).state().cov_update is None
