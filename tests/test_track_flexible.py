"""Flexible track (issue 9): the reduced Timoshenko rails on discrete supports against independent references.

References: :func:`frogmbs.model.track.exact_receptance` (the same discretely supported beam solved exactly in the
frequency domain, no finite elements, no modes), the closed-form pinned-pinned frequency of a simply supported
Timoshenko span, and a beam six times longer (the panel's ends do not reflect). Tolerances are the issue's (5 %),
set before the results were looked at.
"""

from __future__ import annotations

import numpy as np
import pytest

from frogmbs.errors import InputError
from frogmbs.model.track import (FlexibleTrack, SupportParameters, build_track_model, centre_points,
                                 exact_receptance, pinned_pinned_frequency, receptance_peaks, support_cut_on)

FROG = (0.0, 1.0)


@pytest.fixture(scope="module")
def model():
    return build_track_model(FlexibleTrack(), FROG)


def _peak(fun, lo, hi, n=41):
    f = np.geomspace(lo, hi, n)
    y = np.abs(fun(f))
    i = int(np.argmax(y))
    assert 0 < i < n - 1, "peak at the edge of the search band"
    y0, y1, y2 = np.log(y[i - 1: i + 2])
    dlt = 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2)
    return float(np.exp(np.log(f[i]) + dlt * np.log(f[1] / f[0]))), float(y[i])


def test_vertical_receptance_resonances_match_the_exact_solution(model):
    tr, p = model.track, model.panel
    xs, xm = centre_points(p)
    ends = (p.nodes[0], p.nodes[-1])
    coarse = np.geomspace(30.0, 2000.0, 60)
    pk = receptance_peaks(coarse, model.receptance(0, xs, coarse), model.receptance(0, xm, coarse))

    def ex(x):
        return lambda f: exact_receptance(tr, p.supports, ends, x, f)

    def md(x):
        return lambda f: model.receptance(0, x, f)

    def ratio(x_num, x_den, src):
        return lambda f: src(x_num)(f) / src(x_den)(f)

    for name, band, fun in (("sleeper_on_ballast", (0.8, 1.25), lambda s: s(xs)),
                            ("track_on_ballast", (0.7, 1.4), lambda s: s(xs))):
        lo, hi = pk[name] * band[0], pk[name] * band[1]
        f_ex, h_ex = _peak(fun(ex), lo, hi)
        f_md, h_md = _peak(fun(md), lo, hi)
        assert abs(f_md / f_ex - 1) < 0.05, (name, f_md, f_ex)
        assert abs(h_md / h_ex - 1) < 0.05, (name, h_md, h_ex)
        # the receptance at mid-span at the same frequency
        assert abs(abs(md(xm)([f_ex])[0]) / abs(ex(xm)([f_ex])[0]) - 1) < 0.05, name
    # the rail-on-pad resonance (overdamped with these pads: no peak) at its undamped frequency
    f_rp = float(support_cut_on(tr)[2])
    assert 200.0 < f_rp < 400.0
    for x in (xs, xm):
        assert abs(abs(md(x)([f_rp])[0]) / abs(ex(x)([f_rp])[0]) - 1) < 0.05
    # pinned-pinned: the peak of mid-span over support receptance
    lo, hi = 0.9 * pk["pinned_pinned"], 1.1 * pk["pinned_pinned"]
    f_ex, _ = _peak(ratio(xm, xs, ex), lo, hi)
    f_md, _ = _peak(ratio(xm, xs, md), lo, hi)
    assert abs(f_md / f_ex - 1) < 0.05, (f_md, f_ex)
    # magnitude at mid-span at the pinned-pinned frequency of the exact solution
    assert abs(abs(md(xm)([f_ex])[0]) / abs(ex(xm)([f_ex])[0]) - 1) < 0.05


def test_vertical_receptance_to_2khz_with_the_static_correction(model):
    """Vertical point receptance above a support and at mid-span, 30 Hz - 2 kHz (the rail-on-pad, sleeper-on-
    ballast and pinned-pinned resonances included), within 5 % of the exact solution (the issue's tolerance), with
    the residual flexibility of the cut modes in series (mode-acceleration method); also 1/16 of a bay inside
    the elements next to both points. With the earlier 8 elements per bay and modes to 3 kHz this failed around
    the pinned-pinned resonance (+7.4 % above a support, -6.8 % at mid-span, -7.8 % inside an element)."""
    tr, p = model.track, model.panel
    xs, xm = centre_points(p)
    d = tr.support.spacing
    ends = (p.nodes[0], p.nodes[-1])
    f_pp = pinned_pinned_frequency(tr.rail, tr.support.spacing)
    f = np.unique(np.concatenate([np.geomspace(30.0, 2000.0, 48), f_pp * np.linspace(0.78, 1.12, 12)]))
    for x in (xs, xm, xs + d / 16, xm + d / 16):
        err = np.abs(model.receptance(0, x, f)) / np.abs(exact_receptance(tr, p.supports, ends, x, f)) - 1
        assert np.all(np.abs(err) < 0.05), (x, f[np.argmax(np.abs(err))], err[np.argmax(np.abs(err))])


def test_pinned_pinned_frequency_against_the_closed_form(model):
    xs, xm = centre_points(model.panel)
    f = np.geomspace(30.0, 2000.0, 60)
    pk = receptance_peaks(f, model.receptance(0, xs, f), model.receptance(0, xm, f))
    f_pp, _ = _peak(lambda ff: model.receptance(0, xm, ff) / model.receptance(0, xs, ff),
                    0.9 * pk["pinned_pinned"], 1.1 * pk["pinned_pinned"])
    ref = pinned_pinned_frequency(model.track.rail, model.track.support.spacing)
    assert 900.0 < ref < 1300.0  # about 1 kHz for a 60 kg/m rail on 0.6 m sleepers
    assert abs(f_pp / ref - 1) < 0.05, (f_pp, ref)


def test_lateral_receptance_matches_the_exact_solution_below_its_validity_limit(model):
    tr, p = model.track, model.panel
    xs, xm = centre_points(p)
    ends = (p.nodes[0], p.nodes[-1])
    f = np.geomspace(30.0, 300.0, 14)  # the lateral model's stated limit (docs/dynamics.md 12.2): 300 Hz
    for x in (xs, xm):
        ex = exact_receptance(tr, p.supports, ends, x, f, "lateral")
        md = model.receptance(0, x, f, "lateral")
        assert np.all(np.abs(np.abs(md) / np.abs(ex) - 1) < 0.05), np.abs(md) / np.abs(ex)
    # the lateral resonance of the rail on its fasteners
    f_ex, _ = _peak(lambda ff: exact_receptance(tr, p.supports, ends, xs, ff, "lateral"), 25.0, 120.0, 25)
    f_md, _ = _peak(lambda ff: model.receptance(0, xs, ff, "lateral"), 25.0, 120.0, 25)
    assert abs(f_md / f_ex - 1) < 0.05


@pytest.fixture(scope="module")
def model_lateral():
    """The lateral model valid above 300 Hz (``track.lateral_model = "modes_2500hz"``)."""
    return build_track_model(FlexibleTrack(f_cut_lateral=2500.0, lateral_static_correction=True,
                                           creep_relaxation=True), FROG)


def test_lateral_receptance_through_the_pinned_pinned_band_with_modes_to_2500hz(model_lateral):
    """Lateral point receptance of ``track.lateral_model = "modes_2500hz"`` (modes to 2.5 kHz and their residual
    flexibility in series) within 5 % of the exact solution (the issue's tolerance, set before the results) from
    30 Hz to 1.12 times the lateral pinned-pinned frequency, with 12 extra frequencies in 0.78-1.12 times it,
    above a support, at mid-span and 1/16 of a bay inside the elements next to both; the rail-on-fastener
    resonance (frequency and magnitude) and the pinned-pinned frequency (peak of mid-span over support) within
    5 %. With the default lateral modes to 800 Hz and no correction the error is +40 % above a support at 430-620
    Hz (docs/dynamics.md 12.2)."""
    m = model_lateral
    tr, p = m.track, m.panel
    xs, xm = centre_points(p)
    d = tr.support.spacing
    ends = (p.nodes[0], p.nodes[-1])
    f_pp = pinned_pinned_frequency(tr.rail, d, "lateral")
    assert 450.0 < f_pp < 650.0
    f = np.unique(np.concatenate([np.geomspace(30.0, 1.12 * f_pp, 40), f_pp * np.linspace(0.78, 1.12, 12)]))

    def ex(x):
        return lambda ff: exact_receptance(tr, p.supports, ends, x, ff, "lateral")

    def md(x):
        return lambda ff: m.receptance(0, x, ff, "lateral")

    for x in (xs, xm, xs + d / 16, xm + d / 16):
        err = np.abs(md(x)(f)) / np.abs(ex(x)(f)) - 1
        assert np.all(np.abs(err) < 0.05), (x, f[np.argmax(np.abs(err))], err[np.argmax(np.abs(err))])
    # the rail on its fasteners: peak frequency and magnitude above a support, the magnitude at mid-span there
    f_ex, h_ex = _peak(ex(xs), 25.0, 120.0, 25)
    f_md, h_md = _peak(md(xs), 25.0, 120.0, 25)
    assert abs(f_md / f_ex - 1) < 0.05 and abs(h_md / h_ex - 1) < 0.05, (f_md, f_ex, h_md, h_ex)
    assert abs(abs(md(xm)([f_ex])[0]) / abs(ex(xm)([f_ex])[0]) - 1) < 0.05
    # pinned-pinned: the peak of mid-span over support receptance, and the magnitudes at its exact frequency
    f_ex, _ = _peak(lambda ff: ex(xm)(ff) / ex(xs)(ff), 0.8 * f_pp, 1.2 * f_pp)
    f_md, _ = _peak(lambda ff: md(xm)(ff) / md(xs)(ff), 0.8 * f_pp, 1.2 * f_pp)
    assert abs(f_md / f_ex - 1) < 0.05, (f_md, f_ex)
    assert abs(f_ex / f_pp - 1) < 0.05, (f_ex, f_pp)
    for x in (xs, xm):
        assert abs(abs(md(x)([f_ex])[0]) / abs(ex(x)([f_ex])[0]) - 1) < 0.05, x


def test_the_panel_ends_do_not_reflect(model):
    """The receptance at the panel's centre equals that of a beam six times longer within 5 % (exact solutions)."""
    tr, p = model.track, model.panel
    d = tr.support.spacing
    xs, xm = centre_points(p)
    sup = np.concatenate([p.supports[0] - d * np.arange(25, 0, -1), p.supports,
                          p.supports[-1] + d * np.arange(1, 26)])
    f = np.geomspace(30.0, 2000.0, 12)
    for x in (xs, xm):
        short = exact_receptance(tr, p.supports, (p.nodes[0], p.nodes[-1]), x, f)
        long_ = exact_receptance(tr, sup, (sup[0] - d / 2, sup[-1] + d / 2), x, f)
        assert np.all(np.abs(np.abs(short) / np.abs(long_) - 1) < 0.05)


def test_static_compliance_of_the_reduced_model(model):
    """At 0.5 Hz (quasi-static: the dynamic part is (0.5 / 52)^2 = 1e-4 of the track-on-ballast resonance) the
    reduced model's vertical receptance with the static correction equals the exact one within 0.1 %, at the
    nodes and inside the elements (without the correction the truncated modes and the element interiors miss
    about 1 %)."""
    tr, p = model.track, model.panel
    xs, xm = centre_points(p)
    le = p.nodes[1] - p.nodes[0]
    ends = (p.nodes[0], p.nodes[-1])
    for x in (xs, xm, xs + 0.5 * le, xm + 0.3 * le):
        ex = exact_receptance(tr, p.supports, ends, x, [0.5])[0]
        md = model.receptance(0, x, [0.5])[0]
        assert abs(abs(md) / abs(ex) - 1) < 1e-3, (x, abs(md) / abs(ex))
    ex = exact_receptance(tr, p.supports, ends, xs, [0.5])[0]
    # and it is close to the Winkler estimate of the lumped model (same supports in series, smeared)
    from frogmbs.model.rails import equivalent_rail

    k_lumped = equivalent_rail()[0].k_vertical
    assert abs(1.0 / abs(ex) / k_lumped - 1) < 0.10


def test_crossing_side_is_stiffer_and_heavier(model):
    xs, _ = centre_points(model.panel)
    # the frog range (0, 1) holds the crossing section on side 1; the panel centre lies outside it, so compare
    # at the frog's middle
    xc = 0.5
    f = np.array([1.0])
    assert abs(model.receptance(1, xc, f)[0]) < abs(model.receptance(0, xc, f)[0])


def test_bad_track_input_names_the_key():
    with pytest.raises(InputError, match=r"track\.pad_stiffness must be in \(0, 1e\+11\] N/m, got -1"):
        FlexibleTrack(support=SupportParameters(pad_stiffness=-1.0)).validate()
    with pytest.raises(InputError, match=r"track\.support_spacing must be in \[0\.3, 1\.2\] m"):
        FlexibleTrack(support=SupportParameters(spacing=2.0)).validate()
    with pytest.raises(InputError, match="track.blend must be at least two support spacings"):
        FlexibleTrack(blend=0.5).validate()


def test_scenario_track_model_key(tmp_path):
    from frogmbs.errors import ScenarioError
    from frogmbs.io.scenario import load_scenario
    from frogmbs.study import flexible_track

    src = "scenarios/no12_main_facing.toml"
    assert flexible_track(load_scenario(src)) is None
    ft = flexible_track(load_scenario(src, ["track.model=flexible", "track.pad_stiffness=120"]))
    assert ft is not None and ft.support.pad_stiffness == pytest.approx(1.2e8)
    with pytest.raises(ScenarioError, match="track.model: must be one of lumped, flexible, got 'beam'"):
        load_scenario(src, ["track.model=beam"])
    with pytest.raises(ScenarioError, match=r"track.pad_stiffness: must be in \(0, 100000\] MN/m, got -5"):
        load_scenario(src, ["track.pad_stiffness=-5"])
    with pytest.raises(ScenarioError, match=r"track.support_spacing: must be in \[0.3, 1.2\] m, got 3"):
        load_scenario(src, ["track.support_spacing=3"])
    # the default lateral model is modes_2500hz (docs/dynamics.md 12.11), modes_800hz stays selectable
    fields = ("f_cut_lateral", "lateral_static_correction", "creep_relaxation", "roll_in_creepage")
    for extra in ([], ["track.lateral_model=modes_2500hz"]):
        ft = flexible_track(load_scenario(src, ["track.model=flexible"] + extra))
        assert tuple(getattr(ft, f) for f in fields) == (2500.0, True, True, True)
    ft = flexible_track(load_scenario(src, ["track.model=flexible", "track.lateral_model=modes_800hz"]))
    assert tuple(getattr(ft, f) for f in fields) == (800.0, False, False, False)
    assert ft == FlexibleTrack(support=ft.support)  # the dataclass defaults
    with pytest.raises(ScenarioError, match="track.lateral_model: must be one of modes_2500hz, modes_800hz"):
        load_scenario(src, ["track.lateral_model=modes_9000hz"])
    with pytest.raises(InputError, match="track.lateral_model must be one of modes_2500hz, modes_800hz, got 'x'"):
        FlexibleTrack.for_lateral_model("x")
    # valid on both routes (the diverging route's ring was the creepage without the roll rate; 12.11)
    ft = flexible_track(load_scenario("scenarios/no12_diverging_facing.toml", ["track.model=flexible"]))
    assert ft.roll_in_creepage and ft.creep_relaxation
    with pytest.raises(InputError, match=r"track.relaxation_length must be in \(0, 0.1\] m, got -0.001"):
        FlexibleTrack(relaxation_length=-1e-3).validate()


def test_lateral_forces_with_modes_to_2500hz_converge_in_the_step(pair, no12):
    """``track.lateral_model = "modes_2500hz"`` (the rail's roll rate in the creepages included) on the No. 12
    crossing (the first 0.21 s: the leading wheelsets through the frog, where the lateral maxima of the whole run
    are): the stock- and frog-side lateral force maxima
    change by at most 2 % (the issue's criterion) between RK4 steps of 1e-4 and 5e-5 s. With the same modes and the
    steady creepage the stock side's maximum is 27 % higher at 1e-4 s than at 5e-5 s (the rail head's creep mode,
    ``h lambda`` = -3.2, is outside RK4's stability region; docs/dynamics.md 12.10)."""
    from frogmbs.contact.tables import build_contact_table
    from frogmbs.model.parameters import SolverSettings
    from frogmbs.simulation.simulator import Simulator

    table = build_contact_table(no12, pair)
    ft = FlexibleTrack.for_lateral_model("modes_2500hz")
    peaks = []
    for h in (1e-4, 5e-5):
        r = Simulator(track=ft, solver_settings=SolverSettings(step_size=h)).run(table, 80 / 3.6, duration=0.21)
        assert r.status == "ok", r.reason
        assert r.info["step_size_s"] == h
        peaks.append(np.max(np.abs(r.force_lateral), axis=(0, 1)))
    assert np.all(peaks[0] > 3e3), peaks  # the flange forces of the crossing are in the window
    assert np.all(np.abs(peaks[0] / peaks[1] - 1) < 0.02), peaks


def test_flexible_run_on_plain_track_stays_static():
    """Vehicle on plain track with the flexible panel: it starts in static equilibrium (wheels on the beam, in the
    blend zone and on the equivalent rails) and stays there while wheels run through the blend zone; on the beam
    the wheel load varies only by the parametric excitation of the discrete supports (sleeper passing)."""
    from frogmbs.model._testing import cone_table
    from frogmbs.model.parameters import SolverSettings
    from frogmbs.simulation.simulator import Simulator

    table = cone_table(x=np.arange(-1.0, 1.01, 0.5))
    sim = Simulator(solver_settings=SolverSettings(step_size=1e-4), track=FlexibleTrack())
    res = sim.run(table, 80 / 3.6, duration=0.15)
    assert res.status == "ok", res.reason
    info = res.info["flexible_track"]
    assert info["modes"][0] > 50
    assert res.info["static"]["flexible_static_rail_mismatch_m"] < 1e-9
    P0 = res.static_wheel_load
    rel = res.force_vertical / P0 - 1.0
    on_lumped = res.x[:, 2:] < -6.0  # wheelsets 2, 3 stay on the equivalent rails
    assert np.max(np.abs(rel[:, 2:][on_lumped])) < 3e-3  # only the car body's response to the front bogie
    assert abs(np.mean(rel[:, :2])) < 2e-3  # no net load shift
    assert np.max(np.abs(rel)) < 0.03  # sleeper passing (37 Hz at 80 km/h) and the start of motion
    # the rail under the leading wheel (fully on the beam) sags like the beam's static point stiffness
    assert 0.5e-3 < -res.rail_vertical[0, 0, 0] < 2.0e-3


def _dip_run(track, h, alpha=0.005, half_length=0.5):
    from frogmbs.model._testing import cone_table
    from frogmbs.model.parameters import SolverSettings
    from frogmbs.simulation.metrics import impact_forces
    from frogmbs.simulation.simulator import Simulator

    x = np.round(np.arange(-3.0, 3.0001, 0.02), 9)
    table = cone_table(x=x, rail_z=lambda xx: np.where(np.abs(xx) < half_length,
                                                       -alpha * (half_length - np.abs(xx)), 0.0))
    res = Simulator(solver_settings=SolverSettings(step_size=h), track=track).run(table, 80 / 3.6, x_start=-1.5,
                                                                                 duration=0.11)
    assert res.status == "ok", res.reason
    imp = impact_forces(res.force_vertical[:, 0, :], float(res.t[1] - res.t[0]))
    return res, table, imp


def test_modes_as_their_own_object_give_the_same_run_bit_for_bit(monkeypatch):
    """The modal coordinates as an Exudyn object of their own (their state read from the system, their forces set
    as its force vector by the user function: assemble.MODAL_OBJECT; the function on the contact object or on a
    one-coordinate driver object evaluated before it, assemble.DRIVER_OBJECT) against the modes as
    coordinates of the contact object: every result array equal bit for bit through a dip under the leading
    wheelset (modes loaded and ringing). A force vector read before it is set (one stage late) or a stage state
    other than the one of the contact object's lists would change the forces at the first step on the beam."""
    from frogmbs.model import assemble
    from frogmbs.model._testing import cone_table
    from frogmbs.model.parameters import SolverSettings
    from frogmbs.simulation.simulator import Simulator

    x = np.round(np.arange(-3.0, 3.0001, 0.02), 9)
    table = cone_table(x=x, rail_z=lambda xx: np.where(np.abs(xx) < 0.5, -0.005 * (0.5 - np.abs(xx)), 0.0))
    runs = []
    # split with the user function on a driver object (assemble.DRIVER_OBJECT: the contact object's forces set as
    # its force vector too), split with it on the contact object, not split
    for split, driver in ((True, True), (True, False), (False, False)):
        monkeypatch.setattr(assemble, "MODAL_OBJECT", split)
        monkeypatch.setattr(assemble, "DRIVER_OBJECT", driver)
        res = Simulator(solver_settings=SolverSettings(step_size=1e-4), track=FlexibleTrack()).run(
            table, 80 / 3.6, x_start=-0.3, duration=0.03)
        assert res.status == "ok", res.reason
        runs.append(res)
    a = runs[0]
    assert np.max(np.abs(a.force_vertical[:, 0] / a.static_wheel_load - 1)) > 0.1  # the dip loads the beam
    names = [k for k, v in vars(a).items() if isinstance(v, np.ndarray)]
    assert len(names) > 20
    for b in runs[1:]:
        for k in names:
            assert np.array_equal(getattr(a, k), getattr(b, k), equal_nan=True), k
        assert {k: repr(v) for k, v in a.metrics.items()} == {k: repr(v) for k, v in b.metrics.items()}


def test_dipped_joint_p1_p2_against_jenkins():
    """A symmetric dip (2 alpha = 10 mrad) under the leading wheelset at 80 km/h: P1 and P2 (the metrics' own
    definitions) within 15 % of Jenkins' formulas evaluated with the model's own effective masses."""
    from frogmbs.model.parameters import vehicle_parameters
    from frogmbs.model.track import effective_parameters, jenkins_forces

    alpha = 0.005
    tr = FlexibleTrack()
    res, table, imp = _dip_run(tr, 1e-4, alpha)
    veh = vehicle_parameters()
    P0 = veh.static_wheel_load
    k_h = float(table.k_hertz[0, 0, table.y.size // 2])
    kH = 1.5 * k_h ** (2.0 / 3.0) * P0 ** (1.0 / 3.0)  # dN/d(delta) of N = k delta^1.5 at P0
    model = build_track_model(tr, (float(table.x[0]), float(table.x[-1])))
    ep = effective_parameters(model, 0, 0.0)
    assert 40.0 < ep["m_rail"] < 120.0 and ep["m_t"] > 3 * ep["m_rail"]
    p1, p2 = jenkins_forces(P0, 2 * alpha, 80 / 3.6, veh.wheelset.mass / 2, kH, ep["m_rail"], ep["k_t"], ep["m_t"],
                            ep["c_t"])
    assert abs(imp["p1"] / p1 - 1) < 0.15, (imp["p1"], p1)
    assert abs(imp["p2"] / p2 - 1) < 0.15, (imp["p2"], p2)
    assert imp["p1"] > imp["p2"] > 1.3 * P0


def test_impact_forces_converge_in_modes_elements_and_step():
    """P1 and P2 at the dipped joint change by at most 2 % when the resolution doubles: twice the modal cut-off
    frequencies (with half the step, which they need), twice the elements per bay, half the step."""
    import dataclasses

    base = FlexibleTrack()
    _, _, ref = _dip_run(base, 1e-4)
    variants = (
        (dataclasses.replace(base, f_cut_vertical=2 * base.f_cut_vertical, f_cut_lateral=2 * base.f_cut_lateral,
                             max_step=5e-5), 5e-5),
        (dataclasses.replace(base, elements_per_bay=2 * base.elements_per_bay), 1e-4),
        (dataclasses.replace(base, max_step=5e-5), 5e-5),
    )
    for tr, h in variants:
        _, _, imp = _dip_run(tr, h)
        for k in ("p1", "p2"):
            assert abs(imp[k] / ref[k] - 1) <= 0.02, (k, imp[k], ref[k])


def test_track_cli_json(tmp_path, capsys):
    import json

    from frogmbs.cli import main

    rc = main(["track", "scenarios/no12_main_facing.toml", "--out", str(tmp_path), "--json"])
    assert rc == 0
    doc = json.loads(capsys.readouterr().out)
    pk = doc["peaks_hz"]
    assert set(pk) == {"rail_on_pad", "pinned_pinned", "track_on_ballast"}
    assert 30 < pk["track_on_ballast"] < pk["rail_on_pad"] < pk["pinned_pinned"] < 2000
    r = doc["receptance"]
    n = len(r["frequency_hz"])
    assert n > 50 and len(r["vertical_midspan_m_per_N"]) == n == len(r["vertical_support_m_per_N"])
    # at the pinned-pinned frequency the mid-span receptance exceeds the one above the support
    i = int(np.argmin(np.abs(np.asarray(r["frequency_hz"]) - pk["pinned_pinned"])))
    assert r["vertical_midspan_m_per_N"][i] > 2 * r["vertical_support_m_per_N"][i]
    for f in ("receptance.csv", "track.json", "figures/receptance.png", "command.json"):
        assert (tmp_path / f).is_file()
    # the same folder with other inputs is refused (as for every command) unless --overwrite
    capsys.readouterr()
    assert main(["track", "scenarios/no12_main_facing.toml", "--out", str(tmp_path), "--reference"]) == 2
    assert "--overwrite" in capsys.readouterr().err
    # a bad value is one clear line naming the key
    assert main(["track", "scenarios/no12_main_facing.toml", "--set", "track.pad_stiffness=-3"]) == 2
    assert "track.pad_stiffness" in capsys.readouterr().err


def test_roll_in_creepage_needs_the_small_step():
    """The rail's roll rate in the creepages makes the rail head's lateral mode too fast for RK4 at 1e-4 s
    (docs/dynamics.md 12.4): asking for it with a larger step is refused, naming the key, the limit and the value."""
    with pytest.raises(InputError, match=r"track\.max_step must be at most 5e-05 s with track\.roll_in_creepage.*"
                                         r"got 0\.0001 s"):
        FlexibleTrack(roll_in_creepage=True).validate()
    FlexibleTrack(roll_in_creepage=True, max_step=5e-5).validate()
    # with the relaxed creepage the head's roll mode is a damped oscillation inside RK4's region (12.10)
    FlexibleTrack(roll_in_creepage=True, creep_relaxation=True).validate()
