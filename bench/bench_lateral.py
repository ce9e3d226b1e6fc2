"""Lateral track response above 300 Hz with the creep: step convergence and cost of the lateral models (issue 9
item 2; docs/dynamics.md 12.10).

The default No. 12 crossing (80 km/h, facing) on the flexible track with three lateral models, each at the RK4
step 1e-4 s and at half of it:

- ``modes_800hz``: the default (lateral/torsional modes to 800 Hz, steady creep; receptance valid to 300 Hz);
- ``2500hz_steady``: lateral modes to 2.5 kHz with their static correction, steady creep (the second-order
  alternative of session 5: receptance valid through the pinned-pinned band, not step-converged at 1e-4 s);
- ``modes_2500hz``: the same with the relaxed lateral creepage (``track.creep_relaxation``; scenario key
  ``track.lateral_model = "modes_2500hz"``).

Reported per run: the lateral force maxima of the stock and the frog side (raw, the kernel's recorded force) and
their change at half the step (the criterion: 2 %), the RMS above 300 Hz (4th-order Butterworth high-pass,
forward-backward; the largest over the four wheelsets), the frog-side vertical maximum, kernel evaluations per
call, CPU time of the whole run (``time.process_time``) and the load average.

Run: ``taskset -c 0 python bench/bench_lateral.py [--json out.json] [--models a,b]``.
"""

from __future__ import annotations

import argparse
import json
import os
import time

import numpy as np

MODELS = ("modes_800hz", "2500hz_steady", "modes_2500hz")


def track_for(name: str):
    from frogmbs.model.track import FlexibleTrack

    if name == "modes_800hz":
        return FlexibleTrack()
    if name == "2500hz_steady":
        return FlexibleTrack(f_cut_lateral=2500.0, lateral_static_correction=True)
    if name == "modes_2500hz":
        return FlexibleTrack(f_cut_lateral=2500.0, lateral_static_correction=True, creep_relaxation=True)
    raise SystemExit(f"--models: unknown model {name!r}; allowed: {', '.join(MODELS)}")


def high_pass_rms(F: np.ndarray, dt: float, f_hp: float = 300.0) -> float:
    """Largest RMS over the wheelsets of ``F`` (n, 4) above ``f_hp``. [N]"""
    from scipy.signal import butter, sosfiltfilt

    sos = butter(4, f_hp, "highpass", fs=1.0 / dt, output="sos")
    return float(max(np.sqrt(np.mean(sosfiltfilt(sos, F[:, j]) ** 2)) for j in range(F.shape[1])))


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--json", default=None)
    ap.add_argument("--models", default=",".join(MODELS))
    ap.add_argument("--speed", type=float, default=80.0, help="[km/h]")
    args = ap.parse_args(argv)

    from frogmbs.contact.pair import WheelRailPair
    from frogmbs.contact.tables import build_contact_table
    from frogmbs.geometry.frog import FrogDesign, FrogGeometry
    from frogmbs.model.parameters import SolverSettings
    from frogmbs.simulation.simulator import Simulator

    pair = WheelRailPair.from_track()
    table = build_contact_table(FrogGeometry(FrogDesign(), pair.rail_top), pair)
    speed = args.speed / 3.6
    out: dict = {"speed_m_s": speed, "runs": {}}
    for name in args.models.split(","):
        ft = track_for(name)
        Simulator(track=ft).run(table, speed, duration=0.01)  # reduced track built and cached, JIT
        rows = {}
        for h in (1e-4, 5e-5):
            c0 = time.process_time()
            r = Simulator(track=ft, solver_settings=SolverSettings(step_size=h)).run(table, speed)
            cpu = time.process_time() - c0
            dt = float(np.median(np.diff(r.t)))
            Fy = r.force_lateral
            rows[h] = {"status": r.status, "cpu_s": cpu, "load_average": os.getloadavg()[0],
                       "stock_lateral_max_N": float(np.max(np.abs(Fy[:, :, 0]))),
                       "frog_lateral_max_N": float(np.max(np.abs(Fy[:, :, 1]))),
                       "stock_lateral_hp300_rms_N": high_pass_rms(Fy[:, :, 0], dt),
                       "frog_lateral_hp300_rms_N": high_pass_rms(Fy[:, :, 1], dt),
                       "frog_vertical_max_N": float(np.max(r.force_vertical[:, :, 1])),
                       "kernel_evaluations_per_call": r.info["flexible_track"]["static_correction"]["per_call"],
                       "modes": r.info["flexible_track"]["modes"]}
            m = rows[h]
            print(f"{name:14s} h = {h:.0e} s: {r.status}; Y stock {m['stock_lateral_max_N'] / 1e3:.3f} kN, "
                  f"Y frog {m['frog_lateral_max_N'] / 1e3:.3f} kN, RMS > 300 Hz stock "
                  f"{m['stock_lateral_hp300_rms_N']:.1f} N / frog {m['frog_lateral_hp300_rms_N']:.1f} N, Q frog "
                  f"{m['frog_vertical_max_N'] / 1e3:.2f} kN; {m['kernel_evaluations_per_call']:.2f} kernel "
                  f"evaluations a call; CPU {cpu:.2f} s (load {m['load_average']:.1f}); modes {m['modes']}",
                  flush=True)
        a, b = rows[1e-4], rows[5e-5]
        conv = {k: a[k] / b[k] - 1.0 for k in ("stock_lateral_max_N", "frog_lateral_max_N", "frog_vertical_max_N")}
        print(f"{name:14s} 1e-4 s against 5e-5 s: " + ", ".join(f"{k} {100 * v:+.2f} %" for k, v in conv.items()),
              flush=True)
        out["runs"][name] = {"1e-4": a, "5e-5": b, "change_at_1e-4_vs_5e-5": conv}
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(out, fh, indent=2, default=float)
    return out


if __name__ == "__main__":
    main()
