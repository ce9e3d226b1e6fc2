"""The optimiser wired to the simulator on the paper's case (issue 4 acceptance; slow-ish: real simulations)."""

import json
import pickle
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from frogmbs import api, study

REPO = Path(__file__).resolve().parents[1]
SCENARIO = REPO / "scenarios" / "no12_main_facing.toml"
# a safe but poor initial wing design (objective ~347 kN, from an exploratory run)
POOR_WING = (0.99e-3, 1.48e-3, 1.98e-3, 2.39e-3, 3.07e-3, 3.26e-3, 4.29e-3, 4.57e-3, 4.58e-3)


@pytest.fixture(scope="module")
def scenario():
    return api.load_scenario(SCENARIO)


def test_evaluator_is_picklable_and_isolates_failures(scenario):
    ev = study.DesignEvaluator.for_scenario(scenario, "wing")
    ev2 = pickle.loads(pickle.dumps(ev))
    bad = ev2(np.zeros(3))  # wrong length: a failed evaluation with its reason, not an exception
    assert bad.status == "failed" and not bad.feasible and "wing_lifts" in bad.reason
    unordered = ev2(np.array(POOR_WING)[::-1])
    assert unordered.status == "failed" and "wing_lifts" in unordered.reason


def test_warmups_are_picklable_tasks_of_the_kernel_parts(scenario):
    ev = study.DesignEvaluator.for_scenario(scenario, "wing")
    tasks = pickle.loads(pickle.dumps(ev.warmups()))  # a pool sends them to its workers
    assert [t.args[2] for t in tasks] == list(study.WARM_PARTS) == ["dynamics", "tables"]
    assert tasks[0]() > 0.0  # CPU time of 10 ms of the scenario's dynamics (kernels from numba's cache)
    with pytest.raises(ValueError, match="part must be one of"):
        study.warm_kernels(ev.values, ev.base_dir, "solver")


def test_short_optimisation_improves_a_poor_design(scenario, tmp_path):
    sc = study.scenario_with_design(scenario, "wing", POOR_WING)
    ev = study.DesignEvaluator.for_scenario(sc, "wing")
    start = ev(np.array(POOR_WING))
    assert start.status == "ok" and start.feasible
    res, space, _ = study.run_optimization(sc, target="wing", particles=4, iterations=3, seed=5, workers=1,
                                           checkpoint_dir=tmp_path, progress=False)
    assert res.status == "ok"
    assert res.best_objective < start.objective  # the swarm found a better design than its start
    assert space.is_feasible(res.best_design)
    m = res.best_metrics
    assert m["derailment_coefficient_max"] < 1.0 and m["wheel_load_reduction_max"] < 0.6
    assert all(r.status in ("ok", "failed") for r in res.evaluations) and len(res.evaluations) == 12


def test_optimize_cli_outputs(tmp_path):
    out = tmp_path / "opt"
    r = subprocess.run([sys.executable, "-m", "frogmbs.cli", "optimize", str(SCENARIO), "--target", "nose",
                        "--particles", "2", "--iterations", "2", "--workers", "2", "--out", str(out), "--quiet"],
                       capture_output=True, text=True, timeout=600, cwd=REPO)
    assert r.returncode == 0, r.stderr
    doc = json.loads((out / "optimization.json").read_text())
    assert len(doc["best"]["design_m"]) == 6 and doc["seed"] == 2022 and doc["version"]
    assert set(doc["best"]["metrics"]) >= {"frog_vertical_max_N", "wheel_load_reduction_max"}
    assert len(doc["history"]) == 2 and len(doc["evaluations"]) == 4
    assert all(e["status"] in ("ok", "failed") for e in doc["evaluations"])
    d = np.array(doc["best"]["design_m"])
    assert np.all(np.diff(d) < 0) and d[0] < 6e-3 and d[-1] > 0 and d[0] > 2e-3  # Eq. 20-21
    optimised = next(out.glob("*_optimized_nose.toml"))
    sc = api.load_scenario(optimised)  # ready for frogmbs simulate
    np.testing.assert_allclose(sc.frog.nose_heights, d, atol=1e-12)
    for name in ("figures/convergence.png", "figures/design.png", "initial/summary.json", "best/summary.json"):
        assert (out / name).is_file()


def test_real_evaluations_through_a_local_dask_cluster(scenario):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        res, space, _ = study.run_optimization(scenario, target="wing", particles=2, iterations=1, seed=3,
                                               scheduler=cluster.scheduler_address, progress=False)
    serial, _, _ = study.run_optimization(scenario, target="wing", particles=2, iterations=1, seed=3, workers=1,
                                          progress=False)
    assert res.n_evaluations == 2 and res.n_failed == 0
    # the same seed gives the same swarm and the same simulations wherever they run
    assert [r.objective for r in res.evaluations] == pytest.approx([r.objective for r in serial.evaluations])


def test_optimize_cli_resume_after_kill_equals_uninterrupted(tmp_path):
    import os
    import signal
    import time

    args = [sys.executable, "-m", "frogmbs.cli", "optimize", str(SCENARIO), "--particles", "2", "--iterations", "3",
            "--workers", "1", "--quiet", "--seed", "9"]
    full = tmp_path / "full"
    r = subprocess.run(args + ["--out", str(full)], capture_output=True, text=True, timeout=600, cwd=REPO)
    assert r.returncode == 0, r.stderr
    cut = tmp_path / "cut"
    proc = subprocess.Popen(args + ["--out", str(cut)], cwd=REPO, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    ckpt = cut / "checkpoint.json"
    deadline = time.time() + 300
    while time.time() < deadline:
        try:
            if json.loads(ckpt.read_text())["optimizer"]["iteration"] >= 1:
                break
        except (OSError, ValueError, KeyError, TypeError):
            pass
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)  # killed mid-run, after the first checkpoint
    proc.wait()
    assert not (cut / "optimization.json").exists()
    r = subprocess.run(args + ["--resume", str(cut)], capture_output=True, text=True, timeout=600, cwd=REPO)
    assert r.returncode == 0, r.stderr
    a = json.loads((full / "optimization.json").read_text())
    b = json.loads((cut / "optimization.json").read_text())
    assert a["history"] == b["history"] and a["best"]["design_m"] == b["best"]["design_m"]
    assert [e["objective"] for e in a["evaluations"]] == [e["objective"] for e in b["evaluations"]]


def test_optimize_default_output_folder_names_the_target(tmp_path):
    import shutil

    shutil.copytree(REPO / "scenarios", tmp_path / "scenarios")
    r = subprocess.run([sys.executable, "-m", "frogmbs.cli", "optimize", "scenarios/no12_main_facing.toml",
                        "--particles", "1", "--iterations", "1", "--workers", "1", "--quiet"],
                       capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "runs" / "no12_main_facing" / "optimize-wing" / "optimization.json").is_file()
