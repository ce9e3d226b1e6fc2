"""Benchmark: where one optimisation evaluation's CPU time goes, per design, as a worker process spends it.

Calls the optimiser's evaluator (:class:`frogmbs.study.DesignEvaluator`) on the scenario's design and then on N random
designs of the target in one process (the first call loads the numba kernels and builds the process's cached track
model, so it is not counted) and reports the CPU time (``time.process_time``) of the whole evaluation and of its
parts: contact tables, the Exudyn solve (integration with the force callback), statics, model assembly; with the
load average beside them (CPU times on a shared machine rise with the load: compare runs made side by side).

    python bench/bench_design_cost.py [--target wing|nose] [--model lumped|flexible] [--designs 8] [scenario.toml]

Run it under ``taskset -c 0`` for one core. ``FROGMBS_ROW_CACHE=0`` switches the contact tables' row cache off
(:data:`frogmbs.contact.tables.ROW_CACHE_BYTES`) to compare with and without it in the same code.
"""

from __future__ import annotations

import argparse
import collections
import copy
import os
import time
from pathlib import Path

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

REPO = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("scenario", nargs="?", default=str(REPO / "scenarios" / "no12_main_facing.toml"))
    ap.add_argument("--target", choices=("wing", "nose"), default="wing")
    ap.add_argument("--model", choices=("lumped", "flexible"), default="flexible")
    ap.add_argument("--designs", type=int, default=8)
    args = ap.parse_args()

    from frogmbs import api, study
    from frogmbs.contact import tables
    from frogmbs.io.scenario import scenario_from_values
    import frogmbs.model.assemble as assemble
    import frogmbs.model.statics as statics

    if os.environ.get("FROGMBS_ROW_CACHE", "").strip() == "0":
        tables.ROW_CACHE_BYTES = 0
    spent: collections.Counter = collections.Counter()

    def timed(owner, name, label):
        fn = getattr(owner, name)

        def wrapper(*a, **k):
            t = time.process_time()
            try:
                return fn(*a, **k)
            finally:
                spent[label] += time.process_time() - t

        setattr(owner, name, wrapper)

    timed(api, "contact_table", "contact tables")
    timed(assemble.VehicleModel, "solve", "Exudyn solve (with the force callback)")
    timed(assemble, "build_vehicle_model", "model assembly")
    timed(statics, "static_state", "statics")

    sc = api.load_scenario(args.scenario)
    values = copy.deepcopy(sc.values)
    values["track"]["model"] = args.model
    sc = scenario_from_values(values, base_dir=sc.source.parent if sc.source else None)
    evaluate = study.DesignEvaluator.for_scenario(sc, args.target)
    designs = study.design_space(sc, args.target).sample(np.random.default_rng(2022), args.designs)
    evaluate(study.design_vector(sc, args.target))  # warm-up: the scenario's design
    spent.clear()
    load0 = os.getloadavg()[0]
    t0 = time.process_time()
    n_ok = sum(evaluate(x).status != "failed" for x in designs)
    total = (time.process_time() - t0) / args.designs
    print(f"{args.model} track, {args.target} target: {args.designs} random designs ({n_ok} simulated) after the "
          f"scenario's, {total:.3f} s CPU an evaluation; row cache {getattr(tables, 'ROW_CACHE_BYTES', 0) / 1e6:g} MB "
          f"(0: none or off); load average "
          f"{load0:.1f} -> {os.getloadavg()[0]:.1f}")
    rest = total
    for label, v in spent.most_common():
        per = v / args.designs
        rest -= per
        print(f"  {label:42s} {per:7.3f} s  {100 * per / total:5.1f} %")
    print(f"  {'the rest (scenario, metrics, set-up)':42s} {rest:7.3f} s  {100 * rest / total:5.1f} %")


if __name__ == "__main__":
    main()
