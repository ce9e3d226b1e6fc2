"""Tangential wheel/rail contact: Kalker's creep coefficients, creep-force laws and FASTSIM.

Everything a dynamics kernel calls per contact is a numba ``@njit(cache=True)`` scalar function (names ending
in ``_nb``, plus :func:`fastsim`); the numpy functions (:func:`kalker_coefficients`, :func:`creep_force`) are
for table building, tests and post-processing.

Frame and sign convention (all functions)
-----------------------------------------
Contact frame ``(x, y, n)``, right-handed: ``x`` along the **direction of travel** (rolling direction), ``n``
the contact normal pointing **from the rail into the wheel**, ``y`` in the contact plane (lateral).

- Creepages are the rigid slip velocity of the **wheel relative to the rail** at the contact point, divided by
  the rolling speed ``V > 0``: ``xi_x = (v_wheel_x - v_rail_x)/V``, ``xi_y = (v_wheel_y - v_rail_y)/V`` [-],
  spin ``phi = (omega_wheel_n - omega_rail_n)/V`` [1/m] (rotation about ``+n``).
- Forces and the spin moment are those **acting on the wheel** (the rail receives the opposite), in the same
  frame. A positive creepage gives a force opposing it: ``Fx = -G c**2 C11 xi_x``.
- The material flows through the patch from ``x = +a`` (leading edge) to ``x = -a``. For a trailing move
  (vehicle running towards track ``-x``) express creepages in a frame turned by 180 deg about ``n``
  (``x' = -x, y' = -y``, ``phi' = phi``) and turn the forces back; in track axes this flips the sign of the
  ``C23`` coupling terms only.

Models
------
- Kalker's linear theory (Kalker 1967, 1990) with the coefficients of Kalker's table
  (:data:`KALKER_C11` ...), :func:`kalker_linear_nb`:
  ``Fx = -G c^2 C11 xi_x``, ``Fy = -G c^2 C22 xi_y - G c^3 C23 phi``, ``Mz = G c^3 C23 xi_y - G c^4 C33 phi``,
  ``c = sqrt(a b)``, ``G = E / (2 (1 + nu))``.
- Shen, Hedrick & Elkins (1983) saturation, :func:`shen_hedrick_elkins_nb` (model 0 of
  :func:`creep_force_nb`).
- Kalker's FASTSIM (Kalker 1982) with three flexibilities from ``C11, C22, C23``, :func:`fastsim`
  (model 1 of :func:`creep_force_nb`).

Kalker's table (source and cross-check)
---------------------------------------
``C11, C22, C23`` at ``g = 0.1 ... 1.0`` for ``a <= b`` (``g = a/b``) and ``a >= b`` (``g = b/a``),
``nu = 0, 0.25, 0.5``: Kalker 1990, Table E.3 (also Kalker 1967 thesis; reproduced in Garg & Dukkipati 1984 and
Iwnicki 2006). Transcribed from the table as coded in CONTACT by E. A. H. Vollebregt (public repository
``eve70a/CONTACT``, ``src/m_hertz.f90``, subroutine ``linrol``, "Table E.3", commit 6a9d48e0). Some copies
(another stored revision of that file, and a C++ port of it) read ``C23(a/b = 0.8, nu = 0.25) = 1.15``, a
typo: the smooth column needs 1.25 (1.03, 1.14, **1.25**, 1.36, 1.47), which commit 6a9d48e0 and the second
source have. Second, independent source for the ``nu = 0.25`` column of all four coefficients, ``C33``
included: public repository ``zzh158shallow-tech/JBG_SDITT``, ``python/sditt/profiles/geometry.py``,
``contact_tables()`` (a port of the MATLAB ``Par_Con.m``); it agrees entry for entry. The ``C33`` columns for
``nu = 0`` and ``0.5`` (Kalker 1990, Table E.3) could not be cross-checked against a second stored source; they
pass the consistency checks in the tests (``C33`` equal for all ``nu`` at ``a/b = 0.9``, ordering in ``nu``, and
the slender-ellipse limit ``C33 ~ pi**2 / (16 (1 - nu) g)`` within 10 %). ``C33`` enters only the spin moment.

At ``a/b = 1, nu = 0.25``: ``C11 = 4.12, C22 = 3.67, C23 = 1.47, C33 = 1.19``.

Interpolation: linear in ``g`` inside each half of the table and linear in ``nu`` between the columns, so the
tabulated nodes are reproduced exactly. Outside the table (``a/b < 0.1`` or ``> 10``, ``nu`` outside
``[0, 0.5]``) the values are held constant at the end of the table; :func:`frogmbs.contact.hertz.hertz_constants`
clips the ellipse to the table range, so the contact tables never leave it.

References
----------
.. [1] J. J. Kalker, *On the rolling contact of two elastic bodies in the presence of dry friction*, PhD
       thesis, TH Delft, 1967.
.. [2] J. J. Kalker, "A fast algorithm for the simplified theory of rolling contact", Vehicle System Dynamics
       11 (1982) 1-13, doi:10.1080/00423118208968684.
.. [3] J. J. Kalker, *Three-Dimensional Elastic Bodies in Rolling Contact*, Kluwer, 1990, Table E.3.
.. [4] Z. Y. Shen, J. K. Hedrick, J. A. Elkins, "A comparison of alternative creep force models for rail
       vehicle dynamic analysis", Proc. 8th IAVSD Symposium, Cambridge MA, 1983, pp. 591-605.
.. [5] V. K. Garg, R. V. Dukkipati, *Dynamics of Railway Vehicle Systems*, Academic Press, 1984.
.. [6] S. Iwnicki (ed.), *Handbook of Railway Vehicle Dynamics*, CRC Press, 2006 (chapter on wheel-rail contact).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from .. import _numba_cache  # noqa: F401  (before the kernels: their cache stamp)

from frogmbs.errors import InputError

__all__ = [
    "KALKER_G",
    "KALKER_POISSON",
    "KALKER_C11",
    "KALKER_C22",
    "KALKER_C23",
    "KALKER_C33",
    "CREEP_MODELS",
    "FASTSIM_NX",
    "FASTSIM_NY",
    "shear_modulus",
    "kalker_coefficients",
    "kalker_c33",
    "kalker_coefficients_nb",
    "kalker_c33_nb",
    "kalker_linear_nb",
    "shen_hedrick_elkins_nb",
    "fastsim_flexibilities_nb",
    "fastsim",
    "creep_force_nb",
    "creep_model_id",
    "creep_force",
]

#: Table nodes ``g = min(a/b, b/a)``. [-]
KALKER_G: np.ndarray = np.round(np.arange(1, 11) * 0.1, 10)
#: Table columns: Poisson's ratio. [-]
KALKER_POISSON: np.ndarray = np.array([0.0, 0.25, 0.5])

# Layout of each table: [half, g index, nu index]; half 0: a <= b (row g = a/b), half 1: a >= b (row g = b/a).
# Rows run g = 0.1 ... 1.0 in both halves (so half 1 is listed from a/b = 10 down to a/b = 1).
#: Kalker's longitudinal creep coefficient C11, shape (2, 10, 3), Kalker 1990 Table E.3. [-]
KALKER_C11: np.ndarray = np.array(
    [
        [  # a/b = 0.1 ... 1.0
            [2.51, 3.31, 4.85],
            [2.59, 3.37, 4.81],
            [2.68, 3.44, 4.80],
            [2.78, 3.53, 4.82],
            [2.88, 3.62, 4.83],
            [2.98, 3.72, 4.91],
            [3.09, 3.81, 4.97],
            [3.19, 3.91, 5.05],
            [3.29, 4.01, 5.12],
            [3.40, 4.12, 5.20],
        ],
        [  # b/a = 0.1 ... 1.0
            [10.7, 11.7, 12.9],
            [6.96, 7.78, 8.82],
            [5.57, 6.34, 7.34],
            [4.84, 5.57, 6.57],
            [4.37, 5.10, 6.11],
            [4.06, 4.78, 5.80],
            [3.82, 4.54, 5.58],
            [3.65, 4.36, 5.42],
            [3.51, 4.22, 5.30],
            [3.40, 4.12, 5.20],
        ],
    ]
)
#: Kalker's lateral creep coefficient C22, shape (2, 10, 3), Kalker 1990 Table E.3. [-]
KALKER_C22: np.ndarray = np.array(
    [
        [
            [2.51, 2.52, 2.53],
            [2.59, 2.63, 2.66],
            [2.68, 2.75, 2.81],
            [2.78, 2.88, 2.98],
            [2.88, 3.01, 3.14],
            [2.98, 3.14, 3.31],
            [3.09, 3.28, 3.48],
            [3.19, 3.41, 3.65],
            [3.29, 3.54, 3.82],
            [3.40, 3.67, 3.98],
        ],
        [
            [10.7, 12.8, 16.0],
            [6.96, 8.14, 9.79],
            [5.57, 6.40, 7.51],
            [4.84, 5.48, 6.31],
            [4.37, 4.90, 5.56],
            [4.06, 4.50, 5.04],
            [3.82, 4.21, 4.67],
            [3.65, 3.99, 4.39],
            [3.51, 3.81, 4.16],
            [3.40, 3.67, 3.98],
        ],
    ]
)
#: Kalker's spin/lateral creep coefficient C23 (= C32), shape (2, 10, 3), Kalker 1990 Table E.3. [-]
KALKER_C23: np.ndarray = np.array(
    [
        [
            [0.334, 0.473, 0.731],
            [0.483, 0.603, 0.809],
            [0.607, 0.715, 0.889],
            [0.720, 0.823, 0.977],
            [0.827, 0.929, 1.07],
            [0.930, 1.03, 1.18],
            [1.03, 1.14, 1.29],
            [1.13, 1.25, 1.40],
            [1.23, 1.36, 1.51],
            [1.33, 1.47, 1.63],
        ],
        [
            [12.2, 14.6, 18.0],
            [5.72, 6.63, 7.89],
            [3.79, 4.32, 5.01],
            [2.88, 3.24, 3.70],
            [2.35, 2.62, 2.96],
            [2.01, 2.23, 2.50],
            [1.76, 1.95, 2.18],
            [1.58, 1.75, 1.94],
            [1.44, 1.59, 1.77],
            [1.33, 1.47, 1.63],
        ],
    ]
)
#: Kalker's spin creep coefficient C33, shape (2, 10, 3), Kalker 1990 Table E.3. [-]
KALKER_C33: np.ndarray = np.array(
    [
        [
            [6.42, 8.28, 11.7],
            [3.46, 4.27, 5.66],
            [2.49, 2.96, 3.72],
            [2.02, 2.32, 2.77],
            [1.74, 1.93, 2.22],
            [1.56, 1.68, 1.86],
            [1.43, 1.50, 1.60],
            [1.34, 1.37, 1.42],
            [1.27, 1.27, 1.27],
            [1.21, 1.19, 1.16],
        ],
        [
            [0.795, 0.526, 0.228],
            [0.828, 0.601, 0.341],
            [0.868, 0.674, 0.446],
            [0.912, 0.747, 0.549],
            [0.958, 0.819, 0.650],
            [1.01, 0.892, 0.751],
            [1.05, 0.965, 0.852],
            [1.10, 1.04, 0.954],
            [1.16, 1.11, 1.06],
            [1.21, 1.19, 1.16],
        ],
    ]
)
for _t in (KALKER_C11, KALKER_C22, KALKER_C23, KALKER_C33):
    _t.setflags(write=False)
_C_ALL = np.ascontiguousarray(np.stack((KALKER_C11, KALKER_C22, KALKER_C23, KALKER_C33)))  # (4, 2, 10, 3)

#: Creep-force models of :func:`creep_force_nb` by name.
CREEP_MODELS: dict[str, int] = {"shen_hedrick_elkins": 0, "fastsim": 1}
#: Default FASTSIM grid: elements per strip (rolling direction) and strips (lateral).
FASTSIM_NX: int = 25
FASTSIM_NY: int = 25

_SNAP = 1e-9  # interpolation coordinates this close to a node are put on it (exact node values)


# ---------------------------------------------------------------------------------------------------------------
def shear_modulus(young: float = 2.1e11, poisson: float = 0.28) -> float:
    """Shear modulus of wheel and rail steel.

    Parameters
    ----------
    young : float
        Young's modulus. [Pa]
    poisson : float
        Poisson's ratio. [-]

    Returns
    -------
    float
        ``G = E / (2 (1 + nu))``. [Pa]
    """
    return young / (2.0 * (1.0 + poisson))


# ------------------------------------------------------------------------------------------ creep coefficients
@njit(cache=True)
def _table_coords(a_over_b, poisson):
    """Half, row, row weight, column, column weight of Kalker's table for (a/b, nu) (clamped)."""
    if a_over_b <= 1.0:
        half = 0
        g = a_over_b
    else:
        half = 1
        g = 1.0 / a_over_b
    t = 10.0 * g - 1.0  # 0 ... 9 over the table
    if t < 0.0:
        t = 0.0
    elif t > 9.0:
        t = 9.0
    k = math.floor(t + 0.5)
    if abs(t - k) < _SNAP:
        t = k
    i = int(t)
    if i > 8:
        i = 8
    f = t - i
    u = 4.0 * poisson  # 0 ... 2 over the columns
    if u < 0.0:
        u = 0.0
    elif u > 2.0:
        u = 2.0
    k = math.floor(u + 0.5)
    if abs(u - k) < _SNAP:
        u = k
    j = int(u)
    if j > 1:
        j = 1
    h = u - j
    return half, i, f, j, h


@njit(cache=True)
def _table_value(tab, half, i, f, j, h):
    c0 = tab[half, i, j] * (1.0 - f) + tab[half, i + 1, j] * f
    c1 = tab[half, i, j + 1] * (1.0 - f) + tab[half, i + 1, j + 1] * f
    return c0 * (1.0 - h) + c1 * h


@njit(cache=True)
def kalker_coefficients_nb(a_over_b, poisson):
    """Kalker's creep coefficients ``(C11, C22, C23)`` for one ellipse (numba scalar kernel).

    Parameters
    ----------
    a_over_b : float
        Semi-axis ratio of the contact ellipse, ``a`` along the rolling direction. [-]
    poisson : float
        Poisson's ratio. [-]

    Returns
    -------
    c11, c22, c23 : float
        Interpolated in Kalker 1990 Table E.3 (see module notes; constant beyond the table). [-]
    """
    half, i, f, j, h = _table_coords(a_over_b, poisson)
    return (
        _table_value(_C_ALL[0], half, i, f, j, h),
        _table_value(_C_ALL[1], half, i, f, j, h),
        _table_value(_C_ALL[2], half, i, f, j, h),
    )


@njit(cache=True)
def kalker_c33_nb(a_over_b, poisson):
    """Kalker's spin creep coefficient ``C33`` for one ellipse (numba scalar kernel).

    Parameters
    ----------
    a_over_b : float
        Semi-axis ratio of the contact ellipse. [-]
    poisson : float
        Poisson's ratio. [-]

    Returns
    -------
    float
        ``C33`` interpolated in Kalker 1990 Table E.3. [-]
    """
    half, i, f, j, h = _table_coords(a_over_b, poisson)
    return _table_value(_C_ALL[3], half, i, f, j, h)


def _np_table_coords(a_over_b: np.ndarray, poisson: np.ndarray):
    """numpy twin of :func:`_table_coords`."""
    half = (a_over_b > 1.0).astype(np.int64)
    with np.errstate(divide="ignore"):
        g = np.where(half == 1, 1.0 / a_over_b, a_over_b)
    t = np.clip(10.0 * g - 1.0, 0.0, 9.0)
    k = np.floor(t + 0.5)
    t = np.where(np.abs(t - k) < _SNAP, k, t)
    i = np.minimum(t.astype(np.int64), 8)
    f = t - i
    u = np.clip(4.0 * poisson, 0.0, 2.0)
    k = np.floor(u + 0.5)
    u = np.where(np.abs(u - k) < _SNAP, k, u)
    j = np.minimum(u.astype(np.int64), 1)
    h = u - j
    return half, i, f, j, h


def _np_table_value(tab: np.ndarray, half, i, f, j, h) -> np.ndarray:
    c0 = tab[half, i, j] * (1.0 - f) + tab[half, i + 1, j] * f
    c1 = tab[half, i, j + 1] * (1.0 - f) + tab[half, i + 1, j + 1] * f
    return c0 * (1.0 - h) + c1 * h


def _check_table_args(a_over_b, poisson) -> tuple[np.ndarray, np.ndarray]:
    r = np.asarray(a_over_b, dtype=float)
    nu = np.asarray(poisson, dtype=float)
    if not np.all(np.isfinite(r) & (r > 0.0)):
        raise InputError(f"a_over_b must be in (0, inf) [-], got {r[~(np.isfinite(r) & (r > 0.0))].ravel()[:3]}")
    if not np.all((nu >= 0.0) & (nu <= 0.5)):
        raise InputError(f"poisson must be in [0, 0.5] [-], got {nu[~((nu >= 0.0) & (nu <= 0.5))].ravel()[:3]}")
    return np.broadcast_arrays(r, nu)


def kalker_coefficients(a_over_b, poisson=0.28):
    """Kalker's linear creep coefficients ``(C11, C22, C23)``, vectorised.

    Parameters
    ----------
    a_over_b : array_like
        Semi-axis ratio of the contact ellipse, ``a`` along the rolling direction; positive. Values beyond
        ``[0.1, 10]`` get the end-of-table coefficients. [-]
    poisson : array_like, optional
        Poisson's ratio, in ``[0, 0.5]``. [-]

    Returns
    -------
    c11, c22, c23 : numpy.ndarray
        Longitudinal, lateral and spin/lateral creep coefficients (Kalker 1990, Table E.3), linear
        interpolation in ``g = min(a/b, b/a)`` within each half of the table and in ``nu``. [-]

    Raises
    ------
    InputError
        For ``a_over_b <= 0`` or non-finite, or ``poisson`` outside ``[0, 0.5]``.
    """
    r, nu = _check_table_args(a_over_b, poisson)
    coords = _np_table_coords(r, nu)
    return tuple(_np_table_value(tab, *coords)[()] for tab in (KALKER_C11, KALKER_C22, KALKER_C23))


def kalker_c33(a_over_b, poisson=0.28):
    """Kalker's spin creep coefficient ``C33``, vectorised.

    Parameters
    ----------
    a_over_b : array_like
        Semi-axis ratio of the contact ellipse; positive. [-]
    poisson : array_like, optional
        Poisson's ratio, in ``[0, 0.5]``. [-]

    Returns
    -------
    numpy.ndarray
        ``C33`` (Kalker 1990, Table E.3), interpolated as in :func:`kalker_coefficients`. [-]
    """
    r, nu = _check_table_args(a_over_b, poisson)
    return _np_table_value(KALKER_C33, *_np_table_coords(r, nu))[()]


# ------------------------------------------------------------------------------------------------ force laws
@njit(cache=True)
def kalker_linear_nb(xi_x, xi_y, phi, a, b, c11, c22, c23, c33, G):
    """Kalker's linear creep forces (numba scalar kernel).

    Parameters
    ----------
    xi_x : float
        Longitudinal creepage, wheel relative to rail. [-]
    xi_y : float
        Lateral creepage. [-]
    phi : float
        Spin creepage about the contact normal (rail to wheel). [1/m]
    a : float
        Semi-axis of the contact ellipse along the rolling direction. [m]
    b : float
        Lateral semi-axis. [m]
    c11, c22, c23, c33 : float
        Kalker's creep coefficients for ``a/b``. [-]
    G : float
        Shear modulus. [Pa]

    Returns
    -------
    Fx, Fy : float
        Creep forces on the wheel: ``Fx = -G c^2 C11 xi_x``, ``Fy = -G c^2 C22 xi_y - G c^3 C23 phi``. [N]
    Mz : float
        Spin moment on the wheel about the normal: ``Mz = G c^3 C23 xi_y - G c^4 C33 phi``. [N m]

    Notes
    -----
    ``c = sqrt(a b)``. Kalker's linear theory of rolling contact (Kalker 1967; Kalker 1990, Appendix E),
    in the form given by Garg & Dukkipati 1984 and Iwnicki 2006.
    """
    c2 = a * b
    c = math.sqrt(c2)
    g2 = G * c2
    g3 = g2 * c
    fx = -g2 * c11 * xi_x
    fy = -g2 * c22 * xi_y - g3 * c23 * phi
    mz = g3 * c23 * xi_y - g3 * c * c33 * phi
    return fx, fy, mz


@njit(cache=True)
def shen_hedrick_elkins_nb(fx, fy, mz, mu, N):
    """Shen-Hedrick-Elkins saturation of linear creep forces (numba scalar kernel).

    Parameters
    ----------
    fx, fy : float
        Linear (Kalker) creep forces. [N]
    mz : float
        Linear spin moment. [N m]
    mu : float
        Coefficient of friction. [-]
    N : float
        Normal force. [N]

    Returns
    -------
    fx, fy : float
        Saturated creep forces. [N]
    mz : float
        Spin moment, scaled by the same factor. [N m]

    Notes
    -----
    Shen, Hedrick & Elkins 1983: with ``F = sqrt(fx**2 + fy**2)`` and ``beta = F / (mu N)``,
    ``F' = mu N (beta - beta**2/3 + beta**3/27)`` for ``beta <= 3`` and ``F' = mu N`` beyond; both force
    components are scaled by ``eps = F'/F = 1 - beta/3 + beta**2/27`` (``1/beta`` beyond 3), so the direction
    of the force is kept. Shen et al. saturate the tangential force only; here the spin moment is scaled by
    the same ``eps`` (a modelling choice of frogmbs), which keeps it bounded as the patch saturates and leaves
    Kalker's linear moment at small creepage (``eps -> 1``). Zero forces for ``mu N <= 0``.
    """
    mun = mu * N
    if not mun > 0.0:
        return 0.0, 0.0, 0.0
    beta = math.sqrt(fx * fx + fy * fy) / mun
    if beta <= 3.0:
        eps = 1.0 - beta / 3.0 + beta * beta / 27.0
    else:
        eps = 1.0 / beta
    return fx * eps, fy * eps, mz * eps


# -------------------------------------------------------------------------------------------------- FASTSIM
@njit(cache=True)
def fastsim_flexibilities_nb(a, b, c11, c22, c23, G):
    """FASTSIM flexibilities from Kalker's coefficients (numba scalar kernel).

    Parameters
    ----------
    a : float
        Semi-axis along the rolling direction. [m]
    b : float
        Lateral semi-axis. [m]
    c11, c22, c23 : float
        Kalker's creep coefficients for ``a/b``. [-]
    G : float
        Shear modulus. [Pa]

    Returns
    -------
    L1, L2, L3 : float
        ``L1 = 8a/(3 C11 G)``, ``L2 = 8a/(3 C22 G)``, ``L3 = pi a sqrt(a/b)/(4 C23 G)`` (Kalker 1982): the
        simplified theory then reproduces Kalker's linear ``Fx, Fy`` exactly in adhesion. [m/Pa]
    """
    l1 = 8.0 * a / (3.0 * c11 * G)
    l2 = 8.0 * a / (3.0 * c22 * G)
    l3 = math.pi * a * math.sqrt(a / b) / (4.0 * c23 * G)
    return l1, l2, l3


@njit(cache=True)
def _fastsim_core(xi_x, xi_y, phi, a, b, mu, N, l1, l2, l3, nx, ny):
    """Kalker's FASTSIM on an ny x nx strip grid; returns (Fx, Fy, Mz) on the wheel."""
    if not (N > 0.0 and a > 0.0 and b > 0.0):
        return 0.0, 0.0, 0.0
    dy = 2.0 * b / ny
    # Normalise the discrete Hertz pressure so that it sums to N exactly:
    # p_z(i, j) = scale * (a_y / a) * sqrt(1 - s_i**2) with s_i = x_i / a_y the relative element position.
    q = 0.0
    for i in range(nx):
        s = 1.0 - (2.0 * i + 1.0) / nx
        q += math.sqrt(1.0 - s * s)
    w = 0.0
    for j in range(ny):
        yr = -1.0 + (2.0 * j + 1.0) / ny
        w += (1.0 - yr * yr) * (2.0 * a / nx)  # (a_y/a) * dx_j summed; times a below
    w *= q * dy
    scale = N / w
    fx = 0.0
    fy = 0.0
    mz = 0.0
    for j in range(ny):
        yr = -1.0 + (2.0 * j + 1.0) / ny
        y = yr * b
        ry = math.sqrt(1.0 - yr * yr)  # a_y / a
        ay = a * ry
        dx = 2.0 * ay / nx
        da = dx * dy
        gx = xi_x / l1 - phi * y / l3  # d p_x / d x (per unit -x travel), constant on the strip
        px = 0.0
        py = 0.0
        x_prev = ay
        for i in range(nx):
            x = ay - (i + 0.5) * dx
            hx = x_prev - x
            xm = 0.5 * (x_prev + x)
            px -= gx * hx
            py -= (xi_y / l2 + phi * xm / l3) * hx
            s = x / ay
            bound = mu * scale * ry * math.sqrt(1.0 - s * s)
            pt = math.sqrt(px * px + py * py)
            if pt > bound:
                f = bound / pt
                px *= f
                py *= f
            fx += px * da
            fy += py * da
            mz += (x * py - y * px) * da
            x_prev = x
    return fx, fy, mz


@njit(cache=True)
def fastsim(xi_x, xi_y, phi, a, b, mu, N, G, poisson, nx=FASTSIM_NX, ny=FASTSIM_NY):
    """Kalker's FASTSIM (simplified theory of rolling contact) for one contact ellipse.

    Parameters
    ----------
    xi_x : float
        Longitudinal creepage, wheel relative to rail. [-]
    xi_y : float
        Lateral creepage. [-]
    phi : float
        Spin creepage. [1/m]
    a : float
        Semi-axis along the rolling direction. [m]
    b : float
        Lateral semi-axis. [m]
    mu : float
        Coefficient of friction. [-]
    N : float
        Normal force. [N]
    G : float
        Shear modulus. [Pa]
    poisson : float
        Poisson's ratio (for Kalker's coefficients of ``a/b``). [-]
    nx : int, optional
        Elements per strip along the rolling direction.
    ny : int, optional
        Number of strips across the ellipse.

    Returns
    -------
    Fx, Fy : float
        Creep forces on the wheel. [N]
    Mz : float
        Spin moment on the wheel about the contact normal. [N m]

    Notes
    -----
    Kalker 1982: the ellipse is cut into ``ny`` strips of equal width; on each strip the tangential traction
    starts at zero at the leading edge ``x = a_y`` and grows towards the trailing edge by
    ``dp_x = -(xi_x/L1 - phi y/L3) dx``, ``dp_y = -(xi_y/L2 + phi x/L3) dx`` (increments integrated exactly
    between element centres); where ``|p|`` exceeds ``mu p_z`` (Hertz pressure, normalised so that the discrete
    sum is exactly ``N``) it is scaled back onto the traction bound. Forces are the sums of ``p dA``, so at full
    slip with a uniform slip direction ``|F| = mu N`` exactly. The flexibilities are those of
    :func:`fastsim_flexibilities_nb`; in adhesion the continuous theory reproduces Kalker's linear ``Fx`` and
    ``Fy``; the 25 x 25 grid is within 0.2 % of it (tests). FASTSIM's spin moment differs from Kalker's
    linear ``Mz`` (the simplified theory's own result).
    """
    c11, c22, c23 = kalker_coefficients_nb(a / b, poisson)
    l1, l2, l3 = fastsim_flexibilities_nb(a, b, c11, c22, c23, G)
    return _fastsim_core(xi_x, xi_y, phi, a, b, mu, N, l1, l2, l3, nx, ny)


# ------------------------------------------------------------------------------------------------ dispatcher
@njit(cache=True)
def creep_force_nb(xi_x, xi_y, phi, a, b, c11, c22, c23, G, mu, N, model, poisson=0.28):
    """Creep forces of one contact, the function the dynamics kernel calls (numba scalar kernel).

    Parameters
    ----------
    xi_x : float
        Longitudinal creepage, wheel relative to rail. [-]
    xi_y : float
        Lateral creepage. [-]
    phi : float
        Spin creepage about the contact normal. [1/m]
    a : float
        Semi-axis of the contact ellipse along the rolling direction. [m]
    b : float
        Lateral semi-axis. [m]
    c11, c22, c23 : float
        Kalker's creep coefficients of the entry (from the contact table). [-]
    G : float
        Shear modulus. [Pa]
    mu : float
        Coefficient of friction. [-]
    N : float
        Normal force; no force for ``N <= 0``. [N]
    model : int
        0 = Kalker linear + Shen-Hedrick-Elkins saturation; 1 = FASTSIM (25 x 25 grid). See
        :data:`CREEP_MODELS`.
    poisson : float, optional
        Poisson's ratio, used only for ``C33`` of the spin moment in model 0. [-]

    Returns
    -------
    Fx, Fy : float
        Creep forces on the wheel in the contact frame (module notes for the sign convention). [N]
    Mz : float
        Spin moment on the wheel about the contact normal. [N m]

    Notes
    -----
    Cost when called from another njit function (``bench/bench_creep.py``): model 0 about 30 ns (half of it
    the ``C33`` look-up), FASTSIM about 8 us. An unknown model raises ``ValueError``.
    """
    if not (N > 0.0 and a > 0.0 and b > 0.0):
        return 0.0, 0.0, 0.0
    if model == 0:
        c33 = kalker_c33_nb(a / b, poisson)
        fx, fy, mz = kalker_linear_nb(xi_x, xi_y, phi, a, b, c11, c22, c23, c33, G)
        return shen_hedrick_elkins_nb(fx, fy, mz, mu, N)
    elif model == 1:
        l1, l2, l3 = fastsim_flexibilities_nb(a, b, c11, c22, c23, G)
        return _fastsim_core(xi_x, xi_y, phi, a, b, mu, N, l1, l2, l3, FASTSIM_NX, FASTSIM_NY)
    raise ValueError("creep model must be 0 (shen_hedrick_elkins) or 1 (fastsim)")


# ----------------------------------------------------------------------------------------------- numpy layer
def creep_model_id(model) -> int:
    """Integer id of a creep model for :func:`creep_force_nb`.

    Parameters
    ----------
    model : str or int
        ``"shen_hedrick_elkins"`` (0) or ``"fastsim"`` (1), or the id itself.

    Returns
    -------
    int
        The id.

    Raises
    ------
    InputError
        For an unknown model, naming the allowed ones.
    """
    if isinstance(model, str):
        if model not in CREEP_MODELS:
            raise InputError(f"creep model must be one of {sorted(CREEP_MODELS)}, got {model!r}")
        return CREEP_MODELS[model]
    if isinstance(model, (int, np.integer)) and not isinstance(model, bool) and int(model) in CREEP_MODELS.values():
        return int(model)
    raise InputError(
        f"creep model must be one of {sorted(CREEP_MODELS)} or {sorted(CREEP_MODELS.values())}, got {model!r}"
    )


@njit(cache=True)
def _creep_force_loop(xi_x, xi_y, phi, a, b, c11, c22, c23, G, mu, N, model, poisson, out):
    for k in range(xi_x.size):
        fx, fy, mz = creep_force_nb(
            xi_x[k], xi_y[k], phi[k], a[k], b[k], c11[k], c22[k], c23[k], G[k], mu[k], N[k], model, poisson[k]
        )
        out[0, k] = fx
        out[1, k] = fy
        out[2, k] = mz


def creep_force(xi_x, xi_y, phi, a, b, c11, c22, c23, G, mu, N, model="shen_hedrick_elkins", poisson=0.28):
    """Creep forces for arrays of contacts (numpy wrapper of :func:`creep_force_nb`).

    Parameters
    ----------
    xi_x, xi_y : array_like
        Longitudinal and lateral creepages, wheel relative to rail. [-]
    phi : array_like
        Spin creepage. [1/m]
    a, b : array_like
        Semi-axes of the contact ellipse (rolling direction, lateral). [m]
    c11, c22, c23 : array_like
        Kalker's creep coefficients. [-]
    G : array_like
        Shear modulus, positive. [Pa]
    mu : array_like
        Coefficient of friction, ``>= 0``. [-]
    N : array_like
        Normal force. [N]
    model : str or int, optional
        See :func:`creep_model_id`.
    poisson : array_like, optional
        Poisson's ratio (``C33`` in model 0). [-]

    Returns
    -------
    Fx, Fy : numpy.ndarray
        Creep forces on the wheel, broadcast shape of the inputs. [N]
    Mz : numpy.ndarray
        Spin moment on the wheel. [N m]
    """
    model_id = creep_model_id(model)
    inputs = (xi_x, xi_y, phi, a, b, c11, c22, c23, G, mu, N, poisson)
    args = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in inputs))
    shape = args[0].shape
    if np.any(args[8] <= 0.0):
        raise InputError("G must be in (0, inf) [Pa]")
    if np.any(args[9] < 0.0):
        raise InputError("mu must be in [0, inf) [-]")
    flat = [np.ascontiguousarray(v).ravel() for v in args]
    out = np.empty((3, flat[0].size))
    _creep_force_loop(*flat[:11], model_id, flat[11], out)
    return tuple(o.reshape(shape)[()] for o in out)
