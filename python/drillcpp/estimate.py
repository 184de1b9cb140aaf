"""Whole-log estimation: drillcpp.estimate(case, data) in memory, and
estimate_file (the CLI's `drillcpp estimate CASE.toml --data LOG -o EST.csv
[--plot EST.png]`) block by block; with_estimates(case, est) puts an estimate
run's settled values into a copy of the case (the model of the well now). In memory the data name their columns with
SI units (t_s [s], omega_td_rad_s [rad/s], tau_top_Nm or tau_motor_Nm [N m],
...); files are read by drillcpp.io (CSV, LAS, WITSML; rig names and units)."""
from __future__ import annotations

import dataclasses
import datetime as _dt
import math
import os
import re
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from . import io
from ._ffi import DrillcppError, DrillcppWarning, InvalidInputError
from ._stream import Decimator, Progress, check_array_size, check_disk
from ._table import EST_COLUMNS, MEAS_COLUMNS, ColumnData, Table, as_columns
from .case import Case, CaseError
from ._state import StateFile, signals_held
from .depth_follow import DepthFollower
from .formation import COLUMNS as FORMATION_COLUMNS
from .formation import FormationLog, bit_radius
from .observer import FLAG_CLOCK_STALLED, Observer
from .plotting import plot_estimates, plot_formation

#: The optional measurement columns a log may have, in MEAS_COLUMNS order:
#: block velocity [m/s], bit and hole depth [m MD], weight on bit [N], on bottom (0/1).
OPTIONAL = MEAS_COLUMNS[3:]
#: Log columns plotted against the estimates when a log has them (a simulated log's truth).
TRUTH = ["omega_bit_rad_s", "tau_bit_Nm"]


def read_log(path: str, channel_map: io.ChannelMap | str | None = None) -> dict[str, np.ndarray]:
    """The whole log in memory, as {SI column name: values} (drillcpp.io.read_log:
    CSV, LAS or WITSML, rig column names and units through the channel map or
    the built-in aliases; refused over 2 GiB)."""
    return io.read_log(path, channel_map)


def plan(case: Case, names: Iterable[str]) -> tuple[Case, dict[int, str]]:
    """The case with the input mode the log's torque column needs, and
    {measurement column index: log column name}."""
    names = set(names)
    for k in ("t_s", "omega_td_rad_s"):
        if k not in names:
            raise InvalidInputError(f"estimate: the data need a column {k}")
    wants = "tau_motor_Nm" if case.observer.input == "motor-torque" else "tau_top_Nm"
    other = "tau_top_Nm" if wants == "tau_motor_Nm" else "tau_motor_Nm"
    if wants not in names:
        if other not in names:
            raise InvalidInputError("estimate: the data need a torque column, tau_motor_Nm or tau_top_Nm")
        case = case.copy()
        case.observer.input = "surface-torque" if other == "tau_top_Nm" else "motor-torque"
        wants = other
    cols = {0: "t_s", 1: "omega_td_rad_s", 2: wants}
    cols.update({j: k for j, k in enumerate(OPTIONAL, start=3) if k in names})
    return case, cols


def measurement_matrix(case: Case, data: ColumnData) -> tuple[np.ndarray, Case]:
    """The (n, 8) measurement rows (MEAS_COLUMNS) and the case with the input mode
    the data's torque column needs. data: a dict of columns, a Table (simulate's
    output), a pandas DataFrame or a structured array, by SI column name."""
    data = as_columns(data, "estimate")
    case, cols = plan(case, data)
    try:
        cols_data = {j: np.asarray(data[k], dtype=np.float64) for j, k in cols.items()}
    except (TypeError, ValueError) as e:
        raise InvalidInputError(f"estimate: the data must be numbers: {e}") from None
    n = len(cols_data[0])
    for j, v in cols_data.items():
        if v.shape != (n,):
            raise InvalidInputError(f"estimate: column {cols[j]} has shape {v.shape}, t_s has ({n},)")
    check_array_size(n, len(EST_COLUMNS), "estimate")
    m = np.full((n, len(MEAS_COLUMNS)), np.nan)
    for j, v in cols_data.items():
        m[:, j] = v
    return m, case


def _warn(message: str) -> None:
    warnings.warn(message, DrillcppWarning, stacklevel=3)


class _Run:
    """The observer over a stream of measurement blocks. A block the C
    library refuses (a bad time) is redone row by row to name the row; with
    skip_jumps a lone row far ahead in time is skipped (warned) instead."""

    MAX_SKIPPED_IN_A_ROW = 3

    def __init__(self, obs: Observer, where: Callable[[int], str], skip_jumps: bool,
                 warn: Callable[[str], Any] = _warn, time_name: str = "t_s",
                 show: Callable[[float], str] = lambda t: f"{t:.9g}", follow_depth: bool = True):
        self.obs, self.where, self.skip_jumps, self.warn = obs, where, skip_jumps, warn
        self.time_name, self.show = time_name, show  # the log's time column and how it writes a time
        self.last_t = None
        self.skipped = 0
        self._in_a_row = 0
        self._first_skip = None
        self.health = np.zeros(3, dtype=np.int64)
        self.rows = 0
        self.kept = None
        self.first_t = None      # the first row's time, and whether a later row's is later
        self.advanced = False
        self.stalled = 0         # rows whose time is the row before's (flagged clock_stalled)
        self._first_stall: list = []  # [first row, its time, last row, rows] of the first run of stalled rows
        self._stall_count = 0          # runs of stalled rows
        self._prev_stalled = False
        self._pending: list[str] = []  # warnings held until the skipped rows prove to be lone bad rows
        self.depth = DepthFollower(obs, warn, follow_depth)  # the observer's string with the log's bit depth

    def __call__(self, meas: np.ndarray, ids: np.ndarray, out: np.ndarray) -> np.ndarray:
        """Estimates for the rows kept: all, unless a row was skipped (then self.kept
        is the mask of the rows kept; None when all were). The observer's string
        follows the log's bit depth (follow_depth): the block is cut there."""
        at = self.depth.cuts(meas)
        if at is None:
            return self._block(meas, ids, out)
        parts, kept = [], []
        for a, b in zip([0, *at], [*at, len(meas)]):
            if a > 0:
                self.depth.move(float(meas[a, MEAS_COLUMNS.index("bit_depth_m")]), self.where(ids[a]))
            if b > a:
                parts.append(self._block(meas[a:b], ids[a:b], out[a:b]).copy())
                kept.append(np.ones(b - a, dtype=bool) if self.kept is None else self.kept)
        self.kept = None if all(k.all() for k in kept) else np.concatenate(kept)
        est = np.concatenate(parts) if parts else out[:0]
        out[:len(est)] = est
        return out[:len(est)]

    def _block(self, meas: np.ndarray, ids: np.ndarray, out: np.ndarray) -> np.ndarray:
        before = self.last_t
        try:
            est = self.obs.run(meas, out=out[:len(meas)])
            self.kept = None
            if len(meas):
                self.last_t = meas[-1, 0]
                self._in_a_row = 0
                self.flush()
        except InvalidInputError:
            est = self._row_by_row(meas, ids, out)
        self._stalls(est, before, ids if self.kept is None else ids[self.kept])
        h = est["health"]
        self.health += np.bincount(np.clip(h, 0, 2).astype(np.int64), minlength=3)
        self.rows += len(est)
        return est

    def _row_by_row(self, meas, ids, out):
        keep = self.kept = np.zeros(len(meas), dtype=bool)
        for r in range(len(meas)):
            t, where, name = meas[r, 0], self.where(ids[r]), self.time_name
            if not np.isfinite(t):
                raise InvalidInputError(f"{where}: {name} = {t} is not a finite time", field=name)
            if self.last_t is not None and t < self.last_t:
                raise InvalidInputError(f"{where}: {name} = {self.show(t)} goes backwards (the row before has "
                                        f"{name} = {self.show(self.last_t)}): the log must be in time order",
                                        field=name)
            try:
                self.obs.run(meas[r:r + 1], out=out[r:r + 1])
            except DrillcppError as e:
                if not isinstance(e, InvalidInputError) or not self.skip_jumps:
                    field = _strip_row(e.field) if e.field else None
                    raise type(e)(f"{where}: {_strip_row(str(e))}", e.status, field) from None
                self.skipped += 1
                self._in_a_row += 1
                if self._in_a_row == 1:
                    self._first_skip = (where, t)
                if self._in_a_row > self.MAX_SKIPPED_IN_A_ROW:
                    w, t0 = self._first_skip
                    raise InvalidInputError(
                        f"{w}: {name} jumps from {self.show(self.last_t)} to {self.show(t0)} and the rows after it "
                        f"continue from there: a gap longer than the observer accepts (a new run?): split the log "
                        f"at that line", field=name)
                if self.skipped <= 5:
                    self._pending.append(f"{where}: row skipped: {_strip_row(str(e))}")
                continue
            keep[r] = True
            self.last_t = t
            self._in_a_row = 0
            self.flush()
        return out[:len(meas)][keep]

    def flush(self) -> None:
        """Emits the warnings held (a failure instead discards them: one line for an error)."""
        for w in self._pending:
            self.warn(w)
        self._pending.clear()

    def _stalls(self, est: np.ndarray, before: float | None, ids: np.ndarray) -> None:
        """Flags (clock_stalled, health degraded) the rows whose time is the row before's:
        the core takes a repeated time as no time passed, so a stopped clock would hold
        the model still and its rows would look healthy."""
        arr = est.view(np.ndarray)
        t = arr[:, EST_COLUMNS.index("t_s")]
        if not len(t):
            return
        if self.first_t is None:
            self.first_t = t[0]
        self.advanced = self.advanced or bool(np.any(t > self.first_t))
        prev = np.concatenate([[np.nan if before is None else before], t[:-1]])
        stalled = t == prev
        carried, self._prev_stalled = self._prev_stalled, bool(stalled[-1])
        if not stalled.any():
            return
        fi, hi = EST_COLUMNS.index("flags"), EST_COLUMNS.index("health")
        arr[stalled, fi] = (arr[stalled, fi].astype(np.int64) | FLAG_CLOCK_STALLED).astype(np.float64)
        arr[stalled, hi] = np.maximum(arr[stalled, hi], 1)
        self.stalled += int(stalled.sum())
        for r in np.flatnonzero(stalled):
            if stalled[r - 1] if r else carried:
                if self._stall_count == 1:    # the first stall goes on
                    self._first_stall[2:] = [ids[r], self._first_stall[3] + 1]
            else:
                self._stall_count += 1
                if self._stall_count == 1:
                    self._first_stall = [ids[r], t[r], ids[r], 1]

    def finish(self, what: str) -> None:
        """At the end of the log (what: "log PATH"): refuses a clock that never advanced,
        warns (one line) of the rows whose clock stopped."""
        name = self.time_name
        if self.rows > 1 and not self.advanced:
            raise InvalidInputError(f"{what}: {name} never advances: all {self.rows} rows are at "
                                    f"{self.show(self.first_t)} (a date without a time of day, or a clock that "
                                    f"stopped?): the observer needs each row's time", field=name)
        if self.stalled:
            first, last, n = self._first_stall[0], self._first_stall[2], self._first_stall[3]
            more = f"; {self._stall_count - 1} more such run(s)" if self._stall_count > 1 else ""
            self.warn(f"{self.where(first)}: {name} stops advancing at {self.show(self._first_stall[1])}: "
                      f"{n} row(s) repeat the time of the row before, through {self.where(last)}{more}; "
                      f"{self.stalled} row(s) in all flagged clock_stalled (health degraded): a clock that "
                      f"stopped, or stamps without their time of day?")


def _strip_row(msg: str) -> str:
    """The C message (or field) names the row of a one-row batch ("measurements[0].t_s = ..."): drop that."""
    return re.sub(r"^measurements\[\d+\]\.", "", msg)


def estimate(case: Case, data: ColumnData, progress: Progress | None = None) -> Table:
    """Runs the observer over a whole log in memory; returns the (n, len(EST_COLUMNS))
    Table of estimates (``est["mu_static"]``, ``est["a1_N"]`` [N], ...).

    data: a dict of columns, a Table (simulate's output), a pandas DataFrame or a
    structured array with at least t_s [s], omega_td_rad_s [rad/s] and a torque,
    tau_top_Nm or tau_motor_Nm [N m] (the case's [observer] input is switched to
    the one given); optional rop_m_s [m/s], bit_depth_m, hole_depth_m [m],
    wob_N [N], on_bottom (0/1). A bad time (not finite, backwards, far ahead)
    raises InvalidInputError naming the row. Refuses results over 2 GiB
    (ResourceError): use the CLI or Observer.run in blocks."""
    meas, case = measurement_matrix(case, data)
    out = Table(np.empty((meas.shape[0], len(EST_COLUMNS))), EST_COLUMNS)
    with Observer(case) as obs:
        run = _Run(obs, lambda i: f"estimate: row {i}", skip_jumps=False)
        chunk = 2000
        for i in range(0, meas.shape[0], chunk):
            block = meas[i:i + chunk]
            run(block, np.arange(i, i + len(block)), out[i:i + chunk])
            if progress:
                progress(min(i + chunk, meas.shape[0]), meas.shape[0])
        run.finish("estimate: the data")
    return out


def estimate_file(case_path: str, data_path: str, out_path: str, plot_path: str | None = None,
                  progress: Progress | None = None, warn: Callable[[str], Any] | None = None,
                  channel_map: io.ChannelMap | str | None = None, units: str = "si",
                  state_path: str | None = None, follow: "io.Follow | None" = None,
                  formation_path: str | None = None, formation_bin: str | float | None = None,
                  formation_plot: str | None = None, state_every: int | None = None,
                  sinks: Sequence[Callable[[np.ndarray, dict[str, np.ndarray]], Any]] = (),
                  wits0: "io.Wits0Source | None" = None) -> dict[str, Any]:
    """The CLI's estimate: reads the log (drillcpp.io.open_log: CSV, LAS or WITSML;
    columns by the case's [log] map, then channel_map (a ChannelMap or a map
    file's path) on top, then the built-in aliases), runs the observer and writes
    the estimates (EST_COLUMNS) block by block (bounded memory for CSV) as CSV, or
    LAS when out_path ends .las, in SI or field units (units "si" or "field"),
    and a plot of them to plot_path if given (needs drillcpp[plot]). A row whose
    time jumps more than the observer accepts ([observer] max_gap_s, 3600 s)
    ahead of the row before is skipped with a warning; more than three such rows
    in a row are a gap in the log, an error. Warnings go to warn(message)
    (default: DrillcppWarning): the log's unused columns, and one when over 10 %
    of the rows are degraded or lost.

    Returns a summary: rows (estimates written), skipped (rows), degraded and lost
    (shares of the rows, 0..1), last (the last estimate row, a Table row), events
    (names of the observer events seen), columns ({SI name: the log column and
    unit it came from}), time_origin (ISO 8601 time of t_s = 0 when the log's
    times are absolute, else None), out_path, plot_path, resumed_after (the
    time [s] a state file continued from, else None).

    state_path: a checkpoint file (Observer.save). When it exists the observer
    continues from it and the log's rows up to its last sample are skipped
    (the log may be the same file, grown since, or the next file of the same
    clock); after the run the state is written there again (atomically: a
    temporary file in the same folder, fsync, rename), so a restarted process
    carries on with outputs bit-identical to an uninterrupted run. Beside it,
    STATE.json records the time of t_s = 0 (absolute times) and the state's
    last time: a log with absolute times has its t_s shifted onto the state's
    clock; a log whose clock cannot be related to the state's (elapsed times
    after absolute ones or the reverse, no record) is refused. With follow,
    the state is also written when the feed is stopped (Ctrl-C, SIGTERM) and
    every state_every rows.

    follow: a live feed (an io.Follow): the CSV log (data_path "-": standard
    input) is read row by row as it arrives and every estimate row is written
    and flushed at once (out_path "-": standard output), across gaps, until
    the feed ends (the pipe closes, or the file is idle for follow.idle_exit_s).

    formation_path: also write a formation log there (drillcpp.formation: eps and
    the contact term per bit-depth bin of formation_bin, a length such as "0.5m"
    or "1ft", default 0.5 m (1 ft with field units), and Teale's MSE; CSV, or LAS
    when it ends .las); formation_plot: its depth-track figure. Needs the bit
    radius ([bit] radius_m) and a bit or hole depth column; summary
    "formation_bins" counts its rows.

    sinks: callables sink(est, rows) given every block of estimate rows as it is
    written (est: an (n, len(EST_COLUMNS)) array in SI; rows: the log's columns
    of the same n rows by SI name): the live outputs (a WITS0 server, the
    dashboard) beside the file. A sink must not keep est (its buffer is reused).

    wits0: a live WITS0 feed (an io.Wits0Source; data_path its url) read as
    follow reads a CSV feed: row by row, each estimate written and flushed;
    its item map replaces the case's [log] table and channel_map; summary
    "wits0" has its counts (frames, faults, time source)."""
    case = Case.load(case_path)
    warn = warn or _warn
    _distinct_outputs(data_path, {"-o": out_path, "--plot": plot_path, "--formation-log": formation_path,
                                  "--formation-plot": formation_plot, "--state": state_path})
    state = StateFile(state_path) if state_path else None
    follow = follow or wits0  # a WITS0 feed is live: written row by row, flushed
    if state_every is not None and not (follow and state):
        raise InvalidInputError("--state-every needs --follow and --state (a batch run writes its output, and so "
                                "its state, only at the end)")
    if state_every is not None and not (isinstance(state_every, int) and state_every >= 1):
        raise InvalidInputError(f"--state-every must be a number of rows >= 1, got {state_every!r}")
    cmap = io.case_log_map(case, f"case {case_path}") or io.ChannelMap()
    cmap = cmap.merged(io.load_map(channel_map, io.RIG_CHANNELS) if isinstance(channel_map, str) else channel_map)
    # one map serves both paths: the rig-state channels it names are the operating-point path's, not read here
    cmap = dataclasses.replace(cmap, entries={k: v for k, v in cmap.entries.items() if k in io.LOG_CHANNELS})
    io.output_column("t_s", units)  # a bad unit system fails before the run
    with io.open_log(data_path, cmap, io.ESTIMATE_NEEDS, warn, follow=None if wits0 else follow, wits0=wits0) as log:
        case, cols = plan(case, log.names)
        flog = _formation_log(case, log.names, formation_bin, units) if formation_path or formation_plot else None
        src = [log.names.index(k) for k in cols.values()]
        dst = list(cols)
        # Drawn beside the estimates: the truth of a simulated log, the measured speed and torque.
        shown = [k for k in TRUTH if k in log.names] + [cols[1], cols[2]]
        shown_idx = [log.names.index(k) for k in shown]
        ne = len(EST_COLUMNS)
        dec = Decimator(ne + 1 + len(shown)) if plot_path else None
        out = Table(np.empty((log.block, ne)), EST_COLUMNS)
        last = None
        tcol = log.cols[log.names.index("t_s")].name
        with Observer(case) as obs:  # model warnings: DrillcppWarning at creation
            resumed = state.load(obs) if state else None
            run = _Run(obs, log.where, skip_jumps=True, warn=warn, time_name=tcol, show=log.clock.show)
            writer = None
            shift = None      # added to the log's t_s: the state's clock (0 without a state)
            origin = None     # the time of t_s = 0 when the times are absolute
            unsaved = 0       # rows estimated since the state file was last written
            live_state = bool(follow and state)
            try:
                for lines, data in log.blocks():
                    if shift is None:  # the first block: the log's clock is known now
                        shift, origin = state.relate(log, data_path) if state else (0.0, log.time_origin)
                        run.show = _shown(log.clock, origin)
                    if shift:
                        t = data[:, src[0]] + shift
                        data[:, src[0]] = np.round(t, 6) if log.clock.mode == "stamp" else t  # stamps: whole us
                    if writer is None:  # early: rows estimated from the first block's share of the file
                        if not follow:
                            rows = int(len(data) * log.size / max(1, log.consumed)) + 1
                            check_disk(out_path, rows, ne)
                        writer = io.open_output(out_path, EST_COLUMNS, units,
                                                {**_meta(case_path, data_path, origin),
                                                 **({"timesrc": wits0.time_source} if wits0 else {})},
                                                live=bool(follow))
                    if resumed is not None:  # rows the saved state has seen already
                        new = data[:, src[0]] > resumed
                        lines, data = lines[new], data[new]
                        if not len(data):
                            continue
                    meas = np.full((len(data), len(MEAS_COLUMNS)), np.nan)
                    meas[:, dst] = data[:, src]
                    with signals_held(live_state):  # a stop lands between rows: the state matches the output
                        est = run(meas, lines, out)
                        writer.write(est)
                    if len(est):
                        last = est[-1].copy()
                    if dec is not None and len(est):
                        rows = data if run.kept is None else data[run.kept]
                        dec.add(np.hstack([est, rows[:, [0] + shown_idx]]))
                    if (flog is not None or sinks) and len(est):
                        rows = data if run.kept is None else data[run.kept]
                        by_name = {k: rows[:, i] for i, k in enumerate(log.names)}
                        if flog is not None:
                            flog.add(est, by_name)
                        for sink in sinks:
                            sink(est, by_name)
                    unsaved += len(est)
                    if state_every is not None and unsaved >= state_every:
                        state.save(obs, origin)
                        unsaved = 0
                    if progress and not follow:
                        progress(min(log.consumed, log.size), log.size)
                if writer is None:
                    raise InvalidInputError(f"wits0 {data_path}: no frame with a time and an item drillcpp reads "
                                            f"arrived" if wits0 else f"log {data_path} has a header but no data rows")
                run.flush()
                if last is None and resumed is None:
                    raise InvalidInputError(f"log {data_path}: every row was refused (bad times)")
                run.finish(f"log {data_path}")
                if state:
                    state.save(obs, origin)
                events = sorted({name for _, name, _ in obs.events()} - {"warm_start"})
            except BaseException as e:
                # A live feed stopped (Ctrl-C, SIGTERM): its output stays, so does the state of its rows.
                if live_state and isinstance(e, KeyboardInterrupt) and unsaved:
                    state.save(obs, origin)
                if writer is not None:
                    writer.abort()
                raise
            writer.close()
        origin = io.iso(origin) if origin is not None else None
        columns = dict(log.columns)
    if dec is not None:
        d = dec.rows
        lg = {"t_s": d[:, ne], **{k: d[:, ne + 1 + i] for i, k in enumerate(shown)}}
        plot_estimates(Table(d[:, :ne], EST_COLUMNS), plot_path, lg)
    if flog is not None:
        ft = flog.table()
        flog.report(warn, formation_path or formation_plot)
        if formation_path:
            io.write_table(formation_path, FORMATION_COLUMNS, ft, units,
                           {**_meta(case_path, data_path, log.time_origin), "bin": f"{flog.bin:g} m"})
        if formation_plot:
            plot_formation(ft, formation_plot, title=os.path.basename(data_path))
    n = run.rows
    deg, lost = (run.health[1] / n, run.health[2] / n) if n else (0.0, 0.0)
    if deg + lost > 0.10:
        why = f" (events: {', '.join(events)})" if events else ""
        warn(f"{100 * (deg + lost):.1f} % of the estimates were degraded or lost{why}: "
             f"check the health and flags columns before trusting them")
    return {"rows": n, "skipped": run.skipped, "degraded": float(deg), "lost": float(lost), "last": last,
            "events": events, "columns": columns, "time_origin": origin, "out_path": out_path,
            "plot_path": plot_path, "resumed_after": resumed,
            "formation_bins": len(ft) if flog is not None else None, "wits0": wits0.stats if wits0 else None}


def _formation_log(case: Case, names: Iterable[str], bin_len: str | float | None, units: str):
    """The formation log to fill while estimating (checked before the run)."""
    if not {"bit_depth_m", "hole_depth_m"} & set(names):
        raise InvalidInputError("--formation-log needs the bit depth: the log has no bit or hole depth column")
    default = "1ft" if units == "field" else "0.5m"
    return FormationLog(bit_radius(case), bin_len if bin_len is not None else default,
                        float(case.observer.rop_threshold_m_h) / 3600.0)


def _distinct_outputs(data_path: str, paths: dict[str, str | None]) -> None:
    """Refuses two outputs on one path (one would replace the other) and an output on the log."""
    seen: dict[str, str] = {}
    if data_path and data_path != "-":
        seen[os.path.realpath(data_path)] = "--data"
    for flag, p in paths.items():
        if not p or p == "-":
            continue
        key = os.path.realpath(p)
        if key in seen:
            raise InvalidInputError(f"{flag} {p} is the same file as {seen[key]}: one would replace the other; "
                                    f"give each output its own file")
        seen[key] = flag


def _shown(clock: Any, origin: _dt.datetime | None) -> Callable[[float], str]:
    """How a time on the run's clock (t_s from origin) is written in messages."""
    if origin is None or origin == getattr(clock, "origin", None):
        return clock.show
    return lambda t: io.iso(origin + _dt.timedelta(seconds=t)) if math.isfinite(t) else "empty or null"


def _meta(case_path: str, data_path: str, origin: _dt.datetime | None) -> dict[str, str]:
    """What a LAS output's ~Parameter section records about the run (origin: the time of t_s = 0)."""
    meta = {"case": os.path.basename(case_path), "log": os.path.basename(data_path)}
    if origin is not None:
        meta["time0"] = io.iso(origin) + " (t_s = 0)"
    return meta


# ---- estimates into the case ----
ESTIMATED = {"mu_static": ("friction", "mu_static"), "mu_kinetic": ("friction", "mu_kinetic"),
             "a1_N": ("bit", "a1_N"), "a2_Nm": ("bit", "a2_Nm")}
#: Observer phases whose estimates have settled: mu_s, mu_k are tuned in
#: off-bottom tuning (1) and then held; a1, a2 in on-bottom tuning (4).
MU_PHASES, BIT_PHASES = (1, 2, 3, 4), (4,)


def _read_csv(path: str) -> dict[str, np.ndarray]:
    """The columns of a CSV table of numbers with a header line ("#" lines skipped)."""
    try:
        with open(path, encoding="utf-8") as f:
            lines = [ln for ln in f if ln.strip() and not ln.lstrip().startswith("#")]
    except (OSError, UnicodeDecodeError) as e:
        raise InvalidInputError(f"estimates {path}: cannot read it: {e}") from None
    if len(lines) < 2:
        raise InvalidInputError(f"estimates {path}: a header line and rows of numbers are needed")
    names = [h.strip() for h in lines[0].split(",")]
    try:
        data = np.loadtxt(lines[1:], delimiter=",", ndmin=2)
    except ValueError as e:
        raise InvalidInputError(f"estimates {path}: not a CSV table of numbers ({e})") from None
    if data.shape[1] != len(names):
        raise InvalidInputError(f"estimates {path}: {data.shape[1]} values a row, {len(names)} names")
    return {n: data[:, i] for i, n in enumerate(names)}


def settled_estimates(est: Any) -> dict[str, float]:
    """The last healthy settled values of an estimate run (a CSV path or columns with
    mu_static, mu_kinetic, a1_N, a2_Nm, phase, health): mu_s, mu_k from the last
    row with health ok (0) at or after off-bottom tuning, a1, a2 from the last such
    row in on-bottom tuning. A value never settled is left out (warned)."""
    if isinstance(est, (str, os.PathLike)):
        cols = _read_csv(os.fspath(est))
    else:
        cols = as_columns(est, "with_estimates")
    missing = [k for k in (*ESTIMATED, "phase", "health") if k not in cols]
    if missing:
        raise InvalidInputError(f"estimates: no column {', '.join(missing)} (an `estimate` run's output has them)")
    phase = np.asarray(cols["phase"])
    ok = np.asarray(cols["health"]) == 0
    out = {}
    for names, phases in ((("mu_static", "mu_kinetic"), MU_PHASES), (("a1_N", "a2_Nm"), BIT_PHASES)):
        rows = np.nonzero(ok & np.isin(phase, phases))[0]
        if len(rows) == 0:
            warnings.warn(f"estimates: {' and '.join(names)} never settled with health ok (phases "
                          f"{', '.join(map(str, phases))}): the case's values are kept", DrillcppWarning,
                          stacklevel=3)
            continue
        for k in names:
            out[k] = float(np.asarray(cols[k])[rows[-1]])
    return out


def with_estimates(case: Case, est: Any) -> Case:
    """A copy of case with the side friction (mu_static, mu_kinetic) and bit-rock law
    (a1, a2) of an estimate run's last healthy settled values (settled_estimates; est:
    an estimate output, CSV path or columns, or settled_estimates' dict of values),
    so a map of it is the map of the well as the observer sees it now. A physical
    [bit] keeps its radius and wear flat: the rock's specific energy and contact
    stress are set to give a1 and a2 (so its WOB response stays defined)."""
    vals = dict(est) if isinstance(est, Mapping) and all(np.ndim(v) == 0 for v in est.values()) \
        else settled_estimates(est)
    c = case.copy()
    for k in ("mu_static", "mu_kinetic"):
        if k in vals:
            setattr(c.friction, k, vals[k])
    if "a1_N" in vals:
        b = c.bit
        if b.is_set("radius_m"):
            a, mg, l = float(b.radius_m), float(b.mu_gamma), float(b.wear_flat_m)
            b.specific_energy_Pa = vals["a1_N"] / (math.pi * a * a)
            if mg > 0 and l > 0:
                b.contact_stress_Pa = vals["a2_Nm"] / (mg * a * a * l)
            else:
                raise CaseError("with_estimates: the [bit] has mu_gamma or wear_flat_m = 0, so a2 cannot be set "
                                "through the contact stress; give a1_N and a2_Nm instead")
        else:
            b.a1_N, b.a2_Nm = vals["a1_N"], vals["a2_Nm"]
    return c
