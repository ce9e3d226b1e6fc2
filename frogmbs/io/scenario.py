"""Scenario files: TOML with a validated schema and explicit units, converted to SI here and only here.

A scenario describes one case: the track and wheelset, the frog (parametric, or a slice-defined crossing), the
design limits, the run (vehicle, speed, direction), the contact-table resolution and the optimisation settings.
Every dimensional key carries its unit in brackets, e.g. ``"speed [km/h]" = 80`` or ``"wing_lifts [mm]" = [...]``;
a key without its unit, an unknown key, a unit of the wrong kind or a value out of range is an error that names
the file, the key, the allowed range with its unit and the value received.

See ``docs/scenarios.md`` for the full key list (generated from :data:`SCHEMA`).
"""

from __future__ import annotations

import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

from ..errors import ScenarioError
from ..geometry.frog import FrogDesign
from ..geometry.track import WheelsetTrack

__all__ = [
    "SCHEMA",
    "Scenario",
    "RunSettings",
    "ContactSettings",
    "OptimizeSettings",
    "Limits",
    "LoadCase",
    "case_values",
    "case_weights",
    "load_cases",
    "load_scenario",
    "scenario_from_dict",
    "scenario_from_values",
    "apply_overrides",
    "dump_scenario",
    "scenario_to_toml",
    "schema_markdown",
]

# unit name -> (dimension, factor to SI)
UNITS: dict[str, tuple[str, float]] = {
    "m": ("length", 1.0), "mm": ("length", 1e-3),
    "m/s": ("speed", 1.0), "km/h": ("speed", 1.0 / 3.6),
    "Pa": ("pressure", 1.0), "MPa": ("pressure", 1e6), "GPa": ("pressure", 1e9),
    "s": ("time", 1.0), "ms": ("time", 1e-3),
    "Hz": ("frequency", 1.0), "kHz": ("frequency", 1e3),
    "N/m": ("stiffness", 1.0), "kN/mm": ("stiffness", 1e6), "MN/m": ("stiffness", 1e6),
    "s/m": ("slowness", 1.0),
    "deg": ("angle", math.pi / 180.0), "rad": ("angle", 1.0),
    "-": ("none", 1.0),
}


@dataclass(frozen=True)
class Field:
    """One scenario key: its kind, unit, allowed range (in the display unit) and meaning."""

    kind: str  # float, int, str, floats, bool
    unit: str | None  # display unit; None for dimensionless/str
    default: Any
    doc: str
    low: float | None = None
    high: float | None = None
    choices: tuple[str, ...] | None = None
    length: int | None = None
    low_open: bool = False
    high_open: bool = False
    min_length: int | None = None
    """floats: fewest values (e.g. 1: not empty)."""
    text: str = "line"
    """str: 'line' (one line, no control characters: names, choices, paths) or 'text' (free text: newlines and
    tabs allowed, every control character escaped when the scenario is written)."""
    default_text: str | None = None
    """What the key reference says for a key whose default depends on other keys (default None)."""
    choices_from: Callable[[], tuple[str, ...]] | None = None
    """str: the allowed values come from a registry (called at validation, e.g. the vehicle parameter sets)."""
    max_chars: int = 10000


F = Field


def _vehicles() -> tuple[str, ...]:
    from ..model.parameters import available_vehicles

    return available_vehicles()


#: The optimisers' names, in the order of ``frogmbs.optimize.algorithms.ALGORITHMS`` (a test checks that both
#: agree): listed here so that validating ``optimize.algorithm`` (which every saved ``scenario.toml`` holds) does
#: not import the optimisation package and its runner (40-80 ms of a command's start).
ALGORITHM_NAMES: tuple[str, ...] = ("pso", "gwo", "sca", "hho", "woa", "aoa", "de", "cmaes", "kriging")


def _rail_sets() -> tuple[str, ...]:
    from ..model.rails import available_rails

    return available_rails()


#: The running speeds the simulator accepts (frogmbs.simulation.simulator checks 0.5-100 m/s). [km/h]
SPEED_RANGE_KMH = (1.8, 360.0)
#: Most integration steps of one crossing: above, the record (1.3 kB a step) and the time series grow beyond
#: about 0.6 GB and the run beyond the simulator's wall-time limit.
MAX_STEPS = 500_000
#: The scenario schema: section -> key -> Field. Defaults are the paper's case (No. 12 turnout, 60 kg/m rail,
#: metro vehicle at 80 km/h on the main route, facing).
SCHEMA: dict[str, dict[str, Field]] = {
    "scenario": {
        "name": F("str", None, "unnamed scenario", "Short title of the case."),
        "description": F("str", None, "", "Free text (several lines allowed).", text="text"),
    },
    "track": {
        "gauge": F("float", "mm", 1435.0, "Track gauge between the gauge points.", 1000, 1700),
        "gauge_depth": F("float", "mm", 14.0, "Depth of the gauge point below the rail top (EN 13848-1: 14 mm).",
                         5.0, 25.0),
        "flange_back": F("float", "mm", 1360.0, "Wheelset back-to-back distance.", 1300, 1420),
        "nominal_radius": F("float", "mm", 420.0, "Nominal rolling radius (paper Table 2: 0.42 m).", 300, 600),
        "wheel": F("str", None, "S1002", "Wheel profile: built-in name (S1002), a worn built-in profile (S1002_hollow_2mm, S1002_flange_1mm, S1002_hollow_3mm_flange_2mm; frogmbs.geometry.wear) or a profile file: SIMPACK .prw, MiniProf .whl (or a MiniProf CSV export with its header), two-column .csv/.txt/.dat."),
        "rail": F("str", None, "60E1", "Rail profile: built-in name (60E1, UIC60) or a profile file: SIMPACK .prr, MiniProf .ban (or a MiniProf CSV export with its header), two-column .csv/.txt/.dat."),
        "wheel_flange_back": F("float", "mm", None, "Wheel profile files only: lateral position of the flange back "
                               "face from the tape circle (EN 13715 wheels such as S1002: -70 mm). Default: from "
                               "the file (a SIMPACK header naming an EN 13715 profile gives -70 mm; otherwise the "
                               "first data point).", -100.0, -30.0),
        "wheel_rim_width": F("float", "mm", 135.0, "Built-in wheel: flange back to outer rim face (EN 13715 draws "
                             "S1002 on a 135 mm rim).", 125.0, 150.0),
        "wheel_chamfer": F("float", "mm", 5.0, "Built-in wheel: lateral size of the outer rim chamfer (EN 13715: "
                           "5 mm x 45 deg, starting at S = 60 mm where the S1002 tread ends).", 0.0, 10.0),
        "wheel_chamfer_angle": F("float", "deg", 45.0, "Built-in wheel: angle of the outer chamfer face to the wheel "
                                 "axis.", 20.0, 70.0),
        "wheel_chamfer_edge_radius": F("float", "mm", 3.0, "Built-in wheel: radius of the broken edge between the "
                                       "tread cone and the outer chamfer (0 = sharp, as the standard draws it).",
                                       0.0, 10.0),
        "wheel_hollow_depth": F("float", "mm", 0.0, "Hollow tread wear of the wheel profile (built-in or file): "
                                "the deepest radial wear, leaving a false flange on the field side "
                                "(frogmbs.geometry.wear; shape: wheel_hollow_shape; docs/contact.md). 0 = new.",
                                0.0, 5.0),
        "wheel_hollow_shape": F("str", None, "rail", "Shape of the hollow: 'rail' (worn by the scenario's rail head "
                                "swept over +/-3 mm of lateral shift, spread over a 5 mm contact patch: never more "
                                "concave than the rail) or 'cos2' (an assumed cos^2 band wheel_hollow_width wide, "
                                "centred on the tape circle). Neither is a published shape (docs/contact.md).",
                                choices=("rail", "cos2")),
        "wheel_hollow_width": F("float", "mm", 70.0, "wheel_hollow_shape = 'cos2' only: width of the hollow-worn "
                                "band (a wider band is flatter and gives a lower conicity, docs/contact.md).",
                                20.0, 100.0),
        "wheel_flange_wear": F("float", "mm", 0.0, "Flange wear of the wheel profile: reduction of the flange "
                               "thickness Sd (EN 15313, 10 mm above the tape circle); S1002 32.5 mm -> 32.5 - "
                               "this (frogmbs.geometry.wear). 0 = new.", 0.0, 8.0),
        "profile_file_units": F("str", None, "mm", "Units of two-column profile files (not SIMPACK or MiniProf files, "
                                "which carry their own).", choices=("m", "mm")),
        "profile_file_z": F("str", None, "up", "Vertical axis of two-column profile files (not SIMPACK or MiniProf "
                            "files, which carry their own).", choices=("up", "down")),
        "cant": F("float", "-", 1.0 / 40.0, "Rail inclination (slope) towards the track centre: 1/40, 1/20 or 0.",
                  0.0, 0.1),
        "young": F("float", "GPa", 210.0, "Young's modulus of wheel and rail steel.", 50, 400),
        "poisson": F("float", "-", 0.28, "Poisson's ratio of wheel and rail steel.", 0.0, 0.5, high_open=True),
        "model": F("str", None, "lumped", "Track dynamics: 'lumped' (the paper's equivalent rail mass under each "
                   "wheel, Eq. 1-3) or 'flexible' (discretely supported Timoshenko rails over the frog, reduced to "
                   "their modes; docs/dynamics.md section 12).", choices=("lumped", "flexible")),
        "lateral_model": F("str", None, "modes_2500hz", "Flexible track, lateral/torsional response: "
                           "'modes_2500hz' (modes to 2.5 kHz with their static correction, the relaxed (transient) "
                           "lateral creepage and the rail's roll rate in the creepages: lateral receptance valid "
                           "through the lateral pinned-pinned band, to 620 Hz; docs/dynamics.md 12.10, 12.11) or "
                           "'modes_800hz' (modes to 800 Hz, steady creepage without the roll rate: valid to 300 Hz; "
                           "the default before).", choices=("modes_2500hz", "modes_800hz")),
        "support_spacing": F("float", "m", 0.6, "Flexible track: sleeper/bearer spacing (Zhai, Wang & Lin 2004).",
                             0.3, 1.2),
        "pad_stiffness": F("float", "MN/m", 65.0, "Flexible track: rail pad vertical stiffness per support.",
                           0.0, 1e5, low_open=True),
        "ballast_stiffness": F("float", "MN/m", 137.75, "Flexible track: ballast stiffness per support.",
                               0.0, 1e5, low_open=True),
        "subgrade_stiffness": F("float", "MN/m", 77.5, "Flexible track: subgrade stiffness per support.",
                                0.0, 1e5, low_open=True),
    },
    "frog": {
        "crossing_number": F("float", "-", 12.0, "Crossing number N of the 1:N frog.", 1.0, 100.0, low_open=True),
        "wing_lifts": F("floats", "mm", [v * 1e3 for v in FrogDesign().wing_lifts],
                        "Wing-rail lifts h1..h9 at key sections B..J (paper Eq. 14-15).", length=9),
        "wing_lift_end": F("float", "mm", 5.0, "Wing-rail lift at section K and beyond.", 0.0, 20.0,
                           low_open=True),
        "nose_heights": F("floats", "mm", [v * 1e3 for v in FrogDesign().nose_heights],
                          "Nose-rail lowering h1..h6 at key sections B..G (paper Eq. 20-21).", length=6),
        "nose_height_tip": F("float", "mm", 6.0, "Nose lowering hA at the theoretical point.", 0.0, 30.0),
        "nose_height_end": F("float", "mm", 0.0, "Nose lowering hH at section H and beyond.", 0.0, 30.0),
        "wing_flangeway": F("float", "mm", 46.0, "Flangeway between nose and wing rail.", 20, 120),
        "check_flangeway": F("float", "mm", 42.0, "Flangeway between stock rail and check rail.", 20, 120),
        "check_flare_flangeway": F("float", "mm", 68.0, "Flangeway at the check-rail flares.", 20, 200),
        "check_start": F("float", "m", -3.0, "Start of the straight check rail from the TP.", -50, 50),
        "check_end": F("float", "m", 1.5, "End of the straight check rail from the TP.", -50, 50),
        "check_flare_length": F("float", "m", 0.5, "Length of each check-rail flare.", 0.0, 5.0, low_open=True),
        "nose_point_width": F("float", "mm", 10.0, "Nose width at the actual nose point.", 0.0, 30.0,
                              low_open=True),
        "nose_top_radius": F("float", "mm", 30.0, "Transverse radius machined on the nose crest: the fillet of its "
                             "two flanks (0 = unmachined: two heads cut at their gauge faces, the paper's model). "
                             "Default fitted to the real machined UK 56E1 1:9.25 crossing (docs/contact.md).",
                             0.0, 100.0),
        "key_width_depth": F("float", "mm", 14.0, "Depth below the nose top at which the key-section nose widths "
                             "are measured: 14 = the width between the gauge lines (gauge points 14 mm down); "
                             "smaller = the nose's top width at that depth.", 0.0, 20.0),
        "slices": F("str", None, "", "Slice-defined crossing: path to a CONTACT .slcs file (replaces the "
                    "parametric frog; relative to the scenario file)."),
        "slices_x_offset": F("float", "m", 0.0, "Position of the theoretical point in the slice file's "
                             "longitudinal coordinate.", -1000, 1000),
        "slices_mirror": F("bool", None, False, "Mirror the slices laterally (their gauge side at +y)."),
    },
    "limits": {
        "h_max": F("float", "mm", 5.0, "Largest wing-rail lift (paper section 4.2).", 0.0, 20.0, low_open=True),
        "h_min": F("float", "mm", 2.0, "Minimum wing lift at E and nose height at B (paper Eq. 15, 21).",
                   0.0, 20.0),
        "derailment_coefficient": F("float", "-", 1.0, "Limit of max |F_y/F_z| (paper Eq. 16).", 0.0, 5.0,
                                    low_open=True),
        "wheel_load_reduction": F("float", "-", 0.6, "Limit of max |(P - F_z)/P| (paper Eq. 17).", 0.0, 1.0,
                                  low_open=True),
        "wheel_field_edge_distance_min": F("float", "mm", 0.0, "Smallest allowed distance of a carrying contact "
                                           "(normal force > 1 kN) from the start of the wheel's outer chamfer "
                                           "(metric wheel_field_edge_distance_min_m; 0 = nothing carries on the "
                                           "chamfer; negative allows it). A design closer is infeasible.",
                                           -10.0, 30.0),
    },
    "run": {
        "vehicle": F("str", None, "metro_b_paper", "Vehicle parameter set (frogmbs.model.parameters).",
                     choices_from=_vehicles),
        "rails": F("str", None, "ballasted_60kg", "Rail vibration parameter set (frogmbs.model.rails).",
                   choices_from=_rail_sets),
        "speed": F("float", "km/h", 80.0, "Constant running speed (the simulator's range).", *SPEED_RANGE_KMH),
        "direction": F("str", None, "facing", "Facing (towards the heel) or trailing move.",
                       choices=("facing", "trailing")),
        "route": F("str", None, "main", "Route through the turnout: 'main' (straight) or 'diverging' (the lead "
                   "curve before the frog, no cant: the unbalanced centrifugal force F_c on every body pushes the "
                   "wheelsets towards the frog side and the check rail; parametric frogs on the lumped track; "
                   "docs/dynamics.md section 13, docs/conventions.md for which rail is which).",
                   choices=("main", "diverging")),
        "lead_radius": F("float", "m", None, "Diverging route: radius of the lead curve (centre line). Not given: the "
                         "turnout's published radius (No. 9: 180, No. 9.25: 245, No. 12: 350, No. 18: 800 m; "
                         "frogmbs.geometry.route). Must lie within 0.4-1.0 x g / (1 - cos alpha) of the turnout.",
                         50.0, 10000.0, default_text="from the turnout number"),
        "lead_curve_end": F("float", "m", None, "Diverging route: where the lead curve ends and the crossing's "
                            "straight leg begins, from the TP (negative: before it). Not given: the crossing's toe, "
                            "-0.175 N m.", -100.0, 0.0, default_text="-0.175 N"),
        "diverging_speed_limit": F("float", "km/h", None, "Diverging route: permitted speed; run.speed must not "
                                   "exceed it. Not given: the turnout's published value (No. 9: 30, No. 9.25: 40, "
                                   "No. 12: 50, No. 18: 80 km/h).", 5.0, 200.0,
                                   default_text="from the turnout number"),
        "curve_run_in": F("float", "m", 6.0, "Diverging route, facing: the leading wheelset starts at least this far "
                          "before the end of the lead curve (the vehicle starts in the curve at its quasi-static "
                          "position; the wheelsets settle over the run-in).", 0.0, 100.0),
        "friction": F("float", "-", 0.3, "Wheel/rail friction coefficient.", 0.0, 1.0, low_open=True),
        "creep_model": F("str", None, "kalker-she", "Creep model.", choices=("kalker-she", "fastsim")),
        "contact_damping": F("float", "s/m", 0.0, "Hunt-Crossley damping factor alpha of every wheel/rail contact, "
                             "N = k delta^1.5 (1 + alpha d(delta)/dt); 0 = undamped Hertz (the paper's). The "
                             "diverging scenarios use 0.3: sustained flange contact at friction 0.3 is otherwise a "
                             "friction-driven limit cycle (0.1 suppresses it only at the 0.2 ms step; docs/dynamics.md "
                             "13.2).",
                             0.0, 100.0),
        "time_step": F("float", "ms", 0.2, "Integration step (RK4); at most 500,000 steps a crossing (checked "
                       "against the speed and the run length).", 0.001, 5.0),
        "initial_lateral": F("float", "mm", 0.0, "Initial lateral offset of the vehicle (all wheelsets, frames "
                             "and car body); the static state is solved at the offset.", -10.0, 10.0),
        "force_filter": F("float", "Hz", None, "Zero-phase low-pass (-3 dB frequency) of the wheel/rail forces "
                          "before the paper's metrics and the objective; 0 = raw peaks (the paper's); at most 0.4 / "
                          "time_step. Not given: 100 Hz on the lumped track (keeps the P2 band, removes the lumped "
                          "rail's contact ringing, docs/dynamics.md section 11); on the flexible track (run at 0.1 ms or "
                          "less) 2 kHz, the impact at the bandwidth it lives in.",
                          0.0, 10000.0, default_text="100 (lumped), 2000 (flexible)"),
    },
    "contact": {
        "lateral_range": F("float", "mm", 15.0, "Contact tables cover lateral shifts +/- this.", 1.0, 30.0),
        "lateral_step": F("float", "mm", 1.0, "Lateral step of the contact tables.", 0.1, 5.0),
        "x_step": F("float", "mm", 10.0, "Longitudinal step of the tables over the frog.", 0.5, 100.0),
        "x_step_fine": F("float", "mm", 2.0, "Longitudinal step around contact jumps.", 0.1, 50.0),
        "normal_model": F("str", None, "strip", "Normal contact model: 'strip' (non-Hertzian strip method over the "
                          "whole gap: edge, conformal and cut patches, continuous forces; docs/contact.md) or "
                          "'hertz' (Hertz constants at the deepest point, the paper's model) or "
                          "'strip_halfspace' (the strip method with its force corrected for the gap's shape from "
                          "the exact elastic half-space: within 10 % of it on ridges and edges, where 'strip' is "
                          "up to 30 % soft; changes the results, so not yet the default) or 'kik_piotrowski' "
                          "(the strip patch with Kik & Piotrowski's load condition, the half-space displacement at "
                          "the deepest point, and a centre-line closure of the deformed gap: within the published "
                          "accuracy of the method on the Manchester benchmark at y = 0 and 0.5 mm; not yet the "
                          "default).",
                          choices=("hertz", "strip", "strip_halfspace", "kik_piotrowski")),
        "lateral_shifts": F("floats", "mm", [-6.0, -3.0, 0.0, 3.0, 6.0],
                            "Lateral shifts of the contact-geometry report (paper Figure 1); at least one, each "
                            "within +/- lateral_range.", -30.0, 30.0, min_length=1),
    },
    "optimize": {
        "target": F("str", None, "wing", "Design variables: wing lifts (D=9) or nose heights (D=6).",
                    choices=("wing", "nose")),
        "particles": F("int", None, 10, "Swarm size N (paper: 10).", 1, 1000),
        "iterations": F("int", None, 100, "Iterations T_max (paper: 100).", 1, 100000),
        "seed": F("int", None, 2022, "Seed of the random generator.", 0, 2**63 - 1),
        "algorithm": F("str", None, "pso", "Optimiser: the paper's PSO, GWO, SCA, HHO, WOA, AOA, CMA-ES, DE or the "
                       "Kriging surrogate (docs/algorithms.md).", choices=ALGORITHM_NAMES),
        "evaluations": F("int", None, None, "Simulation budget, honoured by every algorithm (default: particles x "
                         "iterations).", 1, 10**7),
        "batch": F("int", None, 4, "Kriging: designs per model update (best the number of workers or a multiple).",
                   1, 1000),
        "trust_region": F("bool", None, False, "Kriging: search a trust region around the best design (TuRBO-1, "
                          "Eriksson et al. 2019) instead of the whole feasible set (docs/algorithms.md)."),
        "length_scale_max": F("float", "-", 100.0, "Kriging: upper bound of the GP length scales in the unit box "
                              "(100: the bound before this key, earlier results unchanged; 2: TuRBO's bound, "
                              "Eriksson et al. 2019; docs/algorithms.md).", 0.01, 1e4, low_open=True),
        "tr_restart_length": F("float", "-", 0.8, "Kriging with the trust region: its side in the unit box after a "
                               "restart (0.8: the initial side, as before this key; docs/algorithms.md).",
                               2.0**-7, 1.6, low_open=True),
        "tr_restart_global": F("int", None, 0, "Kriging with the trust region: batches of global expected "
                               "improvement (over the whole feasible set) after each restart of the region, before it "
                               "resumes around the best design (0: as before this key; docs/algorithms.md).",
                               0, 1000),
        "tr_sampling": F("str", None, "project", "Kriging with the trust region: its candidates projected onto "
                         "the order constraints (project: as before this key) or uniform over the region's feasible "
                         "part (uniform; docs/algorithms.md).", choices=("project", "uniform")),
        "kriging_space": F("str", None, "design", "Kriging: coordinates of the GP and the infill: the unit box of "
                           "the design (design: as before this key) or the lowest value and the increments beyond "
                           "min_step of the order constraints, which become box faces and nothing is projected "
                           "(increments; needs optimize.tr_sampling = project; docs/algorithms.md), or the GP in "
                           "the unit box with the candidates drawn in the increments (mixed; the same needs).",
                           choices=("design", "increments", "mixed")),
        "boundary": F("str", None, "reflect", "PSO velocity at the walls of the feasible set: keep (the literal "
                      "paper), zero (outward part set to 0) or reflect (measured best, docs/algorithms.md).",
                      choices=("keep", "zero", "reflect")),
        "v_max": F("float", "mm", 1.0, "Velocity clamp per iteration (paper: 1 mm).", 0.0, 10.0, low_open=True),
        "c1": F("float", "-", 1.5, "Individual learning factor.", 0.0, 10.0),
        "c2": F("float", "-", 1.5, "Social learning factor.", 0.0, 10.0),
        "w_max": F("float", "-", 0.8, "Initial inertia weight.", 0.0, 2.0),
        "w_min": F("float", "-", 0.4, "Final inertia weight.", 0.0, 2.0),
        "weights": F("floats", "-", [1.0, 1.0, 1.0, 1.0],
                     "Objective weights w1..w4 of max|F_y| stock, max|F_z| stock, max|F_y| frog, max|F_z| frog "
                     "(paper Eq. 13); each >= 0, not all 0.", 0.0, 1e6, length=4),
        "weighting": F("str", None, "initial",
                       "'initial': each term of the objective is divided by its value in the scenario's design (the "
                       "weights are then importance factors; the initial objective equals its plain sum of forces), "
                       "so every term counts by its relative change, as the paper weights by order of magnitude; "
                       "'given': the weights as they are (1, 1, 1, 1 = plain sum, the vertical peaks dominate).",
                       choices=("initial", "given")),
        "cases": F("cases", None, None, "Load cases: an array of tables `[[optimize.cases]]`, each with a `name` "
                   "and overrides of [run] and [track] keys and of contact.lateral_step (the diverging route's "
                   "flange contact needs a finer table than the main route's), written `run.direction = \"trailing\"`, "
                   "`run.\"speed [km/h]\" = 60` or `\"run.speed [km/h]\" = 60` (validated as those keys). Every "
                   "design is simulated in every case; the objective aggregates the cases (optimize.aggregate) and "
                   "the safety limits hold in every case. A case may give a `weight`, its probability (a number "
                   ">= 0, normalised over the cases: shares of the traffic or counts of trains will do): then every "
                   "case gives one, not all 0; 'mean' and 'cvar' use them, 'worst' does not, a case of weight 0 is "
                   "still simulated and its safety limits still hold. No weights: equally likely cases. Not given: "
                   "one case, the scenario itself (docs/optimization.md, load cases).",
                   default_text="none (one case: the scenario)"),
        "aggregate": F("str", None, "mean", "How the case objectives make the design's objective: 'mean' (expected "
                       "value over the cases, equally likely or with the cases' weights as probabilities), 'worst' "
                       "(the largest; the weights do not enter) or 'cvar' (conditional value at risk: the expected "
                       "value over the worst 1 - cvar_alpha share of the probability, equally likely cases: of the "
                       "cases, Rockafellar & Uryasev 2000). Only with optimize.cases.",
                       choices=("mean", "worst", "cvar")),
        "case_scale": F("str", None, "none", "How each case's objective enters optimize.aggregate: 'none' (as it "
                        "is, a weighted force in N: a case with large forces, such as the diverging route's flange "
                        "contact, outweighs the others) or 'initial' (divided by the same case's objective in the "
                        "scenario's own, initial design: J_i(x) / J_i(x0), dimensionless, 1 = as good as the "
                        "initial design in that case; with aggregate = 'worst' the largest relative deterioration "
                        "is minimised, so an optimum below 1 is at or below the initial design in every case). Only "
                        "with optimize.cases (docs/optimization.md, load cases).", choices=("none", "initial")),
        "cvar_alpha": F("float", "-", 0.75, "Confidence level alpha of optimize.aggregate = 'cvar': the objective is "
                        "the mean over the worst (1 - alpha) share of the cases (fractional cases weighted; with case "
                        "weights: of their probability); 0 = the mean, towards 1 = the worst case. 0.75 with 12 "
                        "equally likely cases: the mean of the 3 worst.",
                        0.0, 1.0, high_open=True),
    },
}

#: Sections whose keys a load case (``[[optimize.cases]]``) may override.
CASE_SECTIONS = ("run", "track")
#: Keys of other sections a load case may override too. ``contact.lateral_step``: the diverging route's flange
#: contact needs 0.25 mm where the main route runs on 1 mm (docs/dynamics.md 13.2), so a case set with both routes
#: needs the table's lateral step per case (its cases with different steps get tables of their own). The rest of
#: the contact-table resolution, the design and its limits are common to all cases.
CASE_KEYS = {"contact": ("lateral_step",)}
#: A case name: used as a folder and file name, so letters, digits and ``_ . + -`` only.
_CASE_NAME_RE = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.+-]{0,63}$")

_KEY_RE = re.compile(r"^\s*([A-Za-z_][A-Za-z0-9_]*)\s*(?:\[\s*([^\]]+?)\s*\])?\s*$")


def _err(where: str, msg: str) -> ScenarioError:
    return ScenarioError(f"{where}: {msg}")


def _range_text(f: Field) -> str:
    lo = "-inf" if f.low is None else (str(f.low) if isinstance(f.low, int) else f"{f.low:g}")
    hi = "+inf" if f.high is None else (str(f.high) if isinstance(f.high, int) else f"{f.high:g}")
    lb = "(" if f.low_open or f.low is None else "["
    hb = ")" if f.high_open or f.high is None else "]"
    return f"{lb}{lo}, {hi}{hb}" + (f" {f.unit}" if f.unit else "")


def _convert(where: str, f: Field, value: Any, unit: str | None) -> Any:
    """Check a raw value against its field and return it in SI (floats) or as is (str/int/bool)."""
    if f.kind == "cases":
        if unit is not None:
            raise _err(where, f"takes no unit, got [{unit}]")
        return _convert_cases(where, value)
    if f.kind in ("float", "floats"):
        if unit is None:
            if f.unit not in (None, "-"):
                raise _err(where, f"needs its unit, write it as \"{where.split('.')[-1]} [{f.unit}]\"")
            unit = "-"
        if unit not in UNITS:
            raise _err(where, f"unknown unit [{unit}]; known units: {', '.join(UNITS)}")
        dim, factor = UNITS[unit]
        want_dim, want_factor = UNITS[f.unit or "-"]
        if dim != want_dim:
            raise _err(where, f"unit [{unit}] is not a {want_dim} unit (expected e.g. [{f.unit}])")
        values = value if f.kind == "floats" else [value]
        if f.kind == "floats" and not isinstance(value, (list, tuple)):
            raise _err(where, f"must be a list of numbers in [{unit}], got {value!r}")
        out = []
        for k, v in enumerate(values):
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
                raise _err(where, f"must be a finite number in [{unit}], got {v!r}")
            disp = v * factor / want_factor
            if f.low is not None or f.high is not None:
                bad = ((f.low is not None and (disp <= f.low if f.low_open else disp < f.low))
                       or (f.high is not None and (disp >= f.high if f.high_open else disp > f.high)))
                if bad:
                    idx = f"[{k}]" if f.kind == "floats" else ""
                    raise _err(where + idx, f"must be in {_range_text(f)}, got {v!r} {unit}")
            out.append(v * factor)
        if f.kind == "floats":
            if f.length is not None and len(out) != f.length:
                raise _err(where, f"must have exactly {f.length} values, got {len(out)}: {value!r}")
            if f.min_length is not None and len(out) < f.min_length:
                raise _err(where, f"must have at least {f.min_length} value{'s' if f.min_length > 1 else ''}, "
                                  f"got {value!r}")
            return tuple(out)
        return out[0]
    if unit is not None:
        raise _err(where, f"takes no unit, got [{unit}]")
    if f.kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            raise _err(where, f"must be an integer, got {value!r}")
        if (f.low is not None and value < f.low) or (f.high is not None and value > f.high):
            raise _err(where, f"must be an integer in {_range_text(f)}, got {_short(value)}")
        return value
    if f.kind == "bool":
        if not isinstance(value, bool):
            raise _err(where, f"must be true or false, got {value!r}")
        return value
    if not isinstance(value, str):
        raise _err(where, f"must be a string, got {_short(value)}")
    if len(value) > f.max_chars:
        raise _err(where, f"must be at most {f.max_chars} characters, got {len(value)}")
    bad = _CONTROL_LINE if f.text == "line" else _CONTROL_TEXT
    m = bad.search(value)
    if m:
        what = "one line without control characters" if f.text == "line" else "text without control characters " \
            "other than newlines, carriage returns and tabs"
        raise _err(where, f"must be {what}, got {_short(value)} (character {m.group()!r} at {m.start()})")
    choices = f.choices if f.choices is not None else (f.choices_from() if f.choices_from else None)
    if choices is not None and value not in choices:
        raise _err(where, f"must be one of {', '.join(choices)}, got {_short(value)}")
    return value


def _convert_cases(where: str, value: Any) -> list[dict[str, Any]]:
    """``optimize.cases``: a list of ``{"name": str, "overrides": {"section.key": SI value}}``, every override
    checked by its own key's field (unit, kind, range); errors name the case (index and name) and the key."""
    if not isinstance(value, list) or not all(isinstance(c, dict) for c in value):
        raise _err(where, "must be an array of tables [[optimize.cases]], each with a name and run./track. "
                          f"overrides, got {_short(value)}")
    if not value:
        raise _err(where, "must hold at least one case (leave optimize.cases out for a single-case run), got an "
                          "empty list")
    out: list[dict[str, Any]] = []
    names: set[str] = set()
    allowed = ", ".join([f"{s}.<key>" for s in CASE_SECTIONS]
                        + [f"{s}.{k}" for s, keys in CASE_KEYS.items() for k in keys])
    for i, case in enumerate(value):
        name = case.get("name")
        if not isinstance(name, str) or not _CASE_NAME_RE.match(name):
            raise _err(f"{where}[{i}].name", "every case needs a name of 1-64 letters, digits and _ . + - (it names "
                                             f"the case's results), got {_short(name)}")
        if name in names:
            raise _err(f"{where}[{i}].name", f"{name!r} is the name of an earlier case; case names must be unique")
        names.add(name)
        cw = f"{where}[{i}] ({name})"
        flat: list[tuple[str, str, Any]] = []
        for k, v in case.items():
            if k in ("name", "weight"):
                continue
            if isinstance(v, dict) and k in SCHEMA:  # run.direction = ... or run = {...}
                flat += [(k, rk, vv) for rk, vv in v.items()]
            elif "." in k:  # "run.speed [km/h]" = ...
                sec, rk = k.split(".", 1)
                flat.append((sec.strip(), rk, v))
            else:
                raise _err(f"{cw}: {k}", f"unknown key; a case holds its name, an optional weight and overrides "
                                         f"of {allowed} keys")
        overrides: dict[str, Any] = {}
        for sec, rk, v in flat:
            m = _KEY_RE.match(rk)
            if sec not in CASE_SECTIONS and not (m and m.group(1) in CASE_KEYS.get(sec, ())):
                why = (f"a case may override only {allowed} (the design, its limits and the rest of the "
                       "contact-table resolution are common to all cases)" if sec in SCHEMA else
                       f"unknown section; a case overrides {allowed} keys")
                raise _err(f"{cw}: {sec}.{rk}", why)
            if not m:
                raise _err(f"{cw}: {sec}.{rk}", "is not a valid key (name or \"name [unit]\")")
            key, unit = m.group(1), m.group(2)
            if key not in SCHEMA[sec]:
                raise _err(f"{cw}: {sec}.{key}", f"unknown key; allowed in [{sec}]: {', '.join(SCHEMA[sec])}")
            if f"{sec}.{key}" in overrides:
                raise _err(f"{cw}: {sec}.{key}", "is given twice in this case")
            overrides[f"{sec}.{key}"] = _convert(f"{cw}: {sec}.{key}", SCHEMA[sec][key], v, unit)
        entry: dict[str, Any] = {"name": name, "overrides": overrides}
        if "weight" in case:  # only when given: a scenario without weights keeps its values (and results) as before
            entry["weight"] = case["weight"]
        out.append(entry)
    _check_case_weights(where, out)
    for c in out:
        if "weight" in c:
            c["weight"] = float(c["weight"])
    return out


def _check_case_weights(where: str, cases: list[dict[str, Any]]) -> None:
    """The cases' ``weight`` keys: a finite number >= 0 in every case or in none, not all 0. Errors name the case
    (index and name) and the key."""
    given = [c["name"] for c in cases if "weight" in c]
    if not given:
        return
    for i, c in enumerate(cases):
        cw = f"{where}[{i}] ({c['name']}): weight"
        if "weight" not in c:
            raise _err(cw, f"is missing, but case {given[0]!r} gives one: give every case a weight (its "
                           "probability) or none (equally likely cases)")
        w = c["weight"]
        if isinstance(w, bool) or not isinstance(w, (int, float)):
            raise _err(cw, f"must be a number >= 0 (the case's probability, normalised over the cases) [-], got "
                           f"{_short(w)}")
        if not (math.isfinite(w) and w >= 0):
            raise _err(cw, f"must be a finite number >= 0 (the case's probability, normalised over the cases) [-], "
                           f"got {_short(w)}")
    if not sum(c["weight"] for c in cases) > 0:
        raise _err(f"{where}: weight", f"the weights of all {len(cases)} cases are 0; at least one case needs a "
                                       "weight > 0 (the weights are the cases' probabilities, normalised over the "
                                       "cases) [-]")


def case_weights(scenario: "Scenario | dict") -> list[float] | None:
    """The ``weight`` of each load case of a scenario (or of its values), in the file's order, or None when the
    cases give none (equally likely cases) or the scenario has no cases. The aggregate normalises them to the
    cases' probabilities (:func:`frogmbs.optimize.problem.aggregate`). [-]"""
    values = scenario if isinstance(scenario, dict) else scenario.values
    cases = values.get("optimize", {}).get("cases") or ()
    if not cases or "weight" not in cases[0]:
        return None
    return [float(c["weight"]) for c in cases]


_CONTROL_LINE = re.compile(r"[\x00-\x1f\x7f-\x9f\u2028\u2029]")
_CONTROL_TEXT = re.compile(r"[\x00-\x08\x0b\x0c\x0e-\x1f\x7f-\x9f]")


def _short(value: Any, n: int = 60) -> str:
    r = repr(value)
    return r if len(r) <= n else r[: n - 5] + "...'" + f" ({len(r)} characters)"


#: Checks that involve several keys or what the model accepts, run on every scenario after the per-key checks
#: (see :func:`scenario_check`).
CHECKS: list[Callable[[dict, Callable[[str], str]], None]] = []


def scenario_check(fn: Callable[[dict, Callable[[str], str]], None]):
    """Register ``fn(values, where)`` as a scenario check: ``values`` by section and key in SI, ``where("sec.key")``
    the prefix of an error message (file and key). Raise ``ScenarioError(where("sec.key") + ": ...")``."""
    CHECKS.append(fn)
    return fn


@scenario_check
def _check_lateral_shifts(v: dict, where) -> None:
    rng = v["contact"]["lateral_range"]
    for k, y in enumerate(v["contact"]["lateral_shifts"]):
        if abs(y) > rng + 1e-12:
            raise ScenarioError(f"{where('contact.lateral_shifts')}[{k}]: must be within the contact tables' range "
                                f"+/- contact.lateral_range = {rng * 1e3:g} mm, got {y * 1e3:g} mm")


def diverging_values(v: dict, where=lambda k: k) -> tuple[float, float, float]:
    """Lead-curve radius [m], lead-curve end [m] and permitted speed [m/s] of a diverging-route scenario (values by
    section in SI): as given, or the turnout's published ones (:data:`frogmbs.geometry.route.TURNOUT_ROUTES`).

    Raises
    ------
    ScenarioError
        Naming the key, its range and the value: a radius outside the turnout's range, a speed above the permitted
        one, a crossing number without published data and no value given.
    """
    from ..geometry.route import lead_radius_range, natural_radius, turnout_route

    run, fr = v["run"], v["frog"]
    n = fr["crossing_number"]
    tr = turnout_route(n)
    known = "No. 9, 9.25, 12 and 18"
    radius = run.get("lead_radius")
    if radius is None:
        if tr is None:
            lo, hi = lead_radius_range(n, v["track"]["gauge"])
            raise ScenarioError(f"{where('run.lead_radius')}: no published lead-curve radius for crossing number "
                                f"{n:g} (known: {known}); give run.lead_radius in [{lo:.0f}, {hi:.0f}] m")
        radius = tr.radius
    lo, hi = lead_radius_range(n, v["track"]["gauge"])
    if not (lo <= radius <= hi):
        raise ScenarioError(
            f"{where('run.lead_radius')}: must be in [{lo:.0f}, {hi:.0f}] m for a 1:{n:g} turnout (0.4-1.0 x its "
            f"natural radius g / (1 - cos alpha) = {natural_radius(n, v['track']['gauge']):.0f} m), got "
            f"{radius:g} m")
    limit = run.get("diverging_speed_limit")
    if limit is None:
        if tr is None:
            raise ScenarioError(f"{where('run.diverging_speed_limit')}: no published diverging speed for crossing "
                                f"number {n:g} (known: {known}); give run.diverging_speed_limit [km/h]")
        limit = tr.speed
    if run["speed"] > limit * (1 + 1e-12):
        raise ScenarioError(
            f"{where('run.speed')}: on the diverging route of the 1:{n:g} turnout (lead radius {radius:g} m) the "
            f"speed must be in (0, {limit * 3.6:g}] km/h (run.diverging_speed_limit), got {run['speed'] * 3.6:g} km/h")
    end = run.get("lead_curve_end")
    if end is None:
        end = -(tr.front_length if tr is not None else 0.175 * n)
    return float(radius), float(end), float(limit)


@scenario_check
def _check_route(v: dict, where) -> None:
    """A diverging route needs a parametric frog and a radius and speed fit for the turnout."""
    if v["run"]["route"] != "diverging":
        return
    if v["frog"]["slices"]:
        raise ScenarioError(
            f"{where('run.route')}: 'diverging' needs the crossing's geometry along the diverging route; the "
            f"slice-defined crossing frog.slices = {v['frog']['slices']!r} gives the main route's cross-sections "
            f"only: use route = 'main' with slices, or a parametric frog (frog.slices = \"\") for 'diverging'")
    diverging_values(v, where)


@scenario_check
def _check_case_scale(v: dict, where) -> None:
    if v["optimize"].get("case_scale", "none") != "none" and not v["optimize"].get("cases"):
        raise ScenarioError(f"{where('optimize.case_scale')}: {v['optimize']['case_scale']!r} scales each load "
                            "case by its initial value and needs optimize.cases ([[optimize.cases]]); got no cases: "
                            "use case_scale = 'none'")


@scenario_check
def _check_weights(v: dict, where) -> None:
    if not any(w > 0 for w in v["optimize"]["weights"]):
        raise ScenarioError(f"{where('optimize.weights')}: at least one weight must be > 0, got "
                            f"{list(v['optimize']['weights'])}")


@scenario_check
def _check_steps(v: dict, where) -> None:
    """The number of steps of a crossing (run length from the frog's size and the vehicle's wheelbase)."""
    from ..model.parameters import vehicle_parameters

    run = v["run"]
    xw = vehicle_parameters(run["vehicle"]).wheelset_positions
    length = (max(xw) - min(xw)) + 0.25 * v["frog"]["crossing_number"] + 1.5  # table length ~ 0.23 N + 1 m
    steps = length / (run["speed"] * run["time_step"])
    if steps > MAX_STEPS:
        h_min = length / (run["speed"] * MAX_STEPS)
        raise ScenarioError(
            f"{where('run.time_step')}: {run['time_step'] * 1e3:g} ms at {run['speed'] * 3.6:g} km/h needs about "
            f"{steps:,.0f} steps for the {length:.1f} m run (a record of {steps * 1312 / 1e9:.1f} GB); at most "
            f"{MAX_STEPS:,} steps: use run.time_step >= {h_min * 1e3:.2g} ms or a higher run.speed")
    fmax = 0.4 / _run_step(v)
    ff = effective_force_filter(v)
    if ff > fmax:
        raise ScenarioError(f"{where('run.force_filter')}: must be <= 0.4 / run.time_step = {fmax:g} Hz, got "
                            f"{ff:g} Hz" + ("" if run["force_filter"] is not None else
                                            " (the default of the track model; set run.force_filter)"))


#: ``run.force_filter`` when not given: per track model. [Hz]
DEFAULT_FORCE_FILTER_HZ = {"lumped": 100.0, "flexible": 2000.0}


def effective_force_filter(values: dict) -> float:
    """``run.force_filter`` [Hz] of scenario ``values``: as given, or the track model's default
    (:data:`DEFAULT_FORCE_FILTER_HZ`; on the flexible track, which runs at 0.1 ms or less, 2 kHz, raw (0) if its
    step were above 0.125 ms, :func:`frogmbs.simulation.metrics.impact_band_hz`)."""
    run = values["run"]
    if run.get("force_filter") is not None:
        return float(run["force_filter"])
    model = values["track"].get("model") or "lumped"
    f = DEFAULT_FORCE_FILTER_HZ[model]
    if model == "flexible":
        from ..simulation.metrics import impact_band_hz

        return impact_band_hz(_run_step(values), f) or 0.0  # raw at steps above 0.125 ms: they hold no more
    return f


def _run_step(values: dict) -> float:
    """The step a run of ``values`` takes: ``run.time_step``, on the flexible track at most its ``max_step``
    (the simulator reduces it; :class:`frogmbs.model.track.FlexibleTrack`). [s]"""
    h = values["run"]["time_step"]
    if (values["track"].get("model") or "lumped") == "flexible":
        from ..model.track import FlexibleTrack

        h = min(h, FlexibleTrack.max_step)
    return h


def _defaults() -> dict[str, dict[str, Any]]:
    out: dict[str, dict[str, Any]] = {}
    for sec, keys in SCHEMA.items():
        out[sec] = {}
        for k, f in keys.items():
            if f.default is None:  # optional key: absent means "not given"
                out[sec][k] = None
            elif f.kind in ("float", "floats"):
                factor = UNITS[f.unit or "-"][1]
                out[sec][k] = tuple(v * factor for v in f.default) if f.kind == "floats" else f.default * factor
            else:
                out[sec][k] = f.default
    return out


@dataclass(frozen=True)
class Limits:
    """Design and safety limits (paper Eq. 14-17, 20-21)."""

    h_max: float = 5e-3
    """Largest wing-rail lift. [m]"""
    h_min: float = 2e-3
    """Minimum wing lift at section E and nose height at section B. [m]"""
    derailment_coefficient: float = 1.0
    """Limit of the derailment coefficient max |F_y/F_z|. [-]"""
    wheel_load_reduction: float = 0.6
    """Limit of the wheel-load reduction rate. [-]"""
    wheel_field_edge_distance_min: float = 0.0
    """Smallest allowed distance between a carrying contact and the start of the wheel's outer chamfer
    (metric ``wheel_field_edge_distance_min_m``; negative allows contact on the chamfer). [m]"""


@dataclass(frozen=True)
class RunSettings:
    """How the vehicle runs through the frog."""

    vehicle: str = "metro_b_paper"
    """Name of the vehicle parameter set."""
    rails: str = "ballasted_60kg"
    """Name of the rail vibration parameter set."""
    speed: float = 80.0 / 3.6
    """Constant running speed. [m/s]"""
    direction: str = "facing"
    """'facing' (towards the heel, +x) or 'trailing' (towards the toe, -x)."""
    route: str = "main"
    """Route through the turnout: 'main' or 'diverging'."""
    lead_radius: float | None = None
    """Diverging route: lead-curve radius (None: the turnout's published one, :func:`diverging_route`). [m]"""
    lead_curve_end: float | None = None
    """Diverging route: end of the lead curve from the TP (None: -0.175 N). [m]"""
    diverging_speed_limit: float | None = None
    """Diverging route: permitted speed (None: the turnout's published one). [m/s]"""
    curve_run_in: float = 6.0
    """Diverging route, facing: run-in in the lead curve before its end. [m]"""
    friction: float = 0.3
    """Wheel/rail friction coefficient. [-]"""
    creep_model: str = "kalker-she"
    """Creep model: 'kalker-she' (Kalker linear + Shen-Hedrick-Elkins) or 'fastsim'."""
    contact_damping: float = 0.0
    """Hunt-Crossley damping factor of the wheel/rail contacts. [s/m]"""
    time_step: float = 2e-4
    """Integration step. [s]"""
    initial_lateral: float = 0.0
    """Initial lateral offset of all wheelsets. [m]"""
    force_filter: float = 100.0
    """-3 dB frequency of the zero-phase low-pass of the wheel/rail forces before the paper's metrics; 0 = raw.
    The loader's default follows the track model (:func:`effective_force_filter`). [Hz]"""


@dataclass(frozen=True)
class ContactSettings:
    """Resolution of the contact tables and the contact report."""

    lateral_range: float = 0.015
    """Tables cover lateral shifts in [-lateral_range, lateral_range]. [m]"""
    lateral_step: float = 0.001
    """Lateral step of the tables. [m]"""
    x_step: float = 0.010
    """Longitudinal step over the frog. [m]"""
    x_step_fine: float = 0.002
    """Longitudinal step around contact jumps. [m]"""
    normal_model: str = "strip"
    """Normal contact model of the tables: "strip", "strip_halfspace", "kik_piotrowski" or "hertz" (frogmbs.contact.normal). [-]"""
    lateral_shifts: tuple[float, ...] = (-0.006, -0.003, 0.0, 0.003, 0.006)
    """Lateral shifts of the contact report. [m]"""


@dataclass(frozen=True)
class OptimizeSettings:
    """Optimisation settings (paper section 4.1-4.2; the algorithms of docs/algorithms.md)."""

    target: str = "wing"
    """'wing' (9 lifts) or 'nose' (6 heights)."""
    particles: int = 10
    """Swarm size. [-]"""
    iterations: int = 100
    """Maximum iterations. [-]"""
    seed: int = 2022
    """Random seed. [-]"""
    algorithm: str = "pso"
    """Optimiser name (frogmbs.optimize.algorithms.ALGORITHMS)."""
    evaluations: int | None = None
    """Simulation budget; None: particles x iterations. [-]"""
    batch: int = 4
    """Kriging: designs per model update. [-]"""
    trust_region: bool = False
    """Kriging: search a trust region around the best design (True) or the whole feasible set."""
    length_scale_max: float = 100.0
    """Kriging: upper bound of the GP length scales in the unit box of the design space. [-]"""
    tr_restart_length: float = 0.8
    """Kriging: side of the trust region in the unit box after a restart. [-]"""
    tr_restart_global: int = 0
    """Kriging: batches of global expected improvement after each trust-region restart. [-]"""
    tr_sampling: str = "project"
    """Kriging: trust-region candidates 'project'ed onto the order constraints or 'uniform' over its feasible part."""
    kriging_space: str = "design"
    """Kriging: coordinates of the GP and the infill, the design's unit box or the order constraints' increments."""
    boundary: str = "reflect"
    """PSO velocity at the walls: 'keep', 'zero' or 'reflect'."""
    v_max: float = 1e-3
    """Velocity clamp per iteration. [m]"""
    c1: float = 1.5
    """Individual learning factor. [-]"""
    c2: float = 1.5
    """Social learning factor. [-]"""
    w_max: float = 0.8
    """Initial inertia weight. [-]"""
    w_min: float = 0.4
    """Final inertia weight. [-]"""
    weights: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    """Objective weights w1..w4 (paper Eq. 13). [-]"""
    weighting: str = "initial"
    """'initial' (normalise each term by its value in the initial design, :func:`frogmbs.study.objective_weights`)
    or 'given' (use ``weights`` as they are)."""
    cases: list | None = None
    """Load cases: ``[{"name": str, "overrides": {"section.key": SI value}}]``, or None (one case, the scenario
    itself); :func:`load_cases` gives them as scenarios."""
    aggregate: str = "mean"
    """How the case objectives combine: 'mean', 'worst' or 'cvar' (:func:`frogmbs.optimize.problem.aggregate`)."""
    cvar_alpha: float = 0.75
    """Confidence level of the 'cvar' aggregate: the mean over the worst (1 - alpha) share of the cases. [-]"""
    case_scale: str = "none"
    """'none' (aggregate the case objectives as they are) or 'initial' (each divided by the same case's objective
    in the initial design, :func:`frogmbs.study.case_references`)."""


@dataclass(frozen=True)
class Scenario:
    """A validated scenario, all values in SI."""

    name: str
    description: str
    track: WheelsetTrack
    frog: FrogDesign
    limits: Limits
    run: RunSettings
    contact: ContactSettings
    optimize: OptimizeSettings
    slices: Path | None = None
    """Slice-defined crossing replacing the parametric frog, or None."""
    slices_x_offset: float = 0.0
    """Theoretical point in the slice file's longitudinal coordinate. [m]"""
    slices_mirror: bool = False
    """Mirror the slices laterally."""
    source: Path | None = None
    """File the scenario was read from."""
    values: dict = field(default_factory=dict, compare=False)
    """All values by section and key, SI (for records and round trips)."""

    def to_dict(self) -> dict:
        """Values by section and key in SI with units named, for JSON records."""
        out = {sec: {k: (list(v) if isinstance(v, tuple) else v) for k, v in keys.items()}
               for sec, keys in self.values.items()}
        out["run"]["force_filter"] = self.run.force_filter  # the value the run uses (a default may follow the track)
        return out


def _parse_doc(doc: dict, where: str) -> dict[str, dict[str, Any]]:
    values = _defaults()
    for sec, body in doc.items():
        if sec not in SCHEMA:
            raise _err(f"{where}: [{sec}]", f"unknown section; allowed: {', '.join(SCHEMA)}")
        if not isinstance(body, dict):
            raise _err(f"{where}: {sec}", "must be a table [section]")
        for raw_key, value in body.items():
            m = _KEY_RE.match(raw_key)
            if not m:
                raise _err(f"{where}: {sec}.{raw_key}", "is not a valid key (name or \"name [unit]\")")
            key, unit = m.group(1), m.group(2)
            if key not in SCHEMA[sec]:
                raise _err(f"{where}: {sec}.{key}", f"unknown key; allowed in [{sec}]: {', '.join(SCHEMA[sec])}")
            values[sec][key] = _convert(f"{where}: {sec}.{key}", SCHEMA[sec][key], value, unit)
    return values


def _build(values: dict, where: str, base_dir: Path | None, source: Path | None) -> Scenario:
    for check in CHECKS:
        check(values, lambda key: f"{where}: {key}")
    t, fr = values["track"], values["frog"]
    track = WheelsetTrack(
        gauge=t["gauge"], gauge_depth=t["gauge_depth"], flange_back=t["flange_back"], nominal_radius=t["nominal_radius"], wheel=t["wheel"],
        rail=t["rail"], cant=t["cant"], young=t["young"], poisson=t["poisson"],
        wheel_rim_width=t["wheel_rim_width"], wheel_chamfer=t["wheel_chamfer"],
        wheel_chamfer_angle=t["wheel_chamfer_angle"], wheel_chamfer_edge_radius=t["wheel_chamfer_edge_radius"],
    )
    try:
        track.validate()
    except Exception as exc:  # noqa: BLE001 - re-raised with the file name
        raise _err(where, str(exc)) from None
    design = FrogDesign(
        crossing_number=fr["crossing_number"], wing_lifts=fr["wing_lifts"], wing_lift_end=fr["wing_lift_end"],
        nose_heights=fr["nose_heights"], nose_height_tip=fr["nose_height_tip"],
        nose_height_end=fr["nose_height_end"], wing_flangeway=fr["wing_flangeway"],
        check_flangeway=fr["check_flangeway"], check_flare_flangeway=fr["check_flare_flangeway"],
        check_start=fr["check_start"], check_end=fr["check_end"], check_flare_length=fr["check_flare_length"],
        nose_point_width=fr["nose_point_width"], nose_top_radius=fr["nose_top_radius"],
        key_width_depth=fr["key_width_depth"],
    )
    lim = values["limits"]
    limits = Limits(h_max=lim["h_max"], h_min=lim["h_min"], derailment_coefficient=lim["derailment_coefficient"],
                    wheel_field_edge_distance_min=lim["wheel_field_edge_distance_min"],
                    wheel_load_reduction=lim["wheel_load_reduction"])
    try:
        design.validate(h_max=limits.h_max, h_min=limits.h_min)
    except Exception as exc:  # noqa: BLE001
        raise _err(where, str(exc)) from None
    run = RunSettings(**dict(values["run"], force_filter=effective_force_filter(values)))
    c = values["contact"]
    contact = ContactSettings(**c)
    o = values["optimize"]
    if o.get("cases"):  # also for values set in SI (with_values, scenario_from_values)
        _check_case_weights(f"{where}: optimize.cases", o["cases"])
    opt = OptimizeSettings(**{k: o[k] for k in o})
    if opt.w_min > opt.w_max:
        raise _err(f"{where}: optimize.w_min", f"must be <= w_max = {opt.w_max:g}, got {opt.w_min!r}")
    slices = None
    if fr["slices"]:
        p = Path(fr["slices"])
        if not p.is_absolute() and base_dir is not None:
            p = (base_dir / p).resolve()
        if not p.is_file():
            raise _err(f"{where}: frog.slices", f"file not found: {p}")
        slices = p
    for kind in ("wheel", "rail"):
        _check_profile(f"{where}: track.{kind}", kind, t[kind], base_dir)
    if (t.get("wheel_hollow_depth") or t.get("wheel_flange_wear")) and not profile_is_file(t["wheel"]):
        from ..geometry.wear import parse_worn_name

        if parse_worn_name(t["wheel"]) is not None:
            raise ScenarioError(f"{where}: track.wheel: {t['wheel']!r} names a worn profile, and "
                                f"track.wheel_hollow_depth / wheel_flange_wear are set too: give the wear once "
                                f"(the plain name with the keys, or the worn name with the keys at 0)")
    sc = values["scenario"]
    for i, case in enumerate(o.get("cases") or ()):  # every case is a whole scenario: all checks apply to it
        _build(_case_values(values, case), f"{where}: optimize.cases[{i}] ({case['name']})", base_dir, source)
    return Scenario(
        name=sc["name"], description=sc["description"], track=track, frog=design, limits=limits, run=run,
        contact=contact, optimize=opt, slices=slices, slices_x_offset=fr["slices_x_offset"],
        slices_mirror=fr["slices_mirror"], source=source, values=values,
    )


def _case_values(values: dict, case: dict) -> dict:
    """The values of one load case: the scenario's with the case's overrides, without cases of its own (so
    without a case scaling either: ``optimize.case_scale`` is 'none' there)."""
    out = {s: dict(v) for s, v in values.items()}
    for dotted, v in case["overrides"].items():
        sec, key = dotted.split(".", 1)
        out[sec][key] = tuple(v) if isinstance(v, list) else v
    out["optimize"]["cases"] = None
    if "case_scale" in out["optimize"]:
        out["optimize"]["case_scale"] = "none"
    return out


@dataclass(frozen=True)
class LoadCase:
    """One load case of a scenario's ``[[optimize.cases]]``."""

    name: str
    """The case's name."""
    overrides: dict
    """The overridden values, ``"section.key"`` -> value in SI."""
    scenario: "Scenario"
    """The whole scenario of the case (validated; ``optimize.cases`` None)."""


def load_cases(scenario: Scenario, indices=None) -> list[LoadCase]:
    """The scenario's load cases (``optimize.cases``) as validated scenarios, in the file's order (only those at
    ``indices`` if given); an empty list for a scenario without cases (its single case is the scenario itself)."""
    cases = scenario.values.get("optimize", {}).get("cases") or ()
    base = scenario.source.parent if scenario.source else None
    where = str(scenario.source or "<scenario>")
    pick = range(len(cases)) if indices is None else indices
    return [LoadCase(cases[i]["name"], dict(cases[i]["overrides"]),
                     _build(_case_values(scenario.values, cases[i]), f"{where}: optimize.cases[{i}] "
                            f"({cases[i]['name']})", base, scenario.source))
            for i in pick]


def case_values(scenario: Scenario) -> list[dict]:
    """The values (SI, by section and key) of each load case, unvalidated and cheap (for grouping cases)."""
    return [_case_values(scenario.values, c) for c in scenario.values.get("optimize", {}).get("cases") or ()]


PROFILE_FILE_SUFFIXES = (".prw", ".prr", ".whl", ".ban", ".csv", ".txt", ".dat")


def profile_is_file(spec: str) -> bool:
    """Whether a ``track.wheel`` / ``track.rail`` value names a file (by its suffix or a path separator)."""
    return Path(spec).suffix.lower() in PROFILE_FILE_SUFFIXES or "/" in spec


def _check_profile(where: str, kind: str, spec: str, base_dir: Path | None) -> None:
    if profile_is_file(spec):
        p = Path(spec)
        if not p.is_absolute() and base_dir is not None:
            p = base_dir / p
        if not p.is_file():
            raise ScenarioError(f"{where}: profile file not found: {p}")
        return
    from ..geometry.profiles import RAIL_PROFILE_NAMES, WHEEL_PROFILE_NAMES

    names = WHEEL_PROFILE_NAMES if kind == "wheel" else RAIL_PROFILE_NAMES
    worn = None
    if kind == "wheel":
        from ..geometry.wear import FLANGE_WEAR_MAX, HOLLOW_DEPTH_MAX, parse_worn_name

        worn = parse_worn_name(spec)
    if worn is not None:
        if worn[0].upper() not in names:
            raise ScenarioError(f"{where}: a worn profile name must start with a built-in wheel profile "
                                f"({', '.join(names)}), got {spec!r}")
        for what, v, hi in (("hollow depth", worn[1], HOLLOW_DEPTH_MAX), ("flange wear", worn[2], FLANGE_WEAR_MAX)):
            if v > hi:
                raise ScenarioError(f"{where}: {what} must be in [0, {hi * 1e3:g}] mm, got {v * 1e3:g} mm "
                                    f"(in {spec!r})")
        return
    if spec.strip().upper() not in names:
        raise ScenarioError(f"{where}: must be a built-in {kind} profile ({', '.join(names)}) or a profile file "
                            f"({', '.join(PROFILE_FILE_SUFFIXES)}), got {spec!r}")


def scenario_from_dict(doc: dict, *, where: str = "<scenario>", base_dir: Path | None = None,
                       overrides=()) -> Scenario:
    """Validate a parsed TOML document (with unit-bearing keys) and return the :class:`Scenario`."""
    values = _parse_doc(doc, where)
    values = _apply(values, overrides, where)
    return _build(values, where, base_dir, None)


def scenario_from_values(values: dict, *, base_dir: Path | None = None, source: Path | None = None) -> Scenario:
    """Rebuild and re-validate a scenario from :attr:`Scenario.values` (SI, by section and key)."""
    vals = {sec: dict(values[sec]) for sec in SCHEMA}
    return _build(vals, str(source or "<scenario>"), base_dir, source)


def load_scenario(path, overrides=()) -> Scenario:
    """Read and validate a scenario file; ``overrides`` are ``"section.key[unit]=value"`` strings (``--set``)."""
    path = Path(path)
    where = str(path)
    if not path.is_file():
        raise ScenarioError(f"{where}: scenario file not found")
    try:
        data = path.read_bytes()
    except OSError as exc:
        raise ScenarioError(f"{where}: cannot read the scenario file: {exc.strerror or exc}") from None
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"{where}: not a UTF-8 text file (byte 0x{data[exc.start]:02x} at offset {exc.start}); "
                            "a scenario is a TOML text file, see scenarios/") from None
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError(f"{where}: not valid TOML: {exc}") from None
    values = _parse_doc(doc, where)
    values = _apply(values, overrides, where)
    sc = _build(values, where, path.parent, path.resolve())
    return sc


def _parse_override_value(text: str, where: str) -> Any:
    text = text.strip()
    for candidate in (text, f"[{text}]" if "," in text and not text.startswith("[") else None, f'"{text}"'):
        if candidate is None:
            continue
        try:
            return tomllib.loads(f"v = {candidate}")["v"]
        except tomllib.TOMLDecodeError:
            continue
    raise _err(where, f"cannot parse the value {text!r}")


def _apply(values: dict, overrides, where: str) -> dict:
    values = {s: dict(v) for s, v in values.items()}
    for ov in overrides:
        if "=" not in ov:
            raise ScenarioError(f"--set {ov!r}: expected section.key=value (e.g. frog.wing_lifts=1,2,...)")
        lhs, rhs = ov.split("=", 1)
        lhs = lhs.strip()
        if "." not in lhs:
            raise ScenarioError(f"--set {ov!r}: the key must be section.key, sections: {', '.join(SCHEMA)}")
        sec, rest = lhs.split(".", 1)
        m = _KEY_RE.match(rest)
        ow = f"--set {lhs}"
        if sec not in SCHEMA or not m or m.group(1) not in SCHEMA[sec]:
            allowed = ", ".join(SCHEMA.get(sec, {})) if sec in SCHEMA else ", ".join(SCHEMA)
            raise ScenarioError(f"{ow}: unknown key; allowed: {allowed}")
        key, unit = m.group(1), m.group(2)
        f = SCHEMA[sec][key]
        if unit is None and f.kind in ("float", "floats"):
            unit = f.unit or "-"  # a bare --set value is in the key's documented unit
        values[sec][key] = _convert(ow, f, _parse_override_value(rhs, ow), unit)
    return values


def apply_overrides(scenario: Scenario, overrides) -> Scenario:
    """A new scenario with ``section.key[unit]=value`` overrides applied and everything re-validated."""
    values = _apply(scenario.values, overrides, str(scenario.source or "<scenario>"))
    base = scenario.source.parent if scenario.source else None
    return _build(values, str(scenario.source or "<scenario>"), base, scenario.source)


def with_values(scenario: Scenario, section: str, **si_values) -> Scenario:
    """A new scenario with some values replaced (given in SI) and re-validated."""
    values = {s: dict(v) for s, v in scenario.values.items()}
    for k, v in si_values.items():
        if k not in SCHEMA[section]:
            raise ScenarioError(f"{section}.{k}: unknown key")
        values[section][k] = tuple(v) if isinstance(v, (list, tuple)) else v
    base = scenario.source.parent if scenario.source else None
    return _build(values, str(scenario.source or "<scenario>"), base, scenario.source)


_TOML_ESCAPES = {"\\": "\\\\", '"': '\\"', "\b": "\\b", "\t": "\\t", "\n": "\\n", "\f": "\\f", "\r": "\\r"}


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return '"' + "".join(_TOML_ESCAPES.get(c) or (f"\\u{ord(c):04x}" if _CONTROL_LINE.match(c) else c)
                             for c in v) + '"'
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, float):
        return repr(round(v, 12))
    return str(v)


def scenario_to_toml(scenario: Scenario, header: str = "") -> str:
    """TOML text of a scenario with every dimensional key in its documented unit (round-trips exactly)."""
    lines = [f"# {h}" for h in header.splitlines()] if header else []
    for sec, keys in SCHEMA.items():
        lines.append(f"\n[{sec}]")
        for k, f in keys.items():
            v = scenario.values[sec][k]
            if v is None:  # an optional key that was not given
                continue
            if f.kind == "cases":  # written after the section, as [[optimize.cases]] tables
                continue
            if sec == "frog" and k == "slices" and v and scenario.slices is not None:
                v = str(scenario.slices)
            if f.kind in ("float", "floats"):
                factor = UNITS[f.unit or "-"][1]
                disp = [x / factor for x in v] if f.kind == "floats" else v / factor
                key = f'"{k} [{f.unit}]"' if f.unit not in (None, "-") else k
                lines.append(f"{key} = {_toml_value(disp)}")
            else:
                lines.append(f"{k} = {_toml_value(v)}")
    for case in scenario.values.get("optimize", {}).get("cases") or ():
        lines += ["\n[[optimize.cases]]", f"name = {_toml_value(case['name'])}"]
        if "weight" in case:
            lines.append(f"weight = {_toml_value(case['weight'])}")
        for dotted, v in case["overrides"].items():
            sec, k = dotted.split(".", 1)
            f = SCHEMA[sec][k]
            if f.kind in ("float", "floats"):
                factor = UNITS[f.unit or "-"][1]
                disp = [x / factor for x in v] if f.kind == "floats" else v / factor
                key = f'"{dotted} [{f.unit}]"' if f.unit not in (None, "-") else f'"{dotted}"'
                lines.append(f"{key} = {_toml_value(disp)}")
            else:
                lines.append(f'"{dotted}" = {_toml_value(v)}')
    return "\n".join(lines).lstrip("\n") + "\n"


def dump_scenario(scenario: Scenario, path, header: str = "") -> Path:
    """Write a scenario file atomically (temporary file in the same folder, then rename)."""
    from .results_io import atomic_write_text

    return atomic_write_text(path, scenario_to_toml(scenario, header))


def schema_markdown() -> str:
    """The key reference of ``docs/scenarios.md``."""
    out = []
    for sec, keys in SCHEMA.items():
        out.append(f"\n### [{sec}]\n\n| key | unit | default | allowed | meaning |\n|---|---|---|---|---|")
        for k, f in keys.items():
            unit = f.unit or ""
            if f.choices:
                allowed = ", ".join(f.choices)
            elif f.low is not None or f.high is not None:
                allowed = _range_text(f)
            else:
                allowed = ""
            dflt = f.default if not isinstance(f.default, float) else f"{f.default:g}"
            dflt = (f.default_text or "(from the file)") if f.default is None else dflt
            if isinstance(f.default, list):
                dflt = ", ".join(f"{x:g}" for x in f.default)
            out.append(f"| `{k}` | {unit} | {dflt} | {allowed} | {f.doc} |")
    return "\n".join(out) + "\n"
