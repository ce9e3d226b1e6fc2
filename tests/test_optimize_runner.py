"""The runner: batches, failures, crashed workers (process pool and Dask), checkpoints and resume."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
import textwrap
import zlib

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from frogmbs.errors import FrogmbsError, InputError
from frogmbs.optimize import (
    PSO,
    Evaluation,
    IterationInfo,
    dask_executor,
    local_executor,
    nose_height_space,
    optimize,
    wing_lift_space,
)
from frogmbs.optimize.runner import CHECKPOINT_NAME, to_json
from frogmbs.optimize.testing import AnalyticEvaluate, CrashOnDesign, sphere

MM = 1e-3
WING = wing_lift_space()
TARGET = tuple(np.array([1.07, 2.39, 3.81, 4.95, 4.98, 4.99, 5.0, 5.0, 5.0]) * MM)  # paper Table 3
EVALUATE = AnalyticEvaluate(sphere, shift=TARGET)


def canon(result):
    """Everything of a result except the wall time, as canonical JSON (NaN-safe comparison)."""
    d = result.to_dict()
    d.pop("wall_time_s")
    return to_json(d)


def first_positions(pso, space):
    return PSO(**pso.get_params()).setup(space).ask()


# ---------------------------------------------------------------------------------------------- serial runs
def test_serial_run_records_everything():
    infos = []
    res = optimize(PSO(n_particles=6, max_iterations=8, seed=4), WING, EVALUATE, callbacks=[infos.append],
                   progress=False)
    assert res.success and res.status == "ok" and res.seed == 4
    assert res.n_evaluations == len(res.evaluations) == 48 and res.n_failed == res.n_infeasible == 0
    assert [(r.iteration, r.particle) for r in res.evaluations] == [(t, i) for t in range(8) for i in range(6)]
    assert all(WING.is_feasible(r.design) for r in res.evaluations)
    assert len(res.history) == 8 and all(a >= b for a, b in zip(res.history, res.history[1:]))
    best = min(res.evaluations, key=lambda r: r.objective)
    assert res.best_objective == best.objective == res.history[-1]
    np.testing.assert_array_equal(res.best_design, best.design)
    assert (res.best_iteration, res.best_particle) == (best.iteration, best.particle)
    assert res.best_metrics == {"f": best.objective}
    assert res.names == WING.names and res.units == ("m",) * 9
    assert [i.iteration for i in infos] == list(range(1, 9)) and all(isinstance(i, IterationInfo) for i in infos)
    assert infos[0].inertia == pytest.approx(0.8) and infos[-1].inertia == pytest.approx(0.8 - 0.4 * 7 / 8)


def test_infeasible_designs_with_better_objective_are_not_reported():
    # Objective (h1 - 1.07 mm)^2, unsafe if h1 > 0.5 mm: the unsafe designs with 0.5 < h1 < 1.64 mm are better.
    ev = AnalyticEvaluate(_h1_squared, shift=(1.07 * MM,) + (0.0,) * 8, infeasible_if=_h1_above_half_mm)
    res = optimize(PSO(n_particles=8, max_iterations=15, seed=1), WING, ev, progress=False)
    assert res.n_infeasible > 0
    assert any(r.objective < res.best_objective for r in res.evaluations if not r.feasible)
    assert 0.4 * MM < res.best_design[0] <= 0.5 * MM
    assert res.best_objective == min(r.objective for r in res.evaluations if r.feasible)


def _h1_squared(x):
    return (x[0] / MM) ** 2


def _h1_above_half_mm(x):
    return x[0] > 0.5 * MM


class _Scripted:
    """Serial evaluate that misbehaves for chosen particles of iteration 0 (identified by design)."""

    def __init__(self, designs, behaviours):
        self.table = {tuple(d): b for d, b in zip(designs, behaviours)}

    def __call__(self, x):
        b = self.table.get(tuple(x), "ok")
        f = float(sphere(np.asarray(x) - np.asarray(TARGET)))
        if b == "raise":
            raise ValueError("simulation diverged at t = 0.3 s")
        if b == "garbage":
            return [1, 2, 3]
        if b == "nan":
            return Evaluation(objective=float("nan"), feasible=True)
        if b == "failed":
            return Evaluation.failed("contact search found no point", metrics={"t_end": 0.3})
        if b == "dict":
            return {"objective": f, "feasible": True, "status": "ok", "reason": "", "metrics": {"a": np.float64(1)}}
        if b == "float":
            return f
        if b == "badbool":
            return {"objective": f, "feasible": "yes"}
        return Evaluation(objective=f, feasible=True)


def test_failures_are_recorded_and_the_run_goes_on():
    pso = PSO(n_particles=8, max_iterations=3, seed=2)
    X0 = first_positions(pso, WING)
    kinds = ["raise", "garbage", "nan", "failed", "dict", "float", "badbool", "ok"]
    res = optimize(pso, WING, _Scripted(X0, kinds), progress=False)
    first = {r.particle: r for r in res.evaluations if r.iteration == 0}
    for i, kind in enumerate(kinds):
        r = first[i]
        if kind in ("dict", "float", "ok"):
            assert r.status == "ok" and r.feasible and r.reason == "", kind
        else:
            assert r.status == "failed" and not r.feasible, kind
    assert first[0].reason == "ValueError: simulation diverged at t = 0.3 s"
    assert "not an evaluation" in first[1].reason
    assert "objective is not finite" in first[2].reason
    assert first[3].reason == "contact search found no point" and first[3].metrics == {"t_end": 0.3}
    assert first[4].metrics == {"a": 1.0} and type(first[4].metrics["a"]) is float
    assert "feasible must be a bool" in first[6].reason
    assert res.n_failed == 5 and res.success and res.n_evaluations == 24


def test_no_feasible_design_is_reported_as_such():
    ev = AnalyticEvaluate(sphere, infeasible_if=_always)
    res = optimize(PSO(n_particles=3, max_iterations=3, seed=0), WING, ev, progress=False)
    assert res.status == "no_feasible" and not res.success
    assert res.best_design is None and res.best_objective == math.inf and res.best_metrics == {}
    assert "no feasible design found in 9 evaluations" in res.message
    assert res.history == [math.inf] * 3


def _always(x):
    return True


class _HashedEvaluate:
    """Deterministic pseudo-random outcome per design: objective, feasibility and failures from a hash."""

    def __init__(self, salt, p_infeasible, p_fail):
        self.salt, self.p_infeasible, self.p_fail = salt, p_infeasible, p_fail

    def __call__(self, x):
        u = zlib.crc32(np.asarray(x).tobytes(), self.salt) / 2**32
        v = zlib.crc32(np.asarray(x).tobytes(), self.salt + 1) / 2**32
        if v < self.p_fail:
            raise RuntimeError("random failure")
        # Infeasible designs get the better objective values half of the time.
        return Evaluation(objective=u, feasible=v >= self.p_fail + self.p_infeasible)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**31), salt=st.integers(0, 1000), p_inf=st.floats(0, 0.9), p_fail=st.floats(0, 0.5),
       nose=st.booleans())
def test_runner_never_reports_an_infeasible_best(seed, salt, p_inf, p_fail, nose):
    space = nose_height_space() if nose else WING
    res = optimize(PSO(n_particles=5, max_iterations=4, seed=seed), space, _HashedEvaluate(salt, p_inf, p_fail),
                   progress=False)
    ok = [r for r in res.evaluations if r.feasible]
    assert all(r.status == "ok" and not r.reason.startswith("design violates") for r in ok)
    if not ok:
        assert res.status == "no_feasible" and res.best_design is None
        return
    best = next(r for r in res.evaluations if (r.iteration, r.particle) == (res.best_iteration, res.best_particle))
    assert best.feasible and best.status == "ok" and space.is_feasible(res.best_design)
    assert res.best_objective == min(r.objective for r in ok)


def test_bad_arguments():
    with pytest.raises(InputError, match="needs an optimiser"):
        optimize("pso", WING, EVALUATE)
    with pytest.raises(InputError, match="resume=True needs checkpoint_dir"):
        optimize(PSO(), WING, EVALUATE, resume=True)
    with pytest.raises(InputError, match="executor must be"):
        optimize(PSO(n_particles=2, max_iterations=1), WING, EVALUATE, executor=42, progress=False)


def test_progress_bar_goes_to_stderr(capsys):
    optimize(PSO(n_particles=2, max_iterations=3, seed=0), WING, EVALUATE, progress=True)
    err = capsys.readouterr().err
    assert "PSO" in err and "6/6" in err and "sim" in err and "best=" in err  # 2 particles x 3 iterations


# ---------------------------------------------------------------------------------------------- checkpoints
def test_checkpoint_is_strict_json_written_atomically(tmp_path):
    res = optimize(PSO(n_particles=4, max_iterations=3, seed=8), WING, AnalyticEvaluate(sphere, infeasible_if=_always),
                   checkpoint_dir=tmp_path, progress=False)
    assert os.listdir(tmp_path) == [CHECKPOINT_NAME]  # no temporary file left behind

    def reject(token):
        raise AssertionError(f"non-standard JSON token {token}")

    data = json.loads((tmp_path / CHECKPOINT_NAME).read_text(), parse_constant=reject)
    assert data["finished"] is True and data["seed"] == 8 == res.seed
    assert data["algorithm"] == "pso" == data["optimizer"]["algorithm"]
    assert data["optimizer"]["rng"]["bit_generator"] == "PCG64"
    assert data["optimizer"]["best_f"] == {"$float": "inf"}  # nothing feasible: tagged, not Infinity
    assert len(data["evaluations"]) == 12 and data["inputs"]["space"] == WING.to_dict()


def test_resume_after_an_exception_in_a_callback_is_bit_identical(tmp_path):
    pso = PSO(n_particles=5, max_iterations=6, seed=21)
    ref = optimize(pso, WING, EVALUATE, checkpoint_dir=tmp_path / "a", progress=False)

    def stop_after_3(info):
        if info.iteration == 3:
            raise KeyboardInterrupt("simulated kill")

    with pytest.raises(KeyboardInterrupt):
        optimize(pso, WING, EVALUATE, checkpoint_dir=tmp_path / "b", callbacks=[stop_after_3], progress=False)
    saved = json.loads((tmp_path / "b" / CHECKPOINT_NAME).read_text())
    assert saved["optimizer"]["iteration"] == 3 and len(saved["evaluations"]) == 15
    resumed = optimize(pso, WING, EVALUATE, checkpoint_dir=tmp_path / "b", resume=True, progress=False)
    assert canon(resumed) == canon(ref)
    np.testing.assert_array_equal(resumed.best_design, ref.best_design)
    assert resumed.history == ref.history and resumed.n_evaluations == 30
    assert (tmp_path / "a" / CHECKPOINT_NAME).read_text() != ""  # both runs wrote their checkpoints


KILL_SCRIPT = """
import os, signal, sys
import numpy as np
from frogmbs.optimize import PSO, optimize, wing_lift_space
from frogmbs.optimize.testing import AnalyticEvaluate, sphere

def kill_after_3(info):
    if info.iteration == 3:
        os.kill(os.getpid(), signal.SIGKILL)  # no cleanup, no finally blocks

target = tuple(np.array([1.07, 2.39, 3.81, 4.95, 4.98, 4.99, 5.0, 5.0, 5.0]) * 1e-3)
optimize(PSO(n_particles=5, max_iterations=6, seed=21), wing_lift_space(), AnalyticEvaluate(sphere, shift=target),
         checkpoint_dir=sys.argv[1], callbacks=[kill_after_3], progress=False)
"""


def test_resume_after_sigkill_of_the_process_is_bit_identical(tmp_path):
    script = tmp_path / "run.py"
    script.write_text(textwrap.dedent(KILL_SCRIPT))
    proc = subprocess.run([sys.executable, str(script), str(tmp_path / "ck")], timeout=60)
    assert proc.returncode == -9  # killed
    pso = PSO(n_particles=5, max_iterations=6, seed=21)
    resumed = optimize(pso, WING, EVALUATE, checkpoint_dir=tmp_path / "ck", resume=True, progress=False)
    ref = optimize(pso, WING, EVALUATE, progress=False)
    assert canon(resumed) == canon(ref)


def test_resume_checks(tmp_path):
    pso = PSO(n_particles=3, max_iterations=2, seed=1)
    with pytest.raises(InputError, match="no checkpoint"):
        optimize(pso, WING, EVALUATE, checkpoint_dir=tmp_path, resume=True, progress=False)
    done = optimize(pso, WING, EVALUATE, checkpoint_dir=tmp_path, progress=False)
    with pytest.raises(InputError, match="already exists; pass resume=True"):
        optimize(pso, WING, EVALUATE, checkpoint_dir=tmp_path, progress=False)
    with pytest.raises(InputError, match="c1=1.5, got c1=2.0"):
        optimize(PSO(n_particles=3, max_iterations=2, seed=1, c1=2.0), WING, EVALUATE, checkpoint_dir=tmp_path,
                 resume=True)
    with pytest.raises(InputError, match="another design space"):
        optimize(pso, wing_lift_space(h_max=6e-3), EVALUATE, checkpoint_dir=tmp_path, resume=True)
    # A finished run resumes to its result without evaluating anything; seed=None accepts the recorded seed.
    again = optimize(PSO(n_particles=3, max_iterations=2), WING, _never, checkpoint_dir=tmp_path, resume=True,
                     progress=False)
    assert canon(again) == canon(done)


def _never(x):
    raise AssertionError("evaluate must not be called")


# ---------------------------------------------------------------------------------------------- process pools
@pytest.mark.parametrize("form", ["instance", "factory"])
def test_a_worker_that_dies_costs_only_its_evaluation(form):
    pso = PSO(n_particles=4, max_iterations=3, seed=1)
    target = first_positions(pso, WING)[2]
    crashing = CrashOnDesign(EVALUATE, tuple(target))  # os._exit in the worker for this one design
    if form == "instance":
        with local_executor(2) as ex:
            res = optimize(pso, WING, crashing, ex, progress=False)
    else:
        res = optimize(pso, WING, crashing, lambda: local_executor(2), progress=False)
    failed = [r for r in res.evaluations if r.status == "failed"]
    assert [(r.iteration, r.particle) for r in failed] == [(0, 2)]
    assert "worker process died" in failed[0].reason and "BrokenProcessPool" in failed[0].reason
    assert res.n_evaluations == 12 and res.success
    # the other evaluations of that batch (re-run after the pool broke) equal the serial ones
    serial = optimize(pso, WING, EVALUATE, progress=False)
    assert [(r.design, r.objective) for r in res.evaluations if r.iteration == 0 and r.particle != 2] == [
        (r.design, r.objective) for r in serial.evaluations if r.iteration == 0 and r.particle != 2]


def test_a_pool_that_dies_for_every_design_stops_the_run():
    with pytest.raises(FrogmbsError, match="every one of the 2 evaluations"):
        optimize(PSO(n_particles=2, max_iterations=2, seed=0), WING, _exit_always, lambda: local_executor(1),
                 progress=False)


def _exit_always(x):
    os._exit(3)


# ---------------------------------------------------------------------------------------------- Dask
@pytest.fixture(scope="module")
def dask_cluster():
    dask = pytest.importorskip("dask")
    distributed = pytest.importorskip("distributed")
    # allowed-failures 1: a task is declared a KilledWorker after 2 worker deaths (default 3, i.e. 4 deaths), to
    # keep the test short. Small batches are not queued by the scheduler, so the innocent tasks assigned to the
    # dying worker are counted too and may get a KilledWorker: the runner must re-run those.
    with dask.config.set({"distributed.scheduler.allowed-failures": 1}):
        with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                      dashboard_address=None) as cluster:
            yield cluster


def test_dask_run_equals_the_serial_run(dask_cluster):
    pso = PSO(n_particles=4, max_iterations=3, seed=5)
    with dask_executor(dask_cluster.scheduler_address) as ex:
        res = optimize(pso, WING, EVALUATE, ex, progress=False)
    assert canon(res) == canon(optimize(pso, WING, EVALUATE, progress=False))


def test_dask_worker_crash_costs_only_that_task(dask_cluster):
    pso = PSO(n_particles=4, max_iterations=3, seed=6)
    target = first_positions(pso, WING)[1]
    with dask_executor(dask_cluster.scheduler_address) as ex:
        res = optimize(pso, WING, CrashOnDesign(EVALUATE, tuple(target)), ex, progress=False)
    failed = [r for r in res.evaluations if r.status == "failed"]
    culprit = [r for r in failed if (r.iteration, r.particle) == (0, 1)]
    assert len(culprit) == 1
    assert "worker process died" in culprit[0].reason and "KilledWorker" in culprit[0].reason
    # the run goes on. Dask may also kill a task that shared the dying worker; the runner re-runs such tasks alone,
    # and in rare schedules (about 1 run in 10 here) one of them still ends as KilledWorker: never more than one,
    # never outside the culprit's iteration, and always for that reason
    others = [r for r in failed if (r.iteration, r.particle) != (0, 1)]
    assert len(others) <= 1 and all(r.iteration == 0 and "KilledWorker" in r.reason for r in others)
    assert res.n_evaluations == 12 and all(r.status == "ok" for r in res.evaluations if r.iteration > 0)


# ---------------------------------------------------------------------------------------------- warm-ups
class _WarmedEvaluate:
    """An evaluation with warm-up tasks (one of which fails) that logs what ran, in order."""

    def __init__(self):
        import threading

        self.log = []
        self.lock = threading.Lock()

    def _warm(self, name):
        with self.lock:
            self.log.append(("warm", name))
        if name == "bad":
            raise RuntimeError("compiler missing")

    def warmups(self):
        return [lambda n=n: self._warm(n) for n in ("a", "b", "bad")]

    def __call__(self, x):
        with self.lock:
            self.log.append(("eval", None))
        return EVALUATE(x)


def test_warmups_run_once_before_the_first_batch_and_a_failing_one_is_ignored():
    import concurrent.futures as cf

    pso = PSO(n_particles=3, max_iterations=2, seed=4)
    ev = _WarmedEvaluate()
    with cf.ThreadPoolExecutor(2) as ex:
        res = optimize(pso, WING, ev, ex, progress=False)
    assert sorted(ev.log[:3]) == [("warm", "a"), ("warm", "b"), ("warm", "bad")]
    assert ev.log[3:] == [("eval", None)] * 6  # none again, none after the first evaluation
    assert canon(res) == canon(optimize(pso, WING, EVALUATE, progress=False))
    serial = _WarmedEvaluate()
    optimize(pso, WING, serial, progress=False)
    assert serial.log == [("eval", None)] * 6  # a serial run compiles in its own process anyway: no warm-ups
