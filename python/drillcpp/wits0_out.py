"""WITS0 out: the estimates served as frames on spare items of record 01
(Wits0Out, a sink of estimate_file: ``drillcpp estimate ... --wits0-out
tcp://:PORT``), and a log played as a rig's WITS0 source (replay_serve:
``drillcpp replay LOG --wits0-serve PORT``). Items and units: docs/WITS0.md."""
from __future__ import annotations

import datetime as _dt
import math
import time
from collections.abc import Callable, Iterator
from typing import Any

import numpy as np

from . import io
from ._ffi import InvalidInputError
from ._table import EST_COLUMNS
from .case import Case
from .formation import bit_radius
from .io.wits0 import ITEMS, format_frame
from .io.wits0_server import FrameServer, parse_listen
from .units import unit_factor

#: The spare items of record 01 the estimates go out on: code -> (what, column or
#: derived name, quantity, metric unit, imperial unit). 0105/0106 carry the time
#: when the feed's clock is absolute; 0150 always carries t_s.
OUT_ITEMS: dict[str, tuple[str, str, str, str, str]] = {
    "0141": ("bit speed", "omega_bit_rad_s", "speed", "rpm", "rpm"),
    "0142": ("torque on bit", "tau_bit_Nm", "torque", "kN.m", "kft.lbf"),
    "0143": ("side friction mu_kinetic", "mu_kinetic", "", "", ""),
    "0144": ("bit law a1", "a1_N", "force", "kN", "klbf"),
    "0145": ("bit law a2", "a2_Nm", "torque", "kN.m", "kft.lbf"),
    "0146": ("intrinsic specific energy eps = a1/(pi a^2) (a case with [bit] radius_m)", "eps_Pa", "pressure",
             "MPa", "ksi"),
    "0147": ("health (0 ok, 1 degraded, 2 lost)", "health", "", "", ""),
    "0148": ("rig state: the feed's activity code (0107), when it has one", "activity_code", "", "", ""),
    "0149": ("side friction mu_static", "mu_static", "", "", ""),
    "0150": ("time t_s [s] of the estimate", "t_s", "time", "s", "s"),
}


class Wits0Out:
    """A sink for estimate_file(sinks=[...]): every estimate row as one frame
    to every client of a FrameServer (a slow client's frames are dropped and
    counted, never waited for). origin(): the time of t_s = 0 (None: only
    0150 carries the time), e.g. a Wits0Source's origin."""

    def __init__(self, url: str, case_path: str, units: str = "metric",
                 origin: Callable[[], _dt.datetime | None] = lambda: None):
        if units not in io.wits0.UNIT_SYSTEMS:
            raise InvalidInputError(f"--wits0-units must be one of {', '.join(io.wits0.UNIT_SYSTEMS)}, got {units!r}")
        try:
            self.radius: float | None = bit_radius(Case.load(case_path))
        except InvalidInputError:
            self.radius = None  # no physical bit: no eps
        k = 3 if units == "metric" else 4
        self.scale = {code: (1.0 / unit_factor(v[k], v[2]) if v[2] else 1.0) for code, v in OUT_ITEMS.items()}
        self.origin = origin
        self.server = FrameServer(*parse_listen(url, "--wits0-out"), flag="--wits0-out")
        self.url = f"tcp://{self.server.host}:{self.server.port}"

    def __call__(self, est: np.ndarray, rows: dict[str, np.ndarray]) -> None:
        e = np.asarray(est)
        cols = {name: e[:, EST_COLUMNS.index(name)] for _, name, *_ in OUT_ITEMS.values() if name in EST_COLUMNS}
        if self.radius is not None:
            cols["eps_Pa"] = cols["a1_N"] / (math.pi * self.radius ** 2)
        if "activity_code" in rows:
            cols["activity_code"] = rows["activity_code"]
        origin = self.origin()
        for r in range(len(e)):
            items = {code: float(cols[v[1]][r]) * self.scale[code] for code, v in OUT_ITEMS.items() if v[1] in cols}
            for code in ("0147", "0148"):
                if code in items and math.isfinite(items[code]):
                    items[code] = str(int(items[code]))
            t = float(cols["t_s"][r])
            when = origin + _dt.timedelta(seconds=t) if origin is not None and math.isfinite(t) else None
            self.server.publish(format_frame(items, when))

    def close(self) -> dict[str, int]:
        """Stops serving; the counts (published, clients, dropped, disconnected)."""
        self.server.drain(1.0)
        s = self.server.stats()
        self.server.close()
        return s


def log_frames(log: io.Log, units: str = "metric", origin: _dt.datetime | None = None
               ) -> Iterator[tuple[float, bytes]]:
    """(t_s, frame) for every row of an open log with a time: record 01 items
    (ITEMS) in `units`, each value with every digit of its double, 0105/0106
    from the log's time (its own date when absolute; else from now, whole
    seconds, or `origin`, so t_s read back is the log's when its first row is at 0)."""
    if units not in io.wits0.UNIT_SYSTEMS:
        raise InvalidInputError(f"--wits0-units must be one of {', '.join(io.wits0.UNIT_SYSTEMS)}, got {units!r}")
    k = 2 if units == "metric" else 3
    out = []
    for code, v in ITEMS.items():
        ch = io.wits0.WITS0_CHANNELS[v[1]]
        if ch.si in log.names and v[1] != "activity":
            out.append((code, log.names.index(ch.si), 1.0 / unit_factor(v[k], ch.quantity)))
    origin = log.time_origin or origin or _dt.datetime.now(_dt.timezone.utc).replace(microsecond=0)
    ti = log.names.index("t_s")
    for _, data in log.blocks():
        for row in data:
            t = float(row[ti])
            if math.isfinite(t):
                yield t, format_frame({code: row[i] * f for code, i, f in out}, origin + _dt.timedelta(seconds=t))


def replay_serve(log_path: str, listen: str, speed: float = 1.0, channel_map: str | None = None,
                 units: str = "metric", clients: int = 1, warn: Callable[[str], Any] | None = None,
                 ready: Callable[[str], Any] | None = None, wait_s: float | None = None) -> dict[str, Any]:
    """Plays a log (CSV, LAS or WITSML, as estimate --data reads it) as a rig's
    WITS0 source on listen (PORT or tcp://HOST:PORT; loopback unless a host is
    given): record 01 frames (ITEMS, in `units`) with 0105/0106 from the log's
    time (its own date when absolute; else from the start of the replay), one
    per row, at speed times real time (0 or inf: as fast as the clients read;
    the player waits for the slowest, none is dropped). Starts when `clients`
    are connected (wait_s: at most that long); ready(url) is called once
    listening. Returns the counts (frames, clients, dropped, seconds)."""
    if not (speed == 0 or (speed > 0 and not math.isnan(speed))):
        raise InvalidInputError(f"--speed must be a factor > 0, or 0 or max (as fast as the client reads), got "
                                f"{speed!r}", field="--speed")
    cmap = io.load_map(channel_map, io.RIG_CHANNELS) if channel_map else None
    with io.open_log(log_path, cmap, ("time",), warn, channels=io.RIG_CHANNELS) as log:
        frames = log_frames(log, units)
        server = FrameServer(*parse_listen(listen, "--wits0-serve"), flag="--wits0-serve", block=True)
        try:
            url = f"tcp://{server.host}:{server.port}"
            if ready:
                ready(url)
            if not server.wait_clients(clients, wait_s):
                raise InvalidInputError(f"--wits0-serve {url}: no client connected in {wait_s:g} s")
            start = t0 = None
            n = 0
            for t, frame in frames:
                if start is None:
                    start, t0 = time.monotonic(), t
                if speed > 0 and math.isfinite(speed):
                    wait = start + (t - t0) / speed - time.monotonic()
                    if wait > 0:
                        time.sleep(wait)
                server.publish(frame)
                n += 1
            server.drain(30.0)
            s = server.stats()
        finally:
            server.close()
    return {"frames": n, "clients": s["clients"], "dropped": s["dropped"], "url": url,
            "seconds": 0.0 if start is None else time.monotonic() - start}
