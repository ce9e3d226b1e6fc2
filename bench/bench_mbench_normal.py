"""Strip method against CONTACT on the Manchester contact benchmark (case A-2.2, right wheel, normal problem).

S1002 on UIC60 1:40 (the benchmark's own profile files in ``../shared/reference/profiles``), 1435 mm gauge at 14 mm,
1360 mm back-to-back, r0 = 460 mm, G = 82 GPa, nu = 0.28, vertical load 10 kN on the wheel, lateral wheelset
displacement 0 .. 6 mm. Reference: CONTACT (E.A.H. Vollebregt; exact half-space boundary elements on a 0.2 mm grid),
``examples/mbench_a22_right.ref_out`` of the open-source CONTACT distribution (github.com/eve70a/CONTACT): normal
approach, maximum pressure and the number of 0.2 x 0.2 mm elements in contact. The benchmark's yaw angle (up to
7 mrad here) is left out: it turns the patch but hardly changes the normal problem.

Run: ``python bench/bench_mbench_normal.py`` (a few seconds).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
REF = ROOT.parent / "shared" / "reference" / "profiles"

#: CONTACT, mbench_a22_right.ref_out: lateral displacement [mm] -> (approach [mm], p_max [MPa], elements in contact)
CONTACT_A22_RIGHT = {
    0.0: (1.596e-2, 338.3, 1291), 0.5: (1.948e-2, 632.5, 1147), 1.0: (2.448e-2, 741.3, 606),
    1.5: (2.489e-2, 754.1, 514), 2.0: (2.480e-2, 744.8, 505), 2.5: (2.461e-2, 730.4, 510),
    3.0: (2.439e-2, 713.2, 530), 3.5: (2.410e-2, 691.6, 542), 4.0: (2.370e-2, 664.4, 561),
    4.5: (2.310e-2, 625.5, 602), 5.0: (2.719e-2, 1556.0, 389), 5.5: (2.926e-2, 1486.0, 258),
    6.0: (2.728e-2, 1149.0, 332),
}
FZ = 10e3  # vertical load on the wheel [N]

#: The same right wheel solved by CONTACT's two implementations of the Kik-Piotrowski virtual-penetration method
#: (``examples/mbench_a22_kpec.inp`` / ``.ref_out`` of the same distribution, cases 1-6; cases 7-9 there are the
#: exact solutions of the table above): KPEC (Kik-Piotrowski with Vollebregt's ellipse correction: the scaling
#: chosen so that elliptic patches are exact, as in this project's strip method) and ANALYN (Sichani, Enblom & Berg,
#: VSD 52 (2014) 1752-1764). Lateral displacement [mm] -> (approach [mm], p_max [MPa], elements in contact); the
#: benchmark's yaw is in these cases (0, 1.2, 12 mrad). This is the published accuracy of the method on this example.
PUBLISHED_KP = {
    "KPEC": {0.0: (1.344e-2, 442.6, 1282), 0.5: (2.017e-2, 569.8, 939), 5.0: (2.993e-2, 1625.0, 225)},
    "ANALYN": {0.0: (1.646e-2, 352.1, 1224), 0.5: (2.055e-2, 710.3, 1016), 5.0: (2.905e-2, 1627.0, 255)},
}


def published_tolerance(y: float) -> dict:
    """The published accuracy of the Kik-Piotrowski method at lateral displacement ``y`` [mm] of
    :data:`PUBLISHED_KP`: the larger relative deviation from CONTACT's exact solution of its two published
    implementations, per quantity ``approach``, ``p_max``, ``area``. [-]"""
    ap, pm, nc = CONTACT_A22_RIGHT[y]
    dev = {"approach": [], "p_max": [], "area": []}
    for m in PUBLISHED_KP.values():
        a, p, n = m[y]
        dev["approach"].append(abs(a / ap - 1))
        dev["p_max"].append(abs(p / pm - 1))
        dev["area"].append(abs(n / nc - 1))
    return {k: max(v) for k, v in dev.items()}


def mbench_pair():
    from frogmbs.contact.pair import WheelRailPair
    from frogmbs.geometry.track import WheelsetTrack
    from frogmbs.io.profiles_io import read_simpack_profile

    wheel = read_simpack_profile(REF / "MBench_S1002_v3.prw", flange_back_u=-0.070)
    rail = read_simpack_profile(REF / "MBench_UIC60_v3.prr", gauge_point_y=-0.0430315)
    track = WheelsetTrack(nominal_radius=0.46, young=2 * 82e9 * 1.28, poisson=0.28)
    return WheelRailPair(track=track, wheel=wheel, rail=rail)


def rigid_contact(pair, y_ws: float, du_rail: float, du_wheel: float):
    """Rigid contact search of the wheelset shifted by ``y_ws`` [m] on one plain-rail row (both rails the same).

    Returns ``(u, z, surf, side, ys, wheel, res)``: the rail grid [m] and its heights [m], the surface array and
    side index the kernels take, the shift array, the wheel arrays ``(uw, dr, slope, curv, i_split)`` sampled
    every ``du_wheel`` [m], and ``solve_contact_grid``'s result (``res[0]`` the gap, ``res[8]`` the roll)."""
    from frogmbs.contact.search import solve_contact_grid
    from frogmbs.contact.tables import contact_reach

    tr = pair.track
    wheel = pair.wheel_arrays(du_wheel)
    reach = contact_reach(pair, 0.015, du_wheel)
    u = np.arange(-0.08, reach + 0.01, du_rail)
    z = np.asarray(pair.rail_top(u), dtype=float)
    z[~np.isfinite(z)] = -1.0
    surf = np.ascontiguousarray(np.stack([z[None, :], z[None, :]]))
    side = np.array([0, 1], dtype=np.int64)
    ys = np.array([y_ws])
    res = solve_contact_grid(surf, side, float(u[0]), du_rail, np.zeros(1, dtype=np.int64), ys, *wheel,
                             pair.wheel_offset, tr.nominal_radius, 0.5 * tr.gauge, 12, 5)
    return u, z, surf, side, ys, wheel, res


def solve(pair, y_ws: float, du_rail: float = 2e-4, du_wheel: float = 5e-4, shape_correction: bool = False,
          model: str | None = None):
    """Strip method on the wheel towards which the wheelset is displaced, under the vertical load FZ
    (``shape_correction``: the half-space shape correction, normal model "strip_halfspace"; ``model``: a normal
    model by name, "strip", "strip_halfspace" or "kik_piotrowski", overriding ``shape_correction``).

    Returns a dict: normal approach of the deepest candidate [m], p_max [Pa], area [m^2], number of patches."""
    from frogmbs.contact.hertz import effective_modulus
    from frogmbs.contact.kik_piotrowski import kp_tables
    from frogmbs.contact.normal import normal_grid, strip_correction_table, strip_hertz_tables

    if model is not None:
        shape_correction = model == "strip_halfspace"
    kp = (2 if model == "kik_piotrowski" else 0, kp_tables() if model == "kik_piotrowski" else np.zeros(2))

    def strip_grid(*a):
        return normal_grid(*a, *kp)

    tr = pair.track
    u, _, surf, side, ys, (uw, dr, slope, _, i_split), res = rigid_contact(pair, y_ws, du_rail, du_wheel)
    dz, roll = res[0], res[8]
    hz, xg0, dxg = strip_hertz_tables()
    e_star = effective_modulus(tr.young, tr.poisson)
    levels = np.geomspace(2e-6, 2e-4, 161)
    args = (surf, side, float(u[0]), du_rail, ys, roll, dz, uw, dr, slope, i_split, pair.wheel_offset,
            tr.nominal_radius, 0.5 * tr.gauge)
    corr = strip_correction_table(shape_correction)
    force, ref = strip_grid(*args, levels, 0, e_star, 2, hz, xg0, dxg, 2e-3, corr)
    p = 1  # the wheel on the +y side
    zones = [k for k in range(2) if np.isfinite(ref[8, p, k, 0, 0])]
    top = max(ref[8, p, k, 0, 0] for k in zones)

    def fz(dz_pen):
        tot = 0.0
        for k in zones:
            ang = ref[2, p, k, 0, 0]
            dn = (dz_pen - (top - ref[8, p, k, 0, 0])) * np.cos(ang)
            if dn > levels[0]:
                tot += np.interp(np.log(dn), np.log(levels), force[:, p, k, 0, 0]) * np.cos(ang)
        return tot

    lo, hi = 0.0, 1e-3
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if fz(mid) < FZ else (lo, mid)
    dz_pen = 0.5 * (lo + hi)
    out = {"approach": 0.0, "p_max": 0.0, "area": 0.0, "patches": 0}
    # Hertz at the deepest point (the "hertz" normal model), same load
    from frogmbs.contact.hertz import contact_semi_axes, hertz_constants, wheel_longitudinal_curvature

    kz = max(range(2), key=lambda k: dz[p, k, 0, 0])
    ang_h, rad_h = res[3][p, kz, 0, 0], res[4][p, kz, 0, 0]
    kh, a1, b1 = hertz_constants(wheel_longitudinal_curvature(rad_h, ang_h), res[5][p, kz, 0, 0],
                                 res[6][p, kz, 0, 0], tr.young, tr.poisson)
    n_h = FZ / np.cos(ang_h)
    a_h, b_h = contact_semi_axes(n_h, a1, b1)
    out["hertz"] = {"approach": float((n_h / kh) ** (2 / 3)), "p_max": float(1.5 * n_h / (np.pi * a_h * b_h)),
                    "area": float(np.pi * a_h * b_h)}
    for k in zones:
        ang = ref[2, p, k, 0, 0]
        dn = (dz_pen - (top - ref[8, p, k, 0, 0])) * np.cos(ang)
        if dn <= 0:
            continue
        f1, r1 = strip_grid(*args, np.array([dn]), 0, e_star, 2, hz, xg0, dxg, 2e-3, corr)
        out["approach"] = max(out["approach"], dn)
        out["p_max"] = max(out["p_max"], r1[5, p, k, 0, 0])
        out["area"] += r1[4, p, k, 0, 0]
        out["patches"] += 1
    return out


def main():
    if not REF.is_dir():
        sys.exit(f"reference profiles not found in {REF}")
    pair = mbench_pair()
    print("| y [mm] | approach [um]: CONTACT / strip / Hertz | p_max [MPa]: CONTACT / strip / Hertz | "
          "area [mm^2]: CONTACT / strip / Hertz |")
    print("|---|---|---|---|")
    for y, (ap, pm, nc) in CONTACT_A22_RIGHT.items():
        r = solve(pair, y * 1e-3)
        h = r["hertz"]
        ac = nc * 0.04
        print(f"| {y:.1f} | {ap * 1e3:.1f} / {r['approach'] * 1e6:.1f} ({r['approach'] * 1e3 / ap - 1:+.0%}) / "
              f"{h['approach'] * 1e6:.1f} ({h['approach'] * 1e3 / ap - 1:+.0%}) | "
              f"{pm:.0f} / {r['p_max'] / 1e6:.0f} ({r['p_max'] / 1e6 / pm - 1:+.0%}) / "
              f"{h['p_max'] / 1e6:.0f} ({h['p_max'] / 1e6 / pm - 1:+.0%}) | "
              f"{ac:.1f} / {r['area'] * 1e6:.1f} ({r['area'] * 1e6 / ac - 1:+.0%}) / "
              f"{h['area'] * 1e6:.1f} ({h['area'] * 1e6 / ac - 1:+.0%}) |")
    print("\nAgainst the published implementations of the method (examples/mbench_a22_kpec.ref_out); tolerance: the "
          "larger deviation of KPEC and ANALYN from CONTACT")
    models = ("strip", "strip_halfspace", "kik_piotrowski")
    print("| y [mm] | quantity | CONTACT | KPEC | ANALYN | tolerance | " + " | ".join(models) + " |")
    print("|---|---|---|---|---|---|" + "---|" * len(models))
    for y in PUBLISHED_KP["KPEC"]:
        ap, pm, nc = CONTACT_A22_RIGHT[y]
        tol = published_tolerance(y)
        rs = [solve(pair, y * 1e-3, model=m) for m in models]
        for q, ref, scale, unit in (("approach", ap * 1e3, 1e6, "um"), ("p_max", pm, 1e-6, "MPa"),
                                    ("area", nc * 0.04, 1e6, "mm^2")):
            idx = {"approach": 0, "p_max": 1, "area": 2}[q]
            conv = {"approach": 1e3, "p_max": 1.0, "area": 0.04}[q]
            pub = [m[y][idx] * conv for m in PUBLISHED_KP.values()]
            vals = [r[q] * scale for r in rs]
            cells = [f"{v:.1f} ({v / ref - 1:+.1%}){'' if abs(v / ref - 1) <= tol[q] else ' **out**'}" for v in vals]
            print(f"| {y:.1f} | {q} [{unit}] | {ref:.1f} | " + " | ".join(f"{v:.1f} ({v / ref - 1:+.1%})" for v in pub)
                  + f" | {tol[q]:.1%} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
