"""Parameter sweeps and the stick-slip map, run in parallel.

``sweep(case, grid)`` runs one whole simulation per point of a grid of case
values ("table.key" -> values; "section[i].key" for a section) and returns a
SweepResult: one array per grid key and per metric (``summarize``'s, by
default ``stick_slip_metrics`` over the run after its transient).

``stick_slip_map(case, rpm, wob_kN=... | rop_m_h=..., top_drive=...)`` is the
driller's question: each point drills on bottom at a constant set point and a
constant WOB (or ROP) from rest, and the stick-slip index of the bit speed
after the transient says whether the string stick-slips there. ``CLI: drillcpp
map``. ``with_estimates(case, est)`` takes mu_s, mu_k, a1, a2 from an
``estimate`` run so the map is that of the well as the observer sees it now.

Every point is a task: the case as TOML text (``Case.to_toml``), rebuilt on
the worker (``Case.loads``) and simulated by the C core. Tasks run in this
process (``workers=1``), in local processes (default: one per core,
concurrent.futures), or on a Dask cluster (``scheduler="tcp://HOST:PORT"`` or a
``distributed.Client``; ``pip install 'drillcpp[dask]'``; the workers need
drillcpp installed). The simulation is deterministic, so the results are
identical whatever runs them.
"""
from __future__ import annotations

import concurrent.futures
import itertools
import math
import multiprocessing
import os
import re
import threading
import warnings
from collections.abc import Callable, Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from ._lib import DrillcppError, DrillcppWarning, InvalidInputError, MissingDependencyError
from ._stream import CsvWriter, PartFile
from ._table import Table
from .case import RPM, M_H, Bit, Case, CaseError, _Table
from .simulator import Progress, Simulator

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


# ---- running tasks ----
#: A Dask scheduler must answer within this [s] (the connection and its first reply).
CONNECT_TIMEOUT_S = 10.0
#: The longest wait [s] for the next task of a batch to finish (each is one simulation or one log).
TASK_WAIT_S = 1800.0
_ADDRESS = re.compile(r"^(tcp://)?(\[[0-9A-Fa-f:.]+\]|[^/:\[\]\s]+):(\d{1,5})$")


class ClusterError(DrillcppError):
    """The Dask cluster failed a batch: its workers died, or no task finished in time."""


def _probe(address: str, timeout: float) -> None:
    """Connects to a Dask scheduler and waits for its identity, all within timeout [s]
    (distributed.Client's own timeout covers only the connection: a server that
    accepts it and never answers would hold the Client forever)."""
    import asyncio
    from distributed.comm import connect

    async def ask():
        comm = await connect(address, timeout=timeout)
        try:
            await comm.write({"op": "identity"})
            return await comm.read()
        finally:
            comm.abort()

    box: dict[str, Any] = {}

    def target():  # its own thread and event loop: the caller may be running one (Jupyter)
        try:
            box["reply"] = asyncio.run(asyncio.wait_for(ask(), timeout))
        except BaseException as e:  # noqa: BLE001 - reported below
            box["error"] = e

    t = threading.Thread(target=target, name="drillcpp-dask-probe", daemon=True)
    t.start()
    t.join(timeout + 5.0)
    reply, err = box.get("reply"), box.get("error")
    if "reply" not in box and (err is None or isinstance(err, (TimeoutError, asyncio.TimeoutError))):
        raise InvalidInputError(f"the Dask scheduler at {address} accepted the connection but did not answer in "
                                f"{timeout:g} s: is it a Dask scheduler (its port, not the dashboard's), and "
                                f"not overloaded?")
    if err is not None:
        raise InvalidInputError(f"cannot reach the Dask scheduler at {address}: {_one_line(err)}")
    if not (isinstance(reply, dict) and reply.get("type") == "Scheduler"):
        raise InvalidInputError(f"{address} answered, but not as a Dask scheduler (it says "
                                f"{str(reply)[:60]!r}): give the scheduler's address tcp://HOST:PORT")


def _one_line(e: BaseException) -> str:
    text = str(e).strip()
    return f"{type(e).__name__}: {text.splitlines()[0]}" if text else type(e).__name__


def _client(scheduler: Any):
    """(a distributed.Client, whether we made it) for an address or a Client."""
    try:
        import distributed
    except ImportError:
        raise MissingDependencyError("a Dask scheduler needs dask.distributed: pip install 'drillcpp[dask]'") \
            from None
    if isinstance(scheduler, distributed.Client):
        return scheduler, False
    if not (isinstance(scheduler, str) and _ADDRESS.match(scheduler.strip())):
        raise InvalidInputError(f"scheduler {scheduler!r} is not a Dask scheduler address: give tcp://HOST:PORT "
                                f"(e.g. tcp://10.0.0.5:8786)")
    scheduler = scheduler.strip()
    _probe(scheduler, CONNECT_TIMEOUT_S)
    try:
        return distributed.Client(scheduler, timeout=f"{CONNECT_TIMEOUT_S}s"), True
    except (OSError, TimeoutError) as e:
        raise InvalidInputError(f"cannot reach the Dask scheduler at {scheduler}: {e}") from None


def _dask_results(futures: list, results: list, tick: Callable[[], None], wait_s: float) -> None:
    """Fills results[i] from futures[i] as they finish, each wait bounded by wait_s [s]."""
    import distributed
    index = {f.key: i for i, f in enumerate(futures)}
    pending = set(futures)
    while pending:
        done, pending = _wait_some(pending, wait_s)
        for f in done:
            try:
                results[index[f.key]] = f.result()
            except distributed.KilledWorker as e:
                raise ClusterError(f"the Dask workers died running a task ({_one_line(e)}): a worker that "
                                   f"crashes or runs out of memory is restarted and the task retried, then "
                                   f"given up; see the workers' logs (memory limit, a core dump)") from None
            tick()


def _wait_some(pending: set, wait_s: float) -> tuple[set, set]:
    import distributed
    try:
        return distributed.wait(pending, timeout=wait_s, return_when="FIRST_COMPLETED")
    except TimeoutError:
        raise ClusterError(f"no task finished in {wait_s:g} s ({len(pending)} waiting): does the Dask cluster "
                           f"have workers, and are they alive? (the wait per task: --task-timeout)") from None


def _mp_context() -> multiprocessing.context.BaseContext:
    """fork (fast, and a script needs no __main__ guard) unless this process runs
    threads (a Dask client, a GUI): forking those is unsafe, so forkserver then."""
    methods = multiprocessing.get_all_start_methods()
    if "fork" in methods and threading.active_count() == 1:
        return multiprocessing.get_context("fork")
    return multiprocessing.get_context("forkserver" if "forkserver" in methods else "spawn")


def run_tasks(fn: Callable[[Any], Any], items: Sequence[Any], scheduler: Any = None, workers: int | None = None,
              progress: Progress | None = None, wait_s: float | None = None) -> list[Any]:
    """[fn(item) for item in items], in order, computed in parallel: on the Dask
    cluster of `scheduler` (an address "tcp://HOST:PORT" or a distributed.Client),
    else in `workers` local processes (default: one per core; 1: in this process).
    fn must be a module-level function (it is pickled). progress(done, total)
    after each task. On Dask, the scheduler must answer within CONNECT_TIMEOUT_S
    and each wait for the next task is bounded by wait_s [s] (default
    TASK_WAIT_S); a timeout or workers that keep dying raise ClusterError."""
    items = list(items)
    n = len(items)
    results: list[Any] = [None] * n
    done = 0

    def tick():
        nonlocal done
        done += 1
        if progress:
            progress(done, n)

    if scheduler is not None:
        client, own = _client(scheduler)
        try:
            futures = client.map(fn, items, pure=False)
            try:
                _dask_results(futures, results, tick, TASK_WAIT_S if wait_s is None else float(wait_s))
            except BaseException:
                client.cancel(futures)
                raise
        finally:
            if own:
                client.close()
        return results
    workers = (os.cpu_count() or 1) if workers is None else int(workers)
    if workers < 1:
        raise InvalidInputError(f"workers must be >= 1, got {workers}")
    if workers == 1 or n <= 1:
        for i, item in enumerate(items):
            results[i] = fn(item)
            tick()
        return results
    pool = concurrent.futures.ProcessPoolExecutor(max_workers=min(workers, n), mp_context=_mp_context(),
                                                  initializer=_quiet_worker)
    try:
        futures = {pool.submit(fn, item): i for i, item in enumerate(items)}
        for f in concurrent.futures.as_completed(futures):
            results[futures[f]] = f.result()
            tick()
    except BaseException:  # Ctrl-C, an error: stop the workers now, without waiting for their tasks
        _stop(pool)
        raise
    pool.shutdown()
    return results


def _quiet_worker() -> None:
    """A local worker leaves Ctrl-C (SIGINT to the terminal's process group) to the
    parent, which stops the workers: no traceback from each of them."""
    import signal
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _stop(pool: concurrent.futures.ProcessPoolExecutor) -> None:
    procs = list((getattr(pool, "_processes", None) or {}).values())  # the executor's own processes
    pool.shutdown(wait=False, cancel_futures=True)
    for p in procs:
        if p.is_alive():
            p.terminate()
    for p in procs:
        p.join(5.0)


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
        from ._table import as_columns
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



# ---- many logs through the observer ----
LOG_SUFFIXES = (".csv", ".las", ".xml")
def _replay_task(args: tuple[str, str, str]) -> dict[str, Any]:
    """One log: the case (TOML text, written to a temporary file) and estimate_file.
    Returns the summary (last: {column: value}) with "warnings" and "error"."""
    import tempfile
    from .estimate import estimate_file
    text, log, out = args
    msgs: list[str] = []
    fd, tmp = tempfile.mkstemp(suffix=".toml")
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as f:
            f.write(text)
        s = estimate_file(tmp, log, out, warn=msgs.append)
        s["last"] = {k: float(v) for k, v in zip(s["last"].columns, np.asarray(s["last"]))}
        s["error"] = ""
    except (DrillcppError, OSError, ValueError) as e:
        s = {"error": str(e).splitlines()[0] if str(e) else type(e).__name__, "out_path": out}
    finally:
        os.remove(tmp)
    s.update(log=log, warnings=msgs)
    return s


def replay(case: Case, folder: str, out_dir: str, scheduler: Any = None, workers: int | None = None,
           progress: Progress | None = None, wait_s: float | None = None) -> list[dict[str, Any]]:
    """Runs the observer (drillcpp.estimate's estimate_file) over every log in folder
    (*.csv, *.las, *.xml: the formats drillcpp.io reads), writing out_dir/NAME_est.csv
    for each (NAME_EXT_est.csv when two logs differ only in the extension), in parallel (run_tasks; on a Dask
    cluster the paths must be visible to the workers, a shared file system).
    Returns one summary per log, in name order: estimate_file's, with "log",
    "warnings" and "error" ("" when it ran)."""
    if not os.path.isdir(folder):
        raise InvalidInputError(f"replay: {folder} is not a directory of CSV logs")
    logs = sorted(os.path.join(folder, f) for f in os.listdir(folder) if f.lower().endswith(LOG_SUFFIXES))
    if not logs:
        raise InvalidInputError(f"replay: no logs ({', '.join('*' + x for x in LOG_SUFFIXES)}) in {folder}")
    os.makedirs(out_dir, exist_ok=True)
    case.build_handle()
    text = case.to_toml()
    items = [(text, os.path.abspath(p), os.path.abspath(os.path.join(out_dir, name)))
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
