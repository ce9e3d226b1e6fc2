"""Flexible track: discretely supported Timoshenko rails, reduced to their modes (``track.model = "flexible"``).

Model (per rail side: side 0 the stock rail, side 1 the frog side; ``docs/dynamics.md`` section 12)

- **Rail**: a Timoshenko beam (shear deformation and rotary inertia; the interdependent-interpolation element of
  Friedman & Kosmatka, Comput. Struct. 47 (1993) 473-481, whose static shapes are exact) in vertical bending
  ``(w, psi_y)`` and in lateral bending ``(v, psi_z)``; St Venant torsion ``phi`` with linear elements (warping
  neglected: the validity limit of the torsion is about 1 kHz, where the rail's warping and web bending start to
  matter; Knothe & Grassie, Vehicle Syst. Dyn. 22 (1993) 209-262). Bending and torsion about the centroid; the
  shear centre is taken at the centroid.
- **Supports**, one every ``spacing`` (sleeper or turnout bearer): vertically a rail pad (Kelvin) to the sleeper mass,
  the ballast spring/damper to the vibrating ballast mass, the subgrade spring/damper to ground (Zhai, Wang & Lin,
  J. Sound Vib. 270 (2004) 673-683); laterally the fastener (Kelvin) acting at the rail foot, ``l_rz`` below the
  centroid, so lateral bending and torsion are coupled; in roll the pad as a spring bed over the foot width
  (``k_pad w_f^2 / 12``). The sleepers are taken as laterally fixed (the lumped model's assumption).
- **Crossing side**: over the frog (the contact table's x range) the frog-side beam has the crossing's section:
  the cast or bolted crossing block carries about twice the rail's mass per length (120 kg/m, Kaewunruen et al.,
  *Handbook of Materials Failure Analysis*, 2016, ch. 6, section 2.3) on bearers of 600 kg (half, 300 kg, per rail
  seat: same source) every 0.6 m; its bending and torsional stiffness are taken as those of two 60 kg/m rails
  (the assumption of the lumped model, no published section values at hand).
- **Panel**: the beam covers the frog and a run-in and a run-out zone; wheels outside the panel run on the paper's
  equivalent rail masses (:mod:`frogmbs.model.rails`), and a wheel moves from one to the other through a blend zone
  where the rail displacement at the contact is ``u = cos(theta) u_lumped + sin(theta) u_beam(x)`` and the contact
  force is shared in the same ratios (virtual work consistent; ``cos^2 + sin^2 = 1`` keeps the static compliance
  when both tracks are equally stiff). Beyond the blend zones the beam continues by ``margin`` so that its free
  ends are neither felt statically nor reflect (shown by the receptance against a beam ten times longer).
- **Reduction**: the finite-element model of each side (rail nodes, sleepers, ballast masses) is reduced to its
  mass-normalised modes below ``f_cut`` (vertical and lateral/torsional sets separately); the modal damping matrix
  ``Phi^T C Phi`` is kept in full (the supports' damping is not proportional). A wheel load enters the modes through
  the element shape functions at the contact point.
- **Static correction** (``static_correction``): the cut vertical modes still respond to a wheel load, quasi-
  statically below their frequencies. Their share of the static flexibility at the contact point ``x``, the
  residual flexibility ``g(x) = N(x)^T (K^-1 - Phi Omega^-2 Phi^T) N(x)`` (``N`` the element shape functions), is
  added in series with the contact: the rail displacement at the contact is ``Phi(x) eta + g(x) f_z``. This is the
  mode-acceleration method (the static response of the truncated modes added to the modal one; Craig & Kurdila,
  *Fundamentals of Structural Dynamics*, 2nd ed., Wiley 2006; in track dynamics Knothe & Grassie 1993). It makes
  the static compliance exact and the receptance right up to about half the lowest cut frequency; the contact
  kernel solves the series connection (:mod:`frogmbs.model.flexkernel`). Laterally the correction is optional
  (``lateral_static_correction``: ``K_l^-1 - Phi_l Omega_l^-2 Phi_l^T`` on the lateral force and the roll moment);
  in the dataclass default it is off and the lateral model is valid to 300 Hz (its limit set by its modes and the
  fasteners' damping, ``docs/dynamics.md`` 12.2); with it, modes to 2.5 kHz, the relaxed creepage
  (``creep_relaxation``) and the rail's roll rate in the creepages (``roll_in_creepage``) to 620 Hz (12.10, 12.11):
  ``FlexibleTrack.for_lateral_model("modes_2500hz")``, the scenario default.

The independent reference is :func:`exact_receptance`: the same discretely supported beam solved exactly in the
frequency domain (Timoshenko equations integrated between supports by the matrix exponential of their state-space
form, supports as point impedances), no finite elements and no modes.

Everything here is pure numpy/numba (no Exudyn): the Exudyn side is in :mod:`frogmbs.model.assemble`.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
from numba import njit
from .. import _numba_cache  # noqa: F401  (before the kernels: their cache stamp)

from ..errors import InputError, check_range

__all__ = [
    "RailSection",
    "SupportParameters",
    "FlexibleTrack",
    "LATERAL_MODELS",
    "TrackPanel",
    "SideModel",
    "FlexibleTrackModel",
    "build_track_model",
    "exact_receptance",
    "support_impedance",
    "pinned_pinned_frequency",
    "track_receptance",
    "receptance_peaks",
    "support_cut_on",
    "effective_parameters",
    "jenkins_forces",
    "frog_extent",
]


@dataclass(frozen=True)
class RailSection:
    """Section of one rail (or of the crossing block) as a Timoshenko beam."""

    young: float = 2.059e11
    """Young's modulus (Zhai, Wang & Lin 2004). [Pa]"""
    shear_modulus: float = 8.08e10
    """Shear modulus (Hindawi Math. Probl. Eng. 2017, 5872419, Table 1). [Pa]"""
    shear_coefficient_vertical: float = 0.5329
    """Timoshenko shear coefficient, vertical bending (same source). [-]"""
    shear_coefficient_lateral: float = 0.5329
    """Timoshenko shear coefficient, lateral bending (no separate value at hand: the vertical one). [-]"""
    mass_per_length: float = 60.64
    """Mass per length (Zhai, Wang & Lin 2004). [kg/m]"""
    density: float = 7850.0
    """Steel density; area = mass_per_length / density. [kg/m^3]"""
    inertia_vertical: float = 3.217e-5
    """Second moment of area for vertical bending (Zhai, Wang & Lin 2004). [m^4]"""
    inertia_lateral: float = 5.24e-6
    """Second moment of area for lateral bending (Hindawi Adv. Civ. Eng. 2021, 8847633, Table 2). [m^4]"""
    torsion_stiffness: float = 1.9587e5
    """St Venant torsional stiffness GJ (Hindawi Shock Vib. 2019, 2015465, Table 2). [N m^2]"""
    polar_inertia: float = 3.741e-5
    """Polar second moment of area; roll inertia per length = density x this (Adv. Civ. Eng. 2021). [m^4]"""

    @property
    def area(self) -> float:
        """Cross-section area. [m^2]"""
        return self.mass_per_length / self.density

    def scaled(self, n: float, mass_per_length: float | None = None) -> "RailSection":
        """``n`` such sections acting as one beam (stiffness, inertia and mass times ``n``)."""
        return dataclasses.replace(
            self, mass_per_length=mass_per_length if mass_per_length is not None else n * self.mass_per_length,
            inertia_vertical=n * self.inertia_vertical, inertia_lateral=n * self.inertia_lateral,
            torsion_stiffness=n * self.torsion_stiffness, polar_inertia=n * self.polar_inertia)


@dataclass(frozen=True)
class SupportParameters:
    """One discrete support (per rail seat): pad, sleeper or bearer, ballast and subgrade, fastener."""

    spacing: float = 0.6
    """Support (sleeper) spacing (Zhai, Wang & Lin 2004). [m]"""
    pad_stiffness: float = 6.5e7
    """Rail pad vertical stiffness. [N/m]"""
    pad_damping: float = 7.5e4
    """Rail pad vertical damping. [N s/m]"""
    sleeper_mass: float = 125.5
    """Half-sleeper mass per rail seat. [kg]"""
    ballast_stiffness: float = 1.3775e8
    """Ballast stiffness per support. [N/m]"""
    ballast_damping: float = 5.88e4
    """Ballast damping per support. [N s/m]"""
    ballast_mass: float = 531.4
    """Vibrating ballast mass per support. [kg]"""
    subgrade_stiffness: float = 7.75e7
    """Subgrade stiffness per support. [N/m]"""
    subgrade_damping: float = 3.115e4
    """Subgrade damping per support. [N s/m]"""
    fastener_lateral_stiffness: float = 1.5e7
    """Fastener lateral stiffness (Hindawi Adv. Civ. Eng. 2021, 8847633, Table 2). [N/m]"""
    fastener_lateral_damping: float = 5.0e4
    """Fastener lateral damping (same source). [N s/m]"""
    foot_width: float = 0.150
    """Rail foot (pad) width: the pad's roll stiffness is ``k_pad w_f^2 / 12``. [m]"""
    lateral_support_depth: float = 0.081
    """Depth of the fastener's lateral action (rail foot) below the centroid. [m]"""

    def validate(self, name: str = "track") -> "SupportParameters":
        check_range(f"{name}.support_spacing", self.spacing, 0.3, 1.2, "m")
        for f in ("pad_stiffness", "ballast_stiffness", "subgrade_stiffness", "fastener_lateral_stiffness"):
            check_range(f"{name}.{f}", getattr(self, f), 0.0, 1e11, "N/m", low_open=True)
        for f in ("pad_damping", "ballast_damping", "subgrade_damping", "fastener_lateral_damping"):
            check_range(f"{name}.{f}", getattr(self, f), 0.0, 1e8, "N s/m")
        check_range(f"{name}.sleeper_mass", self.sleeper_mass, 0.0, 2000.0, "kg", low_open=True)
        check_range(f"{name}.ballast_mass", self.ballast_mass, 0.0, 5000.0, "kg", low_open=True)
        check_range(f"{name}.foot_width", self.foot_width, 0.05, 0.5, "m")
        check_range(f"{name}.lateral_support_depth", self.lateral_support_depth, 0.0, 0.3, "m")
        return self


#: Largest step with the rail's roll rate in the creepages (``FlexibleTrack.roll_in_creepage``). [s]
ROLL_CREEP_MAX_STEP = 5.0e-5
#: Turnout bearer under the crossing: 600 kg per bearer, half per rail seat (Kaewunruen et al. 2016, ch. 6).
CROSSING_BEARER_MASS = 300.0
#: Mass per length of the crossing block (same source). [kg/m]
CROSSING_MASS_PER_LENGTH = 120.0


#: The lateral models of ``track.lateral_model`` (:meth:`FlexibleTrack.for_lateral_model`), the scenario default
#: first.
LATERAL_MODELS = ("modes_2500hz", "modes_800hz")


@dataclass(frozen=True)
class FlexibleTrack:
    """Settings of the flexible track (scenario section ``[track]``, keys ``model``, ``support_spacing`` ...)."""

    rail: RailSection = field(default_factory=RailSection)
    """Section of each running rail (stock rail, and the frog side outside the crossing)."""
    crossing: RailSection | None = None
    """Section of the crossing block on the frog side over the frog; default: two rails of 120 kg/m."""
    support: SupportParameters = field(default_factory=SupportParameters)
    """Supports of plain track."""
    crossing_bearer_mass: float = CROSSING_BEARER_MASS
    """Bearer mass per rail seat under the crossing. [kg]"""
    elements_per_bay: int = 16
    """Timoshenko elements between two supports (16: the finite-element model itself is within 1 % of the exact
    receptance at the pinned-pinned resonance, where the element's dynamic error converges only as the element
    length squared: 3.7 % with 8, 0.9 % with 16, 0.2 % with 32; docs/dynamics.md 12.2). [-]"""
    f_cut_vertical: float = 4000.0
    """Vertical modes up to this frequency are kept (4 kHz: the pads' damping couples the kept modes to the cut
    ones, which the static correction does not carry; with modes to 3 kHz the receptance is up to 7 % off around
    the pinned-pinned resonance; docs/dynamics.md 12.2). Explicit RK4 at ``max_step`` = 1e-4 s is stable with
    it (``omega h`` = 2.5 < 2.8). [Hz]"""
    f_cut_lateral: float = 800.0
    """Lateral/torsional modes up to this frequency are kept (2.5 kHz with ``track.lateral_model =
    "modes_2500hz"``; docs/dynamics.md 12.10). [Hz]"""
    run_in: float = 0.6
    """Beam length before the frog (where its geometry starts to differ from plain track) on which every wheel is
    fully on the beam. [m]"""
    run_out: float = 1.2
    """Same after the frog's end (covers the P2 response, a quarter period of 30 Hz at 80 km/h, after an impact
    at the end). [m]"""
    blend: float = 2.4
    """Length of each blend zone between the equivalent rail mass and the beam. [m]"""
    margin: float = 1.2
    """Beam beyond each blend zone, to its free end. [m]"""
    max_step: float = 1.0e-4
    """Largest integration step on this track (explicit RK4 and the kept modes; docs/dynamics.md 12.4). [s]"""
    roll_in_creepage: bool = False
    """The rail's roll rate (torsion of the beam) enters the creepages through the velocity of the rail's material
    point at the contact (:mod:`frogmbs.model.wheelrail`, module notes, step 4). On in ``track.lateral_model =
    "modes_2500hz"`` (:meth:`for_lateral_model`, the scenario default): without it the creep force acts on the
    rail's roll with its full moment but its creepage does not see the roll's velocity, a contact dashpot that is
    not collocated and feeds the rail's lateral/torsional modes (docs/dynamics.md 12.11). Off in the dataclass
    default (``modes_800hz``): the rail head's
    lateral mass through the kept lateral/torsion modes is then 10-14 kg instead of 29-31 kg, and with the creep
    coupling (``f22 / V``, about 4e5 N s/m) explicit RK4 needs ``max_step`` <= 5e-5 s (``lambda h`` about 3.1 at
    1e-4 s, beyond RK4's 2.8; measured: docs/dynamics.md 12.4), twice the cost of a crossing; with
    ``creep_relaxation`` 1e-4 s is enough (the lateral forces within 0.8 % of those at 5e-5 s; 12.10). [-]"""
    static_correction: bool = True
    """Add the residual (static) flexibility of the cut vertical modes at each contact point, in series with the
    contact (the mode-acceleration method; module notes). [-]"""
    lateral_static_correction: bool = False
    """Add the residual flexibility of the cut lateral/torsional modes too (a 2x2 block on the lateral force and the
    roll moment at the contact, in series with it; module notes). With ``f_cut_lateral`` = 2.5 kHz it makes the
    lateral receptance valid through the lateral pinned-pinned band (``docs/dynamics.md`` 12.2, 12.10). [-]"""
    creep_relaxation: bool = False
    """Transient (relaxed) lateral creepage instead of the steady one (:mod:`frogmbs.model.wheelrail`, module notes,
    step 4; ``docs/dynamics.md`` 12.10): each contact's lateral creepage follows the kinematic one with the time
    constant ``l / V`` of its relaxation length ``l``, so the creep force tends to Mindlin's tangential contact
    stiffness at high frequency instead of a dashpot on the rail head. Needed with the lateral modes to 2.5 kHz:
    with the steady creep the rail head's creep mode is beyond explicit RK4 at 1e-4 s. [-]"""
    relaxation_length: float = 4.4e-3
    """Lateral relaxation length of the creep force ``l = f22 / k_t = c22 sqrt(a b) (2 - nu) / 8`` (Kalker's
    lateral creep coefficient ``f22 = c22 G a b`` over Mindlin's tangential stiffness of the contact ``k_t = 8 G
    sqrt(a b) / (2 - nu)``, the circular-contact formula with the equivalent radius ``sqrt(a b)``; Johnson, *Contact
    Mechanics*, 1985, sections 7.2 and 8.2): 4.4 mm for the nominal tread contact of the default wheel and rail
    (S1002 on 60 kg/m at 69.5 kN: a = 4.7 mm along the track, b = 10.0 mm, c22 = 2.99, nu = 0.28; docs/dynamics.md
    12.10). [m]"""

    def crossing_section(self) -> RailSection:
        return self.crossing or self.rail.scaled(2.0, CROSSING_MASS_PER_LENGTH)

    @classmethod
    def for_lateral_model(cls, name: str, **kwargs) -> "FlexibleTrack":
        """The track of the scenario key ``track.lateral_model`` (:data:`LATERAL_MODELS`), other fields from
        ``kwargs``:

        - ``"modes_2500hz"`` (the scenario default): lateral/torsional modes to 2.5 kHz with their static
          correction, the relaxed lateral creepage and the rail's roll rate in the creepages (Kalker's creepage:
          the relative velocity of the wheel's and the rail's material points at the contact). Without the roll
          rate the creep force acts on the rail's roll with its full moment but does not see the roll's velocity:
          a contact dashpot that is not collocated, which feeds energy into the rail's lateral/torsional modes
          (the 650-710 Hz ring of the diverging route; ``docs/dynamics.md`` 12.11);
        - ``"modes_800hz"``: the dataclass defaults (modes to 800 Hz, steady creepage without the roll rate; the
          lateral receptance valid to 300 Hz; 12.2)."""
        if name not in LATERAL_MODELS:
            raise InputError(f"track.lateral_model must be one of {', '.join(LATERAL_MODELS)}, got {name!r}")
        if name == "modes_2500hz":
            kwargs = dict(dict(f_cut_lateral=2500.0, lateral_static_correction=True, creep_relaxation=True,
                               roll_in_creepage=True), **kwargs)
        return cls(**kwargs)

    def validate(self) -> "FlexibleTrack":
        self.support.validate("track")
        for name, sec in (("rail", self.rail), ("crossing", self.crossing_section())):
            for f in ("young", "shear_modulus"):
                check_range(f"track.{name}.{f}", getattr(sec, f), 1e9, 1e12, "Pa")
            check_range(f"track.{name}.mass_per_length", sec.mass_per_length, 1.0, 1000.0, "kg/m")
            for f in ("inertia_vertical", "inertia_lateral", "polar_inertia"):
                check_range(f"track.{name}.{f}", getattr(sec, f), 0.0, 1e-2, "m^4", low_open=True)
            check_range(f"track.{name}.torsion_stiffness", sec.torsion_stiffness, 0.0, 1e9, "N m^2",
                        low_open=True)
        check_range("track.crossing_bearer_mass", self.crossing_bearer_mass, 0.0, 2000.0, "kg", low_open=True)
        if int(self.elements_per_bay) != self.elements_per_bay or not 2 <= self.elements_per_bay <= 32 \
                or self.elements_per_bay % 2:
            raise InputError(f"track.elements_per_bay must be an even integer in [2, 32], got "
                             f"{self.elements_per_bay!r}")
        check_range("track.f_cut_vertical", self.f_cut_vertical, 500.0, 20000.0, "Hz")
        check_range("track.f_cut_lateral", self.f_cut_lateral, 300.0, 20000.0, "Hz")
        check_range("track.max_step", self.max_step, 1e-6, 2e-3, "s")
        check_range("track.relaxation_length", self.relaxation_length, 0.0, 0.1, "m", low_open=True)
        if self.roll_in_creepage and not self.creep_relaxation and self.max_step > ROLL_CREEP_MAX_STEP:
            raise InputError(f"track.max_step must be at most {ROLL_CREEP_MAX_STEP:g} s with track.roll_in_creepage "
                             f"and the steady creepage (explicit RK4 and the rail head's roll in the creepages; with "
                             f"track.creep_relaxation 1e-4 s is enough), got {self.max_step!r} s")
        d = self.support.spacing
        for f in ("run_in", "run_out"):
            check_range(f"track.{f}", getattr(self, f), 0.0, 50.0, "m")
        for f in ("blend", "margin"):
            v = getattr(self, f)
            if not (math.isfinite(v) and v >= 2 * d - 1e-12):
                raise InputError(f"track.{f} must be at least two support spacings ({2 * d:g} m with "
                                 f"track.support_spacing = {d:g} m), got {v!r} m")
        return self


# ------------------------------------------------------------------------------------------------ elements
@lru_cache(maxsize=256)
def _timoshenko_element(L: float, EI: float, kGA: float, rhoA: float, rhoI: float):
    """Stiffness and consistent mass (with rotary inertia) of the IIE Timoshenko element, dofs (w1, psi1, w2, psi2).
    Cached (a panel has a few distinct elements): the returned arrays are read-only."""
    ph = 12.0 * EI / (kGA * L * L)
    g, wts = np.polynomial.legendre.leggauss(5)
    xi = 0.5 * (g + 1.0)
    wts = 0.5 * wts * L
    K = np.zeros((4, 4))
    M = np.zeros((4, 4))
    for x, wq in zip(xi, wts):
        Nw, dNw, Np, dNp = _iie_shapes(x, L, ph)
        gam = dNw - Np
        K += wq * (EI * np.outer(dNp, dNp) + kGA * np.outer(gam, gam))
        M += wq * (rhoA * np.outer(Nw, Nw) + rhoI * np.outer(Np, Np))
    K.flags.writeable = False
    M.flags.writeable = False
    return K, M


def _iie_shapes(x: float, L: float, ph: float):
    """IIE shape functions at xi = x in [0, 1]: w, dw/ds, psi, dpsi/ds (s the coordinate along the element)."""
    c = 1.0 / (1.0 + ph)
    Nw = c * np.array([2 * x ** 3 - 3 * x ** 2 - ph * x + 1 + ph,
                       L * (x ** 3 - (2 + ph / 2) * x ** 2 + (1 + ph / 2) * x),
                       -2 * x ** 3 + 3 * x ** 2 + ph * x,
                       L * (x ** 3 - (1 - ph / 2) * x ** 2 - ph / 2 * x)])
    dNw = c * np.array([6 * x ** 2 - 6 * x - ph,
                        L * (3 * x ** 2 - (4 + ph) * x + (1 + ph / 2)),
                        -6 * x ** 2 + 6 * x + ph,
                        L * (3 * x ** 2 - (2 - ph) * x - ph / 2)]) / L
    Np = c * np.array([6 * (x * x - x) / L, 3 * x * x - (4 + ph) * x + 1 + ph, -6 * (x * x - x) / L,
                       3 * x * x - (2 - ph) * x])
    dNp = c * np.array([6 * (2 * x - 1) / L, 6 * x - (4 + ph), -6 * (2 * x - 1) / L, 6 * x - (2 - ph)]) / L
    return Nw, dNw, Np, dNp


#: Points per element of the tabulated interior flexibility (:func:`_interior_flexibility`). [-]
N_INTERIOR = 65


def _interior_flexibility(L: float, EI: float, kGA: float, n: int = N_INTERIOR) -> np.ndarray:
    """Point flexibility of one element clamped at both ends, at ``n`` equally spaced points ``xi = 0..1``.

    A point load inside an element enters the nodes through the shape functions, which are the element's exact
    homogeneous solutions; the consistent nodal loads are then its clamped-end reactions (Betti), so the exact
    static displacement under the load is the nodal interpolation plus the deflection of the clamped-clamped
    element under the load. That deflection is computed exactly with two IIE elements meeting at the load point
    (exact static shapes, no interior load). It vanishes at the nodes. [m/N]"""
    out = np.zeros(n)
    for i in range(1, n - 1):
        a = L * i / (n - 1)
        ka, _ = _timoshenko_element(a, EI, kGA, 1.0, 1.0)
        kb, _ = _timoshenko_element(L - a, EI, kGA, 1.0, 1.0)
        out[i] = np.linalg.inv(ka[2:, 2:] + kb[:2, :2])[0, 0]
    return out


# ------------------------------------------------------------------------------------------------ panel
@dataclass(frozen=True)
class TrackPanel:
    """Geometry of the flexible panel along the kernel's x (the direction of travel). [m]"""

    x_start: float
    """Free end at the start (the beam runs from here). [m]"""
    supports: np.ndarray = field(compare=False)
    """Support positions. [m]"""
    nodes: np.ndarray = field(compare=False)
    """Beam node positions. [m]"""
    blend_in: tuple[float, float] = (0.0, 0.0)
    """Blend zone from the equivalent rail to the beam. [m]"""
    blend_out: tuple[float, float] = (0.0, 0.0)
    """Blend zone back to the equivalent rail. [m]"""
    crossing: tuple[float, float] = (0.0, 0.0)
    """Range of the crossing section on the frog side. [m]"""


def panel_layout(track: FlexibleTrack, x_frog: tuple[float, float], crossing: tuple[float, float] | None = None
                 ) -> TrackPanel:
    """Supports, nodes and zones of a panel around the frog range ``x_frog`` (kernel frame). [m]"""
    d = track.support.spacing
    a = x_frog[0] - track.run_in
    b = x_frog[1] + track.run_out
    bi = (a - track.blend, a)
    bo = (b, b + track.blend)
    # supports every d from the first one, half a bay inside the beam's free end; the beam covers the margins
    n_bays = int(math.ceil((bo[1] + track.margin - (bi[0] - track.margin)) / d - 1e-9))
    s0 = bi[0] - track.margin + 0.5 * d
    supports = s0 + d * np.arange(n_bays)
    ne = int(track.elements_per_bay)
    x0 = s0 - 0.5 * d
    nodes = x0 + (d / ne) * np.arange(n_bays * ne + 1)
    return TrackPanel(x_start=x0, supports=supports, nodes=nodes, blend_in=bi, blend_out=bo,
                      crossing=tuple(crossing) if crossing is not None else tuple(x_frog))


@dataclass
class SideModel:
    """Reduced model of one rail side: modes and what the contact kernel needs to evaluate them at a point."""

    omega: np.ndarray
    """Natural circular frequencies of the kept modes, vertical set then lateral set. [rad/s]"""
    damping: np.ndarray
    """Modal damping matrix Phi^T C Phi (block diagonal: vertical, lateral). [1/s]"""
    n_vertical: int
    """Number of vertical modes (the first ones). [-]"""
    # nodal mode values: vertical (w, psi_y), lateral (v, psi_z, phi); shape (n_nodes, n_modes_of_the_set)
    w: np.ndarray
    py: np.ndarray
    v: np.ndarray
    pz: np.ndarray
    phi: np.ndarray
    ph_v: np.ndarray
    """Shear parameter 12 EI / (kGA L^2) of each element, vertical. [-]"""
    ph_l: np.ndarray
    """Same, lateral. [-]"""
    rv: np.ndarray = field(default_factory=lambda: np.zeros((0, 4, 4)), repr=False)
    """Residual flexibility of the cut vertical modes on each element's rail dofs ``(w1, psi1, w2, psi2)``:
    the block of ``K^-1 - Phi Omega^-2 Phi^T`` (module notes; zero without ``static_correction``). [m/N, 1/N, 1/(N m)]"""
    ci: np.ndarray = field(default_factory=lambda: np.zeros((0, N_INTERIOR)), repr=False)
    """Interior flexibility of each element at ``N_INTERIOR`` equally spaced points (:func:`_interior_flexibility`;
    zero without ``static_correction``). [m/N]"""
    fe: dict = field(default_factory=dict, repr=False)
    """Of the full finite-element model: the node count ``nn``, the element data and the kept mode shapes ``Vv``,
    ``Vl`` on all its dofs; its dense matrices are rebuilt on demand (:meth:`FlexibleTrackModel.fe_matrices`)."""
    rl: np.ndarray = field(default_factory=lambda: np.zeros((0, 6, 6)), repr=False)
    """Residual flexibility of the cut lateral/torsional modes on each element's dofs ``(v1, psi1, phi1, v2, psi2,
    phi2)``: the block of ``K_l^-1 - Phi_l Omega_l^-2 Phi_l^T`` (empty without ``lateral_static_correction``).
    [m/N, 1/N, 1/(N m)]"""


def _assemble_side(track: FlexibleTrack, panel: TrackPanel, frog_side: bool):
    """Finite-element matrices of one side: vertical (rail w, psi; sleepers; ballast) and lateral (v, psi_z, phi)."""
    nodes = panel.nodes
    nn = nodes.size
    ne = nn - 1
    sp = track.support
    rail = track.rail
    cross = track.crossing_section()
    # vertical: rail 2 nn dofs, then sleepers, then ballast masses
    ns = panel.supports.size
    nv = 2 * nn + 2 * ns
    Kv = np.zeros((nv, nv))
    Mv = np.zeros((nv, nv))
    Cv = np.zeros((nv, nv))
    nl = 3 * nn
    Kl = np.zeros((nl, nl))
    Ml = np.zeros((nl, nl))
    Cl = np.zeros((nl, nl))
    ph_v = np.zeros(ne)
    ph_l = np.zeros(ne)
    elem_v = []
    for e in range(ne):
        L = nodes[e + 1] - nodes[e]
        xm = 0.5 * (nodes[e] + nodes[e + 1])
        sec = cross if (frog_side and panel.crossing[0] <= xm <= panel.crossing[1]) else rail
        A = sec.area
        E, G, rho = sec.young, sec.shear_modulus, sec.density
        # vertical
        kGA = sec.shear_coefficient_vertical * G * A
        ke, me = _timoshenko_element(L, E * sec.inertia_vertical, kGA, sec.mass_per_length,
                                     rho * sec.inertia_vertical)
        ph_v[e] = 12.0 * E * sec.inertia_vertical / (kGA * L * L)
        elem_v.append((L, E * sec.inertia_vertical, kGA))
        idx = [2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3]
        Kv[np.ix_(idx, idx)] += ke
        Mv[np.ix_(idx, idx)] += me
        # lateral bending (v, psi_z) and torsion phi: dofs 3 n + (0, 1, 2)
        kGA = sec.shear_coefficient_lateral * G * A
        ke, me = _timoshenko_element(L, E * sec.inertia_lateral, kGA, sec.mass_per_length,
                                     rho * sec.inertia_lateral)
        ph_l[e] = 12.0 * E * sec.inertia_lateral / (kGA * L * L)
        idx = [3 * e, 3 * e + 1, 3 * e + 3, 3 * e + 4]
        Kl[np.ix_(idx, idx)] += ke
        Ml[np.ix_(idx, idx)] += me
        it = [3 * e + 2, 3 * e + 5]
        Kl[np.ix_(it, it)] += sec.torsion_stiffness / L * np.array([[1.0, -1.0], [-1.0, 1.0]])
        Ml[np.ix_(it, it)] += rho * sec.polar_inertia * L / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])
    ne_bay = int(track.elements_per_bay)
    lz = sp.lateral_support_depth
    kt = sp.pad_stiffness * sp.foot_width ** 2 / 12.0
    ct = sp.pad_damping * sp.foot_width ** 2 / 12.0
    for k, xs in enumerate(panel.supports):
        i = ne_bay * k + ne_bay // 2
        assert abs(nodes[i] - xs) < 1e-9
        iw = 2 * i
        isl = 2 * nn + k
        iba = 2 * nn + ns + k
        m_sl = track.crossing_bearer_mass if (frog_side and panel.crossing[0] <= xs <= panel.crossing[1]) \
            else sp.sleeper_mass
        for (a, b, kk, cc) in ((iw, isl, sp.pad_stiffness, sp.pad_damping),
                               (isl, iba, sp.ballast_stiffness, sp.ballast_damping)):
            for (mat, val) in ((Kv, kk), (Cv, cc)):
                mat[a, a] += val
                mat[b, b] += val
                mat[a, b] -= val
                mat[b, a] -= val
        Kv[iba, iba] += sp.subgrade_stiffness
        Cv[iba, iba] += sp.subgrade_damping
        Mv[isl, isl] += m_sl
        Mv[iba, iba] += sp.ballast_mass
        # lateral: fastener on (v + lz phi), pad roll spring on phi
        iv, ip = 3 * i, 3 * i + 2
        g = np.zeros(nl)
        g[iv] = 1.0
        g[ip] = lz
        sel = [iv, ip]
        Kl[np.ix_(sel, sel)] += sp.fastener_lateral_stiffness * np.outer(g[sel], g[sel])
        Cl[np.ix_(sel, sel)] += sp.fastener_lateral_damping * np.outer(g[sel], g[sel])
        Kl[ip, ip] += kt
        Cl[ip, ip] += ct
    return dict(Kv=Kv, Mv=Mv, Cv=Cv, Kl=Kl, Ml=Ml, Cl=Cl, ph_v=ph_v, ph_l=ph_l, nn=nn, elem_v=elem_v)


def _modes(K, M, f_cut):
    """Mass-normalised modes below ``f_cut`` (only those are computed: LAPACK's subset driver, 2-3x faster than
    the full decomposition for the 600-900 dofs of a side with 16 elements per bay). [rad/s, -]"""
    import scipy.linalg as sl

    w2, V = sl.eigh(K, M, subset_by_value=(-np.inf, (2.0 * math.pi * f_cut) ** 2), driver="gvx")
    w2 = np.maximum(w2, 0.0)
    return np.sqrt(w2), V


def build_side(track: FlexibleTrack, panel: TrackPanel, frog_side: bool) -> SideModel:
    """Reduced model of one side (module notes)."""
    fe = _assemble_side(track, panel, frog_side)
    nn = fe["nn"]
    wv, Vv = _modes(fe["Kv"], fe["Mv"], track.f_cut_vertical)
    wl, Vl = _modes(fe["Kl"], fe["Ml"], track.f_cut_lateral)
    nvm, nlm = wv.size, wl.size
    D = np.zeros((nvm + nlm, nvm + nlm))
    D[:nvm, :nvm] = Vv.T @ fe["Cv"] @ Vv
    D[nvm:, nvm:] = Vl.T @ fe["Cl"] @ Vl
    ne = nn - 1
    rv = np.zeros((ne, 4, 4))
    if track.static_correction:
        # residual flexibility on the rail dofs: the full static flexibility minus that of the kept modes
        Fr = np.linalg.inv(fe["Kv"])[:2 * nn, :2 * nn] - (Vv[:2 * nn] / wv ** 2) @ Vv[:2 * nn].T
        for e in range(ne):
            rv[e] = Fr[2 * e: 2 * e + 4, 2 * e: 2 * e + 4]
    rl = np.zeros((0, 6, 6))
    if track.lateral_static_correction:
        Fl = np.linalg.inv(fe["Kl"]) - (Vl / wl ** 2) @ Vl.T
        rl = np.stack([Fl[3 * e: 3 * e + 6, 3 * e: 3 * e + 6] for e in range(ne)])
    ci = np.zeros((ne, N_INTERIOR))
    if track.static_correction:
        cache = {}
        for e in range(ne):
            key = tuple(round(float(v), 12) for v in fe["elem_v"][e])
            if key not in cache:
                cache[key] = _interior_flexibility(*fe["elem_v"][e])
            ci[e] = cache[key]
    return SideModel(
        omega=np.concatenate([wv, wl]), damping=D, n_vertical=nvm,
        w=np.ascontiguousarray(Vv[0:2 * nn:2]), py=np.ascontiguousarray(Vv[1:2 * nn:2]),
        v=np.ascontiguousarray(Vl[0::3]), pz=np.ascontiguousarray(Vl[1::3]), phi=np.ascontiguousarray(Vl[2::3]),
        ph_v=fe["ph_v"], ph_l=fe["ph_l"], rv=rv, ci=ci,
        fe={k: v for k, v in dict(fe, Vv=Vv, Vl=Vl).items() if k not in _DENSE_FE}, rl=rl,
    )


#: The dense finite-element matrices of a side (107 MB for both sides of the No. 12 panel at 16 elements per
#: bay): not kept in the cached model (:func:`build_track_model`), rebuilt by :meth:`FlexibleTrackModel.fe_matrices`.
_DENSE_FE = ("Kv", "Mv", "Cv", "Kl", "Ml", "Cl")


@njit(cache=True)
def _hermite(x, L, ph):
    c = 1.0 / (1.0 + ph)
    return (c * (2 * x ** 3 - 3 * x ** 2 - ph * x + 1 + ph),
            c * L * (x ** 3 - (2 + ph / 2) * x ** 2 + (1 + ph / 2) * x),
            c * (-2 * x ** 3 + 3 * x ** 2 + ph * x),
            c * L * (x ** 3 - (1 - ph / 2) * x ** 2 - ph / 2 * x))


@njit(cache=True)
def shape_row_nb(x, x0, dx, n_el, ph_v, ph_l, w, py, v, pz, phi, row):
    """Mode values at ``x`` of one side: row[0, :] lateral v, row[1, :] vertical w, row[2, :] roll phi.

    ``row`` has shape (3, n_modes) with the vertical set first; zero outside the beam. Returns False outside.
    """
    for a in range(3):
        for k in range(row.shape[1]):
            row[a, k] = 0.0
    f = (x - x0) / dx
    if f < 0.0 or f > n_el:
        return False
    e = min(int(f), n_el - 1)
    xi = f - e
    nv = w.shape[1]
    n1, n2, n3, n4 = _hermite(xi, dx, ph_v[e])
    for k in range(nv):
        row[1, k] = n1 * w[e, k] + n2 * py[e, k] + n3 * w[e + 1, k] + n4 * py[e + 1, k]
    m1, m2, m3, m4 = _hermite(xi, dx, ph_l[e])
    for k in range(v.shape[1]):
        row[0, nv + k] = m1 * v[e, k] + m2 * pz[e, k] + m3 * v[e + 1, k] + m4 * pz[e + 1, k]
        row[2, nv + k] = (1.0 - xi) * phi[e, k] + xi * phi[e + 1, k]
    return True


@njit(cache=True)
def residual_nb(x, x0, dx, n_el, ph_v, rv, ci):
    """Residual vertical flexibility of one side at ``x``: ``g(x) = N(x)^T R_e N(x)`` of the cut modes plus the
    element's interior flexibility ``c_e(xi)`` (module notes; zero outside the beam). [m/N]"""
    f = (x - x0) / dx
    if f < 0.0 or f > n_el:
        return 0.0
    e = min(int(f), n_el - 1)
    xi = f - e
    n = _hermite(xi, dx, ph_v[e])
    g = 0.0
    for a in range(4):
        for b in range(4):
            g += n[a] * rv[e, a, b] * n[b]
    u = xi * (ci.shape[1] - 1)
    k = min(int(u), ci.shape[1] - 2)
    t = u - k
    return g + (1.0 - t) * ci[e, k] + t * ci[e, k + 1]


@njit(cache=True)
def residual_lateral_nb(x, x0, dx, n_el, ph_l, rl, out):
    """Residual lateral/roll flexibility of one side at ``x`` (:attr:`SideModel.rl`): ``out`` (2, 2) gets ``n_a^T
    R_e n_b`` for the lateral force (``a = 0``, through the lateral bending shape functions) and the roll moment
    (``a = 1``, the torsion's linear ones); zero outside the beam or without the correction. [m/N, 1/N, 1/(N m)]"""
    for a in range(2):
        for b in range(2):
            out[a, b] = 0.0
    f = (x - x0) / dx
    if rl.shape[0] == 0 or f < 0.0 or f > n_el:
        return
    e = min(int(f), n_el - 1)
    xi = f - e
    m1, m2, m3, m4 = _hermite(xi, dx, ph_l[e])
    # n_f = (m1, m2, 0, m3, m4, 0) and n_m = (0, 0, 1 - xi, 0, 0, xi): the sums over the entries that are not zero
    # by construction, in the order of (i, j) (a finite term times an exact zero adds nothing to a sum that starts
    # at +0, so these are the bits of the sums over all 36)
    nf = (m1, m2, m3, m4)
    jf = (0, 1, 3, 4)
    nm = (1.0 - xi, xi)
    jm = (2, 5)
    r = rl[e]
    a00 = 0.0
    a01 = 0.0
    for i in range(4):
        ri = r[jf[i]]
        fi = nf[i]
        for j in range(4):
            a00 += fi * ri[jf[j]] * nf[j]
        for j in range(2):
            a01 += fi * ri[jm[j]] * nm[j]
    a11 = 0.0
    for i in range(2):
        ri = r[jm[i]]
        for j in range(2):
            a11 += nm[i] * ri[jm[j]] * nm[j]
    out[0, 0] = a00
    out[0, 1] = a01
    out[1, 0] = a01
    out[1, 1] = a11


@dataclass
class FlexibleTrackModel:
    """Both sides of the panel, reduced, with the packed arrays of the contact wrapper."""

    track: FlexibleTrack
    panel: TrackPanel
    sides: tuple[SideModel, SideModel]

    @property
    def n_modes(self) -> int:
        return int(sum(s.omega.size for s in self.sides))

    def offsets(self) -> tuple[int, int]:
        return 0, int(self.sides[0].omega.size)

    def blend(self, x: float) -> tuple[float, float]:
        """(a, b): weights of the equivalent rail and of the beam at ``x``. [-]"""
        return _blend_nb(x, np.array([*self.panel.blend_in, *self.panel.blend_out]))

    def shape_rows(self, s: int, x: float) -> np.ndarray:
        side = self.sides[s]
        row = np.zeros((3, side.omega.size))
        p = self.panel
        shape_row_nb(float(x), p.nodes[0], p.nodes[1] - p.nodes[0], p.nodes.size - 1, side.ph_v, side.ph_l,
                     side.w, side.py, side.v, side.pz, side.phi, row)
        return row

    def residual(self, s: int, x: float) -> float:
        """Residual vertical flexibility of the cut modes at ``x`` (module notes; 0 without the correction). [m/N]"""
        p = self.panel
        return float(residual_nb(float(x), p.nodes[0], p.nodes[1] - p.nodes[0], p.nodes.size - 1,
                                 self.sides[s].ph_v, self.sides[s].rv, self.sides[s].ci))

    def residual_lateral(self, s: int, x: float) -> np.ndarray:
        """Residual lateral/roll flexibility at ``x``: 2x2 for (lateral force, roll moment); zero without
        ``lateral_static_correction``. [m/N, 1/N, 1/(N m)]"""
        p = self.panel
        out = np.zeros((2, 2))
        side = self.sides[s]
        residual_lateral_nb(float(x), p.nodes[0], p.nodes[1] - p.nodes[0], p.nodes.size - 1, side.ph_l, side.rl, out)
        return out

    def receptance(self, s: int, x: float, freqs, direction: str = "vertical") -> np.ndarray:
        """Point receptance of the reduced model at ``x`` (vertical ``w``, lateral ``v`` or roll), with the residual
        flexibility in series as the contact sees it (vertically, and laterally with
        ``lateral_static_correction``; module notes). [m/N, rad/N m]"""
        side = self.sides[s]
        r = self.shape_rows(s, x)[{"lateral": 0, "vertical": 1, "roll": 2}[direction]]
        blk = slice(0, side.n_vertical) if direction == "vertical" else slice(side.n_vertical, side.omega.size)
        r = r[blk]
        D = side.damping[blk, blk]
        W2 = np.diag(side.omega[blk] ** 2)
        out = np.empty(len(freqs), dtype=complex)
        for i, f in enumerate(freqs):
            om = 2 * math.pi * f
            A = W2 - om * om * np.eye(r.size) + 1j * om * D
            out[i] = r @ np.linalg.solve(A, r)
        if direction == "vertical":
            out += self.residual(s, x)
        else:
            k = 0 if direction == "lateral" else 1
            out += self.residual_lateral(s, x)[k, k]
        return out

    def pack(self):
        """Arrays for the compiled wrapper: per side the nodal mode values padded to the same width."""
        p = self.panel
        n = max(s.omega.size for s in self.sides)
        nn = p.nodes.size
        arr = np.zeros((2, 5, nn, n))
        ph = np.zeros((2, 2, nn - 1))
        nvert = np.zeros(2, dtype=np.int64)
        nmod = np.zeros(2, dtype=np.int64)
        for s, side in enumerate(self.sides):
            nv = side.n_vertical
            nl = side.omega.size - nv
            arr[s, 0, :, :nv] = side.w
            arr[s, 1, :, :nv] = side.py
            arr[s, 2, :, :nl] = side.v
            arr[s, 3, :, :nl] = side.pz
            arr[s, 4, :, :nl] = side.phi
            ph[s, 0] = side.ph_v
            ph[s, 1] = side.ph_l
            nvert[s] = nv
            nmod[s] = side.omega.size
        geo = np.array([p.nodes[0], p.nodes[1] - p.nodes[0], nn - 1, *p.blend_in, *p.blend_out])
        return arr, ph, nvert, nmod, geo

    def fe_matrices(self, s: int) -> dict:
        """The full finite-element matrices of side ``s`` (``Kv, Mv, Cv`` vertical, ``Kl, Ml, Cl`` lateral and
        ``nn``), assembled anew as :func:`build_side` did (the reduced model does not keep them: a cached model stays
        about 6 MB instead of 111 MB). [N/m, kg, N s/m]"""
        return _assemble_side(self.track, self.panel, s == 1)

    def pack_residual(self) -> tuple[np.ndarray, np.ndarray]:
        """Residual flexibility of both sides: blocks (2, n_elements, 4, 4) and interior tables (2, n_elements,
        N_INTERIOR) (:attr:`SideModel.rv`, :attr:`SideModel.ci`)."""
        return (np.ascontiguousarray(np.stack([s.rv for s in self.sides])),
                np.ascontiguousarray(np.stack([s.ci for s in self.sides])))

    def pack_residual_lateral(self) -> np.ndarray:
        """Lateral residual blocks of both sides (2, n_elements, 6, 6), or (2, 0, 6, 6) without the correction."""
        if not self.sides[0].rl.size:
            return np.zeros((2, 0, 6, 6))
        return np.ascontiguousarray(np.stack([s.rl for s in self.sides]))


@njit(cache=True)
def _blend_nb(x, zones):
    """Weights (a, b) = (cos theta, sin theta) of the equivalent rail and the beam (module notes)."""
    if x <= zones[0] or x >= zones[3]:
        return 1.0, 0.0
    if x < zones[1]:
        u = (x - zones[0]) / (zones[1] - zones[0])
    elif x <= zones[2]:
        return 0.0, 1.0
    else:
        u = (zones[3] - x) / (zones[3] - zones[2])
    s = u * u * (3.0 - 2.0 * u)  # smoothstep: continuous slope at both ends
    th = 0.5 * math.pi * s
    return math.cos(th), math.sin(th)


def build_track_model(track: FlexibleTrack, x_frog: tuple[float, float],
                      crossing: tuple[float, float] | None = None) -> FlexibleTrackModel:
    """The reduced flexible track for a frog whose geometry differs from plain track over ``x_frog`` (kernel
    frame), with the crossing section over ``crossing`` (default ``x_frog``). Cached by everything it depends on
    (the track settings, the frog's extent and the crossing range; not the frog's geometry): the eight most recent,
    about 6 MB each, per process, so an optimisation builds it once per worker. [m]"""
    track.validate()
    cr = None if crossing is None else (float(crossing[0]), float(crossing[1]))
    return _build_cached(track, (float(x_frog[0]), float(x_frog[1])), cr)


@lru_cache(maxsize=8)
def _build_cached(track: FlexibleTrack, x_frog: tuple[float, float], crossing) -> FlexibleTrackModel:
    panel = panel_layout(track, x_frog, crossing)
    # one BLAS thread: these few-hundred-dof eigenproblems are 10-100x slower with two threads on a loaded
    # machine (measured; threadpoolctl comes with scikit-learn, a dependency)
    import scipy.linalg  # noqa: F401  (loaded before the limit is set: threadpoolctl limits loaded libraries)

    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - without it the build is only slower
        from contextlib import nullcontext as threadpool_limits
    with threadpool_limits(1):
        sides = (build_side(track, panel, False), build_side(track, panel, True))
    return FlexibleTrackModel(track=track, panel=panel, sides=sides)


# ------------------------------------------------------------------------------------------------ reference
def support_impedance(sp: SupportParameters, omega: float, sleeper_mass: float | None = None) -> complex:
    """Dynamic stiffness of one vertical support seen from the rail (pad - sleeper - ballast - subgrade). [N/m]"""
    kp = sp.pad_stiffness + 1j * omega * sp.pad_damping
    kb = sp.ballast_stiffness + 1j * omega * sp.ballast_damping
    kg = sp.subgrade_stiffness + 1j * omega * sp.subgrade_damping
    ms = sp.sleeper_mass if sleeper_mass is None else sleeper_mass
    zb = kb + kg - omega ** 2 * sp.ballast_mass
    zs = kp + kb - omega ** 2 * ms - kb * kb / zb
    return kp - kp * kp / zs


def _state_matrix(direction: str, sec: RailSection, omega: float) -> np.ndarray:
    """State-space matrix A(omega) of y' = A y for the free beam between supports.

    vertical: y = (w, psi, M, Q); lateral: y = (v, psi, M, Q, phi, T) with torsion (phi' = T/GJ, T' = -rho I0
    omega^2 phi). Q = kGA (w' - psi), M = EI psi'.
    """
    E, G, rho = sec.young, sec.shear_modulus, sec.density
    w2 = omega * omega
    if direction == "vertical":
        EI, kGA = E * sec.inertia_vertical, sec.shear_coefficient_vertical * G * sec.area
        rI = rho * sec.inertia_vertical
    else:
        EI, kGA = E * sec.inertia_lateral, sec.shear_coefficient_lateral * G * sec.area
        rI = rho * sec.inertia_lateral
    A = np.zeros((6, 6) if direction != "vertical" else (4, 4), dtype=complex)
    A[0, 1] = 1.0
    A[0, 3] = 1.0 / kGA
    A[1, 2] = 1.0 / EI
    A[2, 1] = -rI * w2
    A[2, 3] = -1.0
    A[3, 0] = -sec.mass_per_length * w2
    if direction != "vertical":
        A[4, 5] = 1.0 / sec.torsion_stiffness
        A[5, 4] = -rho * sec.polar_inertia * w2
    return A


def exact_receptance(track: FlexibleTrack, supports: np.ndarray, x_ends: tuple[float, float], x_load: float,
                     freqs, direction: str = "vertical", section: RailSection | None = None) -> np.ndarray:
    """Point receptance of a discretely supported free-free Timoshenko beam, solved exactly (no FE, no modes).

    Between the points of interest (supports, load point, ends) the beam's state ``y`` obeys ``y' = A(omega) y``,
    integrated exactly by ``expm(A L)``; at a support the shear force jumps by the support's impedance times the
    displacement (vertical: :func:`support_impedance`; lateral: the fastener at the foot and the pad's roll
    spring), at the load point by the unit force; both ends are free. All segment states are solved together
    (multiple shooting), which stays well conditioned for long beams.

    Returns the receptance (complex) at the load point: vertical ``w/F`` or lateral ``v/F``. [m/N]
    """
    import scipy.linalg as sl

    sec = section or track.rail
    sp = track.support
    pts = np.unique(np.concatenate([[x_ends[0], x_ends[1], x_load], supports]))
    iload = int(np.argmin(np.abs(pts - x_load)))
    isup = {int(np.argmin(np.abs(pts - s))) for s in supports}
    nd = 2 if direction == "vertical" else 3
    ns = 2 * nd
    out = np.empty(len(freqs), dtype=complex)
    npnt = pts.size
    # displacement/force indices in the state vector
    if nd == 2:
        u_idx, f_idx = [0, 1], [3, 2]  # (w, psi) paired with (Q, M)
    else:
        u_idx, f_idx = [0, 1, 4], [3, 2, 5]  # (v, psi, phi) paired with (Q, M, T)
    lz = sp.lateral_support_depth
    kt0 = sp.pad_stiffness * sp.foot_width ** 2 / 12.0
    ct0 = sp.pad_damping * sp.foot_width ** 2 / 12.0
    for fi, f in enumerate(freqs):
        om = 2 * math.pi * f
        A = _state_matrix(direction, sec, om)
        # unknowns: the state just right of each point, y_i^+ (ns each); rows: continuity + jumps, boundaries
        nunk = ns * (npnt - 1)
        S = np.zeros((nunk, nunk), dtype=complex)
        r = np.zeros(nunk, dtype=complex)
        row = 0

        def jump(i):
            """J_i, p_i with y^+ = (I + J_i) y^- + p_i (support impedance into the force components; load)."""
            J = np.zeros((ns, ns), dtype=complex)
            p = np.zeros(ns, dtype=complex)
            if i in isup:
                if nd == 2:
                    J[3, 0] += support_impedance(sp, om)
                else:
                    ky = sp.fastener_lateral_stiffness + 1j * om * sp.fastener_lateral_damping
                    kt = kt0 + 1j * om * ct0
                    J[3, 0] += ky
                    J[3, 4] += ky * lz
                    J[5, 0] += ky * lz
                    J[5, 4] += ky * lz * lz + kt
            if i == iload:
                p[3] = -1.0  # unit force in +w (+v): the shear force drops by one
            return J, p

        # left end: y_0^- has zero forces, so the forces of y_0^+ are J_0 u + p_0
        J0, p0 = jump(0)
        for a in range(nd):
            fa = f_idx[a]
            S[row, fa] = 1.0
            for b in range(ns):
                S[row, b] -= J0[fa, b]
            r[row] = p0[fa]
            row += 1
        cache = {}

        def tm(L):
            key = round(L, 9)
            if key not in cache:
                cache[key] = sl.expm(A * L)
            return cache[key]

        for i in range(npnt - 1):
            T = tm(pts[i + 1] - pts[i])
            if i + 1 < npnt - 1:
                # y_{i+1}^+ = (I + J) T y_i^+ + p
                J, p = jump(i + 1)
                B = (np.eye(ns) + J) @ T
                c0 = ns * i
                c1 = ns * (i + 1)
                for a in range(ns):
                    S[row, c1 + a] = 1.0
                    S[row, c0: c0 + ns] -= B[a]
                    r[row] = p[a]
                    row += 1
            else:
                # right end: the forces of y^+ = (I + J) T y_i^+ + p vanish
                J, p = jump(i + 1)
                B = (np.eye(ns) + J) @ T
                c0 = ns * i
                for a in range(nd):
                    fa = f_idx[a]
                    S[row, c0: c0 + ns] = B[fa]
                    r[row] = -p[fa]
                    row += 1
        y = np.linalg.solve(S, r)
        # displacement at the load point: continuous, read from y_iload^+ (or the end state)
        k = min(iload, npnt - 2)
        if iload <= npnt - 2:
            out[fi] = y[ns * k + u_idx[0]]
        else:
            T = tm(pts[-1] - pts[-2])
            out[fi] = (T @ y[ns * k: ns * k + ns])[u_idx[0]]
    return out


def pinned_pinned_frequency(sec: RailSection, spacing: float, direction: str = "vertical") -> float:
    """Closed-form estimate of the pinned-pinned frequency: first mode of a simply supported Timoshenko beam of span
    ``spacing`` (the root of the Timoshenko frequency equation with k = pi / d; Timoshenko, *Vibration Problems in
    Engineering*). [Hz]"""
    E, G, rho = sec.young, sec.shear_modulus, sec.density
    if direction == "vertical":
        I, kap = sec.inertia_vertical, sec.shear_coefficient_vertical
    else:
        I, kap = sec.inertia_lateral, sec.shear_coefficient_lateral
    k = math.pi / spacing
    A = sec.area
    # rho A w^2 + (rho I + E I rho / (kap G)) k^2 w^2 - rho^2 I / (kap G) w^4 = E I k^4
    a4 = rho * rho * I / (kap * G)
    a2 = rho * A + (rho * I + E * I * rho / (kap * G)) * k * k
    c = E * I * k ** 4
    w2 = (a2 - math.sqrt(a2 * a2 - 4 * a4 * c)) / (2 * a4)
    return math.sqrt(w2) / (2 * math.pi)


def track_receptance(model: FlexibleTrackModel, freqs, side: int = 0):
    """Receptances of the reduced model at the panel's centre: above a support and at mid-span, vertical and
    lateral. Returns a dict of arrays (complex). [m/N]"""
    xs, xm = centre_points(model.panel)
    return {
        "vertical_support": model.receptance(side, xs, freqs, "vertical"),
        "vertical_midspan": model.receptance(side, xm, freqs, "vertical"),
        "lateral_support": model.receptance(side, xs, freqs, "lateral"),
        "lateral_midspan": model.receptance(side, xm, freqs, "lateral"),
    }


def centre_points(panel: TrackPanel) -> tuple[float, float]:
    """The support nearest the panel's centre and the mid-span after it. [m]"""
    c = 0.5 * (panel.nodes[0] + panel.nodes[-1])
    k = int(np.argmin(np.abs(panel.supports - c)))
    xs = float(panel.supports[k])
    return xs, xs + 0.5 * float(panel.supports[1] - panel.supports[0])


def support_cut_on(track: FlexibleTrack, mass_per_length: float | None = None) -> np.ndarray:
    """Undamped natural frequencies of one bay moving in phase with its neighbours (no bending): rail mass of one
    bay on the pad, sleeper on the ballast, ballast on the subgrade. In ascending order: the track on the ballast
    (all in phase), rail and sleeper together against the ballast mass (sleeper on ballast), and the rail against
    the sleeper (the rail-on-pad resonance; ``docs/dynamics.md`` 12.2). [Hz]"""
    import scipy.linalg as sl

    s = track.support
    m_r = (mass_per_length or track.rail.mass_per_length) * s.spacing
    kp, kb, kg = s.pad_stiffness, s.ballast_stiffness, s.subgrade_stiffness
    K = np.array([[kp, -kp, 0.0], [-kp, kp + kb, -kb], [0.0, -kb, kb + kg]])
    M = np.diag([m_r, s.sleeper_mass, s.ballast_mass])
    w2 = sl.eigh(K, M, eigvals_only=True)
    return np.sqrt(w2) / (2 * math.pi)


def receptance_peaks(freqs, h_support, h_midspan, rail_on_pad: float | None = None) -> dict:
    """Resonance frequencies from the vertical receptances (``docs/dynamics.md`` section 12.2). [Hz]

    - track on ballast: the largest peak of ``|h_support|`` below 100 Hz (rail, sleepers and ballast in phase on
      the subgrade);
    - sleeper on ballast: the largest peak of ``|h_support|`` between 100 Hz and 0.8 times the pinned-pinned
      frequency (rail and sleepers together on the ballast, against the ballast mass);
    - rail on pad: the rail moving against the sleepers on the pads. With Zhai's pad damping (75 kN s/m per pad,
      about 50 % of critical for the rail mass of one bay) this resonance is overdamped and shows no peak; its
      frequency is the undamped one of :func:`support_cut_on` (``rail_on_pad``), or the sleeper-on-ballast peak
      when not given;
    - pinned-pinned: the largest peak of ``|h_midspan| / |h_support|`` above 600 Hz (at this frequency the
      mid-span receptance peaks while the receptance above the support has an anti-resonance).
    """
    f = np.asarray(freqs, dtype=float)
    hs = np.abs(h_support)
    hm = np.abs(h_midspan)

    def peak(y, lo, hi):
        sel = np.nonzero((f >= lo) & (f <= hi))[0]
        i = sel[np.argmax(y[sel])]
        if 0 < i < f.size - 1:  # parabolic refinement on the log-frequency grid
            y0, y1, y2 = np.log(y[i - 1: i + 2])
            den = y0 - 2 * y1 + y2
            if den < 0:
                dlt = 0.5 * (y0 - y2) / den
                return float(np.exp(np.log(f[i]) + dlt * (np.log(f[i + 1]) - np.log(f[i]))))
        return float(f[i])

    pp = peak(hm / hs, 600.0, f[-1])
    sob = peak(hs, 100.0, 0.8 * pp)
    return {"track_on_ballast": peak(hs, f[0], 100.0), "rail_on_pad": float(rail_on_pad or sob),
            "pinned_pinned": pp, "sleeper_on_ballast": sob}


# ------------------------------------------------------------------------------------------------ Jenkins
def effective_parameters(model: FlexibleTrackModel, side: int, x: float) -> dict:
    """The track's equivalent single-mass parameters at ``x`` from the full finite-element model (Rayleigh: the
    static deflection shape ``u`` under a unit vertical load at ``x``, ``u0`` its value at ``x``):

    - ``k_t = 1 / u0`` [N/m], ``c_t = u^T C u / u0^2`` [N s/m];
    - ``m_t = u^T M u / u0^2`` [kg], rail, sleepers and ballast (the mass of the P2 mode);
    - ``m_rail`` [kg], the same with the rail's mass only (the mass of the P1 mode: during the first
      millisecond of an impact the pads barely compress, the sleepers do not follow).
    """
    fe = model.fe_matrices(side)
    K, M, C = fe["Kv"], fe["Mv"], fe["Cv"]
    nn = fe["nn"]
    nodes = model.panel.nodes
    e = int(np.clip(np.searchsorted(nodes, x) - 1, 0, nodes.size - 2))
    L = nodes[e + 1] - nodes[e]
    Nw, _, _, _ = _iie_shapes((x - nodes[e]) / L, L, model.sides[side].ph_v[e])
    F = np.zeros(K.shape[0])
    F[2 * e: 2 * e + 4] = Nw
    u = np.linalg.solve(K, F)
    u0 = float(F @ u)
    ur = u.copy()
    ur[2 * nn:] = 0.0
    return {"k_t": 1.0 / u0, "c_t": float(u @ C @ u) / u0 ** 2, "m_t": float(u @ M @ u) / u0 ** 2,
            "m_rail": float(ur @ M @ ur) / u0 ** 2}


def jenkins_forces(P0: float, dip_angle: float, speed: float, unsprung_mass: float, hertz_stiffness: float,
                   m_rail: float, k_t: float, m_t: float, c_t: float) -> tuple[float, float]:
    """P1 and P2 of a wheel running over a dipped joint (Jenkins, Stephenson, Clayton, Morland & Lyon, Railway
    Engineering Journal 3 (1974) 2-16):

    ``P1 = P0 + 2 alpha V sqrt(k_H m_e / (1 + m_e / m_u))``,
    ``P2 = P0 + 2 alpha V sqrt(m_u / (m_u + m_t)) (1 - c_t pi / (4 sqrt(k_t (m_u + m_t)))) sqrt(k_t m_u)``.

    Parameters: static wheel load ``P0`` [N], total dip angle ``2 alpha`` [rad], speed [m/s], unsprung mass per
    wheel [kg], linearised Hertz stiffness [N/m], the track's P1 mass [kg] and its P2 stiffness [N/m], mass [kg]
    and damping [N s/m] (:func:`effective_parameters`). Returns ``(P1, P2)``. [N]
    """
    v = dip_angle * speed
    p1 = P0 + v * math.sqrt(hertz_stiffness * m_rail / (1.0 + m_rail / unsprung_mass))
    mu, mt = unsprung_mass, m_t
    p2 = P0 + v * math.sqrt(mu / (mu + mt)) * (1.0 - c_t * math.pi / (4.0 * math.sqrt(k_t * (mu + mt)))) \
        * math.sqrt(k_t * mu)
    return p1, p2


def frog_extent(tab: np.ndarray, xg: np.ndarray, tol: float = 1e-6) -> tuple[float, float]:
    """Where a packed contact table (fields, candidates, x, y) differs from its first and last rows: the frog.
    Falls back to the whole table when it is plain everywhere. [m]"""
    dz = np.where(np.isfinite(tab[0]), tab[0], 0.0)
    d0 = np.max(np.abs(dz - dz[:, :1, :]), axis=(0, 2))
    d1 = np.max(np.abs(dz - dz[:, -1:, :]), axis=(0, 2))
    i0 = int(np.argmax(d0 > tol)) if np.any(d0 > tol) else 0
    i1 = xg.size - 1 - int(np.argmax(d1[::-1] > tol)) if np.any(d1 > tol) else xg.size - 1
    a, b = max(i0 - 1, 0), min(i1 + 1, xg.size - 1)
    if b <= a:
        return float(xg[0]), float(xg[-1])
    return float(xg[a]), float(xg[b])
