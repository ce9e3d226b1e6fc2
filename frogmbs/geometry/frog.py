"""Parametric fixed frog (crossing) of crossing number N: key sections and the variable cross-section.

Geometry (paper section 4.2-4.3, Figures 7 and 13; frames in ``docs/conventions.md``). Rail-local lateral
coordinate ``u`` [m] on the frog side is measured from the main route's gauge line (``y = gauge/2``), positive
towards the field side.

- Crossing angle ``alpha = arctan(1/N)``. The nose's two gauge lines cross at the theoretical point (TP, x = 0);
  the nose width between them at distance x behind the TP is ``w(x) = 2 x tan(alpha/2)`` (symmetric nose).
  The nose's main gauge face stays on the main gauge line (u = 0); its other face is at u = w(x).
- The main route's wing rail is the running rail before the throat; from the throat (key section A) its gauge face
  leaves the gauge line at the crossing angle, parallel to the nose's diverging face and one wing flangeway
  ``f_w`` away from it: ``u_wing(x) = f_w + w(x)`` for x >= x_A, with ``x_A = -f_w / (2 tan(alpha/2))``.
- The nose cross-section is two running-rail heads machined together: the top surface is
  ``min(rail(u), rail(w - u)) - h_nose(x)`` (the main face keeps the rail's gauge corner, the diverging face is its
  mirror), so the nose grows smoothly into the full rail where it is wide, and the nose tip is not smeared.
  The actual nose point is where ``w`` reaches ``nose_point_width``.
- The wing rail is the running-rail head shifted to ``u_wing(x)`` and lifted by ``h_wing(x)``.
- Key sections (paper): wing rail A (throat, lift 0) ... K (nose width 50 mm) with lifts h1..h9 at B..J; here
  B..K are placed at nose widths 5, 10, ..., 50 mm (the paper's Figure 7 is not available; this spacing makes
  section E the 20 mm section where, by the paper, the transfer happens and h4 > h_min matters). Nose rail A (TP,
  lowering hA = 6 mm), B (20 mm) ... H (50 mm, lowering 0), one section every 5 mm of width (paper section 4.3).
- Between key sections the heights follow a monotone piecewise-cubic Hermite interpolation (Fritsch & Carlson 1980,
  SIAM J. Numer. Anal. 17(2), 238-246; :mod:`frogmbs.geometry.pchip`): C1-smooth and monotone wherever the key
  values are.
- The check rail lies beside the opposite stock rail with flangeway ``f_c``; check gauge ``gauge - f_c`` and guard
  distance ``gauge - f_c - f_w`` are validated against the wheelset (see :func:`check_wheelset_fit`).
"""

from __future__ import annotations

import hashlib
import math
import threading
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from ..errors import InputError, check_range
from .pchip import MonotoneCubic

#: Surface height standing for "no material" in sampled sections. [m]
ABSENT = -1.0

__all__ = [
    "ABSENT",
    "FrogDesign",
    "FrogGeometry",
    "WING_KEY_WIDTHS",
    "NOSE_KEY_WIDTHS",
    "check_wheelset_fit",
    "machine_crest",
]

#: Nose widths of the wing-rail key sections B..K (A is the throat). [m]
WING_KEY_WIDTHS: tuple[float, ...] = tuple(round(0.005 * k, 6) for k in range(1, 11))
#: Nose widths of the nose-rail key sections B..H (A is the theoretical point, width 0). [m]
NOSE_KEY_WIDTHS: tuple[float, ...] = tuple(round(0.020 + 0.005 * k, 6) for k in range(0, 7))


@dataclass(frozen=True)
class FrogDesign:
    """Design values of a fixed frog (the optimiser's variables plus the fixed frog dimensions).

    The default is the Chinese No. 12 fixed crossing for 60 kg/m rail with an initial design of lifts and heights
    chosen for the S1002 wheel on 60E1 rail (the paper does not publish its initial values).
    """

    crossing_number: float = 12.0
    """Crossing number N of the 1:N crossing (> 1). [-]"""
    wing_lifts: tuple[float, ...] = (1.0e-3, 1.45e-3, 1.9e-3, 2.3e-3, 2.8e-3, 3.3e-3, 3.8e-3, 4.3e-3, 4.7e-3)
    """Wing-rail lifting values h1..h9 at key sections B..J, above the running surface. The default is our
    initial design (the paper does not publish its own): the wing lift follows the rise of an S1002 wheel's field
    side on the deviating wing up to section E, so that the centred wheelset transfers near the 20 mm section. [m]"""
    wing_lift_end: float = 5e-3
    """Wing-rail lift at key section K (nose width 50 mm) and beyond; the paper's h_max. [m]"""
    nose_heights: tuple[float, ...] = (2.75e-3, 2.2e-3, 1.75e-3, 1.3e-3, 0.8e-3, 0.4e-3)
    """Nose-rail heights h1..h6 at key sections B..G: lowering of the nose top below the running surface. The
    default (our initial design, see ``wing_lifts``) makes the nose top meet the S1002 wheel level with the wing at
    the 20 mm section. [m]"""
    nose_height_tip: float = 6e-3
    """Nose lowering hA at the theoretical point (key section A). [m]"""
    nose_height_end: float = 0.0
    """Nose lowering hH at key section H (nose width 50 mm) and beyond. [m]"""
    wing_flangeway: float = 0.046
    """Flangeway between the nose and the wing rail (Chinese 60 kg/m fixed frog, unverified default). [m]"""
    check_flangeway: float = 0.042
    """Flangeway between the opposite stock rail and the check rail (unverified default). [m]"""
    check_flare_flangeway: float = 0.068
    """Flangeway at the flared ends of the check rail. [m]"""
    check_start: float = -3.0
    """Start of the straight part of the check rail, from the TP. [m]"""
    check_end: float = 1.5
    """End of the straight part of the check rail, from the TP. [m]"""
    check_flare_length: float = 0.5
    """Length over which the check-rail flangeway opens to the flare value at each end. [m]"""
    nose_point_width: float = 0.010
    """Nose width (between the gauge lines) at the actual nose point; no nose before it. [m]"""
    wing_key_widths: tuple[float, ...] = WING_KEY_WIDTHS
    """Nose widths locating wing key sections B..K (10 values, increasing). [m]"""
    nose_key_widths: tuple[float, ...] = NOSE_KEY_WIDTHS
    """Nose widths locating nose key sections B..H (7 values, increasing). [m]"""
    key_width_depth: float = 0.014
    """Depth below the nose top at which the key-section widths are measured: 0.014 (default) places them at the
    width between the gauge lines (gauge points 14 mm below the top, ``w = 2 x tan(alpha/2)``); a smaller depth at
    the nose's top width measured that far down (the top width of a 60E1 1:40 nose 3 mm below its top is smaller
    than its gauge-line width by twice the gauge face's set-back there, 2 x 9.7 mm). The actual nose point
    (``nose_point_width``) stays a gauge-line width. [m]"""
    nose_top_radius: float = 0.030
    """Transverse radius machined on the nose crest: the fillet of this radius of the crest's two flanks
    (:func:`machine_crest`; 0 = unmachined, the two running heads cut at their gauge faces meeting in a crest of
    2.6 mm radius at a nose width of 20 mm, the paper's model). It applies from the actual nose point on; where the
    nose is wide and its flanks nearly level (the rail's crown) it changes nothing. The nose heights stay those of
    the design (two-head) crest: machining only removes material. Default: fitted to the real machined UK 56E1
    1:9.25 crossing (S&C benchmark geometry, CONTACT distribution): 30 mm reproduces its top widths 0.5, 1 and 2 mm
    below the crest within 0.6 mm at a nose width of 20 mm, where the nose begins to carry (docs/contact.md,
    ``bench/nose_machining.py``). [m]"""

    def validate(self, h_max: float = 5e-3, h_min: float = 2e-3) -> "FrogDesign":
        """Check every value; raise :class:`InputError` naming the field, the allowed range and the value.

        Constraints: paper Eq. 14-15 (wing) and Eq. 20-21 (nose), with ``h_max`` and ``h_min`` in metres.
        """
        check_range("frog.crossing_number", self.crossing_number, 1.0, 100.0, "(1:N)", low_open=True)
        _check_sequence("frog.wing_lifts", self.wing_lifts, 9)
        _check_sequence("frog.nose_heights", self.nose_heights, 6)
        check_range("frog.wing_lift_end", self.wing_lift_end, 0.0, 0.02, "m", low_open=True)
        h = (0.0,) + tuple(self.wing_lifts) + (self.wing_lift_end,)
        for k in range(1, 10):
            check_range(
                f"frog.wing_lifts[{k - 1}] (h{k})", h[k], h[k - 1], h[k + 1], "m (0 < h1 < ... < h9 < wing_lift_end)",
                low_open=True, high_open=True,
            )
        if self.wing_lift_end > h_max + 1e-12:
            check_range("frog.wing_lift_end", self.wing_lift_end, 0.0, h_max, "m (h_max)")
        check_range("frog.wing_lifts[3] (h4)", self.wing_lifts[3], h_min, None, "m (h4 > h_min, paper Eq. 15)", low_open=True)
        check_range("frog.nose_height_tip", self.nose_height_tip, 0.0, 0.03, "m")
        check_range("frog.nose_height_end", self.nose_height_end, 0.0, self.nose_height_tip, "m", high_open=True)
        n = (self.nose_height_tip,) + tuple(self.nose_heights) + (self.nose_height_end,)
        for k in range(1, 7):
            check_range(
                f"frog.nose_heights[{k - 1}] (h{k})", n[k], n[k + 1], n[k - 1],
                "m (hA > h1 > ... > h6 > hH)", low_open=True, high_open=True,
            )
        check_range("frog.nose_heights[0] (h1)", self.nose_heights[0], h_min, None, "m (h1 > h_min, paper Eq. 21)", low_open=True)
        check_range("frog.wing_flangeway", self.wing_flangeway, 0.02, 0.12, "m")
        check_range("frog.check_flangeway", self.check_flangeway, 0.02, 0.12, "m")
        check_range("frog.check_flare_flangeway", self.check_flare_flangeway, self.check_flangeway, 0.2, "m")
        check_range("frog.check_flare_length", self.check_flare_length, 0.0, 5.0, "m", low_open=True)
        check_range("frog.check_end", self.check_end, self.check_start, None, "m", low_open=True)
        check_range("frog.nose_point_width", self.nose_point_width, 0.0, 0.03, "m", low_open=True)
        check_range("frog.nose_top_radius", self.nose_top_radius * 1e3, 0.0, 100.0, "mm (0 = unmachined)")
        check_range("frog.key_width_depth", self.key_width_depth * 1e3, 0.0, 20.0,
                    "mm below the nose top (14 = gauge-line width)")
        for name, widths, n_expected in (
            ("frog.wing_key_widths", self.wing_key_widths, 10),
            ("frog.nose_key_widths", self.nose_key_widths, 7),
        ):
            _check_sequence(name, widths, n_expected)
            if np.any(np.diff(widths) <= 0) or widths[0] <= 0:
                raise InputError(f"{name} must be positive and strictly increasing [m], got {list(widths)!r}")
        if self.nose_point_width >= self.nose_key_widths[0]:
            raise InputError(
                f"frog.nose_point_width must be < nose_key_widths[0] = {self.nose_key_widths[0]:g} m, "
                f"got {self.nose_point_width!r}"
            )
        return self

    def replace(self, **changes) -> "FrogDesign":
        """A copy with some fields changed (``dataclasses.replace``)."""
        from dataclasses import replace

        return replace(self, **changes)


def _check_sequence(name: str, values, n: int) -> None:
    try:
        arr = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise InputError(f"{name} must be a list of {n} numbers [m], got {values!r}") from None
    if arr.shape != (n,):
        raise InputError(f"{name} must have exactly {n} values [m], got {len(np.atleast_1d(arr))}: {values!r}")
    if not np.all(np.isfinite(arr)):
        raise InputError(f"{name} must be finite numbers [m], got {values!r}")


#: Design-independent parts of the frog's sections, shared by every :class:`FrogGeometry` of one process: the
#: running-rail head shifted to a wing gauge-face offset, and the machined nose shape of a nose width less its design
#: crest (an optimisation builds one geometry per design; these shapes depend only on the running rail, the
#: machining radius, the offset or width and the u grid, which are the key). Least recently used entries beyond
#: :data:`SHAPE_CACHE_ENTRIES` are dropped.
_SHAPE_CACHE: "OrderedDict[tuple, tuple]" = OrderedDict()
#: Entries kept in the shared section-shape cache (one entry: an array of the u grid's size and for the nose its
#: material mask, 8-9 kB for the contact tables' 1028-point grid, so at most about 10 MB). [-]
SHAPE_CACHE_ENTRIES = 1024
_SHAPE_CACHE_LOCK = threading.Lock()  # threads of one process share the cache


def _grid_key(u: np.ndarray) -> bytes:
    """Digest of a sampling grid (the shape cache's key for it)."""
    u = np.ascontiguousarray(u, dtype=float)
    return hashlib.blake2b(u.tobytes(), digest_size=16).digest() + u.size.to_bytes(8, "little")


def _shape_cached(key: tuple, build: Callable[[], tuple]) -> tuple:
    """The shared section shape of ``key``, built by ``build()`` (read-only arrays) on a miss."""
    with _SHAPE_CACHE_LOCK:
        hit = _SHAPE_CACHE.get(key)
        if hit is not None:
            _SHAPE_CACHE.move_to_end(key)
            return hit
    hit = build()
    for a in hit:
        a.setflags(write=False)
    with _SHAPE_CACHE_LOCK:
        _SHAPE_CACHE[key] = hit
        while len(_SHAPE_CACHE) > SHAPE_CACHE_ENTRIES:
            _SHAPE_CACHE.popitem(last=False)
    return hit


#: Base over which the slopes of a crest's two flanks are taken for its fillet. [m]
MACHINED_CREST_BASE = 5e-4
#: Turning angle of a crest (pi minus the angle between its flanks) below which it is not machined, and above which
#: the full radius is used; the radius fades in linearly between (a rail's crown turns by 0.003 rad). [rad]
MACHINED_CREST_TURN = (0.02, 0.06)
#: Width (standard deviation) of the Gaussian that rounds the edge where the machined arc meets the flank. [m]
MACHINED_EDGE_ROUNDING = 1e-3


def machine_crest(u: np.ndarray, z: np.ndarray, radius: float) -> np.ndarray:
    """A crest machined to a transverse radius: the fillet of ``radius`` of the crest's two flank lines.

    The crest (the section's highest point) is the meeting of two flanks; their slopes are taken over the
    :data:`MACHINED_CREST_BASE` either side of it. The arc of ``radius`` tangent to both flank lines replaces the
    material above it (the classical fillet of two lines: centre on the angle bisector ``radius / sin(phi)`` below
    the crest, tangent points ``radius / tan(phi)`` from it, ``2 phi`` the angle between the flanks). Where the
    real flanks fall away from their lines (convex gauge corners) the arc meets them at a small angle; that edge is
    broken by a Gaussian of 1 mm around each edge (:data:`MACHINED_EDGE_ROUNDING`, which only ever removes
    material), as machined edges are. A crest that hardly turns (the rail's crown, a wide nose) is left as it is; the
    radius fades in between the turning angles :data:`MACHINED_CREST_TURN`. The fillet stays on the section's top:
    where its tangent points would lie beyond the points where the section gets steeper than 45 degrees (a narrow
    nose near its point), the radius is reduced so that they do not, and the gauge faces are kept. Every step is
    continuous in the section, so the machined shape changes continuously along the frog.

    Parameters
    ----------
    u : ndarray
        Uniform lateral grid. [m]
    z : ndarray
        Section top surface on ``u``; values <= ABSENT / 2 have no material. [m]
    radius : float
        Transverse radius of the machined crest; <= 0 returns ``z``. [m]

    Returns
    -------
    ndarray
        The machined surface on ``u``. [m]
    """
    z = np.asarray(z, dtype=float)
    if radius <= 0.0:
        return z
    present = z > ABSENT / 2
    if not present.any():
        return z
    k = int(np.argmax(np.where(present, z, -np.inf)))
    du = float(u[1] - u[0])
    j = max(1, int(round(MACHINED_CREST_BASE / du)))
    if k - j < 0 or k + j >= z.size or not (present[k - j] and present[k + j]):
        return z
    sl = (z[k] - z[k - j]) / (j * du)  # fall of the left flank per unit width (>= 0 at a crest)
    sr = (z[k] - z[k + j]) / (j * du)
    dl = np.array([-1.0, -sl]) / math.hypot(1.0, sl)
    dr = np.array([1.0, -sr]) / math.hypot(1.0, sr)
    cos2phi = float(np.clip(dl @ dr, -1.0, 1.0))
    phi = 0.5 * math.acos(cos2phi)  # half the angle between the flank lines (pi/2: level)
    # a crest that hardly turns (a rail's crown, a wide nose) is left alone; the radius fades in continuously
    turn = math.pi - 2.0 * phi
    t0, t1 = MACHINED_CREST_TURN
    radius = radius * min(max((turn - t0) / (t1 - t0), 0.0), 1.0)
    if radius <= 0.0:
        return z
    # the fillet stays on the top: its tangent points lie no further out than where the section gets steeper than
    # 45 degrees (a narrow nose gets a smaller radius, its faces are kept)
    w0, w1 = max(k - int(radius / du) - 2, 0), min(k + int(radius / du) + 3, z.size)  # the fillet's reach
    steep = ~present[w0:w1] | (np.abs(np.gradient(z[w0:w1], du)) > 1.0)
    kw = k - w0
    right = np.nonzero(steep[kw + 1:])[0]
    left = np.nonzero(steep[:kw][::-1])[0]
    avail_r = (right[0] + 1) * du if right.size else (w1 - 1 - k) * du
    avail_l = (left[0] + 1) * du if left.size else (k - w0) * du
    radius = min(radius, avail_l * math.tan(phi) * math.hypot(1.0, sl), avail_r * math.tan(phi) * math.hypot(1.0, sr))
    bis = (dl + dr) / np.linalg.norm(dl + dr)
    p = np.array([u[k], z[k]])
    c = p + bis * (radius / math.sin(phi))
    tl = p + dl * (radius / math.tan(phi))
    tr = p + dr * (radius / math.tan(phi))
    seg = (u >= tl[0]) & (u <= tr[0]) & present
    arc = c[1] + np.sqrt(np.maximum(radius * radius - (u - c[0]) ** 2, 0.0))
    out = z.copy()
    out[seg] = np.minimum(z[seg], arc[seg])
    # break the edges where the arc meets the flanks
    sig = MACHINED_EDGE_ROUNDING
    m = int(3 * sig / du)
    g = np.exp(-0.5 * (np.arange(-m, m + 1) * du / sig) ** 2)
    g /= g.sum()
    idx = np.nonzero(seg)[0]
    for e in ((idx[0], idx[-1]) if idx.size else ()):  # only around the two edges
        a0, a1 = max(e - m, 0), min(e + m + 1, z.size)
        win = out[a0:a1].copy()
        if present[a0:a1].all() and win.size > 2 * m + 1:
            sm = np.convolve(np.pad(win, m, mode="edge"), g, mode="valid")
            out[a0:a1] = np.minimum(win, sm)
    return out


def check_wheelset_fit(
    gauge: float, flange_back: float, flange_thickness, design: FrogDesign, margin: float = 0.0
) -> None:
    """Check that the wheelset passes the frog: check gauge and guard distance.

    Check gauge (nose working face to check-rail face) ``gauge - f_c`` must be at least back-to-back plus flange
    thickness plus ``margin``, otherwise the flange strikes the nose tip; the guard distance (wing working face to
    check-rail face) ``gauge - f_c - f_w`` must not exceed the back-to-back distance, otherwise the wheel back jams
    between check and wing rail (UIC/Chinese turnout rules, domain-notes).

    The flange thickness is that of the wheel actually running, new or worn: EN 15313 Sd, measured 10 mm above
    the profile's own tape circle (:meth:`~frogmbs.geometry.profiles.WheelProfile.flange_dimensions`). Flange wear
    makes it smaller (more clearance at the nose); hollow tread wear lowers the measuring height on the flange
    face and makes it larger.

    Parameters
    ----------
    gauge : float
        Track gauge. [m]
    flange_back : float
        Wheelset back-to-back (flange-back) distance. [m]
    flange_thickness : float or FlangeDimensions
        Flange thickness Sd of the wheel profile [m], or its EN 15313 dimensions (Sd is used; Sh and qR are
        named in the error message).
    design : FrogDesign
        Frog providing the flangeways.
    margin : float
        Extra clearance required on the check gauge. [m]
    """
    dims = flange_thickness if hasattr(flange_thickness, "sd") else None
    sd = float(dims.sd) if dims is not None else float(flange_thickness)
    what = (f"flange thickness Sd (EN 15313, of the running wheel profile: Sd {dims.sd * 1e3:.2f} mm, Sh "
            f"{dims.sh * 1e3:.2f} mm, qR {dims.qr * 1e3:.2f} mm)" if dims is not None else "flange thickness")
    check_gauge = gauge - design.check_flangeway
    needed = flange_back + sd + margin
    if check_gauge < needed:
        raise InputError(
            f"frog.check_flangeway: check gauge = gauge - check_flangeway = {check_gauge * 1e3:.1f} mm must be >= "
            f"back-to-back + {what} = {needed * 1e3:.1f} mm for this wheelset (else the flange strikes "
            f"the nose); allowed check_flangeway <= {(gauge - needed) * 1e3:.1f} mm, got "
            f"{design.check_flangeway * 1e3:.1f} mm"
        )
    guard = gauge - design.check_flangeway - design.wing_flangeway
    if guard > flange_back:
        raise InputError(
            f"frog.wing_flangeway: guard distance = gauge - check_flangeway - wing_flangeway = {guard * 1e3:.1f} mm "
            f"must be <= back-to-back {flange_back * 1e3:.1f} mm; allowed wing_flangeway >= "
            f"{(gauge - design.check_flangeway - flange_back) * 1e3:.1f} mm, got {design.wing_flangeway * 1e3:.1f} mm"
        )


class FrogGeometry:
    """Variable cross-section of a parametric fixed frog.

    Parameters
    ----------
    design : FrogDesign
        The frog's dimensions and key-section values (validated here).
    rail_top : callable
        Top surface ``z = rail_top(u)`` of the running rail in rail-local coordinates (gauge point at u = 0,
        +u to the field side), ``-inf`` (or any value <= ABSENT) where there is no material; vectorised. [m] -> [m]
    h_max, h_min : float
        Limits used in validation (paper Eq. 14-15, 20-21). [m]
    """

    def __init__(self, design: FrogDesign, rail_top: Callable[[np.ndarray], np.ndarray],
                 h_max: float = 5e-3, h_min: float = 2e-3):
        self.design = design.validate(h_max=h_max, h_min=h_min)
        self.rail_top = rail_top
        alpha = np.arctan(1.0 / design.crossing_number)
        self.alpha = float(alpha)
        """Crossing angle. [rad]"""
        self.width_rate = float(2.0 * np.tan(alpha / 2.0))
        """Growth of the nose width per metre behind the TP. [-]"""
        self.x_throat = -design.wing_flangeway / self.width_rate
        """Position of the throat (wing key section A), where the wing leaves the gauge line. [m]"""
        self._rail_top_fn = rail_top
        setback = self._key_setback(design.key_width_depth, rail_top)
        self.key_width_setback = setback
        """Lateral set-back of the nose's gauge faces at ``key_width_depth`` below its top from its gauge lines: a
        key width W sits where the gauge-line width is ``W + 2 * setback`` (0 for the gauge-line placement). [m]"""
        self.wing_key_x = np.concatenate(([self.x_throat],
                                          (np.asarray(design.wing_key_widths) + 2 * setback) / self.width_rate))
        """Positions of wing key sections A..K. [m]"""
        self.wing_key_h = np.concatenate(([0.0], design.wing_lifts, [design.wing_lift_end]))
        """Wing lifts at A..K. [m]"""
        self.nose_key_x = np.concatenate(([0.0], (np.asarray(design.nose_key_widths) + 2 * setback) / self.width_rate))
        """Positions of nose key sections A..H. [m]"""
        self.nose_key_h = np.concatenate(([design.nose_height_tip], design.nose_heights, [design.nose_height_end]))
        """Nose lowering at A..H. [m]"""
        self.x_nose_point = design.nose_point_width / self.width_rate
        """Actual nose point. [m]"""
        self._wing_lift = MonotoneCubic(self.wing_key_x, self.wing_key_h)
        self._nose_drop = MonotoneCubic(self.nose_key_x, self.nose_key_h)
        # running-rail top sampled once on a fine grid: every section is a shifted/mirrored copy of it
        self._rt_u = np.arange(-0.02, 0.10, 5e-5)
        z = np.asarray(rail_top(self._rt_u), dtype=float)
        z[~np.isfinite(z)] = ABSENT
        self._rt_z = z
        present = z > ABSENT / 2
        self._rt_present = present.astype(float)
        if not present.any():
            raise InputError("frog rail profile: the running-rail top surface has no material in u = -20..100 mm")
        self.head_width = float(self._rt_u[present][-1])
        """Lateral extent of the running-rail head from its gauge point. [m]"""
        self.crown_u = float(self._rt_u[np.argmax(z)])
        """Lateral position of the highest point of the running-rail head. [m]"""
        # every design-independent section shape is a function of the sampled rail top and the machining radius
        self._shape_key = hashlib.blake2b(self._rt_u.tobytes() + z.tobytes() + repr(float(design.nose_top_radius))
                                          .encode(), digest_size=16).digest()

    @staticmethod
    def _key_setback(depth: float, rail_top) -> float:
        """Set-back of the running rail's gauge face at ``depth`` below its top from its gauge point (u = 0). [m]"""
        if abs(depth - 0.014) < 1e-12:
            return 0.0
        uu = np.arange(-0.02, 0.05, 1e-5)
        z = np.asarray(rail_top(uu), dtype=float)
        z[~np.isfinite(z)] = ABSENT
        at = np.nonzero(z >= float(np.max(z)) - depth)[0]
        if at.size == 0:
            raise InputError(f"frog.key_width_depth: the running rail does not reach {depth * 1e3:g} mm below its top")
        k = int(at[0])
        if k == 0:
            return float(uu[0])
        # interpolate the crossing of the depth level on the gauge face
        z0, z1, lev = z[k - 1], z[k], float(np.max(z)) - depth
        t = 0.0 if z1 == z0 or z0 <= ABSENT / 2 else (lev - z0) / (z1 - z0)
        return float(uu[k - 1] + t * (uu[k] - uu[k - 1]))

    def _rail(self, v: np.ndarray) -> np.ndarray:
        """Running-rail top at rail-local v; ABSENT where there is no material (also between the last sample with
        material and the first without: no ramp down to ABSENT at the rail's edges). [m]"""
        z = np.interp(v, self._rt_u, self._rt_z, left=ABSENT, right=ABSENT)
        full = np.interp(v, self._rt_u, self._rt_present, left=0.0, right=0.0) > 1.0 - 1e-9
        return np.where(full, z, ABSENT)

    def _corner(self, v: np.ndarray) -> np.ndarray:
        """Gauge-side half of the running-rail head (up to its crown), +inf beyond: cuts a head at a face. [m]"""
        return np.where(v < self.crown_u, self._rail(v), np.inf)

    # ------------------------------------------------------------------ along x
    @property
    def x_start(self) -> float:
        """First position where the frog differs from plain track (the throat). [m]"""
        return float(self.x_throat)

    @property
    def x_key_end(self) -> float:
        """Last key section (wing K or nose H, whichever is further). [m]"""
        return float(max(self.wing_key_x[-1], self.nose_key_x[-1]))

    def nose_width(self, x) -> np.ndarray:
        """Nose width between its gauge lines, 0 before the TP. [m]"""
        return np.maximum(np.asarray(x, dtype=float), 0.0) * self.width_rate

    def wing_offset(self, x) -> np.ndarray:
        """Lateral offset of the wing-rail gauge face from the gauge line (0 before the throat). [m]"""
        x = np.asarray(x, dtype=float)
        return np.maximum(x - self.x_throat, 0.0) * self.width_rate

    def wing_lift(self, x) -> np.ndarray:
        """Wing-rail lift above the running surface (0 before the throat, constant after K). [m]"""
        x = np.asarray(x, dtype=float)
        xc = np.clip(x, self.wing_key_x[0], self.wing_key_x[-1])
        return np.asarray(self._wing_lift(xc), dtype=float)

    def nose_drop(self, x) -> np.ndarray:
        """Nose-rail lowering below the running surface (hA at the TP, constant hH after H). [m]"""
        x = np.asarray(x, dtype=float)
        xc = np.clip(x, self.nose_key_x[0], self.nose_key_x[-1])
        return np.asarray(self._nose_drop(xc), dtype=float)

    def has_nose(self, x) -> np.ndarray:
        """True where the nose rail exists (behind the actual nose point). [-]"""
        return np.asarray(x, dtype=float) >= self.x_nose_point

    def check_flangeway(self, x) -> np.ndarray:
        """Check-rail flangeway along x (flared at both ends, +inf where there is no check rail). [m]"""
        d = self.design
        x = np.asarray(x, dtype=float)
        f = np.full(x.shape, np.inf)
        straight = (x >= d.check_start) & (x <= d.check_end)
        f[straight] = d.check_flangeway
        open_rate = (d.check_flare_flangeway - d.check_flangeway) / d.check_flare_length
        lead = (x < d.check_start) & (x >= d.check_start - d.check_flare_length)
        f[lead] = d.check_flangeway + (d.check_start - x[lead]) * open_rate
        trail = (x > d.check_end) & (x <= d.check_end + d.check_flare_length)
        f[trail] = d.check_flangeway + (x[trail] - d.check_end) * open_rate
        return f

    # ------------------------------------------------------------------ sections
    def wing_surface(self, x: float, u: np.ndarray) -> np.ndarray:
        """Top surface of the wing rail (the running rail before the throat) at x, rail-local u; ABSENT where
        there is no material. [m]"""
        u = np.asarray(u, dtype=float)
        return self._wing_row(float(self.wing_offset(x)), float(self.wing_lift(x)), u, _grid_key(u))

    def _wing_row(self, offset: float, lift: float, u: np.ndarray, ukey: bytes) -> np.ndarray:
        """Wing surface at gauge-face ``offset`` [m] and ``lift`` [m] on grid ``u`` (digest ``ukey``). [m]"""
        z, = _shape_cached(("wing", self._shape_key, offset, ukey), lambda: (self._rail(u - offset),))
        return np.where(z > ABSENT / 2, z + lift, ABSENT)

    def nose_surface(self, x: float, u: np.ndarray) -> np.ndarray:
        """Top surface of the nose rail at x (ABSENT everywhere before the actual nose point). [m]

        Two running-rail heads machined together at the nose's gauge faces u = 0 and u = w(x): the main head cut
        by the mirror of the gauge-side half at the diverging face, and the diverging head likewise; the top is
        the union of both. The nose height is the lowering of the nose top (its highest point) below the running
        surface, as in frog design drawings, so the crest of a narrow nose is placed at ``-h_nose(x)``."""
        u = np.asarray(u, dtype=float)
        if not self.has_nose(x):
            return np.full(u.shape, ABSENT)
        return self._nose_row(float(self.nose_width(x)), float(self.nose_drop(x)), u, _grid_key(u))

    def _nose_row(self, w: float, drop: float, u: np.ndarray, ukey: bytes) -> np.ndarray:
        """Nose surface of width ``w`` [m] lowered by ``drop`` [m] on grid ``u`` (digest ``ukey``) (nose present). [m]"""
        def build():
            z = self._nose_machined(w, u)
            return z - self._nose_crest(w), z > ABSENT / 2

        base, present = _shape_cached(("nose", self._shape_key, w, ukey), build)
        return np.where(present, base - drop, ABSENT)

    def _nose_shape(self, w: float, u: np.ndarray) -> np.ndarray:
        """The unmachined nose: two running heads cut at the gauge faces u = 0 and u = w. [m]"""
        main = np.minimum(self._rail(u), self._corner(w - u))
        div = np.minimum(self._corner(u), self._rail(w - u))
        return np.maximum(main, div)

    def _nose_fine(self, w: float):
        """Machined nose shape of width w on the fine grid of the running rail (cached per width). [m]"""
        key = round(w, 12)
        cache = self.__dict__.setdefault("_nose_cache", {})
        hit = cache.get(key)
        if hit is None:
            uu = self._rt_u
            z = machine_crest(uu, self._nose_shape(w, uu), self.design.nose_top_radius)
            hit = (z, (z > ABSENT / 2).astype(float))
            if len(cache) > 4096:
                cache.clear()
            cache[key] = hit
        return hit

    def _nose_machined(self, w: float, u: np.ndarray) -> np.ndarray:
        """Machined nose shape of width w at u, ABSENT without material (no ramps at its edges). [m]"""
        if self.design.nose_top_radius <= 0.0:
            return self._nose_shape(w, u)
        z, present = self._nose_fine(w)
        zi = np.interp(u, self._rt_u, z, left=ABSENT, right=ABSENT)
        full = np.interp(u, self._rt_u, present, left=0.0, right=0.0) > 1.0 - 1e-9
        return np.where(full, zi, ABSENT)

    def _nose_crest(self, w: float) -> float:
        """Height of the highest point of the unlowered, unmachined nose shape of width w (negative where the two
        gauge corners meet below the rail top). The nose height is defined at this design crest and removed; the
        machining (``nose_top_radius``) then only removes material below it. [m]"""
        uu = np.linspace(0.0, min(w, self.head_width), 401)
        return float(np.max(self._nose_shape(w, uu)))

    def x_plain(self, reach: float) -> float:
        """Smallest x behind the frog from which the frog side is plain running rail for a wheel whose profile
        reaches rail-local u <= ``reach``: key sections passed, wing and diverging head out of reach. [m]"""
        x_wing = (reach - self.design.wing_flangeway) / self.width_rate
        x_div = (reach + self.head_width) / self.width_rate
        return float(max(self.nose_key_x[-1], self.wing_key_x[-1], x_wing, x_div))

    def sections(self, x: np.ndarray, u: np.ndarray) -> dict[str, np.ndarray]:
        """Frog-side surfaces of all parts on the grid ``x`` (nx,) x ``u`` (nu,): ``{'wing': (nx, nu), 'nose': ...}``,
        ABSENT where a part has no material.

        Each part is interpolated along x between its own features (gauge-face position, lift/lowering, nose
        width), so edges stay sharp. [m]"""
        x = np.asarray(x, dtype=float).ravel()
        u = np.asarray(u, dtype=float)
        ukey = _grid_key(u)
        offset, lift, nose, width, drop = self._row_inputs(x)
        wing_s = np.empty((x.size, u.size))
        nose_s = np.full((x.size, u.size), ABSENT)
        for i in range(x.size):
            wing_s[i] = self._wing_row(float(offset[i]), float(lift[i]), u, ukey)
            if nose[i]:
                nose_s[i] = self._nose_row(float(width[i]), float(drop[i]), u, ukey)
        return {"wing": wing_s, "nose": nose_s}

    def _row_inputs(self, x: np.ndarray):
        """Everything a section row depends on besides the rail and the u grid, for rows ``x`` (nx,): wing
        gauge-face offset and lift, nose presence, width and lowering (the values ``wing_surface`` and
        ``nose_surface`` compute per row: element-wise arithmetic, so the same bits). [m]"""
        return self.wing_offset(x), self.wing_lift(x), self.has_nose(x), self.nose_width(x), self.nose_drop(x)

    def section_keys(self, x: np.ndarray, u: np.ndarray) -> list[bytes]:
        """One key per row of :meth:`sections` ``(x, u)``: rows with equal keys are bit-equal in every part,
        also across geometries of other designs (the key holds the rail as sampled, the machining radius, the
        u grid and the row's own offset, lift, nose width and lowering, which are all a row depends on); rows
        with different keys may still be equal. Lets the contact tables reuse a row's solution without sampling
        its surfaces."""
        x = np.asarray(x, dtype=float).ravel()
        head = self._shape_key + _grid_key(u)
        offset, lift, nose, width, drop = self._row_inputs(x)
        vals = np.stack((offset, lift, np.where(nose, width, 0.0), np.where(nose, drop, 0.0),
                         nose.astype(float)), axis=1)
        return [head + vals[i].tobytes() for i in range(x.size)]

    def x_features(self) -> list[float]:
        """Positions where the geometry changes abruptly and contact tables need a row: the throat, just before
        and at the actual nose point (where the nose appears), and every key section. [m]"""
        xs = [self.x_throat, self.x_nose_point - 1e-4, self.x_nose_point]
        return xs + list(self.wing_key_x) + list(self.nose_key_x)

    def describe(self) -> dict:
        """Plain-data description for provenance records."""
        from dataclasses import asdict

        return {"type": "parametric", **asdict(self.design)}

    def key_sections(self) -> dict[str, dict[str, np.ndarray]]:
        """Key-section positions [m] and values [m] of wing (A..K) and nose (A..H)."""
        return {
            "wing": {"x": self.wing_key_x.copy(), "lift": self.wing_key_h.copy(),
                     "labels": np.array(list("ABCDEFGHIJK"))},
            "nose": {"x": self.nose_key_x.copy(), "drop": self.nose_key_h.copy(),
                     "labels": np.array(list("ABCDEFGH"))},
        }
