"""Rig state on every row of a rig log, and depth tracking (docs/RIGSTATE.md).

The detector is the C core's (``drillcpp_rig_*``): surface channels in SI
(RIG_IN_COLUMNS) in, one row per sample out (RIG_OUT_COLUMNS): the state
(STATES, by code), its WITS activity code, the bit and hole depth (logged, or
tracked from the block position while the string hangs from the block), the
in-slips and on-bottom flags, the bit speed and the empty-block hook load in
use.

    import drillcpp as dc
    from drillcpp.rigstate import read_rig_log
    log = read_rig_log("rig.csv", "map.toml")
    out = dc.rig_states(log)              # Table of RIG_OUT_COLUMNS
    names = dc.RigState.names(out["rig_state"])
"""
from __future__ import annotations

import datetime as dt
import math
import time as _time
import warnings
from collections.abc import Mapping
from typing import Any

import numpy as np

from ._ffi import DrillcppWarning, InvalidInputError, as_double_ptr, check, constants, ffi, lib
from ._handle import StandaloneHandle, out_array
from ._stream import TextCsvWriter, check_array_size
from ._table import Table
from .io import RIG_CHANNELS, load_map, open_log, output_column, read_log, write_table

#: Input columns of the core, in order (DRILLCPP_RIG_IN_*), SI.
RIG_IN_COLUMNS = ["t_s", "block_position_m", "hook_load_N", "omega_td_rad_s", "tau_top_Nm", "flow_in_m3_s",
                  "standpipe_pressure_Pa", "pump_spm_1_s", "bit_depth_m", "hole_depth_m"]
#: Output columns (DRILLCPP_RIG_OUT_*): rig_state is the state's code (STATES),
#: rig_state_code the WITS activity code.
RIG_OUT_COLUMNS = ["t_s", "rig_state", "rig_state_code", "bit_depth_m", "hole_depth_m", "in_slips", "on_bottom",
                   "bit_speed_m_s", "block_weight_N"]
assert len(RIG_IN_COLUMNS) == lib.DRILLCPP_RIG_INPUTS and len(RIG_OUT_COLUMNS) == lib.DRILLCPP_RIG_OUTPUTS
#: State names by code (DRILLCPP_RIG_STATE_*).
STATES = [ffi.string(lib.drillcpp_rig_state_string(i)).decode() for i in range(lib.DRILLCPP_RIG_STATES)]
#: The rig-state index of a numeric output (LAS, where a column holds numbers only) in words:
#: written beside it (the LAS ~Parameter section's STATES item).
STATE_LEGEND = ", ".join(f"{i} {s}" for i, s in enumerate(STATES))
#: WITS activity code of each state, by name.
WITS = {name: int(lib.drillcpp_rig_state_wits(i)) for i, name in enumerate(STATES)}


def _settings() -> dict[str, tuple[int, str, float]]:
    out = {}
    key, unit, dflt = ffi.new("const char **"), ffi.new("const char **"), ffi.new("double *")
    for i in range(lib.DRILLCPP_RIG_P_COUNT):
        check(lib.drillcpp_rig_param_info(i, key, unit, dflt), lambda h: ffi.NULL, ffi.NULL)
        out[ffi.string(key[0]).decode()] = (i, ffi.string(unit[0]).decode(), float(dflt[0]))
    return out


#: Settings by key: (id, SI unit, default; NaN = not set).
SETTINGS = _settings()
assert len(SETTINGS) == len(constants("RIG_P")) - 1  # all but DRILLCPP_RIG_P_COUNT


class RigState(StandaloneHandle):
    """The rig-state detector of the C core: `update` one row (a live feed) or
    `run` many; settings by key (SETTINGS: ``block_weight_N``,
    ``slips_margin_N``, ``rpm_on_rad_s``, ...), checked at once. Use as a
    context manager or call close()."""

    _kind, _name = "rig", "rig state detector"

    def __init__(self, **settings: float):
        super().__init__()
        for k, v in settings.items():
            self.set(k, v)

    def set(self, key: str, value: float) -> None:
        """One setting (SI; NaN un-sets block_weight_N and initial_bit_depth_m)."""
        if key not in SETTINGS:
            raise InvalidInputError(f"rig setting {key!r} is unknown (settings: {', '.join(SETTINGS)})")
        try:
            v = float(value)
        except (TypeError, ValueError):
            raise InvalidInputError(f"rig.{key} = {value!r}: must be a number ({SETTINGS[key][1]})") from None
        self._call("set", SETTINGS[key][0], v)

    def get(self, key: str) -> float:
        """One setting's value (SI; NaN: not set)."""
        if key not in SETTINGS:
            raise InvalidInputError(f"rig setting {key!r} is unknown (settings: {', '.join(SETTINGS)})")
        v = ffi.new("double *")
        self._call("get", SETTINGS[key][0], v)
        return float(v[0])

    def reset(self) -> None:
        """Back to the start; settings are kept."""
        self._call("reset")

    def update(self, t: float, block_position: float = np.nan, hook_load: float = np.nan, rpm: float = np.nan,
               torque: float = np.nan, flow_in: float = np.nan, standpipe_pressure: float = np.nan,
               pump_rate: float = np.nan, bit_depth: float = np.nan, hole_depth: float = np.nan) -> Table:
        """One row in (SI: s, m, N, rad/s, N m, m^3/s, Pa, strokes/s, m, m; NaN =
        not logged), one output row out (a one-dimensional Table of RIG_OUT_COLUMNS)."""
        row = np.array([t, block_position, hook_load, rpm, torque, flow_in, standpipe_pressure, pump_rate,
                        bit_depth, hole_depth], dtype=float)
        out = out_array(None, 1, RIG_OUT_COLUMNS, "rig update")
        self._call("update", as_double_ptr(row), row.size, as_double_ptr(out), out.shape[1])
        return out[0]

    def run(self, rows: np.ndarray, out: np.ndarray | None = None) -> Table:
        """rows: (n, k) float64, the first k RIG_IN_COLUMNS (1 <= k <= 10; NaN or a
        missing column = not logged). Returns the (n, 9) Table of RIG_OUT_COLUMNS.
        A time before the previous row's raises InvalidInputError and changes nothing."""
        rows = np.ascontiguousarray(rows, dtype=float)
        if rows.ndim != 2 or not 1 <= rows.shape[1] <= len(RIG_IN_COLUMNS):
            raise InvalidInputError(f"rig run: rows must be (n, k) with 1 <= k <= {len(RIG_IN_COLUMNS)} columns "
                                    f"({', '.join(RIG_IN_COLUMNS)}), got shape {rows.shape}")
        n = rows.shape[0]
        res = out_array(out, n, RIG_OUT_COLUMNS, "rig run")
        if n:
            self._call("run", n, as_double_ptr(rows), rows.shape[1], as_double_ptr(res), res.shape[1])
        return res

    @staticmethod
    def names(codes: np.ndarray) -> list[str]:
        """State names of a rig_state column."""
        return [STATES[int(c)] if np.isfinite(c) and 0 <= c < len(STATES) else "unknown" for c in np.asarray(codes)]



#: What each state needs, for the message of a log that lacks it.
NEEDS = {
    "hook_load_N": "the hook load (HKLA) tells the string in the slips (connections, state in_slips) and "
                   "stops depth tracking while the block moves without the string",
    "block_position_m": "the block position (BPOS) gives the bit's motion: tripping in/out, reaming, circulating "
                        "and on/off bottom, and tracks the bit depth",
}


def check_channels(log: Mapping[str, np.ndarray], where: str = "log") -> list[str]:
    """Refuses a log the detector cannot work with (InvalidInputError naming the
    missing channel and the states that need it); returns warnings for the
    states that will not be seen."""
    def has(k: str) -> bool:
        return k in log and bool(np.isfinite(np.asarray(log[k], dtype=float)).any())

    if not has("t_s"):
        raise InvalidInputError(f"{where}: no time column (t_s): every row needs a time")
    missing = [k for k in ("hook_load_N", "block_position_m") if not has(k)]
    if len(missing) == 2 and not has("bit_depth_m"):
        raise InvalidInputError(
            f"{where}: no hook load and no block position (nor bit depth) column: {NEEDS['hook_load_N']}; "
            f"{NEEDS['block_position_m']}. Name them in --map (hook_load = {{column = \"...\", unit = \"...\"}}, "
            f"block_position = {{...}})")
    warns = []
    if not has("hook_load_N"):
        if not has("bit_depth_m"):
            raise InvalidInputError(
                f"{where}: no hook load column and no bit depth: depth tracking from the block position needs "
                f"the hook load ({NEEDS['hook_load_N']}); name it in --map (hook_load = {{column = \"...\", "
                f"unit = \"...\"}}) or give a bit depth column")
        warns.append(f"{where}: no hook load: connections (in_slips) cannot be told from the other states")
    if not has("block_position_m") and not has("bit_depth_m"):
        raise InvalidInputError(f"{where}: no block position and no bit depth column: {NEEDS['block_position_m']}; "
                                f"name one in --map (block_position = {{column = \"...\", unit = \"m\"}})")
    if not has("omega_td_rad_s"):
        raise InvalidInputError(f"{where}: no rotation speed (RPM) column: rotating on/off bottom, sliding and "
                                f"reaming are told apart by it; name it in --map (omega_td = {{column = \"...\", "
                                f"unit = \"rpm\"}})")
    if not any(has(k) for k in ("flow_in_m3_s", "pump_spm_1_s", "standpipe_pressure_Pa")):
        warns.append(f"{where}: no flow in, pump strokes or standpipe pressure: sliding, reaming and circulating "
                     f"cannot be told (their rows are unknown)")
    return warns


def learn_block_weight(log: Mapping[str, np.ndarray], slips_margin_N: float | None = None,
                       rpm_on_rad_s: float | None = None) -> float:
    """The empty block's hook load from a whole log, by the core's live rule
    (docs/RIGSTATE.md): the lowest hook load over two consecutive rows without
    rotation, once the hook load has fallen more than three slips margins below
    its highest; NaN when the log never shows such a drop (no connection)."""
    margin = SETTINGS["slips_margin_N"][2] if slips_margin_N is None else float(slips_margin_N)
    rpm_on = SETTINGS["rpm_on_rad_s"][2] if rpm_on_rad_s is None else float(rpm_on_rad_s)
    if "hook_load_N" not in log or "omega_td_rad_s" not in log:
        return math.nan
    hl = np.asarray(log["hook_load_N"], dtype=float)
    rpm = np.asarray(log["omega_td_rad_s"], dtype=float)
    ok = np.isfinite(hl)
    hl, still = hl[ok], np.abs(rpm[ok]) <= rpm_on  # NaN RPM: not still
    if len(hl) < 2:
        return math.nan
    lo = np.maximum(hl[1:], hl[:-1])[still[1:] & still[:-1]]
    hi = np.minimum(hl[1:], hl[:-1]).max()
    if not len(lo) or hi - lo.min() <= 3 * margin:
        return math.nan
    return float(lo.min())


def rig_states(log: Mapping[str, np.ndarray], detector: RigState | None = None, learn: bool = True,
               **settings: float) -> Table:
    """The rig state of every row of a log ({SI column name: values}, as
    drillcpp.io.read_log returns: t_s, block_position_m, hook_load_N,
    omega_td_rad_s, flow_in_m3_s, ...): a Table of RIG_OUT_COLUMNS. Settings by
    key (SETTINGS); a log lacking what the detector needs raises
    InvalidInputError naming the channel. Without block_weight_N (and with
    learn) the block weight is learned from the whole log first
    (learn_block_weight); the core alone learns it from the first connection on."""
    for w in check_channels(log):
        warnings.warn(w, DrillcppWarning, stacklevel=2)
    n = len(np.asarray(log["t_s"]))
    rows = np.full((n, len(RIG_IN_COLUMNS)), np.nan)
    for j, name in enumerate(RIG_IN_COLUMNS):
        if name in log:
            rows[:, j] = np.asarray(log[name], dtype=float)
    if learn and detector is None and math.isnan(settings.get("block_weight_N", math.nan)):
        # a whole log: the block weight from all of it, so that the first connection is seen too
        settings = {**settings, "block_weight_N": learn_block_weight(log, settings.get("slips_margin_N"),
                                                                     settings.get("rpm_on_rad_s"))}
    det = detector or RigState(**settings)
    try:
        return det.run(rows)
    finally:
        if detector is None:
            det.close()


def read_rig_log(path: str, channel_map: Any = None, warn: Any = None) -> dict[str, np.ndarray]:
    """A whole rig log as {SI column name: values} with the rig-state channels
    (drillcpp.io.RIG_CHANNELS: block_position_m, flow_in_m3_s, ...), for
    rig_states. channel_map: a ChannelMap or the path of a map file."""
    return read_log(path, channel_map, ("time",), warn, channels=RIG_CHANNELS)


#: The log channels the detector reads (channel map keys), for open_log's needs.
LOG_KEYS = ("time", "block_position", "hook_load", "omega_td", "torque", "flow_in", "standpipe_pressure",
            "pump_spm", "bit_depth", "hole_depth")


def parse_setting(text: str) -> tuple[str, float]:
    """``key=value`` of the CLI's --set (SI; SETTINGS) as (key, value)."""
    key, sep, value = text.partition("=")
    key = key.strip()
    if not sep or key not in SETTINGS:
        raise InvalidInputError(f"--set {text!r}: expected KEY=VALUE with KEY one of {', '.join(SETTINGS)}")
    try:
        return key, float(value)
    except ValueError:
        raise InvalidInputError(f"--set {text!r}: {value.strip()!r} is not a number ({SETTINGS[key][1]})") from None


def write_state_rows(path: str, columns: list[str], data: np.ndarray, units: str = "si",
                     meta: Mapping[str, str] | None = None, text: Mapping[str, list[str]] | None = None) -> None:
    """Rows with a ``rig_state`` column (the state index): CSV with the state by
    name (STATES), in SI or field units (drillcpp.io.output_column); LAS with the
    index, its legend (STATE_LEGEND) in the ~Parameter section. text: more
    columns written as text in CSV and left out of LAS (the ISO time stamp).
    A PATH.part renamed when complete."""
    text = dict(text or {})
    j = columns.index("rig_state")
    if path.lower().endswith(".las"):
        keep = [k for k, c in enumerate(columns) if c not in text]
        write_table(path, [columns[k] for k in keep], np.asarray(data, dtype=float)[:, keep], units,
                    {**(meta or {}), "states": STATE_LEGEND})  # the ~Parameter item STATES
        return
    conv = [output_column(c, units) for c in columns]
    state = np.nan_to_num(np.asarray(data[:, j], dtype=float)).astype(int)
    with TextCsvWriter(path, [n for n, _, _ in conv]) as w:
        for i, row in enumerate(np.asarray(data, dtype=float)):
            cells = ["" if not np.isfinite(v) else f"{v * f:.10g}" for v, (_, _, f) in zip(row, conv)]
            cells[j] = STATES[state[i]]
            for c, values in text.items():
                cells[columns.index(c)] = values[i]
            w.write(cells)


def rigstate_file(path: str, out_path: str, channel_map: Any = None, settings: Mapping[str, float] | None = None,
                  warn: Any = None) -> dict[str, Any]:
    """Reads a log (CSV, LAS, WITSML; drillcpp.io, with a map file or ChannelMap),
    classifies every row and writes OUT (CSV): t_s, the log's time stamp
    (``time``, when the log's times are absolute), rig_state (name),
    rig_state_code (WITS), bit_depth_m, hole_depth_m, in_slips, on_bottom.
    Returns a summary: rows, the share of each state, the time per row."""
    cmap = load_map(channel_map, RIG_CHANNELS) if isinstance(channel_map, str) else channel_map
    with open_log(path, cmap, ("time",), warn, channels=RIG_CHANNELS) as log:
        check_array_size(log.size // 16 if log.format == "csv" else log.size, len(log.names), f"log {path}")
        parts = [b for _, b in log.blocks()]
        origin = log.time_origin
        names = list(log.names)
    if not parts:
        raise InvalidInputError(f"log {path} has a header but no data rows")
    data = np.concatenate(parts)
    table = {n: data[:, i] for i, n in enumerate(names)}
    for w in check_channels(table, f"log {path}"):
        (warn or (lambda m: None))(w)
    rows = np.full((len(data), len(RIG_IN_COLUMNS)), np.nan)
    for j, name in enumerate(RIG_IN_COLUMNS):
        if name in table:
            rows[:, j] = table[name]
    settings = dict(settings or {})
    if math.isnan(settings.get("block_weight_N", math.nan)):
        settings["block_weight_N"] = learn_block_weight(table, settings.get("slips_margin_N"),
                                                        settings.get("rpm_on_rad_s"))
    with RigState(**settings) as det:
        t0 = _time.perf_counter()
        res = det.run(rows)
        elapsed = _time.perf_counter() - t0
    state = res["rig_state"].astype(int)
    out = np.asarray(res, dtype=float)[:, :7]
    head = ["t_s", "rig_state", "rig_state_code", "bit_depth_m", "hole_depth_m", "in_slips", "on_bottom"]
    text = {}
    if origin:  # the log's own time stamp beside t_s (CSV; LAS keeps t_s and the origin)
        stamps = [(origin + dt.timedelta(seconds=float(t))).isoformat() if np.isfinite(t) else "" for t in out[:, 0]]
        head.insert(1, "time")
        out = np.insert(out, 1, np.nan, axis=1)
        text = {"time": stamps}
    write_state_rows(out_path, head, out, "si", {"source": path, **({"origin": origin.isoformat()} if origin else {})},
                     text)
    share = {s: float(np.mean(state == i)) for i, s in enumerate(STATES)}
    return {"rows": len(res), "out_path": out_path, "share": share, "seconds_per_row": elapsed / max(len(res), 1),
            "time_origin": origin.isoformat() if origin else None}
