"""Parameter sweeps and the stick-slip map, run in parallel.

``sweep(case, grid)`` runs one whole simulation per point of a grid of case
values ("table.key" -> values; "section[i].key" for a section) and returns a
SweepResult: one array per grid key and per metric (``summarize``'s, by
default ``stick_slip_metrics`` over the run after its transient).

``stick_slip_map(case, rpm, wob_kN=... | rop_m_h=..., top_drive=...)`` is the
driller's question: each point drills on bottom at a constant set point and a
constant WOB (or ROP) from rest, and the stick-slip index of the bit speed
after the transient says whether the string stick-slips there. ``CLI: drillcpp
map``. ``drillcpp.with_estimates(case, est)`` (drillcpp.estimate) takes mu_s,
mu_k, a1, a2 from an ``estimate`` run so the map is that of the well as the
observer sees it now.

Every point is a task: the case as TOML text (``Case.to_toml``), rebuilt on
the worker (``Case.loads``) and simulated by the C core. Tasks run in this
process (``workers=1``), in local processes (default: one per core,
concurrent.futures), or on a Dask cluster (``scheduler="tcp://HOST:PORT"`` or a
``distributed.Client``; ``pip install 'drillcpp[dask]'``; the workers need
drillcpp installed): drillcpp._tasks.run_tasks. The simulation is
deterministic, so the results are identical whatever runs them.
"""
from __future__ import annotations

import itertools
import math
import os
import re
import tempfile
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from ._ffi import DrillcppError, DrillcppWarning, InvalidInputError, MissingDependencyError
from ._stream import CsvWriter, PartFile, Progress
from ._table import Table
from ._tasks import ClusterError, run_tasks  # noqa: F401 (ClusterError: raised by sweeps on Dask)
from .case import Bit, Case, CaseError, _Table
from .estimate import estimate_file
from .rig_log import SLOW_LOG_S, sample_interval, sense_file
from .simulator import Simulator
from .units import M_H, RPM

#: The columns of stick_slip_metrics (names carry their unit; no unit: dimensionless).
METRICS = ["ssi", "bit_mean_rpm", "bit_peak_rpm", "stick_fraction", "tau_bit_mean_Nm", "rop_m_h",
           "td_mean_rpm", "tau_top_mean_Nm", "tau_top_range_Nm"]
#: Below this bit speed [rad/s] (about 1 RPM) the bit counts as stuck (stick_fraction).
STICK_RAD_S = 0.1
#: Default cutter-face orientation number of the WOB -> ROP response (MODEL.md §12; Detournay & Defourny 1992):
#: the core's default of [bit] cutting_ratio_zeta.
ZETA_CUT = float(Bit().cutting_ratio_zeta)
#: The threshold of the map's stability boundary: SSI >= 1 means the bit stops (stick-slip).
SSI_BOUNDARY = 1.0
#: The controllers a map compares (the [top_drive] mode choices).
CONTROLLERS = ("pi", "impedance", "softtorque")
MITIGATION = ("impedance", "softtorque")
#: A map's runs: length [s], the start left out [s], and when a mitigation controller
#: engages [s] (plain PI before: the driller starts rotating, then switches it on).
DURATION_S, TRANSIENT_S, ENGAGE_S = 120.0, 80.0, 10.0


# ---- what one run reports ----
def stick_slip_metrics(out: Table, transient_s: float) -> dict[str, float]:
    """The stick-slip summary of a simulation (a Table of COLUMNS) over the rows
    after transient_s [s]: ssi = (max - min)/(2 mean) of the bit speed (the
    simulator's index over that window; inf when the bit does not turn, its mean
    below 0.01 rad/s), mean and peak bit speed [RPM], the share of the time the
    bit is stuck (below STICK_RAD_S), mean torque on bit [N m], mean ROP [m/h],
    mean top-drive speed [RPM], mean and peak-to-peak torque at the top of the
    string [N m]."""
    rows = out[out["t_s"] > transient_s]
    if len(rows) < 2:
        raise InvalidInputError(f"transient_s = {transient_s} s leaves fewer than 2 samples of the run "
                                f"({out['t_s'][-1] if len(out) else 0:g} s): shorten it or run longer")
    w = rows["omega_bit_rad_s"]
    mean = float(np.mean(w))
    top = rows["tau_top_Nm"]
    return {
        "ssi": float((w.max() - w.min()) / (2.0 * mean)) if mean > 1e-2 else math.inf,
        "bit_mean_rpm": mean / RPM,
        "bit_peak_rpm": float(w.max()) / RPM,
        "stick_fraction": float(np.mean(np.abs(w) < STICK_RAD_S)),
        "tau_bit_mean_Nm": float(np.mean(rows["tau_bit_Nm"])),
        "rop_m_h": float(np.mean(rows["rop_m_s"])) / M_H,
        "td_mean_rpm": float(np.mean(rows["omega_td_rad_s"])) / RPM,
        "tau_top_mean_Nm": float(np.mean(top)),
        "tau_top_range_Nm": float(top.max() - top.min()),
    }


Summarize = Callable[[Table, float], Mapping[str, float]]


def _simulate_text(text: str, duration_s: float, transient_s: float,
                   summarize: Summarize | None) -> tuple[dict[str, float], str, list[str]]:
    """One task: the case from TOML text, simulated for duration_s [s] by the C core,
    summarized. Returns (metrics, error message or "", warnings). Runs on a worker."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            case = Case.loads(text)
            with Simulator(case) as sim:
                out = sim.run_for(duration_s)
            metrics = dict((summarize or stick_slip_metrics)(out, transient_s))
            err = ""
        except DrillcppError as e:
            metrics, err = {}, str(e).splitlines()[0] if str(e) else type(e).__name__
    return metrics, err, [str(w.message) for w in caught]


def _simulate_task(args: tuple) -> tuple[dict[str, float], str, list[str]]:
    return _simulate_text(*args)


# ---- setting case values by name ----
_SECTION_KEY = re.compile(r"^section\[(\d+)\]\.(\w+)$")


def set_value(case: Case, name: str, value: Any) -> None:
    """Sets case value "table.key" (or "section[i].key") in place, in the key's unit."""
    m = _SECTION_KEY.match(name)
    if m:
        i = int(m.group(1))
        if i >= len(case.sections):
            raise CaseError(f"{name}: the case has {len(case.sections)} sections")
        setattr(case.sections[i], m.group(2), value)
        return
    table, dot, key = name.partition(".")
    t = getattr(case, table, None) if dot and not table.startswith("_") else None
    if not isinstance(t, _Table):
        raise CaseError(f"{name}: not a case value (write table.key, e.g. top_drive.setpoint_rpm, "
                        f"or section[0].length_m)")
    setattr(t, key, value)


def with_values(case: Case, values: Mapping[str, Any]) -> Case:
    """A copy of case with values {"table.key": value} set."""
    c = case.copy()
    for k, v in values.items():
        set_value(c, k, v)
    return c


def grid_points(grid: Mapping[str, Iterable[Any]] | Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """The points of a grid: the product of {key: values} (the first key varies
    slowest), or a list of {key: value} points as given."""
    if isinstance(grid, Mapping):
        keys = list(grid)
        vals = [list(np.atleast_1d(np.asarray(grid[k], dtype=object)).tolist()) for k in keys]
        return [dict(zip(keys, p)) for p in itertools.product(*vals)]
    pts = [dict(p) for p in grid]
    if pts and any(set(p) != set(pts[0]) for p in pts):
        raise InvalidInputError("sweep: every point must set the same keys")
    return pts


# ---- results ----
class SweepResult(Mapping):
    """The table of a sweep: a mapping column name -> numpy array (one row per
    point, in the grid's order): the grid keys, the metrics, and "error" (the
    message of a point that failed, else ""; its metrics are NaN)."""

    def __init__(self, columns: dict[str, np.ndarray], keys: Sequence[str], metrics: Sequence[str]):
        self._cols = columns
        self.grid_keys = list(keys)
        self.metrics = list(metrics)
        #: For a map: (set points [RPM], WOB [kN] or ROP [m/h] values, "wob_kN" or "rop_m_h").
        self.grid: tuple[np.ndarray, np.ndarray, str] | None = None

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self._cols[name]
        except KeyError:
            raise InvalidInputError(f"no column {name!r} (columns: {', '.join(self._cols)})") from None

    def __iter__(self):
        return iter(self._cols)

    def __len__(self) -> int:
        return len(self._cols)

    @property
    def columns(self) -> list[str]:
        """The column names: grid keys, metrics, "error"."""
        return list(self._cols)

    @property
    def rows(self) -> int:
        """The number of points."""
        return len(self._cols["error"])

    def numeric(self) -> Table:
        """The numeric columns as a Table (grid keys that are not numbers left out)."""
        names = [k for k, v in self._cols.items() if k != "error" and v.dtype.kind in "fiub"]
        return Table(np.column_stack([self._cols[k].astype(np.float64) for k in names]), names)

    def to_csv(self, path: str) -> None:
        """Writes the table as CSV (numbers as %.9g; the error column last, quoted)."""
        t = self.numeric()
        text_cols = [k for k in self._cols if k not in t.columns]
        if not text_cols:
            with CsvWriter(path, list(t.columns)) as w:
                w.write(np.asarray(t))
            return
        out = PartFile(path)
        try:
            with open(out.tmp, "w", encoding="utf-8", newline="\n") as f:
                f.write(",".join(list(t.columns) + text_cols) + "\n")
                for i in range(self.rows):
                    nums = [f"{x:.9g}" for x in np.asarray(t[i])]
                    txt = ['"' + str(self._cols[k][i]).replace('"', "'") + '"' for k in text_cols]
                    f.write(",".join(nums + txt) + "\n")
        except BaseException:
            out._discard()
            raise
        out._commit()

    def to_pandas(self) -> Any:
        """A pandas DataFrame (needs pandas)."""
        try:
            import pandas as pd
        except ImportError:
            raise MissingDependencyError("SweepResult.to_pandas needs pandas: pip install pandas") from None
        return pd.DataFrame(self._cols)

    def __repr__(self) -> str:
        return f"SweepResult({self.rows} points, columns={self.columns})"


def _collect(points: list[dict[str, Any]], outs: list[tuple], keys: Sequence[str]) -> SweepResult:
    names: list[str] = []
    for metrics, _, _ in outs:
        names += [k for k in metrics if k not in names]
    cols: dict[str, np.ndarray] = {}
    for k in keys:
        vals = [p[k] for p in points]
        try:
            cols[k] = np.asarray(vals, dtype=np.float64)
        except (TypeError, ValueError):
            cols[k] = np.asarray([str(v) for v in vals])
    for m in names:
        cols[m] = np.asarray([o[0].get(m, np.nan) for o in outs], dtype=np.float64)
    cols["error"] = np.asarray([o[1] for o in outs])
    failed = [o[1] for o in outs if o[1]]
    if failed:
        warnings.warn(f"sweep: {len(failed)} of {len(outs)} points failed (NaN); the first: {failed[0]}",
                      DrillcppWarning, stacklevel=3)
    seen: set[str] = set()
    for _, _, ws in outs:
        for w in ws:
            if w not in seen:
                seen.add(w)
                warnings.warn(w, DrillcppWarning, stacklevel=3)
    return SweepResult(cols, keys, names)


def _run_cases(cases: list[Case], duration_s: float, transient_s: float, summarize: Summarize | None,
               scheduler: Any, workers: int | None, progress: Progress | None,
               wait_s: float | None = None) -> list[tuple]:
    if not (math.isfinite(duration_s) and duration_s > 0):
        raise InvalidInputError(f"duration_s must be a number of seconds > 0, got {duration_s}")
    if not (math.isfinite(transient_s) and 0 <= transient_s < duration_s):
        raise InvalidInputError(f"transient_s must be in [0, duration_s = {duration_s:g}) s, got {transient_s}")
    if cases:
        cases[0].build_handle()  # a mistake common to every point fails here, once
    items = [(c.to_toml(), float(duration_s), float(transient_s), summarize) for c in cases]
    return run_tasks(_simulate_task, items, scheduler, workers, progress, wait_s)


def sweep(case: Case, grid: Mapping[str, Iterable[Any]] | Sequence[Mapping[str, Any]], *,
          duration_s: float | None = None, transient_s: float | None = None, summarize: Summarize | None = None,
          scheduler: Any = None, workers: int | None = None, progress: Progress | None = None) -> SweepResult:
    """Simulates case once per point of grid and summarizes each run.

    grid: {"table.key": values} (every combination; the first key varies
    slowest) or a list of {"table.key": value}; keys in their unit
    ("top_drive.setpoint_rpm", "drilling.rop_m_h", "friction.mu_static",
    "section[1].length_m"). duration_s [s]: each run's length (default the
    case's [numerics] duration_s); transient_s [s]: the start left out of the
    summary (default half the run). summarize(out, transient_s) -> {name:
    number}: default stick_slip_metrics (a module-level function: it is sent to
    the workers). scheduler, workers: where the runs go (run_tasks). Returns a
    SweepResult: the grid keys, the metrics and "error" per point."""
    points = grid_points(grid)
    keys = list(points[0]) if points else []
    duration = float(case.numerics.duration_s if duration_s is None else duration_s)
    transient = 0.5 * duration if transient_s is None else float(transient_s)
    cases = [with_values(case, p) for p in points]
    outs = _run_cases(cases, duration, transient, summarize, scheduler, workers, progress)
    return _collect(points, outs, keys)


# ---- the stick-slip map ----
#: The most values one range of a map may have (--rpm, --wob, --rop) and the most
#: points a map may run (set points x WOB/ROP values x controllers): each point is a
#: whole simulation, and the cases of every point are held until the map is done.
MAX_RANGE_VALUES = 10_000
MAX_MAP_POINTS = 100_000


def parse_range(text: str, flag: str = "range") -> np.ndarray:
    """"start:stop:step" (stop included when on the step), "a,b,c" or one number;
    finite numbers, at most MAX_RANGE_VALUES of them (flag names the option in
    messages: "--rpm")."""
    bad = (f"{flag} {text!r}: write start:stop:step (finite numbers, step > 0, stop >= start), "
           f"a,b,c or a number")
    try:
        if ":" in text:
            parts = [float(x) for x in text.split(":")]
            if len(parts) != 3 or not all(math.isfinite(x) for x in parts) or not parts[2] > 0 \
                    or parts[1] < parts[0]:
                raise ValueError
            q = (parts[1] - parts[0]) / parts[2] + 1e-9
            n = math.floor(q) + 1 if q <= MAX_RANGE_VALUES else q  # a step too small for its span: counted only
        else:
            parts = [float(x) for x in text.split(",")]
            if not parts or not all(math.isfinite(x) for x in parts):
                raise ValueError
            n = len(parts)
    except (ValueError, OverflowError):
        raise InvalidInputError(bad) from None
    if n > MAX_RANGE_VALUES:
        raise InvalidInputError(f"{flag} {text!r} has {n:.4g} values, more than the {MAX_RANGE_VALUES} a map "
                                f"takes (each is a whole simulation): use a larger step")
    if ":" in text:
        return parts[0] + parts[2] * np.arange(n)
    return np.asarray(parts)


def _string_length(case: Case) -> float:
    return float(sum(s.length_m for s in case.sections))


def bit_response(case: Case, zeta_cut: float = ZETA_CUT) -> Callable[[float, float], float]:
    """The steady drilling response of the case's bit: rop(wob [N], omega [rad/s]) -> ROP [m/s]
    (MODEL.md §12, after Detournay & Defourny 1992): W = a zeta_cut eps d + a l sigma, d =
    2 pi V/omega, so V = omega max(0, W - a l sigma) / (2 pi a zeta_cut eps); with a1 = pi a^2
    eps and a2 = mu_gamma a^2 l sigma this is V = omega a max(0, W - a2/(mu_gamma a)) /
    (2 zeta_cut a1). Needs the physical bit ([bit] radius_m, mu_gamma, ...): a1_N and a2_Nm
    alone do not say how WOB drives the bit."""
    b = case.bit
    if not (b.is_set("radius_m") and b.is_set("mu_gamma")):
        raise CaseError("a WOB map needs the physical bit ([bit] radius_m, specific_energy_Pa, mu_gamma, "
                        "wear_flat_m, contact_stress_Pa) for its WOB -> ROP response; or map over ROP (--rop)")
    a, mg = float(b.radius_m), float(b.mu_gamma)
    a1, a2 = b.coefficients()
    if not (a1 > 0 and zeta_cut > 0):
        raise CaseError("a WOB map needs a bit with a1 > 0 (specific_energy_Pa > 0) and zeta_cut > 0")
    w_flat = a2 / (mg * a) if mg > 0 else 0.0

    def rop(wob_N: float, omega: float) -> float:
        return omega * a * max(0.0, wob_N - w_flat) / (2.0 * zeta_cut * a1)
    return rop


def drilling_case(case: Case, rpm: float, wob_kN: float | None = None, rop_m_h: float | None = None,
                  top_drive: str | None = None, duration_s: float = DURATION_S, zeta_cut: float = ZETA_CUT,
                  engage_s: float | None = ENGAGE_S) -> Case:
    """One point of the map: case drilling on bottom from rest at a constant set point
    rpm [RPM] and a constant WOB wob_kN [kN] (the ROP from bit_response at the set
    point) or ROP rop_m_h [m/h] (WOB then 0 unless the case sets a constant one),
    with top-drive mode top_drive (default: the case's). The bit starts on bottom
    (hole depth = bit depth) at the case's bit depth. A mitigation controller
    (impedance, softtorque) engages at engage_s [s] unless the case sets
    [top_drive] engage_s (None: the case's, default 0: once the string turns,
    docs/CONTROLLERS.md)."""
    if (wob_kN is None) == (rop_m_h is None):
        raise InvalidInputError("a map point needs one of wob_kN or rop_m_h")
    c = case.copy()
    if top_drive is not None:
        c.top_drive.mode = top_drive
    if engage_s is not None and c.top_drive.mode in MITIGATION and not c.top_drive.is_set("engage_s"):
        c.top_drive.engage_s = float(engage_s)
    c.top_drive.setpoint_rpm = float(rpm)
    depth = c.drilling.bit_depth_m
    depth = _string_length(c) if depth is None else float(depth)
    c.drilling.bit_depth_m = depth
    c.drilling.hole_depth_m = depth
    if wob_kN is not None:
        v = bit_response(c, zeta_cut)(float(wob_kN) * 1e3, float(rpm) * RPM)
        c.drilling.wob_kN = float(wob_kN)
        c.drilling.rop_m_h = v / M_H
    else:
        c.drilling.rop_m_h = float(rop_m_h)
        wob = c.drilling.wob_kN
        c.drilling.wob_kN = float(wob) if isinstance(wob, (int, float)) else 0.0
    c.numerics.duration_s = float(duration_s)
    return c


def stick_slip_map(case: Case, rpm: Iterable[float], wob_kN: Iterable[float] | None = None,
                   rop_m_h: Iterable[float] | None = None, top_drive: Iterable[str] | str | None = None, *,
                   duration_s: float = DURATION_S, transient_s: float = TRANSIENT_S, zeta_cut: float = ZETA_CUT,
                   engage_s: float | None = ENGAGE_S, scheduler: Any = None, workers: int | None = None,
                   progress: Progress | None = None, wait_s: float | None = None) -> dict[str, SweepResult]:
    """The stick-slip map: {controller: SweepResult} over every set point rpm [RPM]
    and WOB wob_kN [kN] (or ROP rop_m_h [m/h]), for each top-drive mode in top_drive
    (default: the case's). Each point drills from rest (drilling_case; a mitigation
    controller engages at engage_s [s]) for duration_s [s]; the metrics (stick_slip_metrics: ssi, bit_mean_rpm,
    bit_peak_rpm, tau_bit_mean_Nm, rop_m_h, ...) are over the time after
    transient_s [s]. Columns: setpoint_rpm, wob_kN (a WOB map), the metrics, error.
    The points of every controller run as one batch (scheduler, workers: run_tasks)."""
    if (wob_kN is None) == (rop_m_h is None):
        raise InvalidInputError("stick_slip_map: give one of wob_kN or rop_m_h")
    modes = [case.top_drive.mode] if top_drive is None else \
        [top_drive] if isinstance(top_drive, str) else list(top_drive)
    rpm = [float(r) for r in rpm]
    axis = [float(x) for x in (wob_kN if wob_kN is not None else rop_m_h)]
    if not rpm or not axis or not modes:
        raise InvalidInputError("stick_slip_map: empty rpm, wob/rop or top_drive list")
    key = "wob_kN" if wob_kN is not None else "rop_m_h"
    total = len(rpm) * len(axis) * len(modes)
    if total > MAX_MAP_POINTS:
        raise InvalidInputError(f"stick_slip_map: {len(rpm)} set points x {len(axis)} {key} values x {len(modes)} "
                                f"controllers = {total} points, more than the {MAX_MAP_POINTS} a map runs: use "
                                f"larger steps (--rpm, --wob/--rop) or fewer controllers (--top-drive)")
    points = [{"setpoint_rpm": r, key: x} for r in rpm for x in axis]
    cases = [drilling_case(case, p["setpoint_rpm"], top_drive=m, duration_s=duration_s, zeta_cut=zeta_cut,
                           engage_s=engage_s, **{key: p[key]}) for m in modes for p in points]
    for i in range(len(modes)):  # a mistake common to a controller's points fails here, once
        with Simulator(cases[i * len(points)]):
            pass
    outs = _run_cases(cases, duration_s, transient_s, None, scheduler, workers, progress, wait_s)
    keys = ["setpoint_rpm"] + (["wob_kN"] if key == "wob_kN" else [])
    res = {}
    for i, m in enumerate(modes):
        part = outs[i * len(points):(i + 1) * len(points)]
        res[m] = _collect([{k: p[k] for k in keys} for p in points], part, keys)
        res[m].grid = (np.asarray(rpm), np.asarray(axis), key)
    return res


def boundary_rpm(result: SweepResult, threshold: float = SSI_BOUNDARY) -> dict[float, float]:
    """Per WOB (or ROP) of a map: the lowest set point [RPM] above which every point
    has ssi < threshold (NaN: stick-slip up to the highest set point mapped)."""
    rpm, axis, key = result.grid
    ssi = result["ssi"].reshape(len(rpm), len(axis))
    out = {}
    for j, y in enumerate(axis):
        bad = np.nonzero(~(ssi[:, j] < threshold))[0]
        out[float(y)] = float(rpm[0]) if len(bad) == 0 else \
            float(rpm[bad[-1] + 1]) if bad[-1] + 1 < len(rpm) else math.nan
    return out


def free_ranges(result: SweepResult, threshold: float = SSI_BOUNDARY) -> dict[float, list[tuple[float, float]]]:
    """Per WOB (or ROP) of a map: the runs of consecutive set points [RPM] with
    ssi < threshold, as (first, last) pairs (empty: stick-slip at every set point)."""
    rpm, axis, key = result.grid
    ssi = result["ssi"].reshape(len(rpm), len(axis))
    out: dict[float, list[tuple[float, float]]] = {}
    for j, y in enumerate(axis):
        runs: list[tuple[float, float]] = []
        before = False
        for r, ok in zip(rpm, ssi[:, j] < threshold):
            if ok:
                runs[-1:] = [(runs[-1][0], float(r))] if before else [*runs[-1:], (float(r), float(r))]
            before = bool(ok)
        out[float(y)] = runs
    return out


def format_ranges(ranges: Mapping[float, Sequence[tuple[float, float]]]) -> str:
    """free_ranges as text: "40: 40-200; 80: 40, 120-200; 100: none"."""
    def one(r):
        return f"{r[0]:g}" if r[0] == r[1] else f"{r[0]:g}-{r[1]:g}"
    return "; ".join(f"{y:g}: {', '.join(map(one, rs)) if rs else 'none'}" for y, rs in ranges.items())


# ---- many logs through the observer ----
LOG_SUFFIXES = (".csv", ".las", ".xml")
def _replay_task(args: tuple) -> dict[str, Any]:
    """One log: the case (TOML text, written to a temporary file), then
    estimate_file (the observer) or rig_log.sense_file (the operating-point
    path: `path`, or "auto" by the log's rate as `drillcpp estimate` decides).
    Returns the summary (last: {column: value}) with "path", "warnings" and
    "error"."""
    text, log, out, channel_map, path = args
    msgs: list[str] = []
    fd, tmp = tempfile.mkstemp(suffix=".toml")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        if path == "auto":
            path = "operating-points" if sample_interval(tmp, log, channel_map) > SLOW_LOG_S else "observer"
        if path == "operating-points":
            s = sense_file(tmp, log, out, channel_map, warn=msgs.append)
        else:
            s = estimate_file(tmp, log, out, warn=msgs.append, channel_map=channel_map)
            s["last"] = {k: float(v) for k, v in zip(s["last"].columns, np.asarray(s["last"]))}
        s["error"] = ""
    except (DrillcppError, OSError, ValueError) as e:
        s = {"error": str(e).splitlines()[0] if str(e) else type(e).__name__, "out_path": out}
    finally:
        os.remove(tmp)
    s.update(log=log, warnings=msgs, path=path)
    return s


def log_files(where: str | Sequence[str], what: str = "replay") -> list[str]:
    """The logs (LOG_SUFFIXES) of a folder, of a glob pattern ("logs/*.csv",
    "run*/**/*.las"), or of a list of paths, in name order; refused when
    none is found or a listed path is missing."""
    import glob
    if isinstance(where, str):
        if os.path.isdir(where):
            found = [os.path.join(where, f) for f in os.listdir(where) if f.lower().endswith(LOG_SUFFIXES)]
            if not found:
                kinds = ", ".join("*" + x for x in LOG_SUFFIXES)
                raise InvalidInputError(f"{what}: {where} is a directory with no logs ({kinds})")
            return sorted(found)
        if glob.has_magic(where):
            found = [p for p in glob.glob(where, recursive=True) if os.path.isfile(p)]
            if not found:
                raise InvalidInputError(f"{what}: no file matches {where!r}")
            return sorted(found)
        where = [where]
    missing = [p for p in where if not os.path.isfile(p)]
    if missing:
        raise InvalidInputError(f"{what}: no log {missing[0]!r} (a file, a folder of logs or a glob such as "
                                f"'logs/*.csv')")
    return sorted(where)


def replay(case: Case, folder: str | Sequence[str], out_dir: str, scheduler: Any = None, workers: int | None = None,
           progress: Progress | None = None, wait_s: float | None = None, channel_map: str | None = None,
           path: str = "observer") -> list[dict[str, Any]]:
    """Runs the estimate over every log of `folder` (a directory: its *.csv,
    *.las, *.xml, the formats drillcpp.io reads; a glob pattern; or a list of
    paths: log_files), writing out_dir/NAME_est.csv for each (NAME_EXT_est.csv
    when two logs differ only in the extension), in parallel (run_tasks; on a
    Dask cluster the paths must be visible to the workers, a shared file
    system). `path`: "observer" (estimate_file), "operating-points"
    (rig_log.sense_file) or "auto" (by each log's rate); `channel_map`: a map
    file for every log. The rows are those of one run per log. Returns one
    summary per log, in name order, with "log", "path", "warnings" and
    "error" ("" when it ran)."""
    if path not in ("observer", "operating-points", "auto"):
        raise InvalidInputError(f"replay: path {path!r} must be observer, operating-points or auto")
    logs = log_files(folder)
    os.makedirs(out_dir, exist_ok=True)
    case.build_handle()
    text = case.to_toml()
    items = [(text, os.path.abspath(p), os.path.abspath(os.path.join(out_dir, name)), channel_map, path)
             for p, name in zip(logs, replay_names(logs))]
    return run_tasks(_replay_task, items, scheduler, workers, progress, wait_s)


def replay_names(logs: Sequence[str]) -> list[str]:
    """The output name of each log: NAME_est.csv, or NAME_EXT_est.csv for logs whose
    names differ only in the extension (well.csv, well.las: well_csv_est.csv,
    well_las_est.csv), so no two logs write one file."""
    stems = [os.path.splitext(os.path.basename(p))[0] for p in logs]
    count: dict[str, int] = {}
    for st in stems:
        count[st.lower()] = count.get(st.lower(), 0) + 1
    names = [f"{st}_{os.path.splitext(p)[1][1:].lower()}_est.csv" if count[st.lower()] > 1 else f"{st}_est.csv"
             for p, st in zip(logs, stems)]
    if len({n.lower() for n in names}) != len(names):  # "a_csv.csv" beside "a.csv" and "a.CSV": refused
        dup = next(n for n in names if sum(m.lower() == n.lower() for m in names) > 1)
        raise InvalidInputError(f"replay: two logs would both write {dup}: rename one of them")
    return names
