"""Write docs/algorithms.md (and its figure) from the results of the algorithm benchmarks.

    python bench/make_algorithms_doc.py

Reads ``bench/results/pso_boundary.json`` and ``pso_boundary_100seeds.json`` (bench/bench_pso_boundary.py),
``bench/results/vs_mealpy.json`` (bench/bench_vs_mealpy.py), ``bench/results/algorithms/*.json``
(bench/bench_algorithms.py), ``bench/results/kriging_goal/*.json`` (bench/bench_kriging_goal.py) and ``bench/results/sensitivity/*.json`` (bench/bench_sensitivity.py); writes
``docs/algorithms.md``, ``docs/img/algorithms_<target>_<budget>.png``, ``docs/img/kriging_goal.png`` and ``docs/img/sensitivity_<track>.png``.
Nothing is simulated here; whatever has not been run is listed in the document with the command that runs it.
"""

from __future__ import annotations

import json
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
RES = REPO / "bench" / "results"
DOC = REPO / "docs" / "algorithms.md"
IMG = REPO / "docs" / "img"
ALGOS = ("pso", "gwo", "sca", "hho", "woa", "aoa", "cmaes", "de", "kriging")
NAMES = {"pso": "PSO (paper, reflect walls)", "gwo": "GWO", "sca": "SCA", "hho": "HHO", "woa": "WOA", "aoa": "AOA",
         "cmaes": "CMA-ES", "de": "DE/rand/1/bin", "kriging": "Kriging (GP + batch EI)"}
MATRIX_TARGETS = ("wing", "nose")
MATRIX_BUDGETS = (100, 300, 1000)
MATRIX_SEEDS = 5


def _load(name):
    p = RES / name
    return json.loads(p.read_text()) if p.is_file() else None


def boundary_section(out):
    b20, b100 = _load("pso_boundary.json"), _load("pso_boundary_100seeds.json")
    out.append("## 1. PSO boundary handling (issue 11, item 3)\n")
    out.append(
        "Where a particle leaves the feasible set, `DesignSpace.repair` projects it back (the nearest feasible "
        "design; exact for the order constraints). What happens to its velocity is `PSO(boundary=...)`, scenario "
        "key `optimize.boundary`:\n\n"
        "- `keep`: the velocity stays as computed (the literal paper, and frogmbs before this option). The particle "
        "keeps pushing outwards and sticks to the wall for several iterations.\n"
        "- `zero`: the outward velocity components (those the projection changed, against their sign) are set to "
        "zero (absorbing walls, Robinson & Rahmat-Samii 2004; Helwig, Branke & Mostaghim 2013).\n"
        "- `reflect`: the position is mirrored at the wall, `repair(p + (p - y))`, and those components change "
        "sign.\n\n"
        "Measured with `python bench/bench_pso_boundary.py` (pure numpy, 14 s): shifted Rastrigin and Rosenbrock, "
        "D = 6 and 9, the paper's N = 10, c1 = c2 = 1.5, w 0.8 -> 0.4 and v_max = 0.2 of the range, T = 30 and 100 "
        "(300 and 1000 evaluations), in a box ([-5, 5]^D, optimum uniform in [-4, 4]^D) and in the paper's ordered "
        "spaces (D = 9 wing lifts, D = 6 nose heights; optimum a random feasible design, so that constraints are "
        "active near it, as in the frog problem). Same seed = same initial swarm for the three modes: paired "
        "comparison, two-sided Wilcoxon signed-rank p against `keep`. Median best value (lower is better):\n")
    for label, data in (("20 seeds (the issue's protocol)", b20), ("100 seeds (the same, to check the ranking)", b100)):
        if data is None:
            out.append(f"\n({label}: not run; `python bench/bench_pso_boundary.py`)\n")
            continue
        out.append(f"\n**{label}**\n\n| set | function | D | evaluations | keep | zero | reflect | p zero/keep |"
                   " p reflect/keep | best |\n|---|---|---|---|---|---|---|---|---|---|\n")
        wins = defaultdict(int)
        for r in data["rows"]:
            med = {m: r[m]["median"] for m in ("keep", "zero", "reflect")}
            best = min(med, key=med.get)
            wins[best] += 1
            out.append(f"| {r['kind']} | {r['function']} | {r['D']} | {r['evaluations']} | {med['keep']:.4g} | "
                       f"{med['zero']:.4g} | {med['reflect']:.4g} | {r['zero_vs_keep_p']:.3g} | "
                       f"{r['reflect_vs_keep_p']:.3g} | {best} |\n")
        out.append(f"\nLowest median: keep {wins['keep']}, zero {wins['zero']}, reflect {wins['reflect']} of "
                   f"{len(data['rows'])} cases.\n")
        if label.startswith("100"):
            rows = data["rows"]
            lower = {m: sum(r[m]["median"] < r["keep"]["median"] for r in rows) for m in ("zero", "reflect")}
            e1000 = [r for r in rows if r["evaluations"] == 1000]
            ratio = [r["keep"]["median"] / r["reflect"]["median"] for r in e1000]
            rr = [r["keep"]["median"] / r["reflect"]["median"] for r in e1000 if r["function"] == "rosenbrock"]
            sig = sum(r["reflect_vs_keep_p"] < 0.05 for r in e1000)
            out.append(f"A lower median than `keep`: `zero` in {lower['zero']}, `reflect` in {lower['reflect']} of "
                       f"{len(rows)} cases. At 1000 evaluations (the paper's budget) `keep`'s median is "
                       f"{min(ratio):.2f}-{max(ratio):.2f} times `reflect`'s ({min(rr):.2f}-{max(rr):.2f} on "
                       f"Rosenbrock), the difference significant (p < 0.05) in {sig} of {len(e1000)} cases.\n")
    out.append(
        "\n**Default: `reflect`.** Both alternatives beat the paper's `keep` in nearly every case. The issue's "
        "20 seeds cannot separate `zero` from `reflect` (lowest median in 7 and 8 of 16 cases, rarely significant), "
        "so the same protocol was repeated with 100 seeds: `reflect` then has the lowest median in 10 of 16 cases, "
        "in 6 of the 8 at the paper's budget of 1000 evaluations and in all four ordered-space cases at 1000 (the "
        "frog problem's kind of constraints); `zero` is as good or slightly better at 300 evaluations. The issue's report of 2-4 times on Rosenbrock at 1000 evaluations is not reproduced "
        "with the paper's settings (ratios above). The paper-faithful `keep` stays selectable: `--set optimize.boundary=keep` (the "
        "shipped paper scenario keeps the default `reflect`; the reproduction in docs/reproduction.md was run "
        "with `keep`, before the option existed).\n\n")


def mealpy_section(out):
    d = _load("vs_mealpy.json")
    out.append("## 2. Each algorithm against an independent implementation (mealpy)\n\n")
    if d is None:
        out.append("Not run: `PYTHONPATH=/tmp/mealpy_env:. python bench/bench_vs_mealpy.py` (see its docstring).\n\n")
        return
    out.append(
        f"`bench/bench_vs_mealpy.py`: frogmbs and mealpy {d['mealpy_version']} (its `Original*` classes; not a "
        "dependency, installed apart with `--no-deps` because it pins numpy <= 1.26; not in CI) on the same shifted "
        f"functions in the unit box (mapped to [-5, 5]^D), population 10, {d['evaluations']} evaluations, "
        f"{d['seeds']} seeds. mealpy keeps an agent's old position unless the new one is better (greedy); the GWO, "
        "SCA and WOA papers replace it, so frogmbs runs those with `selection=\"greedy\"` for the check (the "
        "papers' `replace` in brackets). p: two-sided Mann-Whitney U of frogmbs (greedy) vs mealpy.\n\n"
        "| algorithm | function | D | frogmbs median | (paper selection) | mealpy median | p |\n"
        "|---|---|---|---|---|---|---|\n")
    for r in d["rows"]:
        out.append(f"| {r['algorithm'].upper()} | {r['function']} | {r['D']} | {r['frogmbs']:.4g} | "
                   f"({r['frogmbs_paper_selection']:.4g}) | {r['mealpy']:.4g} | {r['p']:.3f} |\n")
    out.append(
        "\nWhere the medians differ significantly the implementations differ in a documented way, not in the "
        "update equations (which the tests check step by step against hand computations):\n\n"
        "- **SCA**: mealpy's `OriginalSCA.amend_solution` re-draws every component outside the box at random; the "
        "authors' code and frogmbs clip (project). The random re-draw is extra exploration, which helps on these "
        "functions.\n"
        "- **AOA**: mealpy evaluates MOP at `epoch + 1` (MOP reaches 0 one iteration earlier); frogmbs uses the "
        "fraction of the budget spent (Eq. 4 with t/T). Both follow Eq. 3 (`r1 > MOA` explores).\n"
        "- **DE**: mealpy's crossover has no `j_rand` (a trial vector can equal its parent, a wasted "
        "evaluation); Storn & Price's binomial crossover, which frogmbs implements, always takes one mutant "
        "component.\n"
        "- **WOA**: mealpy uses one random number for A and C and a new random point instead of a random whale in "
        "the search phase; no significant difference in the medians.\n"
        "- **GWO, HHO**: no significant difference (p > 0.05 in every case).\n\n"
        "SCA, HHO and WOA are no better than random search on shifted functions in either implementation (their "
        "updates contract towards the origin of the box, `|C X* - X|`, `|r3 P - X|`, `X_rand - 2 r2 X`); on the "
        "frog problem the origin of the unit box is the lower bound of every key section.\n\n")


def _runs():
    runs = defaultdict(dict)
    folder = RES / "algorithms"
    for p in sorted(folder.glob("*.json")) if folder.is_dir() else []:
        r = json.loads(p.read_text())
        runs[(r["target"], r["budget"])].setdefault(r["algorithm"], []).append(r)
    return runs


def _plot(target, budget, by_algo, initial):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for a in ALGOS:
        for k, r in enumerate(by_algo.get(a, [])):
            y = np.asarray(r["best_vs_simulations_N"], dtype=float) / 1e3
            x = np.arange(1, len(y) + 1)
            ax.step(x, y, where="post", lw=1.4, label=NAMES[a] if k == 0 else None)
    if initial is not None:
        ax.axhline(initial / 1e3, color="k", lw=0.8, ls=":", label="initial design")
    ax.set_xlabel("simulations [-]")
    ax.set_ylabel("best objective f, Eq. 13 [kN]")
    ax.set_title(f"{target} problem, budget {budget} simulations, default scenario")
    ax.grid(True, lw=0.4, alpha=0.6)
    ax.legend(fontsize=7, ncol=2)
    return _save_figure(fig, f"algorithms_{target}_{budget}.png")



def _save_figure(fig, name):
    """Lay out, write docs/img/<name> at 130 dpi and close the figure; the written path."""
    import matplotlib.pyplot as plt
    fig.tight_layout()
    IMG.mkdir(parents=True, exist_ok=True)
    path = IMG / name
    fig.savefig(path, dpi=130)
    plt.close(fig)
    return path

def comparison_section(out):
    runs = _runs()
    out.append("## 3. The algorithms on the frog problem (issue 11, item 5)\n\n")
    out.append(
        "`python bench/bench_algorithms.py --targets wing --budgets 100 --seeds 1` runs "
        "`frogmbs optimize scenarios/no12_main_facing.toml --algorithm NAME --evaluations E` for each algorithm "
        "(population 10, Kriging batch 4 after 20 initial designs, all starting from the scenario's design, seed "
        "2022, 2 local workers); `python bench/make_algorithms_doc.py` writes this page. The objective is Eq. 13 "
        "with the shipped scenario's weights (1, 1, 1, 1: a plain sum of the four peak forces in N).\n\n")
    out.append(
        "**Which physics.** The runs below were made with the code of main at commit bab9012 (a frozen worktree "
        "for the budget-300 runs, so that every run saw the same model), that is before issue 8's wheel-edge arc and "
        "machined-nose changes (bf004ee and after) landed. With the current main the scenario's design scores "
        "f = 178.428 kN instead of 173.287 kN, so these numbers compare the algorithms on one fixed state of the "
        "model; they are not the current optimum. The command below re-runs them on the current code (runs record "
        "their commit from now on).\n\n")
    done = []
    for (target, budget), by_algo in sorted(runs.items()):
        initial = None
        for rs in by_algo.values():
            if rs and rs[0]["best_vs_simulations_N"]:
                initial = rs[0]["best_vs_simulations_N"][0]
                break
        firsts = {a: rs[0]["best_vs_simulations_N"][0] for a, rs in by_algo.items() if rs}
        same = all(v == initial for v in firsts.values())
        out.append(f"### {target} problem, budget {budget} simulations\n\n"
                   f"Initial design (the scenario's): f = {initial / 1e3:.3f} kN"
                   + (", the same value, bit for bit, as the first simulation of every run (all runs saw the same "
                      "physics).\n\n" if same else
                      f"; WARNING: the first simulations of the runs differ ({firsts}): not the same physics.\n\n")
                   +
                   "| algorithm | seeds | best f [kN] (median) | min - max | change vs initial | best after 50 "
                   "| failed / unsafe | wall [s] | model [s] |\n|---|---|---|---|---|---|---|---|---|\n")
        for a in ALGOS:
            rs = by_algo.get(a)
            if not rs:
                out.append(f"| {NAMES[a]} | not run | | | | | | | |\n")
                continue
            best = np.array([r["best_objective_N"] for r in rs]) / 1e3
            at50 = np.array([r["best_vs_simulations_N"][min(49, len(r["best_vs_simulations_N"]) - 1)]
                             for r in rs]) / 1e3
            wall = np.median([r["wall_time_s"] for r in rs])
            model = [r["model_overhead_s"] for r in rs if r.get("model_overhead_s") is not None]
            mtxt = f"{np.median(model):.1f} ({100 * np.median(model) / wall:.1f} %)" if model else ""
            out.append(f"| {NAMES[a]} | {len(rs)} | {np.median(best):.3f} | {best.min():.3f} - {best.max():.3f} | "
                       f"{100 * (np.median(best) * 1e3 / initial - 1):+.2f} % | {np.median(at50):.3f} | "
                       f"{sum(r['n_failed'] for r in rs)} / {sum(r['n_infeasible'] for r in rs)} | {wall:.0f} | "
                       f"{mtxt} |\n")
            done.append((target, budget, a, len(rs)))
        nseeds = min(len(rs) for rs in by_algo.values() if rs)
        meds = [np.median([r["best_objective_N"] for r in rs]) for rs in by_algo.values() if rs]
        spread = 100 * (max(meds) - min(meds)) / initial
        if nseeds < 3:
            out.append(f"\n**{nseeds} seed{'s' if nseeds > 1 else ''} only: the differences between the algorithms "
                       f"(up to {spread:.1f} % of the objective) cannot be told apart from "
                       "the effect of the seed, whose spread was not measured, so this table is no ranking.** It shows that every algorithm runs the "
                       "real problem end to end through the CLI path, spends exactly its budget, and how far the "
                       "budget gets from the scenario's design. \"model\": time in the Kriging model (fit + "
                       "infill), wall clock, against the run's wall time. The wall times follow the load of the "
                       "shared machine at the time of each run (load 2-12), not the algorithms.\n")
        path = _plot(target, budget, by_algo, initial)
        out.append(f"\n![best objective against simulations](img/{path.name})\n\n")
    ran = defaultdict(list)
    for t, b, a, n in done:
        ran[(t, b)].append(f"{a} ({n} seed{'s' if n > 1 else ''})")
    ran_txt = "; ".join(f"{t} {b}: " + ", ".join(v) for (t, b), v in sorted(ran.items()))
    miss = []
    for t in MATRIX_TARGETS:
        for b in MATRIX_BUDGETS:
            have = {d[2] for d in done if d[0] == t and d[1] == b}
            lack = [a for a in ALGOS if a not in have]
            if len(lack) == len(ALGOS):
                miss.append(f"{t} {b} (all)")
            elif lack:
                miss.append(f"{t} {b} ({', '.join(lack)})")
    out.append("### What was not run\n\n"
               f"The issue asks for every algorithm on the wing and nose problems at 100, 300 and 1000 simulations "
               f"with at least {MATRIX_SEEDS} seeds: {len(ALGOS)} x 2 x (100 + 300 + 1000) x {MATRIX_SEEDS} = "
               f"{len(ALGOS) * 2 * 1400 * MATRIX_SEEDS} simulations, about "
               f"{len(ALGOS) * 2 * 1400 * MATRIX_SEEDS * 0.5 / 2 / 3600:.0f} h on two free cores at 0.5 s a "
               "simulation. On this machine (2 cores shared by six sessions, load 2-12; a simulation took 1-4.5 s "
               f"of wall time per worker) this fitted: {ran_txt}. Not run: " + "; ".join(miss)
               + f", and seeds 2-{MATRIX_SEEDS} everywhere; hence no median and spread over seeds. **This full "
               "comparison of the nine algorithms is not redone on the current model**: "
               f"{len(ALGOS) * 2 * 1400 * MATRIX_SEEDS} simulations at the 1.1 s of CPU a simulation takes on a quiet "
               "core (2-2.5 s measured under this session's load) are 38-90 CPU hours; on the shared machine one "
               "200-simulation run took 60-72 min of wall time at load 10-22 (section 3a); it needs the Dask path on "
               "a cluster "
               "(`--scheduler`) or many sessions. The issue's goal for the surrogate is assessed on the current "
               "model in section 3a instead. The command for the rest (it resumes, finished runs are kept):\n\n"
               "```\npython bench/bench_algorithms.py --targets wing,nose --budgets 100,300,1000 --seeds 5\n"
               "python bench/make_algorithms_doc.py\n```\n\n")



GOAL_NAMES = {"kriging": "Kriging, trust region", "kriging_global": "Kriging, global EI (default)",
              "kriging_global_cap": "Kriging, global EI, length scales <= 2",
              "kriging_cap": "Kriging, trust region, length scales <= 2",
              "kriging_cap_r02": "Kriging, trust region, length scales <= 2, restart side 0.2",
              "kriging_cap_uniform": "Kriging, trust region, length scales <= 2, uniform feasible candidates",
              "kriging_cap_inc": "Kriging, trust region, length scales <= 2, increment variables",
              "kriging_cap_mixed": "Kriging, trust region, length scales <= 2, GP in the unit box, candidates in "
                                   "the increments",
              "kriging_cap_inc_g3": "Kriging, trust region, length scales <= 2, increment variables, 3 global "
                                    "batches after a restart",
              "kriging_cap_mixed_g3": "Kriging, trust region, length scales <= 2, GP in the unit box, candidates in "
                                      "the increments, 3 global batches after a restart",
              "pso": "PSO, N = 10, T = budget / 10"}
#: the Kriging variants of bench/bench_kriging_goal.py in the order of the tables, then the PSO of the same budget
GOAL_KRIGING = ("kriging_global", "kriging", "kriging_global_cap", "kriging_cap", "kriging_cap_r02",
                "kriging_cap_uniform", "kriging_cap_inc", "kriging_cap_mixed", "kriging_cap_mixed_g3")
#: (base, variant) pairs compared seed by seed
GOAL_PAIRS = (("kriging", "kriging_cap"), ("kriging_global", "kriging_global_cap"), ("kriging_cap", "kriging_cap_r02"),
              ("kriging_cap", "kriging_cap_uniform"), ("kriging_cap", "kriging_cap_inc"),
              ("kriging_cap", "kriging_cap_mixed"), ("kriging_cap_inc", "kriging_cap_mixed"),
              ("kriging_cap_inc", "kriging_cap_inc_g3"), ("kriging_cap_mixed", "kriging_cap_mixed_g3"))
GOAL_VARIANTS = GOAL_KRIGING + ("pso",)
GOAL_TOL = 0.005
GOAL_KEYS = (("frog_vertical_max_N", "frog-side Q", 1e-3, "kN"), ("frog_lateral_max_N", "frog-side Y", 1e-3, "kN"),
             ("stock_vertical_max_N", "stock-side Q", 1e-3, "kN"), ("stock_lateral_max_N", "stock-side Y", 1e-3, "kN"),
             ("derailment_coefficient_max", "Y/Q", 1.0, "-"), ("wheel_load_reduction_max", "dQ/Q", 1.0, "-"),
             ("wheelset_vertical_displacement_max_m", "wheelset vertical displacement", 1e3, "mm"))


def _goal_references(target):
    """The PSO references of ``target``: (best f, best against simulations, n, finished, label, note) each, the
    summary of bench/reproduce_paper.py first, then a checkpoint summary of bench_kriging_goal.py --reference."""
    refs = []
    others = sorted(p.name for p in (RES / "reproduction").glob(f"{target}_*.json"))
    for d in [_load(f"reproduction/{target}.json")] + [_load(f"reproduction/{name}") for name in others]:
        if d is None:
            continue
        n = d["n_evaluations"]
        curve = np.repeat(np.asarray(d["history"], float), n // len(d["history"]))
        s = d.get("settings", {})
        refs.append((d["best"]["objective"], curve, n, n >= 1000,
                     f"PSO N = {s.get('n_particles')}, T = {s.get('max_iterations')}, seed {d.get('seed')}",
                     "" if n >= 1000 else " (a shorter PSO than the paper's 1000 simulations)"))
    r = _load(f"kriging_goal/reference-{target}.json")
    if r is not None:
        st = r["settings"]
        refs.append((r["best_objective_N"], np.asarray(r["best_vs_simulations_N"], float), r["n_simulations"],
                     r["finished"], f"PSO N = {st.get('n_particles')}, T = {st.get('max_iterations')}, seed "
                     f"{st.get('seed')}", "" if r["finished"] else
                     f" so far (unfinished: {r['n_simulations']} of {st.get('n_particles') * st.get('max_iterations')},"
                     " resumable)"))
    return refs


def _goal_reference(target):
    """The reference of the goal: the lowest best objective among the PSO references (an upper bound of the
    PSO-1000 optimum unless that run has finished)."""
    refs = _goal_references(target)
    return min(refs, key=lambda r: r[0]) if refs else None


def _at(run, k):
    b = run["best_vs_simulations_N"]
    return float(b[min(k, len(b)) - 1])


def _goal_plot(target, runs, ref):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colours = {"kriging": "tab:blue", "kriging_global": "tab:orange", "kriging_cap": "tab:purple",
               "kriging_global_cap": "tab:brown", "kriging_cap_r02": "tab:red", "kriging_cap_uniform": "tab:cyan",
               "kriging_cap_inc": "tab:olive", "kriging_cap_mixed": "tab:pink", "kriging_cap_inc_g3": "tab:gray",
               "kriging_cap_mixed_g3": "gold", "pso": "tab:green"}
    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    for v in sorted(runs, key=lambda v: GOAL_VARIANTS.index(v) if v in GOAL_VARIANTS else 99):
        rs = runs[v]
        for k, r in enumerate(rs):
            y = np.asarray(r["best_vs_simulations_N"], float) / 1e3
            ax.step(np.arange(1, len(y) + 1), y, where="post", lw=1.1, color=colours.get(v),
                    label=f"{GOAL_NAMES.get(v, v)} ({len(rs)} seed{'s' if len(rs) > 1 else ''})" if k == 0 else None)
    if ref is not None:
        f_ref, curve, n, fin, lab, _ = ref
        m = min(len(curve), 400)
        ax.step(np.arange(1, m + 1), curve[:m] / 1e3, where="post", color="k", lw=1.4,
                label=f"reference {lab} ({n} simulations)")
        ax.axhline(f_ref / 1e3, color="k", lw=0.8, ls="--", label=f"its best, {f_ref / 1e3:.2f} kN")
        ax.axhline(f_ref * (1 + GOAL_TOL) / 1e3, color="r", lw=0.8, ls=":", label="goal: its best + 0.5 %")
    ax.axvline(200, color="grey", lw=0.6)
    ax.set_xlabel("simulations [-]")
    ax.set_ylabel("best objective f, Eq. 13 [kN]")
    ax.set_title(f"{target} problem, default scenario: best objective against simulations")
    ax.grid(True, lw=0.4, alpha=0.6)
    ax.legend(fontsize=7)
    lo = min([float(np.min(r["best_vs_simulations_N"])) for rs in runs.values() for r in rs]
             + ([ref[0]] if ref else [])) / 1e3
    ax.set_ylim(lo - 1.0, lo + 8.0)
    return _save_figure(fig, f"kriging_goal_{target}.png")


def _frog_q_of_every_optimum(out, by, init):
    """One sentence per target: the filtered and the raw frog-side Q of every run's best design (re-simulated by
    bench_kriging_goal.py --best-metrics) against the scenario's design, and how many optima raise the raw peak."""
    key = "frog_vertical_max_N"
    q0, q0r = init["metrics"][key], init["metrics_raw"][key]
    parts, ch = [], []
    for v in GOAL_VARIANTS:
        rs = sorted((r for r in by.get(v, []) if r.get("best_metrics_raw")), key=lambda r: r["seed"])
        if not rs:
            continue
        cells = []
        for r in rs:
            a = r["best_metrics_resimulated"][key] / q0 - 1
            b = r["best_metrics_raw"][key] / q0r - 1
            ch.append((v, a, b))
            cells.append(f"{r['seed']} {100 * a:+.1f} % \\| {100 * b:+.1f} %")
        parts.append(f"{GOAL_NAMES[v]}: " + ", ".join(cells))
    if not ch:
        return
    kr = [c for c in ch if c[0] != "pso"]
    out.append(f"Frog-side Q of every run's best design against the scenario's design ({q0 / 1e3:.1f} kN filtered, "
               f"{q0r / 1e3:.1f} kN raw), filtered \\| raw, by seed: " + "; ".join(parts) + ".")
    if kr:
        up = [c[2] for c in kr if c[2] > 0]
        out.append(f" **The raw frog-side peak rises in {len(up)} of {len(kr)} Kriging optima**"
                   + (f" (by {100 * min(up):+.0f} to {100 * max(up):+.0f} %)" if up else "")
                   + f", while their filtered frog-side Q changes by {100 * min(c[1] for c in kr):+.1f} to "
                   f"{100 * max(c[1] for c in kr):+.1f} %: the objective (filtered at 100 Hz) does not see the "
                   "raw peak (section 5 on the lumped rail's contact ringing).")
    ps = [c for c in ch if c[0] == "pso"]
    if ps:
        out.append(f" The PSO-200 optima: raw {100 * min(c[2] for c in ps):+.0f} to {100 * max(c[2] for c in ps):+.0f} %, "
                   f"filtered {100 * min(c[1] for c in ps):+.1f} to {100 * max(c[1] for c in ps):+.1f} %.")
    out.append("\n\n")


def _overheads(rs):
    """Model wall / run wall and model CPU / workers' CPU of the runs (lists). A run whose shared simulations were
    answered from another run's record (``n_replayed``) spent no time on those: its simulation wall and CPU a new
    simulation stand in for all of its simulations (the model ran for every batch)."""
    mw, mc = [], []
    for r in rs:
        if not r.get("model_overhead_s"):
            continue
        n, k = r["n_evaluations"], r.get("n_replayed", 0)
        if k:
            if n - k <= 0:
                continue
            sim_wall = (r["this_session_s"] - r["model_overhead_s"]) / (n - k) * n
            mw.append(r["model_overhead_s"] / (sim_wall + r["model_overhead_s"]))
            if r.get("workers_cpu_s_this_session"):
                mc.append(r["model_overhead_cpu_s"] / (r["workers_cpu_s_this_session"] / (n - k) * n))
            continue
        mw.append(r["model_overhead_s"] / r["wall_time_s"])
        if r.get("model_overhead_cpu_s") and r.get("workers_cpu_s_this_session") and not r.get("resumed"):
            mc.append(r["model_overhead_cpu_s"] / r["workers_cpu_s_this_session"])
    return mw, mc


def _distance_clause(runs, where):
    """", distance of the best from the PSO-1000 optimum ... (largest components: ...)" of history runs, or ""."""
    if "distance_best_to_reference_unit" not in runs[0]:
        return ""
    return (f", distance of the best from the PSO-1000 optimum{where} "
            + ", ".join(f"{r['distance_best_to_reference_unit']:.3f}" for r in runs) + " (largest components: "
            + "; ".join(", ".join(f"h{i + 1} {r['reference_minus_best_unit'][i]:+.2f}" for i in
                                  np.argsort(-np.abs(r["reference_minus_best_unit"]))[:3]) for r in runs) + ")")


def _history_paragraph(out, target):
    """Why the trust region stalls, from bench_kriging_history.py's replay of the capped runs (no simulation)."""
    h = _load(f"kriging_goal/history-{target}-kriging_cap.json")
    if h is None:
        return
    runs, rows = h["runs"], h["by_length"]
    first = [r for r in rows if r["simulations"] > r["simulations_after_restart"]]
    wide_after = [r for r in rows if r["tr_length"] >= 0.4]
    n_wide = sum(r["simulations_after_restart"] for r in wide_after)
    g_wide = sum(r["gain_after_restart_N"] for r in wide_after)
    out.append(
        f"\n\n**Where the {target} runs spend their simulations (`python bench/bench_kriging_history.py`, the trust "
        "region of the five capped runs replayed batch by batch through the optimiser's own update rule; no "
        "simulation).** Side of the trust region: simulations, gain of the best, gain a simulation, unsafe "
        "proposals (all batches | those after the run's first restart): "
        + "; ".join(f"{r['tr_length']:g}: {r['simulations']} sims, {r['gain_N'] / 1e3:.2f} kN, "
                    f"{r['gain_N'] / max(r['simulations'], 1):.0f} N/sim, {r['unsafe']} unsafe | "
                    f"{r['simulations_after_restart']} sims, {r['gain_after_restart_N'] / 1e3:.2f} kN" for r in rows)
        + f". After a restart the sides 0.8 and 0.4 cost {n_wide} simulations and gained "
        f"{g_wide / 1e3:.2f} kN. Restarts per run: " + ", ".join(str(r["tr_restarts"]) for r in runs)
        + "; first restart after " + ", ".join(
            str(next((b["simulations"] for b in r["batches"] if b["restarts"] > 0), "-")) for r in runs)
        + " simulations. Unsafe or failed designs: " + ", ".join(str(r["unsafe_or_failed"]) for r in runs)
        + " per run (" + ", ".join(str(r["unsafe_after_initial"]) for r in runs) + " after the initial design). "
        "The GP with each run's last hyper-parameters, leave-one-out in closed form (Rasmussen & Williams 2006, "
        "Eq. 5.12): RMS error " + ", ".join(f"{r['loo_rmse_all_N'] / 1e3:.1f}" for r in runs)
        + " kN over all observations, " + ", ".join(f"{r['loo_rmse_top10_N']:.0f}" for r in runs)
        + " N at the 10 best designs (their spread " + ", ".join(f"{r['top10_spread_N']:.0f}" for r in runs)
        + " N; fitted noise sd " + ", ".join(f"{r['gp_noise_sd_N']:.0f}" for r in runs) + " N). Length scales "
        "(unit box, h1..): " + "; ".join(" ".join(f"{v:.2g}" for v in r["length_scales"]) for r in runs) + ".")
    if "distance_best_to_reference_unit" in runs[0]:
        out.append(" Distance of each run's best from the PSO-1000 optimum in the unit box: "
                   + ", ".join(f"{r['seed'] if 'seed' in r else k + 2022}: {r['distance_best_to_reference_unit']:.3f}"
                               for k, r in enumerate(runs)) + " (largest components: "
                   + "; ".join(", ".join(f"h{i + 1} {r['reference_minus_best_unit'][i]:+.2f}" for i in
                                         np.argsort(-np.abs(r["reference_minus_best_unit"]))[:3]) for r in runs)
                   + ").")
    vg = h.get("reference_variogram")
    if vg:
        out.append(" **The basin is narrow and steep**: between the PSO-1000 run's designs within 2 % of its best, "
                   "the median |f_i - f_j| by unit-box distance is " + "; ".join(
                       f"{r['distance'][0]:g}-{r['distance'][1]:g}: {r['median_dF_N']:.0f} N" for r in vg)
                   + f", against the goal's margin of 0.5 % ({GOAL_TOL * 1.7e5 / 1e3:.2f} kN at 170 kN): designs a "
                   "few hundredths of the range from the optimum already miss it, and 200 observations spread over "
                   "the box do not resolve a valley that narrow (the GP predicts it too high: the bias below).")
    oth = h.get("ties_other") or []
    out.append(
        " **Proposals on a face of the order constraints** (two neighbours exactly `min_step` = 0.01 mm apart): "
        + ", ".join(f"{100 * r['share_with_a_tie_after_initial']:.0f} %" for r in runs)
        + " of each run's proposals after the initial design (" + ", ".join(
            f"{r['ties_per_design_after_initial']:.1f}" for r in runs) + " ties a design; ties in the run's best "
        "design: " + ", ".join(str(r["best_design_ties"]) for r in runs) + ")"
        + ("" if not oth else "; the PSO's proposals after its first swarm: " + ", ".join(
            f"{100 * r['share_with_a_tie']:.0f} % ({r['algorithm']} seed {r['seed']}, {r['n']} proposals)"
            for r in oth))
        + ". The trust region's box samples are projected onto the order constraints (`DesignSpace.repair`), "
        "and the Euclidean projection maps every sample that violates an order onto the face where the "
        "neighbours are equal (+ `min_step`): the candidates, and with them the proposals, pile up on those faces, "
        "and a best design on a chain of k ties is left in order by only 1/k! of the box around it. This "
        "qualifies the global-EI diagnosis below (\"not the constraint handling\"): every candidate is feasible, "
        "but the projection decides where they lie. Tried against it: `optimize.tr_sampling = \"uniform\"` "
        "(candidates uniform over the trust region's feasible part by rejection, a quarter still projected) and "
        "`optimize.kriging_space = \"increments\"` (the GP and the candidates in the increment variables of the "
        "order constraints, nothing projected; section 4), in the rows above.")
    hu = _load(f"kriging_goal/history-{target}-kriging_cap_uniform.json")
    if hu is not None and hu["runs"]:
        ru = hu["runs"]
        out.append(" With uniform candidates (seeds " + ", ".join(str(r["seed"]) for r in ru) + "): "
                   + ", ".join(f"{100 * r['share_with_a_tie_after_initial']:.0f} %" for r in ru)
                   + " of the proposals with a tie (EI still picks the projected quarter's candidates often), ties "
                   "in the best design " + ", ".join(str(r["best_design_ties"]) for r in ru)
                   + _distance_clause(ru, "") + "; final length scales " + "; ".join(
                       " ".join(f"{v:.2g}" for v in r["length_scales"]) for r in ru) + ".")
    hi = _load(f"kriging_goal/history-{target}-kriging_cap_inc.json")
    if hi is not None and hi["runs"]:
        ri = hi["runs"]
        out.append(" With increment variables (seeds " + ", ".join(str(r["seed"]) for r in ri) + "): "
                   + ", ".join(f"{100 * r['share_with_a_tie_after_initial']:.0f} %" for r in ri)
                   + " of the proposals with a tie, ties in the best design "
                   + ", ".join(str(r["best_design_ties"]) for r in ri)
                   + _distance_clause(ri, " (design unit box)") + "; final length scales in the increment coordinates (v_0 the lowest value, then the "
                   "increments beyond `min_step`, in units of the span of the shifted bounds) " + "; ".join(
                       " ".join(f"{v:.2g}" for v in r["length_scales"]) for r in ri)
                   + "; leave-one-out RMS error at the 10 best designs " + ", ".join(
                       f"{r['loo_rmse_top10_N']:.0f}" for r in ri) + " N (their spread " + ", ".join(
                       f"{r['top10_spread_N']:.0f}" for r in ri) + " N).")
    hm = _load(f"kriging_goal/history-{target}-kriging_cap_mixed.json")
    if hm is not None and hm["runs"]:
        rm = hm["runs"]
        out.append(" With the GP in the unit box and the candidates in the increments (`optimize.kriging_space = "
                   "\"mixed\"`; seeds " + ", ".join(str(r["seed"]) for r in rm) + "): "
                   + ", ".join(f"{100 * r['share_with_a_tie_after_initial']:.0f} %" for r in rm)
                   + " of the proposals with a tie, ties in the best design "
                   + ", ".join(str(r["best_design_ties"]) for r in rm) + ", restarts "
                   + ", ".join(str(r["tr_restarts"]) for r in rm)
                   + _distance_clause(rm, "") + "; final length scales (unit box, h1..) " + "; ".join(
                       " ".join(f"{v:.2g}" for v in r["length_scales"]) for r in rm)
                   + "; leave-one-out RMS error at the 10 best designs " + ", ".join(
                       f"{r['loo_rmse_top10_N']:.0f}" for r in rm) + " N (their spread " + ", ".join(
                       f"{r['top10_spread_N']:.0f}" for r in rm) + " N).")
    out.append("\n\n")


def _basins_paragraph(out, target, ref):
    """Where the large step of the wing lifts is in every run's best design (bench_kriging_basins.py)."""
    b = _load(f"kriging_goal/basins-{target}.json")
    if b is None or ref is None:
        return
    thr = ref[0] * (1 + GOAL_TOL)
    k = b["variable"]
    runs = [r for r in b["runs"] if r.get("variant")]
    by = defaultdict(list)
    for r in runs:
        by[r["variant"]].append(r)
    cells = []
    for v in GOAL_VARIANTS:
        rs = sorted(by.get(v, []), key=lambda r: r["seed"])
        if rs:
            cells.append(f"{GOAL_NAMES[v]}: " + ", ".join(
                f"{r['seed']} h{r['best_step_at']} {r['best_N'] / 1e3:.3f}" for r in rs))
    met = [r for r in runs if r["best_N"] <= thr]
    at_k = [r for r in runs if r["best_step_at"] == k]
    later = [c["best_N"] for r in runs for j, c in r["by_step"].items() if int(j) > k and c["best_N"] is not None]
    rf = b.get("reference")
    out.append(
        f"\n\n**Two kinds of optima: where the lifts' large step is (`python bench/bench_kriging_basins.py`, no "
        "simulation).** The good wing designs rise from about 3.5 mm to about 4.8 mm in one large increment among "
        f"h{k}..h{len(ref and rf['best_design_m'] or [])}; sorted by where it is (the largest |h_j - h_(j-1)|, "
        f"j >= {k}): "
        + ("" if rf is None else
           "the PSO-1000 run: " + ", ".join(f"step at h{j}: {c['n']} designs, best "
                                            + ("-" if c["best_N"] is None else f"{c['best_N'] / 1e3:.3f} kN")
                                            for j, c in rf["by_step"].items())
           + f" (its optimum: h{rf['best_step_at']}). ")
        + f"The {len(runs)} finished 200-simulation runs, step of the best design and best [kN] by seed: "
        + "; ".join(cells)
        + f". {len(met)} runs meet the goal (f <= {thr / 1e3:.3f} kN): "
        + ", ".join(f"{GOAL_NAMES[r['variant']]} {r['seed']} (h{r['best_step_at']})" for r in met)
        + f". The best design with the step later than h{k}, over all these runs: {min(later) / 1e3:.3f} kN "
        f"({min(later) - thr:+.0f} N from the goal's threshold). {len(at_k)} of {len(runs)} runs end with the step "
        f"at h{k}; their median best {np.median([r['best_N'] for r in at_k]) / 1e3:.3f} kN, "
        f"{sum(r['best_N'] <= thr for r in at_k)} of them within the goal; of the other "
        f"{len(runs) - len(at_k)}, {sum(r['best_N'] <= thr for r in runs if r['best_step_at'] != k)} within it. "
        f"So the goal practically needs the step at h{k} (h{k} raised close to h{k + 1}, as in the PSO-1000 "
        "optimum) and a refinement there: the basin with h7 down bottoms out at the threshold, and being in the "
        "right basin is not enough either.")


def goal_section(out):
    folder = RES / "kriging_goal"
    out.append("## 3a. The surrogate's goal on the current model (issue 11, item 5)\n\n")
    out.append(
        "Goal of the issue: the surrogate reaches the PSO-1000 optimum's objective within 0.5 % in at most 200 "
        "simulations (median over the seeds), with the surrogate's overhead (fit + infill) at most 10 % of the "
        "simulation time of the same run. Runs: `python bench/bench_kriging_goal.py` (seeds 2022 + k, each run "
        "starting from the scenario's design, batches of 4 on 2 workers, the shared 2-core machine at `nice -n 5`); "
        "this section: `python bench/make_algorithms_doc.py`. Reference: the PSO-1000 run of "
        "`bench/reproduce_paper.py` (N = 10, T = 100, seed 2022, reflect walls) on the same model; its best is the "
        "best of one seed, so the goal is measured against one PSO run, not a PSO median.\n\n")
    runs = defaultdict(lambda: defaultdict(list))
    for p in sorted(folder.glob("*-*-*-*.json")) if folder.is_dir() else []:
        r = json.loads(p.read_text())
        runs[r["target"]][r.get("label", r["algorithm"])].append(r)
    init = _load("kriging_goal/initial.json")
    for target in ("wing", "nose"):
        ref = _goal_reference(target)
        out.append(f"### {target} problem\n\n")
        if ref is None:
            out.append("No PSO-1000 reference.\n\n")
        else:
            f_ref, curve, n, fin, lab, note = ref
            thr = f_ref * (1 + GOAL_TOL)
            out.append(f"Reference: {lab}, {n} simulations{note}: best "
                       f"f = {f_ref / 1e3:.3f} kN (initial design {curve[0] / 1e3:.3f} kN); goal f <= "
                       f"{thr / 1e3:.3f} kN. The same PSO run had {_at({'best_vs_simulations_N': curve}, 100) / 1e3:.3f} kN "
                       f"after 100 and {_at({'best_vs_simulations_N': curve}, 200) / 1e3:.3f} kN after 200 "
                       "simulations (with the inertia schedule of its own T).")
            if not fin:
                out.append(" A reference short of 1000 simulations only bounds the PSO-1000 optimum from above: a "
                           "run that misses this goal misses the true one too; one that meets it may not.")
            for other in _goal_references(target):
                if other[0] != f_ref:
                    out.append(f" Also run: {other[4]}, {other[2]} simulations{other[5]}: best "
                               f"{other[0] / 1e3:.3f} kN.")
            out.append("\n\n")
        by = runs.get(target, {})
        if not by:
            out.append(f"Not run: `python bench/bench_kriging_goal.py --targets {target}`.\n\n")
            continue
        out.append("| variant | seeds | best f at 100 [kN]: median (min - max) | best f at 200 [kN]: median "
                   "(min - max) | median gap to the reference at 200 | seeds within 0.5 % at 200 | "
                   "failed / unsafe | model wall / run wall | model CPU / workers' CPU | load |\n"
                   "|---|---|---|---|---|---|---|---|---|---|\n")
        for v in GOAL_VARIANTS:
            rs = by.get(v)
            if not rs:
                out.append(f"| {GOAL_NAMES[v]} | not run | | | | | | | | |\n")
                continue
            b100 = np.array([_at(r, 100) for r in rs]) / 1e3
            b200 = np.array([_at(r, 200) for r in rs]) / 1e3
            gap = within = ""
            if ref is not None:
                gap = f"{100 * (np.median(b200) * 1e3 / ref[0] - 1):+.2f} %"
                within = f"{int(np.sum(b200 * 1e3 <= ref[0] * (1 + GOAL_TOL)))} of {len(rs)}"
            mw, mc = _overheads(rs)
            loads = [x for r in rs for x in (r.get("load_average_start_end") or [])]
            out.append(f"| {GOAL_NAMES[v]} | {len(rs)} | {np.median(b100):.3f} ({b100.min():.3f} - {b100.max():.3f}) "
                       f"| {np.median(b200):.3f} ({b200.min():.3f} - {b200.max():.3f}) | {gap} | {within} | "
                       f"{sum(r['n_failed'] for r in rs)} / {sum(r['n_infeasible'] for r in rs)} | "
                       + (f"{100 * np.median(mw):.1f} % ({100 * min(mw):.1f}-{100 * max(mw):.1f})" if mw else "")
                       + " | " + (f"{100 * np.median(mc):.1f} %" if mc else "")
                       + " | " + (f"{min(loads):.0f}-{max(loads):.0f}" if loads else "") + " |\n")
        if ref is not None:
            for v in GOAL_VARIANTS:
                rs = by.get(v)
                if rs:
                    med = float(np.median([_at(r, 200) for r in rs]))
                    out.append(f"\n\n**{GOAL_NAMES[v]}{' (for comparison)' if v == 'pso' else ''}: goal {'met' if med <= ref[0] * (1 + GOAL_TOL) else 'NOT met'}** "
                               f"(median best after 200 simulations {med / 1e3:.3f} kN against {ref[0] * (1 + GOAL_TOL) / 1e3:.3f} kN"
                               f"; {len(rs)} seed{'s' if len(rs) > 1 else ''} of the 5 asked"
                               + ((": not the issue's protocol" + (", no spread" if len(rs) < 2 else "")) if len(rs) < 5 else "")
                               + ("" if ref[3] else "; against a reference short of 1000 simulations, an upper bound "
                                  "of the PSO-1000 optimum") + ").")
            for base, capped in GOAL_PAIRS:
                b0 = {r["seed"]: _at(r, 200) for r in by.get(base, [])}
                b1 = {r["seed"]: _at(r, 200) for r in by.get(capped, [])}
                both = sorted(set(b0) & set(b1))
                if both:
                    d = [(b1[k] - b0[k]) / 1e3 for k in both]
                    out.append(f"\n\n{GOAL_NAMES[capped]} against {GOAL_NAMES[base]}, paired by seed (same seed, "
                               "same initial design), best after 200 simulations: "
                               + ", ".join(f"{k} {x:+.2f} kN" for k, x in zip(both, d))
                               + f" (lower in {sum(x < 0 for x in d)}, higher in {sum(x > 0 for x in d)} of "
                               f"{len(d)}; median {np.median(d):+.2f} kN).")
            kr = [r for v in GOAL_KRIGING for r in by.get(v, [])]
            mw, mc = _overheads(kr)
            if mw:
                worst = max(mw + mc)
                out.append(f" Overhead (fit + infill): the model's wall time against the run's wall time (the workers "
                           f"wait while the model runs) at most {100 * max(mw):.1f} %, its CPU time against the "
                           f"workers' CPU time at most {100 * max(mc):.1f} %" if mc else "")
                out.append(f": {'within' if worst <= 0.10 else 'ABOVE'} the issue's 10 %.\n")
        _history_paragraph(out, target)
        _basins_paragraph(out, target, ref)
        path = _goal_plot(target, by, ref)
        out.append(f"\n![best objective against simulations, {target}](img/{path.name})\n\n")
        if init is not None:
            rows = []
            for v in GOAL_VARIANTS:
                rs = [r for r in by.get(v, []) if r.get("best_metrics_raw")]
                if not rs:
                    continue
                rs = sorted(rs, key=lambda r: r["best_objective_N"])
                rows.append((v, rs[len(rs) // 2]))
            if rows:
                out.append("Metrics of the best design of the median seed of each variant (the worse of the middle two "
                           "for an even number of seeds; simulated again, "
                           "filtered at the scenario's 100 Hz | raw), against the scenario's design:\n\n"
                           "| metric | initial | " + " | ".join(f"{GOAL_NAMES[v]}, seed {r['seed']}" for v, r in rows)
                           + " |\n|---|---|" + "---|" * len(rows) + "\n")
                for key, lab, sc, unit in GOAL_KEYS:
                    a, ar = init["metrics"].get(key), init["metrics_raw"].get(key)
                    cells = [f"{a * sc:.3g} \\| {ar * sc:.3g}"]
                    for v, r in rows:
                        b, br = r["best_metrics_resimulated"].get(key), r["best_metrics_raw"].get(key)
                        cells.append(f"{b * sc:.3g} ({100 * (b / a - 1):+.1f} %) \\| {br * sc:.3g} "
                                     f"({100 * (br / ar - 1):+.1f} %)")
                    out.append(f"| {lab} [{unit}] | " + " | ".join(cells) + " |\n")
                out.append("\n")
            _frog_q_of_every_optimum(out, by, init)
        diag = _load(f"kriging_goal/diagnosis-{target}.json")
        if diag is not None and len(diag["fits"]) >= 2:
            a, b = diag["fits"][0], diag["fits"][1]
            out.append(
                f"**Why the global-EI run misses the goal (`python bench/bench_kriging_diagnose.py`, no simulation).** The GP of "
                f"the global-EI run, refitted to its {diag['n_observations']} observations, predicts the "
                f"objective at the {diag['basin_points']} designs of the PSO-1000 run within 0.4 % of its optimum "
                f"{a['bias_in_basin_N'] / 1e3:+.2f} kN too high with a standard deviation of "
                f"{a['sd_in_basin_N'] / 1e3:.2f} kN (median z = {a['z_in_basin']:+.1f}): the model is "
                "confidently wrong there. Its length scales in the unit box are "
                + ", ".join(f"{v:.2g}" for v in a["length_scales"])
                + f" (h1..h{len(a['length_scales'])}): the fit declares the variables with length scales near "
                "the upper bound 100 irrelevant, while the PSO optimum differs from the Kriging's best by "
                + ", ".join(f"{v:+.2f}" for v in diag.get("reference_minus_kriging_best_unit", []))
                + " of the range (h1..h9); the run's nearest observation is "
                f"{diag['nearest_observation_to_reference_optimum']:.3f} of the range from the PSO optimum. The "
                f"expected improvement in that basin is {a['ei_in_basin_median_N']:.1f} N (median; max "
                f"{a['ei_in_basin_max_N']:.1f} N) against {a['ei_candidates_max_N']:.1f} N for the best of the "
                "optimiser's own candidates, so the search never goes there: a model (hyper-parameter) problem, not "
                "one of the candidate search, the batch size or the constraint handling (every candidate is "
                "feasible by projection). Bounding the length scales above by 2, as TuRBO does (Eriksson et al. "
                f"2019), on the same data: length scales " + ", ".join(f"{v:.2g}" for v in b["length_scales"])
                + f", bias {b['bias_in_basin_N'] / 1e3:+.2f} kN, sd {b['sd_in_basin_N'] / 1e3:.2f} kN, EI in the "
                f"basin {b['ei_in_basin_median_N']:.1f} N (median; max {b['ei_in_basin_max_N']:.1f} N) against "
                f"{b['ei_candidates_max_N']:.1f} N for the best candidate: the basin would then be worth a batch. "
                + ("That bound is `optimize.length_scale_max = 2` (default 100, the bound before the key); measured "
                   "on the real problem in the rows \"length scales <= 2\" above."
                   if any(v in by for v in ("kriging_cap", "kriging_global_cap")) else
                   "That bound is the next change to measure (it was found after the runs above; not measured on "
                   "the real problem, so not made the default).")
                + ("" if not diag.get("transforms") else " Output transforms do not remove the bias on the same data ("
                   + ", ".join(f"{t['transform']}: {t['bias_in_basin_N'] / 1e3:+.2f} kN" for t in diag["transforms"])
                   + ").") + "\n\n")


SENS_TRACKS = ("lumped", "flexible")
SENS_DESIGNS = ("initial", "optimised", "rerun")
SENS_OUTPUTS = (("objective", "objective f (Eq. 13, filtered)"), ("frog_vertical_max_raw", "raw frog-side peak Q"))


def _out_value(run, output):
    if run["status"] != "ok":
        return np.nan
    if output == "objective":
        return float(run["objective"])
    v = run["metrics"].get("frog_vertical_max_N_raw")
    return np.nan if v is None else float(v)


def _kn(v, nd=1):
    return "" if v is None else f"{v / 1e3:.{nd}f}"


def sensitivity_section(out):
    from frogmbs.model.rails import rail_parameters, rails_with_pad
    from frogmbs.optimize.problem import assess

    lo, hi, ref = rails_with_pad(40e6).stock, rails_with_pad(300e6).stock, rail_parameters().stock
    folder = RES / "sensitivity"
    docs = {}
    for t in SENS_TRACKS:
        for d in SENS_DESIGNS:
            p = folder / f"{t}_{d}.json"
            if p.is_file():
                docs[(t, d)] = json.loads(p.read_text())
    out.append("## 5. Sensitivity of the optimum (issue 11, item 6)\n\n")
    out.append(
        "How robust is the optimised wing design to the conditions it was optimised for (80 km/h, friction 0.3, a "
        "centred vehicle, new wheels, Zhai's 65 MN/m pads)? Morris screening (Morris 1991; the absolute mean mu* "
        "of Campolongo, Cariboni & Saltelli 2007) of the objective f (Eq. 13 with the scenario's weights, at the "
        "scenario's force filter) and of the raw frog-side peak wheel load (`force_filter` 0; both from the same "
        "run: the simulator computes the raw metrics beside the filtered ones) for the scenario's initial and the "
        "optimised wing design:\n\n"
        "```\nfrogmbs sensitivity scenarios/no12_main_facing.toml --design initial|optimization.json|MM,... "
        "--trajectories R [--set track.model=flexible] [--workers W | --scheduler ADDR]\n"
        "python bench/bench_sensitivity.py && python bench/make_algorithms_doc.py     # this section\n```\n\n"
        "API: `frogmbs.analysis.sensitivity.run_sensitivity` (the study; the factors in `default_factors`), "
        "`frogmbs.analysis.morris` (the method, pure numpy). The simulations go through the optimiser's executors "
        "(`frogmbs.optimize.runner.BatchEvaluator`: serial, process pool or Dask, a failed or crashed run recorded "
        "with its reason), a checkpoint is written after every trajectory and `--resume` continues it.\n\n"
        "**Method.** p = 4 levels, step Delta = p / (2 (p - 1)) = 2/3 of the range; r trajectories of k + 1 = 6 "
        "points, each moving one factor at a time: r x 6 simulations. The elementary effect of a factor is the "
        "change of the output over its whole range if the output were linear in it (kN per range); mu* is the "
        "mean of its absolute values (importance), sigma their standard deviation (non-linearity or interaction "
        "with the other factors), mu the signed mean (the direction: mu = mu* when every effect has the same "
        "sign). The interval is a bootstrap 95 % interval of mu* over the r effects. With r = 10 the indices "
        "rank the factors; their values carry the bootstrap's uncertainty (10 effects per factor).\n\n"
        "**The factors and their ranges** (uniform on the levels; the pad on a log scale):\n\n"
        "| factor | scenario key | range | why |\n|---|---|---|---|\n"
        "| speed | `run.speed` | 60-100 km/h (0.75-1.25 x 80) | the main route of a No. 12 turnout is run at line "
        "speed; the paper's B-type metro at 80 km/h, metro lines are built for up to 100 km/h |\n"
        "| friction | `run.friction` | 0.2-0.5 | wet rail 0.2 to clean dry rail 0.5; field values on dry rail "
        "0.23-0.35 (Chollet, DynoTRAIN, Dynamics of Vehicles on Roads and Tracks, 2017, ch. 45) |\n"
        "| lateral offset | `run.initial_lateral` | -3..+3 mm (+ towards the frog side) | the vehicle's start position; inside the free play "
        "of an S1002 wheelset on 1435 mm gauge with 1360 mm back-to-back (1435 - 1360 - 2 x 32.5 = 10 mm, +/-5 mm) |\n"
        "| hollow wear | `track.wheel_hollow_depth` | 0-2 mm | new to moderately hollow-worn wheels (the AAR "
        "condemns freight wheels at 4.8 mm); the runs below used the assumed cos^2 band 70 mm wide (`frogmbs.geometry.wear`; "
        "since a2f7523 the default shape is the hollow formed by the rail head, `track.wheel_hollow_shape = \"rail\"`, "
        "the cos^2 band is `\"cos2\"`; docs/contact.md) |\n"
        "| pad stiffness | `track.pad_stiffness` | 40-300 MN/m, log | soft high-speed-line pads 40-60 MN/m, Zhai, "
        "Wang & Lin 2004's 65 MN/m (the model's default), EPDM 85, TPE 139 and EVA 304 MN/m (Othman et al., "
        "J. Meas. Eng. 2022, static FE stiffness at 20 deg C) |\n\n"
        "**Which track model.** The optimum was found on the lumped track (the paper's equivalent rail mass under "
        "each wheel, objective at 100 Hz), so that is the model its sensitivity belongs to. The lumped track has no "
        "pad of its own: its rail mass, support stiffness and roll stiffness are derived from pad, ballast and "
        "subgrade in series (`frogmbs.model.rails`), and the study re-derives them from the sampled pad "
        "(`rails_with_pad`; at 65 MN/m the scenario's rails bit for bit). Between 40 and 300 MN/m that moves the "
        f"stock side's support stiffness from {lo.k_vertical / 1e6:.0f} to {hi.k_vertical / 1e6:.0f} MN/m "
        f"({ref.k_vertical / 1e6:.0f} at 65) and its equivalent vertical rail mass from {lo.mass_vertical:.0f} to "
        f"{hi.mass_vertical:.0f} kg ({ref.mass_vertical:.0f}). On the flexible "
        "track (`track.model = \"flexible\"`, discretely supported rails over the frog, objective at 2 kHz, "
        "0.1 ms steps) the pad is the spring between rail and sleeper, as `track.pad_stiffness` says (and the "
        "equivalent rail masses into which its panel blends towards plain track get the sampled pad too); the "
        "study runs on both.\n\n"
        "**The raw peak on the lumped track** carries the lumped rail's contact ringing (300-400 Hz, a model "
        "artefact; docs/dynamics.md section 11), which is why the optimiser's objective is filtered at 100 Hz "
        "there; its sensitivities are those of the ringing as much as of the impact. The flexible track's raw "
        "peak is the one with a physical meaning (P1, docs/dynamics.md section 6).\n\n")
    if not docs:
        out.append("Not run yet: `python bench/bench_sensitivity.py`.\n\n")
        return
    names = None
    for t in SENS_TRACKS:
        got = {d: docs[(t, d)] for d in SENS_DESIGNS if (t, d) in docs}
        if not got:
            out.append(f"### {t} track\n\nNot run: `python bench/bench_sensitivity.py --tracks {t}`.\n\n")
            continue
        first = next(iter(got.values()))
        names = [f["name"] for f in first["factors"]]
        out.append(f"### {t} track\n\n")
        for d, doc in got.items():
            b = doc.get("bench", {})
            la = b.get("load_average")
            ys = {o: np.array([np.nan if r["status"] != "ok" else (r["objective"] if o == "objective" else
                               (r["metrics"].get("frog_vertical_max_N_raw") or np.nan)) for r in doc["runs"]],
                              dtype=float) for o, _ in SENS_OUTPUTS}
            dm = ", ".join(f"{v * 1e3:.2f}" for v in doc["design"]["design_m"])
            lim = doc["inputs"]["values"]["limits"]
            w = doc["inputs"]["settings"]["weights"]
            ok = [r for r in doc["runs"] if r["status"] == "ok"]
            unsafe = [r for r in ok if not assess(r["metrics"], w, lim["derailment_coefficient"],
                                                  lim["wheel_load_reduction"],
                                                  lim["wheel_field_edge_distance_min"]).feasible]
            why = defaultdict(int)
            for r in unsafe:
                m = r["metrics"]
                why["Y/Q" if m["derailment_coefficient_max"] >= lim["derailment_coefficient"] else
                    "dQ/Q" if m["wheel_load_reduction_max"] >= lim["wheel_load_reduction"] else "field edge"] += 1
            nom = doc.get("nominal")
            nom_txt = (f"at the scenario's own conditions f = {nom['objective'] / 1e3:.2f} kN, raw frog-side Q "
                       f"{nom['frog_vertical_max_N_raw'] / 1e3:.1f} kN; " if nom and nom["status"] == "ok" else "")
            out.append(f"- **{d}** design [mm] {dm} ({doc['design'].get('source', doc['design']['label'])}): "
                       + nom_txt +
                       f"r = {doc['trajectories']}, {doc['n_runs']} simulations, {doc['n_failed']} failed, "
                       f"{len(unsafe)} unsafe (the optimiser's limits: filtered Y/Q, dQ/Q, wheel field edge"
                       + (": " + ", ".join(f"{v} {k}" for k, v in why.items()) if why else "")
                       + f"); f {np.nanmin(ys['objective']) / 1e3:.1f}"
                       f"-{np.nanmax(ys['objective']) / 1e3:.1f} kN (median "
                       f"{np.nanmedian(ys['objective']) / 1e3:.1f}), raw frog-side Q "
                       f"{np.nanmin(ys['frog_vertical_max_raw']) / 1e3:.1f}-"
                       f"{np.nanmax(ys['frog_vertical_max_raw']) / 1e3:.1f} kN (median "
                       f"{np.nanmedian(ys['frog_vertical_max_raw']) / 1e3:.1f}) over the sample; "
                       f"{doc['cpu_time_s']:.0f} s CPU in the simulations, {doc['wall_time_s']:.0f} s wall"
                       + (f" (load {la[0]:.1f})" if la else "") + f"; commit {str(doc['inputs'].get('commit'))[:7]}."
                       "\n")
        out.append("\n| factor | design | f: mu* [kN] | 95 % CI | sigma | mu | raw Q: mu* [kN] | 95 % CI | sigma | mu |"
                   "\n|---|---|---|---|---|---|---|---|---|---|\n")
        for name in names:
            for d, doc in got.items():
                cells = []
                for o, _ in SENS_OUTPUTS:
                    ix = doc["indices"][o][name]
                    ci = ix["mu_star_ci95"]
                    cells += [_kn(ix["mu_star"]), f"{_kn(ci[0])}-{_kn(ci[1])}" if ci[0] is not None else "",
                              _kn(ix["sigma"]), "" if ix["mu"] is None else f"{ix['mu'] / 1e3:+.1f}"]
                out.append(f"| {name.replace('_', ' ')} | {d} | " + " | ".join(cells) + " |\n")
        for d, doc in got.items():
            parts = []
            for o, label in SENS_OUTPUTS:
                ix = doc["indices"][o]
                order = sorted(names, key=lambda n: -(ix[n]["mu_star"] or 0.0))
                parts.append(f"{label}: " + " > ".join(n.replace("_", " ") for n in order))
            both = []
            for o, label in SENS_OUTPUTS:
                ix = doc["indices"][o]
                v = [n.replace("_", " ") for n in names if ix[n]["mu_star"] and abs(ix[n]["mu"]) < 0.5 * ix[n]["mu_star"]]
                if v:
                    both.append(f"{label}: {', '.join(v)}")
            out.append(f"\nRanking by mu*, {d} design: " + "; ".join(parts) + "."
                       + (" Effects of both signs (|mu| < mu*/2: the output rises on both sides of some level, "
                          "or the sign depends on the other factors): " + "; ".join(both) + "." if both else "")
                       + "\n")
        a = got.get("initial")
        for d, b in got.items():
            if d == "initial" or a is None:
                continue
            same = all(a[k] == b[k] for k in ("factors", "trajectories", "levels", "seed"))
            if same:  # the same seed: the same sample points, a paired comparison
                txt = []
                for o, label in SENS_OUTPUTS:
                    ya = np.array([_out_value(r, o) for r in a["runs"]])
                    yb = np.array([_out_value(r, o) for r in b["runs"]])
                    ok = np.isfinite(ya) & np.isfinite(yb)
                    diff = (yb - ya)[ok]
                    txt.append(f"{label} lower at {int(np.sum(diff < 0))} of {int(ok.sum())} (median difference "
                               f"{np.median(diff) / 1e3:+.1f} kN, {100 * np.median(diff / ya[ok]):+.1f} %)")
                out.append(f"\nPaired over the same {len(a['runs'])} sample points, the {d} design against the "
                           "initial one: " + "; ".join(txt) + ".\n")
            rat = []
            for o, label in SENS_OUTPUTS:
                r = [f"{n.replace('_', ' ')} {b['indices'][o][n]['mu_star'] / a['indices'][o][n]['mu_star']:.2f}"
                     for n in names if a["indices"][o][n]["mu_star"]]
                rat.append(f"{label}: " + ", ".join(r))
            out.append(f"\nmu* of the {d} design / mu* of the initial design: " + "; ".join(rat) + ".\n")
        from frogmbs.plots import plot_morris

        IMG.mkdir(parents=True, exist_ok=True)
        path = plot_morris(got, IMG / f"sensitivity_{t}", outputs=tuple(o for o, _ in SENS_OUTPUTS),
                           title=f"Morris screening, {t} track, No. 12 main facing: "
                                 + ", ".join(f"{d} ({('filled circles', 'open squares', 'open triangles', 'open diamonds')[i]})"
                                             for i, d in enumerate(got)) + " wing design")[0]
        out.append(f"\n![Morris mu* against sigma, {t} track](img/{path.name})\n\n")
    out.append(SENS_FINDINGS)
    out.append(SENS_NOTES)


SENS_FINDINGS = """**What the screening shows** (r = 10, so rankings, not converged values):

- **The conditions matter more than the optimisation.** Over the sample the filtered objective of the initial
  design spans 174-215 kN on the lumped track (nominal 178.4 kN) and 182-290 kN on the flexible track (nominal
  194.6 kN): up to +20 % and +49 %, against the 2-3 % that the wing optimisation gains at the nominal conditions
  (docs/reproduction.md). A frog optimised at one speed, friction, offset, new wheel and pad is optimised for that
  case only; a robust objective over several load cases (issue 10: `[[optimize.cases]]`,
  scenarios/no12_robust.toml, docs/robust.md, landed after these runs) is the answer, not a finer optimum.
- **Lumped track (the optimiser's model): hollow wear and lateral offset dominate**, for f (mu* 17.5 and 16.1 kN
  per range) and for the raw peak (121 and 102 kN), then speed, pad stiffness and friction. Wear always raises f
  (mu = mu*): the false flange of the hollow-worn wheel keeps the load on the wing longer and the nose takes it
  later and lower (docs/contact.md). The lateral offset's mu is near 0 with sigma above mu* because its effect
  changes sign, not through the other factors: moving from -3 to +1 mm lowers f (effects -10 to -20 kN per
  range), from -1 to +3 mm raises it (+10 to +22 kN); f is lowest near the centred start and 3 mm to either side
  costs (the flexible track: the same, -5 to -36 and +15 to +62 kN).
- **Flexible track: speed dominates** (mu* 42 kN on f, 33 kN on the raw peak), then offset, wear and pad, as one
  expects from an impact (P1 grows with speed through the dip's vertical velocity, Jenkins et al. 1974). The pad
  matters more here than on the lumped track (12.6 against 4.5 kN on f): on the flexible track it is the spring
  under the rail at the impact, on the lumped track only one of three springs in series. 24 of the 60 runs (16 of
  the 20 at 100 km/h) exceed the paper's wheel-load reduction limit 0.6, measured at the flexible track's 2 kHz
  filter (the impact included, where the lumped track's 100 Hz removes it); at 60 km/h none does.
- **Friction is the least important factor** on both tracks (mu* 2-6 kN on f, 3-17 kN raw): it enters only
  through the creep forces' saturation, the peak forces are normal loads.
- **The Table 3 optimum is no optimum of the current model.** It was found with Hertz contact on the paper's
  two-head nose, before issue 8's whole wheel and machined nose: at the nominal conditions it scores 179.3 kN
  against the initial design's 178.4 kN on the lumped track (raw frog-side Q 158 against 115 kN) and 198.3 against
  194.6 kN on the flexible track. Over the same 60 sample points it has the lower f at 17 of 60 (lumped; raw
  peak 2 of 60) and 30 of 60 (flexible; raw 26 of 60). Its raw peak is more sensitive to wear and pad on the lumped
  track (mu* x 1.4 and x 2.1) and much less to the offset (x 0.2); on the flexible track it is less sensitive to
  speed (x 0.58 on f) and more to wear (x 1.28).
- **The current optimum ("rerun", lumped track only) keeps its gain only at the conditions it was optimised
  for.** At them it scores 173.3 kN, -2.85 % against the initial design; over the same 60 sample points its f is
  lower at 27 of 60 only (median difference +0.6 kN, +0.3 %) and its raw frog-side Q at 19 of 60 (median +25 kN,
  +15 %). Its f is less sensitive to speed (mu* x 0.53) and offset (x 0.85), more to the pad (x 1.9); its raw
  peak much more to the pad (mu* 190 kN, x 4.2) and to speed (x 1.7). The optimiser found a design that fits the
  nominal case, not a more robust one: issue 10's load cases are the way to the latter. (Taken from the
  reproduction's checkpoint after 890 of its 1000 simulations, at 12:00 UTC; the finished run's best, at 12:11
  UTC, scores 173.344 kN against this design's 173.345 kN and lies within 0.001 mm of it at every key section, so
  the screening stands for the final optimum. The flexible track was not screened for it: 45 min of wall time on
  the loaded machine.)
- **Raw and filtered tell different stories on the lumped track** (the raw peak's mu* are 6-10 times the
  filtered objective's, and the Table 3 design is worse raw at 58 of 60 points, not filtered); on the flexible
  track raw and 2 kHz values agree (the filter passes the impact), as docs/dynamics.md section 6 explains.

**Which code.** The studies ran on main as of 5d87451-e3d8832 (10:46-12:12 UTC, the commit of each in its JSON;
the flexible nominal runs at e3d8832). Lumped: the shipped default run is bit-equal on every commit since
(85541.64 N filtered, 114902.93 N raw frog-side Q at 0256e0b), but two later changes touch these factors: the
default hollow-wear shape (a2f7523, above; the hollow-wear rows are those of the cos^2 band) and the flexible track
(4b2303a's static correction, 925654c: the nominal flexible run's f is 194.18 kN at 0256e0b against 194.60 kN in
the table, -0.2 %). In between, at 4f35812 (issue 12), the flexible main-route run was broken (stock-side lateral
force 98.3 kN instead of 5.2 kN, derailment coefficient 2.66, wheel-load reduction 1.0; lumped bit-equal); that is
gone at 0256e0b (5.2 kN, 0.160), and no study here ran on it. `python bench/bench_sensitivity.py` re-runs all of
this on the current code (delete `bench/results/sensitivity/*.json` first; about 14 min of CPU).

"""

SENS_NOTES = """**Why not SALib.** Morris's sampling and indices are about 100 lines of numpy (`frogmbs/analysis/morris.py`);
SALib (1.6.0, installs from PyPI) would add pandas and multiprocess to the dependencies for them. It was used to
check ours instead: on the same trajectories of Sobol's g-function SALib's `morris.analyze` gives mu, mu* and sigma
equal to ours within 1e-16 (`tests/test_sensitivity.py::test_agrees_with_salib`, skipped where SALib is not
installed; it is not in CI). The other tests: a linear model's effects are its coefficients exactly (sigma 0), the
g-function's factors rank by their a_i, failures drop only their own effects, an interrupted study resumes bit for
bit, a dying worker costs one run, and the study's run at the scenario's nominal values equals `study.simulate`
bit for bit (filtered and raw). Cost: 16 tests (one skipped without SALib), 20 s of CPU with the pool's workers,
most of it the two real simulations and starting the pool; 40-140 s of wall time on the loaded machine (load 15-17).

**Not done.** Sobol indices (variance-based: first-order and total effects with their interactions) would need
about N (k + 2) = 500-1000 simulations per design for k = 5 at N = 100-200 (Saltelli 2002), 10-20 times this
screening; r = 10 trajectories give a ranking with bootstrap intervals, not converged values. The nose design and
the trailing move were not screened.

"""


HEADER = """# Optimisation algorithms: the paper's PSO, its future-work algorithms, CMA-ES, DE and a Kriging surrogate

*Generated by `python bench/make_algorithms_doc.py` from the results in `bench/results/`; edit the script, not
this file.*

The paper (Zhang, Shen & Wang 2022, section 6) names grey wolf (GWO), sine cosine (SCA), Harris hawks (HHO), whale
(WOA) and arithmetic (AOA) optimisers as future work. frogmbs has them beside the paper's PSO, with CMA-ES and
differential evolution as well-understood baselines and a Gaussian-process surrogate for small budgets:

```
frogmbs optimize SCENARIO --algorithm pso|gwo|sca|hho|woa|aoa|cmaes|de|kriging --evaluations N
```

| name | source | frogmbs class | notes |
|---|---|---|---|
| `pso` | the paper, Eq. 6-11 (Shi & Eberhart 1998 inertia) | `frogmbs.optimize.PSO` | N = `--particles`, T = `--iterations` (or ceil(E / N) with `--evaluations` alone); boundary option below |
| `gwo` | Mirjalili, Mirjalili & Lewis, Adv. Eng. Softw. 69 (2014) 46-61 | `metaheuristics.GWO` | leaders: the 3 best distinct feasible evaluations so far |
| `sca` | Mirjalili, Knowl.-Based Syst. 96 (2016) 120-133 | `metaheuristics.SCA` | a = 2 |
| `hho` | Heidari et al., Future Gener. Comput. Syst. 97 (2019) 849-872 | `metaheuristics.HHO` | Z of a dive simulated only if Y failed (a second, smaller batch); an iteration costs N to 2N simulations |
| `woa` | Mirjalili & Lewis, Adv. Eng. Softw. 95 (2016) 51-67 | `metaheuristics.WOA` | A, C, l per whale as in the authors' code, b = 1 |
| `aoa` | Abualigah et al., Comput. Methods Appl. Mech. Eng. 376 (2021) 113609 | `metaheuristics.AOA` | alpha = 5, mu = 0.499, MOA 0.2 -> 1; greedy |
| `cmaes` | Hansen & Ostermeier 2001, the `cma` package | `cmaes.CMAES` | sigma0 = 0.3 of the range; repaired for the simulation, penalised for the update; IPOP restarts |
| `de` | Storn & Price, J. Global Optim. 11 (1997) 341-359 | `metaheuristics.DE` | DE/rand/1/bin, F = 0.5, CR = 0.9 |
| `kriging` | Jones, Schonlau & Welch 1998 (EGO); Ginsbourger et al. 2010 (Kriging believer); Eriksson et al. 2019 (TuRBO trust region) | `kriging.Kriging` | scikit-learn GP, Matern 5/2 ARD + white noise; batch EI of `optimize.batch` (4) points or, with `optimize.trust_region = true`, inside a trust region around the best design; length scales bounded by `optimize.length_scale_max` (100; TuRBO's 2 with `= 2`); trust-region restart side `optimize.tr_restart_length` (0.8), global batches after a restart `optimize.tr_restart_global` (0) and candidates `optimize.tr_sampling` (project); coordinates `optimize.kriging_space` (design) |

Common rules (`frogmbs/optimize/base.py`): the **budget is counted in simulations**: `ask()` returns at most the
simulations left, so every algorithm spends exactly `--evaluations` (a batch that does not fit is cut; HHO's
batches change size and each is told back whole). **Every design asked for is feasible**: proposals are projected
by `DesignSpace.repair` onto the order constraints (Eq. 14-15, 20-21) exactly. Only feasible (safe, finished)
simulations count; an unsafe or failed one is `+inf` to the algorithm. The metaheuristics work in the unit box of
the design space (their update equations depend on the origin and the units: AOA's `(UB - LB) mu + LB` in metres
would collapse every design onto the lower bound). The papers' `t / T` is the fraction of the budget spent. The
**state is plain JSON** (CMA-ES: its pickled strategy, base64; its sampler draws from the run's own generator), so
`--resume` is bit-identical for every algorithm, serial, on a process pool or on Dask (tested).
`optimization.json` records `algorithm`, `settings` (every parameter), `n_simulations` and, for Kriging,
`model_overhead_s`.

Tests (`tests/test_algorithms.py`, 52 tests, about 15 s of CPU in the test process; 40-120 s of wall time on the
loaded machine, mostly importing scipy.stats for `cma`, scikit-learn and starting a Dask cluster): one update of each algorithm recomputed by hand from its
paper's equations with a copy of the generator; GWO, AOA, DE, PSO and CMA-ES at least 10x better than random search
with the same budget on a shifted sphere (measured 40-9000x); SCA, HHO and WOA within a factor 3 of mealpy's median
on the same problem; the Kriging surrogate at 1 % of random search in 40 simulations, its trust region's box and
TuRBO's length rules, a pre-trust-region checkpoint resuming as the global search, the length-scale bound holding
in every fit (and the unbounded fit exceeding it on the same data), a checkpoint from before the bound resuming with
100 bit-identically; exact budgets, feasibility,
JSON and checkpoint round trips, Dask, the CLI's errors.

"""

SURROGATE = """## 4. The surrogate (issue 11, item 1)

`--algorithm kriging` (`frogmbs/optimize/kriging.py`): 2D + 2 random feasible designs (20 for the wing lifts,
including the scenario's design), then batches of `optimize.batch` = 4 designs (two rounds on two workers; set it
to the number of workers or a multiple) chosen by maximising the expected improvement of a GP fitted to all
simulations so far. The batch comes from the Kriging believer: after each choice the point enters the model with
its predicted mean, which lowers the EI around it. Unsafe or failed simulations enter the model with the worst
feasible objective seen.

Where EI is maximised (`optimize.trust_region`):

- `true`: over 1000 designs drawn uniformly in a **trust region** around the
  best design, after TuRBO-1 (Eriksson, Pearce, Gardner, Turner & Poloczek, NeurIPS 2019): a box of side L in
  the unit box, stretched per variable by the GP's length scales (`w_i = l_i / (prod l)^(1/D)`: long along the
  variables the objective hardly depends on), projected onto the order constraints. L starts at 0.8, doubles
  (to at most 1.6) after 3 batches in a row that improve the best by more than 0.1 % and halves after
  ceil(max(4, D) / batch) failing batches in a row (3 for the wing, 2 for the nose with batches of 4); below
  2^-7 it restarts around the best design, keeping the data (TuRBO starts a new initial design instead,
  which a budget of 200 cannot afford), with the side `optimize.tr_restart_length` (default 0.8, the initial
  side, as before the key; Python `Kriging(tr_restart_length=...)`). Why a smaller restart side: the restart keeps
  the data and the centre, so a wide box re-explores what the model already knows is worse (section 3a, "where
  the runs spend their simulations"). `optimize.tr_sampling` (default `"project"`, as before the key): the
  box samples projected onto the order constraints, or `"uniform"`: uniform over the box's feasible part by
  rejection (up to 32 box draws a candidate), a quarter still projected so that the faces stay reachable. Why
  the option: the projection puts most candidates on faces where neighbours are equal (section 3a).
  `optimize.tr_restart_global` (default 0, as before the key; Python `Kriging(tr_restart_global=...)`): that
  many batches of global EI (the candidates of `false` below) right after every restart, not counted as
  successes or failures of the region, before the region resumes around the best design, which such a batch may
  have moved. Why: the wing runs' optima fall in basins by where the lifts' large step is, and a restarted region
  stays in the basin of the first descent (section 3a, "two kinds of optima"). Measured with 3 global batches on
  the wing with `optimize.kriging_space = "mixed"` (section 3a, bench variant `kriging_cap_mixed_g3`; with
  `--replay` of the base runs only the simulations after the first restart were new): no effect, the first
  restart comes after 156-172 of the 200 simulations; the variant on the increments (`kriging_cap_inc_g3`) is not
  measured.
- `false` (the default, the Kriging before this option): over 1000 random feasible designs of the whole polytope plus 250 Gaussian
  perturbations (1 % and 5 % of the range) of the five best designs.

Both keep the order constraints exactly (every candidate is projected by `DesignSpace.repair`). Why the trust
region: section 3a.

The model's coordinates (`optimize.kriging_space`, Python `Kriging(kriging_space=...)`): `"design"` (the default,
as before the key) is the unit box of the design's bounds, with the candidates made feasible as above.
`"increments"` puts the GP and the infill (trust region or global) in the increment variables of the order
constraints: in the increasing frame (the nose's decreasing heights reversed) with `y_k = x_k - k min_step`, the
lowest value `v_0 = (y_0 - lo_0) / R` and the increments beyond the minimum step `v_k = (y_k - y_(k-1)) / R >= 0`,
`R` the span of the shifted bounds (4.9 mm for the wing). The map back `y = lo_0 + R cumsum(v)` is affine and
exact (round trip within 1e-16 m); every feasible design has one `v`, and the feasible set is `v >= 0` with linear
bounds on the partial sums (`h9` below its upper bound, the wing's `h4 >= 2.01 mm`). The order constraints are
then the box faces `v_k = 0`. Candidates are uniform in the trust region's box (clipped to the unit box) and kept
if they meet the partial-sum bounds (rejection, up to 32 box draws a candidate); the rest are moved towards the
centre by a random fraction of the way to the first bound they cross (a ratio test on the linear constraints).
Every candidate is feasible and none is projected, so a proposal sits on a tie face only if the model puts it
there (in the analytic tests: none). The global candidates are the polytope's uniform samples (uniform in `v`
too, the map being affine) and Gaussian perturbations of the five best in `v`, moved inside the same way. Needs an
ordered space; `optimize.tr_sampling` must stay `"project"` with it. Why: the projection put 89-98 % of the wing
proposals on tie faces (section 3a). Measured on the wing (section 3a, 200 simulations, seeds 2022-2026, with
the trust region and the length-scale cap 2): 0 % of the proposals on a tie face (89-98 % projected), median
best 174.352 kN against 174.465 kN projected, paired by seed -0.38, +1.66, +0.43, -1.05, -0.12 kN; 2 of 5 seeds
within the goal (173.929, 173.419 kN), the goal's median 174.210 kN not met. The GP still fits the last
increments (h8 - h7, h9 - h8) at the cap 2 in 4 of 5 seeds, and three seeds' best designs still have h7 about
0.2 of the range below the PSO-1000 optimum's: removing the projection's faces was not enough. Not measured,
a possible reason: a function of one height is a function of a partial sum of the increments, which an ARD
kernel on the increments cannot give one length scale (on the 4-D quadratic of the tests, 8 seeds, the two
coordinates needed similar budgets: median best within 1e-5 of the optimum after 80 evaluations in both).
On the nose (seeds 2022-2026): 0 % of the proposals on a tie face (34-48 % projected), median 169.388 kN
(4 of 5 within the goal; projected: 169.381 kN, 4 of 5), paired -0.22, +0.40, +0.06, -0.48, -5.59 kN (seed 2026,
stuck at 175.716 kN projected, reached 170.122 kN): not worse. The default stays `"design"`.

`"mixed"` keeps the GP in the design's unit box (one length scale a lift, as `"design"`) and draws the candidates
in the increment variables as `"increments"` does (then mapped to designs and to the unit box; a proposal is the
drawn design itself, so it stays exactly feasible and untied). Its trust region is a box in the increments around
the best design, stretched by the GP's length scale along each increment: a unit step of `v_k` moves the
unit-box coordinates of the variables `j >= k` (increasing frame) by `a_j = R / (upper_j - lower_j)`, and the ARD
kernel's length scale along that direction is `1 / sqrt(sum_(j>=k) (a_j / l_j)^2)` (checked against the kernel
itself in the tests). Why: with the GP in the increments the last two increments stayed at the length-scale cap
and h7 low in three seeds; a function of one lift is a sum of increments, which one length scale an increment
cannot express, while the candidates still need the increments to stay off the tie faces. Same needs as
`"increments"`. Measured: section 3a (the rows "GP in the unit box, candidates in the increments").

The GP's length-scale bound (`optimize.length_scale_max`, Python `Kriging(length_scale_max=...)`): the
marginal-likelihood fit searches every length scale in [0.01, `length_scale_max`] of the unit box. 100, the
default, is the bound the model always had (earlier results unchanged; a checkpoint written before the key
resumes with 100). 2 is TuRBO's bound (Eriksson et al. 2019; their code release, `turbo/gp.py`, bounds the ARD
length scales to [0.005, 2] of the unit cube). A length scale far beyond the box's side 1 declares the objective
flat along that variable, so EI stops looking there: why that mattered on the wing problem, and what the bound
changed, in section 3a.

Cost control and what was measured (`python bench/bench_kriging_overhead.py`: 9-D wing space, analytic
objective, 100 simulations, one core, CPU time of the process because the shared machine inflates wall times
10-fold): 20 model batches with 7 hyper-parameter fits (log marginal likelihood, L-BFGS-B, one random restart
besides the warm start; re-fitted only when the data have grown by 25 %, otherwise the GP is refitted with the
kernel kept); a batch costs 0.04 s median without a fit and 0.26 s median (max 0.96 s) with one, the first 1.6 s
(importing scikit-learn); in all 4.6 s of CPU for 100 simulations, against 50-80 s of CPU for the 100 simulations
themselves: 6-9 % with the imports, 4-6 % without, inside the issue's 10 % limit. The model runs on one BLAS
thread (`threadpoolctl`): measured once without `taskset` on the loaded machine, one fit on 100 points took 2.5 s
of wall time with the default two BLAS threads and 0.33 s with one (the threads spin against the simulations). The
model time of the real runs is in the table above (column "model", wall time, against the run's wall time).

Why scikit-learn's GP: it is already a well-kept dependency-light package (numpy, scipy, joblib, threadpoolctl),
has ARD Matern kernels and multi-start marginal-likelihood fits, and at n <= a few hundred points in 6-9
dimensions it costs a fraction of one 0.5 s simulation. smt's Kriging offers the same for this use with a heavier
build; botorch would add torch (about 1 GB) for q-EI by Monte Carlo, which the Kriging believer approximates well
for batches of 2-8 points.

"""


def main() -> None:
    out = [HEADER]
    boundary_section(out)
    mealpy_section(out)
    comparison_section(out)
    goal_section(out)
    out.append(SURROGATE)
    sensitivity_section(out)
    out.append("## 6. Not done in issue 11\n\n"
               "- Item 5: the full comparison of the nine algorithms at 100, 300 and 1000 simulations with 5 seeds "
               "(section 3, \"What was not run\"); the surrogate's goal and the PSO-200 comparison with fewer "
               "seeds than 5 wherever a table of section 3a says so (the command there resumes them).\n"
               "- Item 6: Sobol indices, the nose design and the trailing move (section 5, \"Not done\").\n"
               "- The robust scenario (issue 10, scenarios/no12_robust.toml, docs/robust.md) landed after the runs above; "
               "neither the comparison nor the sensitivity study includes it yet.\n")
    DOC.write_text("".join(out))
    print(f"-> {DOC}")


if __name__ == "__main__":
    main()
