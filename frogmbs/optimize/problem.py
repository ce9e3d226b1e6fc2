"""Design spaces, objective and safety check of the frog-geometry optimisation (paper section 4).

The PSO works on a design vector whose meaning, units and constraints are declared by a :class:`DesignSpace`.
The two spaces of Zhang, Shen & Wang (2022) are built by :func:`wing_lift_space` (Eq. 14-15) and
:func:`nose_height_space` (Eq. 20-21). :func:`objective` is Eq. 13 and :func:`safety_ok` Eq. 16-17; :func:`assess`
combines them into the :class:`Evaluation` that an ``evaluate`` function hands back to the runner.

Constraint handling
-------------------
The paper's ordering constraints are strict (``0 < h_1 < ... < h_9 < h_max``). A floating-point design that
satisfies them "just" (two equal heights after rounding to 0.01 mm, as in the paper's Table 3) would be ambiguous,
so every space carries a minimum step ``min_step`` [m] (default ``1e-5`` m = 0.01 mm, the resolution of the paper's
tables and far below any rail-grinding tolerance). A design is feasible if

- every value lies in its closed interval ``[lower_i, upper_i]``; the factories set these to the paper's open bounds
  moved inwards by ``min_step`` (``lower = 0 + min_step`` etc.), and
- neighbours differ by at least ``min_step`` in the declared order.

Both together imply the paper's strict inequalities. :meth:`DesignSpace.repair` maps any vector to the **nearest
feasible design in the Euclidean norm** (a projection onto a convex polytope): subtracting ``k * min_step`` from the
k-th value turns "strictly increasing with step >= min_step" into "non-decreasing" with non-decreasing bounds, whose
least-squares solution is bounded isotonic regression, computed exactly by the pool-adjacent-violators algorithm
for separable convex objectives (Best, Chakravarti & Ubhaya 2000); the shift is then added back. A decreasing space
is handled by reversing the vector. Already-feasible designs are returned unchanged (bit for bit).

Load cases
----------
A robust design is scored over several load cases (directions, speeds, lateral offsets, wheel profiles; the
scenario's ``[[optimize.cases]]``). :func:`aggregate` turns the cases' objectives into one ("mean", "worst" or
"cvar", the conditional value at risk of Rockafellar & Uryasev 2000) and :func:`assess_cases` makes the design's
:class:`Evaluation`: failed if any case failed, feasible only if every case is safe. Neither knows how a case is
simulated. With per-case references ``J_i0`` (scenario key ``optimize.case_scale = "initial"``: each case's
objective in the initial design) the cases are aggregated relative, ``J_i(x) / J_i0`` [-], 1 = as good as the
initial design in that case, so a large case (the diverging route's flange forces) cannot outweigh a small one and
with "worst" the objective is the largest relative deterioration over the cases.

References
----------
Rockafellar, R. T.; Uryasev, S. Optimization of conditional value-at-risk. J. Risk 2 (2000) 21-41.
doi:10.21314/JOR.2000.038
Zhang, R.; Shen, G.; Wang, X. Research on Geometric Parameters Optimization of Fixed Frog Based on Particle Swarm
Optimization Algorithm. Appl. Sci. 2022, 12, 11549. doi:10.3390/app122211549
Best, M. J.; Chakravarti, N.; Ubhaya, V. A. Minimizing separable convex functions subject to simple chain
constraints. SIAM J. Optim. 10 (2000) 658-672. doi:10.1137/S1052623497314970
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

from frogmbs.errors import InputError, check_range

__all__ = [
    "AGGREGATES",
    "CASE_SCALES",
    "DEFAULT_MARGIN",
    "OBJECTIVE_KEYS",
    "SAFETY_KEYS",
    "DesignSpace",
    "Evaluation",
    "aggregate",
    "assess",
    "assess_cases",
    "check_case_probabilities",
    "check_case_references",
    "nose_height_space",
    "objective",
    "safety_ok",
    "wing_lift_space",
]

#: Default minimum step between neighbouring key-section values and distance to the open bounds. [m]
DEFAULT_MARGIN = 1e-5

#: Metric keys of the four partial objectives f1..f4 of Eq. 12, in the order of the weights w1..w4.
OBJECTIVE_KEYS: tuple[str, ...] = (
    "stock_lateral_max_N",
    "stock_vertical_max_N",
    "frog_lateral_max_N",
    "frog_vertical_max_N",
)
#: Metric keys of the safety constraints Eq. 16 and Eq. 17.
SAFETY_KEYS: tuple[str, ...] = ("derailment_coefficient_max", "wheel_load_reduction_max")

# Gaps between ordered neighbours are checked with this relative tolerance on min_step, to absorb the rounding of
# ``y + k * min_step`` in repair() (about 1e-19 m for heights of a few mm; min_step * 1e-9 is 1e-14 m).
_GAP_RTOL = 1e-9
# Inputs further than this many spans outside the bounds are limited before the projection so that the
# pool-adjacent-violators means cannot overflow (only affects absurd vectors such as 1e300; the result stays feasible).
_FAR = 1e6


@dataclass(frozen=True)
class DesignSpace:
    """Names, units, bounds and ordering of a design vector.

    Parameters
    ----------
    names : sequence of str
        Name of each design variable, e.g. ``("h1", ..., "h9")``.
    lower, upper : sequence of float
        Closed bounds of each variable that a reported design must satisfy, in the variable's unit. For the paper's
        open bounds the factories pass the open bound moved inwards by ``min_step``.
    units : str or sequence of str
        Unit of each variable (one string for all). The PSO's ``v_max`` is in these units per iteration.
    order : {None, "increasing", "decreasing"}
        Ordering constraint along the vector: ``x[k+1] - x[k] >= min_step`` ("increasing") or
        ``x[k] - x[k+1] >= min_step`` ("decreasing"); None for a plain box.
    min_step : float
        Minimum gap between ordered neighbours, in the variables' unit; must be > 0 when ``order`` is set so that
        the ordering is strict.
    sections : sequence of str, optional
        Key-section label of each variable (paper Fig. 7 / Fig. 13), for reports.
    title : str, optional
        One-line description.

    Raises
    ------
    InputError
        If the lengths disagree, a bound is not finite, ``lower > upper``, ``min_step`` is negative (or zero with an
        order), or the constraints leave no feasible design.
    """

    names: tuple[str, ...]
    lower: tuple[float, ...]
    upper: tuple[float, ...]
    units: tuple[str, ...] | str = "m"
    order: Literal["increasing", "decreasing"] | None = None
    min_step: float = 0.0
    sections: tuple[str, ...] = ()
    title: str = ""
    # derived, computed in __post_init__: effective bounds in the increasing frame, shifted by k * min_step
    _shift_lo: np.ndarray = field(init=False, repr=False, compare=False)
    _shift_hi: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        names = tuple(str(n) for n in self.names)
        d = len(names)
        if d == 0:
            raise InputError("DesignSpace.names must name at least one variable, got none")
        lower = tuple(float(v) for v in self.lower)
        upper = tuple(float(v) for v in self.upper)
        units = (self.units,) * d if isinstance(self.units, str) else tuple(str(u) for u in self.units)
        sections = tuple(str(s) for s in self.sections)
        for label, seq in (("lower", lower), ("upper", upper), ("units", units)):
            if len(seq) != d:
                raise InputError(f"DesignSpace.{label} must have {d} entries (one per name), got {len(seq)}")
        if sections and len(sections) != d:
            raise InputError(f"DesignSpace.sections must have {d} entries (one per name), got {len(sections)}")
        if self.order not in (None, "increasing", "decreasing"):
            raise InputError(f"DesignSpace.order must be None, 'increasing' or 'decreasing', got {self.order!r}")
        step = float(self.min_step)
        if not math.isfinite(step) or step < 0 or (self.order is not None and step == 0):
            need = "> 0 (an ordered space needs a strict step)" if self.order else ">= 0"
            raise InputError(f"DesignSpace.min_step must be finite and {need} [{units[0]}], got {self.min_step!r}")
        for i, (lo, hi) in enumerate(zip(lower, upper)):
            if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
                raise InputError(
                    f"DesignSpace bounds of {names[i]!r} must be finite with lower <= upper [{units[i]}], "
                    f"got [{lo!r}, {hi!r}]"
                )
        for attr, value in (("names", names), ("lower", lower), ("upper", upper), ("units", units),
                            ("sections", sections), ("min_step", step)):
            object.__setattr__(self, attr, value)

        # Effective bounds in the increasing frame: propagate each bound along the order by min_step.
        perm = self._perm()
        lo = np.asarray(lower)[perm]
        hi = np.asarray(upper)[perm]
        s = step if self.order else 0.0
        if self.order is not None:
            for k in range(1, d):
                lo[k] = max(lo[k], lo[k - 1] + s)
            for k in range(d - 2, -1, -1):
                hi[k] = min(hi[k], hi[k + 1] - s)
        if np.any(lo > hi):
            k = int(np.argmax(lo > hi))
            raise InputError(
                f"DesignSpace constraints leave no feasible design: {names[perm[k]]!r} would need to be in "
                f"[{lo[k]:g}, {hi[k]:g}] {units[perm[k]]} (bounds too tight for {d} values {self.order or ''} "
                f"with min_step {step:g})"
            )
        ramp = s * np.arange(d)
        object.__setattr__(self, "_shift_lo", lo - ramp)
        object.__setattr__(self, "_shift_hi", hi - ramp)

    # ------------------------------------------------------------------ basic properties
    @property
    def dim(self) -> int:
        """Number of design variables D."""
        return len(self.names)

    @property
    def lower_bounds(self) -> np.ndarray:
        """Closed lower bounds as an array (copy), in the variables' units."""
        return np.asarray(self.lower, dtype=float)

    @property
    def upper_bounds(self) -> np.ndarray:
        """Closed upper bounds as an array (copy), in the variables' units."""
        return np.asarray(self.upper, dtype=float)

    def _perm(self) -> np.ndarray:
        """Index order that makes the ordering constraint increasing."""
        idx = np.arange(len(self.names))
        return idx[::-1].copy() if self.order == "decreasing" else idx

    # ------------------------------------------------------------------ constraints
    def is_feasible(self, x: Any) -> bool | np.ndarray:
        """Whether ``x`` satisfies every constraint (bounds and strict ordering with ``min_step``).

        Parameters
        ----------
        x : array_like, shape (D,) or (n, D)
            Design vector(s), in the variables' units.

        Returns
        -------
        bool or ndarray of bool
            One flag per design; False for wrong shape or non-finite values.
        """
        a = np.asarray(x, dtype=float)
        single = a.ndim <= 1
        a2 = np.atleast_2d(a)
        if a2.ndim != 2 or a2.shape[1] != self.dim:
            return False if single else np.zeros(a2.shape[0] if a2.ndim >= 1 else 0, dtype=bool)
        ok = np.all(np.isfinite(a2), axis=1)
        ok &= np.all(a2 >= self.lower_bounds, axis=1) & np.all(a2 <= self.upper_bounds, axis=1)
        if self.order is not None:
            with np.errstate(over="ignore", invalid="ignore"):
                gaps = np.diff(a2[:, self._perm()], axis=1)
            ok &= np.all(gaps > 0, axis=1) & np.all(gaps >= self.min_step * (1 - _GAP_RTOL), axis=1)
        return bool(ok[0]) if single else ok

    def repair(self, x: Any) -> np.ndarray:
        """Nearest feasible design (Euclidean projection onto the feasible set).

        See the module docstring for the method. ``NaN`` entries are replaced by the middle of that variable's
        feasible range and ``+-inf`` by the upper/lower end before projecting; the output always satisfies
        :meth:`is_feasible`.

        Parameters
        ----------
        x : array_like, shape (D,) or (n, D)
            Any vector(s) of floats, in the variables' units.

        Returns
        -------
        ndarray
            Feasible design(s) of the same shape. Rows that are already feasible are returned unchanged.
        """
        a = np.array(x, dtype=float)  # copy
        single = a.ndim == 1
        a2 = np.atleast_2d(a)
        if a2.ndim != 2 or a2.shape[1] != self.dim:
            raise InputError(f"design vector must have shape ({self.dim},) or (n, {self.dim}), got {a.shape}")
        perm = self._perm()
        step = self.min_step if self.order else 0.0
        ramp = step * np.arange(self.dim)
        lo, hi = self._shift_lo, self._shift_hi
        far = _FAR * (float(np.max(hi) - np.min(lo)) + float(np.max(np.abs(np.r_[lo, hi]))) + 1.0)
        feasible = np.atleast_1d(self.is_feasible(a2))
        for r in np.flatnonzero(~feasible):
            y = a2[r, perm] - ramp
            y = np.where(np.isnan(y), 0.5 * (lo + hi), y)
            y = np.clip(y, lo - far, hi + far)  # also maps +-inf
            y = (_bounded_isotonic(y, lo, hi) if self.order is not None else np.clip(y, lo, hi)) + ramp
            a2[r, perm] = np.clip(y, self.lower_bounds[perm], self.upper_bounds[perm])
        return a2[0] if single else a2

    def sample(self, rng: np.random.Generator, n: int) -> np.ndarray:
        """``n`` random feasible designs ("randomly generate N groups ... according to the constraints").

        A box space is sampled uniformly. An ordered space is sampled uniformly over its feasible polytope: sorted
        uniform values in the shifted (non-decreasing) frame are order statistics, uniform over the ordered simplex;
        rows violating a per-variable bound are rejected (acceptance is about 48 % for the wing-lift space, > 99 % for
        the nose space). If 100 rounds of draws do not give ``n`` designs (a space whose acceptance is tiny), the
        remainder is filled with repaired uniform draws (feasible, no longer uniform).

        Parameters
        ----------
        rng : numpy.random.Generator
            Source of randomness.
        n : int
            Number of designs.

        Returns
        -------
        ndarray, shape (n, D)
        """
        n = int(n)
        d = self.dim
        if self.order is None:
            return rng.uniform(self.lower_bounds, self.upper_bounds, size=(n, d))
        perm = self._perm()
        lo, hi = self._shift_lo, self._shift_hi
        accepted: list[np.ndarray] = []
        have = 0
        for _ in range(100):
            if have >= n:
                break
            y = np.sort(rng.uniform(lo[0], hi[-1], size=(max(2 * (n - have), 16), d)), axis=1)
            y = y[np.all((y >= lo) & (y <= hi), axis=1)]
            accepted.append(y)
            have += len(y)
        y = np.concatenate(accepted)[:n] + self.min_step * np.arange(d)
        x = np.empty_like(y)
        x[:, perm] = y
        if len(x) < n:
            x = np.vstack([x, self.repair(rng.uniform(self.lower_bounds, self.upper_bounds, size=(n - len(x), d)))])
        return self.repair(x)  # identity except where rounding of y + k * min_step crossed a bound by an ulp

    # ------------------------------------------------------------------ serialisation
    def to_dict(self) -> dict[str, Any]:
        """Plain-data description (JSON-serialisable); inverse of :meth:`from_dict`."""
        return {
            "names": list(self.names),
            "lower": list(self.lower),
            "upper": list(self.upper),
            "units": list(self.units),
            "order": self.order,
            "min_step": self.min_step,
            "sections": list(self.sections),
            "title": self.title,
        }

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> DesignSpace:
        """Rebuild a space written by :meth:`to_dict`."""
        return cls(
            names=tuple(data["names"]),
            lower=tuple(data["lower"]),
            upper=tuple(data["upper"]),
            units=tuple(data["units"]),
            order=data.get("order"),
            min_step=data.get("min_step", 0.0),
            sections=tuple(data.get("sections", ())),
            title=data.get("title", ""),
        )


def _bounded_isotonic(y: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Least-squares non-decreasing fit of ``y`` with ``lo <= fit <= hi`` (``lo``, ``hi`` non-decreasing).

    Pool-adjacent-violators for a separable convex objective (Best, Chakravarti & Ubhaya 2000): a block of pooled
    values takes the block mean clipped to the intersection of its members' bounds, ``[max lo, min hi]``; adjacent
    blocks are pooled while they violate the order. With non-decreasing bounds that intersection never empties.
    """
    sums: list[float] = []
    counts: list[int] = []
    lows: list[float] = []
    highs: list[float] = []
    values: list[float] = []
    for v, a, b in zip(y.tolist(), lo.tolist(), hi.tolist()):
        sums.append(v)
        counts.append(1)
        lows.append(a)
        highs.append(b)
        values.append(min(max(v, a), b))
        while len(values) > 1 and values[-2] > values[-1]:
            s2, c2, l2, h2 = sums.pop(), counts.pop(), lows.pop(), highs.pop()
            values.pop()
            sums[-1] += s2
            counts[-1] += c2
            lows[-1] = max(lows[-1], l2)
            highs[-1] = min(highs[-1], h2)
            values[-1] = min(max(sums[-1] / counts[-1], lows[-1]), highs[-1])
    return np.repeat(values, counts)


# ---------------------------------------------------------------------------------------------- the paper's spaces
def wing_lift_space(h_min: float = 2e-3, h_max: float = 5e-3, margin: float = DEFAULT_MARGIN) -> DesignSpace:
    """Design space of the nine wing-rail lifting values (paper Eq. 14-15).

    ``h_k`` (k = 1..9) is the lift of the wing-rail top at key section B..J (paper Fig. 7; section A, the throat,
    has lift 0 and section K, where the nose top is 50 mm wide, ends the transition). Constraints::

        0 < h_1 < h_2 < ... < h_9 < h_max     (Eq. 14)
        h_4 > h_min                           (Eq. 15, section E)

    made strict by ``margin``: ``h_1 >= margin``, ``h_{k+1} - h_k >= margin``, ``h_9 <= h_max - margin``,
    ``h_4 >= h_min + margin``.

    Parameters
    ----------
    h_min : float
        Minimum lift at section E (the paper: 2 mm). [m]
    h_max : float
        Maximum lift (the paper: 5 mm). [m]
    margin : float
        Minimum step that makes the strict inequalities strict. [m]

    Returns
    -------
    DesignSpace
        D = 9, increasing, names ``h1``..``h9``, sections ``B``..``J``.
    """
    check_range("h_max", h_max, 0.0, None, "m", low_open=True)
    check_range("h_min", h_min, 0.0, h_max, "m", high_open=True)
    check_range("margin", margin, 0.0, None, "m", low_open=True)
    lower = [margin] * 9
    lower[3] = h_min + margin
    return DesignSpace(
        names=tuple(f"h{k}" for k in range(1, 10)),
        lower=tuple(lower),
        upper=(h_max - margin,) * 9,
        units="m",
        order="increasing",
        min_step=margin,
        sections=tuple("BCDEFGHIJ"),
        title=f"wing-rail lifting values, 0 < h1 < ... < h9 < {h_max:g} m, h4 > {h_min:g} m (Eq. 14-15)",
    )


def nose_height_space(
    h_A: float = 6e-3, h_H: float = 0.0, h_min: float = 2e-3, margin: float = DEFAULT_MARGIN
) -> DesignSpace:
    """Design space of the six nose-rail height values (paper Eq. 20-21).

    ``h_k`` (k = 1..6) is the lowering of the nose-rail top below the running surface at key section B..G
    (paper Fig. 13: section A is the theoretical point with lowering ``h_A``, section B has a 20 mm top width,
    sections every 5 mm of top width up to H at 50 mm, where the lowering is ``h_H``). Constraints::

        h_A > h_1 > h_2 > ... > h_6 > h_H     (Eq. 20)
        h_1 > h_min                           (Eq. 21)

    made strict by ``margin`` as in :func:`wing_lift_space`.

    Parameters
    ----------
    h_A : float
        Lowering at section A (the paper: 6 mm). [m]
    h_H : float
        Lowering at section H (the paper: 0). [m]
    h_min : float
        Minimum lowering at section B (the paper: 2 mm). [m]
    margin : float
        Minimum step that makes the strict inequalities strict. [m]

    Returns
    -------
    DesignSpace
        D = 6, decreasing, names ``h1``..``h6``, sections ``B``..``G``.
    """
    check_range("h_A", h_A, h_H, None, "m", low_open=True)
    check_range("h_min", h_min, None, h_A, "m", high_open=True)
    check_range("margin", margin, 0.0, None, "m", low_open=True)
    lower = [h_H + margin] * 6
    lower[0] = max(h_min, h_H) + margin
    return DesignSpace(
        names=tuple(f"h{k}" for k in range(1, 7)),
        lower=tuple(lower),
        upper=(h_A - margin,) * 6,
        units="m",
        order="decreasing",
        min_step=margin,
        sections=tuple("BCDEFG"),
        title=f"nose-rail height values, {h_A:g} m > h1 > ... > h6 > {h_H:g} m, h1 > {h_min:g} m (Eq. 20-21)",
    )


# ------------------------------------------------------------------------------------------- objective and safety
def _metric(metrics: Mapping[str, Any], key: str) -> float:
    try:
        value = metrics[key]
    except (KeyError, TypeError):
        raise InputError(f"metrics must contain {key!r}, got keys {sorted(metrics) if isinstance(metrics, Mapping) else metrics!r}") from None
    try:
        return float(value)
    except (TypeError, ValueError):
        raise InputError(f"metrics[{key!r}] must be a number, got {value!r}") from None


def objective(metrics: Mapping[str, Any], weights: Sequence[float] | Mapping[str, float] | None = None) -> float:
    """Weighted sum of the four peak wheel/rail forces (paper Eq. 12-13).

    .. math:: f = w_1 \\max|F_{yl}| + w_2 \\max|F_{zl}| + w_3 \\max|F_{yr}| + w_4 \\max|F_{zr}|

    with ``l`` the stock-rail side and ``r`` the frog side.

    Parameters
    ----------
    metrics : mapping
        Must contain ``stock_lateral_max_N``, ``stock_vertical_max_N``, ``frog_lateral_max_N``,
        ``frog_vertical_max_N``: peak absolute forces over the crossing. [N]
    weights : sequence of 4 floats or mapping by those keys, optional
        ``w1..w4`` [-], each >= 0. Default all 1, so ``f`` is a plain sum of forces in newtons. The paper does not
        publish its weights ("weighted according to order of magnitude and importance"). A common positive factor
        (e.g. dividing by the static wheel load, 69.5 kN for the paper's vehicle) changes nothing in the search,
        because PSO only compares objective values: only the ratios between weights matter. With equal weights the
        vertical peaks (about 10x the lateral ones) dominate; raise ``w1``, ``w3`` to favour lateral forces.

    Returns
    -------
    float
        Objective [N for unit weights]; NaN/inf if a metric is not finite.

    Raises
    ------
    InputError
        If a key is missing, a value is not a number, or a weight is negative or the wrong number.
    """
    if weights is None:
        w = (1.0, 1.0, 1.0, 1.0)
    elif isinstance(weights, Mapping):
        w = tuple(_metric(weights, k) for k in OBJECTIVE_KEYS)
    else:
        w = tuple(float(v) for v in weights)
    if len(w) != 4 or not all(math.isfinite(v) and v >= 0 for v in w):
        raise InputError(f"objective weights must be 4 finite numbers >= 0 (w1..w4), got {weights!r}")
    return float(sum(wi * _metric(metrics, k) for wi, k in zip(w, OBJECTIVE_KEYS)))


def safety_ok(metrics: Mapping[str, Any], derailment_limit: float = 1.0, unloading_limit: float = 0.6) -> bool:
    """Safety constraints of the paper, Eq. 16-17 (strict inequalities).

    ``max|Y/Q| < derailment_limit`` and ``max|(P - Q)/P| < unloading_limit`` over both sides, with ``P`` the mean
    wheel load of the wheelset.

    Parameters
    ----------
    metrics : mapping
        Must contain ``derailment_coefficient_max`` [-] and ``wheel_load_reduction_max`` [-].
    derailment_limit : float
        Limit of the derailment coefficient (the paper: 1). [-]
    unloading_limit : float
        Limit of the wheel-load reduction rate (the paper: 0.6). [-]

    Returns
    -------
    bool
        True only if both values are finite and strictly below their limits.
    """
    q = _metric(metrics, SAFETY_KEYS[0])
    r = _metric(metrics, SAFETY_KEYS[1])
    return bool(math.isfinite(q) and math.isfinite(r) and q < derailment_limit and r < unloading_limit)


@dataclass(frozen=True)
class Evaluation:
    """Outcome of evaluating one design, as returned by an ``evaluate`` function to the runner.

    Attributes
    ----------
    objective : float
        Objective value (Eq. 13) [N for unit weights]; NaN when the evaluation failed.
    feasible : bool
        Whether the design satisfies the safety constraints (Eq. 16-17). Only feasible evaluations update the PSO's
        personal and global bests.
    status : {"ok", "failed"}
        "failed" if the simulation could not produce a result (diverged, crashed, ...).
    reason : str
        Why the evaluation failed or is infeasible ("" otherwise).
    metrics : dict
        Any JSON-serialisable metrics, e.g. the peak forces and safety values.
    """

    objective: float
    feasible: bool
    status: Literal["ok", "failed"] = "ok"
    reason: str = ""
    metrics: Mapping[str, Any] = field(default_factory=dict)

    @classmethod
    def failed(cls, reason: str, metrics: Mapping[str, Any] | None = None) -> Evaluation:
        """A failed evaluation: objective NaN, not feasible."""
        return cls(objective=math.nan, feasible=False, status="failed", reason=reason, metrics=dict(metrics or {}))


def assess(
    metrics: Mapping[str, Any],
    weights: Sequence[float] | Mapping[str, float] | None = None,
    derailment_limit: float = 1.0,
    unloading_limit: float = 0.6,
    edge_distance_limit: float | None = None,
) -> Evaluation:
    """Objective (Eq. 13) and safety (Eq. 16-17) of one simulated design, as an :class:`Evaluation`.

    Parameters are those of :func:`objective` and :func:`safety_ok`; with ``edge_distance_limit`` [m] a design whose
    ``wheel_field_edge_distance_min_m`` (carrying contact to the wheel's outer chamfer) is below it is infeasible
    too (scenario key ``limits.wheel_field_edge_distance_min``). An unsafe design is ``status="ok"``,
    ``feasible=False`` with the violated limit in ``reason``.
    """
    f = objective(metrics, weights)
    feasible = safety_ok(metrics, derailment_limit, unloading_limit)
    reason = ""
    if not feasible:
        q, r = (_metric(metrics, k) for k in SAFETY_KEYS)
        reason = (
            f"unsafe: derailment coefficient {q:.4g} (limit < {derailment_limit:g}), "
            f"wheel-load reduction {r:.4g} (limit < {unloading_limit:g})"
        )
    d = metrics.get("wheel_field_edge_distance_min_m") if edge_distance_limit is not None else None
    if d is not None and not (float(d) >= edge_distance_limit):
        feasible = False
        reason = (reason + "; " if reason else "") + (
            f"edge contact: carrying contact {float(d) * 1e3:.3g} mm from the wheel's outer chamfer "
            f"(limit >= {edge_distance_limit * 1e3:g} mm)")
    return Evaluation(objective=f, feasible=feasible, status="ok", reason=reason, metrics=dict(metrics))


# ------------------------------------------------------------------------------------------------- load cases
#: The aggregates of :func:`aggregate`.
AGGREGATES: tuple[str, ...] = ("mean", "worst", "cvar")
#: How the case objectives are scaled before :func:`aggregate` (scenario key ``optimize.case_scale``): "none" (as
#: they are, in newtons for unit weights) or "initial" (each divided by the same case's objective in the initial
#: design, dimensionless).
CASE_SCALES: tuple[str, ...] = ("none", "initial")


def check_case_references(reference: Sequence[float], n_cases: int, names: Sequence[str] | None = None) -> list[float]:
    """The per-case reference objectives ``J_i0`` of ``optimize.case_scale = "initial"``, checked.

    Parameters
    ----------
    reference : sequence of float
        One per case, in the cases' order: the case's objective in the initial design [N for unit weights].
    n_cases : int
        Number of cases.
    names : sequence of str, optional
        The case names (for the error message).

    Raises
    ------
    InputError
        Naming ``optimize.case_scale`` if the number differs from ``n_cases`` or a value is not finite and > 0.
    """
    ref = [float(v) for v in reference]
    if len(ref) != n_cases:
        raise InputError(f"optimize.case_scale = 'initial' needs one reference objective per case ({n_cases}), "
                         f"got {len(ref)}")
    for i, v in enumerate(ref):
        if not (math.isfinite(v) and v > 0.0):
            name = names[i] if names is not None and i < len(names) else i
            raise InputError(f"optimize.case_scale = 'initial': the initial design's objective in case {name} is "
                             f"{v!r}, which cannot scale that case (must be finite and > 0); use "
                             "optimize.case_scale = 'none'")
    return ref


def check_case_probabilities(weights: Sequence[float], n_cases: int,
                             names: Sequence[str] | None = None) -> np.ndarray:
    """The cases' probabilities from their weights (``[[optimize.cases]]`` key ``weight``), checked.

    Parameters
    ----------
    weights : sequence of float
        One per case, in the cases' order, each >= 0 and not all 0: the case's probability or any number
        proportional to it (a count of trains, a share of the traffic). [-]
    n_cases : int
        Number of cases.
    names : sequence of str, optional
        The case names (for the error message).

    Returns
    -------
    numpy.ndarray
        ``p_i = w_i / sum(w)``, summing to 1. [-]

    Raises
    ------
    InputError
        Naming the case and ``weight`` if the number differs from ``n_cases``, a weight is not a finite number
        >= 0, or all are 0.
    """
    if len(weights) != n_cases:
        raise InputError(f"the case weights need one weight per case ({n_cases}), got {len(weights)}")
    w = np.empty(n_cases)
    for i, v in enumerate(weights):
        name = f" ({names[i]})" if names is not None and i < len(names) else ""
        ok = isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, (bool, np.bool_))
        if not ok or not (math.isfinite(float(v)) and float(v) >= 0.0):
            raise InputError(f"optimize.cases[{i}]{name}: weight: must be a finite number >= 0 (the case's "
                             f"probability, normalised over the cases) [-], got {v!r}")
        w[i] = float(v)
    total = float(np.sum(w))
    if not total > 0.0:
        raise InputError("optimize.cases: weight: the case weights are all 0; at least one case needs a weight > 0 "
                         "(the weights are the cases' probabilities, normalised over the cases) [-]")
    return w / total


def aggregate(values: Sequence[float], how: str = "mean", alpha: float = 0.75,
              weights: Sequence[float] | None = None) -> float:
    """One objective from the objectives of the load cases, equally likely or with given probabilities.

    Parameters
    ----------
    values : sequence of float
        The case objectives (at least one).
    how : {"mean", "worst", "cvar"}
        ``mean``: the expected value, ``sum_i p_i f_i``. ``worst``: the largest (the weights do not enter: a
        minimax design guards against every case that is simulated, however rare). ``cvar``: the conditional value
        at risk at level ``alpha`` (Rockafellar & Uryasev 2000, the function minimised in their Theorem 1, for a
        discrete distribution of the cases with probabilities ``p_i``),
        ``CVaR_a = min_c { c + sum_i p_i max(f_i - c, 0) / (1 - a) }``: the expectation over the worst
        ``1 - a`` of the probability, the cases taken from the worst down, the boundary case with the fractional
        share of its probability that is left. Equally likely cases (``p_i = 1 / n``): the mean of the worst
        ``(1 - a) n`` cases. ``a = 0`` gives the mean, ``a -> 1`` the worst case of positive probability.
    alpha : float
        Confidence level ``a`` of ``cvar``, in [0, 1). [-]
    weights : sequence of float, optional
        Per case (in order) its weight, >= 0 and not all 0, normalised to the probabilities
        ``p_i = w_i / sum(w)`` (:func:`check_case_probabilities`) [-]. None or all equal: equally likely cases
        (the same arithmetic as without weights, so the results are bit-equal). A case of weight 0 does not
        change ``mean`` or ``cvar`` whatever its objective (but a NaN objective still makes the result NaN).

    Returns
    -------
    float
        NaN if any value is NaN.

    Raises
    ------
    InputError
        For no values, an unknown ``how``, ``alpha`` outside [0, 1) or bad weights.
    """
    if how not in AGGREGATES:
        raise InputError(f"aggregate must be one of {', '.join(AGGREGATES)}, got {how!r}")
    f = np.asarray(values, dtype=float).ravel()
    if f.size == 0:
        raise InputError("aggregate needs at least one case objective, got none")
    p = None
    if weights is not None:
        p = check_case_probabilities(list(weights), f.size)
        if np.all(p == p[0]):  # equally likely: the unweighted arithmetic below, bit-equal to no weights
            p = None
    if np.isnan(f).any():
        return math.nan
    if how == "worst":
        return float(np.max(f))
    if how == "mean":
        return float(np.mean(f)) if p is None else float(np.sum(p * f))
    check_range("cvar_alpha", alpha, 0.0, 1.0, "-", high_open=True)
    if p is not None:
        tail = 1.0 - float(alpha)  # the tail's probability
        total = mass = 0.0
        for i in np.argsort(-f, kind="stable"):  # from the worst case down
            room = tail - mass
            if room <= 0.0:
                break
            take = p[i] if p[i] < room else room
            total += take * float(f[i])
            mass += take
        return total / tail
    tail = (1.0 - float(alpha)) * f.size  # the tail's share of the cases, in cases
    worst_first = np.sort(f)[::-1]
    k = min(int(math.floor(tail + 1e-12)), f.size)
    frac = tail - k
    total = float(np.sum(worst_first[:k])) + (frac * float(worst_first[k]) if k < f.size and frac > 1e-12 else 0.0)
    return total / tail


def _envelope(case_metrics: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Metric-wise worst over the cases: the largest value, the smallest for minimum distances (``*_min_m``)."""
    out: dict[str, Any] = {}
    keys = [k for k in case_metrics[0] if all(k in m for m in case_metrics)] if case_metrics else []
    for k in keys:
        try:
            vals = [float(m[k]) for m in case_metrics]
        except (TypeError, ValueError):
            continue
        out[k] = min(vals) if k.endswith("_min_m") else (sum(vals) if k == "wall_time_s" else max(vals))
    return out


def assess_cases(cases: Sequence[Mapping[str, Any]], how: str = "mean", alpha: float = 0.75,
                 reference: Sequence[float] | None = None, weights: Sequence[float] | None = None) -> Evaluation:
    """The :class:`Evaluation` of one design from its load cases.

    Parameters
    ----------
    cases : sequence of mappings
        One per case, in the scenario's order, each with ``name``, ``status`` ("ok"/"failed"), ``objective``,
        ``feasible``, ``reason`` and ``metrics``; other keys are kept.
    how, alpha
        The aggregate of the case objectives (:func:`aggregate`).
    reference : sequence of float, optional
        Per case (in order) its objective ``J_i0`` in the initial design (``optimize.case_scale = "initial"``,
        :func:`check_case_references`). Given: every record gets ``relative_objective = objective / J_i0`` [-] and
        the aggregate is taken over these (the design's objective is then dimensionless, 1 for the initial
        design); None: over the case objectives as they are.
    weights : sequence of float, optional
        Per case (in order) its weight (``[[optimize.cases]]`` key ``weight``), the probabilities of
        :func:`aggregate`; every record then gets ``probability`` (``w_i / sum(w)``) [-]. None: equally likely.
        The safety limits hold in every case whatever its weight.

    Returns
    -------
    Evaluation
        ``status="failed"`` (objective NaN) if any case failed; otherwise the aggregated objective, feasible only
        if every case is feasible (the safety constraints hold in every case), ``reason`` naming each failed or
        unsafe case. ``metrics`` holds ``cases`` (the records, in order), ``aggregate`` and, per metric, the worst
        over the cases (largest; smallest for ``*_min_m``; ``wall_time_s`` summed).
    """
    if not cases:
        raise InputError("assess_cases needs at least one case, got none")
    records = [dict(c) for c in cases]
    failed = [c for c in records if c.get("status") != "ok"]
    unsafe = [c for c in records if c.get("status") == "ok" and not c.get("feasible")]
    metrics: dict[str, Any] = dict(_envelope([c.get("metrics") or {} for c in records]) if not failed else {})
    metrics["aggregate"] = {"how": how, "alpha": float(alpha) if how == "cvar" else None}
    prob = None
    if weights is not None:
        prob = check_case_probabilities(list(weights), len(records), [c.get("name") for c in records])
        for c, pr in zip(records, prob):
            c["probability"] = float(pr)
        metrics["aggregate"]["probabilities"] = [float(v) for v in prob]
    ref = None
    if reference is not None:
        ref = check_case_references(reference, len(records), [c.get("name") for c in records])
        for c, r in zip(records, ref):
            c["relative_objective"] = float(c["objective"]) / r if c.get("status") == "ok" else math.nan
        metrics["case_scale"] = {"how": "initial", "reference": ref}
    metrics["cases"] = records
    if failed:
        reason = "; ".join(f"case {c.get('name')} failed: {c.get('reason') or 'no reason given'}" for c in failed)
        return Evaluation.failed(reason, metrics)
    f = aggregate([float(c["relative_objective" if ref is not None else "objective"]) for c in records], how, alpha,
                  weights)
    reason = "; ".join(f"case {c.get('name')}: {c.get('reason')}" for c in unsafe)
    return Evaluation(objective=f, feasible=not unsafe, status="ok", reason=reason, metrics=metrics)
