"""Benchmark: contact-table build for one frog design (the optimiser rebuilds it per particle).

Reports the median of 5 builds after a warm-up (numba kernels are cached on disk; the first call in a fresh
process loads them), the time per (x, y) contact solve, and the table size.

    python bench/bench_contact.py [scenario.toml]
    python bench/bench_contact.py [scenario.toml] --designs wing|nose [N]

With ``--designs`` it builds the scenario's table and then the tables of N (default 20) random designs of that
target in one process, as an optimisation's worker does, and reports the CPU time a table (process time, with the
load average beside it) and the user-space instructions a table (Linux perf counter; the load does not move
them), the same for the scenario's own table built first with empty caches (cold; the compiled kernels already
loaded), the share of table rows taken from the per-process row cache
(:func:`frogmbs.contact.tables.build_contact_table`) and, for ``"kik_piotrowski"``, the share of candidates taken
from the per-process candidate memo (``tables.CAND_MEMO_ENTRIES``); ``FROGMBS_ROW_CACHE=0`` and
``FROGMBS_CAND_MEMO=0`` in the environment switch them off for a before/after comparison in the same code, and the
share of the stock rail's entries interpolated from its roll nodes (``tables._stock_by_roll``;
``FROGMBS_STOCK_ROLL_STEP=0`` solves every one, ``FROGMBS_STOCK_ROLL_REFINE=N`` sets the number of refinements).
"""

from __future__ import annotations

import os
import pickle
import statistics
import sys
import time
from pathlib import Path

import numpy as np

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

from frogmbs import api  # noqa: E402
from frogmbs.contact.analysis import equivalent_conicity, rolling_radius_difference  # noqa: E402


def _instruction_counter():
    """A function returning the user-space instructions this process has retired so far (Linux perf_event_open on
    x86_64, PERF_COUNT_HW_INSTRUCTIONS; independent of the machine's load, unlike the CPU time), or None where the
    counter cannot be opened."""
    import ctypes
    import struct

    libc = ctypes.CDLL(None, use_errno=True)
    attr = bytearray(64)  # struct perf_event_attr, PERF_ATTR_SIZE_VER0
    flags = (1 << 0) | (1 << 5) | (1 << 6)  # disabled, exclude_kernel, exclude_hv
    struct.pack_into("IIQQQQQ", attr, 0, 0, 64, 1, 0, 0, 0, flags)  # PERF_TYPE_HARDWARE, size, instructions
    fd = libc.syscall(298, ctypes.create_string_buffer(bytes(attr), 64), 0, -1, -1, 0)  # this process, any CPU
    if fd < 0:
        return None
    libc.ioctl(fd, 0x2400, 0)  # PERF_EVENT_IOC_ENABLE
    return lambda: struct.unpack("q", os.read(fd, 8))[0]


def designs(path: str, target: str, n: int) -> None:
    from frogmbs import study
    from frogmbs.contact import tables

    if os.environ.get("FROGMBS_ROW_CACHE", "").strip() == "0":
        tables.ROW_CACHE_BYTES = 0
    if os.environ.get("FROGMBS_CAND_MEMO", "").strip() == "0":
        tables.CAND_MEMO_ENTRIES = 0
    if os.environ.get("FROGMBS_STOCK_ROLL_STEP", "").strip():
        tables.STOCK_ROLL_STEP = float(os.environ["FROGMBS_STOCK_ROLL_STEP"])
    if os.environ.get("FROGMBS_STOCK_ROLL_REFINE", "").strip():
        tables.STOCK_ROLL_REFINE = int(os.environ["FROGMBS_STOCK_ROLL_REFINE"])
    sc = api.load_scenario(path)
    api.contact_table(sc)  # loads the compiled kernels
    tables.clear_row_cache()
    tables.clear_candidate_memo()
    tables.clear_stock_roll_nodes()
    icount = _instruction_counter() or (lambda: float("nan"))
    t0, i0 = time.process_time(), icount()
    api.contact_table(sc)  # the initial design with empty caches, as the optimiser's first evaluation
    first, ifirst = time.process_time() - t0, icount() - i0
    memo0 = tables.CAND_MEMO_STATS.copy()
    roll0 = tables.STOCK_ROLL_STATS.copy()
    scs = [study.scenario_with_design(sc, target, x)
           for x in study.design_space(sc, target).sample(np.random.default_rng(2022), n)]
    solved, total = [0], [0]
    orig = tables._solve_rows_cached

    def counted(solve, crossing, pair, xrows, u, context):
        def inner(x, surf):
            solved[0] += x.size
            return solve(x, surf)
        total[0] += xrows.size
        return orig(inner, crossing, pair, xrows, u, context)

    tables._solve_rows_cached = counted
    load0 = os.getloadavg()[0]
    t0, i0 = time.process_time(), icount()
    for s in scs:
        api.contact_table(s)
    cpu, ins = (time.process_time() - t0) / n, (icount() - i0) / n
    memo = tables.CAND_MEMO_STATS - memo0
    roll = tables.STOCK_ROLL_STATS - roll0
    hit = memo[0] + memo[1]
    print(f"{target}: {n} random designs after the scenario's: {cpu:.4f} s CPU a table (the scenario's own, cold: "
          f"{first:.4f} s); rows solved {solved[0]} of {total[0]} ({100 * (1 - solved[0] / total[0]):.1f} % "
          f"reused); row cache {tables.ROW_CACHE_BYTES / 1e6:g} MB; kik_piotrowski candidates taken from the memo "
          f"{hit} of {hit + memo[2]} ({100 * hit / max(hit + memo[2], 1):.1f} %, memo {tables.CAND_MEMO_ENTRIES} "
          f"entries); stock rail (row, shift) entries from its roll nodes {roll[0]} of {roll[0] + roll[1]} "
          f"(step {tables.STOCK_ROLL_STEP:g} rad, {roll[2]} nodes solved); user-space instructions a table {ins / 1e9:.3f} G (cold {ifirst / 1e9:.3f} G); load average "
          f"{load0:.1f} -> {os.getloadavg()[0]:.1f}")


def main(path: str) -> None:
    sc = api.load_scenario(path)
    t0 = time.perf_counter()
    api.contact_table(sc)
    first = time.perf_counter() - t0
    times = []
    for _ in range(5):
        t0 = time.perf_counter()
        tab = api.contact_table(sc)
        times.append(time.perf_counter() - t0)
    med = statistics.median(times)
    n_points = tab.x.size * tab.y.size
    print(f"scenario: {sc.name}")
    print(f"table: {tab.x.size} x-rows x {tab.y.size} shifts = {n_points} (x, y) solves, "
          f"{len(pickle.dumps(tab)) / 1e6:.2f} MB pickled")
    print(f"build time: median of 5 = {med:.3f} s (min {min(times):.3f}, max {max(times):.3f}); "
          f"first call in process {first:.3f} s")
    print(f"per (x, y) contact solve incl. sections, Hertz and Kalker: {med / n_points * 1e6:.1f} us")
    pair = api.wheel_rail_pair(sc)
    rrd = rolling_radius_difference(pair)
    print(f"plain track equivalent conicity (EN 15302, 3 mm): integral {equivalent_conicity(rrd, 0.003):.4f}, "
          f"harmonic {equivalent_conicity(rrd, 0.003, method='harmonic'):.4f}")
    rep = api.contact_report(sc)
    for t in rep.transfers:
        print(f"  y = {t.lateral_shift_m * 1e3:+.0f} mm: transfer at x = "
              f"{(t.transfer_x_m or float('nan')) * 1e3:.1f} mm, jump lateral {(t.jump_lateral_m or np.nan) * 1e3:+.1f}"
              f" mm, vertical {(t.jump_vertical_m or np.nan) * 1e3:+.2f} mm")


if __name__ == "__main__":
    args = sys.argv[1:]
    default = str(Path(__file__).resolve().parents[1] / "scenarios" / "no12_main_facing.toml")
    if "--designs" in args:
        k = args.index("--designs")
        rest = args[k + 1:]
        designs(args[0] if k > 0 else default, rest[0], int(rest[1]) if len(rest) > 1 else 20)
    else:
        main(args[0] if args else default)
