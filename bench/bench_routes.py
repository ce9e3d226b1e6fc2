"""Optimising a frog on the main route, on the diverging route and on both routes as load cases (issue 12 item 6).

Usage::

    PYTHONPATH=. nice -n 5 python bench/bench_routes.py --target wing --particles 4 --iterations 5 --workers 2

The scenario (default ``scenarios/no12_both_routes.toml``) holds four cases: main facing, main trailing, diverging
facing, diverging trailing. For ``--target``, three optimisations with the same algorithm (the scenario's PSO),
budget (particles x iterations designs), seed and weighting rule (``optimize.weighting``):

1. ``main``: the main-route cases only (what a main-route study optimises);
2. ``diverging``: the diverging-route cases only;
3. ``both``: all four cases (the scenario as shipped: a design is feasible only if it is safe in every case).

Then the initial design, the three optima and, with ``--reference FILE`` (default the full-budget main-route wing
optimum of docs/reproduction.md, ``bench/results/reproduction/wing.json``; ``--reference ''`` for none), that design
are evaluated in all four cases with the ``both`` run's weights (one yardstick), filtered and raw metrics from the
same runs. The optimisations checkpoint under ``--work`` and resume when run again with the same arguments. Writes
``bench/results/routes_<target>.json`` and prints the per-case table of docs/turnouts.md.

``--aggregate`` and ``--case-scale`` override the scenario's ``optimize.aggregate`` and ``optimize.case_scale``
(``--case-scale initial``: each case relative to the same case in the initial design, dimensionless); the output
is then ``routes_<target>_<aggregate>_<case_scale>.json``. ``--routes both`` runs only the both-routes
optimisation (the initial design and the other designs named are still evaluated in all four cases)::

    PYTHONPATH=. nice -n 5 python bench/bench_routes.py --target wing --aggregate worst --case-scale initial \
        --routes both --designs-from bench/results/routes_wing.json
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

ROUTES = {"main": ("main_facing", "main_trailing"), "diverging": ("diverging_facing", "diverging_trailing"),
          "both": None}
TABLE_KEYS = (("objective", None, 1e-3, "objective [kN]", "{:.1f}"),
              ("frog_vertical_max_N", "f", 1e-3, "frog Q [kN]", "{:.1f}"),
              ("frog_vertical_p1_N", "f", 1e-3, "P1 [kN]", "{:.0f}"),
              ("frog_vertical_p2_N", "f", 1e-3, "P2 [kN]", "{:.1f}"),
              ("frog_lateral_max_N", "f", 1e-3, "frog Y [kN]", "{:.1f}"),
              ("check_rail_lateral_max_N", "f", 1e-3, "check rail [kN]", "{:.1f}"),
              ("derailment_coefficient_max", "f", 1.0, "Y/Q", "{:.3f}"),
              ("wheel_load_reduction_max", "f", 1.0, "dQ/Q", "{:.3f}"))


def _commit() -> str | None:
    try:
        return subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True,
                              text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None


def subset(sc, names):
    """The scenario with only the cases ``names`` (all with None)."""
    from frogmbs.io.scenario import with_values

    if names is None:
        return sc
    cases = [c for c in sc.optimize.cases if c["name"] in names]
    return with_values(sc, "optimize", cases=cases)


def _run(sc, target, args, work: Path):
    from frogmbs.study import run_optimization

    work.mkdir(parents=True, exist_ok=True)
    resume = (work / "checkpoint.json").is_file()
    return run_optimization(sc, target=target, particles=args.particles, iterations=args.iterations,
                            seed=args.seed, workers=args.workers, checkpoint_dir=work, resume=resume,
                            progress=not args.quiet)


def _entries(cases):
    keep = ("name", "objective", "relative_objective", "feasible", "status", "reason")
    return [{**{k: c.get(k) for k in keep}, "metrics": c.get("metrics"), "metrics_raw": c.get("metrics_raw")}
            for c in cases]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "no12_both_routes.toml"))
    ap.add_argument("--target", choices=("wing", "nose"), default="wing")
    ap.add_argument("--particles", type=int, default=4)
    ap.add_argument("--iterations", type=int, default=5)
    ap.add_argument("--seed", type=int, default=2022)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--reference", default=str(ROOT / "bench" / "results" / "reproduction" / "wing.json"))
    ap.add_argument("--work", default="/tmp/frogmbs_bench_routes")
    ap.add_argument("--out", default=str(ROOT / "bench" / "results"))
    ap.add_argument("--quiet", action="store_true")
    ap.add_argument("--aggregate", choices=("mean", "worst", "cvar"), default=None,
                    help="override optimize.aggregate")
    ap.add_argument("--case-scale", choices=("none", "initial"), default=None,
                    help="override optimize.case_scale")
    ap.add_argument("--designs-from", default=None,
                    help="an earlier routes_<target>.json: its designs are evaluated too (named '<name>_earlier')")
    ap.add_argument("--routes", nargs="+", choices=tuple(ROUTES), default=list(ROUTES),
                    help="which optimisations to run (default all three)")
    args = ap.parse_args(argv)

    import frogmbs
    from frogmbs.io.scenario import case_weights, load_scenario
    from frogmbs.optimize.problem import _envelope, aggregate
    from frogmbs.optimize.runner import evaluate_designs, local_executor
    from frogmbs.study import design_vector

    sc = load_scenario(args.scenario)
    over = {k: v for k, v in (("aggregate", args.aggregate), ("case_scale", args.case_scale)) if v is not None}
    if over:
        from frogmbs.io.scenario import with_values

        sc = with_values(sc, "optimize", **over)
    variant = f"_{sc.optimize.aggregate}_{sc.optimize.case_scale}" if over else ""
    if "both" not in args.routes:
        ap.error("--routes must include both (its weights and case references are the yardstick)")
    tag = f"{args.target}_p{args.particles}_t{args.iterations}_s{args.seed}{variant}"
    work = Path(args.work) / tag
    load0 = os.getloadavg()
    t0, c0 = time.perf_counter(), time.process_time()
    runs, wall = {}, {}
    relative = sc.optimize.case_scale == "initial"
    for name, names in ROUTES.items():
        if name not in args.routes:
            continue
        t = time.perf_counter()
        runs[name] = _run(subset(sc, names), args.target, args, work / name)
        wall[name] = time.perf_counter() - t
        r = runs[name][0]
        best = f"{r.best_objective:.6g} (relative)" if relative else f"{r.best_objective / 1e3:.6g} kN"
        print(f"{name}: {r.n_evaluations} designs, best {best}, {wall[name]:.0f} s", flush=True)
    both, _, bev = runs["both"]
    x0 = design_vector(sc, args.target)
    designs = {"initial": tuple(x0)}
    designs.update({f"{n}_optimum": tuple(runs[n][0].best_design) for n in ROUTES if n in runs})
    reference = None
    if args.reference:
        ref = json.loads(Path(args.reference).read_text())
        if ref.get("target") == args.target:
            reference = args.reference
            designs["main_full_budget_optimum"] = tuple(ref["best"]["design_m"])
    if args.designs_from:
        earlier = json.loads(Path(args.designs_from).read_text())
        if earlier.get("target") != args.target:
            ap.error(f"--designs-from {args.designs_from}: target {earlier.get('target')!r}, not {args.target!r}")
        for k, d in earlier["designs"].items():
            if tuple(d["design_m"]) not in designs.values():
                designs[f"{k}_earlier"] = tuple(d["design_m"])
    known = {tuple(r.design): r.metrics["cases"] for r in both.evaluations if r.metrics.get("cases")}
    todo = [k for k, d in designs.items() if d not in known]
    t = time.perf_counter()
    evs = evaluate_designs(bev, [designs[k] for k in todo],
                           None if args.workers == 1 else (lambda: local_executor(args.workers)))
    wall["cross_evaluation"] = time.perf_counter() - t
    cases = {k: known[d] for k, d in designs.items() if d in known}
    cases.update({k: e.metrics["cases"] for k, e in zip(todo, evs)})
    o = sc.optimize

    key = "relative_objective" if relative else "objective"

    def summary(cs, design):
        ok = all(c["status"] == "ok" for c in cs)
        return {"design_m": [float(v) for v in design],
                "objective": aggregate([c[key] for c in cs], o.aggregate, o.cvar_alpha, case_weights(sc)) if ok else None,
                "worst": float(np.max([c[key] for c in cs])) if ok else None,
                "feasible_in_every_case": all(c["feasible"] for c in cs),
                "unsafe_cases": [c["name"] for c in cs if not c["feasible"]],
                "envelope": _envelope([c["metrics"] for c in cs]) if ok else None,
                "envelope_raw": _envelope([c["metrics_raw"] for c in cs]) if ok else None,
                "cases": _entries(cs)}

    doc = {
        "scenario": args.scenario, "target": args.target, "aggregate": o.aggregate, "case_scale": o.case_scale,
        "objective_unit": "-" if relative else "N",
        "case_references": list(bev.reference) if relative else None, "particles": args.particles,
        "iterations": args.iterations, "seed": args.seed, "reference": reference,
        "designs_from": args.designs_from,
        "weights_effective": list(bev.scenario().optimize.weights),
        "runs": {n: {"designs": r[0].n_evaluations, "best_objective_own_weights": r[0].best_objective,
                     "weights_own": list(r[2].scenario().optimize.weights)} for n, r in runs.items()},
        "designs": {k: summary(cases[k], designs[k]) for k in designs},
        "wall_s": wall, "cpu_s_main_process": time.process_time() - c0,
        "loadavg_before": load0, "loadavg_after": os.getloadavg(), "commit": _commit(),
        "version": frogmbs.__version__,
        "command": "PYTHONPATH=. python bench/bench_routes.py " + " ".join(sys.argv[1:] if argv is None else argv),
    }
    out = Path(args.out) / f"routes_{args.target}{variant}.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(doc, indent=1, default=float) + "\n", encoding="utf-8")
    print(table_markdown(doc))
    print(f"-> {out}; wall {time.perf_counter() - t0:.0f} s, load {load0[0]:.1f} -> {os.getloadavg()[0]:.1f}")
    return 0


def table_markdown(doc: dict) -> str:
    """Per design and case: the case objective (the ``both`` weights) and the metrics, filtered | raw."""
    rel = doc.get("case_scale") == "initial"
    keys = ((("relative_objective", None, 1.0, "relative [-]", "{:.4f}"),) if rel else ()) + TABLE_KEYS
    head = ["design", "case", "safe"] + [h for _, _, _, h, _ in keys]
    rows = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for dname, d in doc["designs"].items():
        for c in d["cases"]:
            cells = [dname, c["name"], "yes" if c["feasible"] else "NO"]
            for key, where, f, _, fmt in keys:
                if where is None:
                    v = c.get(key)
                    cells.append("n/a" if v is None else fmt.format(v * f))
                    continue
                a = (c.get("metrics") or {}).get(key)
                b = (c.get("metrics_raw") or {}).get(key)
                cells.append(" \\| ".join("n/a" if v is None else fmt.format(v * f) for v in (a, b)))
            rows.append("| " + " | ".join(cells) + " |")
        obj = d["objective"]
        rows.append(f"| {dname} | **{doc['aggregate']} over the cases** | "
                    f"{'yes' if d['feasible_in_every_case'] else 'NO'} | "
                    f"{'n/a' if obj is None else (f'{obj:.4f}' if rel else f'{obj * 1e-3:.1f}')} |"
                    + " |" * (len(keys) - 1))
    return "\n".join(rows)


if __name__ == "__main__":
    raise SystemExit(main())
