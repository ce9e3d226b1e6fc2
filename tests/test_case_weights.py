"""Case weights (``[[optimize.cases]]`` key ``weight``): the cases' probabilities in the mean and the CVaR."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from frogmbs.errors import InputError, ScenarioError
from frogmbs.io.scenario import case_weights, dump_scenario, load_scenario, scenario_from_dict
from frogmbs.optimize.problem import aggregate, assess_cases, check_case_probabilities

ROOT = Path(__file__).resolve().parents[1]
ALPHAS = [0.0, 0.1, 0.3, 0.5, 0.75, 0.9, 0.99]


def _cvar_by_definition(f, p, alpha):
    """Rockafellar & Uryasev (2000), Theorem 1, for a discrete distribution: min over c of
    c + sum_i p_i (f_i - c)+ / (1 - alpha); convex and piecewise linear in c with kinks at the sample values."""
    f, p = np.asarray(f, float), np.asarray(p, float) / np.sum(p)
    return min(c + float(np.sum(p * np.maximum(f - c, 0.0))) / (1.0 - alpha) for c in f)


def test_weighted_mean_and_cvar_are_the_hand_computation():
    f = [100e3, 200e3, 300e3, 400e3]
    w = [1, 2, 3, 4]  # probabilities 0.1, 0.2, 0.3, 0.4
    assert aggregate(f, "mean", weights=w) == pytest.approx(0.1 * 100e3 + 0.2 * 200e3 + 0.3 * 300e3 + 0.4 * 400e3,
                                                           rel=1e-14)  # 300 kN
    # alpha 0.5: the worst half of the probability = 0.4 of 400 kN and 0.1 of the 300 kN case
    assert aggregate(f, "cvar", 0.5, w) == pytest.approx((0.4 * 400e3 + 0.1 * 300e3) / 0.5, rel=1e-14)  # 380 kN
    # alpha 0.1: 0.4 of 400, 0.3 of 300, 0.2 of 200 kN (the 100 kN case is left out)
    assert aggregate(f, "cvar", 0.1, w) == pytest.approx((160e3 + 90e3 + 40e3) / 0.9, rel=1e-14)  # 322.2 kN
    assert aggregate(f, "cvar", 0.75, w) == pytest.approx(400e3, rel=1e-14)  # inside the worst case's 0.4
    # unweighted for comparison: mean 250 kN, CVaR 0.5 = 350 kN
    assert aggregate(f, "mean") == 250e3 and aggregate(f, "cvar", 0.5) == pytest.approx(350e3, rel=1e-14)


def test_worst_ignores_the_weights():
    f = [100e3, 200e3, 400e3]
    assert aggregate(f, "worst", weights=[1.0, 1.0, 1e-9]) == 400e3
    assert aggregate(f, "worst", weights=[1.0, 1.0, 0.0]) == 400e3


@pytest.mark.parametrize("alpha", ALPHAS)
def test_weighted_cvar_is_rockafellar_uryasev_and_between_mean_and_worst(alpha):
    rng = np.random.default_rng(int(alpha * 1000) + 7)
    for n in (1, 2, 5, 12):
        f = rng.uniform(1e5, 3e5, n)
        w = rng.uniform(0.0, 2.0, n)
        if n > 2:
            w[rng.integers(n)] = 0.0  # a case of probability 0
        c = aggregate(f, "cvar", alpha, w)
        assert c == pytest.approx(_cvar_by_definition(f, w, alpha), rel=1e-12)
        mean = aggregate(f, "mean", weights=w)
        assert mean * (1 - 1e-12) <= c <= np.max(f[w > 0]) * (1 + 1e-12)
        if alpha == 0.0:
            assert c == pytest.approx(mean, rel=1e-12)


@pytest.mark.parametrize("how", ["mean", "cvar"])
def test_integer_weights_are_repeated_cases(how):
    """A case of weight k counts as k equally likely copies of it: the weighted aggregate equals the unweighted one
    over the repeated list (at every alpha, also where the boundary falls inside a repeated case)."""
    rng = np.random.default_rng(11)
    f = rng.uniform(1e5, 3e5, 6)
    k = np.array([1, 3, 2, 5, 1, 4])
    for alpha in ALPHAS:
        assert aggregate(f, how, alpha, k) == pytest.approx(aggregate(np.repeat(f, k), how, alpha), rel=1e-12)


@pytest.mark.parametrize("how", ["mean", "worst", "cvar"])
def test_equal_weights_reproduce_the_unweighted_values_exactly(how):
    rng = np.random.default_rng(3)
    for n in (1, 3, 12):
        f = rng.uniform(1e5, 3e5, n)
        for w in ([1.0] * n, [0.3] * n, [7] * n, [1.0 / n] * n):
            for alpha in ALPHAS:
                assert aggregate(f, how, alpha, w) == aggregate(f, how, alpha)  # bit-equal
        cases = [{"name": f"c{i}", "status": "ok", "objective": float(v), "feasible": True, "reason": "",
                  "metrics": {}} for i, v in enumerate(f)]
        assert assess_cases(cases, how, 0.75, weights=[2.0] * n).objective == assess_cases(cases, how, 0.75).objective


@pytest.mark.parametrize("how", ["mean", "cvar"])
def test_a_case_of_weight_zero_does_not_change_the_result(how):
    w = [1.0, 2.0, 0.0, 3.0]
    for alpha in ALPHAS:
        got = {aggregate([150e3, 210e3, v, 180e3], how, alpha, w) for v in (-1e9, 0.0, 195e3, 250e3, 1e9)}
        assert len(got) == 1  # bit-equal whatever the objective of the weightless case
        assert got.pop() == pytest.approx(aggregate([150e3, 210e3, 180e3], how, alpha, [1.0, 2.0, 3.0]), rel=1e-14)
    assert math.isnan(aggregate([1.0, math.nan], how, 0.5, [1.0, 0.0]))  # a failed case still fails the design


def test_a_weightless_case_still_counts_for_safety_and_the_records_carry_probabilities():
    cases = [{"name": "a", "status": "ok", "objective": 100e3, "feasible": True, "reason": "", "metrics": {}},
             {"name": "b", "status": "ok", "objective": 300e3, "feasible": False, "reason": "unsafe: test",
              "metrics": {}}]
    ev = assess_cases(cases, "mean", weights=[1.0, 0.0])
    assert ev.objective == 100e3 and not ev.feasible and "case b: unsafe" in ev.reason
    assert [c["probability"] for c in ev.metrics["cases"]] == [1.0, 0.0]
    assert ev.metrics["aggregate"]["probabilities"] == [1.0, 0.0]
    assert "probability" not in assess_cases(cases, "mean").metrics["cases"][0]  # no weights: records as before


def test_aggregate_refuses_bad_weights():
    with pytest.raises(InputError, match=r"one weight per case \(2\), got 1"):
        aggregate([1.0, 2.0], "mean", weights=[1.0])
    with pytest.raises(InputError, match=r"optimize.cases\[1\]: weight: must be a finite number >= 0 .* got -1.0"):
        aggregate([1.0, 2.0], "mean", weights=[1.0, -1.0])
    with pytest.raises(InputError, match=r"optimize.cases: weight: the case weights are all 0"):
        aggregate([1.0, 2.0], "cvar", 0.5, [0.0, 0.0])
    with pytest.raises(InputError, match=r"optimize.cases\[0\] \(x\): weight: .* got nan"):
        check_case_probabilities([math.nan], 1, ["x"])


# ---------------------------------------------------------------------------------------------- scenario key
def test_weights_are_read_written_and_default_to_none(tmp_path):
    sc = scenario_from_dict({"optimize": {"cases": [
        {"name": "facing", "weight": 3, "run.direction": "facing"},
        {"name": "trailing", "weight": 1.5, "run.direction": "trailing"}], "aggregate": "cvar"}})
    assert case_weights(sc) == [3.0, 1.5]
    back = load_scenario(dump_scenario(sc, tmp_path / "w.toml"))
    assert back.values == sc.values and case_weights(back) == [3.0, 1.5]
    robust = load_scenario(ROOT / "scenarios" / "no12_robust.toml")
    assert case_weights(robust) is None  # the shipped scenario: equally likely, no weight key in its values
    assert all("weight" not in c for c in robust.values["optimize"]["cases"])
    assert case_weights(load_scenario(ROOT / "scenarios" / "no12_main_facing.toml")) is None


@pytest.mark.parametrize("cases, match", [
    ([{"name": "a", "weight": -0.5}, {"name": "b", "weight": 1}],
     r"optimize.cases\[0\] \(a\): weight: must be a finite number >= 0 .*\[-\], got -0.5"),
    ([{"name": "a", "weight": 0}, {"name": "b", "weight": 0.0}],
     r"optimize.cases: weight: the weights of all 2 cases are 0; at least one case needs a weight > 0"),
    ([{"name": "a", "weight": 1}, {"name": "b", "weight": "high"}],
     r"optimize.cases\[1\] \(b\): weight: must be a number >= 0 .*got 'high'"),
    ([{"name": "a", "weight": True}], r"optimize.cases\[0\] \(a\): weight: must be a number >= 0 .*got True"),
    ([{"name": "a", "weight": float("inf")}], r"optimize.cases\[0\] \(a\): weight: must be a finite number"),
    ([{"name": "a", "weight": 1}, {"name": "b"}],
     r"optimize.cases\[1\] \(b\): weight: is missing, but case 'a' gives one"),
    ([{"name": "a", "weight [-]": 1}], r"optimize.cases\[0\] \(a\): weight \[-\]: unknown key"),
])
def test_bad_weights_name_the_case_and_the_key(cases, match):
    with pytest.raises(ScenarioError, match=match):
        scenario_from_dict({"optimize": {"cases": cases}})
