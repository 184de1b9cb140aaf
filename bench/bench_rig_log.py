#!/usr/bin/env python3
"""The operating-point path on a long log (issue 19's target: 14 h of 1 Hz
data through it in under 5 s): the real Volve log (14 h at 4 s; the shipped
4 h 27 min cut when ../shared is not there, tiled to 14 h) resampled to
1 Hz by linear interpolation, through drillcpp.rig_log.sense (rig states,
tare, mu per off-bottom window, WOB, torque on bit with the string at each
depth, the bit-rock fit per 5 m bin, the formation log). Prints the
median of 3 runs, the read time apart; exits 1 beyond the target."""
import sys
import time
import warnings
from pathlib import Path

import numpy as np

import drillcpp as dc
from drillcpp.rig_log import sense
from drillcpp.rigstate import read_rig_log

ROOT = Path(__file__).resolve().parents[1]
TARGET_S = 5.0
HOURS = 14.0


def one_hertz_log() -> tuple[dict, float, str]:
    real = ROOT.parent / "shared" / "data" / "real" / "volve_TSPP3_F-9A_2009-07-03_4s.csv"
    src = real if real.exists() else ROOT / "examples" / "real" / "volve_f9a_4s.csv"
    t0 = time.perf_counter()
    log = read_rig_log(str(src), str(ROOT / "examples" / "real" / "volve_f9a_4s.map.toml"))
    read_s = time.perf_counter() - t0
    t = np.asarray(log["t_s"]) - log["t_s"][0]
    span = t[-1] + 4.0
    reps = int(np.ceil(HOURS * 3600 / span))
    t1 = np.arange(0.0, HOURS * 3600.0, 1.0)
    out = {"t_s": t1}
    for k, v in log.items():
        if k == "t_s":
            continue
        v = np.asarray(v, dtype=float)
        tiled = np.concatenate([v] * reps)
        tt = np.concatenate([t + i * span for i in range(reps)])
        if k in ("bit_depth_m", "hole_depth_m"):  # each copy drilled on below the last
            step = np.nanmax(v) - np.nanmin(v)
            tiled = np.concatenate([v + i * step for i in range(reps)])
        out[k] = np.interp(t1, tt, tiled)
    return out, read_s, src.name


def main() -> int:
    log, read_s, name = one_hertz_log()
    case = dc.Case.load(str(ROOT / "cases" / "volve_f9a.toml"))
    times = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for _ in range(3):
            t0 = time.perf_counter()
            res = sense(log, case)
            times.append(time.perf_counter() - t0)
    med = float(np.median(times))
    n = len(log["t_s"])
    print(f"rig log, operating-point path: {n} rows of 1 Hz ({n / 3600:.1f} h, from {name}) in {med:.2f} s "
          f"(median of 3; {1e6 * med / n:.1f} us per row; target {TARGET_S:.0f} s); reading the 4 s file took "
          f"{read_s:.2f} s; mu_k {res.summary['mu_kinetic']:.3f} from {res.summary['windows']} windows, fit: "
          f"{res.summary['reason']}")
    return 0 if med < TARGET_S else 1


if __name__ == "__main__":
    sys.exit(main())
