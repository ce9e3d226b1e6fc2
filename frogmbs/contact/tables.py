"""Contact tables for the dynamics: per-candidate contact quantities over (x, y).

A :class:`ContactTable` holds, for one frog design, everything the wheel/rail force kernel needs at any wheel
position, as plain numpy arrays (it pickles small and crosses process boundaries cheaply).

How the dynamics use it (see ``docs/conventions.md`` for frames and signs): for a wheel on side ``s`` at
longitudinal position ``x`` and lateral shift ``y_rel = y_wheelset - y_rail[s]`` (relative to the rail under it),
interpolate bilinearly in ``(x, y_rel)`` and, for every candidate ``c`` of that side,

- vertical penetration ``delta_z = dz[c] - (z_wheel_centre - z_rail[s])`` where ``z_wheel_centre`` [m] is the
  vertical displacement of that wheel's centre from its nominal height (``z_ws + sin(phi) * b`` with ``b`` the
  lateral position of the wheel's tape circle relative to the wheelset centre);
- normal penetration ``delta_n = delta_z * cos(angle[c])``; the normal force is ``N = k * delta_n**1.5`` for
  ``delta_n > 0``, with ``k = k_hertz[c]`` (Hertz) or, for the strip normal model, ``k`` interpolated linearly in
  ``ln delta_n`` between the equivalent constants ``k_levels[:, c]`` (:mod:`frogmbs.contact.normal`);
- contact ellipse semi-axes ``a = a1[c] * N**(1/3)`` (rolling direction), ``b = b1[c] * N**(1/3)``;
- Kalker's linear creep coefficients ``c11, c22, c23`` [-] belong to the ellipse ratio of that entry.

Absent candidates (the rail part has no material under that wheel zone) have ``dz = ABSENT_DZ`` and
``k_hertz = 0``; their other fields hold finite placeholder values and must not be used. A table corner that is
absent contributes no force through bilinear interpolation because its ``k_hertz`` is 0.

Because each rail part (wing, nose, stock) and wheel zone (tread, flange) is a separate candidate with its own
penetration, the wing-to-nose transfer is two simultaneous contacts, never an average.
"""

from __future__ import annotations

import hashlib
import threading
import time as _time
from collections import OrderedDict
from dataclasses import dataclass, field

import numpy as np

__all__ = ["CANDIDATES", "CANDIDATE_SIDE", "ContactTable", "build_contact_table"]

#: Contact candidates (rail part, wheel zone) in table order.
CANDIDATES: tuple[str, ...] = (
    "stock_tread",
    "stock_flange",
    "wing_tread",
    "wing_flange",
    "nose_tread",
    "nose_flange",
)
#: Side of each candidate: 0 = stock-rail side, 1 = frog side.
CANDIDATE_SIDE: np.ndarray = np.array([0, 0, 1, 1, 1, 1], dtype=np.int64)

#: Value of ``dz`` for a candidate that does not exist at a table entry (part absent): far below any contact. [m]
ABSENT_DZ = -0.05
_ABSENT = -1.0  # "no material" in sampled rail surfaces (frogmbs.contact.search.ABSENT_Z)


@dataclass(frozen=True)
class ContactTable:
    """Tabulated wheel/rail contact geometry of one frog design.

    Array shapes: ``(nx,)`` for ``x``, ``(ny,)`` for ``y``, ``(nc, nx, ny)`` for per-candidate quantities with
    ``nc = len(CANDIDATES)``, ``(nx, ny)`` for the rigid-wheelset solution.
    """

    x: np.ndarray
    """Longitudinal positions from the theoretical point, strictly increasing; the first and last are plain track. [m]"""
    y: np.ndarray
    """Wheelset lateral shifts relative to the rails, uniform, increasing. [m]"""
    dz: np.ndarray
    """Vertical displacement of the wheel centre at which the candidate just touches (rigid), relative to the
    nominal wheel-centre height; ``ABSENT_DZ`` where the candidate does not exist (any value below
    ``ABSENT_DZ / 2`` means absent). [m]"""
    lat: np.ndarray
    """Lateral position of the contact point relative to the wheelset centre, track frame. [m]"""
    zc: np.ndarray
    """Vertical position of the contact point on the rail, track frame (rail at rest). [m]"""
    angle: np.ndarray
    """Signed contact angle: wheel normal is (sin(angle), cos(angle)) in track (y, z). [rad]"""
    radius: np.ndarray
    """Rolling radius of the wheel at the contact point. [m]"""
    k_hertz: np.ndarray
    """Hertz constant: normal force N = k_hertz * delta_n**1.5 (strip model: the equivalent constant at the
    reference approach ``DELTA_LEVELS[REF_LEVEL]``; the force law is ``k_levels``). [N/m^1.5]"""
    a1: np.ndarray
    """Semi-axis of the contact ellipse along the rolling direction per N**(1/3): a = a1 * N**(1/3). [m/N^(1/3)]"""
    b1: np.ndarray
    """Lateral semi-axis of the contact ellipse per N**(1/3): b = b1 * N**(1/3). [m/N^(1/3)]"""
    c11: np.ndarray
    """Kalker's longitudinal creep coefficient for the ellipse ratio of the entry. [-]"""
    c22: np.ndarray
    """Kalker's lateral creep coefficient. [-]"""
    c23: np.ndarray
    """Kalker's spin-lateral creep coefficient. [-]"""
    z_rigid: np.ndarray
    """Rigid-wheelset vertical displacement of the wheelset centre (both wheels touching). [m]"""
    roll_rigid: np.ndarray
    """Rigid-wheelset roll angle. [rad]"""
    check_gap0: np.ndarray
    """Lateral gap between the stock-side wheel back and the check-rail face at zero lateral shift, shape (nx,);
    the gap at shift y is ``check_gap0 - y``; +inf where there is no check rail. [m]"""
    nominal_radius: float
    """Nominal rolling radius of the wheel at the tape circle. [m]"""
    wheel_offset: float
    """Lateral distance of each tape circle from the wheelset centre (flange_back/2 + tape offset). [m]"""
    flange_back: float = float("nan")
    """Wheelset back-to-back distance (the lever of the check-rail force is flange_back/2). [m]"""
    meta: dict = field(default_factory=dict)
    """Provenance: frog design values, profiles, build time. Not used by the dynamics."""
    k_levels: np.ndarray | None = None
    """Normal-force law of a non-Hertzian model, shape ``(len(DELTA_LEVELS), nc, nx, ny)``: equivalent constants
    ``k_l = N(delta_l) / delta_l**1.5`` at the normal approaches :data:`frogmbs.contact.normal.DELTA_LEVELS`
    (the dynamics interpolate ``k`` linearly in ``ln delta``, constant beyond the levels). ``None``: Hertz,
    every level is ``k_hertz``. [N/m^1.5]"""
    patch_area: np.ndarray | None = None
    """Contact-patch area at the reference approach (strip model only; NaN where absent). [m^2]"""
    p_max: np.ndarray | None = None
    """Maximum contact pressure at the reference approach (strip model only; NaN where absent). [Pa]"""

    @property
    def normal_model(self) -> str:
        """Normal contact model the table was built with ("hertz", "strip", "strip_halfspace" or "kik_piotrowski")."""
        return str(self.meta.get("normal_model", "hertz"))
    u_wheel: np.ndarray | None = None
    """Wheel-profile coordinate of each candidate's contact point, from the tape circle, positive towards the field
    side (``WheelProfile.u``), shape (nc, nx, ny); 0 where absent. Not used by the force law. [m]"""
    wheel_field_edge_u: float = float("nan")
    """Field-side end of the wheel's running surface (start of the outer chamfer), ``WheelProfile.field_edge_u``. [m]"""

    @property
    def candidates(self) -> tuple[str, ...]:
        return CANDIDATES


# ---------------------------------------------------------------------------------------------------- builder
def build_contact_table(
    crossing,
    pair,
    *,
    y_max: float = 0.015,
    dy: float = 0.001,
    dx: float = 0.010,
    dx_far: float = 0.050,
    dx_fine: float = 0.002,
    du_rail: float = 2e-4,
    du_wheel: float = 5e-4,
    n_iter: int = 12,
    refine: bool = True,
    wheel_filter: bool = True,
    normal_model: str = "hertz",
) -> ContactTable:
    """Build the contact table of one crossing for one wheel/rail pair.

    Parameters
    ----------
    crossing : FrogGeometry or SliceCrossing
        Frog-side geometry providing ``sections(x, u)``, ``x_start``, ``x_plain(reach)`` and
        ``check_flangeway(x)``.
    pair : WheelRailPair
        Wheel and rail profiles with the wheelset/track dimensions and material.
    y_max, dy : float
        Lateral-shift range ``[-y_max, y_max]`` and step. [m]
    dx, dx_far, dx_fine : float
        Longitudinal step over the frog from the throat to the last key section, beyond it, and around contact
        jumps (wing-to-nose transfer, tread-to-flange). [m]
    du_rail, du_wheel : float
        Lateral sampling of the rail surfaces and of the wheel profile. [m]
    n_iter : int
        Maximum roll iterations of the rigid-wheelset solution. [-]
    refine : bool
        Add ``dx_fine`` rows around every contact jump.
    wheel_filter : bool
        Apply the wheel's longitudinal curvature to every candidate
        (:func:`frogmbs.contact.search.apply_wheel_circle_envelope`): a
        rail part that rises abruptly along x (the nose point) is met by the wheel's circumference ahead of the
        axle, not as a vertical step under it.
    normal_model : str
        "hertz" (Hertz constants of the deepest point, :mod:`frogmbs.contact.hertz`) or "strip" (the
        non-Hertzian strip method over the whole gap of every candidate, :mod:`frogmbs.contact.normal`: its force
        law fills ``k_levels``, its load centroid the contact position and angle, its equivalent ellipse
        ``a1, b1``) or "strip_halfspace" (the same with the force corrected for the gap's shape from the exact
        half-space solution: ridges, edges, flat gaps; docs/contact.md) or "kik_piotrowski" (the strip patch with
        Kik & Piotrowski's load condition and the centre-line closure, :mod:`frogmbs.contact.kik_piotrowski`; a
        candidate whose closure does not converge raises :class:`~frogmbs.errors.ContactError` naming it).
    """
    from ..contact.hertz import hertz_constants, wheel_longitudinal_curvature
    from ..contact.creep import kalker_coefficients
    from ..contact.normal import check_normal_model

    check_normal_model(normal_model, "normal_model")
    strip = normal_model in ("strip", "strip_halfspace", "kik_piotrowski")

    t0 = _time.perf_counter()
    tr = pair.track
    reach = contact_reach(pair, y_max, du_wheel)
    x_key_end = crossing.x_key_end
    x_plain = crossing.x_plain(reach)
    x0 = crossing.x_start
    xs = np.concatenate((
        [x0 - 0.6, x0 - 0.3],
        np.arange(x0 - 0.1, x_key_end + 0.1 + 1e-9, dx),
        np.arange(x_key_end + 0.1 + dx_far, x_plain + 1e-9, dx_far),
        [x_plain + 0.05, x_plain + 0.3],
        np.asarray(getattr(crossing, "x_features", lambda: [])(), dtype=float),
    ))
    xs = np.unique(np.round(xs, 9))
    ys = np.round(np.arange(-y_max, y_max + 0.5 * dy, dy), 9)

    strip_data = []  # per run(): strip forces (levels, part, zone, x, y) and patch data (10, part, zone, x, y)

    context = _row_context(pair, ys, du_rail=du_rail, du_wheel=du_wheel, n_iter=n_iter, reach=reach,
                           normal_model=normal_model,
                           **({"stock_roll": (float(STOCK_ROLL_STEP), int(STOCK_ROLL_REFINE),
                                              sorted(STOCK_ROLL_ACCEPT.items()))}
                              if normal_model == "kik_piotrowski" else {}))

    def solve(xrows, surf):
        r = solve_sections(crossing, pair, xrows, ys, du_rail=du_rail, du_wheel=du_wheel, n_iter=n_iter,
                           reach=reach, surf=surf)
        if not strip:
            return r, None
        return r, _strip_sections(pair, ys, r[8], r[0], surf, du_rail=du_rail, du_wheel=du_wheel, reach=reach,
                                  shape_correction=normal_model == "strip_halfspace",
                                  kik_piotrowski=normal_model == "kik_piotrowski")

    def run(xrows):
        r, sd = _solve_rows_cached(solve, crossing, pair, np.asarray(xrows, dtype=float),
                                   np.arange(-0.08, reach + 0.01, du_rail), context)
        if strip:
            strip_data.append(sd)
        return r

    res = run(xs)
    if refine:
        extra = _jump_rows(xs, res[0], dx_fine)
        extra = extra[~np.isin(extra, xs)]  # a jump row may coincide with a feature row: x stays strictly increasing
        if extra.size:
            res2 = run(extra)
            xs_all = np.concatenate((xs, extra))
            order = np.argsort(xs_all, kind="stable")
            xs = xs_all[order]
            res = tuple(np.concatenate((a, b), axis=-2)[..., order, :] for a, b in zip(res[:7], res2[:7])) + tuple(
                np.concatenate((a, b), axis=0)[order] for a, b in zip(res[7:], res2[7:]))
            if strip:
                strip_data = [tuple(np.concatenate((a, b), axis=-2)[..., order, :]
                                    for a, b in zip(strip_data[0], strip_data[1]))]
    dz6, lat, zc, ang, rad, cw, cr, z_rigid, roll_rigid = res
    # (part, zone) -> candidate order of CANDIDATES
    def cand(arr):  # (part, zone, nx, ny) -> (candidate, nx, ny), candidate = 2 * part + zone
        return arr.reshape((len(CANDIDATES),) + arr.shape[2:])

    dz = cand(dz6)
    absent = dz < -0.5
    dz = np.where(absent, ABSENT_DZ, dz)
    lat, zc, ang, rad, cw, cr = (cand(a) for a in (lat, zc, ang, rad, cw, cr))
    if strip:
        s_force, s_ref = strip_data[0]
        if normal_model == "kik_piotrowski":
            _check_closure(s_ref[9], xs, ys)
        nl = s_force.shape[0]
        sforce = s_force.reshape((nl, len(CANDIDATES)) + s_force.shape[3:])
        sref = s_ref.reshape((s_ref.shape[0], len(CANDIDATES)) + s_ref.shape[3:])
        extra_fields = [sforce[i] for i in range(nl)] + [sref[i] for i in range(9)]
        # touch height of the deepest sampled point: the reference of the strip's gap and penetration
        dz = np.where(absent | ~np.isfinite(sref[8]), dz, sref[8])
    else:
        extra_fields = []
    from .search import apply_wheel_circle_envelope, wheel_coordinate

    # wheel-profile coordinate of the (rigid, deepest) contact point of every candidate
    uwc = wheel_coordinate(lat, rad, roll_rigid, CANDIDATE_SIDE, pair.wheel_offset)
    if wheel_filter:
        ne = len(extra_fields)
        dz, moved, absent = apply_wheel_circle_envelope(
            xs, dz, np.where(absent, tr.nominal_radius, rad), (lat, zc, ang, rad, cw, cr, *extra_fields, uwc),
            ABSENT_DZ)
        lat, zc, ang, rad, cw, cr = moved[:6]
        extra_fields = list(moved[6:6 + ne])
        uwc = moved[6 + ne]
    uwc = np.where(absent, 0.0, uwc)
    r0 = tr.nominal_radius
    rad = np.where(absent, r0, rad)
    # wheel longitudinal curvature in the contact plane: cos(angle)/r (Meusnier's theorem)
    k, a1, b1 = hertz_constants(wheel_longitudinal_curvature(rad, ang), cw, cr, young=tr.young, poisson=tr.poisson)
    k = np.where(absent, 0.0, k)
    k_levels = patch_area = p_max = None
    if strip:
        from ..contact.normal import DELTA_LEVELS, REF_LEVEL

        nl = DELTA_LEVELS.size
        f_lev = np.stack(extra_fields[:nl])
        c_lat, c_zc, c_ang, c_rad, area, pmax, a_eq, b_eq, touch = extra_fields[nl:]
        ok = ~absent & (f_lev[REF_LEVEL] > 0) & np.isfinite(c_lat)
        # entries not evaluated (far below their side's contact, see _strip_sections) keep Hertz's constant
        k_levels = np.where(ok[None], f_lev / DELTA_LEVELS[:, None, None, None] ** 1.5, k[None])
        if normal_model == "kik_piotrowski":
            # a zone's share of a patch across the tread/flange split may be 0 at some of its levels (the patch
            # has not reached its segments yet): that is its force law, not an entry left out
            ev = ~absent & np.isfinite(touch)
            k_levels = np.where(ev[None], f_lev / DELTA_LEVELS[:, None, None, None] ** 1.5, k_levels)
        k = k_levels[REF_LEVEL].copy()
        # contact position and angle: load centroid of the patch (continuous where the deepest point jumps)
        lat, zc, ang, rad = (np.where(ok, cv, hv) for cv, hv in ((c_lat, lat), (c_zc, zc), (c_ang, ang),
                                                                 (c_rad, rad)))
        n13 = np.cbrt(np.where(ok, f_lev[REF_LEVEL], 1.0))
        a1 = np.where(ok, a_eq / n13, a1)
        b1 = np.where(ok, b_eq / n13, b1)
        patch_area = np.where(ok, area, np.nan)
        p_max = np.where(ok, pmax, np.nan)
    c11, c22, c23 = kalker_coefficients(a1 / b1, tr.poisson)
    fc = crossing.check_flangeway(xs)
    check_gap0 = 0.5 * tr.flange_back - (0.5 * tr.gauge - fc)
    meta = {
        "crossing": getattr(crossing, "describe", lambda: {})(),
        "wheel": pair.wheel.name,
        "rail": pair.rail.name,
        "tread_flange_split_u": _split_u(pair, du_wheel),
        "normal_model": normal_model,
        "build_time_s": _time.perf_counter() - t0,
    }
    return ContactTable(
        x=xs, y=ys, dz=dz, lat=lat, zc=zc, angle=ang, radius=rad, k_hertz=k, a1=a1, b1=b1, c11=c11, c22=c22,
        c23=c23, z_rigid=z_rigid, roll_rigid=roll_rigid, check_gap0=check_gap0, nominal_radius=r0,
        wheel_offset=pair.wheel_offset, flange_back=tr.flange_back, meta=meta, k_levels=k_levels,
        patch_area=patch_area, p_max=p_max, u_wheel=uwc, wheel_field_edge_u=float(pair.wheel.field_edge_u),
    )


#: Per-process cache of the contact solution of table rows (:func:`_solve_rows_cached`), least recently used rows
#: dropped beyond this many bytes (a row of the default table holds 32 kB; 32 MB keep about 1000 rows, three
#: tables). 0 switches the cache off. [byte]
ROW_CACHE_BYTES = 32_000_000
_ROW_CACHE: "OrderedDict[bytes, np.ndarray]" = OrderedDict()
_ROW_CACHE_SIZE = [0]
_ROW_CACHE_LOCK = threading.Lock()  # threads of one process (a Dask worker's) share the cache


def clear_row_cache() -> None:
    """Empty the per-process row cache of :func:`build_contact_table`."""
    with _ROW_CACHE_LOCK:
        _ROW_CACHE.clear()
        _ROW_CACHE_SIZE[0] = 0


def _row_context(pair, ys, **settings) -> bytes:
    """Digest of everything besides a row's rail surfaces that the rigid solution and the strip method of that row
    depend on: the wheel profile as sampled, the wheelset and track dimensions, the elastic constants, the lateral
    shifts and the builder's settings (the normal model among them)."""
    tr = pair.track
    h = hashlib.blake2b(digest_size=20)
    for a in pair.wheel_arrays(settings["du_wheel"]):
        h.update(np.ascontiguousarray(a, dtype=float).tobytes())
    h.update(np.ascontiguousarray(ys, dtype=float).tobytes())
    h.update(repr((float(pair.wheel_offset), float(tr.nominal_radius), float(tr.gauge), float(tr.young),
                   float(tr.poisson), sorted((k, repr(v)) for k, v in settings.items()))).encode())
    return h.digest()


def _solve_rows_cached(solve, crossing, pair, xrows: np.ndarray, u: np.ndarray, context: bytes):
    """``solve(xrows, surf)`` (the rigid solution of :func:`solve_sections` and the strip data of
    :func:`_strip_sections` or None, on the surfaces ``surf`` of :func:`_part_surfaces` on the grid ``u``)
    computed only for the rows that were not solved before.

    Both kernels treat every table row on its own: a row's results are a function of its three rail-part surfaces
    and of ``context`` (:func:`_row_context`) alone, never of its x or of the other rows. So a row whose surfaces
    are bit-equal to one already solved, in this table (plain track before the throat) or in an earlier one of the
    process (an optimisation changes the wing lifts or the nose heights, and every row outside the changed key
    sections is the same for every design), takes the stored results: bit-equal to solving it again. A row's key
    is the digest of ``context``, of the stock rail as sampled and of the crossing's ``section_keys`` (what the
    row's frog-side surfaces are made from, :meth:`frogmbs.geometry.frog.FrogGeometry.section_keys`), or of the
    sampled surfaces themselves for a crossing without it (measured slices). The cache keeps
    :data:`ROW_CACHE_BYTES` (0: rows are shared within one call only)."""
    nx = xrows.size
    stock = np.ascontiguousarray(pair.rail_top(u), dtype=float)
    head = hashlib.blake2b(stock, digest_size=20, key=context).digest()
    surf = None
    section_keys = getattr(crossing, "section_keys", None)
    if section_keys is not None:
        keys = [hashlib.blake2b(k, digest_size=20, key=head).digest() for k in section_keys(xrows, u)]
    else:
        surf = _part_surfaces(crossing, pair, xrows, u)
        rows = np.ascontiguousarray(np.moveaxis(surf, 1, 0))  # (nx, parts, nu)
        keys = [hashlib.blake2b(rows[j], digest_size=20, key=head).digest() for j in range(nx)]
    limit = ROW_CACHE_BYTES
    found = {}  # key -> (packed row, field shapes without the row axis)
    todo = []
    with _ROW_CACHE_LOCK:
        for j, k in enumerate(keys):
            if k in found:
                continue
            hit = _ROW_CACHE.get(k) if limit > 0 else None
            found[k] = hit
            if hit is None:
                todo.append(j)
    if todo:
        idx = np.asarray(todo)
        sub = _part_surfaces(crossing, pair, xrows[idx], u) if surf is None else np.ascontiguousarray(surf[:, idx])
        r, sd = solve(xrows[idx], sub)
        fields = list(r) + ([] if sd is None else list(sd))
        shapes = tuple(a.shape[:-2] + a.shape[-1:] for a in fields)
        packed = np.concatenate([np.moveaxis(a, -2, 0).reshape(idx.size, -1) for a in fields], axis=1)
        for i, j in enumerate(todo):
            found[keys[j]] = (packed[i].copy(), shapes)  # a copy: a view would keep the whole block alive
    if limit > 0:
        with _ROW_CACHE_LOCK:
            for k in keys:
                if k in _ROW_CACHE:
                    _ROW_CACHE.move_to_end(k)
                else:
                    _ROW_CACHE[k] = found[k]
                    _ROW_CACHE_SIZE[0] += found[k][0].nbytes
            while _ROW_CACHE_SIZE[0] > limit and _ROW_CACHE:
                _ROW_CACHE_SIZE[0] -= _ROW_CACHE.popitem(last=False)[1][0].nbytes
    shapes = found[keys[0]][1]
    table = np.stack([found[k][0] for k in keys])  # (nx, packed row)
    out, off = [], 0
    for shp in shapes:
        n = int(np.prod(shp))
        out.append(np.ascontiguousarray(np.moveaxis(table[:, off:off + n].reshape((nx,) + shp), 0, -2)))
        off += n
    n_solve = 9  # dz, lat, zc, angle, radius, curv_wheel, curv_rail, z_rigid, roll_rigid
    return tuple(out[:n_solve]), (tuple(out[n_solve:]) if len(out) > n_solve else None)


#: Per-process memo of the ``"kik_piotrowski"`` candidates (:func:`frogmbs.contact.normal.normal_grid_memo`): a
#: candidate whose sampled gap is bit-equal to one solved before, in this table or an earlier one, takes the stored
#: solution (the row cache above reuses whole rows only; a row that a design changes still holds candidates whose
#: gap it does not change: the nose's where a wing design moves only the wing, the stock rail's where the frog side's
#: contact and so the wheelset's roll stay). Entries of one generation (14 numbers and a 16-byte key each, about
#: 16 MB for 100,000); when one is full the next starts and the one before is dropped (the previous generation is
#: still looked up, and its hits move into the new one). 0 switches the memo off. [-]
CAND_MEMO_ENTRIES = 100_000
#: Hits in the new and the previous generation, and solves, since the process started (or the memo was cleared).
CAND_MEMO_STATS = np.zeros(3, dtype=np.int64)
_CAND_MEMO: list = []  # [memo, store, used, memo_old, store_old]
_CAND_MEMO_LOCK = threading.Lock()


def clear_candidate_memo() -> None:
    """Empty the per-process candidate memo of the ``"kik_piotrowski"`` tables (and its statistics)."""
    with _CAND_MEMO_LOCK:
        _CAND_MEMO.clear()
        CAND_MEMO_STATS[:] = 0


def _cand_memo(n_new: int, n_levels: int):
    """The memo's containers for a kernel call that may add ``n_new`` entries: a new generation is started first if
    the current one has not that many rows free. Call under ``_CAND_MEMO_LOCK``."""
    from numba.typed import Dict

    from .normal import _MEMO_KEY, _MEMO_VAL

    cap = int(CAND_MEMO_ENTRIES)
    width = n_levels + 9  # forces, 8 patch data, status
    if cap <= 0:
        empty = Dict.empty(_MEMO_KEY, _MEMO_VAL)
        st = np.empty((1, width))
        return False, empty, st, np.zeros(1, dtype=np.int64), empty, st
    cap = max(cap, n_new)
    if not _CAND_MEMO or _CAND_MEMO[1].shape[1] != width:
        _CAND_MEMO[:] = [Dict.empty(_MEMO_KEY, _MEMO_VAL), np.empty((cap, width)), np.zeros(1, dtype=np.int64),
                         Dict.empty(_MEMO_KEY, _MEMO_VAL), np.empty((1, width))]
    elif _CAND_MEMO[2][0] + n_new > _CAND_MEMO[1].shape[0]:
        _CAND_MEMO[3], _CAND_MEMO[4] = _CAND_MEMO[0], _CAND_MEMO[1]
        _CAND_MEMO[0], _CAND_MEMO[1] = Dict.empty(_MEMO_KEY, _MEMO_VAL), np.empty((cap, width))
        _CAND_MEMO[2][0] = 0
    return (True, *_CAND_MEMO)


#: Roll steps of the stock rail's nodes for ``"kik_piotrowski"`` (:func:`_stock_by_roll`): the first step, and
#: the refinements tried in turn where it does not pass (each a quarter of the one before; 2: h, h / 4 and h / 16). 0 solves every stock
#: candidate of every row (exact). [rad], [-]
STOCK_ROLL_STEP = 2e-5
STOCK_ROLL_REFINE = 2
#: Acceptance of the interpolation between two roll nodes (:func:`_stock_by_roll`): the largest second difference of
#: the four nodes around a row, per field, relative to the field's scale (forces: the largest of the four, at least
#: 1 kN; patch area, maximum pressure, semi-axes: the largest of the four) or absolute (positions and radius [m],
#: angle [rad], the deepest sample's touch height above the search's [m]). A row beyond any of them at every step is
#: solved exactly. [-], [m], [rad]
STOCK_ROLL_ACCEPT = {"force": 4e-3, "patch": 8e-3, "position": 5e-6, "angle": 5e-5, "touch": 5e-8}
#: Roll nodes kept per process (33 numbers each, about 0.3 kB with the index: 100,000 nodes about 30 MB); beyond
#: it all are dropped and solved again as needed (the tables do not depend on which nodes are kept). [-]
STOCK_ROLL_MAX_NODES = 100_000
#: Statistics of :func:`_stock_by_roll` since the process started (or the nodes were cleared): stock (row, shift)
#: entries interpolated, solved exactly, nodes solved. [-]
STOCK_ROLL_STATS = np.zeros(3, dtype=np.int64)
_ROLL_NODES: dict = {}
_ROLL_COUNT = [0]
_ROLL_LOCK = threading.Lock()


def clear_stock_roll_nodes() -> None:
    """Empty the per-process stock-rail roll nodes of the ``"kik_piotrowski"`` tables (and their statistics)."""
    with _ROLL_LOCK:
        _ROLL_NODES.clear()
        _ROLL_COUNT[0] = 0
        STOCK_ROLL_STATS[:] = 0


def _stock_by_roll(kernel, pair, ys, roll, dz_st, z_row, h, skip_gap, settings):
    """The stock rail's ``"kik_piotrowski"`` forces and patch data (``normal_grid_memo`` output for part 0, shapes
    ``(nl, 1, 2, nx, ny)`` and ``(10, 1, 2, nx, ny)``) on rows whose rigid rolls are ``roll`` (nx, ny) and stock
    touch heights ``dz_st`` (2, nx, ny); ``kernel(surf, part_side, ys, roll, dz)`` is that solver.

    The stock rail is prismatic: every row's stock candidate is the same function ``G(y, phi)`` of the shift and the
    wheelset roll (the touch heights are functions of both, :func:`frogmbs.contact.search.side_touch_heights`). It
    is solved exactly at the nodes ``phi_k = k h`` (once per process: the nodes are kept across tables, every design
    meets the same function) and a row at ``phi = (k + t) h`` gets the linear interpolation between nodes ``k`` and
    ``k + 1`` of every force level and patch datum (of the deepest sample's touch height, its offset from the search's
    touch height, which the row has exactly). Where the four nodes ``k - 1 .. k + 2`` are not all alike (a zone
    evaluated at one and not another, a closure not converged) or a second difference of any field exceeds
    :data:`STOCK_ROLL_ACCEPT` (a jump of the deepest point between wells, a zone appearing, a kink), the next finer
    step is tried (:data:`STOCK_ROLL_REFINE` times ``h / 4``), and the row is solved exactly where none passes. A
    function of ``(y, phi)`` and the steps alone: the same for every order of tables and state of the nodes.
    """
    from .normal import DELTA_LEVELS
    from .search import side_touch_heights

    tr = pair.track
    nx, ny = roll.shape
    nl = DELTA_LEVELS.size
    wheel = pair.wheel_arrays(settings[2])
    uw, dr, _slope, _curv, i_split = wheel
    base = hashlib.blake2b(np.ascontiguousarray(z_row, dtype=float).tobytes(), digest_size=20)
    for a in wheel:
        base.update(np.ascontiguousarray(a, dtype=float).tobytes())
    base.update(repr((float(pair.wheel_offset), float(tr.nominal_radius), float(tr.gauge), float(skip_gap),
                      settings)).encode())
    base = base.digest()
    side_max = dz_st.max(axis=0)
    ev_all = (dz_st >= -0.5) & (dz_st >= side_max[None] - skip_gap)  # the zones normal_grid_memo evaluates
    acc = STOCK_ROLL_ACCEPT
    force = np.zeros((nl, 2, nx, ny))
    ref = np.full((10, 2, nx, ny), np.nan)
    done = np.zeros((nx, ny), dtype=bool)
    n_nodes = 0
    for level in range(int(STOCK_ROLL_REFINE) + 1):
        hl = h / 4.0 ** level
        ex, ey = np.nonzero(~done)  # the entries still open, one list
        if ex.size == 0:
            break
        kf = np.floor(roll[ex, ey] / hl)
        t = roll[ex, ey] / hl - kf
        k = kf.astype(np.int64)
        ne = ex.size
        F4 = np.empty((4, ne, nl, 2))
        R4 = np.empty((4, ne, 10, 2))
        D4 = np.empty((4, ne, 2))
        with _ROLL_LOCK:
            if _ROLL_COUNT[0] > STOCK_ROLL_MAX_NODES:
                _ROLL_NODES.clear()
                _ROLL_COUNT[0] = 0
            stores, need_y, need_k = {}, [], []
            for jy in np.unique(ey):
                key = base + np.float64(ys[jy]).tobytes() + np.float64(hl).tobytes()
                st = _ROLL_NODES.setdefault(key, {"k": np.zeros(0, np.int64), "F": np.zeros((0, nl, 2)),
                                                  "R": np.zeros((0, 10, 2)), "D": np.zeros((0, 2))})
                stores[jy] = st
                want = np.unique((k[ey == jy][:, None] + np.arange(-1, 3)[None]).ravel())
                miss = want[~np.isin(want, st["k"], assume_unique=True)]
                need_y.append(np.full(miss.size, jy))
                need_k.append(miss)
            need_y = np.concatenate(need_y)
            need_k = np.concatenate(need_k)
            if need_k.size:
                yn = np.ascontiguousarray(ys[need_y])
                pn = np.ascontiguousarray(need_k * hl)
                dzn = side_touch_heights(np.ascontiguousarray(z_row, dtype=float), settings[0], settings[1], uw,
                                         dr, yn, pn, -1.0, pair.wheel_offset, tr.nominal_radius, 0.5 * tr.gauge,
                                         i_split)
                fn, rn = kernel(z_row[None, None, :], [0], yn, pn[None, :], dzn[None, :, None, :])
                n_nodes += need_k.size
                _ROLL_COUNT[0] += need_k.size
                fn = np.moveaxis(fn[:, 0, :, 0, :], -1, 0)  # (node, level, zone)
                rn = np.moveaxis(rn[:, 0, :, 0, :], -1, 0)
                dzn = dzn.T
                for jy in np.unique(need_y):
                    m = need_y == jy
                    st = stores[jy]
                    kk = np.concatenate((st["k"], need_k[m]))
                    order = np.argsort(kk, kind="stable")
                    st["k"] = kk[order]
                    st["F"] = np.concatenate((st["F"], fn[m]))[order]
                    st["R"] = np.concatenate((st["R"], rn[m]))[order]
                    st["D"] = np.concatenate((st["D"], dzn[m]))[order]
            for jy, st in stores.items():
                m = ey == jy
                for d in range(4):
                    i = np.searchsorted(st["k"], k[m] + (d - 1))
                    F4[d, m] = st["F"][i]
                    R4[d, m] = st["R"][i]
                    D4[d, m] = st["D"][i]
        ev = ev_all[:, ex, ey].T  # (entry, zone)
        ev_node = np.isfinite(R4[:, :, 8])
        ok = np.all(ev_node == ev[None], axis=(0, 2)) & ~np.any(ev_node & (R4[:, :, 9] < 0), axis=(0, 2))

        def smooth(v, tol, rel, floor=0.0):  # v: (4, entry, ..., zone); True where both second differences are small
            d1 = np.abs(v[0] - 2 * v[1] + v[2])
            d2 = np.abs(v[1] - 2 * v[2] + v[3])
            lim = tol * (np.maximum(np.abs(v).max(axis=0), floor) if rel else 1.0)
            e = ev if d1.ndim == 2 else ev[:, None, :]
            return np.all(np.where(e, (d1 <= lim) & (d2 <= lim), True).reshape(ne, -1), axis=1)

        with np.errstate(invalid="ignore"):
            off4 = R4[:, :, 8] - D4
            ok &= smooth(F4, acc["force"], True, 1000.0)
            ok &= smooth(R4[:, :, 4:8], acc["patch"], True)
            ok &= smooth(R4[:, :, [0, 1, 3]], acc["position"], False)
            ok &= smooth(R4[:, :, 2], acc["angle"], False)
            ok &= smooth(off4, acc["touch"], False)
        if ok.any():
            tt = t[ok]
            a, b = F4[1, ok], F4[2, ok]
            fl = a + (b - a) * tt[:, None, None]
            a, b = R4[1, ok], R4[2, ok]
            rl = a + (b - a) * tt[:, None, None]
            o1, o2 = off4[1, ok], off4[2, ok]
            rl[:, 8] = dz_st[:, ex[ok], ey[ok]].T + o1 + (o2 - o1) * tt[:, None]
            rl[:, 9] = np.maximum(R4[1, ok, 9], R4[2, ok, 9])
            e = ev[ok]
            force[:, :, ex[ok], ey[ok]] = np.moveaxis(np.where(e[:, None], fl, 0.0), 0, -1)
            ref[:, :, ex[ok], ey[ok]] = np.moveaxis(np.where(e[:, None], rl, np.nan), 0, -1)
            done[ex[ok], ey[ok]] = True
    STOCK_ROLL_STATS[0] += int(done.sum())
    STOCK_ROLL_STATS[1] += int((~done).sum())
    STOCK_ROLL_STATS[2] += n_nodes
    force = force[:, None]
    ref = ref[:, None]
    if not done.all():
        dz_x = np.where(done[None], -1e9, dz_st)
        fx, rx = kernel(np.broadcast_to(z_row, (1, nx, z_row.size)), [0], ys, roll, dz_x[None])
        force = np.where(done, force, fx)
        ref = np.where(done, ref, rx)
    return np.ascontiguousarray(force), np.ascontiguousarray(ref)


def _jump_rows(xs: np.ndarray, dz6: np.ndarray, dx_fine: float) -> np.ndarray:
    """Positions to add between table rows where the carrying candidate of a side changes (a contact jump)."""
    # carrying candidate per side: argmax over (part, zone) of that side
    n_parts = dz6.shape[0]
    frog = dz6[1:].reshape(-1, dz6.shape[2], dz6.shape[3]) if n_parts > 1 else None
    stock = dz6[:1].reshape(-1, dz6.shape[2], dz6.shape[3])
    rows = set()
    for block in (stock, frog):
        if block is None:
            continue
        carrier = np.argmax(block, axis=0)  # (nx, ny)
        change = np.any(carrier[1:] != carrier[:-1], axis=1)
        for i in np.nonzero(change)[0]:
            a, b = xs[i], xs[i + 1]
            n = int(np.ceil((b - a) / dx_fine))
            for k in range(1, n):
                rows.add(round(a + k * (b - a) / n, 9))
    return np.array(sorted(rows), dtype=float)


def contact_reach(pair, y_max: float, du_wheel: float = 5e-4) -> float:
    """Largest rail-local u a wheel can touch for lateral shifts up to ``y_max``. [m]"""
    uw = pair.wheel_arrays(du_wheel)[0]
    return float(pair.wheel_offset - 0.5 * pair.track.gauge + uw[-1] + y_max + 0.003)


def solve_sections(crossing, pair, xs, ys, *, du_rail: float = 2e-4, du_wheel: float = 5e-4, n_iter: int = 12,
                   reach: float | None = None, surf: np.ndarray | None = None):
    """Rigid contact solution (see :func:`frogmbs.contact.search.solve_contact_grid`) on sections ``xs`` [m]
    for lateral shifts ``ys`` [m]; parts are (stock, wing, nose). ``surf``: the parts' surfaces of
    :func:`_part_surfaces` on the grid ``arange(-0.08, reach + 0.01, du_rail)`` if already sampled."""
    from .search import solve_contact_grid

    xs = np.asarray(xs, dtype=float)
    ys = np.asarray(ys, dtype=float)
    tr = pair.track
    uw, dr, slope, curv, i_split = pair.wheel_arrays(du_wheel)
    if reach is None:
        reach = contact_reach(pair, float(np.max(np.abs(ys))) if ys.size else 0.0, du_wheel)
    u = np.arange(-0.08, reach + 0.01, du_rail)
    if surf is None:
        surf = _part_surfaces(crossing, pair, xs, u)
    part_side = np.array([0, 1, 1], dtype=np.int64)
    return solve_contact_grid(surf, part_side, float(u[0]), float(du_rail), np.arange(xs.size, dtype=np.int64),
                              ys, uw, dr, slope, curv, i_split, pair.wheel_offset, tr.nominal_radius,
                              0.5 * tr.gauge, n_iter, 5)


def _check_closure(status, xs, ys):
    """Raise :class:`~frogmbs.errors.ContactError` naming the first candidate whose centre-line closure
    (``"kik_piotrowski"``) did not converge (``status`` row 9 of :func:`frogmbs.contact.normal.normal_grid`)."""
    bad = np.argwhere(status < 0)
    if bad.size:
        from ..errors import ContactError

        p, z, jx, jy = (int(v) for v in bad[0])
        raise ContactError(
            f"normal_model 'kik_piotrowski': the centre-line closure did not converge for candidate "
            f"{CANDIDATES[2 * p + z]} at x = {xs[jx]:.4f} m, y = {ys[jy] * 1e3:+.2f} mm ({len(bad)} candidate(s) "
            f"in all); the table is not built")


def _strip_sections(pair, ys, roll_rigid, dz6, surf, *, du_rail: float, du_wheel: float, reach: float,
                    n_sub: int = 2, skip_gap: float = 2e-3, shape_correction: bool = False,
                    kik_piotrowski: bool = False):
    """Strip-method forces and patch data (:func:`frogmbs.contact.normal.strip_grid`) on the rigid solution of
    :func:`solve_sections` for the same surfaces ``surf`` (:func:`_part_surfaces`) and shifts ``ys``. The wheel
    is sub-sampled at ``du_wheel / n_sub`` (0.25 mm: about the rail's own sampling, 0.2 mm). Candidates more
    than ``skip_gap`` [m] below their side's highest touch height keep Hertz's constants (2 mm: ten times a
    large penetration; the penetration limit of a run is smaller). ``shape_correction``: the half-space shape
    correction of the force (normal model "strip_halfspace"); ``kik_piotrowski``: Kik & Piotrowski's load
    condition with the centre-line closure instead (normal model "kik_piotrowski")."""
    from .hertz import effective_modulus
    from .normal import DELTA_LEVELS, REF_LEVEL, normal_grid, strip_correction_table, strip_grid, strip_hertz_tables

    tr = pair.track
    uw, dr, slope, _curv, i_split = pair.wheel_arrays(du_wheel)
    u0 = -0.08
    hz, xg0, dxg = strip_hertz_tables()
    if kik_piotrowski:
        from .kik_piotrowski import kp_tables
        from .normal import normal_grid_memo

        ys = np.asarray(ys, dtype=float)
        e_star = effective_modulus(tr.young, tr.poisson)

        def kernel(srf, sides, yk, rk, dzk):
            with _CAND_MEMO_LOCK:
                n_cand = 2 * srf.shape[0] * srf.shape[1] * yk.size  # at most one new entry a candidate
                use, memo, store, used, memo_old, store_old = _cand_memo(n_cand, DELTA_LEVELS.size)
                return normal_grid_memo(np.ascontiguousarray(srf), np.asarray(sides, dtype=np.int64), u0,
                                        float(du_rail), np.ascontiguousarray(yk), np.ascontiguousarray(rk),
                                        np.ascontiguousarray(dzk), uw, dr, slope, i_split, pair.wheel_offset,
                                        tr.nominal_radius, 0.5 * tr.gauge, DELTA_LEVELS, REF_LEVEL, e_star, n_sub,
                                        hz, xg0, dxg, skip_gap, strip_correction_table(False), 2, kp_tables(), use,
                                        memo, store, used, memo_old, store_old, CAND_MEMO_STATS)

        h = float(STOCK_ROLL_STEP)
        if h <= 0 or surf.shape[1] == 0 or not np.all(surf[0] == surf[0, :1]):
            return kernel(surf, [0, 1, 1], ys, roll_rigid, dz6)
        # the frog side exactly; the stock rail (prismatic) from its roll nodes
        f_frog, r_frog = kernel(surf[1:], [1, 1], ys, roll_rigid, dz6[1:])
        f_st, r_st = _stock_by_roll(kernel, pair, ys, roll_rigid, dz6[0], surf[0, 0], h, skip_gap,
                                    (u0, float(du_rail), du_wheel, n_sub, e_star, DELTA_LEVELS.tobytes(), REF_LEVEL))
        return np.concatenate((f_st, f_frog), axis=1), np.concatenate((r_st, r_frog), axis=1)
    return strip_grid(surf, np.array([0, 1, 1], dtype=np.int64), u0, float(du_rail),
                      np.asarray(ys, dtype=float), np.ascontiguousarray(roll_rigid), np.ascontiguousarray(dz6), uw,
                      dr, slope, i_split, pair.wheel_offset, tr.nominal_radius, 0.5 * tr.gauge, DELTA_LEVELS,
                      REF_LEVEL, effective_modulus(tr.young, tr.poisson), n_sub, hz, xg0, dxg, skip_gap,
                      strip_correction_table(shape_correction))


def _part_surfaces(crossing, pair, xs, u):
    """Top surfaces (stock, wing, nose) on the rail-local grid ``u``, ``ABSENT`` where a part has no material."""
    stock = np.asarray(pair.rail_top(u), dtype=float)
    stock[~np.isfinite(stock)] = _ABSENT
    sec = crossing.sections(xs, u)
    surf = np.empty((3, xs.size, u.size))
    surf[0] = stock[None, :]
    for k, n in enumerate(("wing", "nose")):
        srf = np.asarray(sec[n], dtype=float)
        srf[~np.isfinite(srf)] = _ABSENT
        surf[1 + k] = srf
    return surf


def _split_u(pair, du_wheel: float) -> float:
    uw, _, _, _, i_split = pair.wheel_arrays(du_wheel)
    return float(uw[i_split])
