"""The paper's evaluation quantities of a crossing (Zhang, Shen & Wang 2022, Eq. 12, 16, 17), as pure functions.

Inputs are the time histories of :class:`~frogmbs.simulation.result.SimulationResult`: wheel/rail forces the
rails exert on the wheels, track axes, shape ``(n, wheelsets, 2)`` with side 0 the stock-rail side and side 1 the
frog side.

- Eq. 12: ``max |F_y|`` and ``max |F_z|`` over all wheelsets and time, per side.
- Eq. 16, derailment coefficient ``max |F_y / F_z|`` over all wheels. The quotient is meaningless while a wheel is
  (nearly) unloaded, e.g. during a flight over the frog gap: samples with ``F_z`` below ``min_load_fraction``
  (default 5 %) of the static wheel load are skipped.
- Eq. 17, wheel-load reduction rate ``max |(P - F_z) / P|`` with ``P`` the mean wheel load of the wheelset,
  ``P = (F_z,stock + F_z,frog) / 2`` at the same instant (the paper: "the average wheel load of the left and right
  wheels of the wheelset"; the same as GB/T 5599's ``Delta P / P`` with ``Delta P = |F_zl - F_zr| / 2``), so the
  rate is ``|F_zl - F_zr| / (F_zl + F_zr)`` and equal for both wheels. Samples with ``P`` below
  ``min_load_fraction`` of the static wheel load are skipped.
- Maximum wheelset vertical displacement (the paper's Fig. 10): ``max |z_ws(t) - z_ws(0)|``, measured from the
  static position at the start of the run.

Filtering. The paper mentions none, and ``crossing_metrics`` filters nothing by default (the raw peaks). With
``filter_hz`` the wheel/rail forces Y and Q are low-passed first by :func:`zero_phase_lowpass` (a Butterworth
filter run forwards and backwards: no phase shift, so peaks stay where they happen; gain 1 at DC, 1/sqrt(2) at
``filter_hz``, -48 dB per octave beyond), and every force metric, the derailment coefficient and the wheel-load
reduction are evaluated on the filtered forces, as EN 14363 and UIC 518 evaluate low-passed Y and Q (20 Hz for
their running-safety and track-loading quantities). The wheelset displacement is not filtered. Why the scenario
default is 100 Hz (the P2 band kept, the model's wheel/rail contact ringing at 270-450 Hz removed):
``docs/dynamics.md``, "Convergence and smoothness of the metrics".

Metrics at their own bandwidth (:func:`run_metrics`, what every run reports beside the paper's; docs/dynamics.md
section 6): P1 and P2 of the frog-side wheels (Jenkins et al. 1974, :func:`impact_forces`: P2 the peak low-passed
at 150 Hz, P1 the broadband peak, 2 kHz at sample rates of 8 kHz and more, within 10 ms of the same wheel's P2
peak) and the safety quotients as EN 14363 processes them (:func:`en14363_quotients`: 20 Hz low-pass, then a
sliding mean over 2 m of distance travelled, :func:`sliding_mean`); :func:`metric_filters` records the
processing of every metric for ``summary.json``.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "METRIC_KEYS",
    "max_abs_force",
    "derailment_coefficient",
    "wheel_load_reduction",
    "max_vertical_displacement",
    "lowpass",
    "zero_phase_lowpass",
    "crossing_metrics",
    "ALL_METRIC_KEYS",
    "IMPACT_METRIC_KEYS",
    "EN14363_METRIC_KEYS",
    "P1_FILTER_HZ",
    "P2_FILTER_HZ",
    "P1_WINDOW_S",
    "EN14363_FILTER_HZ",
    "EN14363_WINDOW_M",
    "sliding_mean",
    "impact_band_hz",
    "impact_forces",
    "en14363_quotients",
    "metric_filters",
    "run_metrics",
    "wheel_field_edge_distance_min",
    "CARRYING_FORCE",
    "CHECK_RAIL_METRIC_KEY",
    "check_rail_lateral_max",
]

#: A contact carries the wheel when its normal force exceeds this (issue 8: 1 kN). [N]
CARRYING_FORCE = 1e3

#: The check rail's metric (issue 12), added by the simulator after :data:`ALL_METRIC_KEYS`.
CHECK_RAIL_METRIC_KEY = "check_rail_lateral_max_N"


def check_rail_lateral_max(check_force: np.ndarray, dt: float, filter_hz: float | None = None) -> float:
    """Largest check-rail force ``F_a`` (paper Eq. 5) over all wheelsets and samples, after the zero-phase low-pass of
    the other force maxima when ``filter_hz`` is given; 0 when the check rail never engages (its force is then 0
    everywhere, raw and filtered). [N]

    Parameters
    ----------
    check_force : ndarray, shape (n, wheelsets)
        Check-rail force, >= 0. [N]
    dt : float
        Sample interval. [s]
    filter_hz : float, optional
        -3 dB frequency of :func:`zero_phase_lowpass`; None or 0: raw. [Hz]
    """
    f = np.asarray(check_force, dtype=float)
    if f.size == 0 or not np.any(f > 0.0):
        return 0.0
    if filter_hz:
        f = zero_phase_lowpass(f, dt, filter_hz)
    return max(0.0, float(np.nanmax(f)))

#: Keys of :func:`crossing_metrics`, in this order.
METRIC_KEYS: tuple[str, ...] = (
    "stock_lateral_max_N",
    "stock_vertical_max_N",
    "frog_lateral_max_N",
    "frog_vertical_max_N",
    "wheelset_vertical_displacement_max_m",
    "derailment_coefficient_max",
    "wheel_load_reduction_max",
)


def _nanmax(a) -> float:
    a = np.asarray(a, dtype=float)
    if a.size == 0 or not np.any(np.isfinite(a)):
        return float("nan")
    return float(np.nanmax(a))


def max_abs_force(force: np.ndarray, side: int) -> float:
    """``max |F|`` of one side over all wheelsets and samples (Eq. 12).

    Parameters
    ----------
    force : ndarray, shape (n, wheelsets, 2)
        Lateral or vertical wheel/rail force. [N]
    side : int
        0 stock-rail side, 1 frog side.
    """
    return _nanmax(np.abs(np.asarray(force)[:, :, side]))


def derailment_coefficient(force_lateral: np.ndarray, force_vertical: np.ndarray, static_wheel_load: float,
                           min_load_fraction: float = 0.05) -> np.ndarray:
    """``|F_y / F_z|`` per sample and wheel, NaN where ``F_z < min_load_fraction * P0`` (Eq. 16).

    Parameters
    ----------
    force_lateral, force_vertical : ndarray, shape (n, wheelsets, 2)
        Wheel/rail forces. [N]
    static_wheel_load : float
        P0. [N]
    min_load_fraction : float
        Samples below this fraction of P0 are skipped. [-]
    """
    fy = np.asarray(force_lateral, dtype=float)
    fz = np.asarray(force_vertical, dtype=float)
    valid = fz >= min_load_fraction * static_wheel_load
    out = np.full(fz.shape, np.nan)
    out[valid] = np.abs(fy[valid] / fz[valid])
    return out


def wheel_load_reduction(force_vertical: np.ndarray, static_wheel_load: float,
                         min_load_fraction: float = 0.05) -> np.ndarray:
    """``|(P - F_z) / P|`` per sample and wheel with ``P`` the wheelset's instantaneous mean wheel load (Eq. 17).

    Returns NaN where ``P < min_load_fraction * P0``.
    """
    fz = np.asarray(force_vertical, dtype=float)
    p = fz.mean(axis=-1, keepdims=True)
    valid = np.broadcast_to(p >= min_load_fraction * static_wheel_load, fz.shape)
    pb = np.broadcast_to(p, fz.shape)
    out = np.full(fz.shape, np.nan)
    out[valid] = np.abs((pb[valid] - fz[valid]) / pb[valid])
    return out


def max_vertical_displacement(wheelset_vertical: np.ndarray, reference: np.ndarray | None = None) -> float:
    """``max |z_ws(t) - z_ref|`` over wheelsets and samples; ``reference`` defaults to the first sample. [m]"""
    z = np.asarray(wheelset_vertical, dtype=float)
    ref = z[0] if reference is None else np.asarray(reference, dtype=float)
    return _nanmax(np.abs(z - ref))


def lowpass(signal: np.ndarray, dt: float, cutoff_hz: float) -> np.ndarray:
    """4th-order Butterworth designed at ``cutoff_hz``, run forwards and backwards along axis 0
    (:func:`frogmbs.simulation.butterworth.sosfiltfilt`, default extension): zero phase, gain 1/2 (-6 dB) at
    ``cutoff_hz``. Kept for the P2 check of ``tests/test_model_dynamics.py``; the metrics use
    :func:`zero_phase_lowpass`."""
    from frogmbs.simulation.butterworth import butter_lowpass_sos, sosfiltfilt

    sos = butter_lowpass_sos(4, cutoff_hz, 1.0 / dt)
    a = np.asarray(signal, dtype=float)
    return sosfiltfilt(sos, np.nan_to_num(a), axis=0)


def zero_phase_lowpass(signal: np.ndarray, dt: float, cutoff_hz: float, order: int = 4) -> np.ndarray:
    """Zero-phase Butterworth low-pass along axis 0 with gain 1/sqrt(2) (-3 dB) at ``cutoff_hz``.

    A Butterworth filter of ``order`` run forwards and backwards (:mod:`frogmbs.simulation.butterworth`: the
    project's own design and filter, equal to ``scipy.signal.butter``/``sosfiltfilt`` to rounding; odd extension at
    the ends): the overall gain is ``1 / (1 + (tan(pi f dt) / tan(pi f1 dt))^(2 order))`` with no phase shift,
    where the design frequency ``f1`` (:func:`_design_frequency`; far below the Nyquist frequency
    ``f1 = cutoff_hz (sqrt(2) - 1)^(-1 / (2 order))``, 1.117 cutoff_hz for order 4) puts the -3 dB point at
    ``cutoff_hz`` at any sample rate. Gain 1 at DC; -48 dB per octave beyond the cut-off for order 4. NaN samples
    are taken as 0.

    Parameters
    ----------
    signal : ndarray
        Samples along axis 0, uniform interval ``dt``.
    dt : float
        Sample interval. [s]
    cutoff_hz : float
        -3 dB frequency of the zero-phase filter, below 0.9 times the Nyquist frequency ``1 / (2 dt)``. [Hz]
    order : int
        Order of the Butterworth filter of one pass. [-]

    Raises
    ------
    ValueError
        For a cut-off that is not positive or too close to the Nyquist frequency ``1 / (2 dt)``.
    """
    from frogmbs.simulation.butterworth import butter_lowpass_sos, sosfiltfilt

    if not (dt > 0.0) or not (cutoff_hz > 0.0):
        raise ValueError(f"zero_phase_lowpass: need dt > 0 and cutoff_hz > 0, got dt={dt!r}, cutoff_hz={cutoff_hz!r}")
    f1 = _design_frequency(dt, cutoff_hz, order)
    a = np.nan_to_num(np.asarray(signal, dtype=float))
    if a.shape[0] < 2:
        return a.copy()
    sos = butter_lowpass_sos(order, f1, 1.0 / dt)
    padlen = min(3 * (2 * sos.shape[0] + 1), a.shape[0] - 1)
    return sosfiltfilt(sos, a, axis=0, padlen=padlen)


def _design_frequency(dt: float, cutoff_hz: float, order: int) -> float:
    """Design frequency of one pass of :func:`zero_phase_lowpass` whose forward-backward gain is -3 dB at
    ``cutoff_hz``. The digital Butterworth filter (bilinear transform) has the one-pass power gain
    ``1 / (1 + (tan(pi f dt) / tan(pi f1 dt))^(2 order))``; two passes square it, so
    ``tan(pi f1 dt) = tan(pi cutoff_hz dt) (sqrt(2) - 1)^(-1 / (2 order))``. Far below the Nyquist frequency
    this is the analogue ``f1 = 1.117 cutoff_hz`` (order 4); near it the pre-warping matters (for 2 kHz at a
    5 kHz sample rate the analogue rule would put the -3 dB point at 2.4 kHz)."""
    nyq = 0.5 / dt
    if cutoff_hz >= 0.9 * nyq:
        raise ValueError(f"zero_phase_lowpass: cut-off {cutoff_hz:g} Hz too close to the Nyquist frequency "
                         f"{nyq:g} Hz of the sample interval {dt:g} s (at most 0.9 times it)")
    w1 = np.arctan(np.tan(np.pi * cutoff_hz * dt) * (np.sqrt(2.0) - 1.0) ** (-1.0 / (2 * order)))
    f1 = w1 / (np.pi * dt)
    if f1 >= 0.95 * nyq:
        raise ValueError(f"zero_phase_lowpass: cut-off {cutoff_hz:g} Hz too close to the Nyquist frequency "
                         f"{nyq:g} Hz of the sample interval {dt:g} s")
    return float(f1)


def crossing_metrics(force_lateral: np.ndarray, force_vertical: np.ndarray, wheelset_vertical: np.ndarray,
                     static_wheel_load: float, *, wheelset_vertical_reference: np.ndarray | None = None,
                     min_load_fraction: float = 0.05, filter_hz: float | None = None, dt: float | None = None,
                     lowpass_hz: float | None = None) -> dict[str, float]:
    """The paper's metrics of one run, keyed by :data:`METRIC_KEYS` (module notes for the definitions).

    Parameters
    ----------
    force_lateral, force_vertical : ndarray, shape (n, wheelsets, 2)
        Wheel/rail forces the rails exert on the wheels, track axes. [N]
    wheelset_vertical : ndarray, shape (n, wheelsets)
        Wheelset vertical displacement. [m]
    static_wheel_load : float
        P0. [N]
    wheelset_vertical_reference : ndarray, optional
        Reference for the displacement (default: the first sample). [m]
    min_load_fraction : float
        Threshold of the quotients as a fraction of P0. [-]
    filter_hz : float, optional
        Low-pass the forces Y and Q first with :func:`zero_phase_lowpass` (-3 dB frequency). None or 0: the raw
        forces (the paper's peaks). [Hz]
    dt : float, optional
        Sample interval of the histories, needed with ``filter_hz``. [s]
    lowpass_hz : float, optional
        Former name of ``filter_hz``. [Hz]
    """
    fy = np.asarray(force_lateral, dtype=float)
    fz = np.asarray(force_vertical, dtype=float)
    if filter_hz is None:
        filter_hz = lowpass_hz
    if filter_hz:
        if dt is None:
            raise ValueError("crossing_metrics: filter_hz needs the sample interval dt [s]")
        fy = zero_phase_lowpass(fy, dt, filter_hz)
        fz = zero_phase_lowpass(fz, dt, filter_hz)
    return {
        "stock_lateral_max_N": max_abs_force(fy, 0),
        "stock_vertical_max_N": max_abs_force(fz, 0),
        "frog_lateral_max_N": max_abs_force(fy, 1),
        "frog_vertical_max_N": max_abs_force(fz, 1),
        "wheelset_vertical_displacement_max_m": max_vertical_displacement(wheelset_vertical,
                                                                          wheelset_vertical_reference),
        "derailment_coefficient_max": _nanmax(derailment_coefficient(fy, fz, static_wheel_load, min_load_fraction)),
        "wheel_load_reduction_max": _nanmax(wheel_load_reduction(fz, static_wheel_load, min_load_fraction)),
    }


# ------------------------------------------------------------------------------ impact forces at their bandwidth
#: -3 dB frequency of the broadband force in which P1 is sought (docs/dynamics.md section 6). [Hz]
P1_FILTER_HZ = 2000.0
#: The P1 band is low-passed only at sample rates of at least this many times :data:`P1_FILTER_HZ` (8 kHz, steps
#: up to 0.125 ms); closer to the Nyquist frequency the filter removes little and its overshoot on a sharp rise
#: (about 1 %) would lift the peak above the raw one, so the raw samples are the band. [-]
P1_MIN_SAMPLES_PER_CUTOFF = 4.0
#: -3 dB frequency of the low-pass that defines P2 (docs/dynamics.md section 6). [Hz]
P2_FILTER_HZ = 150.0
#: P1 is sought within this time either side of the wheel's P2 peak. [s]
P1_WINDOW_S = 0.010
#: Low-pass of Y and Q before the EN 14363 quotients. [Hz]
EN14363_FILTER_HZ = 20.0
#: Length of the EN 14363 sliding mean, in distance travelled. [m]
EN14363_WINDOW_M = 2.0

#: Keys of :func:`impact_forces` in :func:`run_metrics`.
IMPACT_METRIC_KEYS: tuple[str, ...] = ("frog_vertical_p1_N", "frog_vertical_p2_N")
#: Keys of :func:`en14363_quotients` in :func:`run_metrics`.
EN14363_METRIC_KEYS: tuple[str, ...] = ("derailment_coefficient_en14363_max", "wheel_load_reduction_en14363_max")
#: Every key of :func:`run_metrics`, in this order.
ALL_METRIC_KEYS: tuple[str, ...] = METRIC_KEYS + IMPACT_METRIC_KEYS + EN14363_METRIC_KEYS


def impact_band_hz(dt: float, cutoff_hz: float = P1_FILTER_HZ) -> float | None:
    """-3 dB frequency of the broadband (P1) force at sample interval ``dt`` [s]: ``cutoff_hz`` if the sample rate
    is at least :data:`P1_MIN_SAMPLES_PER_CUTOFF` times it, else None (the raw samples). [Hz]"""
    return float(cutoff_hz) if 1.0 / dt >= P1_MIN_SAMPLES_PER_CUTOFF * cutoff_hz * (1 - 1e-9) else None


def sliding_mean(signal: np.ndarray, distance: np.ndarray, length: float) -> np.ndarray:
    """Centred sliding mean over ``length`` of distance travelled, along axis 0.

    ``m(s_i) = (1 / L) * integral of f(s) ds over [s_i - L/2, s_i + L/2]``, with ``f`` linear between the samples
    (the exact integral of the piecewise-linear interpolant, so the samples need not be equally spaced in
    distance: a mean over 2 m of track, not over the time the vehicle takes at its mean speed). Evaluated at
    every sample whose window lies wholly inside the record; NaN where it does not, and for windows holding a
    NaN sample (no value is invented for a gap).

    Parameters
    ----------
    signal : ndarray, shape (n, ...)
        Samples along axis 0.
    distance : ndarray, shape (n,) or broadcastable to ``signal``
        Position of each sample along the track, strictly monotonic in either direction (a trailing move runs
        towards -x); the distance travelled is ``|distance - distance[0]|``. [m]
    length : float
        Window length ``L``. [m]

    Raises
    ------
    ValueError
        For a non-positive length, mismatched shapes or positions that are not strictly monotonic.
    """
    f = np.asarray(signal, dtype=float)
    if not (length > 0.0):
        raise ValueError(f"sliding_mean: length must be > 0 m, got {length!r}")
    d = np.asarray(distance, dtype=float)
    if d.ndim == 1:
        d = d.reshape((-1,) + (1,) * (f.ndim - 1))
    try:
        d = np.broadcast_to(d, f.shape)
    except ValueError:
        raise ValueError(f"sliding_mean: distance of shape {np.shape(distance)} does not fit the signal of shape "
                         f"{f.shape}") from None
    n = f.shape[0]
    out = np.full(f.shape, np.nan)
    if n < 2:
        return out
    f2 = f.reshape(n, -1)
    d2 = d.reshape(n, -1)
    o2 = out.reshape(n, -1)
    half = 0.5 * length
    grid = None  # the positions' part of the previous column, reused by a column with the same positions
    for c in range(f2.shape[1]):
        if grid is None or not np.array_equal(d2[:, c], grid[0]):
            s = np.abs(d2[:, c] - d2[0, c])
            ds = np.diff(s)
            if not np.all(ds > 0.0):
                raise ValueError("sliding_mean: positions must be strictly monotonic along the record")
            ok = (s - half >= s[0] - 1e-12) & (s + half <= s[-1] + 1e-12)
            lo, hi = s[ok] - half, s[ok] + half
            # the sample interval holding each window end, and the distance into it
            k_lo = np.clip(np.searchsorted(s, lo, side="right") - 1, 0, n - 2)
            k_hi = np.clip(np.searchsorted(s, hi, side="right") - 1, 0, n - 2)
            grid = (d2[:, c], s, ds, ok, lo, hi, k_lo, lo - s[k_lo], k_hi, hi - s[k_hi])
        _, s, ds, ok, lo, hi, k_lo, h_lo, k_hi, h_hi = grid
        y = f2[:, c]
        bad = ~np.isfinite(y)
        y = np.where(bad, 0.0, y)
        cum = np.concatenate([[0.0], np.cumsum(0.5 * (y[1:] + y[:-1]) * ds)])
        slope = np.diff(y) / ds

        def integral(k, h):
            return cum[k] + y[k] * h + 0.5 * slope[k] * h * h

        m = (integral(k_hi, h_hi) - integral(k_lo, h_lo)) / length
        if bad.any():
            nbad = np.concatenate([[0], np.cumsum(bad)])
            i0 = np.clip(np.searchsorted(s, lo, side="right") - 1, 0, n - 1)
            i1 = np.clip(np.searchsorted(s, hi, side="left"), 0, n - 1)
            m[(nbad[i1 + 1] - nbad[i0]) > 0] = np.nan
        o2[ok, c] = m
    return out


def impact_forces(force_vertical: np.ndarray, dt: float, *, p1_filter_hz: float = P1_FILTER_HZ,
                  p2_filter_hz: float = P2_FILTER_HZ, window: float = P1_WINDOW_S) -> dict:
    """P1 and P2 (Jenkins et al. 1974) of a set of wheel-load histories.

    Jenkins, Stephenson, Clayton, Morland & Lyon, "The effect of track and vehicle parameters on wheel/rail
    vertical dynamic forces", Railway Engineering Journal 3(1), 1974, 2-16: a wheel meeting a sudden change of
    its vertical path (a dipped joint; here the wing-to-nose transfer) first loads the rail with **P1**, a
    high-frequency force peak (the wheel and the rail's effective mass on the contact stiffness, several hundred
    Hz) within about a millisecond, and then with **P2**, a lower-frequency force (the unsprung mass with the rail
    on the track stiffness, 30-90 Hz) that peaks a few milliseconds later. Defined here from the time series:

    - ``P2`` = the maximum of the wheel load low-passed at ``p2_filter_hz`` (:func:`zero_phase_lowpass`; 150 Hz
      passes the whole P2 band with gain >= 0.99 up to 90 Hz and takes the P1 band above 300 Hz down by at least
      40 dB), over the wheels and the run;
    - ``P1`` = the maximum of the broadband wheel load, low-passed at ``p1_filter_hz`` (2 kHz) when the sample rate
      is at least 4 times that (8 kHz, :func:`impact_band_hz`), else raw (at the default 5 kHz the record holds
      nothing above 2.5 kHz), within ``window`` either side of the same wheel's P2 peak, the largest over the
      wheels. The window ties P1 to the impact that causes P2 (10 ms covers the rise of the slowest, 30 Hz,
      P2 from the impact to its peak, a quarter period of 8.3 ms); a short spike elsewhere is not P1 but stays in
      the broadband force maxima.

    Parameters
    ----------
    force_vertical : ndarray, shape (n, k)
        Wheel loads Q of k wheels (e.g. the four frog-side wheels). [N]
    dt : float
        Sample interval. [s]
    p1_filter_hz, p2_filter_hz : float
        -3 dB frequencies of the two bands. [Hz]
    window : float
        Half width of the P1 search window around each wheel's P2 peak. [s]

    Returns
    -------
    dict
        ``p1``, ``p2`` [N]; ``p1_sample``, ``p2_sample`` (indices along axis 0) and ``p1_wheel``, ``p2_wheel``
        (indices along axis 1) where they occur; ``p1_filter_hz`` (None when raw) and ``p2_filter_hz``. [Hz]
    """
    q = np.asarray(force_vertical, dtype=float)
    if q.ndim == 1:
        q = q[:, None]
    n = q.shape[0]
    out = {"p1": float("nan"), "p2": float("nan"), "p1_sample": -1, "p2_sample": -1, "p1_wheel": -1,
           "p2_wheel": -1, "p1_filter_hz": None, "p2_filter_hz": float(p2_filter_hz)}
    if n == 0 or q.shape[1] == 0:
        return out
    band = impact_band_hz(dt, p1_filter_hz)
    if band is not None:
        bb = zero_phase_lowpass(q, dt, band)
        out["p1_filter_hz"] = band
    else:  # the record is too coarse for a 2 kHz band to remove anything: the raw samples are the band
        bb = np.nan_to_num(q)
    lp = zero_phase_lowpass(q, dt, p2_filter_hz)
    w = int(round(window / dt))
    i2 = np.argmax(lp, axis=0)
    p2 = lp[i2, np.arange(q.shape[1])]
    p1 = np.empty(q.shape[1])
    i1 = np.empty(q.shape[1], dtype=int)
    for j in range(q.shape[1]):
        a, b = max(0, i2[j] - w), min(n, i2[j] + w + 1)
        k = int(np.argmax(bb[a:b, j]))
        p1[j], i1[j] = bb[a + k, j], a + k
    j2, j1 = int(np.argmax(p2)), int(np.argmax(p1))
    out.update(p1=float(p1[j1]), p2=float(p2[j2]), p1_sample=int(i1[j1]), p2_sample=int(i2[j2]), p1_wheel=j1,
               p2_wheel=j2)
    return out


def en14363_quotients(force_lateral: np.ndarray, force_vertical: np.ndarray, distance: np.ndarray, dt: float,
                      static_wheel_load: float, *, filter_hz: float = EN14363_FILTER_HZ,
                      window_m: float = EN14363_WINDOW_M, min_load_fraction: float = 0.05):
    """The safety quotients processed as EN 14363 processes them: ``(Y/Q)_2m`` and ``(dQ/Q0)_2m``.

    EN 14363 (on-track tests and simulation for acceptance, assessment quantities of running safety; summary of
    the UIC 518 / EN 14363 assessment quantities: gensys.se/course/UIC518_tests.html) evaluates the derailment
    quotient as ``(Y/Q)_2m``: Y and Q low-pass filtered at 20 Hz, their quotient formed, then a sliding mean over
    2 m of track. The same processing is applied to the wheel unloading ``dQ/Q0 = (Q0 - Q) / Q0`` with Q0 the
    static wheel load (EN 14363's quantity of the twist test, limit 0.6; the paper's Eq. 17 uses the wheelset's
    instantaneous mean load instead). Samples with the filtered ``Q < min_load_fraction * Q0`` have no quotient
    (NaN) and make their windows NaN. EN 14363 samples the mean every 0.5 m and takes percentiles over many
    track sections; for one crossing the maximum of the mean at every sample is reported (the envelope of any
    0.5 m sampling of it).

    Parameters
    ----------
    force_lateral, force_vertical : ndarray, shape (n, wheelsets, 2)
        Wheel/rail forces. [N]
    distance : ndarray, shape (n, wheelsets)
        Track position of each wheelset (the sliding mean runs over each wheelset's own distance). [m]
    dt : float
        Sample interval. [s]
    static_wheel_load : float
        Q0. [N]
    filter_hz : float
        -3 dB frequency of the low-pass of Y and Q. [Hz]
    window_m : float
        Length of the sliding mean. [m]
    min_load_fraction : float
        Threshold of the quotients as a fraction of Q0. [-]

    Returns
    -------
    yq, dq : ndarray, shape (n, wheelsets, 2)
        ``|Y/Q|_2m`` and ``(dQ/Q0)_2m`` per sample and wheel (NaN within half a window of the record ends). [-]
    """
    fy = zero_phase_lowpass(np.asarray(force_lateral, dtype=float), dt, filter_hz)
    fz = zero_phase_lowpass(np.asarray(force_vertical, dtype=float), dt, filter_hz)
    x = np.asarray(distance, dtype=float)[:, :, None]
    yq = derailment_coefficient(fy, fz, static_wheel_load, min_load_fraction)
    dq = (static_wheel_load - fz) / static_wheel_load
    dq[fz < min_load_fraction * static_wheel_load] = np.nan
    return sliding_mean(yq, x, window_m), sliding_mean(dq, x, window_m)


def metric_filters(force_filter_hz: float | None, *, p1_filter_hz: float | None = P1_FILTER_HZ,
                   p2_filter_hz: float = P2_FILTER_HZ) -> dict[str, dict]:
    """Which processing each metric of :func:`run_metrics` used (``summary.json`` ``metric_filters``).

    Per key: ``lowpass_hz`` (-3 dB frequency of the zero-phase Butterworth low-pass of the forces; None = raw),
    ``sliding_mean_m`` (None = none) and a ``definition``.
    """
    ff = float(force_filter_hz) if force_filter_hz else None
    paper = {"lowpass_hz": ff, "sliding_mean_m": None}
    out = {k: dict(paper, definition="max over wheelsets and time (paper Eq. 12)") for k in METRIC_KEYS[:4]}
    out["wheelset_vertical_displacement_max_m"] = {"lowpass_hz": None, "sliding_mean_m": None,
                                                   "definition": "max |z_ws(t) - z_ws(0)|, displacement unfiltered"}
    out["derailment_coefficient_max"] = dict(paper, definition="max |Y/Q| (paper Eq. 16)")
    out["wheel_load_reduction_max"] = dict(paper, definition="max |P - Q| / P, P the wheelset mean (paper Eq. 17)")
    out["frog_vertical_p1_N"] = {"lowpass_hz": p1_filter_hz, "sliding_mean_m": None, "window_s": P1_WINDOW_S,
                                 "definition": "P1: max broadband frog-side Q within the window around the same "
                                               "wheel's P2 peak (Jenkins et al. 1974)"}
    out["frog_vertical_p2_N"] = {"lowpass_hz": float(p2_filter_hz), "sliding_mean_m": None,
                                 "definition": "P2: max frog-side Q low-passed at the P2 band (Jenkins et al. 1974)"}
    en = {"lowpass_hz": EN14363_FILTER_HZ, "sliding_mean_m": EN14363_WINDOW_M}
    out["derailment_coefficient_en14363_max"] = dict(en, definition="max (|Y/Q|)_2m (EN 14363)")
    out["wheel_load_reduction_en14363_max"] = dict(en, definition="max ((Q0 - Q) / Q0)_2m, Q0 static (EN 14363)")
    return out


def run_metrics(force_lateral: np.ndarray, force_vertical: np.ndarray, wheelset_vertical: np.ndarray,
                wheelset_x: np.ndarray | None, dt: float, static_wheel_load: float, *,
                wheelset_vertical_reference: np.ndarray | None = None, force_filter: float | None = None,
                min_load_fraction: float = 0.05):
    """Every metric of a run, keyed by :data:`ALL_METRIC_KEYS`, with the processing each one used.

    The paper's metrics (:func:`crossing_metrics`) at ``force_filter``; P1 and P2 of the frog-side wheels
    (:func:`impact_forces`) and the EN 14363 quotients (:func:`en14363_quotients`) at their own bands, whatever
    ``force_filter`` is. Without ``wheelset_x`` the EN 14363 quotients are NaN (no distance to average over).

    Parameters
    ----------
    force_lateral, force_vertical : ndarray, shape (n, wheelsets, 2)
        Wheel/rail forces. [N]
    wheelset_vertical : ndarray, shape (n, wheelsets)
        Wheelset vertical displacement. [m]
    wheelset_x : ndarray, shape (n, wheelsets), optional
        Track position of each wheelset. [m]
    dt : float
        Sample interval. [s]
    static_wheel_load : float
        P0 = Q0. [N]
    wheelset_vertical_reference : ndarray, optional
        Reference of the displacement (default: the first sample). [m]
    force_filter : float, optional
        -3 dB frequency of the paper's metrics' low-pass; None or 0 = raw. [Hz]
    min_load_fraction : float
        Threshold of the quotients as a fraction of P0. [-]

    Returns
    -------
    metrics : dict
        By :data:`ALL_METRIC_KEYS`.
    filters : dict
        :func:`metric_filters`, with the P1 band actually used.
    where : dict
        Where P1 and P2 occur: ``p1_wheelset``, ``p1_t_s``, ``p2_wheelset``, ``p2_t_s`` and, with
        ``wheelset_x``, ``p1_x_m``, ``p2_x_m``. [-, s, m]
    """
    m = crossing_metrics(force_lateral, force_vertical, wheelset_vertical, static_wheel_load,
                         wheelset_vertical_reference=wheelset_vertical_reference,
                         min_load_fraction=min_load_fraction, filter_hz=force_filter or None, dt=dt)
    fz = np.asarray(force_vertical, dtype=float)
    imp = impact_forces(fz[:, :, 1], dt)
    m["frog_vertical_p1_N"] = imp["p1"]
    m["frog_vertical_p2_N"] = imp["p2"]
    where = {}
    if imp["p1_sample"] >= 0:
        where = {"p1_wheelset": imp["p1_wheel"], "p1_t_s": imp["p1_sample"] * dt,
                 "p2_wheelset": imp["p2_wheel"], "p2_t_s": imp["p2_sample"] * dt}
    if wheelset_x is not None and fz.shape[0] >= 2:
        x = np.asarray(wheelset_x, dtype=float)
        if where:
            where["p1_x_m"] = float(x[imp["p1_sample"], imp["p1_wheel"]])
            where["p2_x_m"] = float(x[imp["p2_sample"], imp["p2_wheel"]])
        yq, dq = en14363_quotients(force_lateral, fz, x, dt, static_wheel_load,
                                   min_load_fraction=min_load_fraction)
        m["derailment_coefficient_en14363_max"] = _nanmax(yq)
        m["wheel_load_reduction_en14363_max"] = _nanmax(dq)
    else:
        m["derailment_coefficient_en14363_max"] = float("nan")
        m["wheel_load_reduction_en14363_max"] = float("nan")
    filters = metric_filters(force_filter, p1_filter_hz=imp["p1_filter_hz"])
    return {k: m[k] for k in ALL_METRIC_KEYS}, filters, where


def wheel_field_edge_distance_min(normal_force: np.ndarray, u_wheel: np.ndarray, field_edge_u: float,
                                  threshold: float = CARRYING_FORCE) -> float:
    """Smallest lateral distance over a run between a carrying contact and the field-side end of the wheel's
    running surface (the start of the outer chamfer), negative on the chamfer.

    Parameters
    ----------
    normal_force : ndarray (n, wheelsets, candidates)
        Normal force of every candidate. [N]
    u_wheel : ndarray, same shape
        Wheel-profile coordinate of each candidate's contact point (from the tape circle, + field side). [m]
    field_edge_u : float
        Field-side end of the running surface, ``WheelProfile.field_edge_u``. [m]
    threshold : float
        A contact carries when its normal force exceeds this (default 1 kN). [N]

    Returns
    -------
    float
        ``min (field_edge_u - u_wheel)`` over carrying contacts [m]; ``+inf`` if none carries.
    """
    n = np.asarray(normal_force, dtype=float)
    u = np.asarray(u_wheel, dtype=float)
    carry = (n > threshold) & np.isfinite(u)
    if not carry.any():
        return float("inf")
    return float(field_edge_u - u[carry].max())
