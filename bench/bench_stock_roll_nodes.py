"""Accuracy of the stock rail's roll nodes (``contact.normal_model = "kik_piotrowski"``, ``tables._stock_by_roll``):
the scenario with ``contact.normal_model = "kik_piotrowski"``, every table field built with ``tables.STOCK_ROLL_STEP`` 0 (every stock candidate solved) and with the default step,
for the scenario's design and N random designs of a target, row cache off.

    python bench/bench_stock_roll_nodes.py SCENARIO [wing|nose] [N]

Checks that the frog side (wing, nose candidates) and the rigid solution are bit-equal, and prints per design the
largest relative force error of the stock candidates (every level, forces above 1 kN; and its 99th percentile),
the stock entries interpolated / solved exactly / nodes solved, and at the end the worst error of every field over
the designs: forces, patch area, maximum pressure, a1, b1 (relative, entries above 1 kN at the reference level),
lateral and vertical position, angle, touch height, radius (absolute). docs/contact.md, "Cost, session 8".
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from frogmbs import api, study  # noqa: E402
from frogmbs.contact import tables  # noqa: E402
from frogmbs.contact.normal import DELTA_LEVELS  # noqa: E402

FROG_FIELDS = ("dz", "lat", "zc", "angle", "radius", "k_hertz", "a1", "b1", "patch_area", "p_max", "u_wheel")
STOCK_FIELDS = (("patch_area", True), ("p_max", True), ("a1", True), ("b1", True), ("lat", False), ("zc", False),
                ("angle", False), ("dz", False), ("radius", False))


def main(path: str, target: str, n: int) -> None:
    tables.ROW_CACHE_BYTES = 0
    step = tables.STOCK_ROLL_STEP
    sc = api.load_scenario(path, overrides=["contact.normal_model=kik_piotrowski"])
    scs = [sc] + [study.scenario_with_design(sc, target, x)
                  for x in study.design_space(sc, target).sample(np.random.default_rng(2022), n)]
    worst: dict[str, float] = {}
    for i, s in enumerate(scs):
        tables.STOCK_ROLL_STEP = 0.0
        t0 = time.process_time()
        ex = api.contact_table(s)
        te = time.process_time() - t0
        tables.STOCK_ROLL_STEP = step
        st0 = tables.STOCK_ROLL_STATS.copy()
        t0 = time.process_time()
        ap = api.contact_table(s)
        ta = time.process_time() - t0
        st = tables.STOCK_ROLL_STATS - st0
        for f in FROG_FIELDS:
            assert np.array_equal(getattr(ex, f)[2:], getattr(ap, f)[2:], equal_nan=True), f
        assert np.array_equal(ex.k_levels[:, 2:], ap.k_levels[:, 2:], equal_nan=True)
        assert np.array_equal(ex.roll_rigid, ap.roll_rigid)
        fe = ex.k_levels[:, :2] * DELTA_LEVELS[:, None, None, None] ** 1.5
        fa = ap.k_levels[:, :2] * DELTA_LEVELS[:, None, None, None] ** 1.5
        m = fe > 1000.0
        rel = np.abs(fa - fe)[m] / fe[m]
        worst["force"] = max(worst.get("force", 0.0), float(rel.max()))
        for f, relative in STOCK_FIELDS:
            a, b = getattr(ex, f)[:2], getattr(ap, f)[:2]
            mm = (ex.dz[:2] > -0.025) & np.isfinite(a) & (fe[2] > 1000.0)
            d = np.abs(b - a)[mm]
            if relative:
                d = d / np.abs(a[mm])
            worst[f] = max(worst.get(f, 0.0), float(d.max()) if d.size else 0.0)
        same = np.array_equal(np.isfinite(ex.patch_area[:2]), np.isfinite(ap.patch_area[:2]))
        print(f"design {i}: CPU exact {te:.2f} s, with nodes {ta:.2f} s; stock entries interpolated {st[0]}, "
              f"exact {st[1]}, nodes solved {st[2]}; force max rel {rel.max():.2e} (99th percentile "
              f"{np.percentile(rel, 99):.2e}); the same entries evaluated: {same}", flush=True)
    print("worst over the designs: " + ", ".join(f"{k} {v:.3g}" for k, v in worst.items()))


if __name__ == "__main__":
    a = sys.argv[1:]
    default = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scenarios", "no12_main_facing.toml")
    main(a[0] if a else default, a[1] if len(a) > 1 else "wing", int(a[2]) if len(a) > 2 else 3)
