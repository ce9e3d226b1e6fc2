"""The optimisers beside the PSO (GWO, SCA, HHO, WOA, AOA, DE, CMA-ES, Kriging) and the PSO's boundary option.

Exact-step checks recompute one update of each algorithm by hand from its paper's equations with a copy of the
generator (the random numbers are drawn in the documented order); statistical checks with fixed seeds compare
against random search or against measured medians; every algorithm spends exactly its simulation budget, asks only
for feasible designs and resumes bit-identically from its JSON state.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from frogmbs.errors import InputError
from frogmbs.optimize import PSO, nose_height_space, wing_lift_space
from frogmbs.optimize.algorithms import ALGORITHMS, make_optimizer
from frogmbs.optimize.base import Optimizer
from frogmbs.optimize.kriging import expected_improvement
from frogmbs.optimize.metaheuristics import AOA, DE, GWO, HHO, SCA, WOA, levy_sigma
from frogmbs.optimize.problem import DesignSpace
from frogmbs.optimize.testing import rosenbrock, sphere

MM = 1e-3
FAST = ("gwo", "sca", "hho", "woa", "aoa", "de", "pso")


def unit_box(d: int) -> DesignSpace:
    """[0, 1]^d: the unit-box coordinates of the algorithms are then the designs themselves, bit for bit."""
    return DesignSpace(names=tuple(f"u{i}" for i in range(d)), lower=(0.0,) * d, upper=(1.0,) * d, units="-")


def run(opt: Optimizer, space: DesignSpace, f, steps: int | None = None) -> Optimizer:
    opt.setup(space) if not hasattr(opt, "space_") else None
    k = 0
    while not opt.done and (steps is None or k < steps):
        X = opt.ask()
        opt.tell(X, f(X), np.ones(len(X), bool))
        k += 1
    return opt


def copy_of(opt: Optimizer) -> Optimizer:
    return Optimizer.from_state(json.loads(json.dumps(opt.state_dict())))


def params(name: str, budget: int, seed: int = 0) -> dict:
    if name == "pso":
        return {"n_particles": 10, "max_iterations": math.ceil(budget / 10), "v_max": 0.2, "seed": seed,
                "max_evaluations": budget}
    if name == "kriging":
        return {"max_evaluations": budget, "seed": seed, "batch_size": 3, "candidates": 300}
    if name == "cmaes":
        return {"max_evaluations": budget, "seed": seed}
    return {"n_agents": 10, "max_evaluations": budget, "seed": seed}


SHIFT = np.array([0.3, 0.7, 0.55, 0.2])


def f4(X):
    return sphere(10.0 * (np.asarray(X) - SHIFT))


# ------------------------------------------------------------------------------------------- exact update steps
def test_gwo_step_is_eq_3_1_to_3_7():
    o = run(GWO(n_agents=5, max_evaluations=100, seed=3), unit_box(4), f4, steps=3)
    c = copy_of(o)
    X = o.ask()
    rng, s = c.rng_, c.n_evaluations_ / 100
    a = 2.0 * (1.0 - s)
    total = np.zeros((5, 4))
    for k in range(3):
        L = c.leaders_x_[k]
        r1, r2 = rng.random((5, 4)), rng.random((5, 4))
        total += L - (2 * a * r1 - a) * np.abs(2 * r2 * L - c.X_)
    np.testing.assert_array_equal(X, np.clip(total / 3.0, 0.0, 1.0))
    # the leaders are the three best distinct evaluations so far
    allf = np.sort(np.concatenate([f4(x) for x in [c.X_]]))  # the current pack is part of the evaluations
    assert c.leaders_f_[0] <= c.leaders_f_[1] <= c.leaders_f_[2] <= allf[2]
    assert c.leaders_f_[0] == c.best_f_


def test_sca_step_is_eq_3_3():
    o = run(SCA(n_agents=6, max_evaluations=120, seed=4), unit_box(4), f4, steps=4)
    c = copy_of(o)
    X = o.ask()
    rng, s = c.rng_, c.n_evaluations_ / 120
    r1 = 2.0 * (1.0 - s)
    r2, r3, r4 = 2 * np.pi * rng.random((6, 4)), 2 * rng.random((6, 4)), rng.random((6, 4))
    P, U = c.best_x_, c.X_
    new = U + np.where(r4 < 0.5, r1 * np.sin(r2), r1 * np.cos(r2)) * np.abs(r3 * P - U)
    np.testing.assert_array_equal(X, np.clip(new, 0.0, 1.0))


def test_woa_step_is_eq_2_1_to_2_8():
    o = run(WOA(n_agents=8, max_evaluations=200, seed=5), unit_box(4), f4, steps=5)
    c = copy_of(o)
    X = o.ask()
    rng, s = c.rng_, c.n_evaluations_ / 200
    a = 2.0 * (1.0 - s)
    r1, r2, l_, p = rng.random(8), rng.random(8), 2 * rng.random(8) - 1, rng.random(8)
    ridx = rng.integers(8, size=8)
    best, U = c.best_x_, c.X_
    expected = np.empty((8, 4))
    for i in range(8):
        A, C = 2 * a * r1[i] - a, 2 * r2[i]
        if p[i] < 0.5:
            ref = best if abs(A) < 1 else U[ridx[i]]
            expected[i] = ref - A * np.abs(C * ref - U[i])
        else:
            expected[i] = np.abs(best - U[i]) * np.exp(l_[i]) * np.cos(2 * np.pi * l_[i]) + best
    np.testing.assert_allclose(X, np.clip(expected, 0.0, 1.0), rtol=0, atol=1e-15)


def test_aoa_step_is_eq_1_to_6_and_greedy():
    o = run(AOA(n_agents=6, max_evaluations=120, seed=6), unit_box(4), f4, steps=4)
    c = copy_of(o)
    X = o.ask()
    rng, s = c.rng_, c.n_evaluations_ / 120
    moa, mop = 0.2 + 0.8 * s, 1 - s ** (1 / 5)
    mu, eps, best = 0.499, np.finfo(float).eps, c.best_x_
    expected = np.empty((6, 4))
    r1, r2, r3 = rng.random((6, 4)), rng.random((6, 4)), rng.random((6, 4))
    for i in range(6):
        for j in range(4):
            if r1[i, j] > moa:
                expected[i, j] = best[j] / (mop + eps) * mu if r2[i, j] < 0.5 else best[j] * mop * mu
            else:
                expected[i, j] = best[j] - mop * mu if r3[i, j] < 0.5 else best[j] + mop * mu
    np.testing.assert_array_equal(X, np.clip(expected, 0.0, 1.0))
    F = f4(X)
    o.tell(X, F, np.ones(6, bool))
    keep = F >= c.F_  # greedy: only strict improvements replace
    np.testing.assert_array_equal(o.X_[keep], c.X_[keep])
    np.testing.assert_array_equal(o.X_[~keep], X[~keep])


def test_de_step_is_rand_1_bin_with_greedy_selection():
    o = run(DE(n_agents=7, max_evaluations=140, seed=7), unit_box(4), f4, steps=3)
    c = copy_of(o)
    X = o.ask()
    rng, U = c.rng_, c.X_
    for i in range(7):
        r = rng.choice(6, 3, replace=False)
        r = r + (r >= i)
        assert i not in r and len(set(r)) == 3
        v = U[r[0]] + 0.5 * (U[r[1]] - U[r[2]])
        jr = rng.integers(4)
        cross = rng.random(4) <= 0.9
        cross[jr] = True
        np.testing.assert_array_equal(X[i], np.clip(np.where(cross, v, U[i]), 0.0, 1.0))
        assert np.any(X[i] != U[i]) or np.all(np.clip(v, 0, 1) == U[i])  # j_rand: at least one mutant value


def test_hho_first_batch_follows_eq_1_to_13_and_dives_ask_z_only_after_y_failed():
    o = run(HHO(n_agents=10, max_evaluations=400, seed=8), unit_box(4), f4, steps=1)
    c = copy_of(o)
    X = o.ask()
    rng, s = c.rng_, c.n_evaluations_ / 400
    n = 10
    E = 2 * (2 * rng.random(n) - 1) * (1 - s)
    q, r = rng.random(n), rng.random(n)
    r1, r2, r3, r4, r5 = (rng.random(n) for _ in range(5))
    ridx = rng.integers(n, size=n)
    U, rabbit, Xm = c.X_, c.best_x_, c.X_.mean(axis=0)
    expected = np.empty((n, 4))
    for i in range(n):
        J = 2 * (1 - r5[i])
        if abs(E[i]) >= 1:
            expected[i] = (U[ridx[i]] - r1[i] * np.abs(U[ridx[i]] - 2 * r2[i] * U[i]) if q[i] >= 0.5
                           else (rabbit - Xm) - r3[i] * r4[i])
        elif r[i] >= 0.5:
            expected[i] = ((rabbit - U[i]) - E[i] * np.abs(J * rabbit - U[i]) if abs(E[i]) >= 0.5
                           else rabbit - E[i] * np.abs(rabbit - U[i]))
        else:  # the dives: this batch holds their Y
            expected[i] = (rabbit - E[i] * np.abs(J * rabbit - U[i]) if abs(E[i]) >= 0.5
                           else rabbit - E[i] * np.abs(J * rabbit - Xm))
    np.testing.assert_allclose(X, np.clip(expected, 0.0, 1.0), rtol=0, atol=1e-15)
    # run on: every iteration costs between N and 2N simulations, a Z batch only holds hawks whose Y failed
    sizes = []
    while not o.done:
        stage = o.stage_
        Xb = o.ask()
        sizes.append((stage, len(Xb)))
        Fb = f4(Xb)
        before = None if o.F_ is None else o.F_.copy()
        dive = None if o.dive_ is None else o.dive_.copy()
        o.tell(Xb, Fb, np.ones(len(Xb), bool))
        if stage == "move" and o.stage_ == "z":
            need = np.flatnonzero(o.dive_ == 1)
            assert np.all(dive[need] == 1) and np.all(Fb[need] >= before[need])  # their Y was not better
    assert o.n_evaluations_ == 400
    assert any(st == "z" for st, _ in sizes) and all(k <= 10 for _, k in sizes)


def test_levy_sigma_of_mantegna():
    # sigma_u for beta = 1.5 (Mantegna 1994; HHO Eq. 9): 0.6966
    assert levy_sigma(1.5) == pytest.approx(0.696574, rel=1e-5)


def test_cmaes_uses_its_own_generator_and_the_global_one_is_untouched():
    np.random.seed(123)
    before = np.random.get_state()[1].copy()
    run(make_optimizer("cmaes", max_evaluations=60, seed=1), unit_box(4), f4)
    np.testing.assert_array_equal(np.random.get_state()[1], before)


# ------------------------------------------------------------------------------------------- budget, feasibility
@pytest.mark.parametrize("name", list(ALGORITHMS))
def test_every_algorithm_spends_exactly_its_budget_and_asks_only_feasible_designs(name):
    space = wing_lift_space()
    budget = 47 if name != "kriging" else 29
    kw = params(name, budget, seed=2)
    if name == "pso":
        kw["v_max"] = 1e-3
    o = make_optimizer(name, **kw).setup(space)
    target = np.array([1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0, 4.5, 4.9]) * MM
    n = 0
    while not o.done:
        X = o.ask()
        assert len(X) >= 1 and np.all(space.is_feasible(X))
        n += len(X)
        F = sphere((X - target) / MM)
        o.tell(X, F, F < 40.0)  # some evaluations unsafe: never the best
    assert n == budget == o.n_evaluations_
    assert o.best_f_ < 40.0 and space.is_feasible(o.best_x_)
    with pytest.raises(InputError, match="finished"):
        o.ask()


@pytest.mark.parametrize("name", list(ALGORITHMS))
def test_state_round_trip_through_json_continues_bit_identically(name):
    space = nose_height_space()
    budget = 60 if name != "kriging" else 26
    f = lambda X: rosenbrock((X - 3 * MM) / MM)  # noqa: E731
    kw = params(name, budget, seed=9)
    if name == "pso":
        kw["v_max"] = 1e-3
    ref = run(make_optimizer(name, **kw), space, f)
    o = run(make_optimizer(name, **kw), space, f, steps=3)
    q = copy_of(o)
    run(q, space, f)
    assert q.history_ == ref.history_ and q.best_origin_ == ref.best_origin_
    np.testing.assert_array_equal(q.best_x_, ref.best_x_)
    assert q.rng_.bit_generator.state == ref.rng_.bit_generator.state


def test_misuse_and_bad_parameters_are_clear_errors():
    o = GWO(n_agents=4, max_evaluations=20, seed=0).setup(unit_box(2))
    with pytest.raises(InputError, match="must follow ask"):
        o.tell(np.zeros((4, 2)), np.zeros(4), np.ones(4, bool))
    X = o.ask()
    with pytest.raises(InputError, match="positions returned by the last ask"):
        o.tell(X + 0.01, np.zeros(4), np.ones(4, bool))
    with pytest.raises(InputError, match="The 'max_evaluations' parameter of GWO must be >= 4"):
        GWO(n_agents=4, max_evaluations=3).setup(unit_box(2))
    with pytest.raises(InputError, match="The 'n_agents' parameter of DE must be an int >= 4. Got 3"):
        DE(n_agents=3).setup(unit_box(2))
    with pytest.raises(InputError, match="'selection' parameter of SCA"):
        SCA(selection="elitist").setup(unit_box(2))
    with pytest.raises(InputError, match="unknown algorithm 'abc'"):
        make_optimizer("abc")
    # the scenario key optimize.algorithm accepts exactly the registered optimisers (its list is kept apart so that
    # loading a scenario does not import this package)
    from frogmbs.io.scenario import ALGORITHM_NAMES, SCHEMA

    assert ALGORITHM_NAMES == tuple(ALGORITHMS) and SCHEMA["optimize"]["algorithm"].choices == ALGORITHM_NAMES
    with pytest.raises(InputError, match="not a GWO state"):
        GWO.from_state(copy_of(o).state_dict() | {"format": "frogmbs.optimize.SCA"})


# ------------------------------------------------------------------------------------------- statistics
def _median_best(name, f, space, budget, seeds=5):
    return float(np.median([run(make_optimizer(name, **params(name, budget, s)), space, f).best_f_
                            for s in range(seeds)]))


def test_gwo_aoa_de_pso_cmaes_beat_random_search_on_a_shifted_sphere():
    # The same 300 evaluations as uniform random search (median best of 5 seeds 2.24). Measured medians:
    # GWO 7.3e-3, AOA 8.3e-3, DE 5.5e-2, PSO 2.5e-4, CMA-ES 1.7e-4: each at least 40x lower; required 10x.
    space = unit_box(4)
    rng = np.random.default_rng(0)
    rand = float(np.median([np.min(f4(rng.random((300, 4)))) for _ in range(5)]))
    for name in ("gwo", "aoa", "de", "pso", "cmaes"):
        assert _median_best(name, f4, space, 300) < 0.1 * rand, name


def _unit_shifted_sphere(d):
    shift = np.linspace(-2.0, 3.0, d)
    return lambda U: sphere(-5.0 + 10.0 * np.asarray(U, dtype=float) - shift)


@pytest.mark.parametrize("name, selection, mealpy_median", [("sca", "greedy", 0.3007), ("hho", None, 4.748),
                                                            ("woa", "greedy", 5.230)])
def test_sca_hho_woa_match_the_independent_mealpy_implementation(name, selection, mealpy_median):
    # SCA, HHO and WOA are no better than random search on a shifted problem (their updates pull towards the
    # origin of the box; docs/algorithms.md), so they are checked against an independent implementation
    # instead: mealpy 3.0.3's Original* classes on the same shifted 6-D sphere, 1000 evaluations, population 10,
    # median best of 15 seeds (bench/bench_vs_mealpy.py, mealpy not installed in CI). frogmbs's median (15 seeds)
    # must be within a factor 3 of mealpy's; measured: SCA 0.46, HHO 5.3, WOA 3.7.
    f = _unit_shifted_sphere(6)
    kw = {"selection": selection} if selection else {}
    best = [run(make_optimizer(name, n_agents=10, max_evaluations=1000, seed=s, **kw), unit_box(6), f).best_f_
            for s in range(15)]
    assert mealpy_median / 3 < float(np.median(best)) < 3 * mealpy_median


def test_kriging_needs_few_simulations_on_a_smooth_function():
    # 40 simulations on a 4-D quadratic: the GP reaches 1 % of random search's best in 40 simulations
    # (measured: Kriging 4.8e-4 with 5 hyper-parameter fits in 10 batches; random search median 5.3).
    space = unit_box(4)
    rng = np.random.default_rng(1)
    rand = float(np.median([np.min(f4(rng.random((40, 4)))) for _ in range(5)]))
    o = run(make_optimizer("kriging", **params("kriging", 40, 3)), space, f4)
    assert o.best_f_ < 0.01 * rand
    assert o.fits_ < len(o.overhead_s_)  # hyper-parameters not re-fitted every batch


def test_expected_improvement_closed_form():
    # at mu = f_best: EI = sigma phi(0) = sigma / sqrt(2 pi); far above f_best EI -> 0; sigma = 0 -> 0
    assert expected_improvement(np.array([1.0]), np.array([2.0]), 1.0)[0] == pytest.approx(2 / math.sqrt(2 * math.pi))
    assert expected_improvement(np.array([0.0]), np.array([1e-9]), 1.0)[0] == pytest.approx(1.0)
    assert expected_improvement(np.array([10.0]), np.array([1.0]), 0.0)[0] < 1e-20
    assert expected_improvement(np.array([0.5]), np.array([0.0]), 1.0)[0] == 0.0


def test_kriging_trust_region_box_and_its_length_rules():
    # In a plain box (repair = clipping) every candidate of a trust-region batch lies in the box of side L around
    # the best design, stretched by the GP length scales (w_i = l_i / geometric mean); the length follows
    # TuRBO's rules: x2 after 3 improving batches in a row, /2 after ceil(max(4, D) / q) failing ones.
    from frogmbs.optimize.kriging import Kriging

    space = unit_box(4)
    o = run(Kriging(max_evaluations=60, seed=2, batch_size=3, candidates=200, trust_region=True), space, f4, steps=3)
    U, y, _ = o._targets()
    gp = o._fit(U, y)
    centre = U[int(np.argmin(y))]
    C = o._tr_candidates(gp, centre)
    ls = np.asarray(gp.kernel_.k1.k2.length_scale, float)
    half = 0.5 * o.tr_length_ * ls / np.exp(np.mean(np.log(ls)))
    assert np.all(C >= np.clip(centre - half, 0, 1) - 1e-12) and np.all(C <= np.clip(centre + half, 0, 1) + 1e-12)
    assert np.ptp(C, axis=0).max() > 0.1 * o.tr_length_  # not collapsed onto the centre
    # the length rules, on the counters alone (a batch that improves by > 0.1 % is a success)
    o.tr_length_, o.tr_success_, o.tr_failure_ = 0.4, 0, 0
    best = float(np.min(o.F_obs_))
    X = np.full((3, 4), 0.5)
    for _ in range(3):
        o._update(X, np.array([best * 0.9, np.inf, np.inf]), np.ones(3, bool))
        best *= 0.9
    assert o.tr_length_ == pytest.approx(0.8) and o.tr_success_ == 0
    assert o._failure_tol() == 2  # ceil(max(4, 4) / 3)
    for _ in range(2):
        o._update(X, np.array([best * 0.99999, np.inf, np.inf]), np.ones(3, bool))  # < 0.1 %: a failure
    assert o.tr_length_ == pytest.approx(0.4) and o.tr_failure_ == 0
    o.tr_length_ = 0.5 * Kriging.TR_MIN * 2.0
    for _ in range(2):
        o._update(X, np.full(3, np.inf), np.ones(3, bool))
    assert o.tr_length_ == Kriging.TR_INIT and o.tr_restarts_ == 1  # below 2^-7: restart at 0.8


def test_kriging_state_without_trust_region_resumes_as_the_global_search():
    # a checkpoint written before the trust region existed has neither the parameter nor the "tr" entry: after
    # the initial design (the same for both searches) it must continue exactly as the global search does
    o = run(make_optimizer("kriging", trust_region=True, **params("kriging", 40, 3)), unit_box(4), f4, steps=1)
    state = json.loads(json.dumps(o.state_dict()))
    assert state["params"]["trust_region"] is True and "tr" in state
    del state["params"]["trust_region"], state["tr"]
    old = Optimizer.from_state(state)
    assert old.trust_region is False
    run(old, unit_box(4), f4)
    ref = run(make_optimizer("kriging", trust_region=False, **params("kriging", 40, 3)), unit_box(4), f4)
    assert old.n_evaluations_ == 40
    assert np.array_equal(old.X_obs_, ref.X_obs_) and old.best_f_ == ref.best_f_



def _flat_in_last(X):
    # depends on u0 and u1 only: the marginal likelihood drives the length scales of u2 and u3 up to their bound
    X = np.asarray(X)
    return (X[:, 0] - 0.3) ** 2 + 0.5 * (X[:, 1] - 0.6) ** 2


def test_kriging_length_scale_cap_bounds_every_fit():
    # Without a cap the fit sends the length scales of the two irrelevant variables far above the box (> 2); with
    # length_scale_max = 2 (TuRBO's bound) no fitted length scale exceeds 2, in the kernel the optimiser keeps,
    # in the one it predicts with and in the trust-region box built from it.
    from frogmbs.optimize.kriging import Kriging

    def fitted(cap):
        o = run(Kriging(max_evaluations=30, seed=3, batch_size=3, candidates=100, length_scale_max=cap),
                unit_box(4), _flat_in_last)
        U, y, _ = o._targets()
        return o, np.exp(np.asarray(o.theta_)[1:5]), np.asarray(o._fit(U, y).kernel_.k1.k2.length_scale, float)

    _, free, _ = fitted(100.0)
    assert free[2:].min() > 2.0  # the case the cap is for
    o, capped, used = fitted(2.0)
    assert capped.max() <= 2.0 * (1 + 1e-9) and used.max() <= 2.0 * (1 + 1e-9)
    assert o.get_params()["length_scale_max"] == 2.0
    assert Optimizer.from_state(json.loads(json.dumps(o.state_dict()))).length_scale_max == 2.0
    with pytest.raises(InputError, match="length_scale_max.*> 0.01"):
        run(Kriging(max_evaluations=30, length_scale_max=0.01), unit_box(2), _flat_in_last)


def test_kriging_state_without_length_scale_cap_resumes_with_the_old_bound():
    # a checkpoint written before length_scale_max existed must continue with the bound it ran with (100),
    # bit-identically to an uninterrupted run with length_scale_max = 100, whatever the class default
    o = run(make_optimizer("kriging", length_scale_max=1e2, **params("kriging", 40, 3)), unit_box(4), f4, steps=2)
    state = json.loads(json.dumps(o.state_dict()))
    del state["params"]["length_scale_max"]
    old = Optimizer.from_state(state)
    assert old.length_scale_max == 1e2
    run(old, unit_box(4), f4)
    ref = run(make_optimizer("kriging", length_scale_max=1e2, **params("kriging", 40, 3)), unit_box(4), f4)
    assert np.array_equal(old.X_obs_, ref.X_obs_) and old.theta_ == ref.theta_


def _tr_lengths(restart, n=44):
    # an objective that never improves on the initial design: every batch is a failure, so the trust region
    # (D = 2, batch 4: one failure halves it) halves from 0.8 until it falls below 2^-7 and restarts
    from frogmbs.optimize.kriging import Kriging

    kw = {} if restart is None else {"tr_restart_length": restart}
    o = Kriging(max_evaluations=n, seed=1, batch_size=4, candidates=50, trust_region=True, **kw).setup(unit_box(2))
    lengths, X_all = [], []
    while not o.done:
        X = o.ask()
        X_all.append(X)
        o.tell(X, np.where(np.arange(len(X)) == 0, 0.0, 1.0) if not lengths else np.ones(len(X)),
               np.ones(len(X), bool))
        lengths.append(o.tr_length_)
    return lengths, o, X_all


def test_kriging_trust_region_restarts_with_tr_restart_length():
    old, o_old, X_old = _tr_lengths(None)
    new, o_new, X_new = _tr_lengths(0.2)
    halvings = [0.8 * 0.5**k for k in range(7)]  # 0.8 ... 0.0125, then 0.00625 < 2^-7 restarts
    assert old[:8] == [0.8] + halvings[1:] + [0.8] and o_old.tr_restarts_ >= 1  # the default: as before the key
    assert new[:8] == [0.8] + halvings[1:] + [0.2] and new[8] == 0.1 and o_new.tr_restarts_ >= 1
    # identical up to the restart (the proposals of the batches before it do not depend on the key), not after
    assert all(np.array_equal(a, b) for a, b in zip(X_old[:8], X_new[:8])) and not np.array_equal(X_old[8], X_new[8])
    assert Optimizer.from_state(json.loads(json.dumps(o_new.state_dict()))).tr_restart_length == 0.2
    for bad in (2.0**-7, 1.7):
        with pytest.raises(InputError, match="tr_restart_length"):
            _tr_lengths(bad)


def test_kriging_uniform_trust_region_candidates_leave_a_chain_of_ties():
    # centre on a face of the order constraints: h6..h9 a chain of min_step ties (a wing run's best). Projected
    # box samples mostly stay on such faces; "uniform" ones are feasible and, but for the projected quarter, off
    # every face (ties are a null set of the box), so at most about a quarter of them keep a tie
    from frogmbs.optimize.kriging import Kriging

    space = wing_lift_space()
    x0 = np.array([0.65, 1.33, 1.9, 2.07, 2.78, 3.386, 3.396, 3.406, 3.416]) * MM
    shares = {}
    for how in ("project", "uniform"):
        o = Kriging(trust_region=True, candidates=400, seed=2, tr_sampling=how).setup(space)
        o.tr_length_ = 0.1

        class GP:  # the length scales the TR box is stretched by (a fitted GP's kernel_.k1.k2)
            class kernel_:
                class k1:
                    class k2:
                        length_scale = np.full(9, 0.3)

        C = o.from_unit(o._tr_candidates(GP, o.to_unit(x0)))
        assert np.all(space.is_feasible(C)) and len(C) == 401
        shares[how] = float(np.mean((np.diff(C, axis=1) <= 1.0001e-5).any(axis=1)))
    assert shares["project"] > 0.8 and shares["uniform"] < 0.3
    with pytest.raises(InputError, match="tr_sampling"):
        Kriging(tr_sampling="reflect").setup(space)


def test_kriging_increment_coordinates_map_feasible_designs_exactly_both_ways():
    # kriging_space = "increments" (module docstring item 9): x -> v -> x is the identity on feasible designs (to
    # a few ulps of the heights, 1e-16 m set before looking: D = 9 additions of ~5e-3 m, ulp 8.7e-19 m), every
    # feasible design has v >= 0 inside the partial-sum bounds, a tie (neighbours exactly min_step apart) is
    # exactly v_k = 0, and any v inside those bounds maps back to a feasible design (nothing projected)
    from frogmbs.optimize.kriging import Kriging

    rng = np.random.default_rng(4)
    for space in (wing_lift_space(), nose_height_space()):
        o = Kriging(kriging_space="increments", seed=1).setup(space)
        x_tie = space.repair(np.full(space.dim, 3.0 * MM))  # every neighbour pair tied (a projected design)
        X = np.vstack([space.sample(rng, 300), x_tie, space.repair(np.zeros(space.dim)),
                       space.repair(np.full(space.dim, 1.0))])
        V = o._encode(X)
        assert np.all(o._inc_feasible(V)) and np.all(V >= 0) and np.all(V <= 1)
        np.testing.assert_allclose(o._decode(V), X, rtol=0, atol=1e-16)
        assert np.all(space.is_feasible(o._decode(V)))
        np.testing.assert_allclose(V[300, 1:], 0.0, rtol=0, atol=1e-12)  # the all-tie design: all increments 0
        assert np.all(V[:300, 1:] > 1e-9)  # uniform designs: no tie
        B = rng.random((20000, space.dim)) * np.r_[1.0, np.full(space.dim - 1, 0.3)]
        ok = o._inc_feasible(B)
        assert ok.sum() > 100 and np.all(space.is_feasible(o._decode(B[ok])))
        assert not np.any(o._inc_feasible(-B[ok]))  # v_k < 0 is a step below min_step: not in the set
        np.testing.assert_allclose(o._encode(o._decode(B[ok])), B[ok], rtol=0, atol=1e-12)
    with pytest.raises(InputError, match="kriging_space"):
        Kriging(kriging_space="simplex").setup(wing_lift_space())
    with pytest.raises(InputError, match="kriging_space.*order constraint"):
        Kriging(kriging_space="increments").setup(unit_box(3))
    with pytest.raises(InputError, match="tr_sampling.*increments"):
        Kriging(kriging_space="increments", tr_sampling="uniform").setup(wing_lift_space())


def test_kriging_increment_candidates_around_a_chain_of_ties_are_feasible_and_off_the_faces():
    # the centre of the test above (h6..h9 a chain of min_step ties, a wing run's best): the projected candidates
    # mostly keep a tie (> 80 %, the test above), the increment ones are feasible without projection and,
    # but for the centre itself, never tied: a tie is a null set of the region's box in these coordinates
    from frogmbs.optimize.kriging import Kriging

    space = wing_lift_space()
    x0 = np.array([0.65, 1.33, 1.9, 2.07, 2.78, 3.386, 3.396, 3.406, 3.416]) * MM
    o = Kriging(trust_region=True, candidates=400, seed=2, kriging_space="increments").setup(space)
    o.tr_length_ = 0.1

    class GP:
        class kernel_:
            class k1:
                class k2:
                    length_scale = np.full(9, 0.3)

    V = o._tr_candidates(GP, o._encode(x0))
    C = o._decode(V)
    assert len(C) == 401 and np.all(space.is_feasible(C)) and np.array_equal(space.repair(C), C)
    assert float(np.mean((np.diff(C, axis=1) <= 1.0001e-5).any(axis=1))) <= 1.0 / 401


def test_scenario_key_kriging_space_reaches_the_optimiser():
    from pathlib import Path

    from frogmbs import api
    from frogmbs.study import make_optimizer as study_optimizer

    path = Path(__file__).resolve().parents[1] / "scenarios" / "no12_main_facing.toml"
    opt, _ = study_optimizer(api.load_scenario(path), algorithm="kriging")
    assert opt.kriging_space == "design"  # the default: as before the key
    sc = api.load_scenario(path, overrides=["optimize.kriging_space=increments", "optimize.trust_region=true"])
    assert study_optimizer(sc, algorithm="kriging")[0].kriging_space == "increments"
    sc = api.load_scenario(path, overrides=["optimize.kriging_space=mixed"])
    assert study_optimizer(sc, algorithm="kriging")[0].kriging_space == "mixed"
    with pytest.raises(InputError, match="kriging_space"):
        api.load_scenario(path, overrides=["optimize.kriging_space=simplex"])
    sc = api.load_scenario(path, overrides=["optimize.kriging_space=increments", "optimize.tr_sampling=uniform"])
    with pytest.raises(InputError, match="tr_sampling"):
        study_optimizer(sc, algorithm="kriging")


def _near_tie(X):
    # a quadratic whose minimum is interior, 2 min_steps from the tie face b - a = min_step (0.01)
    return np.sum(np.array([1.0, 3.0, 1.0, 1.0]) * (np.asarray(X) - np.array([0.2, 0.23, 0.5, 0.7])) ** 2, axis=-1)


def test_kriging_increments_find_an_interior_optimum_next_to_a_tie_face():
    # the whole loop in increment coordinates on an ordered 4-D space: every proposal is feasible before the
    # base class's projection, none (after the initial design) lies on a tie face, and after 80 evaluations the
    # best is within f <= 1e-4 of the optimum (|b - b*| <= 0.006 < min_step: set before running) with its gap b - a
    # off the face, nearer the optimum's 0.03 than the face's 0.01
    from frogmbs.optimize.kriging import Kriging

    space = DesignSpace(names=("a", "b", "c", "d"), lower=(0.01,) * 4, upper=(0.99,) * 4, units="-",
                        order="increasing", min_step=0.01)
    for seed in (0,):
        o = Kriging(max_evaluations=80, seed=seed, batch_size=4, candidates=300, trust_region=True,
                    length_scale_max=2, kriging_space="increments").setup(space)
        raw = []
        propose = o._propose
        o._propose = lambda: raw.append(propose()) or raw[-1]
        run(o, space, _near_tie)
        assert all(np.all(space.is_feasible(P)) for P in raw)
        later = np.vstack(raw[1:])
        assert len(later) >= 80 - o._n_initial() and not np.any(np.diff(later, axis=1) <= 0.01 * (1 + 1e-6))
        assert o.best_f_ <= 1e-4 and 0.02 < o.best_x_[1] - o.best_x_[0] < 0.04


def test_kriging_mixed_length_scales_along_the_increments_are_the_kernels_own():
    # kriging_space = "mixed" (module docstring item 10): the trust region's stretch along an increment v_k is the
    # length scale of the unit-box ARD kernel along the direction a step of v_k moves the design; checked against
    # the kernel itself: k(u(x), u(x + t e_k in v)) equals the 1-D Matern at t / l_eff (to 1e-12, rounding), for
    # every k, on both ordered spaces (the nose's decreasing frame included)
    from sklearn.gaussian_process.kernels import Matern

    from frogmbs.optimize.kriging import Kriging

    rng = np.random.default_rng(7)
    for space in (wing_lift_space(), nose_height_space()):
        o = Kriging(kriging_space="mixed", trust_region=True, seed=1).setup(space)
        ls = rng.uniform(0.1, 2.0, space.dim)
        eff = o._inc_length_scales(ls)
        kern = Matern(ls, nu=2.5)
        x0 = space.repair(np.linspace(0.3, 0.7, space.dim)[::(1 if space.order == "increasing" else -1)]
                          * (space.lower_bounds + space.upper_bounds))
        v0 = o._inc_encode(x0)
        for k in range(space.dim):
            t = 0.3 * eff[k]
            v1 = v0.copy()
            v1[k] += t * 1e-2  # a small step, inside the bounds (the map back is affine there)
            u0, u1 = o.to_unit(x0), o.to_unit(o._inc_decode(v1))
            want = Matern(1.0, nu=2.5)(np.array([[0.0]]), np.array([[t * 1e-2 / eff[k]]]))[0, 0]
            assert abs(kern(u0[None], u1[None])[0, 0] - want) < 1e-12


def test_kriging_mixed_runs_the_gp_in_the_unit_box_on_untied_feasible_candidates():
    # the whole loop with kriging_space = "mixed" on the ordered 4-D quadratic of the increments test: the GP's
    # inputs are the unit-box coordinates of the observations (not the increments), every proposal is feasible
    # as drawn (the projection leaves it unchanged), none after the initial design on a tie face, and the best is
    # as near the interior optimum as the increments test asks (f <= 1e-4, gap 0.02-0.04, set before running)
    from frogmbs.optimize.kriging import Kriging

    space = DesignSpace(names=("a", "b", "c", "d"), lower=(0.01,) * 4, upper=(0.99,) * 4, units="-",
                        order="increasing", min_step=0.01)
    o = Kriging(max_evaluations=80, seed=0, batch_size=4, candidates=300, trust_region=True,
                length_scale_max=2, kriging_space="mixed").setup(space)
    raw = []
    propose = o._propose
    o._propose = lambda: raw.append(propose()) or raw[-1]
    run(o, space, _near_tie)
    assert all(np.all(space.is_feasible(P)) and np.array_equal(space.repair(P), P) for P in raw)
    later = np.vstack(raw[1:])
    assert len(later) >= 80 - o._n_initial() and not np.any(np.diff(later, axis=1) <= 0.01 * (1 + 1e-6))
    np.testing.assert_array_equal(o._targets()[0], o.to_unit(o.X_obs_))
    assert o.best_f_ <= 1e-4 and 0.02 < o.best_x_[1] - o.best_x_[0] < 0.04
    with pytest.raises(InputError, match="kriging_space.*order constraint"):
        Kriging(kriging_space="mixed").setup(unit_box(3))
    with pytest.raises(InputError, match="tr_sampling.*mixed"):
        Kriging(kriging_space="mixed", tr_sampling="uniform").setup(wing_lift_space())


def test_kriging_global_batches_after_a_trust_region_restart():
    # tr_restart_global = 2 (module docstring item 11): on an objective that never improves by TuRBO's 0.1 % the
    # region halves every batch and restarts after 7; the run is the same as with 0 up to that restart, then
    # exactly 2 batches come from the global candidates with the region's side held at the restart side and no
    # success / failure counted, then the region resumes (its candidates again); resumed from the state between
    # the two global batches, the run continues identically
    from frogmbs.optimize.kriging import Kriging

    space = DesignSpace(names=("a", "b", "c", "d"), lower=(0.01,) * 4, upper=(0.99,) * 4, units="-",
                        order="increasing", min_step=0.01)

    def flat(X):
        return 1.0 + 1e-6 * np.sum(np.asarray(X), axis=-1)

    def trace(n_global, stop=None):
        o = Kriging(max_evaluations=10 + 4 * 11, seed=5, batch_size=4, candidates=100, trust_region=True,
                    length_scale_max=2, tr_restart_global=n_global).setup(space)
        kinds, sides, raw = [], [], []
        tr, glob = o._tr_candidates, o._candidates
        o._tr_candidates = lambda *a: kinds.append("tr") or tr(*a)
        o._candidates = lambda: kinds.append("global") or glob()
        while not o.done and (stop is None or len(raw) < stop):
            X = o.ask()
            raw.append(X)
            sides.append((o.tr_length_, o.tr_restarts_, o.tr_failure_))
            o.tell(X, flat(X), np.ones(len(X), bool))
        return o, kinds, sides, raw

    o0, k0, _, raw0 = trace(0)
    o2, k2, s2, raw2 = trace(2)
    first = next(i for i, s in enumerate(s2) if s[1] == 1)  # the first batch asked after the restart
    assert k0 == ["tr"] * len(k0) and o0.tr_restarts_ >= 1
    assert all(np.array_equal(a, b) for a, b in zip(raw0[:first], raw2[:first]))
    assert not np.array_equal(raw0[first], raw2[first])
    assert k2[first - 1:first + 1] == ["global", "global"] and k2[first + 1] == "tr"  # kinds from batch 1 on
    assert s2[first][0] == s2[first + 1][0] == s2[first + 2][0] == 0.8 and s2[first][2] == s2[first + 2][2] == 0
    o, _, _, raw = trace(2, stop=first + 1)
    r = Kriging.from_state(json.loads(json.dumps(o.state_dict())))
    rest = []
    while not r.done:
        X = r.ask()
        rest.append(X)
        r.tell(X, flat(X), np.ones(len(X), bool))
    assert all(np.array_equal(a, b) for a, b in zip(rest, raw2[first + 1:])) and len(rest) == len(raw2) - first - 1
    with pytest.raises(InputError, match="tr_restart_global"):
        Kriging(tr_restart_global=-1).setup(space)


def test_runner_resumes_a_kriging_checkpoint_written_before_a_parameter_existed(tmp_path):
    # a checkpoint without tr_restart_length / length_scale_max (an earlier version) resumes through the runner
    # when the given values are those parameters' defaults, and finishes bit-identically to an uninterrupted run
    from frogmbs.optimize import optimize
    from frogmbs.optimize.testing import AnalyticEvaluate

    space = nose_height_space()
    evaluate = AnalyticEvaluate(sphere, shift=tuple(np.linspace(5.0, 1.0, 6) * MM))
    opt = make_optimizer("kriging", trust_region=True, **params("kriging", 26, seed=5))
    ref = optimize(opt, space, evaluate, progress=False)

    def stop(info):
        if info.iteration == 2:
            raise KeyboardInterrupt("simulated kill")

    with pytest.raises(KeyboardInterrupt):
        optimize(opt, space, evaluate, checkpoint_dir=tmp_path, callbacks=[stop], progress=False)
    path = tmp_path / "checkpoint.json"
    saved = json.loads(path.read_text())
    for key in ("tr_restart_length", "length_scale_max"):
        del saved["optimizer"]["params"][key]
    path.write_text(json.dumps(saved))
    assert _canon(optimize(opt, space, evaluate, checkpoint_dir=tmp_path, resume=True, progress=False)) == _canon(ref)
    path.write_text(json.dumps(saved))  # the interrupted, old-version checkpoint again
    with pytest.raises(InputError, match="tr_restart_length=0.8, got tr_restart_length=0.2"):
        optimize(make_optimizer("kriging", trust_region=True, tr_restart_length=0.2,
                                **params("kriging", 26, seed=5)), space, evaluate, checkpoint_dir=tmp_path,
                 resume=True, progress=False)


# ------------------------------------------------------------------------------------------- PSO boundary
def test_pso_boundary_modes_at_a_wall_of_a_box():
    # one particle, no attraction (c1 = c2 = 0), w = 1: it flies into the upper wall of [0, 1] at 0.3 per step
    space = unit_box(1)
    for mode, x_after, v_after in (("keep", 1.0, 0.3), ("zero", 1.0, 0.0), ("reflect", 0.9, -0.3)):
        p = PSO(n_particles=1, max_iterations=10, v_max=1.0, c1=0.0, c2=0.0, w_max=1.0, w_min=1.0, seed=0,
                boundary=mode, initial_positions=[[0.8]]).setup(space)
        state = p.state_dict()
        state["velocities"] = [[0.3]]
        p = PSO.from_state(state)
        X = p.ask()
        p.tell(X, [1.0], [True])  # 0.8 + 0.3 = 1.1 is outside
        assert p.positions_[0, 0] == pytest.approx(x_after, abs=1e-15) and p.velocities_[0, 0] == pytest.approx(v_after)
    with pytest.raises(InputError, match="'boundary' parameter of PSO"):
        PSO(boundary="bounce").setup(space)


@pytest.mark.parametrize("mode", ["zero", "reflect"])
def test_pso_boundary_step_in_an_ordered_space(mode):
    # Eq. 10 by hand, then the rule: outward components (the projection moved them against their velocity) are
    # zeroed / reversed and, for reflect, the position is mirrored: repair(p + (p - y)).
    space = wing_lift_space()
    p = PSO(n_particles=6, max_iterations=10, seed=3, boundary=mode).setup(space)
    f = lambda X: sphere((X - 4.9 * MM) / MM)  # noqa: E731 - optimum against the upper wall
    for _ in range(3):
        X = p.ask()
        p.tell(X, f(X), np.ones(6, bool))
    before = PSO.from_state(json.loads(json.dumps(p.state_dict())))
    X = p.ask()
    F = f(X)
    p.tell(X, F, np.ones(6, bool))
    rng = before.rng_
    better = F < before.pbest_f_
    pbest = np.where(better[:, None], X, before.pbest_x_)
    gbest = pbest[np.argmin(np.where(better, F, before.pbest_f_))]
    r1, r2 = rng.random((6, 9)), rng.random((6, 9))
    v = before.inertia(3) * before.velocities_ + 1.5 * r1 * (pbest - X) + 1.5 * r2 * (gbest - X)
    v = np.clip(v, -1e-3, 1e-3)
    y = X + v
    pos = space.repair(y)
    d = pos - y
    out = (d != 0) & (v * d < 0)
    assert out.any()  # the wall is hit in this step
    if mode == "zero":
        np.testing.assert_array_equal(p.velocities_, np.where(out, 0.0, v))
        np.testing.assert_array_equal(p.positions_, pos)
    else:
        np.testing.assert_array_equal(p.velocities_, np.where(out, -v, v))
        np.testing.assert_array_equal(p.positions_, space.repair(pos + d))
    assert np.all(space.is_feasible(p.positions_))


# ------------------------------------------------------------------------------------------- through the runner
def _canon(result):
    from frogmbs.optimize.runner import to_json

    d = result.to_dict()
    d.pop("wall_time_s")
    return to_json(d)


@pytest.mark.parametrize("name", list(ALGORITHMS))
def test_runner_checkpoint_resume_is_bit_identical_for_every_algorithm(name, tmp_path):
    from frogmbs.optimize import optimize
    from frogmbs.optimize.testing import AnalyticEvaluate

    space = wing_lift_space()
    evaluate = AnalyticEvaluate(sphere, shift=tuple(np.linspace(1.2, 4.6, 9) * MM))
    kw = params(name, 33 if name != "kriging" else 27, seed=5)
    if name == "pso":
        kw.update(v_max=1e-3, n_particles=6, max_iterations=6)
    opt = make_optimizer(name, **kw)
    ref = optimize(opt, space, evaluate, progress=False)
    assert ref.n_evaluations == kw["max_evaluations"] and ref.algorithm == name

    def stop(info):
        if info.iteration == 2:
            raise KeyboardInterrupt("simulated kill")

    with pytest.raises(KeyboardInterrupt):
        optimize(opt, space, evaluate, checkpoint_dir=tmp_path, callbacks=[stop], progress=False)
    saved = json.loads((tmp_path / "checkpoint.json").read_text())
    assert saved["algorithm"] == name and saved["optimizer"]["iteration"] == 2
    resumed = optimize(opt, space, evaluate, checkpoint_dir=tmp_path, resume=True, progress=False)
    assert _canon(resumed) == _canon(ref)
    other = "gwo" if name != "gwo" else "sca"
    with pytest.raises(InputError, match=f"written by algorithm '{name}'"):
        optimize(make_optimizer(other, **params(other, 33, 5)), space, evaluate, checkpoint_dir=tmp_path,
                 resume=True, progress=False)


def test_variable_batches_and_the_cma_state_through_dask():
    distributed = pytest.importorskip("distributed")
    from frogmbs.optimize import optimize
    from frogmbs.optimize.testing import AnalyticEvaluate

    space = nose_height_space()
    evaluate = AnalyticEvaluate(sphere, shift=tuple(np.linspace(5.0, 1.0, 6) * MM))
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        for name in ("hho", "cmaes"):
            opt = make_optimizer(name, **params(name, 41, seed=3))
            serial = optimize(opt, space, evaluate, progress=False)
            ex = client.get_executor(pure=False)
            on_dask = optimize(opt, space, evaluate, ex, progress=False)
            assert _canon(on_dask) == _canon(serial) and on_dask.n_evaluations == 41


# ------------------------------------------------------------------------------------------- CLI flags
def test_cli_algorithm_and_evaluations_are_validated_before_any_work(tmp_path, capsys):
    from pathlib import Path

    from frogmbs.cli import main

    scenario = str(Path(__file__).resolve().parents[1] / "scenarios" / "no12_main_facing.toml")
    out = tmp_path / "run"
    cases = [
        (["--algorithm", "simplex"], "argument --algorithm: must be one of pso, gwo, sca, hho, woa, aoa, de, "
                                     "cmaes, kriging, got 'simplex'"),
        (["--algorithm", "kriging", "--evaluations", "5"],
         "--evaluations: must be >= 20 simulations for --algorithm kriging (its first batch), got 5"),
        (["--algorithm", "gwo", "--particles", "10", "--evaluations", "9"],
         "--evaluations: must be >= 10 simulations for --algorithm gwo"),
        (["--algorithm", "de", "--particles", "3"], "--particles: The 'n_agents' parameter of DE must be an int >= 4"),
        (["--evaluations", "0"], "argument --evaluations: must be an integer in [1, 10000000], got 0"),
    ]
    for flags, message in cases:
        with pytest.raises(SystemExit) if flags[-1] in ("simplex", "0") else _no_exit() as ctx:
            rc = main(["optimize", scenario, "--out", str(out), "--quiet", *flags])
        err = capsys.readouterr().err
        assert message in err, (flags, err)
        assert (ctx.value.code if hasattr(ctx, "value") and ctx.value is not None else rc) == 2
        assert not out.exists()  # nothing was started
        assert "Traceback" not in err


class _no_exit:
    value = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


def test_every_algorithm_simulates_the_given_initial_design_first():
    space = wing_lift_space()
    x0 = np.array([1.0, 1.45, 1.9, 2.3, 2.8, 3.3, 3.8, 4.3, 4.7]) * MM
    for name in ALGORITHMS:
        kw = params(name, 40, seed=1)
        if name == "pso":
            kw["v_max"] = 1e-3
        X = make_optimizer(name, initial_positions=[x0], **kw).setup(space).ask()
        np.testing.assert_array_equal(X[0], x0, err_msg=name)
