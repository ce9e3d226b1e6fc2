"""Orchestrator of a crossing run: :class:`Simulator` (vehicle, rails, settings) ``.run(table, speed, ...)``.

A run (``docs/dynamics.md``):

1. The contact table is packed for the kernel; a trailing move (towards -x) is run as a move towards +x over the
   table mirrored in x (the contact mechanics are reflection invariant and the vehicle is symmetric fore and aft);
   positions, yaw, pitch and longitudinal forces are mapped back to the track frame in the result.
2. The vehicle starts with its leading wheelset at ``x_start`` (default: the table's first row, plain track, in
   the direction of travel) **in static equilibrium** (:func:`frogmbs.model.statics.static_state`): no settling
   phase is needed, the first step starts at rest relative to the moving frame.
3. It runs at constant speed until the last wheelset has passed ``x_end`` (default: the table's last row, plain
   track again), i.e. until all four wheelsets have crossed the whole frog.
4. The solver stops early, with ``status='failed'`` and a reason, on divergence, excessive penetration, wheel lift
   above the flange height, a lateral shift beyond the table, a solver error or the wall-time limit.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from ..errors import InputError, SimulationFailed, check_range
from ..model.parameters import (ContactSettings, SolverSettings, VehicleParameters, vehicle_parameters)
from ..model.rails import RailParameters, rail_parameters
from .metrics import (CHECK_RAIL_METRIC_KEY, check_rail_lateral_max, crossing_metrics, run_metrics,
                      wheel_field_edge_distance_min)
from .result import SimulationResult

__all__ = ["Simulator", "InitialPerturbation"]

_JIT = {"done": False, "time": 0.0}


@dataclass(frozen=True)
class InitialPerturbation:
    """Initial offsets (for tests and studies). The lateral offsets and yaw angles are part of the static solution
    (:func:`frogmbs.model.statics.static_state` solves the contact state at them, and car body and frames follow the
    wheelsets' mean lateral offset); the car-body offsets are added to the static state afterwards."""

    wheelset_lateral: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    """Lateral displacement of each wheelset (leading first). [m]"""
    wheelset_yaw: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    """Yaw angle of each wheelset (leading first), track axes (as ``SimulationResult.wheelset_yaw``). [rad]"""
    carbody_vertical: float = 0.0
    """Car body vertical displacement. [m]"""
    carbody_pitch: float = 0.0
    """Car body pitch angle. [rad]"""


class Simulator:
    """Vehicle crossing a frog: the Exudyn model of :mod:`frogmbs.model` driven over a contact table.

    Parameters
    ----------
    vehicle : VehicleParameters or str
        Vehicle parameter set or its registry name.
    rails : RailParameters or str
        Rail parameter set or its registry name.
    solver_settings : SolverSettings, optional
        Step size, recording, wall-time limit.
    contact_settings : ContactSettings, optional
        Friction, creep model, check-rail stiffness, failure limits.
    track : FlexibleTrack, optional
        ``None`` (default): the paper's equivalent rail masses (``track.model = "lumped"``). A
        :class:`~frogmbs.model.track.FlexibleTrack`: discretely supported flexible rails over the frog
        (``track.model = "flexible"``, ``docs/dynamics.md`` section 12); the step is then at most
        ``track.max_step`` (the kept modes' frequencies need it; the step used is in ``info['step_size_s']``).

    The constructor stores its arguments unchanged; they are resolved and validated by :meth:`run`.
    """

    def __init__(self, vehicle: VehicleParameters | str = "metro_b_paper",
                 rails: RailParameters | str = "ballasted_60kg",
                 solver_settings: SolverSettings | None = None,
                 contact_settings: ContactSettings | None = None, track=None):
        self.vehicle = vehicle
        self.track = track
        self.rails = rails
        self.solver_settings = solver_settings
        self.contact_settings = contact_settings

    # ------------------------------------------------------------------------------------------------ helpers
    def _resolve(self):
        veh = vehicle_parameters(self.vehicle) if isinstance(self.vehicle, str) else self.vehicle
        rl = rail_parameters(self.rails) if isinstance(self.rails, str) else self.rails
        if not isinstance(veh, VehicleParameters):
            raise InputError(f"vehicle must be a VehicleParameters or a registered name, got {type(veh).__name__}")
        if not isinstance(rl, RailParameters):
            raise InputError(f"rails must be a RailParameters or a registered name, got {type(rl).__name__}")
        ss = (self.solver_settings or SolverSettings()).validate()
        cs = (self.contact_settings or ContactSettings()).validate()
        return veh.validate(), rl.validate(), ss, cs

    def run(self, table, speed: float, direction: str = "facing", *, x_start: float | None = None,
            x_end: float | None = None, duration: float | None = None,
            perturbation: InitialPerturbation | None = None, progress=None,
            force_filter: float = 0.0, route=None, run_in: float = 6.0) -> SimulationResult:
        """Run the vehicle over the frog of ``table`` at constant ``speed``.

        Parameters
        ----------
        table : ContactTable
            Contact table of the frog design (:mod:`frogmbs.contact.tables`).
        speed : float
            Forward speed. [m/s]
        direction : {'facing', 'trailing'}
            Facing move runs towards +x, trailing towards -x (``docs/conventions.md``).
        x_start : float, optional
            Track position of the leading wheelset at the start. Default: the table's first row in the direction
            of travel. [m]
        x_end : float, optional
            The run ends when the last wheelset has reached this track position. Default: the table's last row in
            the direction of travel. [m]
        duration : float, optional
            Run for this long instead (overrides ``x_end``). [s]
        perturbation : InitialPerturbation, optional
            Offsets added to the static initial state.
        progress : callable, optional
            ``progress(fraction)`` called about every 1 % of the steps.
        force_filter : float
            -3 dB frequency of the zero-phase low-pass applied to the wheel/rail forces before the metrics
            (:func:`frogmbs.simulation.metrics.zero_phase_lowpass`); 0 = the raw peaks. The histories in the result
            are always the raw ones; with a filter, ``info['metrics_unfiltered']`` holds the raw metrics. P1, P2 and the
            EN 14363 quotients have their own bands (:func:`frogmbs.simulation.metrics.run_metrics`);
            ``info['metric_filters']`` records the processing of every metric. [Hz]
        route : DivergingRoute, optional
            The diverging route (:class:`frogmbs.geometry.route.DivergingRoute`): the vehicle runs on its lead curve
            (the curve's fictitious forces, F_c of the paper, on every body; curvature in the creepages) and the
            check rail is taken over its whole length (``docs/dynamics.md`` section 13). None: straight track.
            Positions and yaw angles in the result are then relative to the track at each body.
        run_in : float
            With ``route``, facing: the leading wheelset starts at least this far before the end of the lead curve
            (the whole vehicle in the curve, car body and frames at their quasi-static positions, the wheelsets
            settling into their curving positions over the run-in). [m]

        Returns
        -------
        SimulationResult
            ``status`` 'ok' or 'failed' (with ``reason``); on failure the histories end where the run stopped.

        Raises
        ------
        InputError
            For invalid inputs (named field, allowed range, value received).
        """
        veh, rl, ss, cs = self._resolve()
        if self.track is not None:
            self.track.validate()
            if self.track.max_step < ss.step_size:
                import dataclasses

                ss = dataclasses.replace(ss, step_size=self.track.max_step)
        speed = check_range("speed", speed, 0.5, 100.0, "m/s")
        if direction not in ("facing", "trailing"):
            raise InputError(f"direction must be 'facing' or 'trailing', got {direction!r}")
        pert = perturbation or InitialPerturbation()
        fs = 1.0 / (ss.step_size * ss.record_every)
        force_filter = check_range("force_filter", force_filter, 0.0, 0.4 * fs, "Hz")
        if route is not None:
            route.validate()
            run_in = check_range("run_in", run_in, 0.0, 200.0, "m")
        return _run(veh, rl, ss, cs, table, speed, direction, x_start, x_end, duration, pert, progress,
                    force_filter, self.track, route, run_in)


def _run(veh, rl, ss, cs, table, speed, direction, x_start, x_end, duration, pert, progress,
         force_filter=0.0, track=None, route=None, run_in=0.0) -> SimulationResult:
    # imported here so that importing frogmbs.simulation does not import Exudyn
    from ..model.assemble import build_vehicle_model
    from ..model.statics import static_state
    from ..model.wheelrail import (FAIL_REASONS, N_ALL, N_SIG, N_WHEELSETS, SIG, P, body_record_columns,
                                   kernel_data, pack_table)

    t_setup = time.perf_counter()
    mirror = direction == "trailing"
    sgn = -1.0 if mirror else 1.0
    _, xg, _ = pack_table(table, mirror=mirror)
    r0 = float(table.nominal_radius)
    if abs(r0 - veh.nominal_radius) > 0.02:
        raise InputError(f"vehicle.wheelset.cg_height (rolling radius) {veh.nominal_radius:g} m does not match the "
                         f"contact table's nominal radius {r0:g} m")
    xw = np.array(veh.wheelset_positions)
    span = float(xw[0] - xw[-1])
    xs = float(xg[0]) if x_start is None else sgn * check_range("x_start", x_start, None, None, "m")
    if route is not None and x_start is None and not mirror:
        xs = min(xs, route.end - run_in)  # facing: start in the lead curve
    if duration is not None:
        T = check_range("duration", duration, 0.0, 120.0, "s", low_open=True)
    else:
        xe = float(xg[-1]) if x_end is None else sgn * check_range("x_end", x_end, None, None, "m")
        if xe + span <= xs:
            raise InputError(f"x_end must lie beyond x_start - {span:g} m in the direction of travel")
        T = (xe + span - xs) / speed
    h = ss.step_size
    n_steps = int(math.ceil(T / h - 1e-9))
    plane = None
    if route is not None:
        from ..geometry.route import PlaneRoute

        x_car0 = xs - xw[0]
        plane = PlaneRoute.build(route, x_car0 + float(xw.min()) - 5.0, x_car0 + speed * n_steps * h
                                 + float(xw.max()) + 5.0, mirror=mirror)
    kernel = kernel_data(table, veh, rl, cs, speed, xs - xw[0], h, mirror=mirror, route=plane)
    par = kernel.par
    P0 = veh.static_wheel_load
    info = {"step_size_s": h, "steps_requested": n_steps, "duration_s": n_steps * h, "x_start_m": sgn * xs,
            "mirrored_table": mirror, "force_filter_hz": float(force_filter)}
    if route is not None:
        info["route"] = {"name": "diverging", "lead_radius_m": route.radius, "lead_curve_end_m": route.end,
                         "curvature_ramp_m": route.ramp, "check_rail_x_m": list(route.check_x),
                         "unbalanced_lateral_acceleration_m_s2": speed ** 2 / route.radius,
                         "run_in_m": float(run_in) if not mirror else 0.0}
    flex = None
    if track is not None:
        from ..model.flexkernel import FlexKernel
        from ..model.track import build_track_model, frog_extent

        t_tr = time.perf_counter()
        # the beam around where the frog differs from plain track; the crossing section over the whole table
        tm = build_track_model(track, frog_extent(kernel.tab, kernel.xg), crossing=(float(xg[0]), float(xg[-1])))
        flex = FlexKernel(kernel, tm)
        if ss.integrator != "rk4":
            flex.for_implicit()
        kernel = flex
        p = tm.panel
        info["flexible_track"] = {
            "modes": [int(m) for m in flex.nmod], "modes_vertical": [int(m) for m in flex.nvert],
            "panel_m": [float(p.nodes[0]), float(p.nodes[-1])], "supports": int(p.supports.size),
            "crossing_section_m": list(p.crossing),
            "blend_in_m": list(p.blend_in), "blend_out_m": list(p.blend_out),
            "highest_mode_hz": float(max(s.omega.max() for s in tm.sides) / (2 * math.pi)),
            "static_correction_on": bool(track.static_correction), "roll_in_creepage": bool(track.roll_in_creepage),
            "f_cut_lateral_hz": float(track.f_cut_lateral),
            "lateral_static_correction": bool(track.lateral_static_correction),
            "creep_relaxation_length_m": float(track.relaxation_length) if track.creep_relaxation else 0.0,
            "build_s": time.perf_counter() - t_tr}
    t_jit = time.perf_counter()
    heights = (veh.car_body.cg_height, veh.frame.cg_height, veh.frame.cg_height)
    try:
        lat_yaw = dict(lateral=pert.wheelset_lateral, yaw=tuple(sgn * a for a in pert.wheelset_yaw))
        if plane is not None:
            track0 = _track_points_at_start(par, xw, veh.frame_positions)
            lat_yaw = dict(lateral=tuple(track0[j][0] + pert.wheelset_lateral[j] for j in range(N_WHEELSETS)),
                           yaw=tuple(track0[j][1] + sgn * pert.wheelset_yaw[j] for j in range(N_WHEELSETS)),
                           track_lateral=tuple(track0[j][0] for j in range(N_WHEELSETS)))
        if flex is None:
            q0, v0, sinfo = static_state(kernel, P0, (rl.stock.k_vertical, rl.frog.k_vertical), heights, **lat_yaw)
        else:
            from ..model.flexkernel import flexible_static_state

            q0, v0, sinfo = flexible_static_state(flex, P0, heights, **lat_yaw)
    except SimulationFailed as err:
        return _failed_result(str(err), direction, speed, P0, info)
    if not _JIT["done"]:
        _JIT["done"] = True
        _JIT["time"] = time.perf_counter() - t_jit
    info["jit_first_call_s"] = _JIT["time"]
    info["static"] = sinfo
    if plane is not None:
        _bodies_in_curve(q0, veh, par, speed, pert, track0, heights)
    z_static = q0[2: 6 * N_WHEELSETS: 6].copy()
    q0[N_ALL - 18 + 2] += pert.carbody_vertical
    q0[N_ALL - 18 + 4] += pert.carbody_pitch
    frozen = None
    if ss.freeze_contact_forces:
        frozen = kernel.evaluate(0.0, q0, v0)
    model = build_vehicle_model(veh, rl, kernel, q0, v0, n_steps + 1, frozen_forces=frozen,
                                frozen_in_cpp=ss.freeze_contact_forces == "cpp", flexible=flex,
                                split_modes=ss.integrator == "rk4")
    info["setup_wall_s"] = time.perf_counter() - t_setup
    outcome = model.solve(n_steps, h, max_wall_time=ss.max_wall_time, progress=progress, integrator=ss.integrator)
    info["wall_time_s"] = outcome.wall_time
    info["cpu_time_s"] = outcome.cpu_time
    info["steps_taken"] = outcome.steps
    if flex is not None:
        info["flexible_track"]["static_correction"] = flex.iterations
    info["wall_per_simulated_s"] = outcome.wall_time / max(outcome.steps * h, 1e-12)
    status, reason = "ok", ""
    flags = model.flags
    if flags[0] != 0:
        status = "failed"
        reason = (f"{FAIL_REASONS.get(int(flags[0]), 'failure')} (wheelset {int(flags[1])}, "
                  f"{'frog' if flags[2] == 1 else 'stock'} side, t = {model.fvals[0]:.4f} s, value {model.fvals[1]:.4g})")
    elif not outcome.completed:
        status = "failed"
        reason = outcome.message or "the solver stopped before the end of the run"
    # assemble the record (rows 0 .. steps; the last row was written by the last stage, at t_end)
    rec = model.rec
    nrow = min(outcome.steps + 1, rec.shape[0])
    if ss.freeze_contact_forces:
        nrow = 0
    rows = np.arange(0, nrow, ss.record_every)
    R = rec[rows]
    good = np.isfinite(R[:, 0])
    R = R[good]
    t = R[:, 0].copy()
    nsamp = t.size

    def blk(off, width):
        cols = np.array([1 + j * N_SIG + off + k for j in range(N_WHEELSETS) for k in range(width)], dtype=int)
        return R[:, cols].reshape(nsamp, N_WHEELSETS, width)

    fxyz = blk(SIG.FX, 6).reshape(nsamp, N_WHEELSETS, 2, 3)
    wsb = blk(SIG.WS, 5)
    rails = blk(SIG.RAIL, 6).reshape(nsamp, N_WHEELSETS, 2, 3)
    c0 = body_record_columns()
    bodies = R[:, c0: c0 + 15].reshape(nsamp, 3, 5)
    x_run = par[P.XC0] + speed * t[:, None] + xw[None, :]
    if route is not None:  # the kernel's look-up position: the wheelset's track point (arc length)
        x_run = blk(SIG.X, 1)[..., 0].copy()
    mflip = np.array([1.0, 1.0, 1.0, sgn, sgn])  # y, z, roll, pitch, yaw
    res = SimulationResult(
        status=status, reason=reason, direction=direction, speed=speed, t=t,
        x=sgn * x_run,
        force_longitudinal=sgn * fxyz[..., 0], force_lateral=fxyz[..., 1].copy(), force_vertical=fxyz[..., 2].copy(),
        normal_force=blk(SIG.N, 6), contact_y=blk(SIG.YC, 6),
        contact_z=blk(SIG.ZC, 6), check_force=blk(SIG.CHECK, 1)[..., 0], check_gap=blk(SIG.GAP, 1)[..., 0],
        wheelset_lateral=wsb[..., 0].copy(), wheelset_vertical=wsb[..., 1].copy(), wheelset_roll=wsb[..., 2].copy(),
        wheelset_yaw=sgn * wsb[..., 3], wheelset_spin_perturbation=wsb[..., 4].copy(),
        rail_lateral=rails[..., 0].copy(), rail_vertical=rails[..., 1].copy(), rail_roll=rails[..., 2].copy(),
        penetration_max=blk(SIG.PEN, 1)[..., 0],
        carbody=bodies[:, 0, :] * mflip, frames=bodies[:, 1:, :] * mflip,
        static_wheel_load=P0, wheelset_vertical_static=z_static, info=info,
    )
    res.check_flangeway = _check_flangeway(table, route, res.x, veh.gauge, par[P.BACK])
    has_u = getattr(table, "u_wheel", None) is not None
    if has_u:
        y_rel = wsb[..., 0][:, :, None] - (rails[..., 0] - par[P.DC: P.DC + 2][None, None, :] * rails[..., 2])
        res.contact_u_wheel = _wheel_coordinates(table, res.x, y_rel, res.normal_force)
    else:  # a table without wheel coordinates (analytic test tables)
        res.contact_u_wheel = np.full(res.normal_force.shape, np.nan)
    if nsamp:
        dt = h * ss.record_every
        res.metrics, info["metric_filters"], info["impact"] = run_metrics(
            res.force_lateral, res.force_vertical, res.wheelset_vertical, res.x, dt, P0,
            wheelset_vertical_reference=z_static, force_filter=force_filter or None)
        if force_filter:
            # the paper's metrics of the raw forces; P1/P2 and the EN 14363 quotients have their own bands whatever
            # the force filter is, so they are the ones just computed (run_metrics would compute them again)
            raw = crossing_metrics(res.force_lateral, res.force_vertical, res.wheelset_vertical, P0,
                                   wheelset_vertical_reference=z_static, dt=dt)
            info["metrics_unfiltered"] = {k: raw.get(k, v) for k, v in res.metrics.items()}
        # the check rail's wheel-back force (paper Eq. 5), processed as the other force maxima; 0 if never engaged
        res.metrics[CHECK_RAIL_METRIC_KEY] = check_rail_lateral_max(res.check_force, dt, force_filter or None)
        info["metric_filters"][CHECK_RAIL_METRIC_KEY] = {
            "lowpass_hz": float(force_filter) if force_filter else None, "sliding_mean_m": None,
            "definition": "max over all wheelsets and samples of the check-rail force F_a (paper Eq. 5)"}
        if force_filter:
            info["metrics_unfiltered"][CHECK_RAIL_METRIC_KEY] = check_rail_lateral_max(res.check_force, dt)
        if has_u:
            d = wheel_field_edge_distance_min(res.normal_force, res.contact_u_wheel, table.wheel_field_edge_u)
            res.metrics["wheel_field_edge_distance_min_m"] = d
            info["metric_filters"]["wheel_field_edge_distance_min_m"] = {
                "lowpass_hz": None, "sliding_mean_m": None,
                "definition": "min over the run of (wheel field edge - wheel-profile coordinate) of the contacts "
                              "carrying more than 1 kN; negative on the outer chamfer"}
            if force_filter:
                info["metrics_unfiltered"]["wheel_field_edge_distance_min_m"] = d
    return res


def _track_points_at_start(par, xw, xf):
    """Lateral position and heading of the route at every wheelset (rows 0..3) and frame (rows 4, 5) in the vehicle
    frame at t = 0. [m, rad]"""
    from ..model.wheelrail import P, route_at_nb, track_point_nb

    x_car = par[P.XC0]
    Ox, Oy, thc, _, _ = route_at_nb(par, x_car)
    out = []
    for d in list(xw) + list(xf):
        _, yt, pt, _ = track_point_nb(par, x_car + float(d), float(d), Ox, Oy, math.cos(thc), math.sin(thc), thc)
        out.append((float(yt), float(pt)))
    return out


def _bodies_in_curve(q0, veh, par, speed, pert, track0, heights):
    """Car body and frames where the suspension is undeformed laterally with the wheelsets at their track points
    (each frame on the chord of its two wheelsets, the car body on the chord of the frames: on a curve the car
    body's centre lies inside the track by the versine ``a^2 / 2R``), plus their quasi-static deflections under the
    curve's unbalanced lateral acceleration (:func:`frogmbs.model.curving.body_offsets_under_lateral_acceleration`),
    on top of what :func:`frogmbs.model.statics.static_state` gave them (settlement, roll, the perturbation's mean
    lateral offset). Modifies ``q0`` in place."""
    from ..model.curving import body_offsets_under_lateral_acceleration
    from ..model.wheelrail import N_ALL, N_WHEELSETS, P, route_at_nb

    _, _, _, cc, _ = route_at_nb(par, par[P.XC0])
    off = body_offsets_under_lateral_acceleration(veh, -speed * speed * cc)
    xw, xf = veh.wheelset_positions, veh.frame_positions
    yt = [track0[j][0] for j in range(N_WHEELSETS)]
    yf = [0.5 * (yt[2 * f] + yt[2 * f + 1]) for f in range(2)]
    chord = [(0.5 * (yf[0] + yf[1]), math.atan2(yf[0] - yf[1], xf[0] - xf[1]))]
    chord += [(yf[f], math.atan2(yt[2 * f] - yt[2 * f + 1], xw[2 * f] - xw[2 * f + 1])) for f in range(2)]
    pl = np.asarray(pert.wheelset_lateral, dtype=float)
    y_pert = (float(np.mean(pl)), float(np.mean(pl[:2])), float(np.mean(pl[2:])))
    roll = float(np.mean(q0[3: 6 * N_WHEELSETS: 6]))
    r0 = veh.nominal_radius
    for b in range(3):
        base = N_ALL - 18 + 6 * b
        q0[base + 1] = chord[b][0] + y_pert[b] - (heights[b] - r0) * roll + off[b, 0]
        q0[base + 2] += off[b, 1]
        q0[base + 3] += off[b, 2]
        q0[base + 5] = chord[b][1]


def _check_flangeway(table, route, x, gauge, back) -> np.ndarray:
    """The check rail's flangeway at every wheelset's position ``x`` [m, track coordinates] as the kernel uses it
    (Eq. 4's ``Delta_a(x)``: from the route's check rail on a curved route, else from the table's ``check_gap0``,
    held beyond the table's ends), NaN where there is no check rail. [m]"""
    if route is not None:
        cx, cg = route.check_nodes()
        g0 = np.where((x >= cx[0]) & (x <= cx[-1]), np.interp(x, cx, cg), np.nan)
    else:
        xt = np.asarray(table.x, dtype=float)
        gt = np.asarray(table.check_gap0, dtype=float)
        xc = np.clip(x, xt[0], xt[-1])
        i = np.clip(np.searchsorted(xt, xc, side="right") - 1, 0, xt.size - 2)
        w = (xc - xt[i]) / (xt[i + 1] - xt[i])
        with np.errstate(invalid="ignore"):
            g0 = np.where(np.isfinite(gt[i]) & np.isfinite(gt[i + 1]), gt[i] * (1 - w) + gt[i + 1] * w, np.nan)
    return g0 - back + 0.5 * gauge


def _wheel_coordinates(table, x, y_rel, normal_force) -> np.ndarray:
    """Wheel-profile coordinate of every candidate's contact point over a run, shape (n, 4, 6), NaN without force.

    The table's ``u_wheel`` is interpolated bilinearly in (x, y_rel) over the cell corners where the candidate
    exists (the corner weights of the force kernel, :mod:`frogmbs.model.wheelrail`), at the wheel positions
    ``x`` (n, 4) [m, table coordinates] and lateral shifts relative to the rail head ``y_rel`` (n, 4, 2) [m]."""
    from ..contact.tables import ABSENT_DZ, CANDIDATE_SIDE

    xt = np.asarray(table.x, dtype=float)
    yt = np.asarray(table.y, dtype=float)
    n, nw = x.shape
    out = np.full((n, nw, len(CANDIDATE_SIDE)), np.nan)
    xc = np.clip(x, xt[0], xt[-1])
    ix = np.clip(np.searchsorted(xt, xc, side="right") - 1, 0, xt.size - 2)
    fx = (xc - xt[ix]) / (xt[ix + 1] - xt[ix])
    for c, side in enumerate(CANDIDATE_SIDE):
        # only where the candidate carries (NaN elsewhere): the same element-wise expressions on those samples
        sel = normal_force[:, :, c] > 0.0
        if not sel.any():
            continue
        ixc, fxc = ix[sel], fx[sel]
        yr = np.clip(y_rel[:, :, side][sel], yt[0], yt[-1])
        iy = np.clip(np.searchsorted(yt, yr, side="right") - 1, 0, yt.size - 2)
        fy = (yr - yt[iy]) / (yt[iy + 1] - yt[iy])
        num = np.zeros(yr.shape)
        den = np.zeros(yr.shape)
        for a, wa in ((0, 1.0 - fxc), (1, fxc)):
            for b, wb in ((0, 1.0 - fy), (1, fy)):
                w = wa * wb * (table.dz[c, ixc + a, iy + b] > ABSENT_DZ / 2)
                num += w * table.u_wheel[c, ixc + a, iy + b]
                den += w
        oc = out[:, :, c]
        oc[sel] = np.where(den > 1e-12, num / np.where(den > 1e-12, den, 1.0), np.nan)
    return out


def _failed_result(reason: str, direction: str, speed: float, P0: float, info: dict) -> SimulationResult:
    e2 = np.zeros((0, 4, 2))
    e6 = np.zeros((0, 4, 6))
    e1 = np.zeros((0, 4))
    return SimulationResult(
        status="failed", reason=reason, direction=direction, speed=speed, t=np.zeros(0), x=e1,
        force_longitudinal=e2, force_lateral=e2, force_vertical=e2, normal_force=e6, contact_y=e6, contact_z=e6,
        check_force=e1, check_gap=e1, check_flangeway=e1, wheelset_lateral=e1, wheelset_vertical=e1, wheelset_roll=e1, wheelset_yaw=e1,
        wheelset_spin_perturbation=e1, rail_lateral=e2, rail_vertical=e2, rail_roll=e2, penetration_max=e1,
        carbody=np.zeros((0, 5)), frames=np.zeros((0, 2, 5)), static_wheel_load=P0,
        wheelset_vertical_static=np.zeros(4), info=info,
    )

