"""Simulation and optimisation studies of a scenario: the glue between the simulator and the optimiser.

``frogmbs.optimize`` never imports the simulator; this module does both: it turns a design vector into a scenario,
builds the frog's contact tables, runs the vehicle through it and scores the run (paper Eq. 13, 16-17).

- :func:`simulate` runs one scenario and returns a :class:`~frogmbs.simulation.result.SimulationResult`.
- :class:`DesignEvaluator` is the picklable ``evaluate(design) -> Evaluation`` of the optimiser: every call builds
  its own frog, tables and Exudyn model (nothing global is shared between particles), and any failure becomes a
  failed evaluation with its reason instead of an exception.
- :func:`run_optimization` runs the PSO with a local process pool or a Dask cluster and checkpoints every iteration.
"""

from __future__ import annotations

import functools
import logging
import math
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from collections.abc import Sequence
from typing import Callable

import numpy as np

from .io.scenario import Scenario, scenario_from_values, with_values

__all__ = [
    "simulate",
    "diverging_route",
    "design_space",
    "design_vector",
    "scenario_with_design",
    "objective_weights",
    "DesignEvaluator",
    "CaseSetEvaluator",
    "case_references",
    "CaseGroupTask",
    "score_run",
    "raw_metrics",
    "table_key",
    "run_optimization",
    "flexible_track",
    "track_report",
    "warm_kernels",
    "WARM_PARTS",
]

log = logging.getLogger(__name__)

_CREEP = {"kalker-she": "shen_hedrick_elkins", "fastsim": "fastsim"}


def simulate(scenario: Scenario, *, table=None, progress: Callable[[float], None] | None = None,
             max_wall_time: float = 120.0, rails=None, track=None):
    """Run the scenario's vehicle through its frog at constant speed.

    Parameters
    ----------
    scenario : Scenario
        The case (frog design, vehicle, speed, direction, friction, creep model, step, force filter of the
        metrics).
    table : ContactTable, optional
        Contact tables of the frog; built from the scenario when omitted.
    progress : callable, optional
        ``progress(fraction)`` called during the run.
    max_wall_time : float
        The run stops with status 'failed' after this much wall time. [s]
    rails : RailParameters, optional
        The equivalent rail masses of the lumped track instead of the scenario's ``run.rails`` set (e.g.
        :func:`frogmbs.model.rails.rails_with_pad`).
    track : FlexibleTrack, optional
        The flexible track to run on instead of the scenario's (:func:`flexible_track`; e.g. a variant of its
        lateral model for a study, ``bench/bench_lateral.py``).
    """
    from . import api
    from .simulation.simulator import InitialPerturbation

    if table is None:
        table = api.contact_table(scenario)
    run = scenario.run
    sim = _simulator(scenario, max_wall_time, rails, track)
    pert = InitialPerturbation(wheelset_lateral=(run.initial_lateral,) * 4)
    return sim.run(table, run.speed, run.direction, perturbation=pert, progress=progress,
                   force_filter=run.force_filter, route=diverging_route(scenario), run_in=run.curve_run_in)


def _simulator(scenario: Scenario, max_wall_time: float = 120.0, rails=None, track=None):
    """The :class:`~frogmbs.simulation.simulator.Simulator` of the scenario (vehicle, rails, step, contact settings,
    track model), as :func:`simulate` runs it."""
    from .model.parameters import ContactSettings, SolverSettings
    from .simulation.simulator import Simulator

    run = scenario.run
    sim = Simulator(
        vehicle=run.vehicle,
        rails=run.rails if rails is None else rails,
        solver_settings=SolverSettings(step_size=run.time_step, max_wall_time=max_wall_time),
        contact_settings=ContactSettings(friction=run.friction, poisson=scenario.track.poisson,
                                         shear_modulus=scenario.track.young / (2 * (1 + scenario.track.poisson)),
                                         creep_model=_CREEP[run.creep_model],
                                         contact_damping=run.contact_damping),
    )
    sim.track = flexible_track(scenario) if track is None else track
    return sim


#: The parts of :func:`warm_kernels`: independent sets of numba kernels, compiled in parallel by a pool.
WARM_PARTS = ("dynamics", "tables")


def warm_kernels(values: dict, base_dir: str | None, part: str) -> float:
    """Compile (or load from numba's on-disk cache) the numba kernels that simulating the scenario ``values`` uses,
    so that the processes started after it load them instead of each compiling them again (:mod:`frogmbs._numba_cache`;
    docs/optimization.md). ``part`` (:data:`WARM_PARTS`): ``"dynamics"`` runs 10 ms of the scenario's vehicle,
    contact and track settings over an analytic cone table (the contact and flexible-track kernels, the statics,
    the metrics' filter); ``"tables"`` builds the scenario's contact table (the table kernels of its normal model).
    Returns the CPU time it took. [s]"""
    c0 = time.process_time()
    sc = scenario_from_values(values, base_dir=Path(base_dir) if base_dir else None)
    if part == "dynamics":
        from .model._testing import cone_table

        _simulator(sc).run(cone_table(), sc.run.speed, duration=0.01)
    elif part == "tables":
        from . import api

        api.contact_table(sc)
    else:
        raise ValueError(f"part must be one of {WARM_PARTS}, got {part!r}")
    return time.process_time() - c0


def diverging_route(scenario: Scenario):
    """The scenario's :class:`~frogmbs.geometry.route.DivergingRoute` (lead curve and check rail), or None on the main
    route. Radius, curve end and speed limit as given or the turnout's published ones
    (:func:`frogmbs.io.scenario.diverging_values`)."""
    if scenario.run.route != "diverging":
        return None
    from .geometry.route import DivergingRoute
    from .io.scenario import diverging_values

    radius, end, _ = diverging_values(scenario.values)
    return DivergingRoute.for_frog(radius, end, scenario.frog, scenario.track.gauge, scenario.track.flange_back)


def flexible_track(scenario: Scenario, *, always: bool = False):
    """The scenario's flexible track (:class:`frogmbs.model.track.FlexibleTrack`), or None for ``track.model =
    "lumped"`` (unless ``always``: then the flexible track the scenario would use)."""
    t = scenario.values.get("track", {})
    if t.get("model", "lumped") != "flexible" and not always:
        return None
    import dataclasses

    from .model.track import LATERAL_MODELS, FlexibleTrack, SupportParameters

    sp = dataclasses.replace(SupportParameters(), spacing=t["support_spacing"], pad_stiffness=t["pad_stiffness"],
                             ballast_stiffness=t["ballast_stiffness"], subgrade_stiffness=t["subgrade_stiffness"])
    return FlexibleTrack.for_lateral_model(t.get("lateral_model", LATERAL_MODELS[0]), support=sp).validate()


def track_report(scenario: Scenario, freqs=None, *, reference: bool = False) -> dict:
    """Receptances and resonances of the scenario's flexible track (``frogmbs track``; ``docs/dynamics.md`` 12).

    The panel is laid out around the frog (``x_start`` .. ``x_key_end`` of the crossing geometry), as in a run.
    Receptances at the panel's centre on the stock-rail side (above a support and at mid-span, vertical and
    lateral), vertically on the frog side at the middle of the crossing, and of the lumped model's equivalent
    rail mass (stock side) for comparison; with ``reference`` also the exact frequency-domain solution of the same
    discretely supported beam (:func:`frogmbs.model.track.exact_receptance`, a few seconds).

    Returns a dict with ``peaks_hz`` (``rail_on_pad``, ``pinned_pinned``, ``track_on_ballast``,
    ``sleeper_on_ballast``), ``pinned_pinned_closed_form_hz``, ``effective`` (Rayleigh stiffness/masses), and
    ``receptance`` (``frequency_hz`` and complex arrays per channel). [Hz, m/N]
    """
    from . import api
    from .model.rails import rail_parameters
    from .model.track import (build_track_model, centre_points, effective_parameters, exact_receptance,
                              pinned_pinned_frequency, receptance_peaks, support_cut_on, track_receptance)

    ft = flexible_track(scenario, always=True)
    cr = api.crossing(scenario)
    x_frog = (float(cr.x_start), float(cr.x_key_end))
    model = build_track_model(ft, x_frog)
    f = np.geomspace(10.0, 3000.0, 240) if freqs is None else np.asarray(freqs, dtype=float)
    rec = track_receptance(model, f, side=0)
    xs, xm = centre_points(model.panel)
    xc = 0.5 * (x_frog[0] + x_frog[1])
    rec["frog_vertical_crossing"] = model.receptance(1, xc, f, "vertical")
    side = rail_parameters(scenario.run.rails).stock
    om = 2 * np.pi * f
    rec["lumped_vertical"] = 1.0 / (side.k_vertical - om ** 2 * side.mass_vertical + 1j * om * side.c_vertical)
    if reference:
        ends = (model.panel.nodes[0], model.panel.nodes[-1])
        rec["exact_vertical_support"] = exact_receptance(ft, model.panel.supports, ends, xs, f)
        rec["exact_vertical_midspan"] = exact_receptance(ft, model.panel.supports, ends, xm, f)
    peaks = receptance_peaks(f, rec["vertical_support"], rec["vertical_midspan"],
                             rail_on_pad=float(support_cut_on(ft)[2]))
    return {
        "peaks_hz": peaks,
        "pinned_pinned_closed_form_hz": pinned_pinned_frequency(ft.rail, ft.support.spacing),
        "effective": {"stock_side": effective_parameters(model, 0, xs), "frog_side": effective_parameters(model, 1, xc)},
        "positions_m": {"support": xs, "midspan": xm, "crossing": xc},
        "modes": [int(s.omega.size) for s in model.sides],
        "receptance": {"frequency_hz": f, **rec},
    }


# ------------------------------------------------------------------------------------------------ designs
def design_space(scenario: Scenario, target: str):
    """The paper's design space for ``target`` ('wing': 9 lifts, Eq. 14-15; 'nose': 6 heights, Eq. 20-21). [m]"""
    from .optimize.problem import nose_height_space, wing_lift_space

    lim = scenario.limits
    if target == "wing":
        return wing_lift_space(h_min=lim.h_min, h_max=min(lim.h_max, scenario.frog.wing_lift_end))
    if target == "nose":
        return nose_height_space(h_A=scenario.frog.nose_height_tip, h_H=scenario.frog.nose_height_end,
                                 h_min=lim.h_min)
    from .errors import InputError

    raise InputError(f"target must be 'wing' or 'nose', got {target!r}")


def design_vector(scenario: Scenario, target: str) -> np.ndarray:
    """The scenario's current key-section values of ``target``. [m]"""
    return np.array(scenario.frog.wing_lifts if target == "wing" else scenario.frog.nose_heights, dtype=float)


def scenario_with_design(scenario: Scenario, target: str, design) -> Scenario:
    """The scenario with the wing lifts or nose heights replaced by ``design`` [m] (validated)."""
    key = "wing_lifts" if target == "wing" else "nose_heights"
    return with_values(scenario, "frog", **{key: tuple(float(v) for v in design)})


def _case_weights(scenario: Scenario, given: list, initial_cases) -> dict:
    """``weighting = 'initial'`` over load cases: each term normalised by its mean over the cases in the initial
    design, the same weights in every case (so the case objectives measure the same weighted force)."""
    from .errors import InputError
    from .optimize.problem import OBJECTIVE_KEYS

    if initial_cases is None:
        ev = CaseSetEvaluator.for_scenario(with_values(scenario, "optimize", weighting="given"),
                                           scenario.optimize.target)
        initial_cases = ev(design_vector(scenario, scenario.optimize.target)).metrics["cases"]
    bad = [c for c in initial_cases if c.get("status") != "ok"]
    if bad:
        raise InputError(f"optimize.weighting = 'initial' needs every case of the initial design, and case "
                         f"{bad[0].get('name')} failed: {bad[0].get('reason')}; use optimize.weighting = 'given'")
    f0 = [float(np.mean([float(c["metrics"][k]) for c in initial_cases])) for k in OBJECTIVE_KEYS]
    for k, v in zip(OBJECTIVE_KEYS, f0):
        if not (math.isfinite(v) and v > 0.0):
            raise InputError(f"optimize.weighting = 'initial': the initial design's mean {k} over the cases is "
                             f"{v!r} N, which cannot normalise its weight (must be > 0); use optimize.weighting = "
                             "'given'")
    scale = sum(f0) / len(f0)
    return {"weighting": "initial", "given": given, "initial_terms_N": f0, "over_cases": "mean",
            "effective": [g * scale / f for g, f in zip(given, f0)]}


def objective_weights(scenario: Scenario, initial_metrics: dict | None = None, *,
                      initial_cases: list | None = None) -> dict:
    """The objective weights an optimisation of ``scenario`` uses (paper Eq. 13, ``optimize.weighting``).

    ``'given'``: ``optimize.weights`` as they are. ``'initial'``: each term normalised by its value ``f_i0`` in the
    scenario's own (initial) design, the given weights acting as importance factors::

        w_i = g_i (S0 / 4) / f_i0,    S0 = f_10 + f_20 + f_30 + f_40

    so ``f = (S0 / 4) sum_i g_i f_i / f_i0``: every term counts by its relative change (a 10 % lower lateral peak
    weighs as much as a 10 % lower vertical one, where with equal weights the vertical peaks, about ten times the
    lateral ones, decide), and with ``g = 1`` the initial design's objective equals its plain sum of forces [N].
    The paper weights its terms "according to order of magnitude and importance" without giving the values.

    With load cases (``optimize.cases``) ``f_i0`` is the term's mean over the cases of the initial design, and the
    same weights apply in every case, so every case objective is the same weighted force and the aggregate
    ('mean', 'worst', 'cvar') compares like with like.

    Parameters
    ----------
    scenario : Scenario
        The optimisation's base case (its design is the initial design).
    initial_metrics : dict, optional
        Metrics of the initial design; simulated when omitted and needed.
    initial_cases : list of dict, optional
        With load cases: the initial design's case records (``metrics['cases']`` of a
        :class:`CaseSetEvaluator` evaluation); simulated when omitted and needed.

    Returns
    -------
    dict
        ``weighting``, ``given`` (g), ``initial_terms_N`` (f_i0, None for 'given') and ``effective`` (w).

    Raises
    ------
    InputError
        With 'initial', if the initial design's run fails or one of its terms is not positive.
    """
    from .errors import InputError
    from .optimize.problem import OBJECTIVE_KEYS

    o = scenario.optimize
    given = [float(w) for w in o.weights]
    if o.weighting == "given":
        return {"weighting": "given", "given": given, "initial_terms_N": None, "effective": list(given)}
    if o.cases:
        return _case_weights(scenario, given, initial_cases)
    if initial_metrics is None:
        res = simulate(scenario)
        if res.status != "ok":
            raise InputError(f"optimize.weighting = 'initial' needs a run of the initial design, which failed: "
                             f"{res.reason}; use optimize.weighting = 'given'")
        initial_metrics = res.metrics
    f0 = [float(initial_metrics[k]) for k in OBJECTIVE_KEYS]
    for k, v in zip(OBJECTIVE_KEYS, f0):
        if not (math.isfinite(v) and v > 0.0):
            raise InputError(f"optimize.weighting = 'initial': the initial design's {k} is {v!r} N, which cannot "
                             "normalise its weight (must be > 0); use optimize.weighting = 'given'")
    scale = sum(f0) / len(f0)
    return {"weighting": "initial", "given": given, "initial_terms_N": f0,
            "effective": [g * scale / f for g, f in zip(given, f0)]}


def case_references(scenario: Scenario, weights: Sequence[float], initial_cases: list) -> list[float]:
    """The per-case reference objectives ``J_i0`` of ``optimize.case_scale = 'initial'``: each case's objective
    (paper Eq. 13 with the effective ``weights`` of :func:`objective_weights`) in the initial design.

    They are computed from the initial design's case metrics with :func:`frogmbs.optimize.problem.objective`, the
    function and weights the case evaluation uses, so the initial design's relative objective ``J_i / J_i0`` is
    exactly 1 in every case (the runs are deterministic).

    Parameters
    ----------
    scenario : Scenario
        The optimisation's scenario (with ``optimize.cases``).
    weights : sequence of 4 floats
        The effective weights w1..w4. [-]
    initial_cases : list of dict
        The initial design's case records (``metrics['cases']`` of a :class:`CaseSetEvaluator` evaluation).

    Returns
    -------
    list of float
        One per case, in the scenario's order. [N for unit weights]

    Raises
    ------
    InputError
        Naming ``optimize.case_scale`` if a case of the initial design failed or its objective is not > 0.
    """
    from .errors import InputError
    from .optimize.problem import check_case_references, objective

    names = [c["name"] for c in scenario.optimize.cases or ()]
    recs = list(initial_cases or ())
    bad = [c for c in recs if c.get("status") != "ok"]
    if bad or len(recs) != len(names):
        why = (f"case {bad[0].get('name')} failed: {bad[0].get('reason')}" if bad
               else f"got {len(recs)} case records for {len(names)} cases")
        raise InputError(f"optimize.case_scale = 'initial' needs every case of the initial design, and {why}; use "
                         "optimize.case_scale = 'none'")
    return check_case_references([objective(c["metrics"], weights) for c in recs], len(names), names)


@dataclass(frozen=True)
class DesignEvaluator:
    """``evaluate(design) -> Evaluation`` for the optimiser: picklable (plain data), builds everything per call.

    Attributes
    ----------
    values : dict
        The base scenario's values (SI), from :attr:`Scenario.values`.
    target : str
        'wing' or 'nose'.
    base_dir : str or None
        Folder of the scenario file (for relative profile or slice paths).
    max_wall_time : float
        Wall-time limit of one simulation. [s]
    """

    values: dict
    target: str
    base_dir: str | None = None
    max_wall_time: float = 120.0

    @classmethod
    def for_scenario(cls, scenario: Scenario, target: str, max_wall_time: float = 120.0) -> "DesignEvaluator":
        base = str(scenario.source.parent) if scenario.source else None
        return cls(values=scenario.values, target=target, base_dir=base, max_wall_time=max_wall_time)

    def scenario(self) -> Scenario:
        return scenario_from_values(self.values, base_dir=Path(self.base_dir) if self.base_dir else None)

    def warmups(self) -> list:
        """Zero-argument tasks that compile the kernels every evaluation needs (:func:`warm_kernels`, one per
        part): a pool runs them at once before its first batch (:func:`frogmbs.optimize.runner.optimize`), so
        its workers load the kernels from numba's cache instead of each compiling them."""
        return [functools.partial(warm_kernels, self.values, self.base_dir, part) for part in WARM_PARTS]

    def __call__(self, design):
        from .optimize.problem import Evaluation, assess

        t0 = time.perf_counter()
        try:
            sc = scenario_with_design(self.scenario(), self.target, design)
            res = simulate(sc, max_wall_time=self.max_wall_time)
        except Exception as exc:  # noqa: BLE001 - one particle's failure must not end the optimisation
            log.debug("evaluation failed: %s", traceback.format_exc())
            return Evaluation.failed(f"{type(exc).__name__}: {exc}")
        return score_run(sc, res, time.perf_counter() - t0)


def score_run(sc: Scenario, res, wall_time_s: float):
    """The :class:`~frogmbs.optimize.problem.Evaluation` of one simulated run of ``sc``: objective with the
    scenario's ``optimize.weights`` (Eq. 13) and its safety limits (Eq. 16-17, edge distance); a failed run or
    non-finite metrics is a failed evaluation. ``metrics`` are the run's metrics plus ``wall_time_s`` [s]."""
    from .optimize.problem import Evaluation, assess

    metrics = dict(res.metrics)
    metrics["wall_time_s"] = wall_time_s
    if res.status != "ok":
        return Evaluation.failed(res.reason or "simulation failed", metrics)
    if not all(math.isfinite(float(v)) for k, v in res.metrics.items()
               if k != "wheel_field_edge_distance_min_m"):  # +inf: no carrying contact at all
        return Evaluation.failed("non-finite metrics", metrics)
    lim = sc.limits
    ev = assess(res.metrics, sc.optimize.weights, lim.derailment_coefficient, lim.wheel_load_reduction,
                lim.wheel_field_edge_distance_min)
    return Evaluation(objective=ev.objective, feasible=ev.feasible, status=ev.status, reason=ev.reason,
                      metrics=metrics)


def raw_metrics(res) -> dict:
    """The unfiltered metrics of a run, from the same time series as its metrics: ``info['metrics_unfiltered']``
    with a force filter, else the metrics themselves (already raw)."""
    return dict((res.info or {}).get("metrics_unfiltered") or res.metrics)


#: Keys that do not change the contact tables (the dynamics, the run, the safety limits, the report's shifts):
#: cases that differ only in these share one table (:func:`table_key`). None = the whole section.
TABLE_FREE_KEYS: dict = {
    "scenario": None, "run": None, "optimize": None,
    "limits": ("derailment_coefficient", "wheel_load_reduction", "wheel_field_edge_distance_min"),
    "track": ("model", "support_spacing", "pad_stiffness", "ballast_stiffness", "subgrade_stiffness"),
    "contact": ("lateral_shifts",),
}


def table_key(values: dict) -> str:
    """What the contact tables of scenario ``values`` depend on (profiles and wear, rail inclination, elastic
    constants, frog design and its limits, the table resolution), as text: equal keys, equal tables
    (:func:`frogmbs.api.contact_table` reads nothing else)."""
    import json

    keep = {}
    for sec, keys in values.items():
        free = TABLE_FREE_KEYS.get(sec, ())
        if free is None:
            continue
        keep[sec] = {k: (list(v) if isinstance(v, tuple) else v) for k, v in sorted(keys.items()) if k not in free}
    return json.dumps(keep, sort_keys=True)


@dataclass(frozen=True)
class CaseSetEvaluator:
    """``evaluate(design) -> Evaluation`` over the scenario's load cases (``[[optimize.cases]]``), composite for the
    runner (:func:`frogmbs.optimize.runner.is_composite`).

    The cases are grouped by their contact tables (:func:`table_key`: the wheel profile and its wear change them;
    direction, speed, lateral offset, friction and the track model do not). :meth:`parts` gives one task per group:
    it builds the group's table once for the design and runs the group's cases on it, so a design costs one table
    per group plus one crossing per case; the groups of all designs of a batch run in parallel. :meth:`combine`
    scores the design with :func:`frogmbs.optimize.problem.assess_cases` (``optimize.aggregate``; infeasible if any
    case is unsafe, failed if any case failed). Plain data, picklable, as :class:`DesignEvaluator`.

    Attributes
    ----------
    values : dict
        The base scenario's values (SI) with its ``optimize.cases``.
    target : str
        'wing' or 'nose'.
    base_dir : str or None
        Folder of the scenario file (for relative profile or slice paths).
    max_wall_time : float
        Wall-time limit of one simulation. [s]
    reference : tuple of float or None
        Per case its objective in the initial design (:func:`case_references`, ``optimize.case_scale =
        'initial'``): the cases are aggregated relative to it (dimensionless). None: as they are.
    """

    values: dict
    target: str
    base_dir: str | None = None
    max_wall_time: float = 120.0
    reference: tuple | None = None

    @classmethod
    def for_scenario(cls, scenario: Scenario, target: str, max_wall_time: float = 120.0,
                     reference: Sequence[float] | None = None) -> "CaseSetEvaluator":
        from .errors import InputError

        if not scenario.optimize.cases:
            raise InputError("CaseSetEvaluator needs a scenario with optimize.cases; use DesignEvaluator")
        base = str(scenario.source.parent) if scenario.source else None
        return cls(values=scenario.values, target=target, base_dir=base, max_wall_time=max_wall_time,
                   reference=None if reference is None else tuple(float(v) for v in reference))

    def scenario(self) -> Scenario:
        return scenario_from_values(self.values, base_dir=Path(self.base_dir) if self.base_dir else None)

    @property
    def names(self) -> list[str]:
        """The case names, in order."""
        return [c["name"] for c in self.values["optimize"]["cases"]]

    def groups(self) -> list[tuple[int, ...]]:
        """Indices of the cases that share a contact table, groups in the order of their first case."""
        from .io.scenario import _case_values

        keys: dict[str, list[int]] = {}
        for i, c in enumerate(self.values["optimize"]["cases"]):
            keys.setdefault(table_key(_case_values(self.values, c)), []).append(i)
        return [tuple(v) for v in keys.values()]

    def check(self, design) -> None:
        """Check before a run that the frog of ``design`` takes every case's wheelset (the wheel profiles and the
        fit of :func:`frogmbs.geometry.frog.check_wheelset_fit`, once per table group).

        Raises
        ------
        InputError
            Naming the first case (index and name) whose wheel or fit is refused, with the reason.
        """
        from . import api
        from .errors import InputError
        from .io.scenario import load_cases

        sc = self.scenario()
        for g in self.groups():
            case = load_cases(sc, [g[0]])[0]
            try:
                api.crossing(scenario_with_design(case.scenario, self.target, design))
            except Exception as exc:  # noqa: BLE001 - re-raised with the case named
                raise InputError(f"optimize.cases[{g[0]}] ({case.name}): {exc}") from None

    def parts(self, design) -> list["CaseGroupTask"]:
        """One task per table group (see the class docstring)."""
        d = tuple(float(v) for v in design)
        return [CaseGroupTask(self, d, g) for g in self.groups()]

    def combine(self, design, outcomes):
        """The design's evaluation from its groups' outcomes (lists of case records, or a
        :class:`~frogmbs.optimize.runner.PartFailure` for a group whose task raised or whose worker died)."""
        from .optimize.problem import assess_cases

        cases = self.values["optimize"]["cases"]
        records: list[dict | None] = [None] * len(cases)
        for g, out in zip(self.groups(), outcomes):
            if isinstance(out, list) and len(out) == len(g):
                for i, r in zip(g, out):
                    records[i] = r
            else:
                why = getattr(out, "reason", None) or f"the case group returned {type(out).__name__}"
                for i in g:
                    records[i] = _case_record(cases[i], None, why)
        from .io.scenario import case_weights

        o = self.values["optimize"]
        return assess_cases(records, o.get("aggregate") or "mean", o.get("cvar_alpha", 0.75),
                            reference=self.reference, weights=case_weights(self.values))

    def __call__(self, design):
        from .optimize.runner import _call_part

        return self.combine(design, [_call_part(p) for p in self.parts(design)])


def _case_record(case: dict, ev, reason: str = "", raw: dict | None = None, **extra) -> dict:
    """One case's entry of a design's evaluation (``metrics['cases']``)."""
    if ev is None:
        return {"name": case["name"], "overrides": dict(case["overrides"]), "status": "failed", "reason": reason,
                "objective": math.nan, "feasible": False, "metrics": {}, "metrics_raw": {}, **extra}
    return {"name": case["name"], "overrides": dict(case["overrides"]), "status": ev.status, "reason": ev.reason,
            "objective": float(ev.objective), "feasible": bool(ev.feasible), "metrics": dict(ev.metrics),
            "metrics_raw": dict(raw or {}), **extra}


@dataclass(frozen=True)
class CaseGroupTask:
    """One design's cases that share a contact table: builds the table once, runs every case on it.

    Calling it returns a list of case records (``name``, ``overrides`` (SI), ``status``, ``reason``, ``objective``,
    ``feasible``, ``metrics`` (at the case's force filter, with ``wall_time_s``: the run's, the first case's also
    the table's), ``metrics_raw`` (unfiltered, from the same run)); a failing table or run fails its cases, it
    never raises for them."""

    evaluator: CaseSetEvaluator
    design: tuple
    indices: tuple

    def __call__(self) -> list[dict]:
        from . import api
        from .io.scenario import load_cases

        ev = self.evaluator
        cases = ev.values["optimize"]["cases"]
        t0 = time.perf_counter()
        try:
            loaded = load_cases(ev.scenario(), self.indices)
            scs = [scenario_with_design(c.scenario, ev.target, self.design) for c in loaded]
            table = api.contact_table(scs[0])
        except Exception as exc:  # noqa: BLE001 - the group's cases fail, the optimisation goes on
            log.debug("case group failed: %s", traceback.format_exc())
            return [_case_record(cases[i], None, f"{type(exc).__name__}: {exc}") for i in self.indices]
        t_table = time.perf_counter() - t0
        out = []
        for k, (i, sc) in enumerate(zip(self.indices, scs)):
            t1 = time.perf_counter()
            try:
                res = simulate(sc, table=table, max_wall_time=ev.max_wall_time)
            except Exception as exc:  # noqa: BLE001
                log.debug("case failed: %s", traceback.format_exc())
                out.append(_case_record(cases[i], None, f"{type(exc).__name__}: {exc}"))
                continue
            score = score_run(sc, res, time.perf_counter() - t1 + (t_table if k == 0 else 0.0))
            out.append(_case_record(cases[i], score, raw=raw_metrics(res) if res.status == "ok" else {}))
        return out


# ------------------------------------------------------------------------------------------------ optimisation
def make_optimizer(scenario: Scenario, *, target: str | None = None, algorithm: str | None = None,
                   particles: int | None = None, iterations: int | None = None, evaluations: int | None = None,
                   seed: int | None = None, include_initial: bool = True):
    """The configured optimiser of a study, validated (nothing simulated).

    ``algorithm`` (default the scenario's ``optimize.algorithm``) picks the class; the budget is ``evaluations``
    (default ``optimize.evaluations``, else ``particles x iterations``) simulations for every algorithm. The PSO
    keeps N = ``particles`` and T_max = ``iterations`` (with only ``evaluations`` given, T_max = ceil(E / N)); the
    GWO, SCA, HHO, WOA, AOA and DE populations and the CMA-ES population are ``particles``; the Kriging batch is
    ``optimize.batch``, its search region ``optimize.trust_region`` (restarting with the side
    ``optimize.tr_restart_length``, candidates made feasible by ``optimize.tr_sampling``), its length-scale
    bound ``optimize.length_scale_max`` and its coordinates ``optimize.kriging_space``. Every algorithm starts from the scenario's design when ``include_initial``.

    Returns
    -------
    (Optimizer, DesignSpace)

    Raises
    ------
    InputError
        For an unknown algorithm, or a budget below what the algorithm needs to start (naming ``evaluations``,
        the minimum and the value).
    """
    import math

    from .errors import InputError
    from .io.scenario import SCHEMA
    from .optimize.algorithms import ALGORITHMS, make_optimizer as _make

    o = scenario.optimize
    target = target or o.target
    algorithm = algorithm or o.algorithm
    if algorithm not in ALGORITHMS:
        raise InputError(f"algorithm must be one of {', '.join(ALGORITHMS)}, got {algorithm!r}")
    iterations_given = iterations is not None
    particles = o.particles if particles is None else particles
    iterations = o.iterations if iterations is None else iterations
    evaluations = o.evaluations if evaluations is None else evaluations
    for name, value in (("particles", particles), ("iterations", iterations), ("seed", seed),
                        ("evaluations", evaluations)):
        f = SCHEMA["optimize"][name]
        if value is not None and (isinstance(value, bool) or not isinstance(value, (int, np.integer))
                                  or not f.low <= value <= f.high):
            raise InputError(f"{name} must be an integer in [{f.low}, {f.high}], got {value!r}")
    space = design_space(scenario, target)
    seed = o.seed if seed is None else seed
    init = [design_vector(scenario, target)] if include_initial else None
    budget = int(evaluations) if evaluations is not None else int(particles) * int(iterations)
    if algorithm == "pso":
        if evaluations is not None and not iterations_given:
            iterations = max(math.ceil(budget / particles), 1)
        opt = _make("pso", n_particles=particles, max_iterations=iterations, v_max=o.v_max, c1=o.c1, c2=o.c2,
                    w_max=o.w_max, w_min=o.w_min, boundary=o.boundary, seed=seed, initial_positions=init,
                    max_evaluations=budget)
    elif algorithm == "cmaes":
        opt = _make("cmaes", population=particles if particles >= 2 else None, max_evaluations=budget, seed=seed,
                    initial_positions=init)
    elif algorithm == "kriging":
        opt = _make("kriging", batch_size=o.batch, trust_region=bool(o.trust_region),
                    length_scale_max=float(o.length_scale_max),
                    tr_restart_length=float(o.tr_restart_length), tr_sampling=str(o.tr_sampling),
                    kriging_space=str(o.kriging_space), tr_restart_global=int(o.tr_restart_global),
                    max_evaluations=budget,
                    seed=seed, initial_positions=init)
    else:
        opt = _make(algorithm, n_agents=particles, max_evaluations=budget, seed=seed, initial_positions=init)
    opt.space_ = space  # validate now, before any simulation (setup() does it again on a copy)
    try:
        opt._validate(space)
        need = opt.min_evaluations()
    finally:
        del opt.space_
    if budget < need:
        raise InputError(f"evaluations must be >= {need} for the {algorithm} algorithm (its first batch: "
                         f"{'the initial design' if algorithm == 'kriging' else 'one population'}), got {budget}")
    return opt, space


def run_optimization(scenario: Scenario, *, target: str | None = None, particles: int | None = None,
                     iterations: int | None = None, seed: int | None = None, workers: int | None = None,
                     scheduler: str | None = None, checkpoint_dir=None, resume: bool = False,
                     progress: bool = True, callbacks=(), include_initial: bool = True,
                     algorithm: str | None = None, evaluations: int | None = None):
    """Optimise the scenario's wing lifts or nose heights with the paper's PSO or another algorithm.

    Parameters
    ----------
    scenario : Scenario
        Base case; its ``optimize`` section gives the defaults of the arguments below.
    target : {'wing', 'nose'}, optional
        Design variables.
    particles, iterations, seed : int, optional
        Swarm size N, iterations T_max and the random seed.
    workers : int, optional
        Local worker processes (default: one per core). 1 evaluates serially in this process.
    scheduler : str, optional
        Address of a Dask scheduler (``tcp://host:8786``): evaluate on that cluster instead.
    checkpoint_dir : path, optional
        Where the state is written after every iteration.
    resume : bool
        Continue from the checkpoint in ``checkpoint_dir``.
    include_initial : bool
        Start one particle at the scenario's current design (the rest at random, as the paper does), so the
        swarm has a feasible reference from the first iteration when the current design is safe.
    algorithm : str, optional
        ``pso`` (default: the scenario's ``optimize.algorithm``), ``gwo``, ``sca``, ``hho``, ``woa``, ``aoa``,
        ``cmaes``, ``de`` or ``kriging`` (see :func:`make_optimizer`).
    evaluations : int, optional
        Simulation budget (default ``optimize.evaluations``, else particles x iterations).

    Returns
    -------
    (OptimizationResult, DesignSpace, DesignEvaluator)
        The evaluator scores with the effective weights of :func:`objective_weights` (with
        ``optimize.weighting = 'initial'`` the initial design is simulated once first to find them).
    """
    import os

    from .optimize.runner import dask_executor, evaluate_designs, local_executor, optimize

    from .errors import InputError
    from .io.scenario import SCHEMA

    target = target or scenario.optimize.target
    opt, space = make_optimizer(scenario, target=target, algorithm=algorithm, particles=particles,
                                iterations=iterations, evaluations=evaluations, seed=seed,
                                include_initial=include_initial)
    if workers is not None and (isinstance(workers, bool) or not isinstance(workers, (int, np.integer))
                                or workers < 1):
        raise InputError(f"workers must be an integer >= 1, got {workers!r}")
    if scheduler:
        executor = dask_executor(scheduler)
    else:
        n = workers or os.cpu_count() or 1
        executor = None if n == 1 else (lambda: local_executor(n))
    if scenario.optimize.cases:  # load cases: the initial design's cases (for the weights) on the same executor
        CaseSetEvaluator.for_scenario(scenario, target).check(design_vector(scenario, target))
        initial_cases = None
        relative = scenario.optimize.case_scale == "initial"
        if scenario.optimize.weighting == "initial" or relative:
            ev0 = CaseSetEvaluator.for_scenario(with_values(scenario, "optimize", weighting="given"), target)
            initial_cases = evaluate_designs(ev0, [design_vector(scenario, target)], executor)[0].metrics.get("cases")
            if not initial_cases:
                key = "weighting" if scenario.optimize.weighting == "initial" else "case_scale"
                raise InputError(f"optimize.{key} = 'initial' needs a run of the initial design's cases, which "
                                 f"failed; use optimize.{key} = '{'given' if key == 'weighting' else 'none'}'")
        weights = objective_weights(scenario, initial_cases=initial_cases)
        evaluate = CaseSetEvaluator.for_scenario(
            with_values(scenario, "optimize", weights=tuple(weights["effective"]), weighting="given"), target,
            reference=case_references(scenario, weights["effective"], initial_cases) if relative else None)
    else:
        weights = objective_weights(scenario)
        evaluate = DesignEvaluator.for_scenario(
            with_values(scenario, "optimize", weights=tuple(weights["effective"]), weighting="given"), target)
    result = optimize(opt, space, evaluate, executor, checkpoint_dir=checkpoint_dir, resume=resume,
                      progress=progress, callbacks=callbacks,
                      objective_unit=(1.0, "(relative, -)") if getattr(evaluate, "reference", None) else (1e-3, "kN"))
    return result, space, evaluate
