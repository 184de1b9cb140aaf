"""A straightforward NumPy implementation of the same scheme as the benchmark
case (bench/bench.cpp): two sections on the characteristic grid, viscous and
Coulomb-inclusion source at every node, exact shift, the impedance junction,
PI top drive with set-point filter (implicit), free bit. For the
whole-process speed comparison in `make bench` (prints one JSON line), and an
independent implementation the tests compare the library with
(tests/test_references.py)."""
import argparse
import json
import math
import time

import numpy as np

# The benchmark case: 1750 m string of two sections (same G, rho), PI top drive
# to 65 RPM over 5 s, friction capacity CAP (rad/s per step per unit mu) at every node.
G, RHO = 79.3e9, 7850.0
SECTIONS = [(1550.0, 0.127, 0.1086), (200.0, 0.1715, 0.0714)]  # length, od, id (m)
K_T, OMEGA_C, MU_S, MU_K, CAP = 0.02, 0.1, 0.42, 0.29, 1e-4
J_TD, KP, KI, FILTER_S = 2900.0, 38e3, 100e3, 1.0
SETPOINT = 65 * math.pi / 30  # rad/s, reached at 5 s


def grid(cells):
    """(dt, cells per section, zeta per section) of the characteristic grid."""
    c = math.sqrt(G / RHO)
    travel = sum(L for L, _, _ in SECTIONS) / c
    dt = travel / cells
    n = [max(1, round(L / c / dt)) for L, _, _ in SECTIONS]
    zeta = [math.pi * (od ** 4 - idd ** 4) / 32 * math.sqrt(G * RHO) for _, od, idd in SECTIONS]
    return dt, n, zeta


COUPLING, STRIDE = 0.5, 16  # sub-lattice coupling (cpp/wave_solver.hpp kSublattice*)


def uncheck(p):
    """Damps the two-cell zigzag of p (one section) in place: cpp/wave_solver.cpp couple_sublattices."""
    c = p[:-2] + p[2:] - 2.0 * p[1:-1]  # second difference at nodes 1 .. m-2
    cm, c0, cp = c[:-2], c[1:-1], c[2:]  # at nodes 2 .. m-3, around k
    lo = np.minimum(c0, -np.maximum(cm, cp))
    hi = np.maximum(c0, -np.minimum(cm, cp))
    q = np.zeros(p.size + 2)  # padded: node k is q[k + 1]
    q[3:-3] = -0.25 * (np.maximum(lo, 0.0) + np.minimum(hi, 0.0))
    q[[1, 2, -3, -2]] = 0.0  # two nodes at each end
    p += 0.25 * COUPLING * (q[:-2] + q[2:] - 2.0 * q[1:-1])


def simulate(cells=1000, duration=20.0, record=False):
    """Runs the scheme; returns (steps, top-drive speed per step or None, alpha, beta per section)."""
    dt, cells_per, zeta = grid(cells)
    n = [k + 1 for k in cells_per]
    alpha = [np.zeros(k) for k in n]
    beta = [np.zeros(k) for k in n]
    cap = [np.full(k, CAP) for k in n]
    ev, wc, mus, muk = math.exp(-K_T * dt), OMEGA_C, MU_S, MU_K
    J, kp, ki, tf = J_TD, KP, KI, FILTER_S
    w_td = integ = filt = 0.0
    gain = 1 - math.exp(-dt / tf)
    Z = zeta[1] / zeta[0]
    steps = int(round(duration / dt))
    history = np.empty(steps) if record else None
    for s in range(steps):
        t = (s + 1) * dt
        if (s + 1) % STRIDE == 0:
            for i in range(2):
                if alpha[i].size >= 5:
                    uncheck(alpha[i])
                    uncheck(beta[i])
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
        sp = min(t / 5.0, 1.0) * SETPOINT
        filt += gain * (sp - filt)
        b0 = beta[0][0]
        h = dt / J
        w_td = (w_td + h * (kp * filt + ki * integ + zeta[0] * b0)) / (1 + h * (kp + zeta[0]))
        integ += dt * (filt - w_td)
        alpha[0][0] = 2 * w_td - b0
        beta[1][-1] = alpha[1][-1]  # free bit
        if record:
            history[s] = w_td
    return steps, history, alpha, beta


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--cells", type=int, default=1000)
    p.add_argument("--duration", type=float, default=20.0)
    a = p.parse_args()
    t_start = time.perf_counter()
    steps, _, alpha, _ = simulate(a.cells, a.duration)
    wall = time.perf_counter() - t_start
    _, cells_per, _ = grid(a.cells)
    nodes = sum(k + 1 for k in cells_per)
    print(json.dumps({"case": "paper_1750m", "impl": "numpy", "cells": sum(cells_per),
                      "ns_per_cell_update": wall / (steps * nodes) * 1e9, "realtime_factor": a.duration / wall,
                      "wall_s": wall, "checksum": float(alpha[1].sum())}))


if __name__ == "__main__":
    main()
