"""Benchmark: where one optimisation evaluation's CPU time goes, per design, as a worker process spends it.

Calls the optimiser's evaluator (:class:`frogmbs.study.DesignEvaluator`) on the scenario's design and then on N random
designs of the target in one process (the first call loads the numba kernels and builds the process's cached track
model, so it is not counted) and reports the CPU time (``time.process_time``) of the whole evaluation and of its
parts: contact tables, the Exudyn solve (integration with the force callback), statics, model assembly; with the
load average beside them (CPU times on a shared machine rise with the load: compare runs made side by side).

    python bench/bench_design_cost.py [--target wing|nose] [--model lumped|flexible] [--designs 8] [scenario.toml]
    python bench/bench_design_cost.py --history RUN/optimization.json --designs 10 [--json OUT] ...

Run it under ``taskset -c 0`` for one core. ``FROGMBS_ROW_CACHE=0`` switches the contact tables' row cache off
(:data:`frogmbs.contact.tables.ROW_CACHE_BYTES`) to compare with and without it in the same code.

``--history``: the designs are taken from an optimisation's ``optimization.json`` (``--designs`` of its evaluations,
evenly spaced over the run; its target), in the run's order, as a worker meets them; each design's CPU time,
user-space instructions (Linux perf counter, as ``bench/bench_contact.py``: independent of the load, unlike the CPU
time) and parts are printed, and whether its objective equals the one recorded in the run bit for bit. To compare
two versions of the code, run it from a clone of each (``PYTHONPATH`` on it) at the same time, one per core, then
with the cores swapped: the instructions decide, the CPU times show the load.
"""

from __future__ import annotations

import argparse
import collections
import copy
import json
import os
import sys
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
    ap.add_argument("--history", help="optimization.json of a run: its designs (evenly spaced) instead of random ones")
    ap.add_argument("--json", help="write the per-design numbers here")
    args = ap.parse_args()
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from bench_contact import _instruction_counter  # noqa: E402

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
    recorded = None
    target = args.target
    if args.history:
        run = json.loads(Path(args.history).read_text())
        target = run["target"]
        ev = run["evaluations"]
        picks = np.unique(np.linspace(0, len(ev) - 1, args.designs).round().astype(int))
        recorded = [ev[i] for i in picks]
        # the run's scenario values (its inputs: track model and settings), so that its objectives can be reproduced
        if isinstance(run.get("inputs"), dict) and "track" in run["inputs"]:
            values = copy.deepcopy(run["inputs"])
    sc = scenario_from_values(values, base_dir=sc.source.parent if sc.source else None)
    evaluate = study.DesignEvaluator.for_scenario(sc, target)
    if recorded is None:
        designs = study.design_space(sc, target).sample(np.random.default_rng(2022), args.designs)
    else:
        designs = [np.array(r["design"], dtype=float) for r in recorded]
    count = _instruction_counter()
    evaluate(study.design_vector(sc, target))  # warm-up: the scenario's design
    spent.clear()
    load0 = os.getloadavg()[0]
    rows = []
    t0 = time.process_time()
    for k, x in enumerate(designs):
        c0, i0 = time.process_time(), (count() if count else 0)
        before = dict(spent)
        e = evaluate(x)
        row = {"cpu_s": time.process_time() - c0, "instructions": (count() - i0) if count else None,
               "status": e.status, "objective": e.objective,
               "parts_cpu_s": {k2: v - before.get(k2, 0.0) for k2, v in spent.items()}}
        if recorded is not None:
            r = recorded[k]
            row.update(iteration=r["iteration"], particle=r["particle"], recorded_objective=r["objective"],
                       bit_equal=e.objective == r["objective"])
        rows.append(row)
        ins = f"{row['instructions'] / 1e9:7.3f} G instructions" if count else "(no perf counter)"
        tag = (f"iteration {row['iteration']:3d} particle {row['particle']}: objective "
               f"{'equal' if row['bit_equal'] else 'DIFFERENT'}") if recorded is not None else f"design {k}"
        print(f"  {tag}: {row['cpu_s']:6.3f} s CPU, {ins}, load {os.getloadavg()[0]:.1f}", flush=True)
    n_ok = sum(r["status"] != "failed" for r in rows)
    total = (time.process_time() - t0) / len(designs)
    src = f"designs of {args.history}" if recorded is not None else "random designs"
    print(f"{args.model} track, {target} target: {len(designs)} {src} ({n_ok} simulated) after the "
          f"scenario's, {total:.3f} s CPU an evaluation; row cache {getattr(tables, 'ROW_CACHE_BYTES', 0) / 1e6:g} MB "
          f"(0: none or off); load average "
          f"{load0:.1f} -> {os.getloadavg()[0]:.1f}")
    if count:
        print(f"  user-space instructions an evaluation: mean {np.mean([r['instructions'] for r in rows]) / 1e9:.3f} G")
    if args.json:
        Path(args.json).write_text(json.dumps({"target": target, "model": args.model, "history": args.history,
                                               "load_average": [load0, os.getloadavg()[0]],
                                               "cpu_s_mean": total, "designs": rows}, indent=1))
    rest = total
    for label, v in spent.most_common():
        per = v / len(designs)
        rest -= per
        print(f"  {label:42s} {per:7.3f} s  {100 * per / total:5.1f} %")
    print(f"  {'the rest (scenario, metrics, set-up)':42s} {rest:7.3f} s  {100 * rest / total:5.1f} %")


if __name__ == "__main__":
    main()
