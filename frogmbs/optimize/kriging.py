"""Surrogate-assisted optimisation: a Gaussian-process (Kriging) model with batch expected improvement.

Algorithm (an ask/tell :class:`~frogmbs.optimize.base.Optimizer`, efficient global optimisation after Jones,
Schonlau & Welch 1998, with the "Kriging believer" batch of Ginsbourger, Le Riche & Carraro 2010):

1. The first batch is ``n_initial`` random feasible designs (uniform over the feasible polytope,
   :meth:`DesignSpace.sample`; the first replaced by ``initial_positions``, e.g. the current design).
2. Each later batch: a GP is fitted to every design evaluated so far, in the unit box of the space
   (scikit-learn ``GaussianProcessRegressor``, kernel ``C * Matern(nu=5/2, one length scale per variable) +
   White``, targets normalised). An unsafe or failed evaluation enters the model with the worst feasible
   objective seen so far (so the model learns that the region is bad without inventing a force value).
3. ``batch_size`` points are chosen one after the other by maximising the expected improvement
   ``EI(u) = (f* - mu) Phi(z) + sigma phi(z)``, ``z = (f* - mu) / sigma``, with ``f*`` the best feasible
   objective, over a candidate set; after each choice the point is added to the model with its predicted mean
   as a fake observation (Kriging believer, kernel kept), which lowers the EI around it so that the batch
   spreads out. The whole batch is then simulated in parallel, so all workers stay busy.
4. The order constraints are kept exactly: candidates are feasible designs (random ones over the polytope, and
   Gaussian perturbations of the best designs projected by :meth:`DesignSpace.repair`), so every point asked
   for is feasible.
5. With ``trust_region=True`` the candidates are drawn only inside a trust region around the best
   design, after TuRBO-1 (Eriksson et al. 2019): a box of side ``L`` in the unit box, stretched per variable by
   the GP's length scales (``w_i = l_i / (prod l)^(1/D)``), sampled uniformly and projected onto the order
   constraints. ``L`` starts at 0.8, doubles after 3 batches in a row that improve the best by more than 0.1 %
   and halves after ``ceil(max(4, D) / batch_size)`` batches in a row that do not (TuRBO's tolerances); below
   ``2^-7`` it restarts at ``tr_restart_length`` (default 0.8, TuRBO's initial side) around the best design (the
   data are kept, unlike TuRBO, whose restart starts a new initial design: the budgets here are a few hundred
   simulations). The model is still fitted to every
   observation. Why: in the wing problem's real evaluations (the PSO-1000 run) designs 0.02-0.05 of the range
   apart differ by 0.46 kN in the median, about half the goal's 0.5 % (0.87 kN), so the basin worth finding
   is a few hundredths of the range wide in 9 dimensions, which global EI with 200 simulations explores rather
   than refines; restricting the search to a region around the best design is TuRBO's answer to that
   over-exploration. Off by default: on the wing problem after 200 simulations it reached a median 174.23 kN
   over seeds 2022-2025 against 174.57 kN for global EI (seed 2022 only; docs/algorithms.md section 3a): too
   few global-EI seeds to change the default.
6. ``length_scale_max`` is the upper bound of every GP length scale in the unit box (the hyper-parameter fit
   searches ``[0.01, length_scale_max]``). The default 100 is the bound the model always had, so the results and
   checkpoints of earlier runs are unchanged (a checkpoint without the parameter resumes with 100); 2 is TuRBO's
   bound (Eriksson et al. 2019, their code release ``turbo/gp.py``: ARD length scales in ``[0.005, 2]`` of the
   unit cube). Why a cap: a length scale far above the box's side 1 declares the objective flat along that
   variable, so the model stops expecting anything from it; on the wing run's 200 observations the fit put h7-h9
   at 58, 100 and 16, and the expected improvement at the PSO-1000 optimum was 3.5 N (15.4 N at the run's best
   candidate); refitted with the cap 2 it was 70 N (``bench/bench_kriging_diagnose.py``). Measured on the frog
   problem with the trust region (docs/algorithms.md section 3a, 200 simulations, seeds 2022-2026): wing median
   174.47 kN with the cap against 174.23 kN without it (seeds 2022-2025; paired by seed -0.02, -1.02, +0.73,
   +0.22 kN); nose median 169.38 kN (4 of 5 seeds within the goal, seed 2026 stuck at 175.72 kN). The cap
   did not bring the wing to the goal and the global search with it is not measured, so the default stays 100.
7. ``tr_restart_length`` is the side the trust region restarts with after it collapsed (item 5). Why not
   always 0.8: the restart keeps the data and the centre, so a wide box re-explores what the model already knows
   is worse. In the ten trust-region runs with the cap (wing and nose, seeds 2022-2026, 200 simulations;
   ``bench/bench_kriging_history.py``) the batches of sides 0.8 and 0.4 after the first restart cost 282 of the
   2000 simulations and found nothing (wing 120, nose 162), while in the first descent the wing's batches of
   sides 0.2-0.05 found 18-29 N a simulation. The default 0.8 keeps earlier results and checkpoints unchanged.
   Measured on the wing (seeds 2022-2026, side 0.2, 200 simulations): median 174.37 kN against 174.47 kN with
   0.8, paired by seed +0.00, +0.02, +0.16, +0.07, -0.10 kN: no better (docs/algorithms.md section 3a); the
   nose not measured. The default stays 0.8.
8. ``tr_sampling`` is how the trust region's candidates are made feasible. ``"project"`` (the default, as before
   the option): uniform in the box, then projected onto the order constraints (:meth:`DesignSpace.repair`).
   ``"uniform"``: uniform in the intersection of the box and the feasible set, by rejection (up to 32 box draws a
   candidate), with a quarter of the candidates still projected so that the constraint faces stay reachable, and
   projected ones filling up what the rejection did not find. Why: the Euclidean projection maps every box point
   that violates an order onto a face where neighbouring variables are equal (+ ``min_step``), so the projected
   candidates, and with them the proposals, pile up on those faces: 89-98 % of the wing runs' proposals after the
   initial design had at least one such tie (1.9-2.2 on average; the PSO's 2-17 %), and the runs' best designs
   sat on chains of ties (h6 = h7 = h8 = h9 - steps in one seed) the box around them rarely leaves: a chain of k
   tied variables is left in order by only 1/k! of the box. Measured on the wing (200 simulations, seeds 2022
   and 2023 only; the study was stopped): 174.39 and 174.22 kN against 174.31 and 173.19 kN projected (paired
   +0.08, +1.03 kN); 62-66 % of the proposals still had a tie (EI often picks the projected quarter); seed
   2022's best still has h7..h9 0.19-0.22 of the range below the PSO-1000 optimum's. Not better; the nose not
   measured; the default stays "project".
9. ``kriging_space`` is the space the GP and the infill work in. ``"design"`` (the default, as before the
   option): the unit box of the design's bounds, candidates made feasible as in items 4, 5 and 8.
   ``"increments"``: increment variables of the order constraints. In the increasing frame (a decreasing space
   reversed) with ``y_k = x_k - k min_step`` (non-decreasing on the feasible set, bounded by the space's
   propagated bounds ``lo_k <= y_k <= hi_k``) the coordinates are ``v_0 = (y_0 - lo_0) / R`` and
   ``v_k = (y_k - y_(k-1)) / R`` (the lowest value and the non-negative increments beyond ``min_step``, all in
   units of ``R = hi_(D-1) - lo_0``); the map back is ``y = lo_0 + R cumsum(v)``, affine and exact (to rounding,
   which the map back keeps inside the bounds). Every feasible design has exactly one ``v``, and the feasible set
   is ``v >= 0`` with the linear bounds ``(lo_k - lo_0) / R <= v_0 + ... + v_k <= (hi_k - lo_0) / R``: the order
   constraints became the box faces ``v_k = 0``. Candidates are uniform in the (trust-region or whole) box, kept
   if they meet the linear bounds (rejection, up to 32 draws a candidate), the rest moved towards the region's
   centre by a random fraction of the way to the first bound they cross: every candidate is feasible and none
   is projected, so no candidate lands on a face where two neighbours are exactly ``min_step`` apart unless
   the model chooses to go there (one with a tiny increment is as likely as any other). Uniform over the
   polytope in ``x`` is uniform in ``v`` (the map is affine), so the global candidates are unchanged in law.
   Why: the projection of items 4, 5 and 8 put 89-98 % of the wing proposals on such faces. Needs an ordered
   space; ``tr_sampling`` is a design-space option and must stay "project" with it. Measured on the wing
   (trust region, ``length_scale_max = 2``, 200 simulations, seeds 2022-2026; docs/algorithms.md section 3a):
   0 % of the proposals on a tie face, median 174.35 kN against 174.47 kN projected (paired -0.38, +1.66,
   +0.43, -1.05, -0.12 kN), 2 of 5 seeds within the goal, the goal's median (174.21 kN) not met; the GP still
   puts the last two increments at the cap. Nose (seeds 2022-2026): median 169.39 kN, 4 of 5 within the goal,
   paired -0.22, +0.40, +0.06, -0.48, -5.59 kN against projected. The default stays "design".
10. ``kriging_space = "mixed"``: the GP in the design's unit box (as "design"), the candidates drawn in the
   increment variables (as "increments", then mapped to designs and to the unit box; the proposals are the drawn
   designs themselves, not a round trip). The trust region is a box in the increments around the best design's
   ``v``, stretched by the GP's length scale along each increment: a unit step of ``v_k`` moves the unit-box
   coordinates ``u_j`` of the variables ``j >= k`` (increasing frame) by ``a_j = R / (upper_j - lower_j)``, and
   the ARD kernel's length scale along that direction is ``1 / sqrt(sum_(j>=k) (a_j / l_j)^2)``. Why: with the
   GP in the increments the wing's last two increments sat at the length-scale cap in 4 of 5 seeds and three
   seeds' best designs kept h7 about 0.2 of the range low; a function of one lift is a sum of several
   increments, which a kernel with one length scale an increment cannot express, while the unit-box kernel has
   one a lift. The candidates stay exactly feasible and untied (nothing projected). Same needs as "increments"
   (an ordered space, ``tr_sampling = "project"``). Measured on the wing (trust region, ``length_scale_max = 2``,
   200 simulations, seeds 2022-2026; docs/algorithms.md section 3a): 174.389 / 173.851 / 173.453 / 173.181 /
   173.336 kN, median 173.45 kN, 4 of 5 seeds within the goal (174.21 kN): **the goal met** (projected design
   space 174.47 kN, increments 174.35 kN; paired against increments +0.46, -1.00, -1.55, -0.24, -1.02 kN); the
   h7 length scale 0.44-0.78 in 4 of 5 seeds (at the cap 2 with the other two spaces), 0 % of the proposals on a
   tie face, and 4 of 5 best designs with the lifts' large step at h7, as the PSO-1000 optimum. Nose (seeds
   2022-2026): 169.039 / 168.849 / 168.969 / 169.309 / 168.848 kN, median 168.97 kN, 5 of 5 within its goal
   (169.83 kN; projected 169.38 kN, 4 of 5), paired -0.34, -0.37, -0.35, -0.08, -6.87 kN against projected;
   unsafe designs 143 over the five runs (projected 175). The default stays "design" (earlier results and
   checkpoints unchanged).
11. ``tr_restart_global``: after every restart of the trust region (item 5), that many batches are chosen by
   expected improvement over the whole feasible set (the candidates of ``trust_region=False``, in the model's
   space), without counting them as successes or failures of the region; then the region, of side
   ``tr_restart_length``, resumes around the best design, which such a batch may have moved. Why: on the wing the
   runs' best designs fall in basins by where the lifts' large step is (h7, h8 or h9; the PSO-1000 optimum has
   it at h7), every batch of a restarted region stays in the basin of the first descent, and the runs that
   settled in another basin than h7's missed the goal in all but one case (docs/algorithms.md section 3a). The
   default 0 keeps the earlier results and checkpoints (a checkpoint without the parameter resumes with 0).
   Measured on the wing with 3 global batches and ``kriging_space = "mixed"`` (trust region, length scales <= 2,
   seeds 2022-2026, 200 simulations): 174.415 / 173.860 / 173.448 / 173.160 / 173.336 kN, paired against 0
   +0.03, +0.01, -0.01, -0.02, 0.00 kN (the first restart came after 156-172 simulations, too late to matter),
   unsafe designs 12 against 1: no gain at this budget.

Cost control: the model runs on one BLAS thread (``threadpoolctl``); the kernel hyper-parameters (log-marginal-likelihood, L-BFGS-B with ``n_restarts`` restarts from
random values) are re-fitted only when the number of observations has grown by ``refit_growth`` (25 %) since
the last fit, i.e. ``O(log n)`` times in a run; in between the GP is refitted with the kernel kept (one Cholesky
factorisation). The time spent in the model (fit + infill) is recorded per batch in ``overhead_s_`` (wall) and
``overhead_cpu_s_`` (CPU of this process; on a shared machine the fairer measure).

Determinism: the data, the current hyper-parameters ``theta_`` and the generator state are the whole state; the
random restarts draw their seed from the run's generator. Resuming from the state repeats the fits exactly (same
data, same warm start, same seed), so a resume is bit-identical on the same machine and library versions.

References
----------
Jones, D. R.; Schonlau, M.; Welch, W. J. Efficient global optimization of expensive black-box functions.
J. Global Optim. 13 (1998) 455-492. doi:10.1023/A:1008306431147
Eriksson, D.; Pearce, M.; Gardner, J.; Turner, R. D.; Poloczek, M. Scalable global optimization via local
Bayesian optimization. NeurIPS 32 (2019) 5496-5507 (TuRBO; trust region, its length and tolerances).
Ginsbourger, D.; Le Riche, R.; Carraro, L. Kriging is well-suited to parallelize optimization. In: Computational
Intelligence in Expensive Optimization Problems, Springer 2010, 131-162. doi:10.1007/978-3-642-10701-6_6
Rasmussen, C. E.; Williams, C. K. I. Gaussian Processes for Machine Learning. MIT Press 2006 (Matern kernel,
Eq. 4.17; marginal likelihood, Eq. 5.8).
Pedregosa, F. et al. Scikit-learn: Machine learning in Python. JMLR 12 (2011) 2825-2830.
"""

from __future__ import annotations

import time
import warnings
from typing import Any

import numpy as np

from frogmbs.errors import FrogmbsError, InputError
from frogmbs.optimize.base import Optimizer, _check_int, _check_real

__all__ = ["Kriging", "expected_improvement"]


def expected_improvement(mu: np.ndarray, sigma: np.ndarray, f_best: float, xi: float = 0.0) -> np.ndarray:
    """Expected improvement of a minimisation (Jones et al. 1998, Eq. 15); 0 where ``sigma`` is 0.

    Parameters
    ----------
    mu, sigma : ndarray
        Predicted mean and standard deviation of the objective.
    f_best : float
        Best observed objective.
    xi : float
        Exploration margin (EI of improving on ``f_best - xi``).
    """
    from scipy.special import ndtr

    mu = np.asarray(mu, dtype=float)
    sigma = np.asarray(sigma, dtype=float)
    imp = f_best - xi - mu
    with np.errstate(divide="ignore", invalid="ignore"):
        z = np.where(sigma > 0, imp / sigma, 0.0)
    pdf = np.exp(-0.5 * z * z) / np.sqrt(2.0 * np.pi)
    ei = imp * ndtr(z) + sigma * pdf
    return np.where(sigma > 0, np.maximum(ei, 0.0), 0.0)


class Kriging(Optimizer):
    """Gaussian-process surrogate with batch expected improvement (module docstring).

    Parameters
    ----------
    batch_size : int
        Designs per batch after the initial design (default 4; set it to the number of workers, or a multiple).
    n_initial : int or None
        Size of the initial random design; default ``2 D + 2`` (20 for the wing lifts, 14 for the nose heights).
    candidates : int
        Random feasible candidates per batch for the EI search (plus 25 % local ones around the best designs).
    refit_growth : float
        Re-fit the kernel hyper-parameters when the data have grown by this fraction since the last fit. [-]
    n_restarts : int
        Random restarts of the hyper-parameter fit (besides the warm start).
    xi : float
        EI exploration margin, as a fraction of the spread of the observed objectives. [-]
    trust_region : bool
        Search only a trust region around the best design (TuRBO-1, module docstring item 5); False (default)
        searches the whole feasible set, as before the option (a checkpoint written then resumes with False).
    length_scale_max : float
        Upper bound of the GP length scales in the unit box (module docstring item 6; default 100, the bound
        before the option; TuRBO's is 2). Must exceed the lower bound 0.01. [-]
    tr_sampling : {"project", "uniform"}
        How the trust region's candidates are made feasible (module docstring item 8; default "project", as
        before the option).
    tr_restart_length : float
        Side of the trust region in the unit box after a restart (module docstring item 7; default 0.8, the
        initial side, as before the option). Range ``(2^-7, 1.6]``: above the side that triggers a restart, at
        most the largest side. [-]
    tr_restart_global : int
        Batches of global expected improvement (over the whole feasible set, as ``trust_region=False``) right
        after every trust-region restart, before the region resumes around the best design (module docstring
        item 11; default 0, as before the option).
    kriging_space : {"design", "increments", "mixed"}
        Coordinates of the GP and of the infill (module docstring item 9; default "design", the unit box of the
        design's bounds, as before the option; "increments": the lowest value and the increments of the order
        constraints, which are then box faces, nothing projected; "mixed": the GP in the unit box, the
        candidates drawn in the increments, item 10).
    max_evaluations, seed, initial_positions
        See :class:`~frogmbs.optimize.base.Optimizer` (default budget 200).
    """

    algorithm = "kriging"
    _params = ("batch_size", "n_initial", "candidates", "refit_growth", "n_restarts", "xi", "trust_region",
               "length_scale_max", "tr_restart_length", "tr_sampling", "kriging_space", "tr_restart_global")
    #: Bounds of the GP length scales in the unit box: the lower one, and the upper one the model had before
    #: ``length_scale_max`` existed (its default, and what a checkpoint without the parameter resumes with).
    LENGTH_SCALE_MIN, LENGTH_SCALE_MAX_BEFORE = 1e-2, 1e2
    #: TuRBO-1's constants (Eriksson et al. 2019, section 2): initial, smallest and largest side of the trust
    #: region in the unit box, batches in a row that grow it, and the relative improvement that counts.
    TR_INIT, TR_MIN, TR_MAX, TR_SUCCESS, TR_IMPROVE = 0.8, 2.0**-7, 1.6, 3, 1e-3
    #: ``tr_sampling`` values, and the box draws a candidate the rejection sampling may spend.
    TR_SAMPLING, TR_REJECT_DRAWS = ("project", "uniform"), 32
    #: ``kriging_space`` values: the design's unit box, or the increment variables of the order constraints.
    KRIGING_SPACES = ("design", "increments", "mixed")
    _state_arrays = {"X_obs": "X_obs_", "F_obs": "F_obs_"}
    _state_scalars = {"theta": "theta_", "n_at_fit": "n_at_fit_", "overhead_s": "overhead_s_",
                      "overhead_cpu_s": "overhead_cpu_s_", "fits": "fits_"}

    def __init__(self, batch_size: int = 4, n_initial: int | None = None, candidates: int = 1000,
                 refit_growth: float = 0.25, n_restarts: int = 1, xi: float = 0.0, trust_region: bool = False,
                 max_evaluations: int | None = 200, seed: int | None = None, initial_positions: Any = None,
                 length_scale_max: float = 1e2, tr_restart_length: float = 0.8, tr_sampling: str = "project",
                 kriging_space: str = "design", tr_restart_global: int = 0) -> None:
        super().__init__(max_evaluations=max_evaluations, seed=seed, initial_positions=initial_positions)
        self.batch_size = batch_size
        self.n_initial = n_initial
        self.candidates = candidates
        self.refit_growth = refit_growth
        self.n_restarts = n_restarts
        self.xi = xi
        self.trust_region = trust_region
        self.length_scale_max = length_scale_max
        self.tr_restart_length = tr_restart_length
        self.tr_sampling = tr_sampling
        self.kriging_space = kriging_space
        self.tr_restart_global = tr_restart_global

    def _n_initial(self) -> int:
        if self.n_initial is not None:
            return int(self.n_initial)
        dim = self.space_.dim if hasattr(self, "space_") else 1
        return 2 * dim + 2

    def min_evaluations(self) -> int:
        return self._n_initial()

    def _validate(self, space) -> None:
        _check_int(self.name, "batch_size", self.batch_size, 1)
        _check_int(self.name, "n_initial", self.n_initial, 2, allow_none=True)
        _check_int(self.name, "candidates", self.candidates, 10)
        _check_real(self.name, "refit_growth", self.refit_growth, 0.0)
        _check_int(self.name, "n_restarts", self.n_restarts, 0)
        _check_real(self.name, "xi", self.xi, 0.0)
        if not isinstance(self.trust_region, (bool, np.bool_)):
            raise InputError(f"The 'trust_region' parameter of {self.name} must be True or False. "
                             f"Got {self.trust_region!r} instead.")
        _check_real(self.name, "length_scale_max", self.length_scale_max, self.LENGTH_SCALE_MIN, low_open=True)
        _check_real(self.name, "tr_restart_length", self.tr_restart_length, self.TR_MIN, self.TR_MAX, low_open=True)
        _check_int(self.name, "tr_restart_global", self.tr_restart_global, 0)
        if self.tr_sampling not in self.TR_SAMPLING:
            raise InputError(f"The 'tr_sampling' parameter of {self.name} must be one of "
                             f"{', '.join(repr(v) for v in self.TR_SAMPLING)}. Got {self.tr_sampling!r} instead.")
        if self.kriging_space not in self.KRIGING_SPACES:
            raise InputError(f"The 'kriging_space' parameter of {self.name} must be one of "
                             f"{', '.join(repr(v) for v in self.KRIGING_SPACES)}. Got {self.kriging_space!r} instead.")
        if self.kriging_space != "design":
            if space.order is None:
                raise InputError(f"The 'kriging_space' parameter of {self.name} is {self.kriging_space!r}, which needs "
                                 "a design space with an order constraint; this space is a plain box (use 'design').")
            if self.tr_sampling != "project":
                raise InputError(f"The 'tr_sampling' parameter of {self.name} must be 'project' (its default) with "
                                 f"kriging_space={self.kriging_space!r}, whose candidates are never projected. Got "
                                 f"{self.tr_sampling!r} instead.")

    def _setup(self) -> None:
        d = self.space_.dim
        self.X_obs_ = np.zeros((0, d))
        self.F_obs_ = np.zeros(0)
        self.theta_: list[float] | None = None
        self.n_at_fit_ = 0
        self.overhead_s_: list[float] = []
        self.overhead_cpu_s_: list[float] = []
        self.fits_ = 0
        self.tr_length_ = self.TR_INIT
        self.tr_success_ = 0
        self.tr_failure_ = 0
        self.tr_restarts_ = 0
        self.tr_global_left_ = 0

    def _failure_tol(self) -> int:
        return int(np.ceil(max(4.0, float(self.space_.dim)) / int(self.batch_size)))

    def _extra_state(self) -> dict[str, Any]:
        return {"tr": [float(self.tr_length_), int(self.tr_success_), int(self.tr_failure_), int(self.tr_restarts_)],
                "tr_global_left": int(self.tr_global_left_)}

    def _set_extra_state(self, state: dict[str, Any]) -> None:
        if "length_scale_max" not in state.get("params", {}):  # a checkpoint of the version without the cap
            self.length_scale_max = self.LENGTH_SCALE_MAX_BEFORE
        if "tr" in state:
            length, succ, fail, restarts = state["tr"]
            self.tr_length_, self.tr_success_, self.tr_failure_ = float(length), int(succ), int(fail)
            self.tr_restarts_ = int(restarts)
        else:  # a checkpoint of the version without the trust region: resume it as it ran
            self.trust_region = False
            self.tr_length_, self.tr_success_, self.tr_failure_, self.tr_restarts_ = self.TR_INIT, 0, 0, 0
        self.tr_global_left_ = int(state.get("tr_global_left", 0))  # absent before tr_restart_global: none left
        self.X_obs_ = self.X_obs_.reshape(-1, self.space_.dim)
        self.n_at_fit_ = int(self.n_at_fit_)
        self.fits_ = int(self.fits_)
        self.overhead_s_ = [float(v) for v in self.overhead_s_]
        self.overhead_cpu_s_ = [float(v) for v in self.overhead_cpu_s_]
        self.theta_ = None if self.theta_ is None else [float(v) for v in self.theta_]

    # ------------------------------------------------------------------ the model's coordinates (item 9)
    def _inc_frame(self) -> tuple[np.ndarray, float, np.ndarray, float, np.ndarray, np.ndarray]:
        """Increasing-frame permutation, ``min_step``, its ramp, ``lo_0``, ``R`` and the bounds of the partial sums."""
        sp = self.space_
        perm = sp._perm()
        step = float(sp.min_step)
        lo, hi = sp._shift_lo, sp._shift_hi
        span = float(hi[-1] - lo[0])
        span = span if span > 0 else 1.0
        return perm, step, step * np.arange(sp.dim), float(lo[0]), span, np.vstack([(lo - lo[0]) / span,
                                                                                    (hi - lo[0]) / span])

    def _encode(self, x: Any) -> np.ndarray:
        """Designs (space's units) -> the model's coordinates: the unit box, or the increments (item 9)."""
        if self.kriging_space != "increments":
            return self.to_unit(x)
        return self._inc_encode(x)

    def _decode(self, v: Any) -> np.ndarray:
        """The model's coordinates -> designs in the space's units (exact inverse of :meth:`_encode`)."""
        if self.kriging_space != "increments":
            return self.from_unit(v)
        return self._inc_decode(v)

    def _inc_encode(self, x: Any) -> np.ndarray:
        """Designs (space's units) -> increment coordinates (item 9; the candidates' coordinates with "mixed")."""
        perm, _, ramp, lo0, span, _ = self._inc_frame()
        y = np.asarray(x, dtype=float)[..., perm] - ramp
        return np.concatenate([y[..., :1] - lo0, np.diff(y, axis=-1)], axis=-1) / span

    def _inc_decode(self, v: Any) -> np.ndarray:
        """Increment coordinates -> designs in the space's units (exact inverse of :meth:`_inc_encode`)."""
        sp = self.space_
        perm, _, ramp, lo0, span, _ = self._inc_frame()
        # a cumulative sum of non-negative increments is non-decreasing in floating point too; the clips only
        # absorb the rounding at the bounds (the bounds are non-decreasing, so the order survives them)
        y = np.clip(lo0 + span * np.cumsum(np.asarray(v, dtype=float), axis=-1), sp._shift_lo, sp._shift_hi)
        x = np.empty_like(y)
        x[..., perm] = np.clip(y + ramp, sp.lower_bounds[perm], sp.upper_bounds[perm])
        return x

    def _inc_length_scales(self, ls: np.ndarray) -> np.ndarray:
        """The GP's length scales in the unit box (one a design variable) -> those along the increments (item 10).

        A unit step of ``v_k`` moves the unit-box coordinates ``u_j`` of the increasing frame's variables
        ``j >= k`` by ``a_j = R / (upper_j - lower_j)`` each; the ARD kernel's length scale along a direction
        ``d`` is ``1 / sqrt(sum_j (d_j / l_j)^2)``, so that of ``v_k`` is ``1 / sqrt(sum_(j>=k) (a_j / l_j)^2)``."""
        sp = self.space_
        perm, _, _, _, span, _ = self._inc_frame()
        width = (sp.upper_bounds - sp.lower_bounds)[perm]
        r = (span / np.where(width > 0, width, 1.0) / np.asarray(ls, dtype=float)[perm]) ** 2
        return 1.0 / np.sqrt(np.cumsum(r[::-1])[::-1])

    def _inc_feasible(self, V: np.ndarray) -> np.ndarray:
        """Rows of increment coordinates that meet ``v >= 0`` and the bounds of the partial sums."""
        bounds = self._inc_frame()[5]
        S = np.cumsum(V, axis=1)
        return np.all(V >= 0.0, axis=1) & np.all(S >= bounds[0], axis=1) & np.all(S <= bounds[1], axis=1)

    def _inc_toward(self, centers: np.ndarray, P: np.ndarray) -> np.ndarray:
        """Points ``c + t (p - c)``, ``t`` uniform in ``[0, t_max]``, ``t_max`` where the segment leaves the set.

        ``centers`` (one row, or one a row of ``P``) are feasible increment coordinates; the constraints are
        ``v_k >= 0`` and ``L_k <= S_k <= U_k`` on the partial sums, linear, so ``t_max`` is a ratio test."""
        bounds = self._inc_frame()[5]
        C = np.broadcast_to(centers, P.shape)
        d = P - C
        Sc, Sd = np.cumsum(C, axis=1), np.cumsum(d, axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = np.minimum.reduce([np.where(d < 0, C / -d, np.inf), np.where(Sd > 0, (bounds[1] - Sc) / Sd, np.inf),
                                   np.where(Sd < 0, (Sc - bounds[0]) / -Sd, np.inf)])
        tmax = np.clip(np.min(t, axis=1), 0.0, 1.0)
        Q = C + (tmax * self.rng_.random(len(P)))[:, None] * d
        ok = self._inc_feasible(Q)
        return np.where(ok[:, None], Q, C)

    # ------------------------------------------------------------------ the model
    def _kernel(self) -> Any:
        from sklearn.gaussian_process.kernels import ConstantKernel, Matern, WhiteKernel

        d = self.space_.dim
        bounds = (self.LENGTH_SCALE_MIN, float(self.length_scale_max))
        return (ConstantKernel(1.0, (1e-3, 1e4)) * Matern(np.full(d, min(0.3, bounds[1])), bounds, nu=2.5)
                + WhiteKernel(1e-4, (1e-10, 1e-1)))

    def _fit(self, U: np.ndarray, y: np.ndarray) -> Any:
        try:
            from sklearn.exceptions import ConvergenceWarning
            from sklearn.gaussian_process import GaussianProcessRegressor
        except ImportError as exc:  # pragma: no cover - a dependency
            raise FrogmbsError("--algorithm kriging needs scikit-learn: pip install scikit-learn") from exc
        kernel = self._kernel()
        if self.theta_ is not None:
            kernel = kernel.clone_with_theta(np.asarray(self.theta_))
        refit = self.theta_ is None or len(y) >= (1.0 + self.refit_growth) * self.n_at_fit_
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ConvergenceWarning)
            if refit:
                seed = int(self.rng_.integers(2**31 - 1))
                gp = GaussianProcessRegressor(kernel, normalize_y=True, n_restarts_optimizer=int(self.n_restarts),
                                              random_state=seed)
                gp.fit(U, y)
                self.theta_ = [float(v) for v in gp.kernel_.theta]
                self.n_at_fit_ = len(y)
                self.fits_ += 1
            else:
                gp = GaussianProcessRegressor(kernel, normalize_y=True, optimizer=None)
                gp.fit(U, y)
        return gp

    def _targets(self) -> tuple[np.ndarray, np.ndarray, float]:
        F = self.F_obs_
        fin = np.isfinite(F)
        worst = float(np.max(F[fin]))
        return self._encode(self.X_obs_), np.where(fin, F, worst), float(np.min(F[fin]))

    def _candidates(self) -> np.ndarray:
        n = int(self.candidates)
        if self.kriging_space != "design":  # items 9, 10: uniform over the polytope, perturbations moved inside
            C = [self._inc_encode(self.space_.sample(self.rng_, n))]
            fin = np.isfinite(self.F_obs_)
            order = np.argsort(np.where(fin, self.F_obs_, np.inf), kind="stable")[: min(5, int(fin.sum()))]
            per = max(n // (4 * max(len(order), 1)), 1)
            for i in order:
                v0 = self._inc_encode(self.X_obs_[i])
                for scale in (0.05, 0.01):
                    C.append(self._inc_toward(v0, v0 + scale * self.rng_.standard_normal((per // 2 + 1, len(v0)))))
            return np.vstack(C)
        C = [self.space_.sample(self.rng_, n)]
        fin = np.isfinite(self.F_obs_)
        order = np.argsort(np.where(fin, self.F_obs_, np.inf), kind="stable")[: min(5, int(fin.sum()))]
        per = max(n // (4 * max(len(order), 1)), 1)
        for i in order:
            u0 = self.to_unit(self.X_obs_[i])
            for scale in (0.05, 0.01):
                C.append(self.repair_unit(u0 + scale * self.rng_.standard_normal((per // 2 + 1, len(u0)))))
        return self.to_unit(np.vstack(C))

    def _tr_candidates(self, gp: Any, center: np.ndarray) -> np.ndarray:
        """Uniform candidates in the trust region around ``center`` (the model's coordinates; the increments
        with "mixed"), all feasible."""
        ls = np.atleast_1d(np.asarray(gp.kernel_.k1.k2.length_scale, dtype=float))
        ls = np.broadcast_to(ls, center.shape)
        if self.kriging_space == "mixed":
            ls = self._inc_length_scales(ls)
        w = ls / np.exp(np.mean(np.log(ls)))
        lo = np.clip(center - 0.5 * self.tr_length_ * w, 0.0, 1.0)
        hi = np.clip(center + 0.5 * self.tr_length_ * w, 0.0, 1.0)
        n = int(self.candidates)
        if self.kriging_space != "design":  # items 9, 10: uniform in the region's feasible part, nothing projected
            B = lo + (hi - lo) * self.rng_.random((self.TR_REJECT_DRAWS * n, len(center)))
            ok = self._inc_feasible(B)
            inside = B[ok][:n]
            moved = self._inc_toward(center, B[~ok][: n - len(inside)])
            return np.vstack([inside, moved, center])
        if self.tr_sampling == "uniform":  # uniform over box and feasible set; a quarter projected (item 8)
            n_in = n - n // 4
            B = self.from_unit(lo + (hi - lo) * self.rng_.random((self.TR_REJECT_DRAWS * n_in, len(center))))
            inside = self.to_unit(B[self.space_.is_feasible(B)][:n_in])
            U = lo + (hi - lo) * self.rng_.random((n - len(inside), len(center)))
            return np.vstack([inside, self.to_unit(self.repair_unit(np.vstack([U, center])))])
        U = lo + (hi - lo) * self.rng_.random((n, len(center)))
        return self.to_unit(self.repair_unit(np.vstack([U, center])))

    def _propose(self) -> np.ndarray:
        from threadpoolctl import threadpool_limits

        # One BLAS thread: the model is small (n <= a few hundred) and the cores belong to the simulations; with
        # the default thread pool a busy machine made one hyper-parameter fit 8x slower (2.5 s instead of 0.3 s).
        with threadpool_limits(1):
            return self._propose_batch()

    def _propose_batch(self) -> np.ndarray:
        if len(self.F_obs_) == 0:
            return self._initial(self._n_initial())
        if not np.isfinite(self.F_obs_).any():  # nothing feasible yet: keep sampling
            return self.space_.sample(self.rng_, int(self.batch_size))
        t0, c0 = time.perf_counter(), time.process_time()
        U, y, f_best = self._targets()
        gp = self._fit(U, y)
        spread = float(np.ptp(y)) if len(y) > 1 else 0.0
        mixed = self.kriging_space == "mixed"
        if self.trust_region and not self.tr_global_left_:  # item 11: global batches right after a restart
            i_best = int(np.argmin(np.where(np.isfinite(self.F_obs_), y, np.inf)))
            cand = self._tr_candidates(gp, self._inc_encode(self.X_obs_[i_best]) if mixed else U[i_best])
        else:
            cand = self._candidates()
        if mixed:  # item 10: candidates drawn in the increments, the GP in the unit box; the designs kept as drawn
            cand_x = self._inc_decode(cand)
            cand = self.to_unit(cand_x)
        chosen: list[np.ndarray] = []
        Ub, yb = U, y
        for k in range(int(self.batch_size)):
            mu, sd = gp.predict(cand, return_std=True)
            ei = expected_improvement(mu, sd, f_best, self.xi * spread)
            j = int(np.argmax(ei)) if np.max(ei) > 0 else int(self.rng_.integers(len(cand)))
            chosen.append(cand_x[j].copy() if mixed else cand[j].copy())
            if k + 1 < int(self.batch_size):
                Ub = np.vstack([Ub, cand[j]])
                yb = np.append(yb, mu[j])
                cand = np.delete(cand, j, axis=0)
                if mixed:
                    cand_x = np.delete(cand_x, j, axis=0)
                from sklearn.gaussian_process import GaussianProcessRegressor

                gp = GaussianProcessRegressor(gp.kernel_, normalize_y=True, optimizer=None).fit(Ub, yb)
        self.overhead_s_.append(time.perf_counter() - t0)
        self.overhead_cpu_s_.append(time.process_time() - c0)
        return np.asarray(chosen) if mixed else self._decode(np.asarray(chosen))

    def _update(self, X: np.ndarray, F: np.ndarray, evaluated: np.ndarray) -> None:
        fin = np.isfinite(self.F_obs_)
        before = float(np.min(self.F_obs_[fin])) if fin.any() else np.inf
        if self.trust_region and self.tr_global_left_:  # a global batch after a restart (item 11): no counting
            self.tr_global_left_ -= 1
        elif self.trust_region and np.isfinite(before):  # TuRBO's success / failure counters, per batch
            new = F[evaluated]
            new = new[np.isfinite(new)]
            if new.size and float(np.min(new)) < before - self.TR_IMPROVE * abs(before):
                self.tr_success_, self.tr_failure_ = self.tr_success_ + 1, 0
            else:
                self.tr_success_, self.tr_failure_ = 0, self.tr_failure_ + 1
            if self.tr_success_ >= self.TR_SUCCESS:
                self.tr_length_, self.tr_success_ = min(2.0 * self.tr_length_, self.TR_MAX), 0
            elif self.tr_failure_ >= self._failure_tol():
                self.tr_length_, self.tr_failure_ = 0.5 * self.tr_length_, 0
            if self.tr_length_ < self.TR_MIN:
                self.tr_length_, self.tr_restarts_ = float(self.tr_restart_length), self.tr_restarts_ + 1
                self.tr_global_left_ = int(self.tr_restart_global)
        self.X_obs_ = np.vstack([self.X_obs_, X[evaluated]])
        self.F_obs_ = np.concatenate([self.F_obs_, F[evaluated]])
