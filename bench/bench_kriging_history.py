"""Why a trust-region Kriging run stalls: its history replayed from the checkpoint, no simulation.

    python bench/bench_kriging_history.py CHECKPOINT.json [CHECKPOINT.json ...] [--reference PSO1000.json]
                                          [--out bench/results/kriging_goal/history.json]

For every finished Kriging run (``runs/bench_algorithms/<target>-200-<variant>-<seed>/checkpoint.json``):

- the trust region replayed batch by batch through the optimiser's own ``_update`` (the same success / failure
  counters, halving, doubling and restarts as in the run): its side ``L`` after every batch, the restarts, the
  batch in which the final best was found and the last batch that improved the best by more than TuRBO's 0.1 %;
- the batch diversity: the median distance (unit box) between the points of a batch and from each point to the
  best design of the time (the trust region's centre), against ``L``;
- the unsafe / failed fraction of the proposals (they enter the model with the worst feasible objective);
- the share of the proposals on a face of the order constraints (two neighbours exactly ``min_step`` apart) and
  the number of such ties per design;
- the GP with the run's last hyper-parameters refitted to all observations (kernel kept): its noise level (the
  White term, in N), and the leave-one-out error in closed form (Rasmussen & Williams 2006, Eq. 5.12) of every
  observation, overall and for the 10 best designs, against the spread of those 10 objectives;
- with ``--reference`` (the PSO-1000 checkpoint): the unit-box distance from the run's best to the PSO-1000
  optimum and, per variable, where the run's best differs; and how the objective differs between the PSO-1000
  run's designs within 2 % of its best, by their distance (median |f_i - f_j|);
- with ``--ties`` (checkpoints of other algorithms): their share of proposals on a face, for comparison.
"""

from __future__ import annotations

import argparse
import json
import warnings
from pathlib import Path

import numpy as np

REPO = Path(__file__).resolve().parents[1]


def loo(gp) -> tuple[np.ndarray, np.ndarray]:
    """Closed-form leave-one-out residuals and standard deviations of a fitted GP (R&W 2006, Eq. 5.12), in N."""
    from scipy.linalg import cho_solve

    L = gp.L_
    kinv = cho_solve((L, True), np.eye(L.shape[0]))
    d = np.diag(kinv)
    scale = float(np.atleast_1d(gp._y_train_std)[0])
    return gp.alpha_.ravel() / d * scale, np.sqrt(1.0 / d) * scale


def history(path: Path, ref_u: np.ndarray | None) -> dict:
    from sklearn.gaussian_process import GaussianProcessRegressor

    from frogmbs.optimize.kriging import Kriging
    from frogmbs.optimize.runner import from_json

    d = from_json(Path(path).read_text())
    o = Kriging.from_state(d["optimizer"])
    X, F, theta = o.X_obs_.copy(), o.F_obs_.copy(), list(o.theta_)
    n0, b = o._n_initial(), int(o.batch_size)
    # replay the trust region from the start with the optimiser's own update rule
    o._setup()
    cuts = [0, n0] + list(range(n0 + b, len(F) + b, b))
    cuts = sorted({min(c, len(F)) for c in cuts})
    rows = []
    for a, e in zip(cuts[:-1], cuts[1:]):
        fin = np.isfinite(o.F_obs_)
        centre = o.to_unit(o.X_obs_[np.argmin(np.where(fin, o.F_obs_, np.inf))]) if fin.any() else None
        L_before = float(o.tr_length_)
        o._update(X[a:e], F[a:e], np.ones(e - a, bool))
        U = o.to_unit(X[a:e])
        pair = [np.linalg.norm(U[i] - U[j]) for i in range(len(U)) for j in range(i + 1, len(U))]
        fin = np.isfinite(o.F_obs_)
        rows.append({"simulations": int(e), "tr_length_used": L_before, "tr_length_after": float(o.tr_length_),
                     "restarts": int(o.tr_restarts_), "best_N": float(np.min(o.F_obs_[fin])) if fin.any() else None,
                     "batch_pair_distance_median": float(np.median(pair)) if pair else None,
                     "batch_to_centre_median": None if centre is None or a == 0
                     else float(np.median(np.linalg.norm(U - centre, axis=1))),
                     "unsafe": int(np.sum(~np.isfinite(F[a:e])))})
    fin = np.isfinite(F)
    best = np.minimum.accumulate(np.where(fin, F, np.inf))
    i_best = int(np.argmin(np.where(fin, F, np.inf)))
    big = [k for k in range(1, len(F)) if best[k] < best[k - 1] * (1 - o.TR_IMPROVE)]
    # the GP with the run's last hyper-parameters, refitted to every observation (kernel kept)
    U, y, f_best = o._targets()
    kern = o._kernel().clone_with_theta(np.asarray(theta))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        gp = GaussianProcessRegressor(kern, normalize_y=True, optimizer=None).fit(U, y)
    res, sd = loo(gp)
    top = np.argsort(np.where(fin, F, np.inf))[:10]
    scale = float(np.atleast_1d(gp._y_train_std)[0])
    noise_N = float(np.sqrt(gp.kernel_.k2.noise_level)) * scale
    # proposals on a face of the order constraints: neighbours exactly min_step apart (a tie)
    sp = o.space_
    gaps = np.diff(X, axis=1) * (-1.0 if sp.order == "decreasing" else 1.0)
    ties = (gaps <= float(sp.min_step) * (1 + 1e-6)).sum(axis=1) if sp.order else np.zeros(len(X), int)
    out = {"checkpoint": str(path), "seed": int(o.seed_), "n": int(len(F)),
           "share_with_a_tie_after_initial": float(np.mean(ties[n0:] > 0)),
           "ties_per_design_after_initial": float(np.mean(ties[n0:])),
           "best_design_ties": int(ties[i_best]), "n_initial": n0, "batch_size": b, "best_N": float(F[i_best]),
           "best_found_at_simulation": i_best + 1,
           "last_improvement_over_0.1pct_at_simulation": (big[-1] + 1) if big else None,
           "unsafe_or_failed": int(np.sum(~fin)), "unsafe_after_initial": int(np.sum(~fin[n0:])),
           "tr_restarts": int(o.tr_restarts_), "length_scales": [float(v) for v in gp.kernel_.k1.k2.length_scale],
           "gp_noise_sd_N": noise_N,
           "loo_rmse_all_N": float(np.sqrt(np.mean(res[fin] ** 2))),
           "loo_rmse_top10_N": float(np.sqrt(np.mean(res[top] ** 2))),
           "loo_bias_top10_N": float(np.mean(res[top])),
           "loo_sd_top10_N": float(np.median(sd[top])),
           "top10_spread_N": float(np.ptp(F[top])),
           "batches": rows}
    if ref_u is not None:
        ub = o.to_unit(X[i_best])
        out["distance_best_to_reference_unit"] = float(np.linalg.norm(ub - ref_u))
        out["reference_minus_best_unit"] = [float(v) for v in ref_u - ub]
        out["nearest_observation_to_reference_unit"] = float(np.min(np.linalg.norm(o.to_unit(X) - ref_u, axis=1)))
    return out


def variogram(path: Path, within: float = 0.02) -> list[dict]:
    """Median |f_i - f_j| of the pairs of a run's feasible designs within ``within`` (2 %) of its best, by their
    unit-box distance: how the objective changes at small scales near the optimum (a smooth minimum gives
    differences growing with the distance squared along the valley floor, a kink linearly)."""
    from frogmbs.optimize.base import Optimizer
    from frogmbs.optimize.runner import from_json

    d = from_json(Path(path).read_text())
    o = Optimizer.from_state(d["optimizer"])
    ev = [e for e in d["evaluations"] if e.get("feasible")]
    U = o.to_unit(np.array([e["design"] for e in ev]))
    F = np.array([e["objective"] for e in ev])
    keep = F < F.min() * (1 + within)
    U, F = U[keep], F[keep]
    i, j = np.triu_indices(len(F), 1)
    D = np.linalg.norm(U[i] - U[j], axis=1)
    dF = np.abs(F[i] - F[j])
    edges = (0.0, 0.001, 0.0025, 0.005, 0.01, 0.02, 0.05, 0.1)
    return [{"distance": [lo, hi], "pairs": int(m.sum()), "median_dF_N": float(np.median(dF[m])),
             "p90_dF_N": float(np.percentile(dF[m], 90))}
            for lo, hi in zip(edges[:-1], edges[1:]) for m in [(D > lo) & (D <= hi)] if m.sum()]


def by_length(runs: list[dict]) -> list[dict]:
    """Simulations, gain of the best and unsafe proposals of the batches of every trust-region side, over the runs;
    the same for the batches after the run's first restart."""
    acc: dict[float, list[float]] = {}
    for h in runs:
        rows = h["batches"]
        for a, b in zip(rows[:-1], rows[1:]):
            n = b["simulations"] - a["simulations"]
            g = a["best_N"] - b["best_N"] if a["best_N"] is not None and b["best_N"] is not None else 0.0
            c = acc.setdefault(b["tr_length_used"], [0, 0.0, 0, 0, 0.0])
            c[0] += n
            c[1] += g
            c[2] += b["unsafe"]
            if a["restarts"] > 0:  # proposed after the run's first restart
                c[3] += n
                c[4] += g
    return [{"tr_length": L, "simulations": int(c[0]), "gain_N": float(c[1]), "unsafe": int(c[2]),
             "simulations_after_restart": int(c[3]), "gain_after_restart_N": float(c[4])}
            for L, c in sorted(acc.items(), reverse=True)]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("checkpoints", nargs="+")
    ap.add_argument("--reference", default=None, help="checkpoint.json of the PSO-1000 run of the same target")
    ap.add_argument("--out", default=None)
    ap.add_argument("--ties", nargs="*", default=[], metavar="CHECKPOINT",
                    help="checkpoints of other algorithms (e.g. the PSO): only their share of proposals on a face")
    args = ap.parse_args()
    from threadpoolctl import threadpool_limits

    from frogmbs.optimize.base import Optimizer
    from frogmbs.optimize.runner import from_json

    threadpool_limits(1)
    ref_u = None
    if args.reference:
        P = from_json(Path(args.reference).read_text())
        ev = [e for e in P["evaluations"] if e.get("feasible")]
        xr = np.array(ev[int(np.argmin([e["objective"] for e in ev]))]["design"])
        po = Optimizer.from_state(P["optimizer"])
        ref_u = po.to_unit(xr)
    out = {"runs": [], "by_length": by_length}
    for p in args.checkpoints:
        h = history(Path(p), ref_u)
        out["runs"].append(h)
        L = " ".join(f"{r['tr_length_after']:.3g}" for r in h["batches"])
        print(f"{p}\n  best {h['best_N'] / 1e3:.3f} kN at sim {h['best_found_at_simulation']}, last >0.1 % gain at "
              f"{h['last_improvement_over_0.1pct_at_simulation']}, restarts {h['tr_restarts']}, unsafe "
              f"{h['unsafe_or_failed']} ({h['unsafe_after_initial']} after the initial design)\n"
              f"  GP noise sd {h['gp_noise_sd_N']:.0f} N, LOO rmse all {h['loo_rmse_all_N']:.0f} N, top-10 "
              f"{h['loo_rmse_top10_N']:.0f} N (bias {h['loo_bias_top10_N']:+.0f}, sd {h['loo_sd_top10_N']:.0f}; "
              f"top-10 spread {h['top10_spread_N']:.0f} N)\n  length scales "
              + " ".join(f"{v:.2f}" for v in h["length_scales"]) + f"\n  L after each batch: {L}\n  proposals "
              f"with a tie {100 * h['share_with_a_tie_after_initial']:.0f} % ({h['ties_per_design_after_initial']:.2f} "
              f"a design), ties in the best design {h['best_design_ties']}")
        if ref_u is not None:
            print(f"  best -> PSO-1000 optimum {h['distance_best_to_reference_unit']:.3f} (nearest observation "
                  f"{h['nearest_observation_to_reference_unit']:.3f}); diff " +
                  " ".join(f"{v:+.2f}" for v in h["reference_minus_best_unit"]))
    out["by_length"] = by_length(out["runs"])
    if args.reference:
        out["reference_variogram"] = variogram(Path(args.reference))
        print("objective differences near the reference optimum: " + "; ".join(
            f"{r['distance'][0]:g}-{r['distance'][1]:g}: {r['median_dF_N']:.0f} N ({r['pairs']} pairs)"
            for r in out["reference_variogram"]))
    out["ties_other"] = []
    for p in args.ties:
        d = from_json(Path(p).read_text())
        sp = Optimizer.from_state(d["optimizer"]).space_
        ev = [e for e in d["evaluations"] if e["iteration"] > 0]  # after the first batch (initial swarm)
        X = np.array([e["design"] for e in ev])
        gaps = np.diff(X, axis=1) * (-1.0 if sp.order == "decreasing" else 1.0)
        ties = (gaps <= float(sp.min_step) * (1 + 1e-6)).sum(axis=1)
        out["ties_other"].append({"checkpoint": str(p), "algorithm": d["algorithm"], "seed": d.get("seed"),
                                  "n": len(ev), "share_with_a_tie": float(np.mean(ties > 0)),
                                  "ties_per_design": float(np.mean(ties))})
        print(f"{p}: {100 * np.mean(ties > 0):.0f} % of {len(ev)} proposals with a tie, {np.mean(ties):.2f} a design")
    for row in out["by_length"]:
        print(f"  L {row['tr_length']:.4g}: {row['simulations']} sims, gain {row['gain_N'] / 1e3:.2f} kN "
              f"({row['gain_N'] / row['simulations']:.1f} N a simulation), unsafe {row['unsafe']}; after the first "
              f"restart {row['simulations_after_restart']} sims, gain {row['gain_after_restart_N'] / 1e3:.2f} kN")
    if args.out:
        Path(args.out).write_text(json.dumps(out, indent=1))
        print(f"-> {args.out}")


if __name__ == "__main__":
    main()
