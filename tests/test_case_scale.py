"""optimize.case_scale = "initial": each load case's objective relative to the same case's in the initial design."""

from __future__ import annotations

import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from frogmbs.errors import InputError, ScenarioError
from frogmbs.io.scenario import load_cases, load_scenario, with_values
from frogmbs.optimize.problem import OBJECTIVE_KEYS, aggregate, assess_cases, objective

ROOT = Path(__file__).resolve().parents[1]
BOTH = ROOT / "scenarios" / "no12_both_routes.toml"
MAIN = ROOT / "scenarios" / "no12_main_facing.toml"


def _case(name, forces, feasible=True):
    m = dict(zip(OBJECTIVE_KEYS, forces))
    return {"name": name, "status": "ok", "objective": objective(m), "feasible": feasible, "reason": "",
            "metrics": m}


# ------------------------------------------------------------------------------------------ scoring (no physics)
@pytest.mark.parametrize("how", ["mean", "worst", "cvar"])
def test_relative_aggregate_is_the_hand_computation_and_the_initial_design_scores_one(how):
    x0 = [_case("main", [10e3, 80e3, 8e3, 90e3]), _case("div", [40e3, 150e3, 30e3, 200e3])]
    ref = [c["objective"] for c in x0]  # 188 kN and 420 kN
    ev0 = assess_cases(x0, how, 0.75, reference=ref)
    assert ev0.objective == 1.0 and [c["relative_objective"] for c in ev0.metrics["cases"]] == [1.0, 1.0]
    x = [_case("main", [10e3, 82e3, 8e3, 94e3]), _case("div", [40e3, 130e3, 30e3, 180e3])]
    rel = [(10 + 82 + 8 + 94) / 188, (40 + 130 + 30 + 180) / 420]  # 1.0319 and 0.9048
    ev = assess_cases(x, how, 0.75, reference=ref)
    assert [c["relative_objective"] for c in ev.metrics["cases"]] == pytest.approx(rel, rel=1e-14)
    hand = {"mean": (rel[0] + rel[1]) / 2, "worst": rel[0], "cvar": rel[0]}[how]  # cvar 0.75 of 2: the worst half
    assert ev.objective == pytest.approx(hand, rel=1e-14)
    assert ev.metrics["case_scale"] == {"how": "initial", "reference": ref}
    # unscaled, the diverging case's newtons decide: the design is better by the mean, worse by the relative one
    plain = assess_cases(x, "mean")
    assert plain.objective < assess_cases(x0, "mean").objective and ev.objective != plain.objective
    if how == "worst":
        assert ev.objective > 1.0  # the main route got worse: a relative worst case cannot hide it


def test_scaling_one_case_leaves_the_relative_objective_unchanged():
    """Multiplying every term of one case (in the initial design and the candidate) by a constant changes its
    newtons but not J_i / J_i0; the unscaled mean changes."""
    f0 = {"a": [10e3, 80e3, 8e3, 90e3], "b": [40e3, 150e3, 30e3, 200e3]}
    f1 = {"a": [11e3, 78e3, 9e3, 95e3], "b": [35e3, 160e3, 31e3, 190e3]}

    def both(k):
        x0 = [_case("a", f0["a"]), _case("b", [k * v for v in f0["b"]])]
        x = [_case("a", f1["a"]), _case("b", [k * v for v in f1["b"]])]
        ref = [c["objective"] for c in x0]
        return assess_cases(x, "mean", reference=ref).objective, assess_cases(x, "mean").objective

    rel1, plain1 = both(1.0)
    rel2, plain2 = both(37.0)
    assert rel2 == pytest.approx(rel1, rel=1e-14)
    assert plain2 > 10 * plain1


def test_bad_references_name_the_key():
    cases = [_case("a", [1.0, 1.0, 1.0, 1.0]), _case("b", [1.0, 1.0, 1.0, 1.0])]
    with pytest.raises(InputError, match=r"optimize.case_scale.*one reference objective per case \(2\), got 1"):
        assess_cases(cases, reference=[4.0])
    with pytest.raises(InputError, match=r"optimize.case_scale.*case b is 0.0"):
        assess_cases(cases, reference=[4.0, 0.0])
    with pytest.raises(InputError, match=r"optimize.case_scale.*case a is nan"):
        assess_cases(cases, reference=[math.nan, 4.0])


def test_case_scale_key_default_choices_and_needs_cases(tmp_path):
    sc = load_scenario(MAIN)
    assert sc.optimize.case_scale == "none"
    text = BOTH.read_text().replace('aggregate = "mean"', 'aggregate = "worst"\ncase_scale = "relative"')
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    with pytest.raises(ScenarioError, match=r"optimize.case_scale: must be one of none, initial, got 'relative'"):
        load_scenario(bad)
    with pytest.raises(ScenarioError, match=r"optimize.case_scale: 'initial' .* needs optimize.cases"):
        with_values(sc, "optimize", case_scale="initial")
    both = with_values(load_scenario(BOTH), "optimize", case_scale="initial")
    assert [c.scenario.optimize.case_scale for c in load_cases(both)] == ["none"] * 4  # a case has no cases


# -------------------------------------------------------------------- the optimisation path, with a fake simulator
BASE = {"facing": np.array([10e3, 80e3, 8e3, 90e3]), "trailing": np.array([40e3, 150e3, 30e3, 200e3])}
SLOPE = {"facing": 0.05, "trailing": -0.03}  # per mm of total lift change: the two cases pull apart


@pytest.fixture
def fake_physics(monkeypatch):
    """simulate() as an analytic function of the design and the case's direction (no contact table, no Exudyn):
    the facing case's forces grow with the total wing lift, the trailing case's shrink."""
    from frogmbs import api, study

    factor = {"facing": 1.0, "trailing": 1.0}
    x0 = np.array(load_scenario(MAIN).frog.wing_lifts)

    def simulate(sc, table=None, max_wall_time=None):
        d = float(np.sum(np.array(sc.frog.wing_lifts) - x0)) * 1e3
        k = sc.run.direction
        f = factor[k] * BASE[k] * (1.0 + SLOPE[k] * d)
        m = dict(zip(OBJECTIVE_KEYS, map(float, f)), derailment_coefficient_max=0.3, wheel_load_reduction_max=0.2)
        return SimpleNamespace(status="ok", reason="", metrics=m, info={})

    monkeypatch.setattr(study, "simulate", simulate)
    monkeypatch.setattr(api, "contact_table", lambda sc: None)
    monkeypatch.setattr(study.CaseSetEvaluator, "check", lambda self, design: None)
    return factor


def _two_cases(**opt):
    sc = load_scenario(MAIN)
    cases = [{"name": "facing", "overrides": {}}, {"name": "trailing", "overrides": {"run.direction": "trailing"}}]
    return with_values(sc, "optimize", cases=cases, **opt)


def _run(sc, tmp_path=None, resume=False):
    from frogmbs.study import run_optimization

    return run_optimization(sc, particles=3, iterations=3, seed=5, workers=1, progress=False,
                            checkpoint_dir=tmp_path, resume=resume)


def test_the_optimisation_scores_relative_to_the_initial_cases_and_resumes(fake_physics, tmp_path):
    sc = _two_cases(aggregate="worst", case_scale="initial", weighting="initial")
    result, _, evaluate = _run(sc, tmp_path / "ck")
    x0 = tuple(sc.frog.wing_lifts)
    first = [r for r in result.evaluations if tuple(r.design) == x0]
    assert first and first[0].objective == 1.0
    assert [c["relative_objective"] for c in first[0].metrics["cases"]] == [1.0, 1.0]
    w = np.array(evaluate.scenario().optimize.weights)
    ref = [float(w @ BASE[k]) for k in ("facing", "trailing")]
    assert list(evaluate.reference) == pytest.approx(ref, rel=1e-14)
    for r in result.evaluations:  # every design: the worst of J_i / J_i0, by hand
        d = float(np.sum(np.array(r.design) - np.array(x0))) * 1e3
        hand = max(1.0 + SLOPE["facing"] * d, 1.0 + SLOPE["trailing"] * d)
        assert r.objective == pytest.approx(hand, rel=1e-12, abs=1e-14)
    assert result.best_objective <= 1.0
    again, _, _ = _run(sc, tmp_path / "ck", resume=True)
    assert again.best_objective == result.best_objective and list(again.best_design) == list(result.best_design)


def test_the_default_scale_is_the_plain_aggregate_and_only_the_relative_one_ignores_a_case_factor(fake_physics):
    none = _run(_two_cases(aggregate="mean", weighting="given"))[0]
    rel = _run(_two_cases(aggregate="mean", weighting="given", case_scale="initial"))[0]
    fake_physics["trailing"] = 1000.0
    none_k = _run(_two_cases(aggregate="mean", weighting="given"))[0]
    rel_k = _run(_two_cases(aggregate="mean", weighting="given", case_scale="initial"))[0]
    r0 = [r.objective for r in rel.evaluations]
    assert [r.objective for r in rel_k.evaluations] == pytest.approx(r0, rel=1e-12)
    assert [r.design for r in rel_k.evaluations] == [r.design for r in rel.evaluations]
    plain = [np.mean([c["objective"] for c in r.metrics["cases"]]) for r in none.evaluations]
    assert [r.objective for r in none.evaluations] == pytest.approx(plain, rel=1e-14)
    assert none_k.evaluations[0].objective > 100 * none.evaluations[0].objective
    assert "case_scale" not in none.evaluations[0].metrics


def test_optimization_json_and_the_report_say_the_objective_is_relative(fake_physics, monkeypatch, tmp_path):
    from frogmbs import optimize_report, review
    from frogmbs.io.results_io import read_json
    from frogmbs.study import simulate  # the fake

    monkeypatch.setattr(optimize_report, "simulate", simulate)
    monkeypatch.setattr(optimize_report, "save_simulation", lambda *a, **k: None)
    monkeypatch.setattr(optimize_report, "plot_design", lambda *a, **k: [])
    monkeypatch.setattr(review, "plot_convergence", lambda *a, **k: [])
    monkeypatch.setattr(review, "plot_comparison", lambda *a, **k: [])
    sc = _two_cases(aggregate="worst", case_scale="initial")
    result, space, evaluate = _run(sc)
    optimize_report.write_optimization_outputs(sc, "wing", result, space, tmp_path, progress=False,
                                               evaluate=evaluate)
    doc = read_json(tmp_path / "optimization.json")
    assert doc["objective_unit"] == "-" and "J_i(x) / J_i(x0)" in doc["objective_definition"]
    assert doc["case_scale"]["how"] == "initial"
    assert doc["case_scale"]["initial_case_objectives"] == pytest.approx(list(evaluate.reference), rel=1e-14)
    assert doc["initial"]["objective"] == 1.0
    assert [c["relative_objective"] for c in doc["initial"]["cases"]] == [1.0, 1.0]
    best = doc["best"]
    assert best["objective"] == max(c["relative_objective"] for c in best["cases"])
    lines = optimize_report.report_lines(doc)
    assert "objective (relative, dimensionless) 1.0000 -> " in lines[0] and "worst of each case's objective" in lines[0]
    assert any(ln.startswith("case trailing: objective") and ", relative 1.0000 -> " in ln for ln in lines)
    plain = _two_cases(aggregate="worst")
    r2, s2, e2 = _run(plain)
    optimize_report.write_optimization_outputs(plain, "wing", r2, s2, tmp_path / "plain", progress=False, evaluate=e2)
    doc2 = read_json(tmp_path / "plain" / "optimization.json")
    assert doc2["objective_unit"] == "N" and doc2["case_scale"] == {"how": "none"}
    assert " kN" in optimize_report.report_lines(doc2)[0]


def test_case_weights_enter_the_optimisation_and_its_outputs(fake_physics, monkeypatch, tmp_path):
    """The cases' weights ([[optimize.cases]] weight) reach the run's objective through the case-set evaluator:
    every design's objective is the probability-weighted mean of its cases, by hand; weight 0 on the trailing
    case makes the run the facing case's alone; optimization.json lists the probabilities."""
    from frogmbs import optimize_report, review
    from frogmbs.io.results_io import read_json
    from frogmbs.study import simulate  # the fake

    def weighted(wf, wt, **opt):
        sc = _two_cases(aggregate="mean", weighting="given", **opt)
        cases = [dict(c, weight=w) for c, w in zip(sc.values["optimize"]["cases"], (wf, wt))]
        return with_values(sc, "optimize", cases=cases)

    result, space, evaluate = _run(weighted(1.0, 3.0))
    for r in result.evaluations:
        f = [c["objective"] for c in r.metrics["cases"]]
        assert r.objective == pytest.approx(0.25 * f[0] + 0.75 * f[1], rel=1e-14)
        assert [c["probability"] for c in r.metrics["cases"]] == [0.25, 0.75]
    facing_only = _run(weighted(1.0, 0.0))[0]
    fake_physics["trailing"] = 1000.0  # the weightless case's forces do not matter
    facing_only_k = _run(weighted(1.0, 0.0))[0]
    assert [r.objective for r in facing_only_k.evaluations] == [r.objective for r in facing_only.evaluations]
    assert [r.design for r in facing_only_k.evaluations] == [r.design for r in facing_only.evaluations]
    assert all(r.objective == r.metrics["cases"][0]["objective"] for r in facing_only.evaluations)
    fake_physics["trailing"] = 1.0
    monkeypatch.setattr(optimize_report, "simulate", simulate)
    monkeypatch.setattr(optimize_report, "save_simulation", lambda *a, **k: None)
    monkeypatch.setattr(optimize_report, "plot_design", lambda *a, **k: [])
    monkeypatch.setattr(review, "plot_convergence", lambda *a, **k: [])
    monkeypatch.setattr(review, "plot_comparison", lambda *a, **k: [])
    optimize_report.write_optimization_outputs(weighted(1.0, 3.0), "wing", result, space, tmp_path, progress=False,
                                               evaluate=evaluate)
    doc = read_json(tmp_path / "optimization.json")
    assert doc["aggregate"]["probabilities"] == [0.25, 0.75] and doc["aggregate"]["probabilities_used"]
    f0 = [c["objective"] for c in doc["initial"]["cases"]]
    assert doc["initial"]["objective"] == pytest.approx(0.25 * f0[0] + 0.75 * f0[1], rel=1e-14)
    assert [c["probability"] for c in doc["best"]["cases"]] == [0.25, 0.75]
