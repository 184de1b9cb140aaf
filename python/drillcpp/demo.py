"""`drillcpp demo` / `make demo`: the paper's self-tuning run end to end (§IV),
one step beyond it: the side friction is not assumed known, and the truth is
the coupled axial-torsional model the paper tested its observer on.

Truth: the simulator on a fine grid (1 m cells) on the shipped coupled case
cases/paper_1750m_coupled.toml: axial waves and the regenerative depth-of-cut
bit (docs/MODEL.md §12), block velocity from the ROP schedule.
Measurements, as a rig has them: top-drive speed and surface torque at 100 Hz
with 1% noise, block velocity, surface WOB (static hook load minus hook load),
bit depth from the block position and hole depth the deepest bit depth so far.
Observer: torsional, with the rate law (as in the paper), at the case's
resolution (2.5 m cells), started from wrong side-friction guesses (0.3, 0.2)
and bit-rock guesses at half the truth; the supervisor tunes mu_s, mu_k off
bottom during the first 30 s, freezes them when the block moves, and tunes
a1, a2 on bottom. docs/DEMO.md explains the estimates against the truth.

Then the driller's question on the tuned model (the case with the observer's
final mu_s, mu_k, a1, a2): the stick-slip map over set point and WOB, the PI
against the impedance controller (drillcpp.sweeps, docs/CONTROLLERS.md).

run() returns the data (truth, estimates, summary); run_demo() writes them to a
directory; the CLI (`drillcpp demo`) prints table(summary)."""
from __future__ import annotations

import json
import os
import time
import warnings
from importlib import resources

from typing import Any

import numpy as np

from . import io, sweeps
from ._ffi import DrillcppWarning, InvalidInputError, MissingDependencyError
from ._table import COLUMNS, EST_COLUMNS, Table
from .case import Case, ObserverSettings, bit_coefficients
from .estimate import measurement_matrix, settled_estimates, with_estimates
from .formation import COLUMNS as FORMATION_COLUMNS
from .formation import bit_radius, formation_log
from .observer import FLAGS, HEALTH, Observer
from .operating_points import status_text as op_status_text
from .plotting import check_plot_path, plot_demo, plot_formation, plot_maps
from .rig_log import ROW_COLUMNS, sense
from .rigstate import write_state_rows
from .simulator import Simulator, simulate
from .units import RPM

NOISE = 0.01          # relative measurement noise on surface speed and torque (1 %)
TRUTH_OMEGA_C = 0.05  # rad/s; the case (and the observer) use 0.1
DURATION_S = 300.0    # long enough for the bit law's estimates to settle on the coupled truth
WINDOW_S = 30.0       # the scoring window at the end of the run
INITIAL = dict(mu_static=0.3, mu_kinetic=0.2, a1_fraction=0.5, a2_fraction=0.5)
#: The a1/a2 split counts as settled when, over the scoring window, no row has an estimate
#: at its bound (the observer's at_bound flag) and a1, a2 each vary by less than this
#: fraction of their mean (split_verdict).
SPLIT_SPREAD = 0.1
#: What the observer is given (the rig's channels, docs/DEMO.md).
MEASURED = ("t_s", "omega_td_rad_s", "tau_top_Nm", "rop_m_s", "wob_N", "bit_depth_m", "hole_depth_m")
#: The demo's time-series CSV: truth columns, then the estimates.
SERIES_TRUTH = {"t_s": "t_s", "omega_bit_true_rad_s": "omega_bit_rad_s", "tau_bit_true_Nm": "tau_bit_Nm",
                "rop_m_s": "rop_m_s", "on_bottom": "on_bottom", "v_bit_true_m_s": "v_bit_m_s",
                "wob_bit_true_N": "wob_N", "hook_load_N": "hook_load_N"}
SERIES_EST = EST_COLUMNS[1:10]  # omega_td_est_rad_s .. a2_Nm, phase
#: The demo's stick-slip map: set points [RPM], ROPs [m/h], the controllers compared.
MAP_RPM = tuple(range(40, 201, 20))
# Over ROP, not WOB: the map converts WOB to ROP through the tuned bit law, and
# on the coupled truth the observer's a1 is biased towards 0 (docs/DEMO.md), so
# a WOB axis would ask for absurd ROPs.
MAP_ROP_M_H = tuple(range(10, 61, 5))
MAP_CONTROLLERS = ("pi", "impedance")


def default_case_path() -> str:
    """The shipped case of the demo (cases/paper_1750m_coupled.toml inside the package)."""
    return str(resources.files("drillcpp").joinpath("cases", "paper_1750m_coupled.toml"))


def observer_case(case: Case) -> Case:
    """The observer's model of a (possibly coupled) case: torsional, the rate law
    with the same a1, a2 (as the paper's observer); a copy."""
    oc = case.copy()
    oc.axial.enabled = False
    oc.bit.model = "rate"
    return oc


def rig_channels(truth: Table, static_hook_load_N: float, bit_depth_m: float, hole_depth_m: float,
                 rng: np.random.Generator, noise: float = NOISE) -> dict[str, np.ndarray]:
    """What a rig measures of the truth (a Table of COLUMNS): speed and surface torque
    with relative noise, the block velocity (rop_m_s), the surface WOB (the static
    hook load minus the hook load: the hook load off bottom minus the hook load),
    the bit depth from the block position (the string taken as rigid, from
    bit_depth_m) and the hole depth, the deepest bit depth so far (from hole_depth_m)."""
    log = {k: np.array(truth[k], dtype=np.float64) for k in ("t_s", "omega_td_rad_s", "tau_top_Nm", "rop_m_s")}
    for k in ("omega_td_rad_s", "tau_top_Nm"):
        log[k] *= 1 + noise * rng.standard_normal(len(log[k]))
    log["wob_N"] = static_hook_load_N - np.asarray(truth["hook_load_N"])
    t, v = log["t_s"], log["rop_m_s"]
    depth = bit_depth_m + np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))])
    log["bit_depth_m"] = depth
    log["hole_depth_m"] = np.maximum(np.maximum.accumulate(depth), hole_depth_m)
    return log


def simulate_truth(case: Case, duration_s: float) -> tuple[Table, float]:
    """The truth's Table and its static hook load [N]."""
    with Simulator(case) as sim:
        return sim.run_for(duration_s), sim.info("static_hook_load")


def apparent_a1(t: Table, omega_c: float) -> float:
    """The a1 [N] the truth itself shows over a window of samples t: the least-squares
    slope of its torque on bit against phi = block velocity / bit speed, over the
    samples whose bit turns faster than omega_c (those the observer's law uses)."""
    w = t["omega_bit_rad_s"] > omega_c
    phi = t["rop_m_s"][w] / t["omega_bit_rad_s"][w]
    if w.sum() < 2 or np.std(phi) == 0:
        return float("nan")
    return float(np.polyfit(phi, t["tau_bit_Nm"][w], 1)[0])


def _coupled(case: Case) -> dict[str, Any]:
    """The truth model's description for the summary."""
    d: dict[str, Any] = {"axial": bool(case.axial.enabled), "bit_model": str(case.bit.model)}
    if case.axial.enabled:
        d.update(axial_damping_1_s=float(case.axial.damping_1_s), axial_top=str(case.axial.top))
    if case.bit.model == "depth-of-cut":
        d.update(blades=int(case.bit.blades), cutting_ratio_zeta=float(case.bit.cutting_ratio_zeta))
    return d


def run(case_path: str | None = None, duration_s: float = DURATION_S, truth_cell_m: float = 1.0,
        seed: int = 1) -> tuple[Table, Table, dict[str, Any]]:
    """Simulates the truth for duration_s [s] on a grid of truth_cell_m [m] cells,
    measures it as a rig does (rig_channels, noise seed), runs the torsional
    observer on it; returns (truth, a Table of COLUMNS; estimates, a Table of
    EST_COLUMNS; summary, a dict of truth against final estimate per parameter
    and of the bit law's level, the bit-speed error [rad/s], the realtime
    factor, the phases, the truth model, the mismatch diagnostics and notes)."""
    case = Case.load(case_path or default_case_path())
    truth_case = case.copy()
    truth_case.numerics.cell_size_m = truth_cell_m  # replaces any numerics.cells (one of the two)
    # The truth's own friction details: a sharper static/kinetic switch than the
    # observer's model assumes.
    truth_case.friction.omega_threshold_rad_s = TRUTH_OMEGA_C
    truth, hook0 = simulate_truth(truth_case, duration_s)
    a1, a2 = case.bit.coefficients()
    data = rig_channels(truth, hook0, case.drilling.bit_depth_m, case.drilling.hole_depth_m,
                        np.random.default_rng(seed))
    case = observer_case(case)
    case.observer = ObserverSettings(mu_static=INITIAL["mu_static"], mu_kinetic=INITIAL["mu_kinetic"],
                                     a1_N=INITIAL["a1_fraction"] * a1, a2_Nm=INITIAL["a2_fraction"] * a2,
                                     input="surface-torque")
    meas, case = measurement_matrix(case, data)
    with Observer(case) as obs:
        t0 = time.perf_counter()
        est = obs.run(meas)
        wall = time.perf_counter() - t0
        phases = obs.phase_log()
    settled = truth["t_s"] > duration_s - WINDOW_S
    tr, es = truth[settled], est[settled]
    true_values = {"mu_static": truth_case.friction.mu_static, "mu_kinetic": truth_case.friction.mu_kinetic,
                   "a1_N": a1, "a2_Nm": a2}
    phi = float(np.mean(tr["rop_m_s"]) / np.mean(tr["omega_bit_rad_s"]))  # the window's operating point
    summary = {
        **{k: {"truth": v, "estimate": float(est[-1][k])} for k, v in true_values.items()},
        # the bit torque the law predicts at the window's mean ROP and bit speed
        "level_Nm": {"truth": a2 + a1 * phi, "estimate": float(est[-1]["a2_Nm"] + est[-1]["a1_N"] * phi)},
        "omega_bit_rms_error_rad_s": float(np.sqrt(np.mean((es["omega_bit_rad_s"] - tr["omega_bit_rad_s"]) ** 2))),
        "omega_bit_mean_rad_s": float(np.mean(tr["omega_bit_rad_s"])),
        "tau_bit_mean_Nm": float(np.mean(tr["tau_bit_Nm"])),
        "tau_bit_mean_error_Nm": float(np.mean(es["tau_bit_Nm"]) - np.mean(tr["tau_bit_Nm"])),
        "health_degraded_last_fraction": float(np.mean(es["health"] >= HEALTH.index("degraded"))),
        "realtime_factor": float(duration_s / wall),
        "phases": [{"t_s": t, "phase": p} for t, p in phases],
        "truth_model": _coupled(truth_case),
        "observer_model": {"axial": False, "bit_model": "rate"},
        "measured": list(MEASURED),
        "mismatch": _mismatch(tr, hook0, case.bit.omega_threshold_rad_s, a1),
        "settings": {"noise": NOISE, "sample_rate_Hz": 100, "truth_cell_m": truth_cell_m,
                     "truth_omega_c_rad_s": TRUTH_OMEGA_C, "window_s": WINDOW_S,
                     "observer_cells": int(obs.nodes - len(case.sections)), "initial": INITIAL,
                     "input": "surface-torque"},
    }
    summary["bit_split"] = split_verdict(es)
    summary["notes"] = notes(summary)
    return truth, est, summary


def split_verdict(es: Table) -> dict[str, Any]:
    """Whether the observer's own output over the window es (a Table of EST_COLUMNS)
    supports its a1/a2 split, from what a rig has (no truth): "trusted" is False when
    an estimate sat at its physical bound (the at_bound flag) on any row, or a1 or a2
    varied by SPLIT_SPREAD of its mean or more ("spread": (max - min) / |mean|)."""
    at_bound = float(np.mean((es["flags"].astype(np.int64) & FLAGS["at_bound"]) != 0))
    spread = {}
    for k in ("a1_N", "a2_Nm"):
        v = np.asarray(es[k])
        m = abs(float(np.mean(v)))
        spread[k] = float(np.ptp(v) / m) if m > 0 else (0.0 if np.ptp(v) == 0 else float("inf"))
    why = []
    if at_bound > 0:
        why.append(f"an estimate at its bound on {100 * at_bound:.0f} % of the window (flag at_bound)")
    why += [f"{k} varies by {100 * v:.0f} % of its mean" for k, v in spread.items() if not v < SPLIT_SPREAD]
    return {"trusted": not why, "at_bound_fraction": at_bound, "spread": spread,
            "reason": "; ".join(why) if why else f"no bound hit, a1 and a2 within {100 * SPLIT_SPREAD:.0f} %"}


def _mismatch(tr: Table, hook0: float, omega_c: float, a1: float) -> dict[str, float]:
    """Where the truth departs from the observer's assumptions over the window tr."""
    v, vb = tr["rop_m_s"], tr["v_bit_m_s"]
    surface = hook0 - tr["hook_load_N"]
    return {
        "v_bit_min_m_s": float(np.min(vb)), "v_bit_max_m_s": float(np.max(vb)),
        "v_bit_rms_minus_block_m_s": float(np.sqrt(np.mean((vb - v) ** 2))),
        "block_velocity_mean_m_s": float(np.mean(v)),
        "wob_surface_mean_N": float(np.mean(surface)), "wob_bit_mean_N": float(np.mean(tr["wob_N"])),
        "omega_bit_min_rad_s": float(np.min(tr["omega_bit_rad_s"])),
        "omega_bit_max_rad_s": float(np.max(tr["omega_bit_rad_s"])),
        "apparent_a1_N": apparent_a1(tr, omega_c),
        "apparent_a1_fraction": apparent_a1(tr, omega_c) / a1,
    }


def notes(s: dict[str, Any]) -> list[str]:
    """The summary's reading of the estimates against the truth, in words."""
    m = s["mismatch"]
    pct = lambda k: 100 * (s[k]["estimate"] / s[k]["truth"] - 1)
    out = [f"side friction: tuned off bottom, where the coupled truth is the torsional one (the block at rest): "
           f"mu_s {pct('mu_static'):+.1f} %, mu_k {pct('mu_kinetic'):+.1f} %"]
    if not s["truth_model"]["axial"]:
        return out
    out += [
        f"bit law level a2 + a1 v/omega at the window's operating point: {pct('level_Nm'):+.1f} % "
        "(observable, and it is what predicts the torque)",
        f"a1 {pct('a1_N'):+.0f} %, a2 {pct('a2_Nm'):+.0f} %: the split is biased by the model mismatch. The observer "
        "assumes the bit moves with the block and cuts V/omega per radian; in the coupled truth the bit advances "
        f"mostly while it turns (v_bit {m['v_bit_min_m_s'] * 3600:.0f} to {m['v_bit_max_m_s'] * 3600:.0f} m/h against "
        f"a block at {m['block_velocity_mean_m_s'] * 3600:.0f} m/h), so the depth of cut, hence the torque, hardly "
        "follows 1/omega over a torsional oscillation (bit "
        f"{m['omega_bit_min_rad_s'] / RPM:.0f} to {m['omega_bit_max_rad_s'] / RPM:.0f} RPM): the truth's own "
        "torque-on-V/omega slope is "
        f"{100 * m['apparent_a1_fraction']:.0f} % of pi a^2 eps. The estimator separates a1 from a2 by that slope, "
        "so a1 falls toward it and a2 carries the level",
        f"surface WOB {m['wob_surface_mean_N'] / 1e3:.1f} kN against {m['wob_bit_mean_N'] / 1e3:.1f} kN at the bit "
        "(the axial damping's drag on the moving string)",
    ]
    return out


def table(summary: dict[str, Any]) -> str:
    """The summary as a text table: truth, estimate and error [%] per parameter and
    of the bit law's level, the bit-speed error [RPM], the realtime factor and the notes."""
    rows = [f"{'':20s}{'truth':>14s}{'estimate':>14s}{'error':>9s}"]
    for k in ("mu_static", "mu_kinetic", "a1_N", "a2_Nm", "level_Nm"):
        tr, es = summary[k]["truth"], summary[k]["estimate"]
        rows.append(f"{k:20s}{tr:14.5g}{es:14.5g}{100 * (es / tr - 1):8.1f}%")
    rows.append(f"{'bit RPM rms error':20s}{'':14s}{summary['omega_bit_rms_error_rad_s'] / RPM:11.2f} RPM"
                f"  (mean bit speed {summary['omega_bit_mean_rad_s'] / RPM:.1f} RPM, last "
                f"{summary['settings']['window_s']:.0f} s)")
    rows.append(f"{'realtime factor':20s}{'':14s}{summary['realtime_factor']:14.0f}")
    v = summary.get("bit_split")
    if v:
        rows.append(f"a1/a2 split (from the observer's output, last {summary['settings']['window_s']:.0f} s): "
                    + ("settled" if v["trusted"] else "NOT trustworthy, only the level a2 + a1 v/omega is")
                    + f" ({v['reason']})")
    tm = summary["truth_model"]
    rows.append("truth: " + ("coupled axial-torsional, " if tm["axial"] else "torsional, ") + f"{tm['bit_model']} "
                "bit; observer: torsional, rate law")
    rows += [f"* {n}" for n in summary["notes"]]
    m = summary.get("map")
    if m:
        rows.append(f"stick-slip map of the tuned model ({len(m['rpm'])} x {len(m['rop_m_h'])} points, "
                    f"{m['wall_s']:.0f} s): stick-slip free (ssi < 1) set points [RPM] by ROP [m/h]")
        for ctrl, text in m["free_rpm"].items():
            rows.append(f"  {ctrl:11s} {text}")
    return "\n".join(rows)


def tuned_map(case: Case, est: Table, workers: int | None = None) -> tuple[dict[str, Any], dict[str, Any]]:
    """The stick-slip map of the case tuned with the estimates (drillcpp.estimate.with_estimates;
    a value that never settled keeps the case's, the summary's "estimates" has those
    used): ({controller: SweepResult}, a summary: grid, free set points per WOB, wall time)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DrillcppWarning)  # a short run: the summary says what was used
        used = settled_estimates(est)
    tuned = with_estimates(case, used)
    t0 = time.perf_counter()
    maps = sweeps.stick_slip_map(tuned, MAP_RPM, rop_m_h=MAP_ROP_M_H, top_drive=MAP_CONTROLLERS, workers=workers)
    wall = time.perf_counter() - t0
    free = {c: sweeps.format_ranges(sweeps.free_ranges(res)) for c, res in maps.items()}
    return maps, {"rpm": list(MAP_RPM), "rop_m_h": list(MAP_ROP_M_H), "free_rpm": free, "wall_s": wall,
                  "estimates": used,
                  "stick_slip_points": {c: int((r["ssi"] >= sweeps.SSI_BOUNDARY).sum()) for c, r in maps.items()}}


def figures_available(warn: bool = True) -> bool:
    """Whether the demo can draw its figures (matplotlib, the drillcpp[plot] extra).
    Without it, and with warn, one DrillcppWarning says that the figures are skipped
    and the results, CSV and JSON files are written all the same."""
    try:
        check_plot_path("demo.png")
    except MissingDependencyError as e:
        if warn:
            warnings.warn(f"{e}; the demo's figures are skipped (the results, CSV and JSON files are written)",
                          DrillcppWarning, stacklevel=2)
        return False
    return True


def run_demo(out_dir: str = "out", duration_s: float = DURATION_S, case_path: str | None = None,
             plots: bool | None = None) -> dict[str, Any]:
    """Runs the demo for duration_s [s] and writes demo.png, demo_timeseries.csv, the
    stick-slip map of the tuned model (map.png, map_pi.csv, map_impedance.csv) and
    summary.json to out_dir; returns the summary (run's, with "map") with "files", the
    paths written. The figures need drillcpp[plot] (matplotlib): plots None draws them
    when matplotlib is there, else skips them with one DrillcppWarning
    (figures_available); False skips them silently."""
    if not (duration_s > 0):
        raise InvalidInputError(f"--duration must be > 0, got {duration_s}")
    if plots is None:
        plots = figures_available()
    png = os.path.join(out_dir, "demo.png")
    if plots:
        check_plot_path(png)  # before the run
    os.makedirs(out_dir, exist_ok=True)
    truth, est, summary = run(case_path, duration_s)
    series = np.column_stack([truth[list(SERIES_TRUTH.values())], est[SERIES_EST]])
    csv = os.path.join(out_dir, "demo_timeseries.csv")
    io.write_table(csv, list(SERIES_TRUTH) + SERIES_EST, series)
    files = [csv]
    if plots:
        plot_demo(truth, est, summary, png)
        files.insert(0, png)
    # the map of the model the observer tuned (torsional, rate law), not of the coupled truth
    maps, summary["map"] = tuned_map(observer_case(Case.load(case_path or default_case_path())), est)
    for ctrl, res in maps.items():
        files.append(os.path.join(out_dir, f"map_{ctrl}.csv"))
        res.to_csv(files[-1])
    if plots:
        files.append(os.path.join(out_dir, "map.png"))
        plot_maps(maps, files[-1], title="stick-slip map of the tuned model (paper case, drilling on bottom)")
    js = os.path.join(out_dir, "summary.json")
    with open(js, "w") as f:
        json.dump(summary, f, indent=2)
    return {**summary, "files": files + [js]}


def run_formation_demo(out_dir: str = "out", case_path: str | None = None,
                       plots: bool | None = None) -> dict[str, Any]:
    """The formation log (drillcpp.formation) on cases/two_formations.toml: the
    truth drills from 60 MPa into 120 MPa rock at 1760 m MD; the observer's
    on-bottom a1, a2 become eps and the contact term per 0.5 m of bit depth,
    beside Teale's MSE. Writes formation_log.csv and formation_log.png to out_dir
    (the figure needs drillcpp[plot]; plots as in run_demo); returns {"files",
    "rows", "layers"}."""
    if plots is None:
        plots = figures_available()
    path = case_path or str(resources.files("drillcpp").joinpath("cases", "two_formations.toml"))
    case = Case.load(path)
    truth = simulate(case, case.numerics.duration_s)
    data = {k: truth[k] for k in ("t_s", "omega_td_rad_s", "tau_top_Nm", "rop_m_s", "wob_N", "bit_depth_m",
                                  "hole_depth_m", "on_bottom")}
    meas, ocase = measurement_matrix(case, data)
    with Observer(ocase) as obs:
        est = obs.run(meas)
    flog = formation_log(est, data, bit_radius(case), 0.5, case.observer.rop_threshold_m_h / 3600.0)
    os.makedirs(out_dir, exist_ok=True)
    csv, png = os.path.join(out_dir, "formation_log.csv"), os.path.join(out_dir, "formation_log.png")
    io.write_table(csv, FORMATION_COLUMNS, flog)
    layers = [(float(case.value("drilling.bit_depth_m")), float(case.bit.specific_energy_Pa))]
    layers += [(float(t), float(e)) for t, e, _ in case.bit.formations]
    if plots:
        plot_formation(flog, png, truth=layers, title="formation log: " + os.path.basename(path))
    return {"files": [csv, png] if plots else [csv], "rows": len(flog), "layers": layers}


#: The driller's step test of run_step_test_demo: (start s, ROP m/h, RPM) of each level, after STEP_OFF_S off bottom.
STEP_OFF_S = 150.0
#: The observer's grid in the step test (the truth's is 1 m).
STEP_OBSERVER_CELL_M = 2.5
STEP_LEVELS = [(100.0, 20.0, 65.0), (100.0, 30.0, 65.0), (100.0, 40.0, 65.0), (60.0, 30.0, 50.0), (60.0, 30.0, 80.0)]


def step_test_case(case: Case) -> Case:
    """The coupled truth under a driller's step test: rotating off bottom at
    65 RPM to STEP_OFF_S (the side friction's window), the hole bottom 5 cm
    below the bit, then STEP_LEVELS of ROP and RPM held in turn."""
    case = case.copy()
    case.drilling.hole_depth_m = float(case.value("drilling.bit_depth_m")) + 0.05
    t, rop, rpm = STEP_OFF_S, [[0.0, 0.0], [STEP_OFF_S, 0.0]], [[0.0, 0.0], [5.0, 65.0]]
    for hold, v, w in STEP_LEVELS:
        rop += [[t + 1.0, v], [t + hold, v]]
        rpm += [[t + 1.0, w], [t + hold, w]]
        t += hold
    case.drilling.rop_m_h, case.top_drive.setpoint_rpm = rop, rpm
    case.numerics.duration_s = t
    return case


def run_step_test_demo(out_dir: str = "out", case_path: str | None = None, truth_cell_m: float = 1.0) -> dict[str, Any]:
    """The operating-point path (drillcpp.rig_log.sense) on the paper's own
    truth, the coupled axial-torsional model on `truth_cell_m` cells, under a
    driller's step test (step_test_case), from the rig's channels only
    (surface RPM and torque, hook load, depths, block velocity; no WOB, no
    downhole channel) at 100 Hz, as 1 s and as 4 s means: mu_k, a1 and a2
    with their 90 % intervals against the truth's a1 = pi a^2 eps and
    a2 = mu_gamma a^2 l sigma. Writes step_test.csv (the 1 s rows) to
    out_dir; returns {"rates": [...], "a1_true_N", "a2_true_Nm", "files"}."""
    case = step_test_case(Case.load(case_path or default_case_path()))
    truth_case = case.copy()
    truth_case.numerics.cell_size_m = truth_cell_m
    truth_table, hook0 = simulate_truth(truth_case, case.numerics.duration_s)
    truth = np.asarray(truth_table)
    b = case.bit
    a1t, a2t = bit_coefficients(b.radius_m, b.specific_energy_Pa, b.mu_gamma, b.wear_flat_m, b.contact_stress_Pa)
    names = ["t_s", "omega_td_rad_s", "tau_top_Nm", "hook_load_N", "bit_depth_m", "hole_depth_m", "rop_m_s"]
    rates, rows_1s = [], None
    for label, k in (("100 Hz", 1), ("1 s means", 100), ("4 s means", 400)):
        n = len(truth) // k * k
        o = truth[:n].reshape(-1, k, truth.shape[1]).mean(axis=1)
        log = {c: o[:, COLUMNS.index(c)] for c in names}
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DrillcppWarning)  # no flow channel: said once by the detector
            res = sense(log, case, friction={"settle_s": 30.0, "min_window_s": 60.0},
                        rig={"on_bottom_tolerance_m": 0.01})  # the hole 5 cm below the bit: 1 cm tells the tag
        last = dict(zip(ROW_COLUMNS, np.asarray(res.rows[-1], dtype=float).tolist()))
        rates.append({"data": label, "mu_kinetic": res.summary["mu_kinetic"], "reason": res.summary["reason"],
                      **{key: last[key] for key in ("a1_N", "a1_N_lo", "a1_N_hi", "a2_Nm", "a2_Nm_lo", "a2_Nm_hi",
                                                    "eps_Pa", "eps_Pa_lo", "eps_Pa_hi")}})
        if k == 100:
            rows_1s = res.rows
    rates.append(step_test_observer(case, truth_table, hook0))
    os.makedirs(out_dir, exist_ok=True)
    csv = os.path.join(out_dir, "step_test.csv")
    write_state_rows(csv, ROW_COLUMNS, np.asarray(rows_1s))
    return {"rates": rates, "a1_true_N": a1t, "a2_true_Nm": a2t, "mu_true": float(case.friction.mu_kinetic),
            "files": [csv]}


def step_test_observer(case: Case, truth: Table, hook0: float, cell_m: float = STEP_OBSERVER_CELL_M,
                       split: str = "fit") -> dict[str, Any]:
    """The high-rate observer (observer.split = split, default "fit") on the step
    test's truth at 100 Hz, from the rig's channels (rig_channels: noisy surface
    speed and torque, the surface WOB from the hook load, the rigid bit depth) on
    a grid of cell_m [m] cells: the last row's mu_k, a1, a2 and their intervals,
    "reason" the split's status (docs/OBSERVER.md "The split from operating points")."""
    data = rig_channels(truth, hook0, case.drilling.bit_depth_m, case.drilling.hole_depth_m,
                        np.random.default_rng(1))
    oc = observer_case(case)
    oc.numerics.cell_size_m = cell_m
    a1, a2 = case.bit.coefficients()
    oc.observer = ObserverSettings(mu_static=INITIAL["mu_static"], mu_kinetic=INITIAL["mu_kinetic"],
                                   a1_N=INITIAL["a1_fraction"] * a1, a2_Nm=INITIAL["a2_fraction"] * a2,
                                   input="surface-torque", split=split)
    meas, oc = measurement_matrix(oc, data)
    with Observer(oc) as obs:
        last = obs.run(meas)[-1]
    status = int(last["split"])
    return {"data": "observer", "mu_kinetic": float(last["mu_kinetic"]),
            "reason": "gradient" if status < 0 else op_status_text(status),
            **{key: float(last[key]) for key in ("a1_N", "a1_N_lo", "a1_N_hi", "a2_Nm", "a2_Nm_lo", "a2_Nm_hi")}}


def step_test_lines(s: dict[str, Any]) -> list[str]:
    """run_step_test_demo's result as lines for the terminal."""
    a1t, a2t = s["a1_true_N"], s["a2_true_Nm"]
    out = [f"step test on the coupled truth, rig channels only (truth a1 {a1t / 1e6:.3f} MN, a2 {a2t / 1e3:.2f} kN m, "
           f"mu_k {s['mu_true']:.3f}):"]
    for r in s["rates"]:
        pct = lambda v, t: 100 * (v / t - 1)  # noqa: E731
        out.append(f"  {r['data']:>10}: mu_k {r['mu_kinetic']:.4f}; a1 {pct(r['a1_N'], a1t):+.1f} % "
                   f"[{pct(r['a1_N_lo'], a1t):+.1f}, {pct(r['a1_N_hi'], a1t):+.1f}], "
                   f"a2 {pct(r['a2_Nm'], a2t):+.1f} % [{pct(r['a2_Nm_lo'], a2t):+.1f}, {pct(r['a2_Nm_hi'], a2t):+.1f}] "
                   f"(90 % intervals; {r['reason']})")
    return out
