"""``drillcpp estimate --state FILE``: the observer's checkpoint kept across
restarts (StateFile: the checkpoint, its time record beside it, each written
atomically) and the signals held while a live feed's row is estimated and
written (signals_held)."""
from __future__ import annotations

import contextlib
import datetime as _dt
import json
import math
import os
import signal
import stat
import tempfile
import threading
from typing import Any

from ._ffi import DrillcppError, InvalidInputError
from .io import Log, iso
from .observer import Observer


class StateFile:
    """--state FILE: the observer's checkpoint, and FILE.json beside it with the
    time of t_s = 0 (ISO 8601, null for elapsed times) and the checkpoint's last
    time, so the next log's clock is related to the state's, not to its own
    first row."""

    def __init__(self, path: str):
        self.path, self.meta_path = path, path + ".json"
        for p in (self.path, self.meta_path):
            _regular_or_missing(p, f"--state {path}" if p == path else f"--state {path}: its time record {p}")
        self.meta: dict[str, Any] | None = None
        self.last: float | None = None

    def load(self, obs: Observer) -> float | None:
        """Loads the checkpoint into obs when it exists; the time of its last sample, or None."""
        if not os.path.exists(self.path):
            return None
        try:
            with open(self.path, "rb") as f:
                data = f.read()
        except OSError as e:
            raise InvalidInputError(f"--state {self.path}: cannot read: {e.strerror}") from None
        try:
            depth = _saved_depth(self.meta_path)
            if depth is not None and depth != obs.bit_depth:  # the string had followed the depth
                obs.set_bit_depth(depth)
            obs.load(data)
        except DrillcppError as e:
            raise InvalidInputError(f"--state {self.path}: {e} (delete it to start afresh)") from None
        self.last = obs.last_time
        if os.path.exists(self.meta_path):
            try:
                with open(self.meta_path, encoding="utf-8") as f:
                    meta = json.load(f)
                origin = meta["time_origin"]
                meta["origin"] = None if origin is None else _dt.datetime.fromisoformat(origin)
                last = float(meta["last_time_s"])
            except (OSError, ValueError, KeyError, TypeError) as e:
                raise InvalidInputError(f"--state {self.path}: its time record {self.meta_path} is damaged ({e}): "
                                        f"delete both to start afresh") from None
            if not (last == self.last or (math.isnan(last) and math.isnan(self.last))):
                raise InvalidInputError(f"--state {self.path}: its time record {self.meta_path} is for a state "
                                        f"ending at t_s = {last:.9g} s, the state ends at {self.last:.9g} s (one "
                                        f"of them replaced?): delete both to start afresh")
            self.meta = meta
        return self.last

    def relate(self, log: Log, data_path: str) -> tuple[float, _dt.datetime | None]:
        """(shift [s] to add to the log's t_s, time of t_s = 0) for a log whose clock is now known."""
        mine = log.time_origin
        if self.last is None:
            return 0.0, mine
        if self.meta is None:
            if mine is None:
                return 0.0, None  # elapsed times, a state from before the time record: as before
            raise InvalidInputError(f"--state {self.path} has no time record {self.meta_path} (written by an older "
                                    f"drillcpp, or copied alone) and log {data_path} has absolute times: its rows "
                                    f"cannot be placed on the state's clock; delete the state to start afresh")
        theirs = self.meta["origin"]
        if (theirs is None) != (mine is None):
            have = "elapsed times (no date)" if mine is None else f"absolute times (from {iso(mine)})"
            was = "absolute times" if theirs is not None else "elapsed times"
            raise InvalidInputError(f"--state {self.path} continues a log with {was}; log {data_path} has {have}: "
                                    f"the two clocks cannot be related (a log of another well or run?); delete "
                                    f"the state to start afresh")
        if mine is None:
            return 0.0, None
        return (mine - theirs).total_seconds(), theirs

    def save(self, obs: Observer, origin: _dt.datetime | None) -> None:
        """Writes the checkpoint and its time record, each atomically."""
        meta = {"time_origin": None if origin is None else origin.isoformat(), "last_time_s": obs.last_time,
                "bit_depth_m": obs.bit_depth}
        _atomic_write(self.meta_path, json.dumps(meta).encode(), f"--state {self.path}")
        _atomic_write(self.path, obs.save(), f"--state {self.path}")


def _saved_depth(meta_path: str) -> float | None:
    """The observer's bit depth [m] in a time record (written since ABI 1.10: the
    string follows the depth), or None (none, older, or damaged: load() says so)."""
    try:
        with open(meta_path, encoding="utf-8") as f:
            depth = json.load(f).get("bit_depth_m")
        return float(depth) if depth is not None and math.isfinite(float(depth)) else None
    except (OSError, ValueError, AttributeError, TypeError):
        return None


def _regular_or_missing(path: str, what: str) -> None:
    """Refuses a path that exists and is not a regular file (a FIFO would block, a device never end)."""
    try:
        st = os.stat(path)
    except FileNotFoundError:
        return
    except OSError as e:
        raise InvalidInputError(f"{what}: cannot use it: {e.strerror}") from None
    if not stat.S_ISREG(st.st_mode):
        kind = "a directory" if stat.S_ISDIR(st.st_mode) else "a FIFO" if stat.S_ISFIFO(st.st_mode) else \
            "a device or socket"
        raise InvalidInputError(f"{what} is {kind}, not a regular file: give a file path for the checkpoint")


def _atomic_write(path: str, data: bytes, what: str) -> None:
    """data to path through a temporary file of its folder, fsynced and renamed over it."""
    d = os.path.dirname(os.path.abspath(path))
    try:
        fd, tmp = tempfile.mkstemp(dir=d, prefix=os.path.basename(path) + ".", suffix=".part")
    except OSError as e:
        raise InvalidInputError(f"{what}: cannot write in {d}: {e.strerror}") from None
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except OSError as e:
        with contextlib.suppress(OSError):
            os.remove(tmp)
        raise InvalidInputError(f"{what}: cannot write: {e.strerror}") from None
    with contextlib.suppress(OSError):  # the rename itself made durable
        dfd = os.open(d, os.O_RDONLY)
        try:
            os.fsync(dfd)
        finally:
            os.close(dfd)


@contextlib.contextmanager
def signals_held(on: bool):
    """SIGINT and SIGTERM held (delivered at the end) while on: the observer's step and
    the output row of a live feed happen both or neither."""
    if not (on and hasattr(signal, "pthread_sigmask") and threading.current_thread() is threading.main_thread()):
        yield
        return
    held = {signal.SIGINT, signal.SIGTERM}
    old = signal.pthread_sigmask(signal.SIG_BLOCK, held)
    try:
        yield
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)
