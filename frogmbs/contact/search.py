"""Rigid wheel/rail contact search for a wheelset on two rail sections (paper section 2).

For every longitudinal position x and wheelset lateral shift y, the wheelset is a rigid body carrying two wheel
profiles; each side has one or more rail parts (stock rail; wing rail and nose rail on the frog side), each a
top surface ``z(u)`` in rail-local coordinates. The search uses the **vertical-gap method** (the classic
"profile-difference" approach of Wickens/de Pater, see Shabana, Zaazaa & Sugiyama, *Railroad Vehicle Dynamics*,
2008, ch. 5; Polach, "Wheel/rail contact geometry", in Iwnicki (ed.) *Handbook of Railway Vehicle Dynamics*, 2006):

1. For the current roll ``phi``, rotate each wheel's profile points about the axle and find, per rail part and
   wheel zone (tread / flange), the wheel-centre height at which the wheel just touches that part (the maximum of
   rail height minus wheel-surface height over the zone's points), refined to sub-grid accuracy by a parabola
   through the three points around the maximum.
2. The wheelset's rigid position has both wheels touching their highest part: ``sin(phi) = (dz_frog - dz_stock) /
   (2 b0)``, ``z = (dz_frog + dz_stock)/2``; the roll solving this (with both touch heights depending on it) is
   found by the secant method to 1e-10 rad.
3. Every candidate keeps its own touch height: one with ``dz`` below the side's maximum is a contact candidate
   with a vertical gap, so two simultaneous contacts (wing and nose during the transfer, tread and flange) are
   found and reported separately, never averaged.

Each zone reports its own maximum, also when it lies on the boundary with the other zone of the same part: near
the split both zones then share the elastic contact patch (an elastic wheel's patch is several millimetres wide),
which keeps the tabulated penetration of every zone continuous in (x, y); dropping such a candidate would make
the contact vanish between table points.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from .. import _numba_cache  # noqa: F401  (before the kernels: their cache stamp)

__all__ = ["ABSENT_Z", "solve_contact_grid", "wheel_circle_envelope", "apply_wheel_circle_envelope",
           "wheel_coordinate"]

#: Surface height standing for "no material" in the resampled rail-part arrays. [m]
ABSENT_Z = -1.0


@njit(cache=True, inline="always")
def _interp_uniform(z_row, u0, du, u):
    """Linear interpolation of a uniformly sampled surface; ABSENT_Z outside or next to absent points."""
    t = (u - u0) / du
    n = z_row.shape[0]
    if t < 0.0 or t > n - 1:
        return ABSENT_Z
    k = int(t)
    if k >= n - 1:
        k = n - 2
    f = t - k
    a = z_row[k]
    b = z_row[k + 1]
    if a <= ABSENT_Z or b <= ABSENT_Z:
        return ABSENT_Z
    return a + f * (b - a)


@njit(cache=True)
def _rail_curvature(z_row, u0, du, u, half):
    """Transverse curvature of a rail top surface at u (convex positive): -z'' / (1 + z'^2)^1.5. [1/m]"""
    h = half * du
    zm = _interp_uniform(z_row, u0, du, u - h)
    zc = _interp_uniform(z_row, u0, du, u)
    zp = _interp_uniform(z_row, u0, du, u + h)
    if zm <= ABSENT_Z or zp <= ABSENT_Z or zc <= ABSENT_Z:
        return 0.0
    d1 = (zp - zm) / (2.0 * h)
    d2 = (zp - 2.0 * zc + zm) / (h * h)
    return -d2 / (1.0 + d1 * d1) ** 1.5


@njit(cache=True)
def _side_touch(surf, ext, ix, part_lo, part_hi, u0, du, uw, dr, y_ws, phi, sigma, b0, r0, half_gauge,
                i_split, out_idx, out_frac, out_dz, dvals):
    """Touch heights of every (part, zone) of one side for roll phi.

    Fills out_dz[p, zone], out_idx (argmax point) and out_frac (parabolic offset in points) for p in
    [part_lo, part_hi). Only the wheel points above the part's material (``ext[p, ix]`` = first and last u with
    material, plus a margin covering the roll) are visited. Returns the maximum touch height of the side.
    """
    nw = uw.shape[0]
    duw = uw[1] - uw[0]
    cphi = np.cos(phi)
    sphi = np.sin(phi)
    best_side = -1e9
    for p in range(part_lo, part_hi):
        z_row = surf[p, ix]
        lo_u = ext[p, ix, 0]
        hi_u = ext[p, ix, 1]
        for zone in range(2):
            out_dz[p, zone] = -1e9
            out_idx[p, zone] = -1
            out_frac[p, zone] = 0.0
        if hi_u < lo_u:
            continue
        # wheel points whose rail-local position can fall on the material
        shift = sigma * y_ws + sigma * r0 * sphi - half_gauge
        w_lo = (lo_u - shift) / cphi - b0
        w_hi = (hi_u - shift) / cphi - b0
        i0 = int((w_lo - uw[0]) / duw) - 8
        i1 = int((w_hi - uw[0]) / duw) + 9
        if i0 < 0:
            i0 = 0
        if i1 > nw:
            i1 = nw
        if i1 <= i0:
            continue
        b_t = -1e9
        b_f = -1e9
        i_t = -1
        i_f = -1
        for i in range(i0, i1):
            rr = r0 + dr[i]
            y = y_ws + sigma * (b0 + uw[i]) * cphi + rr * sphi
            ur = sigma * y - half_gauge
            zr = _interp_uniform(z_row, u0, du, ur)
            d = -1e9
            if zr > ABSENT_Z:
                d = zr - (sigma * uw[i] * sphi - rr * cphi + r0)
            dvals[i] = d
            if i >= i_split:
                if d > b_t:
                    b_t = d
                    i_t = i
            elif d > b_f:
                b_f = d
                i_f = i
        for zone in range(2):
            i = i_t if zone == 0 else i_f
            bz = b_t if zone == 0 else b_f
            if i < 0 or bz < -0.5:
                continue
            dzv = bz
            frac = 0.0
            if i0 < i < i1 - 1:
                dm = dvals[i - 1]
                dp = dvals[i + 1]
                if dm > -1.0 and dp > -1.0:
                    den = dm - 2.0 * dzv + dp
                    if den < 0.0:
                        frac = 0.5 * (dm - dp) / den
                        if frac > 0.5:
                            frac = 0.5
                        elif frac < -0.5:
                            frac = -0.5
                        dzv = dzv - 0.25 * (dm - dp) * frac
            out_dz[p, zone] = dzv
            out_idx[p, zone] = i
            out_frac[p, zone] = frac
            if dzv > best_side:
                best_side = dzv
    return best_side


@njit(cache=True)
def side_touch_heights(z_row, u0, du, uw, dr, ys, phis, sigma, b0, r0, half_gauge, i_split):
    """Touch heights of the tread (row 0) and flange (row 1) zones of one wheel on one prismatic rail surface
    ``z_row`` (the rail-local grid ``u0 + k du``) at the lateral shifts ``ys`` [m] and rolls ``phis`` [rad]
    (pairwise), ``sigma`` = -1 for the rail on the -y side, +1 for the other: the values :func:`solve_contact_grid`
    gives that part at a converged roll ``phi`` (the same :func:`_side_touch`). ``-1e9`` where absent. [m]"""
    nu = z_row.shape[0]
    surf = np.empty((1, 1, nu))
    lo = nu
    hi = -1
    for j in range(nu):
        surf[0, 0, j] = z_row[j]
        if z_row[j] > ABSENT_Z:
            if j < lo:
                lo = j
            hi = j
    ext = np.empty((1, 1, 2))
    ext[0, 0, 0] = u0 + lo * du
    ext[0, 0, 1] = u0 + hi * du
    m = ys.shape[0]
    out = np.full((2, m), -1e9)
    out_idx = np.empty((1, 2), dtype=np.int64)
    out_frac = np.empty((1, 2))
    out_dz = np.empty((1, 2))
    dvals = np.empty(uw.shape[0])
    for k in range(m):
        _side_touch(surf, ext, 0, 0, 1, u0, du, uw, dr, ys[k], phis[k], sigma, b0, r0, half_gauge, i_split,
                    out_idx, out_frac, out_dz, dvals)
        for zone in range(2):
            if out_idx[0, zone] >= 0:
                out[zone, k] = out_dz[0, zone]
    return out


@njit(cache=True)
def solve_contact_grid(surf, part_side, u0, du, xs_index, ys, uw, dr, dr_slope, curv_w, i_split,
                       b0, r0, half_gauge, n_iter, curv_half):
    """Rigid contact solution on a grid of sections and lateral shifts.

    Parameters
    ----------
    surf : ndarray (n_parts, n_sections, nu)
        Top surface of every rail part on every section, rail-local uniform grid ``u0 + k du``; ``ABSENT_Z``
        where the part has no material. [m]
    part_side : ndarray (n_parts,) int
        Side of each part: 0 stock, 1 frog; parts of one side are contiguous, stock first. [-]
    u0, du : float
        Origin and spacing of the rail-local grid. [m]
    xs_index : ndarray (nx,) int
        Section index per table row. [-]
    ys : ndarray (ny,)
        Wheelset lateral shifts, positive towards the frog. [m]
    uw, dr, dr_slope, curv_w : ndarray (nw,)
        Wheel profile: lateral coordinate from the tape circle [m], radius offset [m], d(dr)/du [-] and
        transverse curvature of the wheel surface (convex positive) [1/m].
    i_split : int
        First wheel point of the tread zone (points below it form the flange zone). [-]
    b0 : float
        Lateral distance of the tape circles from the wheelset centre. [m]
    r0 : float
        Nominal rolling radius. [m]
    half_gauge : float
        Half the track gauge. [m]
    n_iter : int
        Maximum secant iterations for the rigid roll (converged to 1e-10 rad). [-]
    curv_half : int
        Half-width of the rail-curvature stencil in grid cells. [-]

    Returns
    -------
    dz, lat, zc, angle, radius, curv_wheel, curv_rail : ndarray (n_parts, 2, nx, ny)
        Per (part, zone): touch height of the wheel centre [m], lateral contact position relative to the wheelset
        centre [m], vertical contact position [m], signed contact angle [rad], rolling radius [m], wheel and rail
        transverse curvatures [1/m]. Absent candidates have ``dz = -1e9``.
    z_rigid, roll_rigid : ndarray (nx, ny)
        Rigid wheelset vertical displacement [m] and roll [rad].
    """
    n_parts = surf.shape[0]
    nx = xs_index.shape[0]
    ny = ys.shape[0]
    nw = uw.shape[0]
    duw = uw[1] - uw[0]
    dz = np.full((n_parts, 2, nx, ny), -1e9)
    lat = np.zeros((n_parts, 2, nx, ny))
    zc = np.zeros((n_parts, 2, nx, ny))
    angle = np.zeros((n_parts, 2, nx, ny))
    radius = np.zeros((n_parts, 2, nx, ny))
    cw = np.zeros((n_parts, 2, nx, ny))
    cr = np.zeros((n_parts, 2, nx, ny))
    z_rigid = np.zeros((nx, ny))
    roll_rigid = np.zeros((nx, ny))
    n_stock = 0
    for p in range(n_parts):
        if part_side[p] == 0:
            n_stock += 1
    out_dz = np.empty((n_parts, 2))
    out_idx = np.empty((n_parts, 2), dtype=np.int64)
    out_frac = np.empty((n_parts, 2))
    dvals = np.empty(nw)
    # lateral extent of the material of every part on every section
    nsec = surf.shape[1]
    nu = surf.shape[2]
    ext = np.empty((n_parts, nsec, 2))
    for p in range(n_parts):
        for k in range(nsec):
            lo = nu
            hi = -1
            for j in range(nu):
                if surf[p, k, j] > ABSENT_Z:
                    if j < lo:
                        lo = j
                    hi = j
            ext[p, k, 0] = u0 + lo * du
            ext[p, k, 1] = u0 + hi * du
    for jx in range(nx):
        ix = xs_index[jx]
        for jy in range(ny):
            y_ws = ys[jy]
            phi = 0.0
            if jy > 0:
                phi = roll_rigid[jx, jy - 1]
            # rigid roll: root of g(phi) = 2 b0 sin(phi) - (d_frog(phi) - d_stock(phi)), by the secant method
            # (a fixed-point iteration stalls in flange contact, where the touch heights depend strongly on phi)
            pa = phi
            d0 = _side_touch(surf, ext, ix, 0, n_stock, u0, du, uw, dr, y_ws, pa, -1.0, b0, r0, half_gauge,
                             i_split, out_idx, out_frac, out_dz, dvals)
            d1 = _side_touch(surf, ext, ix, n_stock, n_parts, u0, du, uw, dr, y_ws, pa, 1.0, b0, r0, half_gauge,
                             i_split, out_idx, out_frac, out_dz, dvals)
            ga = 2.0 * b0 * np.sin(pa) - (d1 - d0)
            pb = np.arcsin(max(-0.05, min(0.05, (d1 - d0) / (2.0 * b0))))
            for it in range(n_iter):
                if abs(pb - pa) < 1e-10:
                    break
                d0 = _side_touch(surf, ext, ix, 0, n_stock, u0, du, uw, dr, y_ws, pb, -1.0, b0, r0, half_gauge,
                                 i_split, out_idx, out_frac, out_dz, dvals)
                d1 = _side_touch(surf, ext, ix, n_stock, n_parts, u0, du, uw, dr, y_ws, pb, 1.0, b0, r0,
                                 half_gauge, i_split, out_idx, out_frac, out_dz, dvals)
                gb = 2.0 * b0 * np.sin(pb) - (d1 - d0)
                if gb == ga:
                    break
                pn = pb - gb * (pb - pa) / (gb - ga)
                # limit the step: the touch heights are piecewise smooth (contact jumps), secant can overshoot
                if pn - pb > 0.004:
                    pn = pb + 0.004
                elif pn - pb < -0.004:
                    pn = pb - 0.004
                pa, ga = pb, gb
                pb = pn
            converged = abs(pb - pa) < 1e-9 and abs(pb) < 0.06
            if not converged:
                # safeguard: bisection on g(phi), increasing in phi, over a bracket of +-0.06 rad
                lo = -0.06
                hi = 0.06
                for it in range(48):
                    mid = 0.5 * (lo + hi)
                    d0 = _side_touch(surf, ext, ix, 0, n_stock, u0, du, uw, dr, y_ws, mid, -1.0, b0, r0,
                                     half_gauge, i_split, out_idx, out_frac, out_dz, dvals)
                    d1 = _side_touch(surf, ext, ix, n_stock, n_parts, u0, du, uw, dr, y_ws, mid, 1.0, b0, r0,
                                     half_gauge, i_split, out_idx, out_frac, out_dz, dvals)
                    if 2.0 * b0 * np.sin(mid) - (d1 - d0) > 0.0:
                        hi = mid
                    else:
                        lo = mid
                    if hi - lo < 1e-10:
                        break
                pb = 0.5 * (lo + hi)
            phi = pb
            # final pass at the converged roll fills the per-candidate outputs
            d0 = _side_touch(surf, ext, ix, 0, n_stock, u0, du, uw, dr, y_ws, phi, -1.0, b0, r0, half_gauge,
                             i_split, out_idx, out_frac, out_dz, dvals)
            d1 = _side_touch(surf, ext, ix, n_stock, n_parts, u0, du, uw, dr, y_ws, phi, 1.0, b0, r0, half_gauge,
                             i_split, out_idx, out_frac, out_dz, dvals)
            roll_rigid[jx, jy] = phi
            z_rigid[jx, jy] = 0.5 * (d0 + d1)
            cphi = np.cos(phi)
            sphi = np.sin(phi)
            for p in range(n_parts):
                sigma = -1.0 if part_side[p] == 0 else 1.0
                for zone in range(2):
                    i = out_idx[p, zone]
                    if i < 0:
                        continue
                    f = out_frac[p, zone]
                    # contact point on the wheel: parabolic sub-grid position
                    ii = i
                    ff = f
                    if ff < 0.0 and ii > 0:
                        ii -= 1
                        ff += 1.0
                    if ii >= nw - 1:
                        ii = nw - 2
                        ff = 1.0
                    u_c = uw[ii] + ff * duw
                    dr_c = dr[ii] + ff * (dr[ii + 1] - dr[ii])
                    sl = dr_slope[ii] + ff * (dr_slope[ii + 1] - dr_slope[ii])
                    rr = r0 + dr_c
                    y_c = y_ws + sigma * (b0 + u_c) * cphi + rr * sphi
                    ur = sigma * y_c - half_gauge
                    z_row = surf[p, ix]
                    zr = _interp_uniform(z_row, u0, du, ur)
                    # wheel surface slope in track axes: rotate the profile tangent (sigma, -dr') by phi
                    ty = sigma * cphi - (-sl) * sphi
                    tz = sigma * sphi + (-sl) * cphi
                    slope = tz / ty
                    dz[p, zone, jx, jy] = out_dz[p, zone]
                    lat[p, zone, jx, jy] = y_c - y_ws
                    zc[p, zone, jx, jy] = zr
                    angle[p, zone, jx, jy] = -np.arctan(slope)
                    radius[p, zone, jx, jy] = rr
                    cw[p, zone, jx, jy] = curv_w[ii] + ff * (curv_w[ii + 1] - curv_w[ii])
                    cr[p, zone, jx, jy] = _rail_curvature(z_row, u0, du, ur, curv_half)
    return dz, lat, zc, angle, radius, cw, cr, z_rigid, roll_rigid


@njit(cache=True)
def wheel_circle_envelope(xs, dz, radius, reach):
    """Envelope of each candidate's touch height under a circle of its rolling radius along x.

    ``dz_eff[c, i, j] = max_k (dz[c, k, j] - (r - sqrt(r^2 - (x_k - x_i)^2)))`` with ``r = radius[c, i, j]``, over
    rows within ``reach`` [m] (and within ``r``): the wheel's circumference, exactly, not its parabolic
    approximation ``xi^2 / (2 r)`` (which under-estimates the drop by ``xi^4 / (8 r^3)``: 0.17 mm at 0.1 m for
    r = 0.42 m). Returns ``(dz_eff, source_row)``."""
    nc, nx, ny = dz.shape
    out = dz.copy()
    src = np.empty((nc, nx, ny), dtype=np.int64)
    for c in range(nc):
        for i in range(nx):
            lo = i
            while lo > 0 and xs[i] - xs[lo - 1] <= reach:
                lo -= 1
            hi = i
            while hi < nx - 1 and xs[hi + 1] - xs[i] <= reach:
                hi += 1
            for j in range(ny):
                r = max(radius[c, i, j], 0.1)
                r2 = r * r
                best = dz[c, i, j]
                bk = i
                for k in range(lo, hi + 1):
                    dk = dz[c, k, j]
                    # the circle's drop r - sqrt(r^2 - d^2) is >= 0 also in floating point (sqrt(fl(r*r)) = r,
                    # sqrt and rounding are monotone), so a row no higher than the best cannot win: skipping it
                    # changes no bit
                    if not dk > best:
                        continue
                    d = xs[k] - xs[i]
                    q = r2 - d * d
                    if q <= 0.0:
                        continue
                    v = dk - (r - np.sqrt(q))
                    if v > best:
                        best = v
                        bk = k
                out[c, i, j] = best
                src[c, i, j] = bk
    return out, src


def apply_wheel_circle_envelope(xs, dz, radius, fields=(), absent_dz=-0.05):
    """Touch heights seen by a round wheel, with the contact data of the touching row (shared by the contact
    tables and the contact report, so that both see the same wheel).

    The cross-sectional contact search places the contact under the axle. Where a rail part rises steeply along
    the track (the nose point appears, a wing ends), the wheel's circumference touches it ahead of (or behind)
    the axle: the effective touch height is the envelope of the rail's longitudinal profile under a circle of
    the rolling radius (the geometric "wheel-radius filter", e.g. Remington 1987, J. Acoust. Soc. Am. 81, 1805;
    Knothe & Grassie 1993, Veh. Syst. Dyn. 22, 209), computed with the exact circle.

    Parameters
    ----------
    xs : ndarray (nx,)
        Row positions, increasing. [m]
    dz : ndarray (nc, nx, ny)
        Touch heights per candidate; absent candidates below ``absent_dz / 2``. [m]
    radius : ndarray (nc, nx, ny)
        Rolling radius of each candidate (any value >= 0.1 m where absent). [m]
    fields : sequence of ndarray (nc, nx, ny)
        Contact data that move with the touching row.
    absent_dz : float
        Value written where a candidate stays absent. [m]

    Returns
    -------
    dz_eff : ndarray (nc, nx, ny)
        Enveloped touch heights. [m]
    fields_eff : list of ndarray
        ``fields`` taken from the touching row.
    absent : ndarray of bool (nc, nx, ny)
        Where the candidate is absent after the envelope.
    """
    r = np.maximum(np.asarray(radius, dtype=float), 0.1)
    # no candidate is ever more than 60 mm above another: rows further than the circle's 60 mm drop cannot win
    rmax = float(np.max(r)) if r.size else 0.1
    reach = float(np.sqrt(max(rmax * rmax - (rmax - 0.06) ** 2, 0.0)))
    out, src = wheel_circle_envelope(np.ascontiguousarray(xs, dtype=np.float64),
                                     np.ascontiguousarray(dz, dtype=np.float64), np.ascontiguousarray(r), reach)
    absent = out < absent_dz / 2
    out = np.where(absent, absent_dz, out)
    return out, [np.take_along_axis(np.asarray(a), src, axis=1) for a in fields], absent


def wheel_coordinate(lat, radius, roll, side, b0):
    """Wheel-profile coordinate of contact points from the search's outputs.

    Inverts ``lat = sigma (b0 + u) cos(phi) + r sin(phi)`` (:func:`solve_contact_grid`), the lateral position of a
    wheel point ``u`` relative to the wheelset centre for the rigid roll ``phi`` and the rolling radius ``r`` there.

    Parameters
    ----------
    lat : ndarray (nc, nx, ny)
        Lateral contact position relative to the wheelset centre. [m]
    radius : ndarray (nc, nx, ny)
        Rolling radius at the contact point. [m]
    roll : ndarray (nx, ny)
        Rigid roll of the wheelset. [rad]
    side : ndarray (nc,) of int
        0 stock side (sigma = -1), 1 frog side (sigma = +1). [-]
    b0 : float
        Lateral distance of the tape circles from the wheelset centre. [m]

    Returns
    -------
    ndarray (nc, nx, ny)
        Lateral coordinate of the contact point on the wheel profile, from the tape circle, positive towards the
        field side (the coordinate ``u`` of :class:`frogmbs.geometry.profiles.WheelProfile`). [m]
    """
    sigma = np.where(np.asarray(side) == 0, -1.0, 1.0)[:, None, None]
    phi = np.asarray(roll, dtype=float)[None]
    return sigma * (np.asarray(lat) - np.asarray(radius) * np.sin(phi)) / np.cos(phi) - b0
