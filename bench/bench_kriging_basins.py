"""The wing problem's two basins in h7: which one every 200-simulation run found, no simulation.

    python bench/bench_kriging_basins.py CHECKPOINT.json [CHECKPOINT.json ...] [--reference PSO1000.json]
                                         [--var 7] [--out bench/results/kriging_goal/basins-wing.json]

The wing's best designs rise from about 3.5 mm (h6) to about 4.8 mm (h9) in one large step; where that step is
(the largest increment ``|x_j - x_(j-1)|`` over ``j >= k``, 1-based, default ``k = 7``: at h7, h8 or h9) sorts
the designs into basins. For every run (``runs/bench_algorithms/<target>-200-<variant>-<seed>/checkpoint.json``)
and for the reference (the PSO-1000 checkpoint): the number of feasible designs and the best objective by the
step's position, and the position in the run's best design. Why: the PSO-1000 optimum has the step at h7 (h7
close to h8), most runs that miss the goal settle with it at h8 or h9 (h7 down with h6), and refining that basin
does not reach the goal (docs/algorithms.md section 3a).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np


def basins(path: Path, k: int) -> dict:
    """Feasible designs and best objective by the position of the largest step ``x_j - x_(j-1)``, ``j >= k``."""
    ev = json.loads(Path(path).read_text())["evaluations"]
    ev = [e for e in ev if e.get("feasible") and e.get("objective") is not None]
    X = np.array([e["design"] for e in ev], dtype=float)
    F = np.array([e["objective"] for e in ev], dtype=float)
    steps = np.abs(np.diff(X, axis=1))[:, k - 2:]  # x_j - x_(j-1) for j = k..D (1-based), either order
    pos = k + np.argmax(steps, axis=1)
    name = Path(path).parent.name
    parts = name.split("-")
    i_best = int(np.argmin(F))
    out = {"checkpoint": f"runs/bench_algorithms/{name}/checkpoint.json" if len(parts) >= 4 else str(path),
           "run": name, "n_feasible": int(len(F)), "best_N": float(F[i_best]), "best_step_at": int(pos[i_best]),
           "best_design_m": [float(v) for v in X[i_best]], "by_step": {}}
    if len(parts) >= 4 and parts[-1].isdigit():
        out.update(variant="-".join(parts[2:-1]), seed=int(parts[-1]))
    for j in range(k, X.shape[1] + 1):
        m = pos == j
        out["by_step"][str(j)] = {"n": int(m.sum()), "best_N": float(F[m].min()) if m.any() else None}
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("checkpoints", nargs="+")
    ap.add_argument("--reference", default=None, help="checkpoint.json of the PSO-1000 run of the same target")
    ap.add_argument("--var", type=int, default=7, help="1-based index of the variable (default 7, h7)")
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    out = {"variable": args.var, "rule": "step at j: the largest |x_j - x_(j-1)| over j >= k", "runs": [],
           "reference": None if args.reference is None else basins(Path(args.reference), args.var)}
    for p in args.checkpoints:
        out["runs"].append(basins(Path(p), args.var))
    for r in ([out["reference"]] if out["reference"] else []) + out["runs"]:
        print(f"{r['run']:34s} best {r['best_N'] / 1e3:8.3f} kN (step at x{r['best_step_at']}); " + "; ".join(
            f"x{j}: {c['n']:4d} designs, best " + ("-" if c["best_N"] is None else f"{c['best_N'] / 1e3:.3f}")
            for j, c in r["by_step"].items()))
    if args.out:
        Path(args.out).write_text(json.dumps(out, indent=1))
        print(f"-> {args.out}")


if __name__ == "__main__":
    main()
