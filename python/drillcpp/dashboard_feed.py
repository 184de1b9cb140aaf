"""The dashboard's store: what `drillcpp dashboard` keeps of a live estimate
run, filled by estimate_file's sink and read by the page's polls.

DashboardFeed.sink(est, rows) is one of estimate_file's sinks: per block it
takes the series the page draws (measured and model surface speed and
torque, bit speed, torque on bit, mu_static, mu_kinetic, eps = a1/(pi a^2),
bit depth, health, phase, flags, rig state; a series' ``<column>_lo`` and
``<column>_hi`` interval columns wherever they exist, in the estimates or in
the log), copies them into a ring of the last `ring` points and a decimated
history of everything before (drillcpp._stream.Decimator: every k-th point,
k doubling, at most `history` points), adds the rows to the formation log
(drillcpp.formation.FormationLog) and returns. Memory is bounded whatever
the run's length: (ring + history) x len(SERIES) floats and one row per
depth bin. The sink holds the lock for a copy only; a client's socket is
never written under it, so a slow or stalled browser cannot hold up the
estimate.

snapshot(since) is the page's poll: the points after sequence number `since`
(all of the ring and the history when `since` is older than the ring: a
"reset"), the status (the health badge, the feed's age, the last values and
their intervals, the phase, the flags, the rig state) and the formation log,
as JSON text (NaN as null)."""
from __future__ import annotations

import json
import math
import threading
import time
from collections.abc import Callable, Mapping, Sequence

import numpy as np

from ._stream import Decimator
from ._table import EST_COLUMNS, Table
from .formation import FormationLog
from .observer import HEALTH, PHASES, flag_names

#: The series the page draws: key -> candidate (source, column) pairs, the first
#: present wins ("est": the estimate columns, "rows": the log's, by SI name).
SERIES: dict[str, tuple[tuple[str, str], ...]] = {
    "t": (("est", "t_s"),),
    "rpm_meas": (("rows", "omega_td_rad_s"),),
    "rpm_model": (("est", "omega_td_est_rad_s"),),
    "rpm_bit": (("est", "omega_bit_rad_s"),),
    "tq_meas": (("rows", "tau_top_Nm"), ("rows", "tau_motor_Nm")),
    "tq_model": (("est", "tau_top_est_Nm"),),
    "tob": (("est", "tau_bit_Nm"),),
    "mu_s": (("est", "mu_static"),),
    "mu_k": (("est", "mu_kinetic"),),
    "eps": (("est", "eps_Pa"), ("est", "a1_N")),   # a1_N is scaled by 1/(pi a^2)
    "depth": (("rows", "bit_depth_m"), ("rows", "hole_depth_m")),
    "health": (("est", "health"),),
    "phase": (("est", "phase"),),
    "flags": (("est", "flags"),),
    "rig_state": (("est", "rig_state_code"), ("rows", "rig_state_code"), ("rows", "activity_code")),  # WITS0 0107
}
#: Series that may come with an interval: <column>_lo and <column>_hi, looked up by name.
INTERVALS = ("mu_s", "mu_k", "eps", "tob", "rpm_bit")
KEYS = list(SERIES) + [f"{k}_{e}" for k in INTERVALS for e in ("lo", "hi")]
#: Defaults: the last 6000 points (10 min at 10 Hz) in full, 2000 decimated before them.
RING_POINTS, HISTORY_POINTS = 6000, 2000
#: The log's columns the formation log reads (depth; MSE's speed, torque, ROP, WOB).
FORMATION_ROWS = ("bit_depth_m", "hole_depth_m", "omega_td_rad_s", "tau_top_Nm", "tau_motor_Nm", "rop_m_s", "wob_N")
#: The formation log's JSON is rebuilt at most this often [s] (a poll sends it only when it changed).
FORMATION_EVERY_S = 1.0
#: Rows staged for the formation log before one add.
STAGE_ROWS = 256
#: The feed's state by the age of its last row: degraded after half of lost_after, lost after it.
BADGES = HEALTH  # ok, degraded, lost


class Ring:
    """The last `size` rows of a stream of (k,) rows, numbered by a sequence (1, 2, ...)."""

    def __init__(self, size: int, cols: int):
        if size < 1:
            raise ValueError(f"ring size must be >= 1, got {size}")
        self.buf = np.full((size, cols), np.nan)
        self.size, self.seq = size, 0   # seq: rows ever added

    def add(self, block: np.ndarray) -> None:
        n = len(block)
        if n > self.size:
            self.seq += n - self.size
            block, n = block[-self.size:], self.size
        i = self.seq % self.size
        first = min(n, self.size - i)
        self.buf[i:i + first] = block[:first]
        self.buf[:n - first] = block[first:]
        self.seq += n

    @property
    def first(self) -> int:
        """The sequence number of the oldest row held (seq + 1 when empty)."""
        return max(1, self.seq - self.size + 1)

    def since(self, seq: int) -> np.ndarray:
        """A copy of the rows numbered after seq (at most the ring), oldest first."""
        n = max(0, min(self.seq - max(seq, 0), self.size, self.seq))
        idx = (np.arange(self.seq - n, self.seq)) % self.size
        return self.buf[idx].copy()


def _resolve(names: Sequence[str], rows: Sequence[str]) -> dict[str, tuple[str, str]]:
    """{key: (source, column)} of the KEYS these estimate and log columns give."""
    have = {"est": set(names), "rows": set(rows)}
    out = {}
    for key, cands in SERIES.items():
        hit = next(((s, c) for s, c in cands if c in have[s]), None)
        if hit:
            out[key] = hit
    for key in INTERVALS:
        if key not in out:
            continue
        col = out[key][1]
        for end in ("lo", "hi"):
            hit = next(((s, f"{col}_{end}") for s in ("est", "rows") if f"{col}_{end}" in have[s]), None)
            if hit:
                out[f"{key}_{end}"] = hit
    return out


def _json_array(a: np.ndarray, fmt: str = "%.7g") -> str:
    """A JSON array of numbers, NaN and infinities as null (json.dumps writes NaN, which JSON has not)."""
    if not len(a):
        return "[]"
    s = np.char.mod(fmt, a).astype(object)
    s[~np.isfinite(a)] = "null"
    return "[" + ",".join(s.tolist()) + "]"


def _num(v: float) -> float | None:
    return float(v) if v is not None and math.isfinite(v) else None


class DashboardFeed:
    """The bounded store of a live run (the module's docstring).

    radius_m: the bit radius (eps = a1/(pi a^2) and the formation log; None:
    eps and the formation log are left empty); bin_m: the formation log's bin;
    lost_after_s: the feed is degraded after half of it without a new row and
    lost after it; clock: wall time [s] (time.monotonic)."""

    def __init__(self, radius_m: float | None = None, bin_m: float = 0.5, lost_after_s: float = 10.0,
                 ring: int = RING_POINTS, history: int = HISTORY_POINTS,
                 est_columns: Sequence[str] = EST_COLUMNS, clock: Callable[[], float] = time.monotonic,
                 meta: Mapping[str, str] | None = None):
        if not (lost_after_s > 0 and math.isfinite(lost_after_s)):
            raise ValueError(f"lost_after_s must be a number of seconds > 0, got {lost_after_s}")
        self.radius = radius_m
        self.area = math.pi * radius_m ** 2 if radius_m else None
        self.flog = FormationLog(radius_m, bin_m) if radius_m else None
        self.lost_after = float(lost_after_s)
        self.clock = clock
        self.meta = dict(meta or {})
        self.est_columns = list(est_columns)
        self.ring = Ring(ring, len(KEYS))
        self.history = Decimator(len(KEYS) + 1, history)  # + the point's sequence number
        self._lock = threading.Lock()
        self._map: dict[str, tuple[str, str]] | None = None
        self._last_wall: float | None = None
        self._started = clock()
        self._ended: str | None = None     # why the feed ended (None: it has not)
        self._error: str | None = None
        self._formation_json = "null"
        self._formation_rows = -1           # rows when the formation JSON was built
        self._formation_rev, self._formation_at = 0, -math.inf
        self._staged = 0                    # rows staged for the formation log
        self.rows = 0

    # ---- the estimate side ----
    def _plan(self, rows: Mapping[str, np.ndarray]) -> None:
        """At the first block: where each key comes from (gathers, not lookups, per block)."""
        self._map = _resolve(self.est_columns, list(rows))
        used = [(j, self._map[k]) for j, k in enumerate(KEYS) if k in self._map]
        self._est_dst = [j for j, (src, _) in used if src == "est"]
        self._est_src = [self.est_columns.index(col) for _, (src, col) in used if src == "est"]
        self._row_keys = [(j, col) for j, (src, col) in used if src == "rows"]
        self._a1 = [j for j, k in enumerate(KEYS) if k.startswith("eps") and k in self._map
                    and self._map[k][1].startswith("a1_N")]
        if self.flog is not None and not {"bit_depth_m", "hole_depth_m"} & set(rows):
            self.flog = None  # no depth: no formation log
        names = [k for k in FORMATION_ROWS if k in rows]
        self._stage_est = np.empty((STAGE_ROWS, len(self.est_columns)))
        self._stage_rows = {k: np.empty(STAGE_ROWS) for k in names}

    def sink(self, est: np.ndarray, rows: Mapping[str, np.ndarray]) -> None:
        """estimate_file's sink: takes one block (est must not be kept: its buffer is reused)."""
        n = len(est)
        if not n:
            return
        if self._map is None:
            self._plan(rows)
        arr = np.asarray(est)
        m = np.full((n, len(KEYS)), np.nan)
        m[:, self._est_dst] = arr[:, self._est_src]
        for j, col in self._row_keys:
            m[:, j] = rows[col]
        if self._a1:
            m[:, self._a1] = m[:, self._a1] / self.area if self.area else np.nan
        with self._lock:
            seq0 = self.ring.seq
            self.ring.add(m)
            self.history.add(np.column_stack([np.arange(seq0 + 1, seq0 + n + 1, dtype=np.float64), m]))
            if self.flog is not None:
                self._stage(arr, rows)
            self.rows += n
            self._last_wall = self.clock()

    def _stage(self, arr: np.ndarray, rows: Mapping[str, np.ndarray]) -> None:
        """Rows for the formation log, added STAGE_ROWS at a time (its add costs per call, not per row)."""
        n = len(arr)
        if self._staged + n > STAGE_ROWS:
            self._flush()
        if n > STAGE_ROWS:
            self.flog.add(Table(arr, self.est_columns), {k: rows[k] for k in self._stage_rows})
            return
        i = self._staged
        self._stage_est[i:i + n] = arr
        for k, buf in self._stage_rows.items():
            buf[i:i + n] = rows[k]
        self._staged += n

    def _flush(self) -> None:
        if self._staged:
            k = self._staged
            self.flog.add(Table(self._stage_est[:k], self.est_columns),
                          {name: buf[:k] for name, buf in self._stage_rows.items()})
            self._staged = 0

    def end(self, why: str, error: bool = False) -> None:
        """The feed has ended (the replay or the follow is over, or an error stopped it)."""
        with self._lock:
            self._ended = why
            if error:
                self._error = why

    # ---- the page side ----
    def status(self) -> dict:
        """The health badge and the latest values (a dict for JSON)."""
        with self._lock:
            last = self.ring.since(self.ring.seq - 1)
            wall, ended, error, rows = self._last_wall, self._ended, self._error, self.rows
        now = self.clock()
        age = None if wall is None else now - wall
        if error:
            feed, feed_level = "error", 2
        elif ended:
            feed, feed_level = "ended", 2
        elif wall is None:
            waited = now - self._started
            feed, feed_level = ("waiting", 0) if waited < self.lost_after else ("lost", 2)
        elif age >= self.lost_after:
            feed, feed_level = "lost", 2
        elif age >= self.lost_after / 2:
            feed, feed_level = "stale", 1
        else:
            feed, feed_level = "live", 0
        row = dict(zip(KEYS, last[-1])) if len(last) else {}
        h = row.get("health", math.nan)
        obs_level = int(h) if math.isfinite(h) and 0 <= h <= 2 else None
        level = max(feed_level, obs_level if obs_level is not None else 0)
        if wall is None and feed == "waiting":
            level = 1  # nothing to trust yet
        ph, fl, rs = row.get("phase", math.nan), row.get("flags", math.nan), row.get("rig_state", math.nan)
        values = {k: _num(row.get(k)) for k in KEYS if k not in ("health", "phase", "flags", "rig_state")}
        return {
            "badge": BADGES[level], "feed": feed, "age_s": _num(age), "lost_after_s": self.lost_after,
            "observer_health": HEALTH[obs_level] if obs_level is not None else None,
            "ended": ended, "error": error, "rows": rows,
            "phase": PHASES[int(ph)] if math.isfinite(ph) and 0 <= ph < len(PHASES) else None,
            "flags": flag_names(fl) if math.isfinite(fl) else [],
            "rig_state": str(int(rs)) if math.isfinite(rs) else "n/a",
            "values": values,
            "intervals": sorted(k for k in INTERVALS if self._map and f"{k}_lo" in self._map),
            "meta": self.meta,
        }

    def formation(self, rev: int = -1) -> tuple[int, str | None]:
        """(its revision, the formation log as JSON: null without the bit radius or a depth column; None
        when the caller has revision rev already). Rebuilt when rows came, at most every FORMATION_EVERY_S."""
        with self._lock:
            if self.flog is None:
                return 0, (None if rev == 0 else "null")
            now = self.clock()
            if self._formation_rows != self.rows and (self._formation_rev == 0 or
                                                      now - self._formation_at >= FORMATION_EVERY_S):
                self._flush()
                t = self.flog.table()
                self._formation_json = ("{" + ",".join(f'"{c}":{_json_array(np.asarray(t[c]))}' for c in
                                        ("depth_m", "eps_Pa", "eps_std_Pa", "mse_Pa", "samples")) +
                                        f',"bin_m":{self.flog.bin:.6g}' + "}")
                self._formation_rows, self._formation_at = self.rows, now
                self._formation_rev += 1
            if rev == self._formation_rev:
                return rev, None
            return self._formation_rev, self._formation_json

    def points(self, since: int) -> tuple[int, bool, np.ndarray, np.ndarray]:
        """(the last sequence number, reset, the history before the ring (on a reset), the ring's points
        after since). A client that is new (since 0) or fell behind the ring gets a reset."""
        with self._lock:
            seq, first = self.ring.seq, self.ring.first
            reset = since <= 0 or since < first - 1 or since > seq
            pts = self.ring.since(0 if reset else since)
            hist = self.history.rows.copy() if reset else np.empty((0, len(KEYS) + 1))
        if reset and len(hist):
            hist = hist[hist[:, 0] < first][:, 1:]
        else:
            hist = hist[:, 1:]
        return seq, reset, hist, pts

    def snapshot(self, since: int = 0, formation_rev: int = -1) -> str:
        """The page's poll as JSON text: seq, reset, status, points (by KEYS, after since), history
        (on a reset: the decimated points before the ring), formation_rev and formation (only when it is
        not the revision formation_rev the page has, or on a reset)."""
        seq, reset, hist, pts = self.points(since)
        status = self.status()
        frev, flog = self.formation(-1 if reset else formation_rev)

        def cols(a: np.ndarray) -> str:
            return "{" + ",".join(f'"{k}":{_json_array(a[:, j], "%.10g" if k == "t" else "%.7g")}'
                                  for j, k in enumerate(KEYS)) + "}"
        tail = f',"formation":{flog}' if flog is not None else ""
        return (f'{{"seq":{seq},"reset":{"true" if reset else "false"},"status":{json.dumps(status)},'
                f'"points":{cols(pts)},"history":{cols(hist)},"formation_rev":{frev}{tail}}}')

    def nbytes(self) -> int:
        """The bytes held by the ring and the history (the bounded part)."""
        return self.ring.buf.nbytes + self.history.buf.nbytes
