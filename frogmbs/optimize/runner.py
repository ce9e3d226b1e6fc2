"""Run an optimiser against an ``evaluate`` function: batches through an executor, failures, checkpoints, progress.

:func:`optimize` does ask -> evaluate the whole batch -> tell until the optimiser's simulation budget is spent, and
returns an :class:`OptimizationResult`. The optimiser is any :class:`~frogmbs.optimize.base.Optimizer` (the paper's
PSO, GWO, SCA, HHO, WOA, AOA, DE, CMA-ES, Kriging); a batch may have any size (HHO's changes from batch to batch),
and each is evaluated in parallel as a whole. The optimiser never sees how a design is evaluated.

``evaluate(design) -> Evaluation``
    Any picklable callable (a module-level function or an instance of a module-level class) taking the design
    vector (ndarray, in the design space's units) and returning an :class:`~frogmbs.optimize.problem.Evaluation`,
    a mapping with the same keys (``objective``, ``feasible``, ``status``, ``reason``, ``metrics``), an object with
    those attributes, or a plain number (objective; feasible if finite). Keep it light to pickle (paths and small
    parameter objects): it is sent with every task.

Composite evaluations
    An ``evaluate`` that also has ``parts(design)`` and ``combine(design, outcomes)`` (e.g. the load cases of
    :class:`frogmbs.study.CaseSetEvaluator`) is run in pieces: ``parts`` returns picklable zero-argument callables,
    the independent work of one design; the runner submits the parts of the whole batch at once (so a design's
    parts run in parallel), and hands ``combine`` each part's return value, or a :class:`PartFailure` with the
    reason if the part raised or its worker died; ``combine`` returns the design's evaluation. The failure
    handling below applies to every part. The optimiser still sees one evaluation per design.

Failures
    An exception raised by ``evaluate``, a result that is not an evaluation, a non-finite objective, or a crashed
    worker (``BrokenProcessPool``, Dask ``KilledWorker``, any exception from ``future.result()``) makes that
    particle's evaluation ``status="failed"`` with the reason; the run goes on. A ``ProcessPoolExecutor`` whose
    worker died is broken for every task in flight, so the runner recreates it (from the factory, or by cloning
    the pool's configuration) and re-runs the affected tasks *one at a time*, so that a crash is attributed to the
    design that caused it and the innocent tasks get their results. A Dask cluster survives a worker death by
    itself and retries the task; after ``distributed.scheduler.allowed-failures`` (default 3) deaths it reports
    ``KilledWorker``. Because every task assigned to a dying worker is counted, an innocent task can get one too;
    the runner re-runs ``KilledWorker`` tasks alone as well, so only the culprit ends as failed. If every evaluation
    of an iteration kills its worker even when run alone, the failure is not design-specific and the run stops
    with :class:`~frogmbs.errors.FrogmbsError` (the checkpoint of the previous iteration stays valid).

Checkpoints
    With ``checkpoint_dir``, ``checkpoint.json`` is rewritten after every iteration atomically (temporary file in
    the same directory, ``fsync``, ``os.replace``, ``fsync`` of the directory). It is strict JSON (non-finite floats
    are written as ``{"$float": "inf"}``) and holds the optimiser's state (its ``state_dict``, with the generator
    state), the algorithm's name, all evaluations, the seed and the inputs. ``resume=True`` continues from it; the remaining iterations are computed exactly as in an
    uninterrupted run, so the final result is bit-identical. An interrupted iteration is re-evaluated entirely.
"""

from __future__ import annotations

import concurrent.futures as cf
import copy
import inspect
import json
import logging
import math
import multiprocessing
import numbers
import os
import sys
import time
from asyncio import CancelledError as _AsyncCancelledError
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from frogmbs.errors import FrogmbsError, InputError
from frogmbs.optimize.problem import DesignSpace, Evaluation
from frogmbs.optimize.base import Optimizer
from frogmbs.optimize.pso import PSO

__all__ = [
    "CHECKPOINT_NAME",
    "BatchEvaluator",
    "EvaluationRecord",
    "IterationInfo",
    "OptimizationResult",
    "PartFailure",
    "is_composite",
    "dask_executor",
    "evaluate_designs",
    "local_executor",
    "from_json",
    "optimize",
    "to_json",
]

logger = logging.getLogger(__name__)

#: File name of the checkpoint inside ``checkpoint_dir``.
CHECKPOINT_NAME = "checkpoint.json"
_CHECKPOINT_FORMAT = "frogmbs.optimize.checkpoint"
_CHECKPOINT_VERSION = 2
_MAX_REASON = 1000


# ------------------------------------------------------------------------------------------------- data classes
@dataclass(frozen=True)
class EvaluationRecord:
    """One evaluation of one design.

    Attributes
    ----------
    iteration : int
        0-based batch (the PSO's iteration).
    particle : int
        0-based index in the batch (the PSO's particle).
    design : tuple of float
        Design vector, in the design space's units (e.g. [m]).
    objective : float
        Objective (NaN if the evaluation failed).
    feasible : bool
        Whether the evaluation counted for the PSO bests: status ok, finite objective, safety constraints met and
        the design inside the design space.
    status : {"ok", "failed"}
    reason : str
        Why it failed or is infeasible ("" otherwise).
    metrics : dict
        Metrics returned by ``evaluate`` (converted to plain JSON data).
    """

    iteration: int
    particle: int
    design: tuple[float, ...]
    objective: float
    feasible: bool
    status: str
    reason: str
    metrics: dict[str, Any]


@dataclass(frozen=True)
class IterationInfo:
    """What a callback receives after each iteration (after the checkpoint is written).

    Attributes
    ----------
    iteration : int
        Number of completed batches (1 after the first; the PSO's iterations).
    max_iterations : int or None
        The PSO's T_max (None for the other algorithms, whose budget is ``max_evaluations``).
    best_objective : float
        Global best so far (``inf`` if nothing feasible yet).
    best_design : ndarray or None
    inertia : float
        PSO: inertia weight Eq. 11 of the iteration just completed; NaN for the other algorithms. [-]
    evaluations : tuple of EvaluationRecord
        This batch's evaluations.
    elapsed_s : float
        Wall time of this session so far. [s]
    n_evaluations : int
        Simulations spent so far (all sessions).
    max_evaluations : int
        The simulation budget.
    algorithm : str
        The optimiser's registry name (``pso``, ``gwo``, ...).
    """

    iteration: int
    max_iterations: int | None
    best_objective: float
    best_design: np.ndarray | None
    inertia: float
    evaluations: tuple[EvaluationRecord, ...]
    elapsed_s: float
    n_evaluations: int = 0
    max_evaluations: int = 0
    algorithm: str = "pso"


@dataclass
class OptimizationResult:
    """Outcome of :func:`optimize`.

    Attributes
    ----------
    best_design : ndarray or None
        Best feasible design found, in the space's units (None if none was feasible).
    best_objective : float
        Its objective (``inf`` if none).
    best_metrics : dict
        Metrics of the best evaluation.
    best_iteration, best_particle : int or None
        Where the best evaluation happened.
    history : list of float
        Best objective after each batch (``inf`` before the first feasible evaluation).
    evaluations : list of EvaluationRecord
        Every evaluation, in order.
    seed : int
        Seed of the optimiser's generator.
    n_evaluations, n_failed, n_infeasible : int
        Counts (``n_infeasible`` excludes failed ones).
    wall_time_s : float
        Wall time over all sessions of this run (resumes included). [s]
    status : {"ok", "no_feasible"}
    message : str
    names, units : tuple of str
        The design variables.
    algorithm : str
        The optimiser's registry name.
    optimizer : Optimizer
        The optimiser after the run (excluded from comparisons); ``pso`` is the same object (older name).
    """

    best_design: np.ndarray | None
    best_objective: float
    best_metrics: dict[str, Any]
    best_iteration: int | None
    best_particle: int | None
    history: list[float]
    evaluations: list[EvaluationRecord]
    seed: int
    n_evaluations: int
    n_failed: int
    n_infeasible: int
    wall_time_s: float
    status: str
    message: str
    names: tuple[str, ...]
    units: tuple[str, ...]
    algorithm: str = "pso"
    optimizer: Optimizer | None = field(default=None, repr=False, compare=False)

    @property
    def pso(self) -> Optimizer | None:
        """The optimiser after the run (the name from when the PSO was the only one)."""
        return self.optimizer

    @property
    def evaluations_per_batch(self) -> list[int]:
        """Simulations spent after each batch (the x axis of ``history`` in simulations)."""
        out, n = [], 0
        counts: dict[int, int] = {}
        for r in self.evaluations:
            counts[r.iteration] = counts.get(r.iteration, 0) + 1
        for it in sorted(counts):
            n += counts[it]
            out.append(n)
        return out

    @property
    def success(self) -> bool:
        """True if a feasible design was found."""
        return self.status == "ok"

    def to_dict(self) -> dict[str, Any]:
        """Plain data (JSON-serialisable with :func:`to_json`), without the optimiser object."""
        return {
            "algorithm": self.algorithm,
            "best_design": None if self.best_design is None else self.best_design.tolist(),
            "best_objective": self.best_objective,
            "best_metrics": self.best_metrics,
            "best_iteration": self.best_iteration,
            "best_particle": self.best_particle,
            "history": list(self.history),
            "evaluations": [_record_to_dict(r) for r in self.evaluations],
            "seed": self.seed,
            "n_evaluations": self.n_evaluations,
            "n_failed": self.n_failed,
            "n_infeasible": self.n_infeasible,
            "wall_time_s": self.wall_time_s,
            "status": self.status,
            "message": self.message,
            "names": list(self.names),
            "units": list(self.units),
        }


# ------------------------------------------------------------------------------------------------- executors
def local_executor(workers: int | None = None, *, context: str = "spawn") -> cf.ProcessPoolExecutor:
    """A process pool with one worker per available core.

    Parameters
    ----------
    workers : int, optional
        Number of worker processes; default the cores this process may run on.
    context : {"spawn", "forkserver", "fork"}
        Start method. ``"spawn"`` (default) starts clean interpreters: forking a process that already runs threads
        (numba's threading layer, Exudyn's solver threads, the Dask or tqdm threads) can deadlock the child, and
        Python 3.12+ warns about it. ``"spawn"`` costs an interpreter start (about 0.3 s plus the imports of
        ``evaluate``) per worker, once per pool. ``"forkserver"`` is cheaper to start but only passes ``sys.path``
        and the main module to its server when preload modules are set.

    Returns
    -------
    concurrent.futures.ProcessPoolExecutor
        Shut it down yourself (``with local_executor() as ex: ...``), or pass ``local_executor`` itself (or a
        ``functools.partial`` of it) as the executor *factory* to :func:`optimize`, which then owns the pool.
    """
    if workers is None:
        workers = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    if isinstance(workers, bool) or not isinstance(workers, numbers.Integral) or workers < 1:
        raise InputError(f"workers must be an int >= 1, got {workers!r}")
    return cf.ProcessPoolExecutor(max_workers=int(workers), mp_context=multiprocessing.get_context(context))


def dask_executor(address: Any, **client_kwargs: Any) -> cf.Executor:
    """A ``concurrent.futures.Executor`` on a Dask distributed cluster.

    Parameters
    ----------
    address : str or distributed.Client
        Scheduler address, e.g. ``"tcp://10.0.0.1:8786"``, or an existing client.
    **client_kwargs
        Passed to ``distributed.Client`` when an address is given.

    Returns
    -------
    concurrent.futures.Executor
        ``Client(address).get_executor(pure=False)`` (every submit is a fresh task). Its ``shutdown()`` (or the end
        of a ``with`` block) also closes the client if this function created it.

    Raises
    ------
    FrogmbsError
        If ``distributed`` is not installed.
    """
    try:
        from distributed import Client
        from distributed.cfexecutor import ClientExecutor
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise FrogmbsError(
            "a Dask scheduler address needs the 'distributed' package: pip install 'frogmbs[cluster]'"
        ) from exc

    class _DaskExecutor(ClientExecutor):
        def submit(self, fn: Callable[..., Any], *args: Any, **kwargs: Any) -> cf.Future:
            # Not ClientExecutor.submit: its _cascade_future reads the task's status again after awaiting the
            # outcome, and a worker that dies right after a task finished turns that status to "lost", so the
            # finished result is unpacked as an error ("cannot unpack non-iterable ..."; about 1 crash test in 6).
            # Future.result() takes status and outcome in one step and raises the task's own exception.
            dask_future = self._client.submit(fn, *args, pure=False, **kwargs)
            cf_future: cf.Future = cf.Future()
            cf_future.set_running_or_notify_cancel()
            cf_future.dask_future = dask_future  # type: ignore[attr-defined]  # keeps the task alive
            self._futures.add(dask_future)  # shutdown() waits for (or cancels) it, as ClientExecutor's own

            def transmit(done: Any) -> None:
                try:
                    cf_future.set_result(done.result())
                except BaseException as exc:  # noqa: BLE001 - every outcome goes to the waiting runner
                    cf_future.set_exception(exc)

            dask_future.add_done_callback(transmit)
            return cf_future

        def shutdown(self, wait: bool = True) -> None:
            super().shutdown(wait=wait)
            if owns_client:
                self._client.close()

    owns_client = not isinstance(address, Client)
    client = Client(address, set_as_default=False, **client_kwargs) if owns_client else address
    return _DaskExecutor(client, pure=False)


class _ExecutorSlot:
    """The executor in use: none (serial), a given instance, or one made by a factory; recreated when broken."""

    def __init__(self, executor: cf.Executor | Callable[[], cf.Executor] | None) -> None:
        self.factory: Callable[[], cf.Executor] | None = None
        self.executor: cf.Executor | None = None
        self.owned = False
        if executor is None or isinstance(executor, cf.Executor):
            self.executor = executor
        elif callable(executor):
            self.factory = executor
        else:
            raise InputError(
                f"executor must be None, a concurrent.futures.Executor or a factory returning one, got {executor!r}"
            )

    @property
    def serial(self) -> bool:
        return self.executor is None and self.factory is None

    def get(self) -> cf.Executor:
        if self.executor is None:
            made = self.factory()  # type: ignore[misc]
            if not isinstance(made, cf.Executor):
                raise InputError(f"the executor factory must return a concurrent.futures.Executor, got {made!r}")
            self.executor, self.owned = made, True
        return self.executor

    def submit(self, fn: Callable[..., Any], *args: Any) -> cf.Future:
        try:
            return self.get().submit(fn, *args)
        except cf.BrokenExecutor:
            self.renew()
            return self.get().submit(fn, *args)

    def renew(self) -> None:
        old = self.executor
        logger.warning("executor %r is broken (a worker died); starting a new one", old)
        if old is not None:
            try:
                _shutdown_now(old)
            except Exception:  # noqa: BLE001 - a broken pool may fail to shut down; it is discarded anyway
                pass
        if self.factory is not None:
            self.executor = None
            self.get()
        elif isinstance(old, cf.ProcessPoolExecutor):
            self.executor, self.owned = _clone_process_pool(old), True
        else:
            raise FrogmbsError(
                f"the executor {old!r} broke and cannot be recreated; pass a factory (a callable returning a new "
                "executor) to optimize() instead of an instance"
            )

    def close(self, cancel: bool = False) -> None:
        """Shut down an executor the runner made; ``cancel`` drops queued tasks (the run stopped on an error)."""
        if self.owned and self.executor is not None:
            if cancel:
                _shutdown_now(self.executor)
            else:
                self.executor.shutdown(wait=True)
        self.executor = None


def _shutdown_now(executor: cf.Executor) -> None:
    """Shut down without waiting, dropping queued tasks where the executor supports it."""
    try:
        executor.shutdown(wait=False, cancel_futures=True)
    except TypeError:  # e.g. Dask's ClientExecutor.shutdown(wait)
        executor.shutdown(wait=False)


def _clone_process_pool(old: cf.ProcessPoolExecutor) -> cf.ProcessPoolExecutor:
    """A new pool with the configuration of ``old`` (CPython's ProcessPoolExecutor attributes, 3.11+)."""
    kwargs: dict[str, Any] = {
        "max_workers": old._max_workers,  # noqa: SLF001
        "mp_context": old._mp_context,  # noqa: SLF001
        "initializer": old._initializer,  # noqa: SLF001
        "initargs": old._initargs,  # noqa: SLF001
    }
    if getattr(old, "_max_tasks_per_child", None) is not None:
        kwargs["max_tasks_per_child"] = old._max_tasks_per_child  # noqa: SLF001
    return cf.ProcessPoolExecutor(**kwargs)


_FAILURES = (Exception, cf.CancelledError, _AsyncCancelledError)


def _describe(exc: BaseException) -> str:
    text = f"{type(exc).__name__}: {exc}"
    return text if len(text) <= _MAX_REASON else text[: _MAX_REASON - 3] + "..."


def _as_evaluation(out: Any) -> Evaluation:
    """Normalise what ``evaluate`` returned; anything unusable becomes a failed evaluation."""
    if isinstance(out, numbers.Real) and not isinstance(out, bool):
        out = {"objective": out, "feasible": True}
    get = out.get if isinstance(out, Mapping) else (lambda k, d=None: getattr(out, k, d))
    if get("objective") is None or get("feasible") is None:
        return Evaluation.failed(f"evaluate returned {type(out).__name__}, not an evaluation: {out!r:.200}")
    try:
        objective = float(get("objective"))
        feasible = get("feasible")
        if not isinstance(feasible, (bool, np.bool_)):
            raise TypeError(f"feasible must be a bool, got {feasible!r}")
        status = get("status", "ok") or "ok"
        reason = str(get("reason", "") or "")
        metrics = get("metrics", None) or {}
        if not isinstance(metrics, Mapping):
            raise TypeError(f"metrics must be a mapping, got {type(metrics).__name__}")
        metrics = _plain(metrics)
    except (TypeError, ValueError) as exc:
        return Evaluation.failed(f"evaluate returned an unusable evaluation ({_describe(exc)}): {out!r:.200}")
    if status not in ("ok", "failed"):
        return Evaluation.failed(f"evaluate returned status {status!r}, expected 'ok' or 'failed'", metrics)
    if status == "ok" and not math.isfinite(objective):
        return Evaluation.failed(f"objective is not finite ({objective!r})" + (f"; {reason}" if reason else ""),
                                 metrics)
    return Evaluation(objective=objective, feasible=bool(feasible) and status == "ok", status=status,
                      reason=reason, metrics=metrics)


def _call(evaluate: Callable[[np.ndarray], Any], x: np.ndarray) -> Evaluation:
    try:
        return _as_evaluation(evaluate(x))
    except _FAILURES as exc:
        return Evaluation.failed(_describe(exc))


@dataclass(frozen=True)
class PartFailure:
    """What a composite evaluator's ``combine`` receives for a part that raised or whose worker died."""

    reason: str
    """Why the part has no result."""


def is_composite(evaluate: Any) -> bool:
    """Whether ``evaluate`` splits a design's evaluation into parts (``parts(design)`` and ``combine(design,
    outcomes)``, see the module docstring)."""
    return callable(getattr(evaluate, "parts", None)) and callable(getattr(evaluate, "combine", None))


def _submit(slot: _ExecutorSlot, fn: Callable[..., Any], *args: Any) -> cf.Future | PartFailure:
    """Submit one task; a submission error is that task's failure, an unrecoverable executor is not."""
    try:
        return slot.submit(fn, *args)
    except FrogmbsError:
        raise
    except _FAILURES as exc:
        return PartFailure(f"could not submit the evaluation: {_describe(exc)}")


def _worker_died(exc: BaseException) -> bool:
    """A broken process pool, or Dask's KilledWorker (matched by name: distributed is optional)."""
    return isinstance(exc, cf.BrokenExecutor) or type(exc).__name__ == "KilledWorker"


def _run_tasks(slot: _ExecutorSlot, tasks: Sequence[tuple[Callable[..., Any], tuple]]) -> list[Any]:
    """Run every ``fn(*args)`` of ``tasks`` on the executor: its return value, or a :class:`PartFailure`.

    All tasks are submitted at once. Tasks lost to a dying worker (every task in flight on a broken process pool;
    on Dask, tasks that were on a worker that died often enough) are then re-run alone, one after another, on a
    fresh pool if needed, so that a crash is charged to the task that causes it and the others get their results.
    """
    out: list[Any] = [None] * len(tasks)
    lost: list[int] = []
    broken = False
    for i, fut in enumerate([_submit(slot, fn, *args) for fn, args in tasks]):
        if isinstance(fut, PartFailure):
            out[i] = fut
            continue
        try:
            out[i] = fut.result()
        except _FAILURES as exc:
            if _worker_died(exc):
                lost.append(i)
                broken |= isinstance(exc, cf.BrokenExecutor)
            else:
                out[i] = PartFailure(_describe(exc))
    if not lost:
        return out
    logger.warning("%d evaluation(s) lost to a dying worker; re-running them one at a time", len(lost))
    if broken:
        slot.renew()
    crashed = 0
    for i in lost:
        fn, args = tasks[i]
        fut = _submit(slot, fn, *args)
        if isinstance(fut, PartFailure):
            out[i] = fut
            continue
        try:
            out[i] = fut.result()
        except _FAILURES as exc:
            if _worker_died(exc):
                out[i] = PartFailure(f"worker process died while evaluating this design ({_describe(exc)})")
                crashed += 1
                if isinstance(exc, cf.BrokenExecutor):
                    slot.renew()
            else:
                out[i] = PartFailure(_describe(exc))
    if crashed == len(tasks):
        raise FrogmbsError(
            f"every one of the {len(tasks)} evaluations of this iteration killed its worker process: the failure is "
            "not design-specific (can a fresh interpreter import and unpickle evaluate?); stopping"
        )
    return out


def _call_part(part: Callable[[], Any]) -> Any:
    try:
        return part()
    except _FAILURES as exc:
        return PartFailure(_describe(exc))


def _combine(evaluate: Any, x: np.ndarray, outcomes: Sequence[Any]) -> Evaluation:
    try:
        return _as_evaluation(evaluate.combine(x, list(outcomes)))
    except _FAILURES as exc:
        return Evaluation.failed(_describe(exc))


def _evaluate_batch(slot: _ExecutorSlot, evaluate: Callable[[np.ndarray], Any], X: np.ndarray) -> list[Evaluation]:
    """Evaluate every row of ``X``; never raises for a failing evaluation or a crashed worker.

    A plain ``evaluate`` is one task per row. A composite one (:func:`is_composite`) is one task per part of
    every row, all submitted at once; each row's outcomes are then combined in this process. A crash re-runs
    the lost tasks alone (:func:`_run_tasks`).
    """
    if is_composite(evaluate):
        parts: list[list[Callable[[], Any]] | Evaluation] = []
        for x in X:
            try:
                p = list(evaluate.parts(x))
                parts.append(p if p else Evaluation.failed("evaluate.parts() returned no parts"))
            except _FAILURES as exc:
                parts.append(Evaluation.failed(_describe(exc)))
        tasks = [(part, ()) for p in parts if not isinstance(p, Evaluation) for part in p]
        done = ([_call_part(fn) for fn, _ in tasks] if slot.serial else _run_tasks(slot, tasks)) if tasks else []
        out: list[Evaluation] = []
        k = 0
        for x, p in zip(X, parts):
            if isinstance(p, Evaluation):
                out.append(p)
                continue
            out.append(_combine(evaluate, x, done[k:k + len(p)]))
            k += len(p)
        return out
    if slot.serial:
        return [_call(evaluate, x) for x in X]
    return [Evaluation.failed(r.reason) if isinstance(r, PartFailure) else _as_evaluation(r)
            for r in _run_tasks(slot, [(evaluate, (x,)) for x in X])]


def evaluate_designs(evaluate: Callable[[np.ndarray], Any], designs: Any,
                     executor: cf.Executor | Callable[[], cf.Executor] | None = None) -> list[Evaluation]:
    """Evaluate some designs outside an optimisation, with the runner's parallelism and failure handling.

    Parameters
    ----------
    evaluate : callable
        As for :func:`optimize` (plain or composite).
    designs : array_like, shape (n, D)
        The designs, in the space's units.
    executor : executor, factory or None
        As for :func:`optimize` (a factory's executor is shut down at the end).

    Returns
    -------
    list of Evaluation
        One per design; failures are failed evaluations, never exceptions.
    """
    X = np.atleast_2d(np.asarray(designs, dtype=float))
    slot = _ExecutorSlot(executor)
    finished = False
    try:
        out = _evaluate_batch(slot, evaluate, X)
        finished = True
    finally:
        slot.close(cancel=not finished)
    return out


class BatchEvaluator:
    """``evaluate`` applied to batches of designs with the optimiser's executors and failure handling.

    For studies that are not optimisations (a sensitivity analysis: :mod:`frogmbs.analysis.sensitivity`) but must
    evaluate their simulations the same way: serially, on a local process pool or on Dask, every failure (an
    exception, an unusable result, a dying worker) becoming a failed :class:`Evaluation` with its reason, never an
    exception. One executor serves every batch; a factory-made one is owned, recreated when broken and shut down by
    :meth:`close` (or at the end of a ``with`` block).

    Parameters
    ----------
    evaluate : callable
        ``evaluate(x) -> Evaluation`` (module docstring); picklable for a process pool or Dask.
    executor : Executor, callable or None
        As for :func:`optimize`: None serial, an instance used as is, a factory called once.
    """

    def __init__(self, evaluate: Callable[[np.ndarray], Any],
                 executor: cf.Executor | Callable[[], cf.Executor] | None = None) -> None:
        if not callable(evaluate):
            raise InputError(f"evaluate must be callable, got {evaluate!r}")
        self.evaluate = evaluate
        self._slot = _ExecutorSlot(executor)

    def __call__(self, X: np.ndarray) -> list[Evaluation]:
        """Evaluate every row of ``X`` (submitted at once); one :class:`Evaluation` per row, in order."""
        X = np.atleast_2d(np.asarray(X, dtype=float))
        return _evaluate_batch(self._slot, self.evaluate, X)

    def close(self, cancel: bool = False) -> None:
        """Shut down an executor made from a factory (``cancel``: drop queued tasks)."""
        self._slot.close(cancel=cancel)

    def __enter__(self) -> "BatchEvaluator":
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        self.close(cancel=exc_type is not None)


# ------------------------------------------------------------------------------------------------- JSON helpers
def _plain(obj: Any) -> Any:
    """Convert metrics to plain JSON data (numpy -> Python, tuples -> lists, keys -> str)."""
    if isinstance(obj, Mapping):
        return {str(k): _plain(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_plain(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _plain(obj.tolist())
    if isinstance(obj, np.generic):
        return obj.item()
    if obj is None or isinstance(obj, (str, bool, int, float)):
        return obj
    return repr(obj)


def _encode(obj: Any) -> Any:
    """Tag non-finite floats so that the checkpoint is strict JSON."""
    if isinstance(obj, float) and not math.isfinite(obj):
        return {"$float": repr(obj)}  # 'inf', '-inf', 'nan'
    if isinstance(obj, Mapping):
        return {k: _encode(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_encode(v) for v in obj]
    return obj


def _decode_hook(d: dict[str, Any]) -> Any:
    if len(d) == 1 and "$float" in d:
        return float(d["$float"])
    return d


def _dumps(data: Any) -> str:
    return json.dumps(_encode(data), allow_nan=False)


def to_json(data: Any, indent: int | None = 1) -> str:
    """Strict JSON text of plain data, non-finite floats as ``{"$float": "inf"}``."""
    return json.dumps(_encode(data), allow_nan=False, indent=indent)


def from_json(text: str) -> Any:
    """Inverse of :func:`to_json`."""
    return json.loads(text, object_hook=_decode_hook)


def _record_to_dict(r: EvaluationRecord) -> dict[str, Any]:
    return {
        "iteration": r.iteration,
        "particle": r.particle,
        "design": list(r.design),
        "objective": r.objective,
        "feasible": r.feasible,
        "status": r.status,
        "reason": r.reason,
        "metrics": r.metrics,
    }


def _record_from_dict(d: Mapping[str, Any]) -> EvaluationRecord:
    return EvaluationRecord(**{**d, "design": tuple(float(v) for v in d["design"])})


def _write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` atomically: temp file in the same directory, fsync, replace, fsync dir."""
    from frogmbs.errors import OutputError

    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        with open(tmp, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except OSError as exc:  # a full disk or an I/O error: no partial file, the previous checkpoint stays valid
        tmp.unlink(missing_ok=True)
        raise OutputError(f"could not write {path}: {exc.strerror or exc}") from exc
    if hasattr(os, "O_DIRECTORY"):
        fd = os.open(path.parent, os.O_RDONLY | os.O_DIRECTORY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


# ------------------------------------------------------------------------------------------------- progress bar
class _Progress:
    """tqdm bar on stderr (simulations, best objective, failures, ETA); silent if disabled or tqdm is missing."""

    def __init__(self, enabled: bool, total: int, initial: int, unit: tuple[float, str] = (1.0, ""),
                 desc: str = "PSO") -> None:
        self.bar = None
        self.scale, self.unit = unit
        if enabled:
            try:
                from tqdm import tqdm
            except ImportError:  # pragma: no cover - tqdm is a dependency, but optional here
                logger.info("tqdm is not installed; no progress bar")
                return
            self.bar = tqdm(total=total, initial=initial, desc=desc, unit="sim", file=sys.stderr,
                            dynamic_ncols=True)

    def update(self, info: IterationInfo, n_failed: int) -> None:
        if self.bar is not None:
            u = f" {self.unit}" if self.unit else ""
            self.bar.set_postfix_str(f"best={info.best_objective * self.scale:.6g}{u} failed={n_failed}",
                                     refresh=False)
            self.bar.update(len(info.evaluations))

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


# ------------------------------------------------------------------------------------------------- the runner
def optimize(
    pso: Optimizer,
    space: DesignSpace,
    evaluate: Callable[[np.ndarray], Any],
    executor: cf.Executor | Callable[[], cf.Executor] | None = None,
    *,
    callbacks: Iterable[Callable[[IterationInfo], Any]] = (),
    checkpoint_dir: str | os.PathLike[str] | None = None,
    resume: bool = False,
    progress: bool = True,
    objective_unit: tuple[float, str] = (1.0, ""),
) -> OptimizationResult:
    """Minimise ``evaluate`` over ``space`` with the optimiser ``pso`` (any algorithm; the name is historical).

    Parameters
    ----------
    pso : Optimizer
        Configured optimiser (:class:`PSO`, :class:`~frogmbs.optimize.metaheuristics.GWO`, ...,
        :class:`~frogmbs.optimize.kriging.Kriging`); it is deep-copied, the argument is not modified.
    space : DesignSpace
        Design space (units of the design vectors).
    evaluate : callable
        ``evaluate(design) -> Evaluation`` (see the module docstring); must be picklable for process or Dask
        executors.
    executor : concurrent.futures.Executor, callable or None
        Where to evaluate: None evaluates serially in this process; an executor instance is used as is (and not
        shut down); a zero-argument factory (e.g. ``local_executor``) is called to make one, which the runner
        owns, recreates when it breaks and shuts down at the end. Each batch the optimiser asks for is submitted
        at once.
    callbacks : iterable of callables
        Each called as ``callback(info)`` with an :class:`IterationInfo` after every iteration, after the
        checkpoint has been written. An exception from a callback stops the run (the checkpoint stays valid).
    checkpoint_dir : path, optional
        Directory of ``checkpoint.json`` (created if missing).
    resume : bool
        Continue from the checkpoint in ``checkpoint_dir``. The algorithm, its parameters (except a seed of None)
        and the space must equal those of the checkpoint. A finished checkpoint returns its result without evaluating.
    progress : bool
        Show a progress bar on stderr.
    objective_unit : (float, str)
        Scale and unit of the objective in the progress bar, e.g. ``(1e-3, "kN")`` for an objective in N.

    Returns
    -------
    OptimizationResult
        ``status="no_feasible"`` if no evaluation was feasible.

    Raises
    ------
    InputError
        For invalid arguments, ``resume`` without a checkpoint, a checkpoint of different settings, or starting a
        new run over an existing checkpoint (pass ``resume=True`` or another directory).
    """
    t_start = time.perf_counter()
    if not isinstance(pso, Optimizer):
        raise InputError(f"optimize() needs an optimiser (PSO, GWO, ..., Kriging), got {type(pso).__name__}")
    if not isinstance(space, DesignSpace):
        raise InputError(f"optimize() needs a DesignSpace, got {type(space).__name__}")
    if not callable(evaluate):
        raise InputError(f"evaluate must be callable, got {evaluate!r}")
    callbacks = tuple(callbacks)
    ckpt_path = None if checkpoint_dir is None else Path(checkpoint_dir) / CHECKPOINT_NAME
    if resume and ckpt_path is None:
        raise InputError("resume=True needs checkpoint_dir")

    records: list[EvaluationRecord] = []
    prior_wall = 0.0
    if resume:
        algo, records, prior_wall = _load_checkpoint(ckpt_path, pso, space)  # type: ignore[arg-type]
    else:
        if ckpt_path is not None and ckpt_path.exists():
            raise InputError(
                f"{ckpt_path} already exists; pass resume=True to continue that run or choose another checkpoint_dir"
            )
        algo = copy.deepcopy(pso).setup(space)
    checkpoint = None
    if ckpt_path is not None:
        ckpt_path.parent.mkdir(parents=True, exist_ok=True)
        inputs = {"algorithm": algo.algorithm, "params": algo.get_params(), "space": space.to_dict(),
                  "evaluate": repr(evaluate)[:500]}
        checkpoint = _Checkpoint(ckpt_path, inputs, records)

    slot = _ExecutorSlot(executor)
    bar = _Progress(progress, algo.budget(), algo.n_evaluations_, objective_unit, desc=algo.algorithm.upper())
    finished = False
    try:
        if not algo.done:
            _warm_up(slot, evaluate)
        while not algo.done:
            t = algo.iteration_
            X = algo.ask()
            batch = _evaluate_batch(slot, evaluate, X)
            new = [_make_record(t, i, X[i], ev, space) for i, ev in enumerate(batch)]
            algo.tell(X, [r.objective for r in new], [r.feasible for r in new])
            records.extend(new)
            wall = prior_wall + time.perf_counter() - t_start
            if checkpoint is not None:
                checkpoint.write(algo, new, wall)
            info = IterationInfo(
                iteration=algo.iteration_,
                max_iterations=getattr(algo, "max_iterations", None),
                best_objective=algo.best_f_,
                best_design=None if algo.best_x_ is None else algo.best_x_.copy(),
                inertia=algo.inertia(t) if isinstance(algo, PSO) else math.nan,
                evaluations=tuple(new),
                elapsed_s=time.perf_counter() - t_start,
                n_evaluations=algo.n_evaluations_,
                max_evaluations=algo.budget(),
                algorithm=algo.algorithm,
            )
            bar.update(info, sum(r.status == "failed" for r in records))
            for cb in callbacks:
                cb(info)
        finished = True
    finally:
        bar.close()
        slot.close(cancel=not finished)
    return _make_result(algo, records, space, prior_wall + time.perf_counter() - t_start)


def _warm_up(slot: _ExecutorSlot, evaluate: Callable[..., Any]) -> None:
    """Run ``evaluate.warmups()``, if it has them, on the executor before the first batch: picklable zero-argument
    tasks that do once what every worker would otherwise repeat (e.g. compiling the simulator's numba kernels into
    their on-disk cache: :meth:`frogmbs.study.DesignEvaluator.warmups`). All are submitted at once and awaited, so
    independent ones run in parallel; their results are discarded. A failure is logged and ignored (the
    evaluations meet the same problem and report it); a pool broken by one is recreated. Serial runs skip them."""
    warmups = getattr(evaluate, "warmups", None)
    if slot.serial or warmups is None:
        return
    t0 = time.perf_counter()
    futures = [slot.submit(task) for task in warmups()]
    for f in futures:
        try:
            f.result()
        except cf.BrokenExecutor as err:
            logger.warning("warm-up task broke the executor (%s); starting a new one", err)
            slot.renew()
            return
        except Exception as err:  # noqa: BLE001 - a warm-up never decides the run
            logger.warning("warm-up task failed: %s: %s", type(err).__name__, err)
    logger.info("warm-up: %d tasks in %.1f s", len(futures), time.perf_counter() - t0)


def _make_record(t: int, i: int, x: np.ndarray, ev: Evaluation, space: DesignSpace) -> EvaluationRecord:
    feasible = ev.status == "ok" and bool(ev.feasible) and math.isfinite(ev.objective)
    reason = ev.reason
    if feasible and not space.is_feasible(x):  # cannot happen with repaired designs; never let it count
        feasible, reason = False, "design violates the design-space constraints"
    return EvaluationRecord(
        iteration=t,
        particle=i,
        design=tuple(float(v) for v in x),
        objective=float(ev.objective),
        feasible=feasible,
        status=ev.status,
        reason=reason,
        metrics=dict(ev.metrics),
    )


def _make_result(algo: Optimizer, records: list[EvaluationRecord], space: DesignSpace, wall: float) -> OptimizationResult:
    n_failed = sum(r.status == "failed" for r in records)
    n_infeasible = sum(r.status == "ok" and not r.feasible for r in records)
    best = None
    if algo.best_origin_ is not None:
        it, p = algo.best_origin_
        best = next(r for r in records if r.iteration == it and r.particle == p)
        # Invariant: the optimiser's best is a feasible evaluation of a feasible design.
        if not (best.feasible and space.is_feasible(best.design) and best.objective == algo.best_f_):
            raise FrogmbsError(f"internal error: the global best {best} is not a feasible evaluation")
    n = len(records)
    if best is None:
        status = "no_feasible"
        message = f"no feasible design found in {n} evaluations ({n_failed} failed, {n_infeasible} infeasible)"
    else:
        status = "ok"
        message = (f"{algo.algorithm}: best objective {best.objective:.6g} at batch {best.iteration}, index "
                   f"{best.particle}; {n} evaluations, {n_failed} failed, {n_infeasible} infeasible")
    return OptimizationResult(
        best_design=None if best is None else np.asarray(best.design),
        best_objective=math.inf if best is None else best.objective,
        best_metrics={} if best is None else dict(best.metrics),
        best_iteration=None if best is None else best.iteration,
        best_particle=None if best is None else best.particle,
        history=list(algo.history_),
        evaluations=list(records),
        seed=algo.seed_,
        n_evaluations=n,
        n_failed=n_failed,
        n_infeasible=n_infeasible,
        wall_time_s=wall,
        status=status,
        message=message,
        names=space.names,
        units=tuple(space.units),
        algorithm=algo.algorithm,
        optimizer=algo,
    )


class _Checkpoint:
    """Writes ``checkpoint.json``; each evaluation is encoded once, so an iteration costs O(its own records)."""

    def __init__(self, path: Path, inputs: dict[str, Any], records: Sequence[EvaluationRecord]) -> None:
        self.path = path
        self.inputs = inputs
        self._encoded = [_dumps(_record_to_dict(r)) for r in records]

    def write(self, algo: Optimizer, new: Sequence[EvaluationRecord], wall: float) -> None:
        from frogmbs import __version__

        self._encoded.extend(_dumps(_record_to_dict(r)) for r in new)
        head = _dumps({
            "format": _CHECKPOINT_FORMAT,
            "version": _CHECKPOINT_VERSION,
            "frogmbs_version": __version__,
            "seed": algo.seed_,
            "finished": algo.done,
            "wall_time_s": wall,
            "inputs": self.inputs,
            "algorithm": algo.algorithm,
            "optimizer": algo.state_dict(),
        })
        _write_atomic(self.path, head[:-1] + ', "evaluations": [' + ", ".join(self._encoded) + "]}")


def _upgrade_v1(data: dict[str, Any]) -> dict[str, Any]:
    """A version-1 checkpoint (PSO only, before the optimiser base class) as version 2."""
    st = dict(data["pso"])
    n = int(st["params"]["n_particles"])
    st.update({
        "format": "frogmbs.optimize.PSO", "version": 1, "algorithm": "pso",
        "params": {**st["params"], "boundary": "keep", "max_evaluations": None},
        "n_evaluations": int(st["iteration"]) * n, "best_x": st.pop("gbest_x"), "best_f": st.pop("gbest_f"),
        "best_origin": st.pop("gbest_origin"), "pending": None,
        "evaluations_history": [n * (k + 1) for k in range(len(st["history"]))],
    })
    return {**data, "version": _CHECKPOINT_VERSION, "algorithm": "pso", "optimizer": st}


def _load_checkpoint(path: Path, pso: Optimizer, space: DesignSpace) -> tuple[Optimizer, list[EvaluationRecord],
                                                                              float]:
    if not path.exists():
        raise InputError(f"resume=True but there is no checkpoint {path}")
    try:
        data = from_json(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise InputError(f"cannot read checkpoint {path}: {exc}") from exc
    if data.get("format") == _CHECKPOINT_FORMAT and data.get("version") == 1 and "pso" in data:
        data = _upgrade_v1(data)
    if data.get("format") != _CHECKPOINT_FORMAT or data.get("version") != _CHECKPOINT_VERSION:
        raise InputError(f"{path} is not a frogmbs optimisation checkpoint of version {_CHECKPOINT_VERSION}")
    if data.get("algorithm") != pso.algorithm:
        raise InputError(
            f"checkpoint {path} was written by algorithm {data.get('algorithm')!r}, got {pso.algorithm!r}; "
            "resume with the same --algorithm or use another checkpoint_dir"
        )
    saved = data["optimizer"]["params"]
    given = pso.get_params()
    # a parameter added after the checkpoint was written compares as its default, which every such parameter
    # keeps equal to the behaviour before it existed (e.g. Kriging's length_scale_max, tr_restart_length)
    defaults = {k: p.default for k, p in inspect.signature(type(pso).__init__).parameters.items()}
    for key, value in given.items():
        if key == "seed" and value is None:
            continue
        before = saved.get(key, defaults.get(key))
        if before != value:
            raise InputError(
                f"checkpoint {path} was written with {key}={before!r}, got {key}={value!r}; "
                "resume with the same settings or use another checkpoint_dir"
            )
    if data["optimizer"]["space"] != space.to_dict():
        raise InputError(f"checkpoint {path} was written for another design space: {data['optimizer']['space']!r}")
    algo = Optimizer.from_state(data["optimizer"])
    records = [_record_from_dict(r) for r in data["evaluations"]]
    return algo, records, float(data.get("wall_time_s", 0.0))
