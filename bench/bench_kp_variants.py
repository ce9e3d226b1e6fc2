"""Three ways of turning the strip method's patch into a load, measured against the published accuracy of the
Kik-Piotrowski method on the Manchester benchmark A-2.2 (issue 8 item 3: can ``"strip_halfspace"`` meet it at
y = 0 and 0.5 mm by a physically justified change?).

A study: nothing here is used by the tables. Its ``kp_centreline`` variant is now the package's normal model
``"kik_piotrowski"`` (compiled, with a Newton solver instead of this study's under-relaxation:
:mod:`frogmbs.contact.kik_piotrowski`). The package's two models are the
reference rows (``"strip"``: equivalent-ellipse load ``N = N_H I / I_H``; ``"strip_halfspace"``: the same times
the tabulated half-space shape factor, :mod:`frogmbs.contact.normal`). Every variant keeps the strip method's
patch shape (the virtual interpenetration region ``g(s) < eps_b delta``, semi-elliptic strips
``p = C sqrt(x_l(s)**2 - x**2)`` with ``x_l`` of :mod:`frogmbs.contact.normal`) and changes only how ``C`` (and,
in the last two, the patch) follow from the approach:

``kp_displacement``
    Kik & Piotrowski's own load condition (Piotrowski & Kik, VSD 46 (2008) 27-48; CONTACT's KPEC,
    ``src/m_snorm.f90`` ``snorm_kpec_method``: "compute deformation at point with maximum penetration"): the
    elastic displacement of the half-space under the assumed pressure, at the deepest point of the gap, equals the
    approach, ``delta = C / (pi E*) int F(x_l(s), |s - s0|) ds`` with the strip kernel
    ``F(a, d) = int_{-a}^{a} sqrt(a**2 - x**2) / sqrt(x**2 + d**2) dx = 2 sqrt(a**2 + d**2) (K(k) - E(k))``,
    ``k**2 = a**2 / (a**2 + d**2)`` (complete elliptic integrals; Boussinesq's point-load solution, Johnson 1985
    §3.2, integrated along ``x``). For Hertz's ellipse the assumed pressure is Hertz's, so the condition gives
    Hertz's load exactly (checked below).
``kp_two_region``
    As ``kp_displacement``, plus a second region outside the patch where the approach minus the displacement due
    to the first patch still exceeds the gap (``delta_loc(s) = delta - u_1(s) - g(s) > 0``; the shoulder beside
    the crown at y = 0.5 mm); its strips get the same virtual-penetration factor on ``delta_loc``, and the two
    scales ``C_1, C_2`` follow from the displacement condition at both regions' deepest points, coupled through
    the half-space (a 2 x 2 system; this study's formulation of two coupled KP patches; multi-point contact
    models are reviewed by Piotrowski & Chollet, VSD 43 (2005) 455-483).
``kp_centreline``
    As ``kp_displacement``, but outside the equivalent ellipse the patch edge is where the deformed gap on the
    centre line closes, ``g(s) + u(s) = delta`` with ``u`` the displacement due to the whole assumed pressure,
    iterated to a fixed point (inside the ellipse KP's ``eps_b delta``, as before; the start is the Hertz
    ellipse's own displacement field; under-relaxed by 0.2: at 0.5 the iteration oscillates where the shoulder
    enters at y = 0.5 mm, at 0.1 and 0.2 it converges to the same result).

The gap of each zone is the strip kernel's (``bench_halfspace_normal.mbench_zones``), resampled linearly on
``--samples`` points; the load of 10 kN is shared by the zones as in ``bench_halfspace_normal.load_controlled``.
The tolerance is ``bench_mbench_normal.published_tolerance`` (the larger deviation of CONTACT's KPEC and ANALYN
from the exact solution), fixed before any of these variants was computed.

Run: ``python bench/bench_kp_variants.py [--samples N] [--halfspace-gaps]`` (about 4 min CPU, the centre-line
iteration most of it; ``--halfspace-gaps`` adds about 1 min).
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np
from scipy.special import ellipe, ellipk

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "bench"))

YS = (0.0, 0.5, 1.0, 2.0)  # lateral shifts [mm]: the two published cases and two Hertz-like checks


def strip_kernel(a, d):
    """``F(a, d)``: the integral of ``sqrt(a**2 - x**2) / sqrt(x**2 + d**2)`` over ``|x| < a`` [m]; ``a`` the
    strip's half-length [m], ``d > 0`` the lateral distance of the field point from the strip [m]."""
    a = np.asarray(a, dtype=float)
    d = np.asarray(d, dtype=float)
    r2 = a * a + d * d
    m = np.where(r2 > 0, a * a / np.where(r2 > 0, r2, 1.0), 0.0)
    return 2.0 * np.sqrt(r2) * (ellipk(m) - ellipe(m))


class Patch:
    """The strip method's equivalent ellipse and strip half-lengths on a resampled gap (the constants of
    :func:`frogmbs.contact.normal._strip_levels`)."""

    def __init__(self, s, g, A, delta: float, young: float, poisson: float, samples: int):
        from frogmbs.contact.hertz import effective_modulus
        from frogmbs.contact.normal import _hertz_eq, strip_hertz_tables

        fin = np.isfinite(g)
        self.s = np.linspace(s[0], s[-1], samples)
        self.ds = self.s[1] - self.s[0]
        self.g = np.interp(self.s, s, np.where(fin, g, 1.0))  # 1 m: no surface, never in contact
        self.A = np.interp(self.s, s, A)
        self.delta = delta
        self.e_star = effective_modulus(young, poisson)
        inner = self.g < 0.5 * delta
        a_ref = float(np.mean(self.A[inner]))
        b_eq = 2.0 * delta / (np.count_nonzero(inner) * self.ds) ** 2
        _, self.a_h, self.b_h, eps_a, self.eps_b = _hertz_eq(a_ref, b_eq, delta, self.e_star,
                                                             *strip_hertz_tables())
        self.fac = self.eps_b / eps_a  # KP's modified longitudinal curvature A' = A fac
        self.centre = float(np.mean(self.s[inner]))
        self.k0 = int(np.argmin(self.g))

    def half_length(self, level):
        """Strip half-lengths ``x_l(s)`` [m] of the region ``g(s) < level(s)`` [m]."""
        return np.sqrt(np.maximum(level - self.g, 0.0) / (self.A * self.fac))

    def displacement(self, xl, k: int) -> float:
        """Normal displacement [m] at the centre-line sample ``k`` per unit pressure scale ``C`` [Pa/m]."""
        d = np.abs(self.s - self.s[k]) + 0.5 * self.ds  # half a sample off the field point: F is log-singular
        return float(np.sum(strip_kernel(xl, d)) * self.ds / (math.pi * self.e_star))

    def result(self, pairs):
        """Force [N], maximum pressure [Pa], area [m^2] of the strips ``(C, x_l)``."""
        force = sum(0.5 * math.pi * c * np.sum(xl * xl) * self.ds for c, xl in pairs)
        return {"force": force, "p_max": max(c * float(xl.max()) for c, xl in pairs),
                "area": sum(2.0 * float(np.sum(xl)) * self.ds for c, xl in pairs if c > 0)}


def kp_displacement(p: Patch) -> dict:
    xl = p.half_length(p.eps_b * p.delta)
    return p.result([(p.delta / p.displacement(xl, p.k0), xl)])


def kp_two_region(p: Patch) -> dict:
    x1 = p.half_length(p.eps_b * p.delta)
    c1 = p.delta / p.displacement(x1, p.k0)
    out = np.flatnonzero((x1 == 0.0) & (p.g < p.delta))
    d_loc = np.zeros_like(p.g)
    d_loc[out] = [p.delta - c1 * p.displacement(x1, k) - p.g[k] for k in out]
    x2 = p.half_length(p.g + p.eps_b * np.maximum(d_loc, 0.0))
    x2[x1 > 0] = 0.0
    if not x2.any():
        return p.result([(c1, x1)])
    k2 = int(np.argmax(x2))
    m = np.array([[p.displacement(x1, p.k0), p.displacement(x2, p.k0)],
                  [p.displacement(x1, k2), p.displacement(x2, k2)]])
    c = np.linalg.solve(m, [p.delta, p.delta - p.g[k2]])
    if c[1] <= 0.0:  # the second region does not carry: the one-region solution
        return p.result([(c1, x1)])
    return p.result([(c[0], x1), (c[1], x2)])


def kp_centreline(p: Patch, relax: float = 0.2, tol: float = 1e-4, max_iter: int = 400) -> dict:
    level = np.full_like(p.g, p.eps_b * p.delta)
    dist = np.abs(p.s - p.centre)
    out = np.flatnonzero((dist > p.b_h) & (p.g < p.delta))
    if out.size:
        # start: the displacement field of the equivalent Hertz ellipse along its lateral axis
        n = 801
        se = p.centre + ((np.arange(n) + 0.5) / n * 2.0 - 1.0) * p.b_h
        xe = p.a_h * np.sqrt(np.maximum(1.0 - ((se - p.centre) / p.b_h) ** 2, 0.0))
        dse = 2.0 * p.b_h / n
        u0 = np.sum(strip_kernel(xe, np.abs(se - p.centre) + 0.5 * dse))
        level[out] = [p.delta * (1.0 - np.sum(strip_kernel(xe, np.abs(se - p.s[k]))) / u0) for k in out]
    for it in range(max_iter):
        xl = p.half_length(level)
        c = p.delta / p.displacement(xl, p.k0)
        if not out.size:
            break
        new = np.maximum(p.eps_b * p.delta, [p.delta - c * p.displacement(xl, k) for k in out])
        change = float(np.max(np.abs(new - level[out])))
        level[out] += relax * (new - level[out])
        if change < tol * p.delta:
            break
    else:
        print(f"  (centre-line iteration not converged: change {change / p.delta:.1e} delta)", file=sys.stderr)
    return p.result([(c, p.half_length(level))])


VARIANTS = {"kp_displacement": kp_displacement, "kp_two_region": kp_two_region, "kp_centreline": kp_centreline}


def hertz_limit(samples: int) -> list:
    """Each variant against the strip method's own Hertz solution (exact in the Hertzian limit) on parabolic gaps
    ``B s**2`` with ``A = 0.5 / 0.42`` 1/m at 0.065 mm: relative force and area errors."""
    from frogmbs.contact.normal import strip_contact

    rows = []
    a, delta = 0.5 / 0.42, 6.5e-5
    for b in (0.3, 5.0, 80.0):
        s = np.linspace(-0.03, 0.03, 6001)
        ref = strip_contact(s, b * s * s, a, delta, shape_correction=False)
        for name, fn in VARIANTS.items():
            r = fn(Patch(s, b * s * s, np.full_like(s, a), delta, 2.1e11, 0.28, 4 * samples))
            rows.append((b, name, r["force"] / ref["force"] - 1, r["area"] / ref["area"] - 1))
    return rows


def halfspace_gaps(samples: int) -> list:
    """Each variant against the half-space on the synthetic ridge, corner, wedge and quartic gaps of
    ``tests/test_strip_vs_halfspace.py`` (the 10 % bound of ``"strip_halfspace"``): rows (gap, model, relative
    force error at the static approach)."""
    sys.path.insert(0, str(ROOT / "tests"))
    import test_strip_vs_halfspace as t

    from frogmbs.contact.normal import strip_contact

    rows = []
    for name, (gap, lo, hi) in t.GAPS.items():
        s = np.linspace(-0.01, 0.01, 20001)
        g = gap(s)
        near = np.flatnonzero(np.isfinite(g) & (g < 3 * t.DELTA))
        i0, i1 = max(near[0] - 2, 0), min(near[-1] + 3, s.size)
        h = min(hi - lo, 2 * math.sqrt(t.DELTA / t.A_WHEEL)) / 60
        ref = t._halfspace(gap, lo, hi, h)
        rows.append((name, "strip_halfspace", strip_contact(s, g, t.A_WHEEL, t.DELTA)["force"] / ref - 1))
        for vn, fn in VARIANTS.items():
            p = Patch(s[i0:i1], g[i0:i1], np.full(i1 - i0, t.A_WHEEL), t.DELTA, 2.1e11, 0.28, 2 * samples)
            rows.append((name, vn, fn(p)["force"] / ref - 1))
    return rows


def frog_screen(samples: int, xs, ys, delta: float = 6.5e-5) -> dict:
    """How often the centre-line closure changes the patch on the default No. 12 frog: every candidate of the
    contact search on sections ``xs`` [m] and shifts ``ys`` [m] that the static approach ``delta`` [m] reaches
    (within 0.05 mm of its side's highest touch height), ``kp_centreline`` against ``kp_displacement`` (the
    closure active where they differ). The cost of the closure in a table builder is paid only there if a screen
    finds these candidates cheaply."""
    from frogmbs import api
    from frogmbs.contact import tables as T
    from frogmbs.contact.normal import zone_gap

    sc = api.load_scenario(str(ROOT / "scenarios" / "no12_main_facing.toml"))
    pair = api.wheel_rail_pair(sc)
    cr = api.crossing(sc, pair)
    tr = pair.track
    xs = np.asarray(xs, dtype=float)
    ys = np.asarray(ys, dtype=float)
    reach = T.contact_reach(pair, float(np.max(np.abs(ys))))
    u = np.arange(-0.08, reach + 0.01, 2e-4)
    surf = T._part_surfaces(cr, pair, xs, u)
    r = T.solve_sections(cr, pair, xs, ys, reach=reach, surf=surf)
    dz6, roll = r[0], r[8]
    uw, dr, slope, _c, i_split = pair.wheel_arrays(5e-4)
    sides = (0, 1, 1)
    n, active, changes = 0, [], []
    for jx, x in enumerate(xs):
        for jy, y in enumerate(ys):
            for side in (0, 1):
                parts = [p for p in range(3) if sides[p] == side]
                top = max(dz6[p, z, jx, jy] for p in parts for z in range(2))
                for p in parts:
                    for zone in range(2):
                        dzc = dz6[p, zone, jx, jy]
                        if dzc < -0.5 or dzc < top - 0.05e-3:
                            continue
                        zg = zone_gap(surf[p, jx], float(u[0]), 2e-4, float(y), float(roll[jx, jy]), float(dzc),
                                      side, zone, uw, dr, slope, i_split, pair.wheel_offset, tr.nominal_radius,
                                      0.5 * tr.gauge, g_cut=0.3e-3)
                        dn = delta - (top - dzc)
                        if zg is None or dn <= 2e-6:
                            continue
                        pa = Patch(zg["s"], zg["gap"], zg["curv_long_sum"], dn, tr.young, tr.poisson, samples)
                        f1 = kp_displacement(pa)["force"]
                        f2 = kp_centreline(pa)["force"]
                        n += 1
                        if abs(f2 / f1 - 1) > 1e-9:
                            active.append((float(x), float(y), p, zone))
                            changes.append(f2 / f1 - 1)
    return {"candidates": n, "active": active, "changes": changes}


def main():
    import bench_halfspace_normal as bh
    import bench_mbench_normal as mb

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--samples", type=int, default=2001, help="resampling points of a zone's gap")
    ap.add_argument("--halfspace-gaps", action="store_true",
                    help="also the synthetic gaps of tests/test_strip_vs_halfspace.py against the half-space")
    ap.add_argument("--frog-screen", action="store_true",
                    help="only count where the centre-line closure changes the patch on the default No. 12 frog")
    args = ap.parse_args()
    t0 = time.process_time()
    if args.frog_screen:
        res = frog_screen(args.samples, np.arange(-0.3, 1.51, 0.05), np.arange(-8e-3, 8.1e-3, 2e-3))
        ch = np.array(res["changes"])
        print(f"No. 12 frog, static approach: {res['candidates']} candidates, closure active in {len(ch)}"
              + (f" (force change {ch.min():+.1%} .. {ch.max():+.1%}, median {np.median(ch):+.1%})" if ch.size
                 else ""))
        for (x, y, p, z), c in zip(res["active"], ch):
            print(f"  x = {x:+.2f} m, y = {y * 1e3:+.0f} mm, part {('stock', 'wing', 'nose')[p]}, zone {z}: {c:+.2%}")
        print(f"CPU {time.process_time() - t0:.0f} s")
        return
    if args.halfspace_gaps:
        print("Synthetic gaps against the half-space (force at the static approach):")
        for name, model, err in halfspace_gaps(args.samples):
            print(f"  {name:28s} {model:16s} {err:+.1%}")
    print("Hertzian limit (force / area error against Hertz):")
    for b, name, ef, ea in hertz_limit(args.samples):
        print(f"  B = {b:5.1f} 1/m  {name:16s} force {ef:+.2e}  area {ea:+.2e}")
    pair = mb.mbench_pair()
    tr = pair.track
    print("\n| y [mm] | model | approach | p_max | area | out of the published tolerance |")
    print("|---|---|---|---|---|---|")
    for y in YS:
        zones = bh.mbench_zones(pair, y * 1e-3)
        ap_c, pm_c, nc_c = mb.CONTACT_A22_RIGHT[y]
        ref = {"approach": ap_c * 1e-3, "p_max": pm_c * 1e6, "area": nc_c * 0.04e-6}
        tol = mb.published_tolerance(y) if y in mb.PUBLISHED_KP["KPEC"] else None
        if tol:
            print(f"| {y:.1f} | tolerance | {tol['approach']:.1%} | {tol['p_max']:.1%} | {tol['area']:.1%} | |")
        solvers = {"strip": (False, None), "strip_halfspace": (True, None)}
        solvers.update({k: (None, v) for k, v in VARIANTS.items()})
        for name, (corr, fn) in solvers.items():
            if fn is None:
                bh.SHAPE_CORRECTION = corr
                r = bh.load_controlled(zones, mb.FZ, lambda zg, dn: bh.strip(zg, dn, tr.young, tr.poisson))
            else:
                r = bh.load_controlled(zones, mb.FZ, lambda zg, dn, fn=fn: fn(
                    Patch(zg["s"], zg["gap"], zg["curv_long_sum"], dn, tr.young, tr.poisson, args.samples)))
            dev = {q: r[q] / ref[q] - 1 for q in ref}
            outs = [q for q in ref if tol and abs(dev[q]) > tol[q]]
            print(f"| {y:.1f} | {name} | {r['approach'] * 1e6:.2f} um ({dev['approach']:+.1%}) | "
                  f"{r['p_max'] / 1e6:.0f} MPa ({dev['p_max']:+.1%}) | {r['area'] * 1e6:.1f} mm^2 "
                  f"({dev['area']:+.1%}) | {', '.join(outs) if tol else 'n/a'} |", flush=True)
    print(f"\nCPU {time.process_time() - t0:.0f} s")


if __name__ == "__main__":
    main()
