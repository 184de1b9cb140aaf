"""Every figure drillcpp draws: a simulation, the estimates over a log, the demo.

matplotlib is optional (``pip install 'drillcpp[plot]'``) and imported only
when a figure is drawn: a plotting call without it raises
MissingDependencyError naming the extra. Figures are built with matplotlib's
object API (no pyplot, no backend switch, nothing global); each function
returns its ``matplotlib.figure.Figure`` and, given a path, also saves it there
(the file type from the extension: png, pdf, svg, ...). Axes show speeds in RPM,
torques in kN m, a1 in MN, a2 in kN m, ROP in m/h, time in s.
"""
from __future__ import annotations

import os
from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

from ._ffi import InvalidInputError, MissingDependencyError
from ._table import COLUMNS, EST_COLUMNS, ColumnData, Table, as_columns
from .formation import COLUMNS as FORMATION_COLUMNS
from .friction import _OFF_BOTTOM, BROOMSTICK_MU, StringAtDepth, broomstick_curves, tare_per_row, torque_tare
from .observer import FLAGS, HEALTH
from .rigstate import STATES as RIG_STATES
from .units import RPM

if TYPE_CHECKING:
    from matplotlib.figure import Figure

EXTRA = "pip install 'drillcpp[plot]'"


def _figure(**kwargs: Any) -> "Figure":
    """A new matplotlib Figure (MissingDependencyError naming the extra without matplotlib)."""
    try:
        from matplotlib.figure import Figure
    except ImportError:
        raise MissingDependencyError(f"plotting needs matplotlib: {EXTRA}") from None
    return Figure(**kwargs)


def check_plot_path(path: str | None) -> None:
    """Checks before a long run that a figure can be written to path (not a directory,
    an image type matplotlib knows); None passes. MissingDependencyError without matplotlib."""
    if not path:
        return
    if os.path.isdir(path):
        raise InvalidInputError(f"--plot {path} is a directory: give a file name (e.g. out.png)")
    kinds = _figure().canvas.get_supported_filetypes()
    ext = os.path.splitext(path)[1].lstrip(".").lower()
    if ext not in kinds:
        raise InvalidInputError(f"--plot {path}: unknown image type {ext!r} (use one of {', '.join(sorted(kinds))})")


def _named(data: ColumnData, columns: list[str]) -> Mapping[str, np.ndarray]:
    """Columns by name from a Table, dict, DataFrame, or a plain array of `columns`."""
    if isinstance(data, np.ndarray) and not isinstance(data, Table) and data.dtype.names is None:
        data = Table(data, columns)
    return as_columns(data, "plot")


def _done(fig: "Figure", path: str | None) -> "Figure":
    fig.tight_layout()
    if path:
        fig.savefig(path, dpi=110)
    return fig


def plot_simulation(data: ColumnData, path: str | None = None, title: str = "") -> "Figure":
    """Speeds (top drive, bit) [RPM] and torques (motor, top of string, on bit) [kN m]
    against time [s] of a simulation: a Table of COLUMNS (simulate's output)."""
    d = _named(data, COLUMNS)
    fig = _figure(figsize=(9, 6))
    ax = fig.subplots(2, 1, sharex=True)
    t = d["t_s"]
    ax[0].plot(t, d["omega_td_rad_s"] / RPM, label="top drive")
    ax[0].plot(t, d["omega_bit_rad_s"] / RPM, label="bit")
    ax[0].set_ylabel("RPM")
    ax[0].legend(loc="upper right")
    ax[1].plot(t, d["tau_motor_Nm"] / 1e3, label="motor")
    ax[1].plot(t, d["tau_top_Nm"] / 1e3, label="top of string")
    ax[1].plot(t, d["tau_bit_Nm"] / 1e3, label="on bit")
    ax[1].set_ylabel("torque [kN m]")
    ax[1].set_xlabel("time [s]")
    ax[1].legend(loc="upper right")
    ax[0].set_title(title)
    return _done(fig, path)


def plot_estimates(est: ColumnData, path: str | None = None, log: ColumnData | None = None) -> "Figure":
    """The estimates over a log against time [s]: the surface speed [RPM] and
    torque [kN m] measured against the model's (omega_td_est_rad_s,
    tau_top_est_Nm), the bit speed [RPM] and torque on bit [kN m], side friction,
    bit-rock parameters (a1 [MN], a2 [kN m]), and the health (ok, degraded, lost)
    with the flags raised (drillcpp.flag_names), so where the model does not
    follow the rig shows. est: a Table of EST_COLUMNS (estimate's output). log,
    optional: column t_s with the measured omega_td_rad_s and tau_top_Nm or
    tau_motor_Nm (drawn in black), and omega_bit_rad_s and/or tau_bit_Nm of a
    simulated log (drawn in grey as the truth)."""
    e = _named(est, EST_COLUMNS)
    log = as_columns(log, "plot_estimates log") if log is not None else {}
    fig = _figure(figsize=(9, 15))
    ax = fig.subplots(7, 1, sharex=True, gridspec_kw={"height_ratios": [1, 1, 1, 1, 0.8, 0.8, 1.1]})
    t = e["t_s"]
    measured = dict(color="k", lw=0.6, alpha=0.8)
    if "omega_td_rad_s" in log:
        ax[0].plot(log["t_s"], log["omega_td_rad_s"] / RPM, label="measured", **measured)
    ax[0].plot(t, e["omega_td_est_rad_s"] / RPM, color="C1", lw=0.9, label="model")
    ax[0].set_ylabel("surface RPM")
    torque = next((k for k in ("tau_top_Nm", "tau_motor_Nm") if k in log), None)
    if torque:
        ax[1].plot(log["t_s"], log[torque] / 1e3, label="measured" + (" (motor)" if "motor" in torque else ""),
                   **measured)
    ax[1].plot(t, e["tau_top_est_Nm"] / 1e3, color="C1", lw=0.9, label="model (top of string)")
    ax[1].set_ylabel("surface torque\n[kN m]")
    if "omega_bit_rad_s" in log:
        ax[2].plot(log["t_s"], log["omega_bit_rad_s"] / RPM, color="0.6", label="bit (log)")
    ax[2].plot(t, e["omega_bit_rad_s"] / RPM, label="bit (estimate)")
    ax[2].set_ylabel("bit RPM")
    if "tau_bit_Nm" in log:
        ax[3].plot(log["t_s"], log["tau_bit_Nm"] / 1e3, color="0.6", label="on bit (log)")
    ax[3].plot(t, e["tau_bit_Nm"] / 1e3, label="on bit (estimate)")
    ax[3].set_ylabel("torque on bit\n[kN m]")
    ax[4].plot(t, e["mu_static"], label="mu static")
    ax[4].plot(t, e["mu_kinetic"], label="mu kinetic")
    ax[4].set_ylabel("side friction")
    ax[5].plot(t, e["a1_N"] / 1e6, label="a1 [MN]")
    ax[5].plot(t, e["a2_Nm"] / 1e3, label="a2 [kN m]")
    ax[5].set_ylabel("bit-rock")
    _health(ax[6], t, e["health"], e["flags"], HEALTH, FLAGS)
    ax[6].set_xlabel("time [s]")
    for a in ax[:6]:
        a.legend(loc="upper right", fontsize=8)
    return _done(fig, path)


def _health(ax: Any, t: np.ndarray, health: np.ndarray, flags: np.ndarray, names: list[str],
            bits: Mapping[str, int]) -> None:
    """The health as coloured bands (ok green, degraded orange, lost red) and one
    row of marks per flag raised, named on the axis."""
    colours = ["#2ca02c", "#ff7f0e", "#d62728"]
    h = np.clip(np.nan_to_num(health, nan=2.0), 0, len(names) - 1).astype(int)
    f = np.nan_to_num(flags, nan=0.0).astype(np.int64)
    raised = [(n, b) for n, b in bits.items() if np.any(f & b)]
    for level in range(len(names)):
        ax.fill_between(t, -1.5, -0.5, where=h == level, step="post", color=colours[level % 3], lw=0,
                        label=names[level])
    for row, (name, bit) in enumerate(raised):
        on = (f & bit) != 0
        ax.plot(t[on], np.full(on.sum(), row), "|", color="C3", ms=4)
    ax.set_yticks([-1] + list(range(len(raised))), ["health"] + [n for n, _ in raised], fontsize=7)
    ax.set_ylim(-1.6, max(0.5, len(raised) - 0.5))
    ax.legend(loc="upper right", fontsize=7, ncol=3)


def plot_demo(truth: ColumnData, est: ColumnData, summary: Mapping[str, Any], path: str | None = None) -> "Figure":
    """The demo's figure: torque on bit [kN m] and bit speed [RPM], truth against
    estimate, the bit-rock and side-friction estimates against their true values,
    ROP [m/h], and the observer's phases. truth: a Table of COLUMNS; est: a
    Table of EST_COLUMNS; summary: drillcpp.demo.run's summary."""
    tr, e = _named(truth, COLUMNS), _named(est, EST_COLUMNS)
    fig = _figure(figsize=(9, 12))
    ax = fig.subplots(5, 1, sharex=True)
    t = tr["t_s"]
    ax[0].plot(t, tr["tau_bit_Nm"] / 1e3, color="0.55", label="truth")
    ax[0].plot(t, e["tau_bit_Nm"] / 1e3, color="C3", lw=0.9, label="estimate")
    ax[0].set_ylabel("BHA torque [kN m]")
    ax[1].plot(t, tr["omega_bit_rad_s"] / RPM, color="0.55", label="truth")
    ax[1].plot(t, e["omega_bit_rad_s"] / RPM, color="C3", lw=0.9, label="estimate")
    ax[1].set_ylabel("BHA RPM")
    for k, (key, scale, name) in enumerate([("a1_N", 1e6, "a1 [MN]"), ("a2_Nm", 1e3, "a2 [kN m]")]):
        ax[2].plot(t, e[key] / scale, color=f"C{k}", label=f"{name} estimate")
        ax[2].axhline(summary[key]["truth"] / scale, color=f"C{k}", ls="--", lw=0.8, label=f"{name} truth")
    ax[2].set_ylabel("bit-rock")
    for k, key in enumerate(["mu_static", "mu_kinetic"]):
        ax[3].plot(t, e[key], color=f"C{k}", label=f"{key} estimate")
        ax[3].axhline(summary[key]["truth"], color=f"C{k}", ls="--", lw=0.8, label=f"{key} truth")
    ax[3].set_ylabel("side friction")
    if summary.get("truth_model", {}).get("axial"):  # the coupled truth: the bit's own axial speed
        ax[4].plot(t, tr["v_bit_m_s"] * 3600, color="0.7", lw=0.5, label="bit (truth)")
    ax[4].plot(t, tr["rop_m_s"] * 3600, color="C2", label="block (measured)")
    ax[4].set_ylabel("ROP [m/h]")
    ax[4].legend(loc="upper left", fontsize=8, ncol=2)
    ax[4].set_xlabel("time [s]")
    for a in ax[:4]:
        a.legend(loc="upper left", fontsize=8, ncol=2)
    for p in summary["phases"]:
        ax[0].axvline(p["t_s"], color="0.8", lw=0.6)
        ax[0].text(p["t_s"], ax[0].get_ylim()[1], " " + p["phase"], rotation=90, va="top", fontsize=6, color="0.4")
    coupled = " (coupled axial-torsional truth)" if summary.get("truth_model", {}).get("axial") else ""
    ax[0].set_title(f"drillcpp self-tuning run{coupled}: 1750 m string, 65 RPM, off bottom then drilling")
    return _done(fig, path)


def _edges(c: np.ndarray) -> np.ndarray:
    """Cell edges around centres c (one cell of width 1 for a single centre)."""
    c = np.asarray(c, dtype=np.float64)
    if len(c) == 1:
        return np.array([c[0] - 0.5, c[0] + 0.5])
    mid = 0.5 * (c[1:] + c[:-1])
    return np.concatenate([[2 * c[0] - mid[0]], mid, [2 * c[-1] - mid[-1]]])


def _map_axes(ax: Any, result: Any, title: str, threshold: float, vmax: float) -> Any:
    """Draws one stick-slip map (a drillcpp.sweeps.stick_slip_map SweepResult) on ax;
    returns the mesh (for a colorbar)."""
    if getattr(result, "grid", None) is None:
        raise InvalidInputError("plot_map: the result of drillcpp.stick_slip_map is needed (it has a grid)")
    rpm, axis, key = result.grid
    ssi = np.asarray(result["ssi"], dtype=np.float64).reshape(len(rpm), len(axis)).T  # (axis, rpm)
    shown = np.where(np.isnan(ssi), np.nan, np.minimum(ssi, vmax))
    mesh = ax.pcolormesh(_edges(rpm), _edges(axis), np.ma.masked_invalid(shown), cmap="RdYlGn_r", vmin=0.0,
                         vmax=vmax, shading="flat")
    if len(rpm) > 1 and len(axis) > 1 and np.nanmin(shown) < threshold < np.nanmax(shown):
        cs = ax.contour(rpm, axis, np.nan_to_num(shown, nan=vmax), levels=[threshold], colors="k", linewidths=1.6)
        ax.clabel(cs, fmt={threshold: f"SSI = {threshold:g}"}, fontsize=7)
    bad = np.isnan(ssi)
    if bad.any():
        yy, xx = np.nonzero(bad)
        ax.plot(rpm[xx], axis[yy], "kx", ms=4, label="failed")
    ax.set_xlabel("top-drive set point [RPM]")
    ax.set_ylabel("WOB [kN]" if key == "wob_kN" else "ROP [m/h]")
    ax.set_title(title)
    return mesh


def plot_map(result: Any, path: str | None = None, title: str = "", threshold: float = 1.0,
             vmax: float = 2.0) -> "Figure":
    """The stick-slip map of one controller: the stick-slip index (colour, clipped at
    vmax) over set point [RPM] and WOB [kN] (or ROP [m/h]), with the stability
    boundary SSI = threshold drawn (stick-slip above it, the bit stops). result: one
    value of drillcpp.stick_slip_map's dict."""
    fig = _figure(figsize=(7, 5))
    ax = fig.subplots()
    mesh = _map_axes(ax, result, title, threshold, vmax)
    fig.colorbar(mesh, ax=ax, label="stick-slip index (max-min)/(2 mean) of bit speed")
    return _done(fig, path)


def plot_maps(results: Mapping[str, Any], path: str | None = None, title: str = "", threshold: float = 1.0,
              vmax: float = 2.0) -> "Figure":
    """Stick-slip maps side by side, one per controller ({name: result} of
    drillcpp.stick_slip_map), on one colour scale, each with its boundary."""
    if not results:
        raise InvalidInputError("plot_maps: no maps")
    fig = _figure(figsize=(5.2 * len(results) + 1, 4.6), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(results), sharey=True))
    for ax, (name, res) in zip(axes, results.items()):
        mesh = _map_axes(ax, res, name, threshold, vmax)
    fig.colorbar(mesh, ax=list(axes), label="stick-slip index")
    if title:
        fig.suptitle(title)
    if path:
        fig.savefig(path, dpi=110)
    return fig
def plot_formation(flog: ColumnData, path: str | None = None, truth: Sequence[tuple[float, float]] | None = None,
                   title: str = "") -> "Figure":
    """Depth tracks of a formation log (drillcpp.formation.COLUMNS), depth down:
    the intrinsic specific energy eps (MPa, mean +- std per bin), the contact term
    a2/a^2 (kN/m) and Teale's MSE (MPa). truth: optional (top MD [m], eps [Pa])
    layers drawn as a step line on the eps track."""
    d = _named(flog, FORMATION_COLUMNS)
    z = np.asarray(d["depth_m"])
    fig = _figure(figsize=(8, 7))
    ax = fig.subplots(1, 3, sharey=True)
    tracks = [("eps_Pa", "eps_std_Pa", 1e-6, "intrinsic specific energy\nε = a1/(π a²) [MPa]"),
              ("contact_N_m", "contact_std_N_m", 1e-3, "contact term a2/a² [kN/m]"),
              ("mse_Pa", None, 1e-6, "Teale MSE [MPa]\n(surface channels)")]
    for a, (col, std, k, label) in zip(ax, tracks):
        v = np.asarray(d[col]) * k
        if std is not None:
            s = np.asarray(d[std]) * k
            a.fill_betweenx(z, v - s, v + s, step="mid", alpha=0.3, color="C0")
        a.step(v, z, where="mid", color="C0" if std else "C1", label="estimate" if std else "MSE")
        a.set_xlabel(label)
        a.grid(alpha=0.3)
    if truth:
        tops = [t for t, _ in truth] + [float(np.nanmax(z)) if len(z) else truth[-1][0]]
        zs, es = [], []
        for (top, eps), bottom in zip(truth, tops[1:]):
            zs += [top, bottom]
            es += [eps * 1e-6, eps * 1e-6]
        ax[0].plot(es, zs, "k--", lw=1, label="truth")
        ax[0].legend(loc="lower left")
    ax[0].set_ylabel("bit depth [m MD]")
    ax[0].invert_yaxis()
    if title:
        fig.suptitle(title)
    return _done(fig, path)


def broomstick_plot(path: str | None, log: Mapping[str, Any], states: Mapping[str, Any], string: StringAtDepth,
                    windows: Mapping[str, Any] | None = None, tare: Mapping[str, Any] | None = None,
                    mu: Sequence[float] = BROOMSTICK_MU, title: str = "") -> "Figure":
    """A broomstick plot into `path` (PNG): off-bottom torque (tare removed)
    and hook load against depth, the log's rows (rotating off bottom,
    tripping in and out) over the model's curves for each mu, the windows'
    mu_k (with their intervals) beside (drillcpp.friction). Returns the
    Figure, saved to `path` when given."""
    t = np.asarray(log["t_s"], dtype=float)
    depth = np.asarray(states["bit_depth_m"], dtype=float)
    state = np.asarray(states["rig_state"])
    tare = tare if tare is not None else torque_tare(log, states)
    tq = np.asarray(log["tau_top_Nm"], dtype=float) - tare_per_row(t, tare)
    hl = np.asarray(log.get("hook_load_N", np.full(len(t), np.nan)), dtype=float)
    bw = np.asarray(states["block_weight_N"], dtype=float)
    block = float(np.nanmedian(bw)) if np.isfinite(bw).any() else 0.0
    ok = np.isfinite(depth)
    if not ok.any():
        raise InvalidInputError("broomstick: no row has a bit depth (log one, or the block position to track it)")
    lo, hi = max(float(np.nanmin(depth)), string.min_bit_depth + 1.0), float(np.nanmax(depth))
    grid = np.linspace(lo, max(hi, lo + 1.0), 25)
    off = state == _OFF_BOTTOM
    w_off = float(np.nanmedian(np.abs(np.asarray(log["omega_td_rad_s"], dtype=float)[off]))) if off.any() else 0.0
    curves = broomstick_curves(string, grid, block, mu, w_off)
    fig = _figure(figsize=(14, 7))
    ax = fig.subplots(1, 3, sharey=True)
    for k, m in enumerate(mu):
        c = f"C{k}"
        ax[0].plot(curves[f"torque_Nm_mu{m:g}"] / 1e3, grid, color=c, lw=1, label=f"model mu = {m:g}")
        ax[1].plot(curves[f"pick_up_N_mu{m:g}"] / 1e3, grid, color=c, lw=1, label=f"pick-up mu = {m:g}")
        ax[1].plot(curves[f"slack_off_N_mu{m:g}"] / 1e3, grid, color=c, lw=1, ls="--")
    ax[1].plot(curves["rotating_N"] / 1e3, grid, color="k", lw=1, label="rotating (no drag)")
    ax[0].plot(tq[off] / 1e3, depth[off], ".", color="k", ms=2, label="log, rotating off bottom")
    for name, marker in (("tripping_out", "^"), ("tripping_in", "v"), ("rotating_off_bottom", ".")):
        sel = state == RIG_STATES.index(name)
        if sel.any():
            ax[1].plot(hl[sel] / 1e3, depth[sel], marker, ms=2, label=f"log, {name.replace('_', ' ')}")
    if windows is not None and len(windows["mu_kinetic"]):
        mk = np.asarray(windows["mu_kinetic"])
        err = np.vstack([mk - np.asarray(windows["mu_kinetic_lo"]), np.asarray(windows["mu_kinetic_hi"]) - mk])
        ax[2].errorbar(mk, windows["bit_depth_m"], xerr=err, fmt="o", ms=3, color="C3", label="90 % interval")
    ax[0].set_xlabel("off-bottom torque, tare removed [kN m]")
    ax[1].set_xlabel("hook load [kN]")
    ax[2].set_xlabel("mu_k per off-bottom window")
    ax[0].set_ylabel("bit depth [m MD]")
    ax[0].invert_yaxis()
    for a in ax:
        a.grid(alpha=0.3)
        a.legend(fontsize=7, loc="lower left")
    fig.suptitle(title or "Broomstick: the log against the model's string for mu = " + ", ".join(f"{m:g}" for m in mu))
    return _done(fig, path)
