"""Flexible track (issue 9): validation numbers, resolution, step and integrator (docs/dynamics.md section 12).

1. Receptance of the reduced model against the exact solution of the same discretely supported beam (vertical,
   above a support and at mid-span) at the resonances; the pinned-pinned frequency against its closed form; the
   largest error per band to 2 kHz for the models of earlier sessions and as it is (``--skip-dip``: only this
   part).
1b. ``--causes``: where the remaining error comes from (docs/dynamics.md 12.2): the full finite-element model (no
   modes) against the exact solution for 8/16/32 elements per bay (the elements), the reduced model against the
   full one for several modal cut-offs (the truncation), and laterally the same plus the damped (complex) modes
   of the full model with a static residual (what a first-order reduction would reach), and why such a reduction
   is not in the model: the kept states' velocity feedthrough against the lateral creep, the closed loop's
   stability, the highest Ritz frequency of the passive Galerkin alternative; and the second-order alternative,
   real lateral modes to 0.8-3 kHz with a lateral static correction, with the creep (``--damped-only``: only
   these two).
2. A dipped joint (2 alpha = 10 mrad, both rails, 80 km/h) under the leading wheelset: P1 and P2 (the metrics'
   definitions) against Jenkins' formulas with the model's own Rayleigh masses; the same with twice the modal
   cut-off, twice the elements, half the step; the integrators: RK4 at 2e-4 / 1e-4 / 5e-5 s and Exudyn's
   generalised-alpha at 2e-4 / 1e-4 s (with their wall times).

Run: ``python bench/bench_track.py [--json out.json] [--skip-dip] [--causes] [--damped-only]`` (a few minutes; the machine may be
shared: the wall times are single runs, the ratios are the reliable part).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import time

import numpy as np


def dip_table(alpha: float = 0.005, half_length: float = 0.5):
    from frogmbs.model._testing import cone_table

    x = np.round(np.arange(-3.0, 3.0001, 0.02), 9)
    return cone_table(x=x, rail_z=lambda xx: np.where(np.abs(xx) < half_length,
                                                      -alpha * (half_length - np.abs(xx)), 0.0))


def dip_run(table, track, h, integrator="rk4"):
    from frogmbs.model.parameters import SolverSettings
    from frogmbs.simulation.metrics import impact_forces
    from frogmbs.simulation.simulator import Simulator

    res = Simulator(solver_settings=SolverSettings(step_size=h, integrator=integrator), track=track).run(
        table, 80 / 3.6, x_start=-1.5, duration=0.11)
    if res.status != "ok" or res.t.size < 10:
        return res, {"p1": float("nan"), "p2": float("nan")}
    return res, impact_forces(res.force_vertical[:, 0, :], float(res.t[1] - res.t[0]))


#: Bands of the receptance comparison (docs/dynamics.md 12.2). [Hz]
BANDS = ((30, 500), (500, 900), (900, 1050), (1050, 1250), (1250, 1500), (1500, 2000))


def receptance_bands(base) -> list[dict]:
    """Largest signed error of the vertical receptance against the exact solution in each band of :data:`BANDS`
    (120 frequencies 30 Hz - 2 kHz), above a support, at mid-span and 1/16 of a bay after each, for the models of
    the earlier sessions (4 elements per bay and modes to 3 kHz without the static correction; 8 elements per bay
    and modes to 3 kHz with it) and as it is."""
    from frogmbs.model.track import build_track_model, centre_points, exact_receptance

    f = np.geomspace(30.0, 2000.0, 120)
    rows = []
    print("\nvertical receptance, largest error per band (model / exact - 1):")
    for label, tr in (("4 elements per bay, 3 kHz, no correction",
                       dataclasses.replace(base, elements_per_bay=4, f_cut_vertical=3000.0,
                                           static_correction=False)),
                      ("8 elements per bay, 3 kHz, static correction",
                       dataclasses.replace(base, elements_per_bay=8, f_cut_vertical=3000.0)),
                      ("as is", base)):
        m = build_track_model(tr, (0.0, 1.0))
        p = m.panel
        xs, xm = centre_points(p)
        d = tr.support.spacing
        ends = (p.nodes[0], p.nodes[-1])
        for name, x in (("support", xs), ("mid-span", xm), ("support + d/16", xs + d / 16),
                        ("mid-span + d/16", xm + d / 16)):
            e = np.abs(m.receptance(0, x, f)) / np.abs(exact_receptance(tr, p.supports, ends, x, f)) - 1
            worst = []
            for lo, hi in BANDS:
                sel = e[(f >= lo) & (f <= hi)]
                worst.append(float(sel[np.argmax(np.abs(sel))]))
            rows.append({"model": label, "point": name, "bands_hz": BANDS, "largest_error": worst})
            print(f"  {label:44s} {name:16s} " + " ".join(f"{lo}-{hi}: {w:+.1%}" for (lo, hi), w in zip(BANDS, worst)))
    return rows


def _load(model, side: int, x: float, direction: str) -> np.ndarray:
    """Consistent load vector of a unit force at ``x`` on the full finite-element model of one side."""
    from frogmbs.model.track import _iie_shapes

    s = model.sides[side]
    nodes = model.panel.nodes
    e = int(np.clip(np.searchsorted(nodes, x, side="right") - 1, 0, nodes.size - 2))
    L = nodes[e + 1] - nodes[e]
    vert = direction == "vertical"
    Nw = _iie_shapes((x - nodes[e]) / L, L, (s.ph_v if vert else s.ph_l)[e])[0]
    nn = model.panel.nodes.size
    F = np.zeros(2 * nn + 2 * model.panel.supports.size if vert else 3 * nn)
    F[[2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3] if vert else [3 * e, 3 * e + 1, 3 * e + 3, 3 * e + 4]] = Nw
    return F


def _matrices(model, side: int, direction: str):
    # the cached model keeps no dense matrices (FlexibleTrackModel.fe_matrices rebuilds them)
    fe = model.fe_matrices(side)
    return (fe["Kv"], fe["Mv"], fe["Cv"]) if direction == "vertical" else (fe["Kl"], fe["Ml"], fe["Cl"])


def fe_receptance(model, side: int, x: float, freqs, direction: str = "vertical") -> np.ndarray:
    """Receptance of the full finite-element model (no modes) at a node ``x``. [m/N]"""
    K, M, C = _matrices(model, side, direction)
    F = _load(model, side, x, direction)
    return np.array([F @ np.linalg.solve(K - (2 * math.pi * f) ** 2 * M + 2j * math.pi * f * C, F) for f in freqs])


def damped_mode_receptance(model, side: int, x: float, freqs, f_cuts, direction: str = "lateral") -> dict:
    """Receptance of the full finite-element model reduced to its damped (complex) modes with ``|lambda| <
    2 pi f_cut`` plus the static residual of the others (the first-order counterpart of the static correction),
    for each ``f_cut``. Returns {f_cut: (number of first-order states, receptance)}. [m/N]"""
    K, M, C = _matrices(model, side, direction)
    n = K.shape[0]
    Minv = np.linalg.inv(M)
    lam, V = np.linalg.eig(np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]]))
    W = np.linalg.inv(V)
    F = _load(model, side, x, direction)
    res = (np.concatenate([F, np.zeros(n)]) @ V) * (W @ np.concatenate([np.zeros(n), Minv @ F]))
    static = F @ np.linalg.solve(K, F)
    out = {}
    for fc in f_cuts:
        k = np.abs(lam) < 2 * math.pi * fc
        h0 = static - np.real(np.sum(res[k] / -lam[k]))
        out[fc] = (int(k.sum()), np.array([np.sum(res[k] / (2j * math.pi * f - lam[k])) for f in freqs]) + h0)
    return out


#: Linear lateral creep coefficient seen by the rail at the contact, ``f22 / V`` (docs/dynamics.md 12.4). [N s/m]
CREEP_DAMPING = 4.0e5


def damped_mode_time_domain(base, f_cuts=(1000.0, 1500.0), creep=CREEP_DAMPING) -> list[dict]:
    """Why the damped-mode reduction is not in the model (docs/dynamics.md 12.2), laterally, 16 elements per bay:

    - the kept states' velocity feedthrough ``s(x) = lim iw H_kept(iw) = sum_kept res_k``: the truncated complex
      modes respond to a force with an instantaneous velocity (``s = 0`` for the full model, a mass);
    - the kept modes with a dashpot ``creep`` (the lateral creep) at ``x``, the rail's velocity taken as the states'
      velocity part (no feedthrough, what a first-order realisation gives the contact kernel): the largest real part
      of the closed loop's eigenvalues (> 0: unstable; the effective dashpot is ``c / (1 - c s)``);
    - the same with the feedthrough in the velocity (``c / (1 + c s)``, an algebraic loop for the contact kernel);
    - the real modes to 800 Hz of the model with the same dashpot, for comparison;
    - the Galerkin alternative: the second-order model projected on the span of the kept modes' real and imaginary
      parts (passive, the kept damped modes exact): its highest Ritz frequency (explicit RK4 at 1e-4 s: 4.4 kHz)."""
    from frogmbs.model.track import _build_cached, centre_points

    m = _build_cached(base, (0.0, 1.0), None)
    p = m.panel
    xs, xm = centre_points(p)
    d = base.support.spacing
    K, M, C = _matrices(m, 0, "lateral")
    n = K.shape[0]
    Minv = np.linalg.inv(M)
    lam, V = np.linalg.eig(np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]]))
    W = np.linalg.inv(V)
    s0 = m.sides[0]
    rows = []
    print(f"  damped modes in the time domain, lateral (creep dashpot {creep:.0e} N s/m at the point):")
    for name, x in (("support", xs), ("mid-span", xm), ("support + d/16", xs + d / 16), ("support + d/4", xs + d / 4)):
        F = _load(m, 0, x, "lateral")
        # real modes to 800 Hz (the model as it is): second-order, the dashpot on the point's velocity
        r = m.shape_rows(0, x)[0, s0.n_vertical:]
        k = r.size
        Ar = np.block([[np.zeros((k, k)), np.eye(k)],
                       [-np.diag(s0.omega[s0.n_vertical:] ** 2), -s0.damping[s0.n_vertical:, s0.n_vertical:]
                        - creep * np.outer(r, r)]])
        row = {"point": name, "real_modes_800hz_max_real_part_1_s": float(np.max(np.linalg.eigvals(Ar).real))}
        for fc in f_cuts:
            sel = np.abs(lam) < 2 * math.pi * fc
            L = lam[sel]
            cd = F @ V[:n, sel]  # displacement output of each kept mode
            b = W[sel] @ np.concatenate([np.zeros(n), Minv @ F])  # input of each kept mode
            s = float(np.real(np.sum(cd * b)))
            cv = cd * L  # the states' velocity output
            no_ft = np.diag(L) - creep * np.outer(b, cv)
            with_ft = np.diag(L) - creep / (1.0 + creep * s) * np.outer(b, cv)
            row[f"{fc:.0f}"] = {"states": int(sel.sum()), "feedthrough_m_per_N_s": s,
                                "max_real_part_state_velocity_1_s": float(np.max(np.linalg.eigvals(no_ft).real)),
                                "max_real_part_with_feedthrough_1_s": float(np.max(np.linalg.eigvals(with_ft).real))}
            print(f"    {name:15s} |lambda| < 2 pi {fc:.0f} Hz ({int(sel.sum())} states): s = {s:+.2e} m/(N s), "
                  f"c s = {creep * s:+.2f}; closed loop max Re(lambda): state velocity "
                  f"{row[f'{fc:.0f}']['max_real_part_state_velocity_1_s']:+.1f} 1/s, with feedthrough "
                  f"{row[f'{fc:.0f}']['max_real_part_with_feedthrough_1_s']:+.1f} 1/s")
        print(f"    {name:15s} real modes to 800 Hz with the same dashpot: max Re(lambda) "
              f"{row['real_modes_800hz_max_real_part_1_s']:+.1f} 1/s")
        rows.append(row)
    Lc = np.linalg.cholesky(M)
    for fc in f_cuts:
        sel = (np.abs(lam) < 2 * math.pi * fc) & (lam.imag >= 0)
        Phi = np.concatenate([V[:n, sel].real, V[:n, sel].imag], axis=1)
        U, sv, _ = np.linalg.svd(Lc.T @ Phi, full_matrices=False)
        T = np.linalg.solve(Lc.T, U[:, sv > 1e-8 * sv[0]])  # M-orthonormal basis of the span
        f_ritz = np.sqrt(np.maximum(np.linalg.eigvalsh(T.T @ K @ T), 0.0)) / (2 * math.pi)
        rows.append({"galerkin_f_cut_hz": fc, "coordinates": int(T.shape[1]), "highest_ritz_hz": float(f_ritz.max()),
                     "above_4400_hz": int(np.sum(f_ritz > 4400.0))})
        print(f"    Galerkin on the kept modes below {fc:.0f} Hz: {T.shape[1]} second-order coordinates, highest Ritz "
              f"frequency {f_ritz.max():.0f} Hz ({int(np.sum(f_ritz > 4400.0))} above RK4's 4.4 kHz at 1e-4 s)")
    return rows


def real_mode_lateral_candidates(base, f_cuts=(800.0, 1200.0, 1600.0, 2000.0, 2500.0, 3000.0),
                                 creep=CREEP_DAMPING, h=1.0e-4) -> list[dict]:
    """The second-order alternative laterally (16 elements per bay): real modes to ``f_cut`` plus a lateral static
    correction (``F^T K^-1 F - sum r^2 / omega^2``, which the kernel does not have): largest lateral receptance
    error in 430-620 / 620-800 Hz against the exact solution, the rail head's lateral mass through the kept modes
    ``1 / sum r^2`` and ``h max|lambda|`` of the kept modes with the creep dashpot at the point (explicit RK4: 2.8)."""
    from frogmbs.model.track import _build_cached, centre_points, exact_receptance

    f = np.geomspace(30.0, 800.0, 70)
    m0 = _build_cached(base, (0.0, 1.0), None)
    p = m0.panel
    xs, xm = centre_points(p)
    d = base.support.spacing
    pts = (("support", xs), ("mid-span", xm), ("support + d/16", xs + d / 16), ("support + d/4", xs + d / 4))
    ends = (p.nodes[0], p.nodes[-1])
    ex = {n: exact_receptance(base, p.supports, ends, x, f, "lateral") for n, x in pts}
    Kinv = np.linalg.inv(_matrices(m0, 0, "lateral")[0])
    rows = []
    print(f"  real lateral modes + lateral static correction (creep dashpot {creep:.0e} N s/m, h = {h:g} s):")
    for fc in f_cuts:
        m = _build_cached(dataclasses.replace(base, f_cut_lateral=fc), (0.0, 1.0), None)
        s = m.sides[0]
        nv = s.n_vertical
        wl = s.omega[nv:]
        for name, x in pts:
            r = m.shape_rows(0, x)[0, nv:]
            F = _load(m, 0, x, "lateral")
            e = np.abs(m.receptance(0, x, f, "lateral") + F @ Kinv @ F - np.sum(r * r / wl ** 2)) / np.abs(ex[name]) - 1
            w = [float(e[(f >= lo) & (f <= hi)][np.argmax(np.abs(e[(f >= lo) & (f <= hi)]))])
                 for lo, hi in ((430, 620), (620, 800))]
            k = r.size
            A = np.block([[np.zeros((k, k)), np.eye(k)],
                          [-np.diag(wl ** 2), -s.damping[nv:, nv:] - creep * np.outer(r, r)]])
            hl = float(np.max(np.abs(np.linalg.eigvals(A))) * h)
            rows.append({"f_cut_hz": fc, "modes": int(k), "point": name, "largest_error_430_620": w[0],
                         "largest_error_620_800": w[1], "head_mass_kg": float(1.0 / np.sum(r * r)), "h_lambda_max": hl})
            print(f"    to {fc:4.0f} Hz ({k:3d} modes) {name:15s} 430-620 Hz {w[0]:+.1%}, 620-800 Hz {w[1]:+.1%}, "
                  f"head mass {1.0 / np.sum(r * r):.0f} kg, h max|lambda| {hl:.2f}")
    return rows


def euler_bernoulli_limit(base, epbs=(4, 8, 16)) -> list[dict]:
    """The full finite-element model against the exact solution at 0.9-1.25 kHz (the pinned-pinned band) for the
    rail as it is and with the shear modulus raised to 1e14 Pa in both (the Euler-Bernoulli limit): how the elements'
    error converges with their number. Largest signed error above a support and at mid-span."""
    from frogmbs.model.track import _build_cached, centre_points, exact_receptance

    f = np.geomspace(900.0, 1250.0, 60)
    rows = []
    print("  full FE / exact at 0.9-1.25 kHz (elements; Euler-Bernoulli limit: G = 1e14 Pa in model and reference):")
    for label, rail in (("Timoshenko", base.rail),
                        ("Euler-Bernoulli limit", dataclasses.replace(base.rail, shear_modulus=1e14))):
        tr0 = dataclasses.replace(base, rail=rail)
        ex = None
        for epb in epbs:
            m = _build_cached(dataclasses.replace(tr0, elements_per_bay=epb, f_cut_vertical=500.0, f_cut_lateral=300.0,
                                                  static_correction=False), (0.0, 1.0), None)
            p = m.panel
            xs, xm = centre_points(p)
            if ex is None:
                ex = [exact_receptance(tr0, p.supports, (p.nodes[0], p.nodes[-1]), x, f) for x in (xs, xm)]
            e = [np.abs(fe_receptance(m, 0, x, f)) / np.abs(h) - 1 for x, h in zip((xs, xm), ex)]
            w = [float(v[np.argmax(np.abs(v))]) for v in e]
            rows.append({"beam": label, "elements_per_bay": epb, "support": w[0], "midspan": w[1]})
            print(f"    {label:22s} {epb:2d} el.: support {w[0]:+.2%}, mid-span {w[1]:+.2%}")
    return rows


def receptance_causes(base) -> dict:
    """The error of the reduced model split into its parts (module notes, 1b); largest signed error per band."""
    from frogmbs.model.track import _build_cached, centre_points, exact_receptance

    def worst(e, f, bands):
        return [float(e[(f >= lo) & (f <= hi)][np.argmax(np.abs(e[(f >= lo) & (f <= hi)]))]) for lo, hi in bands]

    def line(label, vals, bands):
        print(f"  {label:58s} " + " ".join(f"{lo}-{hi}: {w:+6.1%}" for (lo, hi), w in zip(bands, vals)))

    out: dict = {"vertical": [], "lateral": []}
    m0 = _build_cached(base, (0.0, 1.0), None)
    p = m0.panel
    xs, xm = centre_points(p)
    ends = (p.nodes[0], p.nodes[-1])
    f = np.geomspace(30.0, 2000.0, 80)
    ex = {n: exact_receptance(base, p.supports, ends, x, f) for n, x in (("support", xs), ("mid-span", xm))}
    print("\ncauses, vertical (largest signed error per band):")
    for epb in (8, 16, 32):
        for fc in ((3000.0, 4000.0, 12000.0) if epb < 32 else (4000.0,)):
            # _build_cached directly: 32 elements per bay is a measurement, not an input the track validates
            m = _build_cached(dataclasses.replace(base, elements_per_bay=epb, f_cut_vertical=fc), (0.0, 1.0), None)
            for name, x in (("support", xs), ("mid-span", xm)):
                full = fe_receptance(m, 0, x, f)
                red = m.receptance(0, x, f)
                for what, e in (("full FE / exact", np.abs(full) / np.abs(ex[name]) - 1),
                                ("reduced / full FE", np.abs(red) / np.abs(full) - 1),
                                ("reduced / exact", np.abs(red) / np.abs(ex[name]) - 1)):
                    if what == "full FE / exact" and fc != 4000.0:
                        continue
                    w = worst(e, f, BANDS)
                    out["vertical"].append({"elements_per_bay": epb, "f_cut_hz": fc, "point": name, "ratio": what,
                                            "bands_hz": BANDS, "largest_error": w})
                    line(f"{epb:2d} el., modes to {fc / 1e3:4.1f} kHz, {name:8s} {what}", w, BANDS)
    out["euler_bernoulli_limit"] = euler_bernoulli_limit(base)
    out["vertical_damped_modes"] = vertical_damped_modes(base)
    out["lateral"] = lateral_causes(base)
    out["lateral_damped_modes_time_domain"] = damped_mode_time_domain(base)
    out["lateral_real_mode_candidates"] = real_mode_lateral_candidates(base)
    return out


def vertical_damped_modes(base, f_cuts=(2500.0, 3000.0)) -> list[dict]:
    """Vertically, the damped (complex) modes of the full model (as it is: 16 elements per bay) below ``f_cuts``
    with the static residual: largest error against the exact solution over 30 Hz-2 kHz (what a first-order
    reduction would reach, against the 76 second-order modes = 152 states of the model)."""
    from frogmbs.model.track import _build_cached, centre_points, exact_receptance

    m = _build_cached(base, (0.0, 1.0), None)
    p = m.panel
    f = np.geomspace(30.0, 2000.0, 80)
    rows = []
    print("  vertical damped modes + static residual / exact, 30 Hz-2 kHz:")
    for name, x in zip(("support", "mid-span"), centre_points(p)):
        ex = exact_receptance(base, p.supports, (p.nodes[0], p.nodes[-1]), x, f)
        for fc, (ns, h) in damped_mode_receptance(m, 0, x, f, f_cuts, "vertical").items():
            e = np.abs(h) / np.abs(ex) - 1
            w = float(e[np.argmax(np.abs(e))])
            rows.append({"point": name, "f_cut_hz": fc, "states": ns, "largest_error": w})
            print(f"    {name:8s} |lambda| < 2 pi {fc:.0f} Hz: {ns} states, largest error {w:+.1%}")
    return rows


def lateral_causes(base) -> list[dict]:
    """Lateral part of :func:`receptance_causes` (8 elements per bay): the full model, real modes to 0.8-3 kHz
    (at 3 kHz also with a lateral static correction, the residual ``F^T K^-1 F - sum r^2 / omega^2`` of the cut
    lateral modes, which the model does not have), and damped modes with the static residual."""
    from frogmbs.model.track import _build_cached, centre_points, exact_receptance

    def worst(e, f, bands):
        return [float(e[(f >= lo) & (f <= hi)][np.argmax(np.abs(e[(f >= lo) & (f <= hi)]))]) for lo, hi in bands]

    def line(label, vals, bands):
        print(f"  {label:58s} " + " ".join(f"{lo}-{hi}: {w:+6.1%}" for (lo, hi), w in zip(bands, vals)))

    out = []
    m8 = _build_cached(dataclasses.replace(base, elements_per_bay=8), (0.0, 1.0), None)
    p = m8.panel
    xs, xm = centre_points(p)
    ends = (p.nodes[0], p.nodes[-1])
    lb = ((30, 200), (200, 300), (300, 430), (430, 620), (620, 800))
    fl = np.geomspace(30.0, 800.0, 70)
    ex = {n: exact_receptance(base, p.supports, ends, x, fl, "lateral") for n, x in (("support", xs), ("mid-span", xm))}
    print("causes, lateral (largest signed error per band; 430-620 Hz is 0.78-1.12 x the lateral pinned-pinned):")
    for name, x in (("support", xs), ("mid-span", xm)):
        w = worst(np.abs(fe_receptance(m8, 0, x, fl, "lateral")) / np.abs(ex[name]) - 1, fl, lb)
        out.append({"model": "full FE, 8 el.", "point": name, "bands_hz": lb, "largest_error": w})
        line(f"full FE (8 el.) / exact, {name}", w, lb)
        for fc in (800.0, 1600.0, 3000.0):
            m = _build_cached(dataclasses.replace(base, elements_per_bay=8, f_cut_lateral=fc), (0.0, 1.0), None)
            h = m.receptance(0, x, fl, "lateral")
            nl = m.sides[0].omega.size - m.sides[0].n_vertical
            variants = [("", h)]
            if fc == 3000.0:
                s = m.sides[0]
                K = _matrices(m, 0, "lateral")[0]
                F = _load(m, 0, x, "lateral")
                r = s.fe["Vl"].T @ F
                variants.append((" + lateral static correction",
                                 h + F @ np.linalg.solve(K, F) - np.sum(r * r / s.omega[s.n_vertical:] ** 2)))
            for extra, hh in variants:
                w = worst(np.abs(hh) / np.abs(ex[name]) - 1, fl, lb)
                out.append({"model": f"real modes to {fc:.0f} Hz{extra}", "modes": nl, "point": name,
                            "bands_hz": lb, "largest_error": w})
                line(f"real modes to {fc:4.0f} Hz{extra} ({nl:3d} modes), {name}", w, lb)
        for fc, (ns, h) in damped_mode_receptance(m8, 0, x, fl, (800.0, 1000.0, 1200.0), "lateral").items():
            w = worst(np.abs(h) / np.abs(ex[name]) - 1, fl, lb)
            out.append({"model": f"damped modes |lambda| < 2 pi {fc:.0f} Hz + static residual",
                        "states": ns, "point": name, "bands_hz": lb, "largest_error": w})
            line(f"damped modes below {fc:4.0f} Hz + residual ({ns:3d} states), {name}", w, lb)
    return out


def _write(out: dict, path) -> dict:
    if path:
        with open(path, "w") as fh:
            json.dump(out, fh, indent=2, default=float)
    return out


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--json", default=None)
    ap.add_argument("--skip-dip", action="store_true", help="receptance only (no dipped-joint runs)")
    ap.add_argument("--causes", action="store_true", help="also split the receptance error into its causes (1b)")
    ap.add_argument("--damped-only", action="store_true",
                    help="only the damped-mode reduction's time-domain obstacles (part of 1b)")
    args = ap.parse_args(argv)
    if args.damped_only:
        from frogmbs.model.track import FlexibleTrack

        return _write({"lateral_damped_modes_time_domain": damped_mode_time_domain(FlexibleTrack()),
                       "lateral_real_mode_candidates": real_mode_lateral_candidates(FlexibleTrack())}, args.json)

    from frogmbs.model.parameters import vehicle_parameters
    from frogmbs.model.track import (FlexibleTrack, build_track_model, centre_points, effective_parameters,
                                     exact_receptance, jenkins_forces, pinned_pinned_frequency, receptance_peaks,
                                     support_cut_on)

    out: dict = {}
    tr = FlexibleTrack()
    m = build_track_model(tr, (0.0, 1.0))
    p = m.panel
    xs, xm = centre_points(p)
    f = np.geomspace(20.0, 2500.0, 120)
    hs, hm = m.receptance(0, xs, f), m.receptance(0, xm, f)
    pk = receptance_peaks(f, hs, hm, rail_on_pad=float(support_cut_on(tr)[2]))
    ends = (p.nodes[0], p.nodes[-1])
    print(f"panel {ends[1] - ends[0]:.1f} m, {p.supports.size} supports, modes per side "
          f"{m.sides[0].n_vertical} vertical + {m.sides[0].omega.size - m.sides[0].n_vertical} lateral/torsion")
    rows = []
    for name in ("track_on_ballast", "sleeper_on_ballast", "rail_on_pad", "pinned_pinned"):
        fr = pk[name]
        es = exact_receptance(tr, p.supports, ends, xs, [fr])[0]
        em = exact_receptance(tr, p.supports, ends, xm, [fr])[0]
        ms, mm = m.receptance(0, xs, [fr])[0], m.receptance(0, xm, [fr])[0]
        rows.append({"resonance": name, "f_hz": fr, "support_model_m_per_N": abs(ms), "support_exact": abs(es),
                     "midspan_model_m_per_N": abs(mm), "midspan_exact": abs(em)})
        print(f"  {name:18s} {fr:7.1f} Hz: support {abs(ms):.3e} / exact {abs(es):.3e} ({abs(ms) / abs(es) - 1:+.1%})"
              f", mid-span {abs(mm):.3e} / exact {abs(em):.3e} ({abs(mm) / abs(em) - 1:+.1%})")
    out["receptance_at_resonances"] = rows
    out["pinned_pinned_closed_form_hz"] = pinned_pinned_frequency(tr.rail, tr.support.spacing)
    out["pinned_pinned_model_hz"] = pk["pinned_pinned"]
    print(f"  pinned-pinned: model {pk['pinned_pinned']:.0f} Hz, closed form {out['pinned_pinned_closed_form_hz']:.0f}"
          f" Hz; lateral closed form {pinned_pinned_frequency(tr.rail, tr.support.spacing, 'lateral'):.0f} Hz")
    for fr in (1500.0, 2000.0, 2500.0):
        es = exact_receptance(tr, p.supports, ends, xs, [fr])[0]
        em = exact_receptance(tr, p.supports, ends, xm, [fr])[0]
        print(f"  {fr:.0f} Hz: support {abs(m.receptance(0, xs, [fr])[0]) / abs(es) - 1:+.1%}, mid-span "
              f"{abs(m.receptance(0, xm, [fr])[0]) / abs(em) - 1:+.1%} against the exact solution")
    out["receptance_bands"] = receptance_bands(tr)
    if args.causes:
        out["receptance_causes"] = receptance_causes(tr)
    if args.skip_dip:
        return _write(out, args.json)

    # dipped joint
    table = dip_table()
    veh = vehicle_parameters()
    P0 = veh.static_wheel_load
    k_h = float(table.k_hertz[0, 0, table.y.size // 2])
    kH = 1.5 * k_h ** (2 / 3) * P0 ** (1 / 3)
    mt = build_track_model(tr, (float(table.x[0]), float(table.x[-1])))
    ep = effective_parameters(mt, 0, 0.0)
    j1, j2 = jenkins_forces(P0, 0.01, 80 / 3.6, veh.wheelset.mass / 2, kH, ep["m_rail"], ep["k_t"], ep["m_t"],
                            ep["c_t"])
    out["effective"] = ep
    out["jenkins"] = {"p1": j1, "p2": j2, "k_hertz_linear": kH}
    print(f"\ndipped joint 2 alpha = 10 mrad, 80 km/h; Rayleigh k_t {ep['k_t'] / 1e6:.1f} MN/m, m_t {ep['m_t']:.0f} kg,"
          f" c_t {ep['c_t'] / 1e3:.1f} kN s/m, rail {ep['m_rail']:.0f} kg; k_H {kH / 1e9:.2f} GN/m")
    print(f"  Jenkins: P1 {j1 / 1e3:.1f} kN, P2 {j2 / 1e3:.1f} kN")
    runs = [("RK4 h = 1e-4 s (default)", tr, 1e-4, "rk4"),
            ("RK4 h = 5e-5 s", dataclasses.replace(tr, max_step=5e-5), 5e-5, "rk4"),
            ("RK4 h = 2e-4 s", dataclasses.replace(tr, max_step=2e-4), 2e-4, "rk4"),
            ("RK4 h = 2e-4 s, vertical modes to 2 kHz", dataclasses.replace(tr, max_step=2e-4, f_cut_vertical=2000.0),
             2e-4, "rk4"),
            ("2x modal cut-offs, h = 5e-5 s",
             dataclasses.replace(tr, max_step=5e-5, f_cut_vertical=2 * tr.f_cut_vertical,
                                 f_cut_lateral=2 * tr.f_cut_lateral), 5e-5, "rk4"),
            ("2x elements per bay", dataclasses.replace(tr, elements_per_bay=2 * tr.elements_per_bay), 1e-4, "rk4"),
            ("no static correction", dataclasses.replace(tr, static_correction=False), 1e-4, "rk4"),
            ("session 3: 8 elements per bay, modes to 3 kHz",
             dataclasses.replace(tr, elements_per_bay=8, f_cut_vertical=3000.0), 1e-4, "rk4"),
            ("session 2: 4 elements per bay, 3 kHz, no correction",
             dataclasses.replace(tr, elements_per_bay=4, f_cut_vertical=3000.0, static_correction=False), 1e-4,
             "rk4"),
            ("generalised-alpha h = 2e-4 s (rho_inf 0.9)", dataclasses.replace(tr, max_step=2e-4), 2e-4,
             "generalized_alpha"),
            ("generalised-alpha h = 1e-4 s (rho_inf 0.9)", tr, 1e-4, "generalized_alpha")]
    res_rows = []
    ref = None
    for label, t_, h, integ in runs:
        t0 = time.perf_counter()
        res, imp = dip_run(table, t_, h, integ)
        wall = res.info.get("wall_time_s", float("nan"))
        if ref is None:
            ref = imp
        row = {"run": label, "status": res.status, "reason": res.reason, "p1": imp["p1"], "p2": imp["p2"],
               "wall_s": wall, "modes": res.info.get("flexible_track", {}).get("modes")}
        res_rows.append(row)
        d1 = imp["p1"] / ref["p1"] - 1 if math.isfinite(imp["p1"]) else float("nan")
        d2 = imp["p2"] / ref["p2"] - 1 if math.isfinite(imp["p2"]) else float("nan")
        print(f"  {label:45s} {res.status:6s} P1 {imp['p1'] / 1e3:7.2f} kN ({d1:+.2%}), P2 {imp['p2'] / 1e3:7.2f} kN "
              f"({d2:+.2%}), wall {wall:.2f} s ({time.perf_counter() - t0:.1f} s total) {res.reason}")
    out["dip_runs"] = res_rows
    return _write(out, args.json)


if __name__ == "__main__":
    main()
