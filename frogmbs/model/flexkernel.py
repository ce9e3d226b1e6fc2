"""Contact forces of the vehicle on the flexible track: the wheel/rail kernel wrapped around the reduced beam.

:func:`flexible_forces_nb` is the ``forceUserFunction`` body of the contact object when ``track.model =
"flexible"`` (:mod:`frogmbs.model.track` for the model). The object's coordinates are those of the lumped model
(wheelsets, the eight equivalent rail masses, car body, frames; :mod:`frogmbs.model.wheelrail`) followed by the
modal coordinates of the two rail sides. Per wheel ``j`` and side ``s`` at the track coordinate ``x`` of its contact
(:func:`track_x_nb`: ``x_car(t) + x_j`` on straight track, the arc length of the wheelset's track point on the
diverging route's lead curve):

1. blend weights ``(a, b) = (cos theta, sin theta)`` of the equivalent rail mass and the beam at ``x``;
2. the rail displacement (lateral, vertical, roll of the centroid section) at the contact is
   ``u = a q_lumped + b Phi(x) eta`` with ``Phi(x)`` the mode values from the element shape functions at ``x``,
   its velocity likewise (the slow change of ``a, b`` along the blend zone is not differentiated: at 22 m/s its
   term is below 1e-3 of the wheel's vertical velocity during an impact);
3. :func:`frogmbs.model.wheelrail.contact_forces_nb` computes every wheel/rail force with the rails at ``u`` and no
   rail supports (``rk = rc = 0``), with the rail's roll rate in the creepages (``par[P.RR] = 1``, unless
   ``FlexibleTrack.roll_in_creepage`` is off: the velocity of the rail's material point at the contact);
4. the rail force ``f`` is shared: ``a f`` on the equivalent rail mass (which keeps its own supports), ``b Phi(x)^T
   f`` on the modes; the modes carry their stiffness ``omega^2`` and their full damping matrix;
5. static correction (``FlexibleTrack.static_correction``, :mod:`frogmbs.model.track`): the cut vertical modes
   and the element interiors add their residual flexibility ``g(x)`` in series with the contact, so the rail's
   vertical displacement at the contact is ``a z_lumped + b (w_modes(x) + g(x) b f_z)``. As ``f_z`` depends on it,
   the kernel of step 3 is evaluated until the residual displacement ``u = b^2 g f_z`` of every wheel and side is
   consistent to ``RES_TOL`` (secant iteration per wheel and side, started from the previous call's forces;
   1.1 kernel evaluations per call on the No. 12 crossing, ``FlexKernel.iterations``). The residual part is quasi-static: its
   velocity is not in the creepages or the contact damping (both it and the contact damping are zero-mass,
   the default contact damping is zero). With ``FlexibleTrack.lateral_static_correction`` the cut lateral/torsional
   modes add theirs too: per wheel and side a 3x3 flexibility ``G`` on the rail's (lateral, vertical, roll) at the
   contact (the vertical ``g`` and the 2x2 lateral force / roll moment block, :func:`frogmbs.model.track.
   residual_lateral_nb`), all solved as one 3-component iteration (:func:`_residual_solve`);
6. relaxed lateral creepage (``FlexibleTrack.creep_relaxation``; ``docs/dynamics.md`` 12.10): one coordinate per
   wheelset and contact candidate after both sides' modes, whose velocity is the relaxed creepage and whose
   generalised force (unit mass) its rate, returned by the contact kernel (:mod:`frogmbs.model.wheelrail`, step 4),
   so Exudyn's RK4 integrates it in the same stages as everything else.

The power of the generalised forces equals the power of ``f`` at the contact point (virtual work), as in the
lumped model; the residual spring stores ``g f_z^2 / 2`` and dissipates nothing.

On the diverging route (``docs/dynamics.md`` section 13) the beams are the rails of the lead curve laid out along
the track's curvilinear coordinate (the table's x in the direction of travel): each wheelset's contact is solved in
its own track axes at its track point (the lumped diverging model's kernel, unchanged), so the rail force ``f`` is
already in the axes of the beam section at ``x`` (lateral across the track, vertical, roll about the tangent) and
loads the beam at that arc length. The beams' own curvature is left out of their stiffness and mass: in a rod of
natural curvature ``1/R`` it couples out-of-plane bending with torsion through terms ``phi / R`` and ``w' / R``
in the curvatures (Love, *A Treatise on the Mathematical Theory of Elasticity*, 4th ed. 1927, the chapter on
naturally curved rods), of relative size ``1 / (beta R)`` against the straight beam's, with ``beta = (k_f / 4
EI)^(1/4)`` the wavenumber of the track's decay under a point load (Hetenyi 1946; 1.15 1/m vertically with pad,
ballast and subgrade in series, 1.55 1/m laterally on the fasteners, with the default parameters): below 0.5 % for
R >= 180 m.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, types
from numba.experimental import structref
from .. import _numba_cache  # noqa: F401  (before the kernels: their cache stamp)

from .track import FlexibleTrackModel, _blend_nb, _hermite, residual_lateral_nb, residual_nb, shape_row_nb
from .wheelrail import (N_ALL, N_WHEELSETS, KernelData, P, body_record_columns, contact_forces_nb, route_at_nb,
                        track_point_nb)

__all__ = ["FlexKernel", "SplitArgs", "flexible_forces_nb", "flexible_forces_split_nb", "flexible_static_state",
           "track_x_nb", "RES_TOL", "RES_TOL_IMPLICIT", "RES_MAX_ITER"]

_RAIL0 = 6 * N_WHEELSETS
#: Consistency of the residual displacement at the contacts: about 15 N at the contact stiffness (2e-4 of the
#: wheel load); the No. 12 crossing's metrics change by less than 5e-6 against 1e-9 m, with 1.12 instead of 1.65
#: kernel evaluations per call (measured). [m]
RES_TOL = 1.0e-8
#: The same for an implicit integrator: its finite-difference Jacobian (perturbations of about 1e-7 of the
#: coordinates) must see forces that are smooth in the state, not the iteration's tolerance. [m]
RES_TOL_IMPLICIT = 1.0e-13
#: Lever that turns the rail's roll residual into a displacement at the contact for the tolerance ``RES_TOL``: the
#: half width of the rail head (72 mm for 60 kg/m rail). [m]
ROLL_LEVER = 0.036
#: Largest number of kernel evaluations per call for the static correction. [-]
RES_MAX_ITER = 12
_PXC0, _PV, _PXW, _PNCRV, _PRL = P.XC0, P.V, P.XW, P.NCRV, P.RL


@njit(cache=True)
def track_x_nb(par, t, j):
    """Track coordinate of wheelset ``j``'s contact at time ``t``: ``x_car(t) + x_j`` on straight track; on a curved
    route (``par[P.NCRV] > 1``) the arc length of the wheelset's track point (the route's point at ``x = x_j`` of
    the vehicle frame, :func:`frogmbs.model.wheelrail.track_point_nb`), the same point at which
    :func:`frogmbs.model.wheelrail.contact_forces_nb` looks the contact up. The beams run along the track's
    curvilinear coordinate, so this is where a wheel loads them. [m]"""
    x_car = par[_PXC0] + par[_PV] * t
    x = x_car + par[_PXW + j]
    if par[_PNCRV] > 1.5:
        Ox, Oy, thc, _c, _dc = route_at_nb(par, x_car)
        x = track_point_nb(par, x, par[_PXW + j], Ox, Oy, math.cos(thc), math.sin(thc), thc)[0]
    return x


@njit(cache=True)
def _rows_at(x, s, arr, ph, nvert, nmod, geo, row):
    nv = nvert[s]
    nl = nmod[s] - nv
    return shape_row_nb(x, geo[0], geo[1], int(geo[2]), ph[s, 0], ph[s, 1], arr[s, 0, :, :nv], arr[s, 1, :, :nv],
                        arr[s, 2, :, :nl], arr[s, 3, :, :nl], arr[s, 4, :, :nl], row)


@njit(cache=True)
def _beam_at(x, s, arr, ph, nvert, nmod, geo, row, q, qt, off):
    """Mode values of side ``s`` at ``x`` (as :func:`frogmbs.model.track.shape_row_nb`, the same expressions) and
    the beam's displacement and velocity there: ``(u_lat, u_vert, u_roll, v_lat, v_vert, v_roll)`` with the modal
    coordinates at ``q[off:]``, ``qt[off:]``. Fills only the entries that are not zero by construction:
    ``row[1, :nv]`` (the vertical set) and ``row[0, nv:n]``, ``row[2, nv:n]`` (the lateral/torsional set); the
    sums skip the zero ones and keep the order of the others, so the result is the one of the full rows for
    finite coordinates. Zero outside the beam. [m, rad, m/s, rad/s]"""
    nv = nvert[s]
    n = nmod[s]
    dx = geo[1]
    n_el = int(geo[2])
    f = (x - geo[0]) / dx
    u0 = 0.0
    u1 = 0.0
    u2 = 0.0
    d0 = 0.0
    d1 = 0.0
    d2 = 0.0
    if f < 0.0 or f > n_el:
        for k in range(nv):
            row[1, k] = 0.0
        for k in range(nv, n):
            row[0, k] = 0.0
            row[2, k] = 0.0
        return u0, u1, u2, d0, d1, d2
    e = min(int(f), n_el - 1)
    xi = f - e
    w = arr[s, 0]
    py = arr[s, 1]
    # the mode values first (element-wise: the compiler vectorises these loops), then the sums in the order of k
    # (the same operations in the same order as one loop doing both, so the same bits)
    n1, n2, n3, n4 = _hermite(xi, dx, ph[s, 0, e])
    w0 = w[e]
    w1 = w[e + 1]
    p0 = py[e]
    p1 = py[e + 1]
    rw = row[1]
    for k in range(nv):
        rw[k] = n1 * w0[k] + n2 * p0[k] + n3 * w1[k] + n4 * p1[k]
    for k in range(nv):
        r = rw[k]
        u1 += r * q[off + k]
        d1 += r * qt[off + k]
    v = arr[s, 2]
    pz = arr[s, 3]
    phi = arr[s, 4]
    m1, m2, m3, m4 = _hermite(xi, dx, ph[s, 1, e])
    nl = n - nv
    v0 = v[e]
    v1 = v[e + 1]
    z0 = pz[e]
    z1 = pz[e + 1]
    f0 = phi[e]
    f1 = phi[e + 1]
    c0 = 1.0 - xi
    rv = row[0, nv:n]
    rf = row[2, nv:n]
    for k in range(nl):
        rv[k] = m1 * v0[k] + m2 * z0[k] + m3 * v1[k] + m4 * z1[k]
    for k in range(nl):
        rf[k] = c0 * f0[k] + xi * f1[k]
    o = off + nv
    for k in range(nl):
        r0 = rv[k]
        r2 = rf[k]
        a = q[o + k]
        b = qt[o + k]
        u0 += r0 * a
        d0 += r0 * b
        u2 += r2 * a
        d2 += r2 * b
    return u0, u1, u2, d0, d1, d2


@njit(cache=True)
def _residual_solve(t, qk, qtk, tab, xg, gap0, par, rk0, model, outk, rec, flags, fvals, cforce, gm, r3, fl0, fv0,
                    stats, tol):
    """The contact kernel with the residual flexibility in series (module notes, step 5): per wheel and side the
    rail's (lateral, vertical, roll) displacement at the contact gets the residual ``u = G f`` (``gm`` (N_WHEELSETS,
    2, 3, 3): ``b^2 g(x)`` on the vertical, with ``lateral_static_correction`` also the lateral force / roll moment
    block; zero elsewhere) of the rail force ``f`` (lateral, vertical, roll moment) that the contact kernel computes
    from it. ``r3`` (N_WHEELSETS, 2, 3, 6) per component: the previous call's force component (the start), the
    displacement without the residual, the iterate, ``d = (G f) - iterate`` of the last evaluation, the previous
    iterate and its ``d``; a secant step per component (a component whose row of ``G`` is zero stays at zero).
    Converged when every ``|d|`` is below ``tol`` (roll times ``ROLL_LEVER``). ``stats`` counts calls, kernel
    evaluations and calls that ended at ``RES_MAX_ITER``. The failure flags are those of the last evaluation (the
    consistent one)."""
    for i in range(4):
        fl0[i] = flags[i]
    fv0[0] = fvals[0]
    fv0[1] = fvals[1]
    for j in range(N_WHEELSETS):
        for s in range(2):
            for c in range(3):
                u = 0.0
                for e in range(3):
                    u += gm[j, s, c, e] * r3[j, s, e, 0]
                r3[j, s, c, 2] = u
    stats[0] += 1
    for it in range(RES_MAX_ITER):
        for i in range(4):
            flags[i] = fl0[i]
        fvals[0] = fv0[0]
        fvals[1] = fv0[1]
        for j in range(N_WHEELSETS):
            for s in range(2):
                rb = _RAIL0 + 6 * j + 3 * s
                for c in range(3):
                    qk[rb + c] = r3[j, s, c, 1] + r3[j, s, c, 2]
        contact_forces_nb(t, qk, qtk, tab, xg, gap0, par, rk0, rk0, model, outk, rec, flags, fvals, cforce)
        stats[1] += 1
        err = 0.0
        for j in range(N_WHEELSETS):
            for s in range(2):
                rb = _RAIL0 + 6 * j + 3 * s
                for c in range(3):
                    d = -r3[j, s, c, 2]
                    for e in range(3):
                        d += gm[j, s, c, e] * outk[rb + e]
                    ad = abs(d) * (ROLL_LEVER if c == 2 else 1.0)
                    if ad > err:
                        err = ad
                    r3[j, s, c, 5] = d
        if err <= tol:
            break
        if it == RES_MAX_ITER - 1:
            stats[2] += 1
            break
        for j in range(N_WHEELSETS):
            for s in range(2):
                for c in range(3):
                    u = r3[j, s, c, 2]
                    d = r3[j, s, c, 5]
                    dd = d - r3[j, s, c, 3]
                    if it > 0 and dd != 0.0:
                        un = u - d * (u - r3[j, s, c, 4]) / dd
                    else:
                        un = u + d
                    r3[j, s, c, 4] = u
                    r3[j, s, c, 3] = d
                    r3[j, s, c, 2] = un
    for j in range(N_WHEELSETS):
        for s in range(2):
            for c in range(3):
                r3[j, s, c, 0] = outk[_RAIL0 + 6 * j + 3 * s + c]


@njit(cache=True)
def flexible_forces_nb(t, q, qt, tab, xg, gap0, par, rk, rc, rk0, model, out, rec, flags, fvals, cforce,
                       qk, qtk, outk, arr, ph, nvert, nmod, geo, omega2, dv0, dl0, dv1, dl1, rows, ab,
                       rv, ci, fl0, fv0, stats, rtol, rl, gm, r3, g2):
    """Generalised forces of the contact object on the flexible track (module notes).

    ``q, qt, out`` have ``N_ALL + nmod[0] + nmod[1]`` entries; ``qk, qtk, outk`` are scratch of ``N_ALL``;
    ``rk, rc`` the equivalent rails' supports, ``rk0`` zeros (passed as stiffness and damping to the kernel);
    ``rows`` scratch (N_WHEELSETS, 2, 3, n) of the mode values at the contacts, ``ab`` (N_WHEELSETS, 2) the blend
    weights used; ``dv0, dl0, dv1, dl1`` the vertical and lateral modal damping blocks of side 0 and 1; ``rv, ci``
    the residual flexibility of both sides (:meth:`FlexibleTrackModel.pack_residual`, all zero without the static
    correction), ``rl`` (2, n_elements, 6, 6) the lateral residual blocks (``lateral_static_correction``; (2, 0, 6,
    6) without); ``gm, r3, fl0, fv0, stats`` the scratch of :func:`_residual_solve` (the vertical and, with
    ``rl``, the lateral correction as one 3-component iteration), ``rtol`` its tolerance (1 value), ``g2`` scratch.

    Relaxed creepage (``par[P.RL] > 0``, ``track.creep_relaxation``): the coordinates after both sides' modes, one
    per wheelset and candidate (``j * nc + c``), have the relaxed lateral creepages as their velocities (unit mass:
    their generalised force is the creepage's rate, which the contact kernel returns in ``cforce[j, c, 5]``; their
    displacement, the creepage's time integral, enters nothing). [m]
    """
    na = qk.shape[0]
    latres = rl.shape[1] > 0
    rlx = par[_PRL] > 0.0
    nc = cforce.shape[1]
    orl = na + nmod[0] + nmod[1]
    if rlx:
        for j in range(N_WHEELSETS):
            for c in range(nc):
                cforce[j, c, 4] = qt[orl + j * nc + c]
    for i in range(na):
        qk[i] = q[i]
        qtk[i] = qt[i]
    zones = geo[3:7]
    any_res = False
    for j in range(N_WHEELSETS):
        x = track_x_nb(par, t, j)
        a, b = _blend_nb(x, zones)
        ab[j, 0] = a
        ab[j, 1] = b
        for s in range(2):
            rb = _RAIL0 + 6 * j + 3 * s
            for c in range(3):
                for e in range(3):
                    gm[j, s, c, e] = 0.0
            if b > 0.0:
                g = residual_nb(x, geo[0], geo[1], int(geo[2]), ph[s, 0], rv[s], ci[s])
                b2 = b * b
                gm[j, s, 1, 1] = b2 * g
                if g > 0.0:
                    any_res = True
                if latres:
                    residual_lateral_nb(x, geo[0], geo[1], int(geo[2]), ph[s, 1], rl[s], g2)
                    gm[j, s, 0, 0] = b2 * g2[0, 0]
                    gm[j, s, 0, 2] = b2 * g2[0, 1]
                    gm[j, s, 2, 0] = b2 * g2[1, 0]
                    gm[j, s, 2, 2] = b2 * g2[1, 1]
                    any_res = True
                off = na + (0 if s == 0 else nmod[0])
                u0, u1, u2, ud0, ud1, ud2 = _beam_at(x, s, arr, ph, nvert, nmod, geo, rows[j, s], q, qt, off)
                qk[rb] = a * q[rb] + b * u0
                qtk[rb] = a * qt[rb] + b * ud0
                qk[rb + 1] = a * q[rb + 1] + b * u1
                qtk[rb + 1] = a * qt[rb + 1] + b * ud1
                qk[rb + 2] = a * q[rb + 2] + b * u2
                qtk[rb + 2] = a * qt[rb + 2] + b * ud2
            for c in range(3):
                r3[j, s, c, 1] = qk[rb + c]
    if any_res:
        _residual_solve(t, qk, qtk, tab, xg, gap0, par, rk0, model, outk, rec, flags, fvals, cforce, gm, r3, fl0,
                        fv0, stats, rtol[0])
    else:
        contact_forces_nb(t, qk, qtk, tab, xg, gap0, par, rk0, rk0, model, outk, rec, flags, fvals, cforce)
    for i in range(na):
        out[i] = outk[i]
    for i in range(na, out.shape[0]):
        out[i] = 0.0
    for j in range(N_WHEELSETS):
        a = ab[j, 0]
        b = ab[j, 1]
        for s in range(2):
            rb = _RAIL0 + 6 * j + 3 * s
            f0 = outk[rb]
            f1 = outk[rb + 1]
            f2 = outk[rb + 2]
            for c in range(3):
                out[rb + c] = a * outk[rb + c] - (rk[s, c, 0] * q[rb] + rk[s, c, 1] * q[rb + 1] + rk[s, c, 2] * q[rb + 2]
                                                  + rc[s, c, 0] * qt[rb] + rc[s, c, 1] * qt[rb + 1]
                                                  + rc[s, c, 2] * qt[rb + 2])
            if b > 0.0:
                # b Phi(x)^T f; each mode set's rows are zero in the other directions (_beam_at); on slices, so
                # that the compiler vectorises the element-wise loops
                off = na + (0 if s == 0 else nmod[0])
                nv = nvert[s]
                n = nmod[s]
                ov = out[off: off + nv]
                rw = rows[j, s, 1, :nv]
                for k in range(nv):
                    ov[k] += b * (rw[k] * f1)
                ol = out[off + nv: off + n]
                r0 = rows[j, s, 0, nv:n]
                r2 = rows[j, s, 2, nv:n]
                for k in range(n - nv):
                    ol[k] += b * (r0[k] * f0 + r2[k] * f2)
    if rlx:
        for j in range(N_WHEELSETS):
            for c in range(nc):
                out[orl + j * nc + c] = cforce[j, c, 5]
    # modal stiffness and the damping blocks (vertical, lateral) of each side (BLAS through np.dot: 2.4x faster
    # than plain loops for these 45-75 blocks, measured; docs/dynamics.md 12.5)
    off = na
    for s in range(2):
        n = nmod[s]
        nv = nvert[s]
        fv = np.dot(dv0 if s == 0 else dv1, qt[off: off + nv])
        fl = np.dot(dl0 if s == 0 else dl1, qt[off + nv: off + n])
        om = omega2[s, :n]
        qs = q[off: off + n]
        os_ = out[off: off + n]
        for k in range(nv):
            os_[k] -= om[k] * qs[k] + fv[k]
        for k in range(n - nv):
            os_[nv + k] -= om[nv + k] * qs[nv + k] + fl[k]
        off += n


@structref.register
class _SplitArgsType(types.StructRef):
    """numba type of :class:`SplitArgs` (its fields typed by the arrays it is made of)."""

    def preprocess_fields(self, fields):
        return tuple((name, types.unliteral(typ)) for name, typ in fields)


class SplitArgs(structref.StructRefProxy):
    """Every array of one run's contact call as one numba object (:func:`flexible_forces_split_nb`).

    numba unboxes each argument of a call from Python: the 38 arguments of :func:`flexible_forces_nb` cost about
    3-5 us a call of the 42,700 a crossing makes, one of these about 0.7 us (docs/dynamics.md 12.5). The fields
    hold the arrays themselves (no copies): what the kernel writes into them (forces, record, flags, scratch) is
    seen from Python. Made by :meth:`FlexKernel.split_args`."""


#: Fields of :class:`SplitArgs`: the global indices of the contact object's coordinates, the modal block (first
#: global index, number of system coordinates), the gathered state, then the arguments of
#: :func:`flexible_forces_nb` after ``(t, q, qt)`` in its order.
SPLIT_FIELDS = ("ltg", "mod", "qb", "vb", "tab", "xg", "gap0", "par", "rk", "rc", "rk0", "model", "out", "rec",
                "flags", "fvals", "cforce", "qk", "qtk", "outk", "arr", "ph", "nvert", "nmod", "geo", "omega2", "dv0",
                "dl0", "dv1", "dl1", "rows", "ab", "rv", "ci", "fl0", "fv0", "stats", "rtol", "rl", "gm", "r3",
                "g2")
structref.define_proxy(SplitArgs, _SplitArgsType, SPLIT_FIELDS)


@njit(cache=True)
def _split_args_nb(ltg, mod, qb, vb, tab, xg, gap0, par, rk, rc, rk0, model, out, rec, flags, fvals, cforce, qk,
                   qtk, outk, arr, ph, nvert, nmod, geo, omega2, dv0, dl0, dv1, dl1, rows, ab, rv, ci, fl0, fv0,
                   stats, rtol, rl, gm, r3, g2):
    # made in a cached function: the proxy's own constructor is compiled afresh in every process
    return SplitArgs(ltg, mod, qb, vb, tab, xg, gap0, par, rk, rc, rk0, model, out, rec, flags, fvals, cforce, qk,
                     qtk, outk, arr, ph, nvert, nmod, geo, omega2, dv0, dl0, dv1, dl1, rows, ab, rv, ci, fl0,
                     fv0, stats, rtol, rl, gm, r3, g2)


@njit(cache=True)
def flexible_forces_split_nb(t, qs, vs, a):
    """:func:`flexible_forces_nb` for the modes as an object of their own (``assemble.MODAL_OBJECT``), from the
    system's coordinates ``qs`` and velocities ``vs`` (all ODE2 coordinates, Exudyn's current state: during an
    evaluation the stage's state, the same values as the lists Exudyn gives the user function, bit for bit):
    gathers the contact object's coordinates (``a.ltg``) and the modal block (from ``a.mod[0]``) into ``a.qb,
    a.vb`` and evaluates the kernel with the arrays of ``a`` (:class:`SplitArgs`); the forces are in ``a.out``.
    Does nothing (``a.out`` zero) unless ``qs`` has ``a.mod[1]`` entries (the system as assembled)."""
    out = a.out
    if qs.shape[0] != a.mod[1] or vs.shape[0] != a.mod[1]:
        for i in range(out.shape[0]):
            out[i] = 0.0
        return
    ltg = a.ltg
    qb = a.qb
    vb = a.vb
    na = ltg.shape[0]
    for i in range(na):
        qb[i] = qs[ltg[i]]
        vb[i] = vs[ltg[i]]
    i0 = a.mod[0]
    for k in range(qb.shape[0] - na):
        qb[na + k] = qs[i0 + k]
        vb[na + k] = vs[i0 + k]
    flexible_forces_nb(t, qb, vb, a.tab, a.xg, a.gap0, a.par, a.rk, a.rc, a.rk0, a.model, out, a.rec, a.flags,
                       a.fvals, a.cforce, a.qk, a.qtk, a.outk, a.arr, a.ph, a.nvert, a.nmod, a.geo, a.omega2, a.dv0,
                       a.dl0, a.dv1, a.dl1, a.rows, a.ab, a.rv, a.ci, a.fl0, a.fv0, a.stats, a.rtol, a.rl,
                       a.gm, a.r3, a.g2)


class FlexKernel:
    """Kernel data of a run on the flexible track (:func:`flexible_forces_nb`), with the reduced track."""

    def __init__(self, base: KernelData, track: FlexibleTrackModel):
        self.base = base
        self.track = track
        self.tab, self.xg, self.gap0 = base.tab, base.xg, base.gap0
        # the lumped model's parameters with the rail's roll rate in the creepages (track.roll_in_creepage)
        self.par = base.par.copy()
        self.par[P.RR] = 1.0 if track.track.roll_in_creepage else 0.0
        #: statics with the steady creepage (the static state is steady; the shim's kernel has no relaxation states)
        self.par_static = self.par.copy()
        #: relaxed lateral creepage (track.creep_relaxation): one state per wheelset and contact candidate
        self.n_relax = 0
        if track.track.creep_relaxation:
            self.par[P.RL] = base.par[P.V] / track.track.relaxation_length
            self.n_relax = base.cforce.shape[0] * base.cforce.shape[1]
        self.rk, self.rc, self.model, self.cforce = base.rk, base.rc, base.model, base.cforce
        if self.n_relax:
            # columns 4, 5: the relaxed creepage of each candidate and its rate (flexible_forces_nb)
            self.cforce = np.zeros(base.cforce.shape[:2] + (6,))
        self.rk0 = np.zeros_like(base.rk)
        self.arr, self.ph, self.nvert, self.nmod, self.geo = track.pack()
        n = int(self.nmod.max())
        self.omega2 = np.zeros((2, n))
        for s, side in enumerate(track.sides):
            self.omega2[s, :side.omega.size] = side.omega ** 2
        blocks = []
        for side in track.sides:
            nv = side.n_vertical
            blocks += [np.ascontiguousarray(side.damping[:nv, :nv]), np.ascontiguousarray(side.damping[nv:, nv:])]
        self.dv0, self.dl0, self.dv1, self.dl1 = blocks
        self.n_modes = int(self.nmod.sum())
        self.n_all = N_ALL + self.n_modes + self.n_relax
        self.qk = np.zeros(N_ALL)
        self.qtk = np.zeros(N_ALL)
        self.outk = np.zeros(N_ALL)
        self.rows = np.zeros((N_WHEELSETS, 2, 3, n))
        self.ab = np.zeros((N_WHEELSETS, 2))
        self.rv, self.ci = track.pack_residual()
        self.fl0 = np.zeros(4, dtype=np.int64)
        self.fv0 = np.zeros(2)
        self.stats = np.zeros(3, dtype=np.int64)
        #: tolerance of the static correction's iteration (``RES_TOL``; tighter for an implicit integrator, whose
        #: numerical Jacobian needs forces smooth in the state: :meth:`for_implicit`). [m]
        self.rtol = np.array([RES_TOL])
        self.rl = track.pack_residual_lateral()
        self.gm = np.zeros((N_WHEELSETS, 2, 3, 3))
        self.r3 = np.zeros((N_WHEELSETS, 2, 3, 6))
        self.g2 = np.zeros((2, 2))

    def for_implicit(self) -> "FlexKernel":
        """Tighten the static correction's tolerance to ``RES_TOL_IMPLICIT`` (Exudyn's generalised-alpha)."""
        self.rtol[0] = RES_TOL_IMPLICIT
        return self

    def residual(self, x: float) -> np.ndarray:
        """Residual flexibility ``b^2 g(x)`` of both sides at ``x`` (module notes, step 5). [m/N]"""
        a, b = _blend_nb(x, self.geo[3:7])
        g = [residual_nb(x, self.geo[0], self.geo[1], int(self.geo[2]), self.ph[s, 0], self.rv[s], self.ci[s])
             for s in range(2)]
        return b * b * np.array(g)

    def residual3(self, x: float) -> np.ndarray:
        """The residual flexibility ``b^2 G(x)`` (2, 3, 3) of both sides at ``x`` on the rail's (lateral, vertical,
        roll) at the contact (the lateral/roll block only with ``lateral_static_correction``). [m/N, 1/N, 1/(N m)]"""
        a, b = _blend_nb(x, self.geo[3:7])
        out = np.zeros((2, 3, 3))
        g2 = np.zeros((2, 2))
        for s in range(2):
            out[s, 1, 1] = residual_nb(x, self.geo[0], self.geo[1], int(self.geo[2]), self.ph[s, 0], self.rv[s],
                                       self.ci[s])
            residual_lateral_nb(x, self.geo[0], self.geo[1], int(self.geo[2]), self.ph[s, 1], self.rl[s], g2)
            out[s][np.ix_([0, 2], [0, 2])] = g2
        return b * b * out

    @property
    def iterations(self) -> dict:
        """Calls with the static correction, kernel evaluations in them, calls that ended at ``RES_MAX_ITER``."""
        c, e, m = (int(v) for v in self.stats)
        return {"calls": c, "kernel_evaluations": e, "per_call": e / c if c else 0.0, "at_max_iter": m}

    def args(self):
        """Arguments of :func:`flexible_forces_nb` after ``(t, q, qt)`` up to ``out`` (exclusive) and after it."""
        return ((self.tab, self.xg, self.gap0, self.par, self.rk, self.rc, self.rk0, self.model),
                (self.cforce, self.qk, self.qtk, self.outk, self.arr, self.ph, self.nvert, self.nmod, self.geo,
                 self.omega2, self.dv0, self.dl0, self.dv1, self.dl1, self.rows, self.ab, self.rv, self.ci,
                 self.fl0, self.fv0, self.stats, self.rtol, self.rl, self.gm, self.r3, self.g2))

    def split_args(self, ltg: np.ndarray, mod: np.ndarray, out: np.ndarray, rec: np.ndarray, flags: np.ndarray,
                   fvals: np.ndarray) -> SplitArgs:
        """The arguments of :func:`flexible_forces_split_nb` for one model: ``ltg`` (int64, ``N_ALL``) and ``mod``
        (int64, 2) are filled in place once the system is assembled; ``out`` (``n_all``) receives the forces,
        ``rec, flags, fvals`` as in :func:`flexible_forces_nb`."""
        a1, a2 = self.args()
        return _split_args_nb(ltg, mod, np.zeros(self.n_all), np.zeros(self.n_all), *a1, out, rec, flags, fvals, *a2)

    def evaluate(self, t, q, qt, rec=None, flags=None, fvals=None) -> np.ndarray:
        """Generalised forces for one state (outside the solver). [N, N m]"""
        out = np.zeros(self.n_all)
        rec = np.zeros((0, body_record_columns() + 15)) if rec is None else rec
        flags = np.zeros(4, dtype=np.int64) if flags is None else flags
        fvals = np.zeros(2) if fvals is None else fvals
        a1, a2 = self.args()
        flexible_forces_nb(float(t), np.ascontiguousarray(q, dtype=float), np.ascontiguousarray(qt, dtype=float),
                           *a1, out, rec, flags, fvals, *a2)
        return out


class _StaticShim:
    """The contact subsystem for :func:`frogmbs.model.statics.static_state` on the flexible track: the rail
    coordinates are the rail displacements at the contacts, tied to the contact forces by the static compliance
    ``G`` of the equivalent rails and the beam's kept modes (module notes of :mod:`frogmbs.model.track`)."""

    def __init__(self, fk: FlexKernel, t: float = 0.0):
        self.fk = fk
        self.tab, self.xg, self.par = fk.tab, fk.xg, fk.par
        b = fk.base
        self.b = b
        xs = [track_x_nb(fk.par, float(t), j) for j in range(N_WHEELSETS)]
        n = int(fk.nmod.max())
        rows = np.zeros((N_WHEELSETS, 2, 3, n))
        ab = np.zeros((N_WHEELSETS, 2))
        for j in range(N_WHEELSETS):
            x = xs[j]
            ab[j] = _blend_nb(x, fk.geo[3:7])
            for s in range(2):
                if ab[j, 1] > 0.0:
                    _rows_at(x, s, fk.arr, fk.ph, fk.nvert, fk.nmod, fk.geo, rows[j, s])
        self.rows, self.ab = rows, ab
        G = np.zeros((3 * 2 * N_WHEELSETS, 3 * 2 * N_WHEELSETS))
        kinv = [np.linalg.inv(fk.rk[s]) for s in range(2)]
        inv_w2 = np.zeros_like(fk.omega2)
        inv_w2[fk.omega2 > 0] = 1.0 / fk.omega2[fk.omega2 > 0]
        self.gres = np.array([fk.residual(xs[j]) for j in range(N_WHEELSETS)])
        self.gres3 = np.array([fk.residual3(xs[j]) for j in range(N_WHEELSETS)])
        self.latres = fk.rl.shape[1] > 0
        for j in range(N_WHEELSETS):
            for s in range(2):
                i0 = 6 * j + 3 * s
                G[i0:i0 + 3, i0:i0 + 3] += ab[j, 0] ** 2 * kinv[s]
                if self.latres:
                    G[i0:i0 + 3, i0:i0 + 3] += self.gres3[j, s]  # static correction, lateral too (step 5)
                else:
                    G[i0 + 1, i0 + 1] += self.gres[j, s]  # static correction (module notes, step 5)
                for jj in range(N_WHEELSETS):
                    i1 = 6 * jj + 3 * s
                    G[i0:i0 + 3, i1:i1 + 3] += ab[j, 1] * ab[jj, 1] * (rows[j, s] * inv_w2[s]) @ rows[jj, s].T
        self.G = G
        self.Ginv = np.linalg.inv(G)
        self.kinv = kinv
        self.inv_w2 = inv_w2

    def contact_only(self, t, q, qt):
        out = np.zeros(N_ALL)
        b = self.b
        contact_forces_nb(float(t), np.ascontiguousarray(q, dtype=float), np.ascontiguousarray(qt, dtype=float),
                          b.tab, b.xg, b.gap0, self.fk.par_static, self.fk.rk0, self.fk.rk0, b.model, out,
                          np.zeros((0, body_record_columns() + 15)), np.zeros(4, dtype=np.int64), np.zeros(2),
                          b.cforce)
        return out

    def evaluate(self, t, q, qt):
        out = self.contact_only(t, q, qt)
        u = q[_RAIL0:_RAIL0 + 24]
        out[_RAIL0:_RAIL0 + 24] -= self.Ginv @ u
        return out

    def stiffness(self, s: int) -> float:
        return 1.0 / self.G[6 * 0 + 3 * s + 1, 6 * 0 + 3 * s + 1]


def flexible_static_state(fk: FlexKernel, wheel_load: float, body_heights, **kwargs):
    """Static state on the flexible track: the lumped statics with the rail compliance ``G``, then the equivalent
    rails' and the modes' share of the rail deflection. Returns ``q0, v0`` of length ``fk.n_all`` and info.
    ``kwargs`` (lateral offsets, yaw) go to :func:`frogmbs.model.statics.static_state`."""
    from .statics import static_state

    shim = _StaticShim(fk)
    q, v, info = static_state(shim, wheel_load, (shim.stiffness(0), shim.stiffness(1)), body_heights, **kwargs)
    F = shim.contact_only(0.0, q, v)[_RAIL0:_RAIL0 + 24]
    q0 = np.zeros(fk.n_all)
    v0 = np.zeros(fk.n_all)
    q0[:N_ALL] = q
    v0[:N_ALL] = v
    for j in range(N_WHEELSETS):
        a, b = shim.ab[j]
        for s in range(2):
            i0 = 6 * j + 3 * s
            f = F[i0:i0 + 3]
            q0[_RAIL0 + i0:_RAIL0 + i0 + 3] = a * (shim.kinv[s] @ f)
            if b > 0.0:
                off = N_ALL + (0 if s == 0 else int(fk.nmod[0]))
                n = int(fk.nmod[s])
                q0[off:off + n] += b * shim.inv_w2[s, :n] * (shim.rows[j, s, :, :n].T @ f)
            fk.r3[j, s, :, 0] = f  # the static correction's first iterate
    info["flexible_static_rail_mismatch_m"] = float(_check(fk, shim, q0, q, F))
    if fk.n_relax:
        # the relaxed creepages start at the kinematic ones of the static state (their rate with them at zero)
        i0 = N_ALL + fk.n_modes
        v0[i0:] = 0.0
        out = fk.evaluate(0.0, q0, v0)
        v0[i0:] = out[i0:] / fk.par[P.RL]
        fk.r3[:, :, :, 0] = 0.0
        for j in range(N_WHEELSETS):
            for s in range(2):
                fk.r3[j, s, :, 0] = F[6 * j + 3 * s: 6 * j + 3 * s + 3]
    return q0, v0, info


def _check(fk, shim, q0, q_static, F) -> float:
    """Largest difference between the rail displacement at the contacts rebuilt from q0 (and the static
    correction with the static forces ``F``) and the statics' one. [m]"""
    err = 0.0
    for j in range(N_WHEELSETS):
        a, b = shim.ab[j]
        for s in range(2):
            rb = _RAIL0 + 6 * j + 3 * s
            off = N_ALL + (0 if s == 0 else int(fk.nmod[0]))
            n = int(fk.nmod[s])
            u = a * q0[rb:rb + 3] + b * (shim.rows[j, s, :, :n] @ q0[off:off + n])
            if shim.latres:
                u += shim.gres3[j, s] @ F[6 * j + 3 * s: 6 * j + 3 * s + 3]
            else:
                u[1] += shim.gres[j, s] * F[6 * j + 3 * s + 1]
            err = max(err, float(np.max(np.abs(u - q_static[rb:rb + 3]))))
    return err

