"""The robust optimum of a load-case scenario against the single-case optimum, over every case (docs/robust.md).

Usage::

    PYTHONPATH=. python bench/bench_robust.py --target wing --particles 10 --iterations 100   # the full budget
    PYTHONPATH=. python bench/bench_robust.py --target nose --particles 4 --iterations 4      # a reduced one
    PYTHONPATH=. python bench/bench_robust.py --target wing --algorithm kriging --evaluations 200 \
        --set optimize.trust_region=true                                                     # the surrogate

For ``--target``:

1. the robust optimisation of the scenario (default ``scenarios/no12_robust.toml``: all its cases, its aggregate);
2. the single-case optimisation of the same scenario without its cases (its own run values: the nominal case),
   with the same algorithm (``--algorithm``, default the PSO), budget (``--evaluations``, default particles x
   iterations designs), seed, scenario overrides (``--set``) and weighting rule;
3. the initial design, the single-case optimum and the robust optimum evaluated in every case with the robust run's
   weights (one yardstick for all three), filtered and raw metrics from the same runs.

Both optimisations checkpoint under ``--work`` and resume when run again with the same arguments. Writes
``bench/results/robust_<target><label>.json`` and the box plots ``docs/img/robust_<target><label>.png`` (the spread
over the cases of the objective and of the frog-side peak, filtered and raw, and of the wheel-load reduction). The
label is empty for the PSO without ``--set`` (the first runs' names) and ``_<algorithm>_e<budget>_s<seed>``
otherwise (``--label`` sets it). The JSON records the best objective after every simulation of both runs, the
workers' CPU time of each phase, the load average and the commit (and the last commit of the algorithm's module).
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

BOX_METRICS = (("objective", None, 1e-3, "case objective [kN]"),
               ("frog_vertical_max_N", "metrics", 1e-3, "frog side max |F_z|, filtered [kN]"),
               ("frog_vertical_max_N", "metrics_raw", 1e-3, "frog side max |F_z|, raw [kN]"),
               ("wheel_load_reduction_max", "metrics", 1.0, "wheel-load reduction, filtered [-]"),
               ("wheel_load_reduction_max", "metrics_raw", 1.0, "wheel-load reduction, raw [-]"),
               ("frog_lateral_max_N", "metrics", 1e-3, "frog side max |F_y|, filtered [kN]"))


ALGORITHM_LABELS = {"pso": "PSO", "gwo": "GWO", "sca": "SCA", "hho": "HHO", "woa": "WOA", "aoa": "AOA",
                    "cmaes": "CMA-ES", "de": "DE", "kriging": "Kriging"}


def _commit(*path: str) -> str | None:
    """HEAD (no ``path``) or the last commit that touched ``path``, short hash."""
    cmd = ["git", "-C", str(ROOT)] + (["log", "-1", "--format=%h", "--", *path] if path
                                       else ["rev-parse", "--short", "HEAD"])
    try:
        return subprocess.run(cmd, capture_output=True, text=True, check=True).stdout.strip() or None
    except (OSError, subprocess.CalledProcessError):
        return None


def _children_cpu() -> float:
    """CPU time of the finished child processes (the workers) so far. [s]"""
    import resource

    ru = resource.getrusage(resource.RUSAGE_CHILDREN)
    return ru.ru_utime + ru.ru_stime


def _run(sc, target, args, work: Path):
    from frogmbs.study import run_optimization

    work.mkdir(parents=True, exist_ok=True)
    resume = (work / "checkpoint.json").is_file()
    res, space, ev = run_optimization(sc, target=target, particles=args.particles, iterations=args.iterations,
                                      seed=args.seed, workers=args.workers, checkpoint_dir=work, resume=resume,
                                      progress=not args.quiet, algorithm=args.algorithm,
                                      evaluations=args.evaluations)
    return res, space, ev


def _module_path(optimizer) -> str:
    """The source file of the optimiser's class, relative to the repository."""
    import inspect

    return str(Path(inspect.getsourcefile(type(optimizer))).resolve().relative_to(ROOT))


def _run_label(args, budget: int, trust_region: bool) -> str:
    """How the runs were made, for the figure's title: algorithm, budget and overrides."""
    name = ALGORITHM_LABELS[args.algorithm]
    if args.algorithm == "pso" and args.evaluations is None:
        head = f"{name} {args.particles} x {args.iterations}"
    else:
        head = f"{name}, {budget} designs"
    if args.algorithm == "kriging":
        head += ", trust region" if trust_region else ", global EI"
    return head


def best_so_far(res) -> list[float | None]:
    """Best feasible objective after each simulation of a run (None before the first feasible one). [N]"""
    out, cur = [], float("inf")
    for r in res.evaluations:
        if r.feasible and np.isfinite(r.objective) and r.objective < cur:
            cur = float(r.objective)
        out.append(cur if np.isfinite(cur) else None)
    return out


def _entries(cases):
    keep = ("name", "objective", "feasible", "status", "reason")
    return [{**{k: c.get(k) for k in keep}, "metrics": c.get("metrics"), "metrics_raw": c.get("metrics_raw")}
            for c in cases]


def boxplot(designs: dict, path: Path, title: str) -> Path:
    from frogmbs.plots import _plt

    plt = _plt()
    fig, axes = plt.subplots(2, 3, figsize=(12, 6.5))
    labels = list(designs)
    for ax, (key, where, factor, ylabel) in zip(axes.ravel(), BOX_METRICS):
        data = []
        for lab in labels:
            cases = designs[lab]
            vals = [c[key] if where is None else (c.get(where) or {}).get(key) for c in cases]
            data.append([float(v) * factor for v in vals if v is not None and np.isfinite(float(v))])
        ax.boxplot(data, whis=(0, 100))
        for k, d in enumerate(data, start=1):  # every case as a dot
            ax.plot(np.full(len(d), k) + np.linspace(-0.12, 0.12, len(d)), d, ".", ms=4, alpha=0.6)
        ax.set_xticks(range(1, len(labels) + 1), labels, fontsize=8)
        ax.set_ylabel(ylabel, fontsize=8)
        ax.grid(True, lw=0.3)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


ENVELOPE_ROWS = (("stock side max F_y [kN]", "stock_lateral_max_N", 1e-3, 2),
                 ("stock side max F_z [kN]", "stock_vertical_max_N", 1e-3, 2),
                 ("frog side max F_y [kN]", "frog_lateral_max_N", 1e-3, 2),
                 ("frog side max F_z [kN]", "frog_vertical_max_N", 1e-3, 2),
                 ("derailment coefficient [-]", "derailment_coefficient_max", 1.0, 3),
                 ("wheel-load reduction [-]", "wheel_load_reduction_max", 1.0, 3))
DESIGNS = (("initial", "initial"), ("single-case optimum", "single_case_optimum"), ("robust optimum", "robust_optimum"))


def report(doc: dict) -> str:
    """The markdown tables of docs/robust.md from a result of :func:`main` (designs, aggregates, envelope, cases)."""
    def pct(v, ref):
        return f"{v / 1e3:.2f}" if ref is None or v is ref else f"{v / 1e3:.2f} ({100.0 * (v / ref - 1.0):+.2f} %)"

    d0 = doc["initial"]
    agg = {"cvar": f"CVaR {doc['cvar_alpha']}", "mean": "mean", "worst": "worst"}[doc["aggregate"]]
    n = len(d0["design_m"])
    sym = "h"
    lines = [f"Designs [mm] ({sym}1..{sym}{n} at sections B..{chr(ord('B') + n - 1)}):", "", "| design | " + " | ".join(f"{sym}{i + 1}" for i in range(n)) + " |",
             "|---" * (n + 1) + "|"]
    for lab, key in DESIGNS:
        lines.append(f"| {lab} | " + " | ".join(f"{1e3 * v:.2f}" for v in doc[key]["design_m"]) + " |")
    lines += ["", f"Objective over the {len(d0['cases'])} cases (the robust run's weights) [kN], and the unsafe cases:",
              "", f"| design | {agg} | mean | worst case | unsafe cases |",
              "|---|---|---|---|---|"]
    for lab, key in DESIGNS:
        d = doc[key]
        cells = [("n/a" if d[k] is None else (pct(d[k], None) if key == "initial" else pct(d[k], d0[k])))
                 for k in ("objective", "mean", "worst")]
        lines.append(f"| {lab} | " + " | ".join(cells) + f" | {', '.join(d['unsafe_cases']) or 'none'} |")
    lines += ["", f"Worst case over the {len(d0['cases'])} cases of each metric, filtered / raw:", "",
              "| metric | " + " | ".join(lab for lab, _ in DESIGNS) + " |", "|---|---|---|---|"]
    for lab, k, f, nd in ENVELOPE_ROWS:
        cells = [f"{doc[key]['envelope'][k] * f:.{nd}f} / {doc[key]['envelope_raw'][k] * f:.{nd}f}"
                 for _, key in DESIGNS]
        lines.append(f"| {lab} | " + " | ".join(cells) + " |")
    lines += ["", "Per case: objective [kN]; frog-side max F_z filtered / raw [kN]:", "",
              "| case | " + " | ".join(lab for lab, _ in DESIGNS) + " |", "|---|---|---|---|"]
    for i, c in enumerate(d0["cases"]):
        cells = []
        for _, key in DESIGNS:
            e = doc[key]["cases"][i]
            cells.append(f"{e['objective'] / 1e3:.1f}; {e['metrics']['frog_vertical_max_N'] / 1e3:.1f} / "
                         f"{e['metrics_raw']['frog_vertical_max_N'] / 1e3:.1f}")
        lines.append(f"| {c['name']} | " + " | ".join(cells) + " |")
    hist = doc.get("best_vs_designs")
    if hist:
        marks = sorted({m for m in (20, 50, 80, 100, 150, 200, len(hist["robust"])) if m <= len(hist["robust"])})
        lines += ["", "Best objective of each run after so many designs [kN] (each run's own weights; the single-case "
                  "run scores the nominal case only):", "", "| run | " + " | ".join(str(m) for m in marks) + " |",
                  "|---" * (len(marks) + 1) + "|"]
        for run in ("robust", "single"):
            h = hist[run]
            lines.append(f"| {run} | " + " | ".join("n/a" if m > len(h) or h[m - 1] is None else f"{h[m - 1] / 1e3:.2f}"
                                                    for m in marks) + " |")
    return "\n".join(lines) + "\n"


def compare(doc: dict, before: dict) -> str:
    """Markdown tables of a longer run (``doc``) against a shorter one of the same study (``before``, e.g. the
    same seed continued from 80 to 200 designs): the optima of both budgets on the one yardstick, worst case of each
    metric filtered / raw, and per case the objective and the frog-side peak, with the change from the shorter run."""
    if doc["initial"]["design_m"] != before["initial"]["design_m"] or doc["scenario"] != before["scenario"]:
        raise SystemExit("--against: the two result files are not the same study (scenario or initial design differ)")
    d0 = doc["initial"]
    n0, n1 = before.get("designs_per_run"), doc.get("designs_per_run")
    agg = {"cvar": f"CVaR {doc['cvar_alpha']}", "mean": "mean", "worst": "worst"}[doc["aggregate"]]
    rows = (("initial", doc, "initial"), (f"single-case optimum, {n0} designs", before, "single_case_optimum"),
            (f"single-case optimum, {n1} designs", doc, "single_case_optimum"),
            (f"robust optimum, {n0} designs", before, "robust_optimum"),
            (f"robust optimum, {n1} designs", doc, "robust_optimum"))

    def pct(v, ref):
        return f"{v / 1e3:.2f}" if ref is None else f"{v / 1e3:.2f} ({100.0 * (v / ref - 1.0):+.2f} %)"

    n = len(d0["design_m"])
    lines = [f"Designs [mm] (h1..h{n} at sections B..{chr(ord('B') + n - 1)}):", "",
             "| design | " + " | ".join(f"h{i + 1}" for i in range(n)) + " |", "|---" * (n + 1) + "|"]
    for lab, src, key in rows:
        lines.append(f"| {lab} | " + " | ".join(f"{1e3 * v:.2f}" for v in src[key]["design_m"]) + " |")
    lines += ["", f"Objective over the {len(d0['cases'])} cases (the robust run's weights) [kN], change from the "
              "initial design, and the unsafe cases:", "", f"| design | {agg} | mean | worst case | unsafe cases |",
              "|---|---|---|---|---|"]
    for lab, src, key in rows:
        d = src[key]
        cells = [pct(d[k], None if key == "initial" else d0[k]) for k in ("objective", "mean", "worst")]
        lines.append(f"| {lab} | " + " | ".join(cells) + f" | {', '.join(d['unsafe_cases']) or 'none'} |")
    lines += ["", f"Worst case over the {len(d0['cases'])} cases of each metric, filtered / raw:", "",
              "| metric | " + " | ".join(lab for lab, _, _ in rows) + " |", "|---" * (len(rows) + 1) + "|"]
    for lab, k, f, nd in ENVELOPE_ROWS + (("wheelset vertical displacement [mm]",
                                           "wheelset_vertical_displacement_max_m", 1e3, 3),):
        lines.append(f"| {lab} | " + " | ".join(
            f"{src[key]['envelope'][k] * f:.{nd}f} / {src[key]['envelope_raw'][k] * f:.{nd}f}"
            for _, src, key in rows) + " |")
    for key, what in (("robust_optimum", "robust"), ("single_case_optimum", "single-case")):
        lines += ["", f"Per case, the {what} optimum after {n0} and after {n1} designs: objective [kN] (change from "
                  f"{n0} designs); frog-side max F_z filtered / raw [kN]:", "",
                  f"| case | initial | {n0} designs | {n1} designs | change |", "|---|---|---|---|---|"]
        for i, c in enumerate(d0["cases"]):
            a, b = before[key]["cases"][i], doc[key]["cases"][i]
            cell = [f"{e['objective'] / 1e3:.1f}; {e['metrics']['frog_vertical_max_N'] / 1e3:.1f} / "
                    f"{e['metrics_raw']['frog_vertical_max_N'] / 1e3:.1f}" for e in (c, a, b)]
            lines.append(f"| {c['name']} | " + " | ".join(cell) +
                         f" | {100.0 * (b['objective'] / a['objective'] - 1.0):+.1f} % |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenario", default=str(ROOT / "scenarios" / "no12_robust.toml"))
    ap.add_argument("--target", choices=("wing", "nose"), default="wing")
    ap.add_argument("--particles", type=int, default=4)
    ap.add_argument("--iterations", type=int, default=4)
    ap.add_argument("--algorithm", default="pso", choices=tuple(ALGORITHM_LABELS))
    ap.add_argument("--evaluations", type=int, default=None,
                    help="designs per optimisation (default particles x iterations)")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="scenario override (as the CLI's --set), for both runs, e.g. optimize.trust_region=true")
    ap.add_argument("--label", default=None, help="suffix of the output names (default: see the module docstring)")
    ap.add_argument("--seed", type=int, default=2022)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--work", default="/tmp/frogmbs_bench_robust")
    ap.add_argument("--out", default=str(ROOT / "bench" / "results"))
    ap.add_argument("--img", default=str(ROOT / "docs" / "img"))
    ap.add_argument("--quiet", action="store_true")
    ap.add_argument("--report", default=None, metavar="JSON",
                    help="print the markdown tables of a result file (docs/robust.md) and exit; runs nothing")
    ap.add_argument("--against", default=None, metavar="JSON",
                    help="with --report: also print the tables of that result against this shorter run of the "
                         "same study (e.g. the same seed after 80 designs)")
    ap.add_argument("--plot", default=None, metavar="PNG",
                    help="with --report and --against: the box plots of the initial design and of both runs' optima")
    args = ap.parse_args(argv)
    if args.report:
        doc = json.loads(Path(args.report).read_text(encoding="utf-8"))
        print(report(doc), end="")
        if args.against:
            before = json.loads(Path(args.against).read_text(encoding="utf-8"))
            print("\n" + compare(doc, before), end="")
            if args.plot:
                n0, n1 = before.get("designs_per_run"), doc.get("designs_per_run")
                boxplot({"initial": doc["initial"]["cases"],
                         f"single-case\n{n0} des.": before["single_case_optimum"]["cases"],
                         f"single-case\n{n1} des.": doc["single_case_optimum"]["cases"],
                         f"robust\n{n0} des.": before["robust_optimum"]["cases"],
                         f"robust\n{n1} des.": doc["robust_optimum"]["cases"]}, Path(args.plot),
                        f"No. 12 frog, {doc['target']}: spread over the {len(doc['initial']['cases'])} load cases "
                        f"({doc['algorithm']}, seed {doc['seed']}, after {n0} and {n1} designs)")
        return 0

    import frogmbs
    from frogmbs.io.scenario import load_scenario, with_values
    from frogmbs.optimize.problem import _envelope
    from frogmbs.optimize.runner import evaluate_designs
    from frogmbs.study import design_vector

    sc = load_scenario(args.scenario, overrides=list(args.set))
    budget = args.evaluations if args.evaluations is not None else args.particles * args.iterations
    if args.label is not None:
        label = args.label
    elif args.algorithm == "pso" and not args.set:
        label = ""
    else:
        label = f"_{args.algorithm}_e{budget}_s{args.seed}"
    if args.algorithm == "pso" and args.evaluations is None and not args.set:
        tag = f"{args.target}_p{args.particles}_t{args.iterations}_s{args.seed}"
    else:
        tag = f"{args.target}_{args.algorithm}_e{budget}_p{args.particles}_s{args.seed}{label}"
    work = Path(args.work) / tag
    load0 = os.getloadavg()
    t0, c0, w0 = time.perf_counter(), time.process_time(), _children_cpu()
    robust, space, rev = _run(sc, args.target, args, work / "robust")
    t1, w1 = time.perf_counter(), _children_cpu()
    single, _, sev = _run(with_values(sc, "optimize", cases=None), args.target, args, work / "single")
    t2, w2 = time.perf_counter(), _children_cpu()
    x0 = design_vector(sc, args.target)
    init_cases = next((r.metrics["cases"] for r in robust.evaluations if tuple(r.design) == tuple(x0)), None)
    todo = [single.best_design] + ([x0] if init_cases is None else [])
    evs = evaluate_designs(rev, todo, None if args.workers == 1 else (lambda: __import__(
        "frogmbs.optimize.runner", fromlist=["local_executor"]).local_executor(args.workers)))
    single_cases = evs[0].metrics["cases"]
    if init_cases is None:
        init_cases = evs[1].metrics["cases"]
    robust_cases = robust.best_metrics["cases"]
    t3, w3 = time.perf_counter(), _children_cpu()
    load1 = os.getloadavg()
    o = sc.optimize
    from frogmbs.io.scenario import case_weights
    from frogmbs.optimize.problem import aggregate

    cw = case_weights(sc)  # None: equally likely cases

    def summary(cases, design):
        ok = all(c["status"] == "ok" for c in cases)
        return {"design_m": [float(v) for v in design],
                "objective": aggregate([c["objective"] for c in cases], o.aggregate, o.cvar_alpha, cw) if ok else None,
                "mean": aggregate([c["objective"] for c in cases], "mean", weights=cw) if ok else None,
                "worst": float(np.max([c["objective"] for c in cases])) if ok else None,
                "feasible_in_every_case": all(c["feasible"] for c in cases),
                "unsafe_cases": [c["name"] for c in cases if not c["feasible"]],
                "envelope": _envelope([c["metrics"] for c in cases]) if ok else None,
                "envelope_raw": _envelope([c["metrics_raw"] for c in cases]) if ok else None,
                "cases": _entries(cases)}

    doc = {
        "scenario": args.scenario, "target": args.target, "aggregate": o.aggregate,
        "cvar_alpha": o.cvar_alpha, "algorithm": args.algorithm, "overrides": list(args.set),
        "particles": args.particles, "iterations": args.iterations, "evaluations": budget, "seed": args.seed,
        "optimizer_settings": robust.optimizer.get_params() if robust.optimizer is not None else None,
        "designs_per_run": robust.n_evaluations, "weights_effective": list(rev.scenario().optimize.weights),
        **({"case_weights": cw} if cw else {}),
        "best_vs_designs": {"robust": best_so_far(robust), "single": best_so_far(single)},
        "counts": {k: {"evaluations": r.n_evaluations, "failed": r.n_failed, "infeasible": r.n_infeasible}
                   for k, r in (("robust", robust), ("single", single))},
        "initial": summary(init_cases, x0),
        "single_case_optimum": {**summary(single_cases, single.best_design),
                                "nominal_objective_single_run": single.best_objective,
                                "nominal_weights": list(sev.scenario().optimize.weights)},
        "robust_optimum": summary(robust_cases, robust.best_design),
        "wall_s": {"robust": t1 - t0, "single": t2 - t1, "cross_evaluation": t3 - t2},
        "workers_cpu_s_this_session": {"robust": w1 - w0, "single": w2 - w1, "cross_evaluation": w3 - w2},
        "cpu_s_main_process": time.process_time() - c0,
        "loadavg_before": load0, "loadavg_after": load1, "commit": _commit(),
        "algorithm_module_commit": _commit(_module_path(robust.optimizer)),
        "version": frogmbs.__version__,
        "command": "PYTHONPATH=. python bench/bench_robust.py " + " ".join(sys.argv[1:] if argv is None else argv),
    }
    out = Path(args.out) / f"robust_{args.target}{label}.json"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(doc, indent=1, default=float) + "\n", encoding="utf-8")
    img = boxplot({"initial": init_cases, "single-case opt.": single_cases, "robust opt.": robust_cases},
                  Path(args.img) / f"robust_{args.target}{label}.png",
                  f"No. 12 frog, {args.target}: spread over the {len(robust_cases)} load cases "
                  f"({_run_label(args, budget, bool(o.trust_region))}, seed {args.seed})")
    for lab in ("initial", "single_case_optimum", "robust_optimum"):
        d = doc[lab]
        kn = {k: ("n/a" if d[k] is None else f"{d[k] / 1e3:.6g}") for k in ("objective", "mean", "worst")}
        print(f"{lab}: {o.aggregate} {kn['objective']} kN, mean {kn['mean']}, worst {kn['worst']} kN, "
              f"unsafe cases {d['unsafe_cases']}")
    print(f"-> {out}, {img}; wall {t3 - t0:.0f} s, load {load0[0]:.1f} -> {load1[0]:.1f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
