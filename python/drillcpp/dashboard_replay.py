"""A recorded CSV log played into a growing file at `speed` times real time,
for `drillcpp dashboard --replay LOG`: the dashboard then follows that file
(drillcpp.io.Follow) exactly as it follows a rig's live export, so a replay
and a live feed take one path through estimate_file.

Each data line is copied as it is (its columns, units row and preamble too:
the copy reads like the original, through the same channel map) when its
time comes: the log's t_s from its first row, divided by speed. Lines end
with a newline in the copy (UTF-8), whatever the original used. The log is
read twice, as a stream (bounded memory): once before the replay to refuse
a log that cannot be read (the one-line error, before the page is up) and
to find its longest gap between rows, once while playing."""
from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable
from typing import Any

from . import io
from ._ffi import InvalidInputError

#: After the last line, the follow ends once the file has been idle this long
#: (and at least twice the log's longest gap between rows, played at speed).
MIN_IDLE_EXIT_S = 2.0


class Replay:
    """Plays log_path (a CSV log) into out_path at speed x real time in a thread:
    start(), stop(); done (an Event) is set after its last line, error holds
    the message of a failure in the thread (None: none). cmap: the channel map
    estimate_file reads the log with (the times are taken through it)."""

    def __init__(self, log_path: str, out_path: str, cmap: io.ChannelMap, speed: float = 1.0,
                 warn: Callable[[str], Any] | None = None):
        if not (isinstance(speed, (int, float)) and math.isfinite(speed) and 0 < speed <= 1e6):
            raise InvalidInputError(f"--speed {speed}: the replay's speed must be a factor of real time in (0, 1e6] "
                                    f"(1: real time, 10: ten times faster)", field="speed")
        self.log_path, self.out_path, self.cmap, self.speed = log_path, out_path, cmap, float(speed)
        self.warn = warn or (lambda m: None)
        self.rows, self.max_gap_s = self._scan()
        self.done = threading.Event()
        self.error: str | None = None
        self._stop = threading.Event()
        self._thread: threading.Thread | None = None
        self.written = 0   # data lines written

    def _open(self):
        return io.open_log(self.log_path, self.cmap, io.ESTIMATE_NEEDS, self.warn)

    def _scan(self) -> tuple[int, float]:
        """(data rows, the longest step of t_s between rows [s]): the whole log read once."""
        rows, gap, last = 0, 0.0, math.nan
        with self._open() as log:
            if log.format != "csv":
                raise InvalidInputError(f"--replay {self.log_path}: a replay plays a CSV log (the dashboard follows "
                                        f"a growing CSV file) and this is {log.format.upper()}: convert it to CSV, "
                                        f"or run `drillcpp estimate` on it", field="replay")
            ti = log.names.index("t_s")
            for _, data in log.blocks():
                t = data[:, ti]
                if len(t):
                    steps = [t[0] - last] + list(t[1:] - t[:-1])
                    fin = [s for s in steps if math.isfinite(s)]
                    gap = max([gap] + fin)
                    last = t[-1]
                rows += len(t)
        if rows == 0:
            raise InvalidInputError(f"--replay {self.log_path}: the log has a header but no data rows", field="replay")
        return rows, gap

    @property
    def idle_exit_s(self) -> float:
        """How long the follow waits after the last line before the feed ends [s]."""
        return max(MIN_IDLE_EXIT_S, 2.0 * self.max_gap_s / self.speed + 0.5)

    def start(self) -> None:
        with open(self.out_path, "w", encoding="utf-8", newline="\n"):
            pass  # the file exists before the follow opens it
        self._thread = threading.Thread(target=self._guarded, name="drillcpp-replay", daemon=True)
        self._thread.start()

    def stop(self) -> None:
        self._stop.set()
        if self._thread is not None:
            self._thread.join(timeout=5)

    def _guarded(self) -> None:
        try:
            self._play()
        except Exception as e:  # reported by the dashboard; the follow then ends idle
            self.error = str(e) or type(e).__name__
        finally:
            self.done.set()

    def _play(self) -> None:
        with self._open() as log, \
                open(self.log_path, encoding=getattr(log, "encoding", "utf-8-sig"), newline="") as src, \
                open(self.out_path, "a", encoding="utf-8", newline="\n") as dst:
            ti = log.names.index("t_s")
            line = 0            # lines of src copied
            t0 = wall0 = None

            def copy() -> None:
                nonlocal line
                text = next(src, None)
                if text is None:
                    raise InvalidInputError(f"--replay {self.log_path}: the log ended while it was being played "
                                            f"(it changed?)")
                dst.write(text.rstrip("\r\n") + "\n")
                line += 1

            for ids, data in log.blocks():
                for n, t in zip(ids.tolist(), data[:, ti].tolist()):
                    while line < n - 1:   # the header, units row, comments: at once
                        copy()
                    if math.isfinite(t):
                        if t0 is None:
                            t0, wall0 = t, time.monotonic()
                        delay = wall0 + (t - t0) / self.speed - time.monotonic()
                        if delay > 0:
                            dst.flush()
                            if self._stop.wait(delay):
                                return
                    elif self._stop.is_set():
                        return
                    copy()
                    self.written += 1
            for text in src:  # trailing comments or blank lines
                dst.write(text.rstrip("\r\n") + "\n")
            dst.flush()
