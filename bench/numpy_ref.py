"""A straightforward NumPy implementation of the same scheme (source step with
Coulomb inclusion, exact shift, junction, top speed and free bit), for the
whole-process speed comparison in `make bench`. Prints one JSON line."""
import argparse
import json
import math
import time

import numpy as np


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--cells", type=int, default=1000)
    p.add_argument("--duration", type=float, default=20.0)
    a = p.parse_args()
    t_start = time.perf_counter()
    L, c = 1750.0, math.sqrt(79.3e9 / 7850)
    n = a.cells + 1
    dt = L / c / a.cells
    steps = int(round(a.duration / dt))
    alpha, beta = np.zeros(n), np.zeros(n)
    cap = np.full(n, 1e-4)
    ev, wc, mus, muk = math.exp(-0.02 * dt), 0.1, 0.42, 0.29
    zeta = 1.0
    for s in range(steps):
        w = 0.5 * (alpha + beta)
        ws = ev * w
        aw = np.abs(ws)
        capk = np.where(aw <= wc, mus * cap, np.minimum(muk * cap, aw))
        d = ws - w - np.clip(ws, -capk, capk)
        alpha[1:] = alpha[:-1] + d[:-1]
        beta[:-1] = beta[1:] + d[1:]
        alpha[0] = 2.0 * min(1.0, s * dt) - beta[0]  # top drive speed ramp
        beta[-1] = alpha[-1]  # free bit
    wall = time.perf_counter() - t_start
    print(json.dumps({"case": "paper_1750m", "impl": "numpy", "cells": a.cells,
                      "ns_per_cell_update": wall / (steps * n) * 1e9, "realtime_factor": a.duration / wall,
                      "wall_s": wall, "checksum": float(alpha.sum())}))


if __name__ == "__main__":
    main()
