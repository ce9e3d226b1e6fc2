"""Issue 11's goal for the surrogate on the current model: within 0.5 % of the PSO-1000 optimum in <= 200 simulations.

    python bench/bench_kriging_goal.py [--targets wing,nose] [--seeds 5] [--variants kriging,kriging_global,pso]
                                       [--budget 200] [--workers 2]
    python bench/bench_kriging_goal.py --reference nose=PATH/checkpoint.json   # summarise a PSO-1000 run
    python bench/bench_kriging_goal.py --best-metrics      # one simulation of each run's best design (raw metrics)
    python bench/make_algorithms_doc.py                    # docs/algorithms.md section 3a and its figure

Runs (through ``bench/bench_algorithms.py``'s ``run_one``: ``frogmbs.study.run_optimization`` of
``scenarios/no12_main_facing.toml``, seeds ``2022 + k``, every run starting from the scenario's design) of the
variants

- ``kriging``: ``--algorithm kriging`` with ``optimize.trust_region = true`` (the trust region);
- ``kriging_global``: the same with ``optimize.trust_region = false`` (expected improvement over the whole
  feasible set: the default, the Kriging before the option);
- ``kriging_cap``, ``kriging_global_cap``: the two with the GP length scales capped at 2 in the unit box
  (``optimize.length_scale_max = 2``, TuRBO's bound, Eriksson et al. 2019) instead of 100;
- ``kriging_cap_r02``: ``kriging_cap`` whose trust region restarts with the side 0.2 after a collapse instead
  of 0.8 (``optimize.tr_restart_length``);
- ``kriging_cap_uniform``: ``kriging_cap`` with the trust region's candidates uniform over its feasible part
  instead of projected onto the order constraints (``optimize.tr_sampling = "uniform"``);
- ``kriging_cap_inc``: ``kriging_cap`` with the GP and the infill in the increment variables of the order
  constraints (``optimize.kriging_space = "increments"``: nothing projected);
- ``kriging_cap_mixed``: ``kriging_cap`` with the GP in the design's unit box and the candidates drawn in the
  increment variables (``optimize.kriging_space = "mixed"``: feasible and untied without projection, while the
  kernel keeps one length scale a lift);
- ``kriging_cap_mixed_g3``, ``kriging_cap_inc_g3``: ``kriging_cap_mixed`` and ``kriging_cap_inc`` with 3 batches
  of global expected improvement after every restart of the trust region (``optimize.tr_restart_global = 3``);
  identical to their base runs up to the first restart, so ``--replay`` of the base pays only for what follows
  (``kriging_cap_mixed_g3`` measured on the wing; ``kriging_cap_inc_g3`` not run);
- ``pso``: the paper's PSO with the same budget (N = 10, T = budget / 10).

``--replay VARIANT`` answers a simulation the variant asks for from the finished run ``VARIANT`` of the same
target and seed when that run simulated exactly the same design (same floats), and simulates it otherwise. The
optimiser's proposals depend only on the objectives it is told, and a simulation of the same design gives the same
result, so the run is the one a fresh run gives, while the simulations the two variants share (for
``kriging_cap_r02`` against ``kriging_cap``: everything up to the first restart) are not paid twice. The summary
records ``replayed_from`` and ``n_replayed``; its wall and worker CPU times count only the new simulations.

Summaries go to ``bench/results/kriging_goal/<target>-<budget>-<variant>-<seed>.json``, checkpoints to
``runs/bench_algorithms/``; an interrupted study resumes, finished runs are read back.

The reference is the PSO-1000 optimum (N = 10, T = 100, seed 2022) of ``bench/reproduce_paper.py``: the wing's
``bench/results/reproduction/wing.json`` (best after every iteration of 10 simulations); for a run that has not
finished (or whose summary is elsewhere) ``--reference TARGET=CHECKPOINT`` writes
``bench/results/kriging_goal/reference-<target>.json`` from its checkpoint (best against simulations so far).

``--best-metrics`` simulates the best design of every run (and the scenario's design) once more, filtered and raw
(``frogmbs.study.simulate``, ``raw_metrics``), into the same summaries (``best_metrics_raw``) and
``initial.json``: one simulation per run.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "bench"))
RESULTS = REPO / "bench" / "results" / "kriging_goal"
VARIANTS = {
    "kriging": ("kriging", ("optimize.trust_region=true",)),
    "kriging_global": ("kriging", ("optimize.trust_region=false",)),
    "kriging_cap": ("kriging", ("optimize.trust_region=true", "optimize.length_scale_max=2")),
    "kriging_global_cap": ("kriging", ("optimize.trust_region=false", "optimize.length_scale_max=2")),
    "kriging_cap_r02": ("kriging", ("optimize.trust_region=true", "optimize.length_scale_max=2",
                                    "optimize.tr_restart_length=0.2")),
    "kriging_cap_uniform": ("kriging", ("optimize.trust_region=true", "optimize.length_scale_max=2",
                                        "optimize.tr_sampling=uniform")),
    "kriging_cap_inc": ("kriging", ("optimize.trust_region=true", "optimize.length_scale_max=2",
                                    "optimize.kriging_space=increments")),
    "kriging_cap_mixed": ("kriging", ("optimize.trust_region=true", "optimize.length_scale_max=2",
                                      "optimize.kriging_space=mixed")),
    "kriging_cap_mixed_g3": ("kriging", ("optimize.trust_region=true", "optimize.length_scale_max=2",
                                         "optimize.kriging_space=mixed", "optimize.tr_restart_global=3")),
    "kriging_cap_inc_g3": ("kriging", ("optimize.trust_region=true", "optimize.length_scale_max=2",
                                       "optimize.kriging_space=increments", "optimize.tr_restart_global=3")),
    "pso": ("pso", ()),
}


class ReplayEvaluator:
    """``evaluate(design)``: the recorded evaluation of a run that simulated exactly this design, else ``inner``."""

    def __init__(self, inner, table: dict) -> None:
        self.inner, self.table = inner, table

    def __call__(self, design):
        from frogmbs.optimize.problem import Evaluation

        hit = self.table.get(tuple(float(v) for v in design))
        if hit is None:
            return self.inner(design)
        return Evaluation(objective=hit["objective"], feasible=hit["feasible"], status=hit["status"],
                          reason=hit["reason"], metrics=hit["metrics"])


def run_replayed(target: str, budget: int, variant: str, seed: int, workers: int, source: str) -> dict:
    """``run_one`` of ``variant`` with the simulations of the finished run ``source`` answered from its record."""
    from bench_algorithms import RUNS, run_one

    from frogmbs import study
    from frogmbs.optimize.runner import from_json

    name = f"{target}-{budget}-{variant}-{seed}"
    if (RESULTS / f"{name}.json").is_file():
        return json.loads((RESULTS / f"{name}.json").read_text())
    src = RUNS / f"{target}-{budget}-{source}-{seed}" / "checkpoint.json"
    ev = from_json(src.read_text())["evaluations"]
    table = {tuple(float(v) for v in e["design"]): e for e in ev}
    algorithm, overrides = VARIANTS[variant]
    orig = study.DesignEvaluator.__dict__["for_scenario"]
    study.DesignEvaluator.for_scenario = classmethod(
        lambda cls, sc, tg, **kw: ReplayEvaluator(orig.__func__(cls, sc, tg, **kw), table))
    try:
        r = run_one(target, budget, algorithm, seed, workers, RESULTS, variant, overrides)
    finally:
        study.DesignEvaluator.for_scenario = orig
    done = from_json((RUNS / name / "checkpoint.json").read_text())["evaluations"]
    r["replayed_from"] = str(src.relative_to(REPO))
    r["n_replayed"] = sum(tuple(float(v) for v in e["design"]) in table for e in done)
    (RESULTS / f"{name}.json").write_text(json.dumps(r, indent=1, default=float))
    return r


def _commit() -> str | None:
    from bench_algorithms import _commit as c

    return c()


def reference_from_checkpoint(target: str, path: Path) -> dict:
    """Best objective against simulations of a (possibly unfinished) optimisation checkpoint."""
    d = json.loads(Path(path).read_text())
    best, cur = [], float("inf")
    for e in d["evaluations"]:
        if e.get("feasible") and e.get("objective") is not None and e["objective"] < cur:
            cur = float(e["objective"])
        best.append(cur)
    out = {"target": target, "source": str(path), "algorithm": d.get("algorithm"),
           "settings": {k: d["optimizer"].get("params", {}).get(k) for k in ("n_particles", "max_iterations",
                                                                            "boundary", "seed")},
           "finished": bool(d.get("finished")), "n_simulations": len(best), "best_objective_N": cur,
           "best_vs_simulations_N": best, "wall_time_s": d.get("wall_time_s"), "commit": _commit()}
    RESULTS.mkdir(parents=True, exist_ok=True)
    (RESULTS / f"reference-{target}.json").write_text(json.dumps(out, indent=1))
    return out


def best_metrics() -> None:
    from frogmbs import api
    from frogmbs.study import raw_metrics, scenario_with_design, simulate

    sc = api.load_scenario(REPO / "scenarios" / "no12_main_facing.toml")
    init = RESULTS / "initial.json"
    if not init.is_file():
        res = simulate(sc)
        init.write_text(json.dumps({"metrics": res.metrics, "metrics_raw": raw_metrics(res), "commit": _commit()},
                                   indent=1, default=float))
    for p in sorted(RESULTS.glob("*-*-*-*.json")):
        r = json.loads(p.read_text())
        if r.get("best_metrics_raw") is not None or r.get("best_design_m") is None:
            continue
        res = simulate(scenario_with_design(sc, r["target"], np.asarray(r["best_design_m"])))
        r["best_metrics_resimulated"] = res.metrics
        r["best_metrics_raw"] = raw_metrics(res)
        p.write_text(json.dumps(r, indent=1, default=float))
        print(f"{p.name}: frog Q {res.metrics['frog_vertical_max_N'] / 1e3:.1f} kN filtered, "
              f"{r['best_metrics_raw']['frog_vertical_max_N'] / 1e3:.1f} kN raw", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--targets", default="wing,nose")
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--variants", default="kriging,kriging_global,pso")
    ap.add_argument("--budget", type=int, default=200)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--reference", action="append", default=[], metavar="TARGET=CHECKPOINT")
    ap.add_argument("--best-metrics", action="store_true")
    ap.add_argument("--replay", default=None, metavar="VARIANT",
                    help="answer the simulations that the finished runs of VARIANT made of the same designs")
    args = ap.parse_args()
    if args.reference or args.best_metrics:
        for spec in args.reference:
            target, path = spec.split("=", 1)
            r = reference_from_checkpoint(target, Path(path))
            print(f"reference {target}: {r['n_simulations']} simulations, best {r['best_objective_N'] / 1e3:.3f} kN"
                  f"{'' if r['finished'] else ' (unfinished)'}")
        if args.best_metrics:
            best_metrics()
        return
    from bench_algorithms import run_one

    RESULTS.mkdir(parents=True, exist_ok=True)
    for k in range(args.seeds):
        for target in args.targets.split(","):
            for v in args.variants.split(","):
                algorithm, overrides = VARIANTS[v]
                if args.replay:
                    r = run_replayed(target, args.budget, v, 2022 + k, args.workers, args.replay)
                else:
                    r = run_one(target, args.budget, algorithm, 2022 + k, args.workers, RESULTS, v, overrides)
                print(f"{target} {v:15s} seed {2022 + k}: best {r['best_objective_N'] / 1e3:9.3f} kN, "
                      f"{r['n_evaluations']} sims ({r['n_failed']} failed, {r['n_infeasible']} unsafe"
                      f"{'' if 'n_replayed' not in r else ', ' + str(r['n_replayed']) + ' replayed'})", flush=True)


if __name__ == "__main__":
    main()
