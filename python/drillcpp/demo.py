"""`drillcpp demo` / `make demo`: the paper's self-tuning run end to end (§IV),
one step beyond it: the side friction is not assumed known.

Truth: the simulator on a fine grid (1 m cells) on the shipped 1750 m case.
Measurements: top-drive speed and surface torque at 100 Hz with 1% noise.
Observer: the case's resolution (2.5 m cells), started from wrong side-friction
guesses (0.3, 0.2) and bit-rock guesses at half the truth; the supervisor tunes
mu_s, mu_k off bottom during the first 30 s, freezes them when the block moves,
and tunes a1, a2 on bottom."""
from __future__ import annotations

import json
import os
import time
from importlib import resources

import numpy as np

from .case import RPM, Case, ObserverSettings
from .estimate import measurement_matrix
from .observer import EST_COLUMNS, Observer
from .simulator import COLUMNS, simulate

NOISE = 0.01
TRUTH_OMEGA_C = 0.05  # rad/s; the case (and the observer) use 0.1
INITIAL = dict(mu_static=0.3, mu_kinetic=0.2, a1_fraction=0.5, a2_fraction=0.5)


def default_case_path() -> str:
    return str(resources.files("drillcpp").joinpath("cases", "paper_1750m.toml"))


def run(case_path: str | None = None, duration_s: float = 150.0, truth_cell_m: float = 1.0, seed: int = 1):
    """Returns (truth array, estimate array, summary dict)."""
    case = Case.load(case_path or default_case_path())
    truth_case = case.copy()
    truth_case.numerics.cell_size_m, truth_case.numerics.cells = truth_cell_m, None
    # The truth's own friction details: a sharper static/kinetic switch than the
    # observer's model assumes.
    truth_case.friction.omega_threshold_rad_s = TRUTH_OMEGA_C
    truth = simulate(truth_case, duration_s)
    a1, a2 = case.bit.coefficients()
    rng = np.random.default_rng(seed)
    log = {c: truth[:, i].copy() for i, c in enumerate(COLUMNS)}
    for k in ("omega_td_rad_s", "tau_top_Nm"):
        log[k] *= 1 + NOISE * rng.standard_normal(len(truth))
    # What a rig provides: surface speed and torque, block velocity and weight on
    # bit (it changes the soft-string normal force); the observer tracks bit and
    # hole depth itself from the case's starting depths.
    data = {k: log[k] for k in ("t_s", "omega_td_rad_s", "tau_top_Nm", "rop_m_s", "wob_N")}
    case.observer = ObserverSettings(mu_static=INITIAL["mu_static"], mu_kinetic=INITIAL["mu_kinetic"],
                                     a1_N=INITIAL["a1_fraction"] * a1, a2_Nm=INITIAL["a2_fraction"] * a2,
                                     input="surface-torque")
    meas, case = measurement_matrix(case, data)
    with Observer(case) as obs:
        t0 = time.perf_counter()
        est = obs.run(meas)
        wall = time.perf_counter() - t0
        phases = obs.phase_log()
    settled = truth[:, 0] > duration_s - 30.0
    summary = {
        "mu_static": {"truth": case_friction(truth_case)[0], "estimate": float(est[-1, 5])},
        "mu_kinetic": {"truth": case_friction(truth_case)[1], "estimate": float(est[-1, 6])},
        "a1_N": {"truth": a1, "estimate": float(est[-1, 7])},
        "a2_Nm": {"truth": a2, "estimate": float(est[-1, 8])},
        "omega_bit_rms_error_rad_s": float(np.sqrt(np.mean((est[settled, 2] - truth[settled, 4]) ** 2))),
        "omega_bit_mean_rad_s": float(np.mean(truth[settled, 4])),
        "tau_bit_mean_error_Nm": float(np.mean(est[settled, 3]) - np.mean(truth[settled, 5])),
        "realtime_factor": float(duration_s / wall),
        "phases": [{"t_s": t, "phase": p} for t, p in phases],
        "settings": {"noise": NOISE, "sample_rate_Hz": 100, "truth_cell_m": truth_cell_m,
                     "truth_omega_c_rad_s": TRUTH_OMEGA_C,
                     "observer_cells": int(obs.nodes - len(case.sections)), "initial": INITIAL,
                     "input": "surface-torque"},
    }
    return truth, est, summary


def case_friction(case: Case):
    return case.friction.mu_static, case.friction.mu_kinetic


def plot(path: str, truth: np.ndarray, est: np.ndarray, summary: dict) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t = truth[:, 0]
    fig, ax = plt.subplots(5, 1, figsize=(9, 12), sharex=True)
    ax[0].plot(t, truth[:, 5] / 1e3, color="0.55", label="truth")
    ax[0].plot(t, est[:, 3] / 1e3, color="C3", lw=0.9, label="estimate")
    ax[0].set_ylabel("BHA torque [kN m]")
    ax[1].plot(t, truth[:, 4] / RPM, color="0.55", label="truth")
    ax[1].plot(t, est[:, 2] / RPM, color="C3", lw=0.9, label="estimate")
    ax[1].set_ylabel("BHA RPM")
    for k, (key, col, scale, name) in enumerate([("a1_N", 7, 1e6, "a1 [MN]"), ("a2_Nm", 8, 1e3, "a2 [kN m]")]):
        ax[2].plot(t, est[:, col] / scale, color=f"C{k}", label=f"{name} estimate")
        ax[2].axhline(summary[key]["truth"] / scale, color=f"C{k}", ls="--", lw=0.8, label=f"{name} truth")
    ax[2].set_ylabel("bit-rock")
    for k, (key, col) in enumerate([("mu_static", 5), ("mu_kinetic", 6)]):
        ax[3].plot(t, est[:, col], color=f"C{k}", label=f"{key} estimate")
        ax[3].axhline(summary[key]["truth"], color=f"C{k}", ls="--", lw=0.8, label=f"{key} truth")
    ax[3].set_ylabel("side friction")
    ax[4].plot(t, truth[:, 6] * 3600, color="C2")
    ax[4].set_ylabel("ROP [m/h]")
    ax[4].set_xlabel("time [s]")
    for a in ax[:4]:
        a.legend(loc="upper left", fontsize=8, ncol=2)
    for tt, name in [(p["t_s"], p["phase"]) for p in summary["phases"]]:
        ax[0].axvline(tt, color="0.8", lw=0.6)
        ax[0].text(tt, ax[0].get_ylim()[1], " " + name, rotation=90, va="top", fontsize=6, color="0.4")
    ax[0].set_title("drillcpp self-tuning run: 1750 m string, 65 RPM, off bottom then drilling")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def table(summary: dict) -> str:
    rows = [f"{'':20s}{'truth':>14s}{'estimate':>14s}{'error':>9s}"]
    for k in ("mu_static", "mu_kinetic", "a1_N", "a2_Nm"):
        tr, es = summary[k]["truth"], summary[k]["estimate"]
        rows.append(f"{k:20s}{tr:14.5g}{es:14.5g}{100 * (es / tr - 1):8.1f}%")
    rows.append(f"{'bit RPM rms error':20s}{'':14s}{summary['omega_bit_rms_error_rad_s'] / RPM:11.2f} RPM"
                f"  (mean bit speed {summary['omega_bit_mean_rad_s'] / RPM:.1f} RPM, last 30 s)")
    rows.append(f"{'realtime factor':20s}{'':14s}{summary['realtime_factor']:14.0f}")
    return "\n".join(rows)


def run_demo(out_dir: str = "out", duration_s: float = 150.0, case_path: str | None = None) -> dict:
    if not (duration_s > 0):
        raise ValueError(f"--duration must be > 0, got {duration_s}")
    os.makedirs(out_dir, exist_ok=True)
    truth, est, summary = run(case_path, duration_s)
    from .cli import write_csv
    series = np.column_stack([truth[:, [0, 4, 5, 6, 8]], est[:, 1:9], est[:, 9]])
    write_csv(os.path.join(out_dir, "demo_timeseries.csv"),
              ["t_s", "omega_bit_true_rad_s", "tau_bit_true_Nm", "rop_m_s", "on_bottom"]
              + [f"{c}" for c in EST_COLUMNS[1:9]] + ["phase"], series)
    plot(os.path.join(out_dir, "demo.png"), truth, est, summary)
    with open(os.path.join(out_dir, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
    print(table(summary))
    print("phases: " + ", ".join(f"{p['phase']} at {p['t_s']:.1f} s" for p in summary["phases"]))
    print(f"wrote {out_dir}/demo.png, {out_dir}/demo_timeseries.csv, {out_dir}/summary.json")
    return summary
