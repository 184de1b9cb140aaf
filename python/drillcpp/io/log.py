"""Log: an open log's channels in SI, block by block: the time column's clock
(elapsed, epoch or stamps), null values, the conversion of cells; _WholeLog for
the formats read whole (LAS, WITSML)."""
from __future__ import annotations

import datetime as _dt
import math
import os
import re
import warnings
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from typing import Any

import numpy as np

from .._ffi import DrillcppWarning, InvalidInputError
from .._stream import LOG_BLOCK_ROWS
from ..units import normalise_unit, unit_factor
from .channels import Channel, ChannelMap, _Col, _resolve

#: LAS and WITSML files are read whole: larger ones are refused (CSV streams).
MAX_WHOLE_FILE_BYTES = 512 << 20
UTC = _dt.timezone.utc
# A time column's unit that says its numbers are Unix times.
_EPOCH = re.compile(r"epoch|unix|posix|1970", re.I)


class _Clock:
    """Turns a time column into seconds: elapsed (as they are, in any time unit)
    or absolute (epoch seconds, ISO 8601 or strptime stamps: seconds since the
    first row's time, `origin`)."""

    def __init__(self, col: _Col, decimal_comma: bool, where: str):
        self.col, self.decimal_comma, self.where = col, decimal_comma, where
        self.origin: _dt.datetime | None = None
        self.mode: str | None = None  # "elapsed", "epoch", "stamp"
        self.factor = 1.0
        self._epoch0 = 0.0

    def _decide(self, first: str) -> None:
        unit = (self.col.unit or "").strip()
        text = first.replace(",", ".") if self.decimal_comma else first
        try:
            v = float(text)
        except ValueError:
            self.mode = "stamp"
            return
        if unit and _EPOCH.search(unit):
            self.mode = "epoch"
        elif normalise_unit(unit) in ("", "s") and self.col.name != "t_s" and abs(v) >= 1e9:
            self.mode = "epoch"  # seconds past 2001-09-09: a Unix time, not a run's elapsed time
        else:
            self.mode = "elapsed"
            if normalise_unit(unit):
                try:
                    self.factor = unit_factor(unit, "time")
                except InvalidInputError as e:
                    raise InvalidInputError(f"{self.where}: column {self.col.name!r} (time): {e}",
                                            field=self.col.name) from None
        if self.mode == "epoch":
            self._epoch0 = v
            try:
                self.origin = _dt.datetime.fromtimestamp(v, UTC)
            except (OverflowError, OSError, ValueError):
                raise InvalidInputError(f"{self.where}: column {self.col.name!r} (time): {first!r} is not a Unix "
                                        f"time (seconds since 1970)", field=self.col.name) from None

    def stamp(self, text: str) -> _dt.datetime:
        """One stamp as an aware datetime (naive stamps are UTC); ValueError if not a time."""
        s = text.strip()
        d = _dt.datetime.strptime(s, self.col.fmt) if self.col.fmt else _dt.datetime.fromisoformat(s)
        return d.replace(tzinfo=UTC) if d.tzinfo is None else d

    def convert(self, cells: Sequence[str] | np.ndarray, nulls: "_Nulls", bad: Callable[[int, str], Exception]
                ) -> np.ndarray:
        """Seconds for one block of cells (NaN for a null); bad(row, cell) is raised for a cell
        that is not a time."""
        if isinstance(cells, np.ndarray) and cells.dtype.kind == "f":
            cells_f = cells.astype(np.float64)
            if self.mode is None:
                ok = np.flatnonzero(np.isfinite(cells_f))
                if len(ok):
                    self._decide(repr(float(cells_f[ok[0]])))
            return self._numbers(nulls.clean(cells_f))
        if self.mode is None:
            first = next((c for c in cells if not nulls.is_null(c)), None)
            if first is None:
                return np.full(len(cells), np.nan)
            self._decide(first.strip())
        if self.mode != "stamp":
            return self._numbers(nulls.numbers(cells, bad, self.decimal_comma))
        out = np.empty(len(cells))
        for r, c in enumerate(cells):
            if nulls.is_null(c):
                out[r] = np.nan
                continue
            try:
                d = self.stamp(c)
            except ValueError:
                raise bad(r, c) from None
            if self.origin is None:
                self.origin = d
            out[r] = (d - self.origin).total_seconds()
        return out

    def _numbers(self, v: np.ndarray) -> np.ndarray:
        if self.mode == "epoch":
            return v - self._epoch0
        return v * self.factor if self.factor != 1.0 else v

    def show(self, t: float) -> str:
        """A time in seconds as the log gives it (a stamp for absolute times)."""
        if self.origin is None or not math.isfinite(t):
            return f"{t:.9g}" if math.isfinite(t) else "empty or null"
        try:
            return iso(self.origin + _dt.timedelta(seconds=t))
        except OverflowError:
            return f"{t:.9g} s after {iso(self.origin)}"


def iso(d: _dt.datetime) -> str:
    """An aware datetime as ISO 8601 in UTC with milliseconds ("2025-03-14T08:00:00.100Z")."""
    return d.astimezone(UTC).isoformat(timespec="milliseconds").replace("+00:00", "Z")


# ------------------------------------------------------------ numbers ----

class _Nulls:
    """The null values of a log (numbers and words) and the parsing of a column of cells."""

    def __init__(self, numbers: Iterable[float], words: frozenset[str]):
        self.values = np.array(sorted(set(numbers)), dtype=np.float64)
        self.words = words

    def is_null(self, cell: str) -> bool:
        return cell.strip().lower() in self.words

    def clean(self, v: np.ndarray) -> np.ndarray:
        if len(self.values):
            v[np.isin(v, self.values)] = np.nan
        return v

    def numbers(self, cells: Sequence[str], bad: Callable[[int, str], Exception], decimal_comma: bool = False,
                flag: bool = False) -> np.ndarray:
        """The cells as floats: nulls NaN; bad(row, cell) raised for a cell that is not a number."""
        if decimal_comma:
            cells = [c.replace(",", ".") for c in cells]
        try:
            v = np.array(cells, dtype=np.float64)
        except (ValueError, TypeError):
            v = np.empty(len(cells))
            for r, c in enumerate(cells):
                try:
                    v[r] = float(c)
                except (ValueError, TypeError):
                    s = str(c).strip().lower()
                    if s in self.words:
                        v[r] = np.nan
                    elif flag and s in _BOOLS:
                        v[r] = _BOOLS[s]
                    else:
                        raise bad(r, str(c)) from None
        return self.clean(v)


_BOOLS = {"true": 1.0, "false": 0.0, "yes": 1.0, "no": 0.0, "y": 1.0, "n": 0.0, "on": 1.0, "off": 0.0}


# ----------------------------------------------------------------- logs ----

class Log:
    """An open log: its channels in SI (`names`: t_s, omega_td_rad_s, ...),
    read block by block with blocks(). `columns` says which file column (and
    unit) gave each; `ignored` the columns not used; `time_origin` the time of
    the first row when the log's times are absolute (t_s counts from it).
    Use as a context manager, or call close()."""

    format = ""
    size = 1       # bytes (CSV) or rows (LAS, WITSML) in all, and read so far: progress
    consumed = 0

    def __init__(self, path: str, header: Sequence[str], units: Sequence[str | None], cmap: ChannelMap,
                 channels: Mapping[str, Channel], needs: Sequence[str | tuple[str, ...]], decimal_comma: bool = False):
        self.path = path
        self.cols, self.ignored = _resolve(header, units, cmap, channels, needs, f"log {path}")
        self.names = [c.channel.si for c in self.cols]
        self.columns = {c.channel.si: c.name + (f" [{c.unit}]" if c.unit else "") for c in self.cols}
        self.nulls = _Nulls(cmap.null_numbers, cmap.null_words)
        self.decimal_comma = decimal_comma
        tcol = next((c for c in self.cols if c.channel.quantity == "time"), None)
        self.clock = _Clock(tcol, decimal_comma, f"log {path}") if tcol else None

    @property
    def time_origin(self) -> _dt.datetime | None:
        """The time of the log's first row when its times are absolute (None: elapsed times)."""
        return self.clock.origin if self.clock else None

    def where(self, ident: int) -> str:
        """Where a row is, for messages ("log PATH line N")."""
        return f"log {self.path} line {ident}"

    def blocks(self) -> Iterator[tuple[np.ndarray, np.ndarray]]:
        """Yields (ids, data): data an (m, len(names)) array in SI, ids each row's
        line (CSV) or row number, for where()."""
        raise NotImplementedError

    def _convert(self, cell_columns: Callable[[int], Sequence[str] | np.ndarray], ids: Sequence[int]) -> np.ndarray:
        """The block's channels in SI from cell_columns(file column index)."""
        out = np.empty((len(ids), len(self.cols)))
        for k, c in enumerate(self.cols):
            cells = cell_columns(c.index)
            what = "a time (ISO 8601 or seconds)" if c.channel.quantity == "time" else "a number"

            def bad(r: int, cell: str, name: str = c.name, what: str = what) -> InvalidInputError:
                return InvalidInputError(f"{self.where(ids[r])}: {name} = {cell.strip()[:40]!r} is not {what}",
                                         field=name)
            if c.channel.quantity == "time":
                out[:, k] = self.clock.convert(cells, self.nulls, bad)
            elif isinstance(cells, np.ndarray) and cells.dtype.kind == "f":
                out[:, k] = self.nulls.clean(cells.astype(np.float64)) * c.factor
            else:
                v = self.nulls.numbers(cells, bad, self.decimal_comma, c.channel.quantity == "flag")
                out[:, k] = v * c.factor if c.factor != 1.0 else v
        return out

    def close(self) -> None:
        """Closes the file."""

    def __enter__(self) -> "Log":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


def _is_number(cell: str, decimal_comma: bool = False) -> bool:
    try:
        float(cell.replace(",", ".") if decimal_comma else cell)
        return True
    except ValueError:
        return False


class _WholeLog(Log):
    """A log read whole (LAS, WITSML): columns of cells or floats, row ids for where()."""

    def __init__(self, path, header, units, columns, cmap, channels, needs, lines: Callable[[], list[int] | None],
                 block=LOG_BLOCK_ROWS):
        super().__init__(path, header, units, cmap, channels, needs)
        self._data, self.block, self._line_fn, self._lines = columns, block, lines, None
        self.size = max(1, len(columns[0]) if columns else 1)

    def where(self, ident: int) -> str:
        if self._lines is None:
            self._lines = self._line_fn() or []
        if ident < len(self._lines):
            return f"log {self.path} line {self._lines[ident]}"
        return f"log {self.path} data row {ident + 1}"

    def blocks(self) -> Iterator[tuple[np.ndarray, np.ndarray]]:
        n = len(self._data[0]) if self._data else 0
        for a in range(0, n, self.block):
            ids = np.arange(a, min(n, a + self.block))
            self.consumed = ids[-1] + 1
            yield ids, self._convert(lambda i: self._data[i][a:a + len(ids)], ids)


def _check_whole_size(path: str, what: str) -> None:
    try:
        size = os.path.getsize(path)
    except OSError as e:
        raise InvalidInputError(f"cannot read log {path}: {e.strerror}") from None
    if size > MAX_WHOLE_FILE_BYTES:
        raise InvalidInputError(f"{what} {path} is {size >> 20} MiB: {what} files are read whole, at most "
                                f"{MAX_WHOLE_FILE_BYTES >> 20} MiB (split it, or export CSV, which is streamed)")


def _bom_encoding(head: bytes) -> str | None:
    """The encoding a UTF-16 or UTF-32 byte-order mark at the start of `head` names."""
    if head[:4] in (b"\xff\xfe\x00\x00", b"\x00\x00\xfe\xff"):
        return "utf-32"
    if head[:2] in (b"\xff\xfe", b"\xfe\xff"):
        return "utf-16"
    return None


def _warn(message: str) -> None:
    warnings.warn(message, DrillcppWarning, stacklevel=3)
