"""A straightforward NumPy implementation of the same scheme as the benchmark
case (bench/bench.cpp): two sections on the characteristic grid, viscous and
Coulomb-inclusion source at every node, exact shift, the impedance junction,
PI top drive with set-point filter (implicit), free bit. For the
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
    G, rho = 79.3e9, 7850.0
    secs = [(1550.0, 0.127, 0.1086), (200.0, 0.1715, 0.0714)]
    c = math.sqrt(G / rho)
    travel = sum(L for L, _, _ in secs) / c
    dt = travel / a.cells
    cells = [max(1, round(L / c / dt)) for L, _, _ in secs]
    zeta = [math.pi * (od ** 4 - idd ** 4) / 32 * math.sqrt(G * rho) for _, od, idd in secs]
    n = [k + 1 for k in cells]
    alpha = [np.zeros(k) for k in n]
    beta = [np.zeros(k) for k in n]
    cap = [np.full(k, 1e-4) for k in n]
    ev, wc, mus, muk = math.exp(-0.02 * dt), 0.1, 0.42, 0.29
    J, kp, ki, tf = 2900.0, 38e3, 100e3, 1.0
    w_td = integ = filt = 0.0
    gain = 1 - math.exp(-dt / tf)
    Z = zeta[1] / zeta[0]
    steps = int(round(a.duration / dt))
    for s in range(steps):
        t = (s + 1) * dt
        for i in range(2):
            w = 0.5 * (alpha[i] + beta[i])
            ws = ev * w
            aw = np.abs(ws)
            capk = np.where(aw <= wc, mus * cap[i], np.minimum(muk * cap[i], aw))
            d = ws - w - np.clip(ws, -capk, capk)
            alpha[i][1:] = alpha[i][:-1] + d[:-1]
            beta[i][:-1] = beta[i][1:] + d[1:]
        # junction
        aa, bb = alpha[0][-1], beta[1][0]
        beta[0][-1] = ((1 - Z) * aa + 2 * Z * bb) / (1 + Z)
        alpha[1][0] = (2 * aa - (1 - Z) * bb) / (1 + Z)
        # PI top drive, implicit in the new speed
        sp = min(t / 5.0, 1.0) * 65 * math.pi / 30
        filt += gain * (sp - filt)
        b0 = beta[0][0]
        h = dt / J
        w_td = (w_td + h * (kp * filt + ki * integ + zeta[0] * b0)) / (1 + h * (kp + zeta[0]))
        integ += dt * (filt - w_td)
        alpha[0][0] = 2 * w_td - b0
        beta[1][-1] = alpha[1][-1]  # free bit
    wall = time.perf_counter() - t_start
    nodes = sum(n)
    print(json.dumps({"case": "paper_1750m", "impl": "numpy", "cells": sum(cells),
                      "ns_per_cell_update": wall / (steps * nodes) * 1e9, "realtime_factor": a.duration / wall,
                      "wall_s": wall, "checksum": float(alpha[1].sum())}))


if __name__ == "__main__":
    main()
