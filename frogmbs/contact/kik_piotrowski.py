"""Kik & Piotrowski's load condition and a centre-line closure for the strip method
(``contact.normal_model = "kik_piotrowski"``; the compiled kernels of :mod:`frogmbs.contact.normal`).

The strip method (:mod:`frogmbs.contact.normal`) gives the patch (the virtual interpenetration region
``g(s) < eps_b delta``) and the pressure shape (semi-elliptic strips ``p = C sqrt(x_l(s)**2 - x**2)``,
``x_l = sqrt((level - g) / (A fac))``). Model ``"strip"`` takes the pressure scale ``C`` of the equivalent Hertz
ellipse. This model takes it, and part of the patch, from the elastic half-space:

1. **Load condition** (Kik & Piotrowski 1996; Piotrowski & Kik 2008, section 3: the approach is the elastic
   displacement at the point of maximum penetration; CONTACT's KPEC does the same, ``snorm_kpec_method``):
   the sum of both bodies' normal displacements under the assumed pressure, at the deepest point ``s0`` of the gap,
   equals the approach: ``delta = C D(s0)``, with the displacement per unit ``C`` on the centre line ``x = 0``

   ``D(s) = 1 / (pi E*) int F(x_l(sigma), |s - sigma|) dsigma``,
   ``F(a, d) = int_{-a}^{a} sqrt(a**2 - x**2) / sqrt(x**2 + d**2) dx = 2 sqrt(a**2 + d**2) (K(k) - E(k))``,
   ``k**2 = a**2 / (a**2 + d**2)``

   (Boussinesq's point load, Johnson 1985 eq. 3.20, integrated along a strip; ``K, E`` complete elliptic integrals).
   ``F(a, d) = a f(d / a)``; each strip piece is integrated across its width exactly with the tabulated primitive
   ``Phi(t) = int_0^t f`` (``f`` is log-singular at ``t = 0``: ``Phi(t) = 2 t ln(4 / t) + O(t**3 ln t)``; for large
   ``t``, ``f = pi / (2 t) - pi / (16 t**3) + 3 pi / (128 t**5) - ...``). For Hertz's ellipse the assumed pressure
   is Hertz's and the condition gives Hertz's force.
2. **Centre-line closure** (this project's; the contact condition of the elastic half-space, deformed gap
   ``g + u - delta = 0`` in the contact, Kalker 1990 section 5.2 / Johnson 1985 section 5.9, imposed on the centre
   line only): outside the equivalent ellipse (``|s - s_c| > b_H``) a sample whose gap is below the approach
   carries where the deformed gap closes there, ``level(s) = max(eps_b delta, delta - u(s))`` with
   ``u = C D(s)`` from the whole assumed pressure (a crown and a shoulder 10 um above it in one patch:
   Manchester benchmark A-2.2 at y = 0.5 mm). Inside the ellipse KP's threshold stays, so for Hertz the patch is
   Hertz's. ``level`` on the outside samples is the fixed point of ``G(level) = max(eps_b delta, delta - u)``.
   Plain iteration does not converge robustly: a thin strip's own displacement grows like ``x_l ln(1 / x_l)``, so
   the map is stiff (relaxation 0.5 oscillates, 0.02 converges in hundreds of steps). It is solved by a
   semi-smooth Newton method on ``F = level - G(level)`` with the analytic Jacobian (the derivatives of the
   pieces' displacements with respect to their squared half-lengths and end points, ``d(a**2 Phi(e/a))/d(a**2)
   = Phi - (e / 2a) f``) and a backtracking line search on ``max |F|`` (Armijo, halving to 1e-3); where the line
   search fails (a kink of ``F``: a strip appearing, the floor) one relaxed fixed-point step ``x - w F`` with
   ``w = 1 / (1 + ||dG/dx||_inf)`` is taken instead. The Newton unknowns are the outside samples that carry or
   would (``G > g``) and their neighbours; the others stay at the floor (no strip touches them) and are checked on
   the whole outside once Newton has converged (added, and Newton continued, if one would carry). Converged when ``max |F| <= KP_TOL delta`` (1e-6); after
   ``KP_MAX_EVAL`` (400) evaluations of ``F`` the candidate is reported as not converged (status -1; the table
   builder raises
   :class:`frogmbs.errors.ContactError` naming it), never returned silently.

   The fixed point starts from the load condition's own patch (level ``eps_b delta`` everywhere); its first
   evaluation is the test whether the closure acts: if it moves no outside level by more than ``KP_ACTIVE delta``
   (1e-3; on the default frog this changes no tabulated force by more than 3.1e-4 against iterating every
   candidate), that patch stands. A cheaper screen on the gap alone (the gap outside the ellipse above the equivalent
   ellipse's parabola less 2 % of the approach) was measured and rejected: it missed 2072 of 88,055 tabulated forces
   by more than 0.1 % (302 by more than 1 %, up to 7.6 %).

3. **One gap across the tread/flange split** (this project's): the wheel profile is cut into two candidates at a
   wheel point, which is not an edge of a body. Where one run of samples spans both zones of a rail part, the two
   zones are solved as one gap (one load condition, one closure) and each candidate gets the part of the patch on
   its own segments, at its own approaches (``frogmbs.contact.normal._kp_coupled``); solved apart, each half of such
   a patch got almost the whole patch's force (about 1.99 times one patch together).

4. **The stock rail in a table** (:func:`frogmbs.contact.tables._stock_by_roll`, this project's): the stock rail
   is prismatic, so its candidates are one function of the shift and the wheelset roll; they are solved at roll
   nodes (``tables.STOCK_ROLL_STEP``, kept per process) and interpolated linearly where the nodes pass a
   second-difference test, else solved exactly (docs/contact.md, "Cost, session 8": forces within 0.6-0.9 % of the
   exact solve at the worst entry, 99th percentile 0.06 %).

The study that chose this formulation against two others, on the Manchester benchmark and the synthetic
half-space gaps: ``bench/bench_kp_variants.py`` (``kp_centreline``), docs/contact.md.

References
----------
.. [1] W. Kik, J. Piotrowski, "A fast, approximate method to calculate normal load at contact between wheel and
       rail and creep forces during rolling", Proc. 2nd Mini Conf. on Contact Mechanics and Wear of Rail/Wheel
       Systems, Budapest, 1996, 52-61.
.. [2] J. Piotrowski, W. Kik, "A simplified model of wheel/rail contact mechanics for non-Hertzian problems and
       its application in rail vehicle dynamic simulations", Vehicle System Dynamics 46 (2008) 27-48,
       doi:10.1080/00423110701586444.
.. [3] K. L. Johnson, *Contact Mechanics*, Cambridge University Press, 1985, eq. 3.20 (Boussinesq), §5.9.
.. [4] J. J. Kalker, *Three-Dimensional Elastic Bodies in Rolling Contact*, Kluwer, 1990, §5.2 (the normal
       contact problem: complementarity of pressure and deformed gap).
.. [5] L. Qi, J. Sun, "A nonsmooth version of Newton's method", Math. Programming 58 (1993) 353-367 (semi-smooth
       Newton); J. Nocedal, S. J. Wright, *Numerical Optimization*, Springer, 2006, §3.1 (backtracking line search).

The compiled kernels (``kp_levels``, ``kp_patch``) are in :mod:`frogmbs.contact.normal`, beside the strip kernels
that call them: numba's on-disk cache of a function does not see a change in another module's function it calls.
"""

from __future__ import annotations

import math

import numpy as np

from .normal import _NT, _T_HI, _T_LO, KP_ACTIVE, KP_MAX_EVAL, KP_TOL, _phi, kp_levels, kp_patch

__all__ = ["KP_ACTIVE", "KP_MAX_EVAL", "KP_TOL", "kp_levels", "kp_patch", "kp_tables",
           "strip_kernel_primitive"]

_TAB: list = []


def _f_strip(t):
    """``f(t) = F(1, t) = 2 sqrt(1 + t**2) (K(m) - E(m))``, ``m = 1 / (1 + t**2)`` (scipy's parameter m = k**2)."""
    from scipy.special import ellipe, ellipkm1

    t2 = np.asarray(t, dtype=float) ** 2
    return 2.0 * np.sqrt(1.0 + t2) * (ellipkm1(t2 / (1.0 + t2)) - ellipe(1.0 / (1.0 + t2)))


def strip_kernel_primitive(t):
    """``Phi(t) = int_0^t f`` (the primitive of the strip kernel across the strips' direction, per unit half-length;
    see the module docstring), exact to about 1e-7 relative. ``t >= 0``. [-]"""
    tab = kp_tables()
    t = np.atleast_1d(np.asarray(t, dtype=float))
    return np.array([_phi(float(v), tab) for v in t])


def kp_tables():
    """(tab): ``Phi`` on the uniform grid ``t_lo + k dt`` (built at the first call; needs
    scipy.special, which a run from cached tables does not import)."""
    if not _TAB:
        # Phi(t_lo) from the log-singular start, integrated in ln t (trapezoid, 2e4 points: error ~1e-9)
        x = np.linspace(math.log(1e-9), math.log(_T_LO), 20001)
        tt = np.exp(x)
        y = _f_strip(tt) * tt
        phi0 = 2e-9 * math.log(4e9) + float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x)))
        # nodes, Simpson on 8 sub-intervals a node interval
        dt = (_T_HI - _T_LO) / _NT
        sub = 8
        tf = _T_LO + dt / sub * np.arange(_NT * sub + 1)
        ff = _f_strip(tf)
        w = np.ones(sub + 1)
        w[1:-1:2] = 4.0
        w[2:-1:2] = 2.0
        blocks = ff[:-1].reshape(_NT, sub)
        last = ff[sub::sub]
        inc = (blocks * w[:-1]).sum(axis=1) + last * w[-1]
        inc *= dt / sub / 3.0
        tab = np.concatenate(([phi0], phi0 + np.cumsum(inc)))
        _TAB.append(np.ascontiguousarray(tab))
    return _TAB[0]


