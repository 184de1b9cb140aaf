"""Formation sensing from a rig log at any rate, 0.2 Hz to 100 Hz
(docs/OPERATING_POINTS.md "From a rig log"): the operating-point path, which
needs only the channels every rig records (surface RPM and torque, hook load,
block position or bit depth, and ROP or hole depth where logged).

Per row: the rig state and depths (drillcpp.rigstate), the torque sensor's
tare (drillcpp.friction.torque_tare), the side friction mu_k of the latest
trusted off-bottom window with its interval (friction.off_bottom_friction),
the WOB (logged, or the hook load's drop against the string hanging off
bottom), the torque on bit (surface torque - tare - mu_k int r_o F_N(WOB) ds
- viscous drag, the string at the row's bit depth: friction.StringAtDepth),
and the bit-rock law a1, a2 (and eps = a1/(pi a^2)) from the operating
points of steady drilling within `depth_span_m` above (drillcpp_opfit), each
with its 90 % interval in `<column>_lo` and `<column>_hi`. Per depth bin: the
formation log with intervals and Teale's MSE beside them.

    import drillcpp as dc
    from drillcpp.rig_log import sense
    log = dc.read_rig_log("rig.csv", "map.toml")
    res = sense(log, dc.Case.load("case.toml"))
    res.rows        # a Table of ROW_COLUMNS
    res.formation   # a Table of FORMATION_COLUMNS
"""
from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from . import io
from ._ffi import InvalidInputError
from ._table import Table
from .case import Case
from .friction import (WINDOW_COLUMNS, StringAtDepth, _runs, log_friction, off_bottom_friction, tare_per_row,
                       torque_tare)
from .operating_points import OperatingPointFit
from .plotting import broomstick_plot, check_plot_path
from .rigstate import STATES, WITS, rig_states, write_state_rows

#: Columns of SensingResult.rows (SI).
ROW_COLUMNS = ["t_s", "rig_state", "rig_state_code", "bit_depth_m", "hole_depth_m", "on_bottom", "tare_Nm",
               "mu_kinetic", "mu_kinetic_lo", "mu_kinetic_hi", "wob_N", "tau_bit_Nm",
               "a1_N", "a1_N_lo", "a1_N_hi", "a2_Nm", "a2_Nm_lo", "a2_Nm_hi", "eps_Pa", "eps_Pa_lo", "eps_Pa_hi",
               "fit_status"]
#: Columns of SensingResult.formations (SI): one row per formation the fit found
#: (docs/OPERATING_POINTS.md "Formation boundaries"), its top between top_lo_m and
#: top_hi_m (for the first, top_m is where its first window starts and the interval
#: NaN: its top lies above the log), and the fit over its own windows. top_m first:
#: a LAS file's index is a depth.
FORMATIONS_COLUMNS = ["top_m", "formation", "top_lo_m", "top_hi_m", "points", "levels",
                      "a1_N", "a1_N_lo", "a1_N_hi", "a2_Nm", "a2_Nm_lo", "a2_Nm_hi",
                      "eps_Pa", "eps_lo_Pa", "eps_hi_Pa", "contact_N_m", "contact_lo_N_m", "contact_hi_N_m",
                      "fit_status"]
#: Columns of SensingResult.formation (SI): one row per depth bin with points.
FORMATION_COLUMNS = ["depth_top_m", "depth_bottom_m", "points", "levels", "eps_Pa", "eps_lo_Pa", "eps_hi_Pa",
                     "contact_N_m", "contact_lo_N_m", "contact_hi_N_m", "mse_Pa", "mse_samples", "fit_status"]
_ON = {STATES.index("rotating_on_bottom"), STATES.index("sliding")}
_OFF = STATES.index("rotating_off_bottom")
#: The hook load off bottom that a WOB is taken against: the median over the last REF_S of each off-bottom run.
REF_S = 20.0


@dataclass
class SensingResult:
    """What sense() found: per row, per off-bottom window, per tare period,
    per depth bin, and a summary (mu_k of the log, the last fit and why it
    is or is not identifiable)."""
    rows: Table
    windows: Table
    tare: Table
    formation: Table
    summary: dict[str, Any] = field(default_factory=dict)
    states: Any = None  # the rig states (drillcpp.rig_states' Table) the rows were decided from
    formations: Table | None = None  # one row per formation found (FORMATIONS_COLUMNS)


def _ffill(x: np.ndarray) -> np.ndarray:
    """NaNs replaced by the last finite value before them; leading NaNs by the first finite one."""
    ok = np.isfinite(x)
    if not ok.any():
        return x.copy()
    idx = np.where(ok, np.arange(len(x)), 0)
    np.maximum.accumulate(idx, out=idx)
    out = x[idx]
    out[: int(np.argmax(ok))] = x[int(np.argmax(ok))]
    return out


def _window_values(t: np.ndarray, windows: Mapping[str, Any], fallback: tuple[float, float, float]) -> np.ndarray:
    """(mu, lo, hi) in force at each time: the latest trusted window ended
    at or before it, the first trusted one before any, `fallback` without."""
    ok = np.asarray(windows["trusted"]) == 1
    out = np.empty((len(t), 3))
    if not ok.any():
        out[:] = fallback
        return out
    ends = np.asarray(windows["t_end_s"])[ok]
    vals = np.column_stack([np.asarray(windows[c])[ok] for c in ("mu_kinetic", "mu_kinetic_lo", "mu_kinetic_hi")])
    i = np.clip(np.searchsorted(ends, t, side="right") - 1, 0, len(ends) - 1)
    return vals[i]


def _wob(log: Mapping[str, Any], states: Mapping[str, Any], hanging_at) -> np.ndarray:
    """The logged WOB where it has values; else the hook load's drop on
    bottom against the latest hook load off bottom (rotating), carried to the
    row's depth by the change of the string's hanging weight between them
    (a stand added is weight the bit does not carry)."""
    n = len(np.asarray(states["rig_state"]))
    if "wob_N" in log and np.isfinite(np.asarray(log["wob_N"], dtype=float)).any():
        return np.clip(np.nan_to_num(np.asarray(log["wob_N"], dtype=float), nan=0.0), 0.0, None)
    if "hook_load_N" not in log:
        raise InvalidInputError("rig log: neither wob_N nor hook_load_N: the WOB cannot be had; map a WOB or a hook "
                                "load channel")
    hl = np.asarray(log["hook_load_N"], dtype=float)
    t = np.asarray(log["t_s"], dtype=float)
    depth = np.asarray(states["bit_depth_m"], dtype=float)
    off = (np.asarray(states["rig_state"]) == _OFF) & np.isfinite(hl)
    # each run of rotation off bottom: the median hook load (and mean depth) of its last REF_S, from its end on
    ref = np.full(n, np.nan)
    ref_depth = np.full(n, np.nan)
    for a, b in _runs(off):
        k = a + int(np.searchsorted(t[a:b], t[b - 1] - REF_S))
        ref[b - 1], ref_depth[b - 1] = float(np.median(hl[k:b])), float(np.nanmean(depth[k:b]))
    ref, ref_depth = _ffill(ref), _ffill(ref_depth)
    if not np.isfinite(ref).any():
        return np.zeros(n)
    growth = hanging_at(np.nan_to_num(depth, nan=0.0)) - hanging_at(np.nan_to_num(ref_depth, nan=0.0))
    on = np.isin(np.asarray(states["rig_state"]), list(_ON))
    return np.where(on, np.clip(ref + growth - hl, 0.0, None), 0.0)


def sense(log: Mapping[str, Any], case: Any, *, states: Mapping[str, Any] | None = None, depth_span_m: float = 30.0,
          bin_m: float = 5.0, friction: Mapping[str, float] | None = None, fit: Mapping[str, float] | None = None,
          rig: Mapping[str, float] | None = None) -> SensingResult:
    """The operating-point path over a whole rig log ({SI column: values},
    as drillcpp.rigstate.read_rig_log gives: t_s, omega_td_rad_s, tau_top_Nm,
    hook_load_N, block_position_m or bit_depth_m, rop_m_s, wob_N, ...) for
    `case` (its string, survey, mud and bit radius). Settings: `friction`
    (off_bottom_friction's keywords), `fit` (OperatingPointFit's),
    `rig` (the rig-state detector's); `depth_span_m`, the depth above the bit
    whose operating points the fit of each row uses; `bin_m`, the formation
    log's bin."""
    for name in ("t_s", "omega_td_rad_s", "tau_top_Nm"):
        if name not in log:
            raise InvalidInputError(f"rig log: no {name} (known: {', '.join(sorted(log))}); name it in the channel map")
    if not (math.isfinite(bin_m) and bin_m > 0) or not (math.isfinite(depth_span_m) and depth_span_m > 0):
        raise InvalidInputError(f"rig log: bin_m = {bin_m} and depth_span_m = {depth_span_m} must be > 0 m")
    t = np.asarray(log["t_s"], dtype=float)
    n = len(t)
    states = states if states is not None else rig_states(log, **(rig or {}))
    depth = np.asarray(states["bit_depth_m"], dtype=float)
    if not np.isfinite(depth).any():
        raise InvalidInputError("rig log: no bit depth on any row: log bit_depth or block_position (with hook_load)")
    state = np.asarray(states["rig_state"])
    on = np.isin(state, list(_ON))
    w = np.asarray(log["omega_td_rad_s"], dtype=float)
    tq = np.asarray(log["tau_top_Nm"], dtype=float)
    tare = torque_tare(log, states)
    tare_row = tare_per_row(t, tare)
    radius = float(getattr(case.bit, "radius_m", None) or 0.0)
    with StringAtDepth(case) as s:
        windows = off_bottom_friction(log, states, s, tare, **(friction or {}))
        summary = log_friction(windows)
        mu_case = float(case.friction.mu_kinetic)
        mu_row = _window_values(t, windows, (mu_case, math.nan, math.nan))
        lo_d = max(float(np.nanmin(depth)), s.min_bit_depth + 1e-6)
        hi_d = max(float(np.nanmax(depth)), lo_d + 1e-3)
        grid = np.linspace(lo_d, hi_d, max(2, int(math.ceil((hi_d - lo_d) / 5.0)) + 1))
        base = s.table(grid)
        hanging_at = lambda d: np.interp(d, grid, base["hanging_N"])  # noqa: E731
        wob = _wob(log, states, hanging_at)
        # the sliding torque per mu at each row's depth and WOB: bilinear in a table over both
        w_max = float(np.nanmax(wob)) if np.isfinite(wob).any() else 0.0
        wobs = np.linspace(0.0, max(w_max, 1.0), 5)
        wob_limit = float(np.min(base["hanging_N"]))
        tabs = np.array([s.table(grid, min(x, 0.95 * wob_limit))["torque_per_mu_Nm"] for x in wobs])
        d_row = np.nan_to_num(depth, nan=lo_d)
        per_mu = np.array([np.interp(d_row, grid, row) for row in tabs])  # (wob levels, rows)
        j = np.clip(np.searchsorted(wobs, wob) - 1, 0, len(wobs) - 2)
        f = np.clip((wob - wobs[j]) / (wobs[j + 1] - wobs[j]), 0.0, 1.0)
        cols = np.arange(n)
        per_mu_row = per_mu[j, cols] * (1 - f) + per_mu[j + 1, cols] * f
        drag_row = np.interp(d_row, grid, base["drag_Nm_s_rad"])
    tau_bit = np.where(on, tq - tare_row - mu_row[:, 0] * per_mu_row - drag_row * np.abs(w), np.nan)
    rop = (np.asarray(log["rop_m_s"], dtype=float) if "rop_m_s" in log
           else np.asarray(states["bit_speed_m_s"], dtype=float))
    settings = {"bit_radius": radius, "depth_span": depth_span_m, **(fit or {})}
    rows = np.full((n, len(ROW_COLUMNS)), np.nan)
    c = {name: i for i, name in enumerate(ROW_COLUMNS)}
    rows[:, c["t_s"]] = t
    rows[:, c["rig_state"]] = state
    rows[:, c["rig_state_code"]] = np.asarray(states["rig_state_code"])
    rows[:, c["bit_depth_m"]] = depth
    rows[:, c["hole_depth_m"]] = np.asarray(states["hole_depth_m"])
    rows[:, c["on_bottom"]] = on
    rows[:, c["tare_Nm"]] = tare_row
    rows[:, c["mu_kinetic"]:c["mu_kinetic_hi"] + 1] = mu_row
    rows[:, c["wob_N"]] = wob
    rows[:, c["tau_bit_Nm"]] = tau_bit
    fit_keys = ["a1_N", "a1_N_lo", "a1_N_hi", "a2_Nm", "a2_Nm_lo", "a2_Nm_hi", "eps_Pa", "eps_Pa_lo", "eps_Pa_hi"]
    formation = []
    with OperatingPointFit(**settings) as op:
        # in depth bins, in order of time: each row carries the fit after its bin's rows
        bins = np.floor(np.nan_to_num(depth, nan=-1.0) / bin_m).astype(np.int64)
        edges = np.flatnonzero(np.diff(bins)) + 1
        starts = np.concatenate([[0], edges])
        stops = np.concatenate([edges, [n]])
        r = op.result()
        for a, b in zip(starts, stops):
            op.add(t[a:b], rop[a:b], np.abs(w[a:b]), tau_bit[a:b], on[a:b], depth[a:b], wob[a:b])
            r = op.result()
            rows[a:b, c["a1_N"]:c["eps_Pa_hi"] + 1] = [r[k] for k in fit_keys]
            rows[a:b, c["fit_status"]] = r["status"]
            if on[a:b].any():
                formation.append((bins[a], a, b, r))
        last = r
        found = op.formations()
        first_depth = op.points()["depth_first_m"]
    formation_tab = _formation_table(formation, bin_m, radius, t, rop, w, tq - tare_row, wob, on, depth)
    summary.update({"identifiable": last["identifiable"], "reason": last["reason"], "a1_N": last["a1_N"],
                    "a2_Nm": last["a2_Nm"], "eps_Pa": last["eps_Pa"], "tare_periods": len(tare["tare_Nm"]),
                    "rows": n, "wits_codes": sorted(set(WITS.values())), "formations": len(found),
                    "tops_m": [f["top_m"] for f in found[1:]]})
    return SensingResult(Table(rows, ROW_COLUMNS), windows, tare, formation_tab, summary, states,
                         _formations_table(found, radius, float(first_depth[0]) if len(first_depth) else math.nan))


def _formations_table(found: list[dict[str, Any]], radius: float, first_depth: float) -> Table:
    """OperatingPointFit.formations() as a Table of FORMATIONS_COLUMNS; the first
    formation's top_m is `first_depth` (the oldest window kept) while its own
    windows are kept, else NaN (on a long log they fall out of the newest 256)."""
    keys = ["top_m", "formation", "top_m_lo", "top_m_hi", "points", "levels", "a1_N", "a1_N_lo", "a1_N_hi",
            "a2_Nm", "a2_Nm_lo", "a2_Nm_hi", "eps_Pa", "eps_Pa_lo", "eps_Pa_hi"]
    out = [[f[k] for k in keys] + [f[k] / radius ** 2 if radius > 0 else math.nan
                                   for k in ("a2_Nm", "a2_Nm_lo", "a2_Nm_hi")] + [f["status"]] for f in found]
    if out and math.isnan(out[0][0]) and found[0]["points"] > 0:  # its windows still kept: the first is the oldest
        out[0][0] = first_depth
    return Table(np.array(out, dtype=float).reshape(-1, len(FORMATIONS_COLUMNS)), FORMATIONS_COLUMNS)


def _formation_table(found, bin_m, radius, t, rop, w, tq, wob, on, depth) -> Table:
    """One row per depth bin with on-bottom rows (merged when the bit comes
    back to a bin: the latest fit stands): eps and the contact term a2/a^2
    with their intervals, Teale's MSE over the bin's rows drilling ahead
    (the work per volume, mean(WOB)/A + sum(omega T)/(A sum(ROP)), T the
    surface torque less the tare)."""
    by_bin: dict[int, list] = {}
    for key, a, b, r in found:
        prev = by_bin.get(key)
        sel = np.arange(a, b)
        by_bin[key] = [np.concatenate([prev[0], sel]) if prev else sel, r]
    area = math.pi * radius ** 2 if radius > 0 else math.nan
    out = []
    for key in sorted(by_bin):
        sel, r = by_bin[key]
        drill = sel[on[sel] & np.isfinite(rop[sel]) & (rop[sel] > 0) & np.isfinite(tq[sel])]
        mse = (float(np.mean(wob[drill]) / area + np.sum(np.abs(w[drill]) * tq[drill]) / (area * np.sum(rop[drill])))
               if len(drill) else math.nan)
        a2 = (r["a2_Nm"], r["a2_Nm_lo"], r["a2_Nm_hi"])
        contact = [v / radius ** 2 if radius > 0 else math.nan for v in a2]
        out.append([key * bin_m, (key + 1) * bin_m, r["points"], r["levels"], r["eps_Pa"], r["eps_Pa_lo"],
                    r["eps_Pa_hi"], *contact, mse, len(drill), r["status"]])
    return Table(np.array(out, dtype=float).reshape(-1, len(FORMATION_COLUMNS)), FORMATION_COLUMNS)


#: Logs sampled slower than this (median interval, s) take the operating-point
#: path in `drillcpp estimate --path auto`: the high-rate observer needs 25 Hz or
#: more (docs/ROBUSTNESS.md), rig logs are 1 Hz or slower.
SLOW_LOG_S = 0.2


def sample_interval(case_path: str, data_path: str, channel_map: Any = None, warn: Any = None) -> float:
    """The median interval [s] of the first block of a log's times (the
    columns found as sense_file finds them); NaN with fewer than two rows."""
    case = Case.load(case_path)
    cmap = io.case_log_map(case, f"case {case_path}") or io.ChannelMap()
    cmap = cmap.merged(io.load_map(channel_map, io.RIG_CHANNELS) if isinstance(channel_map, str) else channel_map)
    # the time alone: other columns (and their units) are the chosen path's to resolve
    cmap = dataclasses.replace(cmap, entries={k: v for k, v in cmap.entries.items() if k == "time"})
    with io.open_log(data_path, cmap, ("time",), lambda m: None, channels={"time": io.LOG_CHANNELS["time"]}) as log:
        for _, block in log.blocks():
            t = block[:, log.names.index("t_s")]
            d = np.diff(t[np.isfinite(t)])
            return float(np.median(d)) if len(d) else math.nan
    return math.nan


def sense_file(case_path: str, data_path: str, out_path: str, channel_map: Any = None, units: str = "si",
               formation_path: str | None = None, windows_path: str | None = None, broomstick_path: str | None = None,
               bin_m: float = 5.0, warn: Any = None, formations_path: str | None = None) -> dict[str, Any]:
    """The CLI's operating-point path (`drillcpp estimate --path
    operating-points`, and the default for logs slower than 5 Hz): reads the
    whole rig log (CSV, LAS or WITSML; columns by the case's [log] map, then
    `channel_map`, then the built-in aliases, with the rig-state channels),
    runs sense() and writes its rows (ROW_COLUMNS; in an SI CSV rig_state is
    the state's name, elsewhere its code; rig_state_code the WITS activity
    code) to out_path, the
    formation log to formation_path, the off-bottom windows to windows_path
    (CSV or LAS, SI or field units), and the broomstick plot to
    broomstick_path, and one row per formation found to formations_path.
    Returns the summary with rows, out_path and files."""
    case = Case.load(case_path)
    cmap = io.case_log_map(case, f"case {case_path}") or io.ChannelMap()
    cmap = cmap.merged(io.load_map(channel_map, io.RIG_CHANNELS) if isinstance(channel_map, str) else channel_map)
    io.output_column("t_s", units)  # a bad unit system fails before the run
    if broomstick_path:
        check_plot_path(broomstick_path)
    log = io.read_log(data_path, cmap, ("time", "omega_td", "torque"), warn, channels=io.RIG_CHANNELS)
    res = sense(log, case, bin_m=bin_m)
    meta = {"source": data_path, "case": case_path, "path": "operating points (docs/OPERATING_POINTS.md)"}
    write_state_rows(out_path, ROW_COLUMNS, np.asarray(res.rows), units, meta)  # CSV: the state by name
    files = [out_path]
    for path, cols, tab in ((formation_path, FORMATION_COLUMNS, res.formation),
                            (windows_path, WINDOW_COLUMNS, res.windows),
                            (formations_path, FORMATIONS_COLUMNS, res.formations)):
        if path:
            io.write_table(path, cols, tab, units, meta)
            files.append(path)
    if broomstick_path:
        with StringAtDepth(case) as s:
            broomstick_plot(broomstick_path, log, res.states, s, res.windows, res.tare,
                            title=f"broomstick: {data_path}")
        files.append(broomstick_path)
    return {**res.summary, "out_path": out_path, "files": files}
