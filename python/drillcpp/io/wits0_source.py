"""A WITS0 feed as a Log (Wits0Log): frames read from a TCP server (a client
that reconnects with back-off), standard input or a serial device (opened as
a file), each whole frame one row for the observer, through the same Log
machinery (channels, nulls, SI conversion by pint) as a CSV log.

Open it with ``open_source(Wits0Source(url, ...), needs, warn)`` or
``drillcpp.io.open_log(url, wits0=Wits0Source(url, ...))``; the estimate runs it
with ``estimate_file(case, url, out, wits0=Wits0Source(url))``."""
from __future__ import annotations

import datetime as _dt
import errno
import math
import os
import select
import socket
import stat
import sys
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._ffi import InvalidInputError
from .channels import Channel, ChannelMap, LOG_CHANNELS
from .log import Log, _warn
from .wits0 import FAULTS, UNIT_SYSTEMS, WITS0_CHANNELS, FrameParser, ItemMap, frame_time
from .wits0_server import parse_tcp

#: How the time of a row is found (--wits0-time): auto (0105/0106 when the first frame has them, else the
#: arrival clock), sent (0105/0106, or the map's time item; frames without one dropped), arrival.
TIME_MODES = ("auto", "sent", "arrival")
NOTES_PER_FAULT = 5      # warnings of each kind of fault before they are only counted
POLL_S = 0.2             # the longest wait for bytes before the idle and silence checks
JUMP_S = 60.0            # a frame further ahead than this is held until the next frame confirms the jump


def parse_url(url: str, flag: str = "--wits0") -> tuple[str, str, int]:
    """("tcp", host, port), ("stdin", "", 0) for "-", ("file", path, 0) for a device or file path."""
    if url == "-":
        return "stdin", "", 0
    if "://" in url:
        return ("tcp", *parse_tcp(url, flag))
    try:
        st = os.stat(url)
    except OSError as e:
        raise InvalidInputError(f"{flag} {url!r}: {e.strerror} (a serial device path such as /dev/ttyUSB0, "
                                f"tcp://HOST:PORT or '-')", field=flag) from None
    if stat.S_ISDIR(st.st_mode):
        raise InvalidInputError(f"{flag} {url!r} is a directory: give a serial device, a file of frames, "
                                f"tcp://HOST:PORT or '-'", field=flag)
    return "file", url, 0


@dataclass
class Wits0Source:
    """A WITS0 feed to read: url tcp://HOST:PORT (a client: reconnects with
    back-off from backoff_s[0] doubling to backoff_s[1] seconds, keeping the
    one observer), "-" (standard input) or a path (a serial device or a file
    of frames, opened as a file). units: "metric" or "imperial" (the item
    table, docs/WITS0.md); map_path: a map file naming item codes; time:
    TIME_MODES; idle_exit_s: stop after that long without a frame (None:
    never, stop with Ctrl-C); silence_warn_s: warn once when the feed is
    silent that long. After the run `stats` counts the frames and faults
    and `time_source` says where times came from."""
    url: str
    units: str = "metric"
    map_path: str | None = None
    time: str = "auto"
    idle_exit_s: float | None = None
    backoff_s: tuple[float, float] = (0.1, 5.0)
    silence_warn_s: float = 10.0
    connect_timeout_s: float = 5.0
    stats: dict[str, Any] = field(default_factory=dict)
    time_source: str | None = None
    origin: _dt.datetime | None = None

    def __post_init__(self) -> None:
        self.kind, self.host, self.port = parse_url(self.url)
        if self.units not in UNIT_SYSTEMS:
            raise InvalidInputError(f"--wits0-units must be one of {', '.join(UNIT_SYSTEMS)}, got {self.units!r}",
                                    field="--wits0-units")
        if self.time not in TIME_MODES:
            raise InvalidInputError(f"--wits0-time must be one of {', '.join(TIME_MODES)}, got {self.time!r}",
                                    field="--wits0-time")
        if self.idle_exit_s is not None and not self.idle_exit_s > 0:
            raise InvalidInputError(f"--idle-exit {self.idle_exit_s!r}: give seconds above 0 (the run stops after "
                                    f"that long without a frame), or leave it out to run until the feed ends",
                                    field="--idle-exit")
        self.items = ItemMap.load(self.map_path, self.units) if self.map_path else ItemMap.default(self.units)


def open_source(source: Wits0Source | str, needs: Sequence = ("time",), warn: Callable[[str], Any] | None = None,
                channels: Mapping[str, Channel] = LOG_CHANNELS) -> "Wits0Log":
    """The one way into a WITS0 feed (estimate --wits0, the dashboard): a Log
    whose blocks() yields one row per whole frame as it arrives, in SI, named
    as a CSV log's (t_s, omega_td_rad_s, tau_top_Nm, ...; activity_code too).
    source: a Wits0Source or its url."""
    src = source if isinstance(source, Wits0Source) else Wits0Source(source)
    return Wits0Log(src, needs, warn, channels)


class Wits0Log(Log):
    """A live WITS0 feed: one row per whole frame (block 1)."""

    format = "wits0"
    block = 1

    def __init__(self, src: Wits0Source, needs: Sequence, warn: Callable[[str], Any] | None,
                 channels: Mapping[str, Channel]):
        self.src, self.warn = src, warn or _warn
        keys = set(channels) | {"activity"}
        items = {k: v for k, v in src.items.items.items() if k in keys and k != "time"}
        self.codes = [code for code, _ in items.values()]
        header = ["TIME" if src.items.time_item is None else src.items.time_item[0]] + self.codes
        units = [None if src.items.time_item is None else src.items.time_item[1]] + [u for _, u in items.values()]
        entries = {"time": (header[0], None, None), **{k: (code, None, None) for k, (code, _) in items.items()}}
        used = {k: WITS0_CHANNELS[k] for k in WITS0_CHANNELS if k == "time" or k in items}
        super().__init__(src.url, header, units, ChannelMap(entries, where=src.items.where), used, needs)
        self._null_set = frozenset(float(x) for x in self.nulls.values)
        self.parser = FrameParser(set(self.codes) | ({header[0]} if src.items.time_item else set()), self._note)
        self._notes = dict.fromkeys(FAULTS, 0)
        self.counts = {"frames": 0, "rows": 0, "reconnects": 0, "backwards": 0, "jumped": 0}
        self._last_t: float | None = None
        self._held: tuple[int, np.ndarray] | None = None   # a frame far ahead, until the next confirms it
        self._fd: int | None = None
        self._attempts = self._failed = 0   # connection attempts; failed ones in a row
        self._sock: socket.socket | None = None
        self._mono0: float | None = None
        self._epoch0 = 0.0

    # -------------------------------------------------------------- rows ----
    def where(self, ident: int) -> str:
        return f"wits0 {self.src.url} frame {ident}"

    def _note(self, kind: str, text: str) -> None:
        self._notes[kind] += 1
        if self._notes[kind] <= NOTES_PER_FAULT:
            more = " (further ones counted, not shown)" if self._notes[kind] == NOTES_PER_FAULT else ""
            self.warn(f"wits0 {self.src.url} after frame {self.parser.frames}: {FAULTS[kind]}: {text}{more}")

    def _decide_time(self, frame: Mapping[str, str]) -> None:
        src = self.src
        if src.items.time_item is not None:
            src.time_source = f"item {src.items.time_item[0]} ({src.items.time_item[1]})"
        elif src.time == "sent" or (src.time == "auto" and frame_time(frame) is not None):
            src.time_source = "sent (0105/0106)"
        else:
            src.time_source = "arrival clock"
            self.clock.col.unit = "epoch"
        note = ("times from the rig's 0105/0106 items" if src.time_source.startswith("sent") else
                "times from the arrival clock (no 0105/0106 in the first frame): the feed's own delays are "
                "in them" if src.time_source == "arrival clock" else f"times from {src.time_source}")
        self.warn(f"wits0 {src.url}: {note}")

    def _cells(self, frame: Mapping[str, str], arrived: float) -> list[str] | None:
        """The row's cells (the time first), or None when the frame has no usable time."""
        if self.src.time_source is None:
            self._decide_time(frame)
        if self.src.items.time_item is not None:
            t = frame.get(self.src.items.time_item[0], "")
            if not t:
                return None
        elif self.src.time_source == "arrival clock":
            t = repr(arrived)
        else:
            d = frame_time(frame)
            if d is None:
                return None
            t = d.isoformat()
        return [t] + [frame.get(c, "") for c in self.codes]

    def blocks(self) -> Iterator[tuple[np.ndarray, np.ndarray]]:
        ti = self.names.index("t_s")
        for frame, arrived in self._frames():
            self.counts["frames"] += 1
            n = self.counts["frames"]
            if not any(c in frame for c in self.codes):
                self.parser._fault("empty", f"frame {n} ({', '.join(sorted(frame)) or 'no items'})")
                continue
            cells = self._cells(frame, arrived)
            if cells is None:
                self.parser._fault("no_time", f"frame {n}")
                continue
            row = self._row(cells, n)
            t = row[0, ti]
            if self._held is not None:  # the frame before jumped ahead: this one confirms the jump or not
                hn, hrow = self._held
                self._held = None
                if hrow[0, ti] <= t <= hrow[0, ti] + JUMP_S:
                    yield from self._take(hn, hrow, ti)
                else:
                    self._jumped(hn, hrow[0, ti])
            if self._last_t is not None and t < self._last_t:
                self.counts["backwards"] += 1
                if self.counts["backwards"] <= NOTES_PER_FAULT:
                    self.warn(f"{self.where(n)}: its time {self.clock.show(t)} is before the frame before's "
                              f"({self.clock.show(self._last_t)}): dropped")
                continue
            if self._last_t is not None and t > self._last_t + JUMP_S:
                self._held = (n, row)   # one frame far ahead does not move the clock: held for the next
                continue
            yield from self._take(n, row, ti)
        if self._held is not None:
            self._jumped(self._held[0], self._held[1][0, ti])
            self._held = None

    def _take(self, n: int, row: np.ndarray, ti: int) -> Iterator[tuple[np.ndarray, np.ndarray]]:
        if self.src.origin is None:
            self.src.origin = self.clock.origin
        self._last_t = row[0, ti]
        self.counts["rows"] += 1
        self.consumed = n
        yield np.asarray([n]), row

    def _jumped(self, n: int, t: float) -> None:
        self.counts["jumped"] += 1
        if self.counts["jumped"] <= NOTES_PER_FAULT:
            self.warn(f"{self.where(n)}: its time {self.clock.show(t)} is over {JUMP_S:.0f} s after the frame "
                      f"before's ({self.clock.show(self._last_t)}) and the next frame did not follow it: skipped")

    def _row(self, cells: list[str], n: int) -> np.ndarray:
        """Log._convert for one frame's cells (numbers already checked, "" a null): the
        same clock, nulls and factors, without a block's numpy machinery per column."""
        out = np.empty((1, len(self.cols)))
        nulls = self._null_set
        for k, c in enumerate(self.cols):
            cell = cells[c.index]
            if c.channel.quantity == "time":
                out[0, k] = self.clock.convert([cell], self.nulls, lambda r, x: InvalidInputError(
                    f"{self.where(n)}: time {x!r} is not a time", field="time"))[0]
                continue
            v = float(cell) if cell else math.nan
            out[0, k] = math.nan if v in nulls else v * c.factor
        return out

    # --------------------------------------------------------- transport ----
    def _frames(self) -> Iterator[tuple[dict[str, str], float]]:
        """Whole frames with their arrival time (epoch seconds, on a monotonic clock), until the feed ends."""
        src = self.src
        last = time.monotonic()
        silent_warned = False
        delay = src.backoff_s[0]
        framed = True           # the connection gave a frame (else its close backs off)
        closes, warned_at = 0, -math.inf
        while True:
            now = time.monotonic()
            if src.idle_exit_s is not None and now - last >= src.idle_exit_s:
                self.parser.reset()
                return
            if not silent_warned and now - last >= src.silence_warn_s:
                silent_warned = True
                self.warn(f"wits0 {src.url}: no frame for {now - last:.0f} s (the estimate waits; a row "
                          f"after a gap of over a minute reads lost and the observer starts again)")
            if not self._connected():
                if src.kind != "tcp":
                    if self._fd is None:
                        self._open_file()
                    else:
                        return
                elif not self._connect():
                    self._back_off(delay, last)
                    delay = min(2 * delay, src.backoff_s[1])
                    continue
                framed = False
            data = self._read(POLL_S)
            now = time.monotonic()
            if data is None:  # nothing yet
                continue
            if data == b"":  # the source closed
                self.parser.reset()
                self._disconnect()
                if src.kind == "tcp":
                    closes += 1
                    if now - warned_at >= 10.0:
                        warned_at = now
                        self.warn(f"wits0 {src.url}: the source closed the connection after frame "
                                  f"{self.parser.frames}: reconnecting" + (f" ({closes} closes so far)"
                                                                          if closes > 1 else ""))
                    if not framed:  # closed without a frame: back off before the next attempt
                        self._back_off(delay, last)
                        delay = min(2 * delay, src.backoff_s[1])
                continue
            for frame in self.parser.feed(data):
                last, silent_warned, delay, framed = now, False, src.backoff_s[0], True
                yield frame, self._arrival(now)

    def _back_off(self, delay: float, last: float) -> None:
        left = math.inf if self.src.idle_exit_s is None else self.src.idle_exit_s - (time.monotonic() - last)
        time.sleep(max(0.0, min(delay, left)))

    def _arrival(self, mono: float) -> float:
        if self._mono0 is None:
            self._mono0, self._epoch0 = mono, time.time()
        return round(self._epoch0 + (mono - self._mono0), 6)

    def _connected(self) -> bool:
        return self._sock is not None or (self._fd is not None and self._fd >= 0)

    def _open_file(self) -> None:
        if self.src.kind == "stdin":
            self._fd = sys.stdin.fileno()
            return
        try:
            self._fd = os.open(self.src.host, os.O_RDONLY | getattr(os, "O_NOCTTY", 0))
        except OSError as e:
            raise InvalidInputError(f"--wits0 {self.src.url}: cannot open it: {e.strerror}") from None

    def _connect(self) -> bool:
        src = self.src
        try:
            self._sock = socket.create_connection((src.host or "127.0.0.1", src.port), timeout=src.connect_timeout_s)
        except OSError as e:
            self._sock = None
            if isinstance(e, socket.gaierror) and not self._attempts:  # a name that does not resolve
                raise InvalidInputError(f"--wits0 {src.url}: the host {src.host!r} does not resolve "
                                        f"({e.strerror or e}): check its name, or give its address",
                                        field="--wits0") from None
            if self._failed % 20 == 0:
                self.warn(f"wits0 {src.url}: cannot connect ({e.strerror or e}): retrying")
            self._failed += 1
            self.counts["reconnects"] += self._attempts > 0
            self._attempts += 1
            return False
        self._sock.setblocking(False)
        if self._attempts:
            self.counts["reconnects"] += 1
            if self._failed or self.counts["frames"]:
                self.warn(f"wits0 {src.url}: connected")
        self._attempts += 1
        self._failed = 0
        return True

    def _read(self, timeout: float) -> bytes | None:
        """Bytes that arrived (b"" at the end of the feed), None after timeout with none."""
        if self._sock is not None:
            try:
                r, _, _ = select.select([self._sock], [], [], timeout)
                return self._sock.recv(65536) if r else None
            except BlockingIOError:
                return None
            except OSError:
                return b""
        try:
            r, _, _ = select.select([self._fd], [], [], timeout)
            return os.read(self._fd, 65536) if r else None
        except OSError as e:
            if e.errno == errno.EIO:  # a serial line or terminal hung up: the end of the feed
                return b""
            raise InvalidInputError(f"--wits0 {self.src.url}: cannot read: {e.strerror}") from None

    def _disconnect(self) -> None:
        if self._sock is not None:
            self._sock.close()
            self._sock = None
        elif self._fd is not None and self._fd >= 0:
            if self.src.kind == "file":
                os.close(self._fd)
            self._fd = -1

    def close(self) -> None:
        """Closes the feed and records the counts in the source's stats."""
        self._disconnect()
        self.src.stats = {**self.counts, **self.parser.counts, "time_source": self.src.time_source,
                          "summary": self.summary()}

    def summary(self) -> str:
        """One line of the counts (frames, rows, every fault seen)."""
        s = {**self.counts, **self.parser.counts}
        faults = [f"{v} {k.replace('_', ' ')}" for k, v in s.items() if v and k not in ("frames", "rows")]
        return (f"wits0 {self.src.url}: {s['frames']} frame(s), {s['rows']} row(s)"
                + (f"; {', '.join(faults)}" if faults else "; no faults"))
