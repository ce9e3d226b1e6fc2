"""Outputs of an optimisation: ``optimization.json``, the optimised scenario, before/after runs and figures.

Every metric is reported before (the initial design) and after (the best design), filtered (at the scenario's
``run.force_filter``, what the optimiser scored) and raw (the unfiltered peaks of the same runs, never a second
simulation), with the relative change: ``initial`` / ``best`` hold ``metrics`` and ``metrics_raw``, the document
``changes`` and ``changes_raw``. With load cases (``[[optimize.cases]]``) ``initial.cases`` / ``best.cases`` list
every case (``name``, ``overrides`` in SI, ``objective``, ``feasible``, ``metrics``, ``metrics_raw``; with case
weights its ``probability``, and ``aggregate.probabilities``), and
``initial.metrics`` / ``best.metrics`` are the worst over the cases (:func:`frogmbs.optimize.problem.assess_cases`);
the ``initial/`` and ``best/`` runs are then the scenario's own (nominal) run values.
:func:`before_after_lines` formats the comparison as ``frogmbs optimize`` prints it."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from . import __version__
from .io.results_io import save_simulation, write_json
from .io.scenario import Scenario, dump_scenario
from .plots import save_figure, subplots
from .study import design_vector, scenario_with_design, simulate

__all__ = ["write_optimization_outputs", "plot_design", "metric_changes", "before_after_lines", "report_lines",
           "METRIC_LABELS"]

METRIC_KEYS = ("stock_lateral_max_N", "stock_vertical_max_N", "frog_lateral_max_N", "frog_vertical_max_N",
               "wheelset_vertical_displacement_max_m", "derailment_coefficient_max", "wheel_load_reduction_max",
               "frog_vertical_p1_N", "frog_vertical_p2_N", "derailment_coefficient_en14363_max",
               "wheel_load_reduction_en14363_max")


#: How each metric is printed: label, factor from SI, display unit.
METRIC_LABELS = {
    "stock_lateral_max_N": ("stock side max |F_y|", 1e-3, "kN"),
    "stock_vertical_max_N": ("stock side max |F_z|", 1e-3, "kN"),
    "frog_lateral_max_N": ("frog side max |F_y|", 1e-3, "kN"),
    "frog_vertical_max_N": ("frog side max |F_z|", 1e-3, "kN"),
    "wheelset_vertical_displacement_max_m": ("wheelset vertical displacement", 1e3, "mm"),
    "derailment_coefficient_max": ("derailment coefficient Y/Q", 1.0, "-"),
    "wheel_load_reduction_max": ("wheel-load reduction dQ/Q", 1.0, "-"),
    "frog_vertical_p1_N": ("frog side P1", 1e-3, "kN"),
    "frog_vertical_p2_N": ("frog side P2", 1e-3, "kN"),
    "derailment_coefficient_en14363_max": ("EN 14363 Y/Q (20 Hz, 2 m)", 1.0, "-"),
    "wheel_load_reduction_en14363_max": ("EN 14363 dQ/Q0 (20 Hz, 2 m)", 1.0, "-"),
}
#: The paper's metrics (the objective's four forces, the displacement and the two safety values).
PAPER_KEYS = METRIC_KEYS[:7]


def _fmt(v, factor: float) -> str:
    try:
        x = float(v) * factor
    except (TypeError, ValueError):
        return "n/a"
    return f"{x:.4g}" if math.isfinite(x) else "n/a"


def _pct(a, b) -> str:
    try:
        a, b = float(a), float(b)
    except (TypeError, ValueError):
        return ""
    if not (math.isfinite(a) and math.isfinite(b)) or a == 0:
        return ""
    return f" ({(b - a) / a * 100:+.1f} %)"


def before_after_lines(before: dict, after: dict, before_raw: dict, after_raw: dict, *, keys=METRIC_KEYS,
                       filter_hz: float | None = None, indent: str = "  ") -> list[str]:
    """One line per metric: filtered ``before -> after (change %)`` and raw the same, side by side.

    Parameters
    ----------
    before, after : dict
        Filtered metrics (at the run's force filter) of the initial and the best design, SI.
    before_raw, after_raw : dict
        Raw (unfiltered) metrics of the same runs, SI.
    keys : sequence of str
        The metrics to print (default every metric of :data:`METRIC_KEYS`).
    filter_hz : float, optional
        The force filter, for the header. [Hz]
    """
    head = f"filtered ({filter_hz:g} Hz)" if filter_hz else "filtered"
    width = max(len(METRIC_LABELS[k][0]) + len(METRIC_LABELS[k][2]) + 3 for k in keys)
    lines = [f"{indent}{'metric':<{width}}  {head + ': initial -> best':<34}  raw: initial -> best"]
    for k in keys:
        label, factor, unit = METRIC_LABELS[k]
        name = f"{label} [{unit}]"
        f = f"{_fmt(before.get(k), factor)} -> {_fmt(after.get(k), factor)}{_pct(before.get(k), after.get(k))}"
        r = f"{_fmt(before_raw.get(k), factor)} -> {_fmt(after_raw.get(k), factor)}{_pct(before_raw.get(k), after_raw.get(k))}"
        lines.append(f"{indent}{name:<{width}}  {f:<34}  {r}")
    return lines


def metric_changes(before: dict, after: dict) -> dict:
    """Relative change of every metric from ``before`` to ``after`` (negative = reduction). [-]"""
    out = {}
    for k in METRIC_KEYS:
        a, b = before.get(k), after.get(k)
        if a is None or b is None or not a:
            continue
        out[k] = (float(b) - float(a)) / float(a)
    return out


def _weights_record(scenario: Scenario, init_metrics: dict):
    """The weights the optimisation used (:func:`frogmbs.study.objective_weights`), from the initial run."""
    from .study import objective_weights

    try:
        return objective_weights(scenario, initial_metrics=init_metrics or None) if (
            init_metrics or scenario.optimize.weighting == "given") else None
    except Exception:  # noqa: BLE001 - the report is written even when the initial run was unusable
        return None


def _initial_objective(init_metrics: dict, weights) -> float | None:
    from .optimize.problem import objective

    if not init_metrics or not weights:
        return None
    try:
        return float(objective(init_metrics, weights["effective"]))
    except Exception:  # noqa: BLE001
        return None


def plot_design(names, initial, best, path_stem, title: str = "", units: str = "mm", sections=None) -> list[Path]:
    """Key-section values before and after optimisation (paper Tables 3 and 4), labelled with the design
    variables' names as the CLI prints them (h1..h9) and, below, their key sections (B..J)."""
    fig, ax = subplots(figsize=(7, 4))
    k = np.arange(len(names))
    ax.plot(k, np.asarray(initial) * 1e3, "s--", label="initial")
    ax.plot(k, np.asarray(best) * 1e3, "o-", label="optimised")
    secs = list(sections) if sections is not None and len(sections) == len(names) else None
    ax.set_xticks(k, [f"{n}\n{s}" for n, s in zip(names, secs)] if secs and list(secs) != list(names) else names)
    ax.set_xlabel("design variable and key section")
    ax.set_ylabel(f"value [{units}]")
    ax.grid(True, lw=0.4)
    ax.legend(loc="upper left")
    ax.set_title(title)
    return save_figure(fig, path_stem)


def _initial_case_records(scenario: Scenario, target: str, result, evaluate):
    """The initial design's case records: from its evaluation in the run (the optimiser's first batch starts there
    unless ``--random-start``), else evaluated now with ``evaluate`` (or the scenario's case evaluator)."""
    x0 = tuple(float(v) for v in design_vector(scenario, target))
    for r in result.evaluations:
        if tuple(r.design) == x0 and r.metrics.get("cases"):
            return r.metrics["cases"]
    if evaluate is None:
        from .study import CaseSetEvaluator, objective_weights
        from .io.scenario import with_values

        w = objective_weights(scenario)
        evaluate = CaseSetEvaluator.for_scenario(
            with_values(scenario, "optimize", weights=tuple(w["effective"]), weighting="given"), target)
    return evaluate(np.asarray(x0)).metrics.get("cases") or []


def _case_entries(records) -> list[dict]:
    keep = ("name", "overrides", "status", "reason", "objective", "relative_objective", "feasible")
    return [{**{k: r.get(k) for k in keep}, **({"probability": r["probability"]} if "probability" in r else {}),
             "metrics": {k: (r.get("metrics") or {}).get(k) for k in METRIC_KEYS + ("wheel_field_edge_distance_min_m",)},
             "metrics_raw": {k: (r.get("metrics_raw") or {}).get(k)
                             for k in METRIC_KEYS + ("wheel_field_edge_distance_min_m",)}}
            for r in records]


def write_optimization_outputs(scenario: Scenario, target: str, result, space, out, *, rrd: str | None = None,
                               workers=None, progress: bool = True, evaluate=None) -> list[Path]:
    """Write ``optimization.json``, ``optimized.toml``, the initial and best runs and the figures into ``out``.

    ``evaluate``: the run's evaluator (with load cases, used only if the initial design was not evaluated in the
    run). Returns the figure and recording files written."""
    from .io.scenario import case_weights
    from .optimize.problem import _envelope, aggregate, check_case_probabilities
    from .study import raw_metrics

    out = Path(out)
    x0 = design_vector(scenario, target)
    initial_sc = scenario
    runs = {}
    for label, sc in (("initial", initial_sc),
                      ("best", scenario_with_design(scenario, target, result.best_design)
                       if result.best_design is not None else None)):
        if sc is None:
            continue
        res = simulate(sc)
        save_simulation(res, sc, out / label, extra={"design_m": list(design_vector(sc, target)),
                                                     "target": target})
        runs[label] = (sc, res)
    files: list[Path] = []
    labels = [n.split("_")[-1] if "_" in n else n for n in space.names]
    sections = list(getattr(space, "sections", ()) or labels)
    init_metrics = runs["initial"][1].metrics if "initial" in runs else {}
    best_metrics = dict(result.best_metrics or {})
    init_raw = raw_metrics(runs["initial"][1]) if "initial" in runs else {}
    best_raw = raw_metrics(runs["best"][1]) if "best" in runs else {}
    cases = bool(scenario.optimize.cases)
    init_cases = best_cases = None
    initial_objective = None
    case_scale = {"how": "none"}
    if cases:
        init_cases = _initial_case_records(scenario, target, result, evaluate)
        best_cases = list(best_metrics.get("cases") or [])
        ok0 = [c for c in init_cases if c.get("status") == "ok"]
        init_metrics = _envelope([c["metrics"] for c in ok0]) if ok0 and len(ok0) == len(init_cases) else {}
        init_raw = _envelope([c["metrics_raw"] for c in ok0]) if init_metrics else {}
        best_raw = _envelope([c["metrics_raw"] for c in best_cases]) if best_cases else {}
        try:
            from .study import objective_weights

            weights = objective_weights(scenario, initial_cases=init_cases)
        except Exception:  # noqa: BLE001 - the report is written even when the initial cases were unusable
            weights = None
        o = scenario.optimize
        if o.case_scale == "initial":
            try:
                from .study import case_references

                reference = case_references(scenario, weights["effective"], init_cases)
            except Exception:  # noqa: BLE001 - as for the weights
                reference = None
            if reference is not None:
                init_cases = [{**c, "relative_objective": float(c["objective"]) / r}
                              for c, r in zip(init_cases, reference)]
                case_scale = {"how": "initial", "initial_case_objectives": reference,
                              "initial_case_objectives_unit": "N for unit weights (paper Eq. 13)"}
            else:
                case_scale = {"how": "initial", "initial_case_objectives": None}
        if init_metrics:
            key = "relative_objective" if case_scale.get("initial_case_objectives") else "objective"
            initial_objective = aggregate([float(c[key]) for c in init_cases], o.aggregate, o.cvar_alpha,
                                          case_weights(scenario))
    else:
        weights = _weights_record(scenario, init_metrics)
        initial_objective = _initial_objective(init_metrics, weights)
    relative = case_scale["how"] == "initial"
    cw = case_weights(scenario)  # the cases' weights (probabilities once normalised), None: equally likely
    doc = {
        "objective_definition": (
            f"{scenario.optimize.aggregate} over the load cases of J_i(x) / J_i(x0): each case's objective (paper "
            "Eq. 13 with objective_weights.effective) divided by the same case's objective in the initial design "
            "(case_scale.initial_case_objectives); dimensionless, 1 = as good as the initial design"
            if relative else
            (f"{scenario.optimize.aggregate} over the load cases of the case objectives (paper Eq. 13 with "
             "objective_weights.effective)" if cases else "paper Eq. 13 with objective_weights.effective")
            + "; N for unit weights"),
        "objective_unit": "-" if relative else "N",
        "target": target,
        "design_names": list(space.names),
        "key_sections": sections,
        "best": None if result.best_design is None else {
            "design_m": [float(v) for v in result.best_design],
            "objective": result.best_objective,
            "metrics": {k: best_metrics.get(k) for k in METRIC_KEYS},
            "metrics_raw": {k: best_raw.get(k) for k in METRIC_KEYS},
            "iteration": result.best_iteration,
            "particle": result.best_particle,
            "feasible": True,
            **({"cases": _case_entries(best_cases)} if cases else {}),
        },
        "initial": {"design_m": [float(v) for v in x0], "metrics": init_metrics,
                    "metrics_raw": {k: init_raw.get(k) for k in METRIC_KEYS} if init_raw else {},
                    "status": runs["initial"][1].status if "initial" in runs else None,
                    "objective": initial_objective,
                    **({"cases": _case_entries(init_cases)} if cases else {})},
        "objective_weights": weights,
        "changes": metric_changes(init_metrics, best_metrics) if result.best_design is not None else {},
        "changes_raw": metric_changes(init_raw, best_raw) if result.best_design is not None else {},
        **({"case_scale": case_scale} if cases else {}),
        **({"aggregate": {"how": scenario.optimize.aggregate,
                          "cvar_alpha": scenario.optimize.cvar_alpha if scenario.optimize.aggregate == "cvar"
                          else None,
                          **({"probabilities": [float(v) for v in check_case_probabilities(cw, len(cw))],
                              "probabilities_used": scenario.optimize.aggregate != "worst"} if cw else {})},
            "nominal_runs": "initial/ and best/ hold the scenario's own run values (not a case of the set)"}
           if cases else {}),
        "history": list(result.history),
        "evaluations": result.to_dict()["evaluations"],
        "n_evaluations": result.n_evaluations,
        "n_failed": result.n_failed,
        "n_infeasible": result.n_infeasible,
        "status": result.status,
        "message": result.message,
        "seed": result.seed,
        "algorithm": result.algorithm,
        "settings": result.optimizer.get_params() if result.optimizer is not None else None,
        "n_simulations": result.n_evaluations * max(1, len(scenario.optimize.cases or ())),
        "pso": result.optimizer.get_params() if result.optimizer is not None and result.algorithm == "pso" else None,
        "model_overhead_s": (float(sum(result.optimizer.overhead_s_))
                             if hasattr(result.optimizer, "overhead_s_") else None),
        "wall_time_s": result.wall_time_s,
        "space": space.to_dict(),
        "inputs": scenario.to_dict(),
        "scenario": str(scenario.source) if scenario.source else None,
        "version": __version__,
    }
    write_json(out / "optimization.json", _clean(doc))
    if "best" in runs:
        stem = (scenario.source.stem if scenario.source else "scenario")
        dump_scenario(runs["best"][0], out / f"{stem}_optimized_{target}.toml",
                      header=f"optimised {target} design from frogmbs {__version__} (seed {result.seed}); "
                             f"run it with: frogmbs simulate {out / (stem + '_optimized_' + target + '.toml')}")
    what = "wing-rail lifts" if target == "wing" else "nose-rail heights"
    from .review import plot_convergence

    figs = out / "figures"
    files += plot_convergence(result, figs, stem="convergence", title=f"{result.algorithm.upper()} of the {what}")
    if result.best_design is not None:
        files += plot_design(list(space.names), x0, result.best_design, figs / "design",
                             title=f"{what}: initial and optimised key-section values", sections=sections)
        from .review import plot_comparison

        files += list(plot_comparison(out / "initial", out / "best", figs))
        if rrd:
            from .review import write_rrd

            files.append(Path(write_rrd({"initial": out / "initial", "best": out / "best"}, rrd)))
    return files


def _rel(v) -> str:
    """A relative (dimensionless) objective for the report."""
    return "n/a" if v is None or not math.isfinite(float(v)) else f"{float(v):.4f}"


def _clean(obj):
    if isinstance(obj, dict):
        return {k: _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def report_lines(doc: dict, force_filter_hz: float | None = None) -> list[str]:
    """The before -> after comparison of an ``optimization.json`` document as ``frogmbs optimize`` prints it:
    every metric filtered and raw with its change, then per load case the objective and the paper's metrics."""
    ini, best = doc.get("initial") or {}, doc.get("best") or {}
    if not best:
        return []
    lines = []
    o0, o1 = ini.get("objective"), best.get("objective")
    agg = doc.get("aggregate")
    what = (f" ({agg['how']}" + (f", alpha {agg['cvar_alpha']:g}" if agg.get("cvar_alpha") is not None else "")
            + f" over {len(best.get('cases') or [])} cases; metrics: the worst case of each)") if agg else ""
    relative = (doc.get("case_scale") or {}).get("how") == "initial"
    if relative:
        what = what.replace(" over ", " of each case's objective / its initial value, over ", 1)
        lines.append(f"initial -> best design{what}: objective (relative, dimensionless) {_rel(o0)} -> {_rel(o1)}"
                     f"{_pct(o0, o1)}")
    else:
        lines.append(f"initial -> best design{what}: objective {_fmt(o0, 1e-3)} -> {_fmt(o1, 1e-3)} kN"
                     f"{_pct(o0, o1)}")
    lines += before_after_lines(ini.get("metrics") or {}, best.get("metrics") or {}, ini.get("metrics_raw") or {},
                                best.get("metrics_raw") or {}, filter_hz=force_filter_hz)
    by_name = {c["name"]: c for c in ini.get("cases") or []}
    for c1 in best.get("cases") or []:
        c0 = by_name.get(c1["name"], {})
        flag = "" if c1.get("feasible") else f" UNSAFE: {c1.get('reason')}"
        flag0 = "" if c0.get("feasible", True) else " (initial design unsafe here)"
        lines.append(f"case {c1['name']}: objective {_fmt(c0.get('objective'), 1e-3)} -> "
                     f"{_fmt(c1.get('objective'), 1e-3)} kN{_pct(c0.get('objective'), c1.get('objective'))}"
                     + (f", relative {_rel(c0.get('relative_objective'))} -> {_rel(c1.get('relative_objective'))}"
                        if relative else "") + f"{flag0}{flag}")
        lines += before_after_lines(c0.get("metrics") or {}, c1.get("metrics") or {}, c0.get("metrics_raw") or {},
                                    c1.get("metrics_raw") or {}, keys=PAPER_KEYS, indent="    ")[1:]
    return lines
