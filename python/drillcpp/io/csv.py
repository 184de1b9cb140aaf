"""CSV logs read block by block (or row by row as they grow: Follow): a header
found below a vendor preamble, an optional units row, any delimiter, a BOM,
quotes, comma decimals."""
from __future__ import annotations

import csv
import datetime as _dt
import io as _stdio  # the standard library's (this module is drillcpp.io.csv)
import itertools
import os
import sys
import time
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._ffi import InvalidInputError
from .._stream import LOG_BLOCK_ROWS
from .channels import Channel, ChannelMap, _key, _split_name
from .log import Log, _bom_encoding, _is_number, _warn

#: Lines searched for the header row of a CSV (a vendor preamble may come first).
HEADER_SEARCH_LINES = 100


def _sniff_delimiter(line: str) -> str:
    counts = {d: len(_cells(line, d)) for d in (",", ";", "\t", "|")}
    best = max(counts, key=lambda d: counts[d])
    return best if counts[best] > 1 else ","


def _cells(line: str, delim: str) -> list[str]:
    line = line.rstrip("\r\n")
    if '"' not in line:
        return [c.strip() for c in line.split(delim)]
    return [c.strip() for c in next(csv.reader([line], delimiter=delim, skipinitialspace=True), [])]


@dataclass(frozen=True)
class Follow:
    """A live feed (estimate --follow): the log is read as it grows, one row at a
    time. A file being appended to is polled every poll_s [s] at its end and
    ends after idle_exit_s [s] without a new line (None: never; stop with
    Ctrl-C); standard input ("-") ends when the pipe closes."""
    poll_s: float = 0.2
    idle_exit_s: float | None = None


class CsvLog(Log):
    """A CSV log read block by block: a header row naming the columns (found among
    the first lines: a vendor preamble is skipped), an optional units row, then rows.
    With follow (a Follow), rows are read one at a time as they arrive."""

    format = "csv"

    def __init__(self, path: str, cmap: ChannelMap, channels: Mapping[str, Channel], needs: Sequence,
                 block: int = LOG_BLOCK_ROWS, follow: Follow | None = None,
                 warn: Callable[[str], Any] | None = None):
        self.block = 1 if follow else block
        self.follow = follow
        self._warn_fn = warn or _warn
        self._live_lines = 0
        try:
            if path == "-" and follow:
                self.f = _stdio.open(sys.stdin.fileno(), "rb", buffering=0, closefd=False)
                self.size = 1
            else:
                self.f = open(path, "rb")
                self.size = max(1, os.fstat(self.f.fileno()).st_size)
        except OSError as e:
            raise InvalidInputError(f"cannot read log {path}: {e.strerror}") from None
        try:
            self._init(path, cmap, channels, needs)
        except BaseException:
            self.f.close()
            raise

    def _init(self, path, cmap, channels, needs):
        self.encoding = "utf-8-sig"
        if not self.follow:
            head = self.f.read(64 << 10)
            try:
                head.decode("utf-8-sig")
            except UnicodeDecodeError as e:
                if e.start < len(head) - 4:  # not a UTF-8 sequence cut by the 64 KiB read: a Windows export?
                    self.encoding = "cp1252"
            self.encoding = _bom_encoding(head) or self.encoding  # a UTF-16 export (Excel's "Unicode text")
            self.f.seek(0)
        self.text = _stdio.TextIOWrapper(self.f, encoding=self.encoding, newline="")
        self.path = path
        try:  # live: only what has arrived (read as it comes); batch: the same lines
            lines = iter(self._readline, "") if self.follow else iter(self.text)
            pre, h = self._head(lines, cmap, channels)
        except UnicodeDecodeError as e:
            utf16 = " (a UTF-16 file? --follow reads UTF-8)" if _bom_encoding(e.object[:4]) else ""
            raise InvalidInputError(f"log {path} is not a text (UTF-8) CSV file{utf16}") from None
        nul = next((i for i, r in enumerate(pre) if "\x00" in r), None)
        if nul is not None:
            raise InvalidInputError(f"log {path} line {nul + 1} has NUL characters: a UTF-16 file without a "
                                    f"byte-order mark, or not a text file? save it as UTF-8 CSV")
        candidates = [(i, r) for i, r in enumerate(pre) if r.strip() and not r.lstrip().startswith("#")]
        if not candidates:
            raise InvalidInputError(f"log {path} is empty: the first line must be a header naming the columns "
                                    f"(t_s, ...)")
        h = candidates[0][0] if h is None else h
        delim = cmap.delimiter or _sniff_delimiter(pre[h])
        header = _cells(pre[h], delim)
        if header and _is_number(header[0]):
            raise InvalidInputError(f"log {path}: the first line must be a header naming the columns (t_s, ...), "
                                    f"got {pre[h].strip()[:80]!r}")
        if header and header[-1] == "" and len(header) > 1:
            header = header[:-1]  # a delimiter at the end of every line
        self.delim, self.ncols = delim, len(header)
        rest = [(i + 1, r) for i, r in enumerate(pre) if i > h]
        data = [(j, r) for j, (_, r) in enumerate(rest) if r.strip() and not r.lstrip().startswith("#")]
        units: list[str | None] = []
        if data and self._is_units_row(_cells(data[0][1], delim), cmap, delim != ","):
            units = [u or None for u in _cells(data[0][1], delim)]
            rest = rest[data[0][0] + 1:]
            data = data[1:]
        # comma decimals: only in a ; or tab file, seen in the data lines read (live: the first one)
        decimal_comma = delim != "," and any("," in r for _, r in data[:5])
        super().__init__(path, header, units, cmap, channels, needs, decimal_comma)
        self._pending = rest
        self._next_line = len(pre) + 1
        self.consumed = sum(len(r) for r in pre[:h + 1])

    def _is_units_row(self, cells: list[str], cmap: ChannelMap, decimal_comma: bool) -> bool:
        """A row of non-numbers under the header ("s,rpm,ft.lbf,ft/h"), not a row of stamps and nulls."""
        words = [c for c in cells if c.strip().lower() not in cmap.null_words]
        if not words or any(_is_number(c, decimal_comma) for c in cells):
            return False
        for c in words:
            try:
                _dt.datetime.fromisoformat(c.strip())
                return False
            except ValueError:
                pass
        return True

    def close(self) -> None:
        self.text.close()

    def _readline(self) -> str:
        """The next whole line; live: waits for it. Live, only a line ended by a
        newline is one: a partial line at the end of the feed (the pipe closed,
        or the file idle past idle_exit_s, mid-line) is dropped with a warning."""
        if not self.follow:
            return self.text.readline()
        buf, idle = "", 0.0
        while True:
            raw = self.text.readline()
            buf += raw
            if buf.endswith("\n"):
                self._live_lines += 1
                return buf
            if not raw:
                if self.path == "-" or (self.follow.idle_exit_s is not None and idle >= self.follow.idle_exit_s):
                    if buf:
                        self._warn_fn(f"log {self.path} line {self._live_lines + 1}: the feed ended in the middle "
                                      f"of a line ({buf[:40]!r} without a newline): dropped, only a line ended by "
                                      f"a newline is a sample")
                    return ""
                time.sleep(self.follow.poll_s)
                idle += self.follow.poll_s

    def _head(self, lines: Iterator[str], cmap: ChannelMap, channels: Mapping[str, Channel]
              ) -> tuple[list[str], int | None]:
        """The lines read up to the header, its units row and the first data line (live)
        or five (batch), and the header's index (None: no line names two channels). The
        header is the first line naming two channels (aliases or the map's columns)
        that is followed by a line of as many cells, or by a line naming as many
        channels (then a vendor preamble named them, "Export of Time, RPM, Torque")."""
        by_alias = {_key(a) for c in channels.values() for a in c.aliases}
        mapped = {col.strip().lower() for col, _, _ in cmap.entries.values() if col}

        def hits(r: str) -> int:
            cells = _cells(r, cmap.delimiter or _sniff_delimiter(r))
            return sum(1 for c in cells if c.lower() in mapped or _key(c) in by_alias
                       or _key(_split_name(c)[0]) in by_alias)

        def width(r: str, d: str) -> int:
            cells = _cells(r, d)
            return len(cells) - (len(cells) > 1 and cells[-1] == "")

        want = 1 if self.follow else 5
        pre: list[str] = []
        h = first = None
        units = data = content = 0
        for raw in lines:
            pre.append(raw)
            i = len(pre) - 1
            if not raw.strip() or raw.lstrip().startswith("#"):
                continue
            content += 1
            if self.follow and content == 1 and raw.lstrip()[:1] in ("~", "<"):
                raise InvalidInputError(f"log {self.path}: --follow reads CSV rows only, and this looks like "
                                        f"{'LAS' if raw.lstrip()[:1] == '~' else 'XML (WITSML)'} (first line "
                                        f"{raw.strip()[:40]!r}): read it without --follow, or feed CSV")
            k = hits(raw)
            if h is not None and not (units or data):
                d = cmap.delimiter or _sniff_delimiter(pre[h])
                if (k >= 2 and k >= hits(pre[h])) or width(raw, d) != width(pre[h], d):
                    h = None  # the line taken for the header was a preamble's: look on from this one
            if h is None:
                if k >= 2:
                    h = i
                    first = i if first is None else first
                elif len(pre) >= HEADER_SEARCH_LINES:
                    break
                continue
            d = cmap.delimiter or _sniff_delimiter(pre[h])
            if not (units or data) and self._is_units_row(_cells(raw, d), cmap, d != ","):
                units = 1
                continue
            data += 1
            if data >= want or len(pre) >= 2 * HEADER_SEARCH_LINES:
                break
        return pre, (h if h is not None else first)

    def _lines(self) -> Iterator[tuple[int, str]]:
        yield from self._pending
        self._pending = []
        n = self._next_line
        while True:
            try:
                raw = self._readline()
            except UnicodeDecodeError:
                raise InvalidInputError(f"log {self.path}: after line {n - 1}: not UTF-8 text") from None
            if not raw:
                return
            yield n, raw
            n += 1

    def blocks(self) -> Iterator[tuple[np.ndarray, np.ndarray]]:
        lines_it = self._lines()
        while True:
            raw = list(itertools.islice(lines_it, self.block))
            if not raw:
                return
            self.consumed += sum(len(r) for _, r in raw)
            keep = [(n, r) for n, r in raw if r.strip() and not r.lstrip().startswith("#")]
            if not keep:
                continue
            ids = [n for n, _ in keep]
            fast = self._fast(keep)
            if fast is not None:
                pos = {c.index: k for k, c in enumerate(self.cols)}
                yield np.asarray(ids), self._convert(lambda i: fast[:, pos[i]], ids)
                continue
            rows = []
            for n, r in keep:
                cells = _cells(r, self.delim)
                if len(cells) == self.ncols + 1 and cells[-1] == "":
                    cells.pop()
                if len(cells) != self.ncols:
                    raise InvalidInputError(f"log {self.path} line {n}: {len(cells)} values but the header names "
                                            f"{self.ncols} columns")
                rows.append(cells)
            yield np.asarray(ids), self._convert(lambda i: [r[i] for r in rows], ids)

    def _fast(self, keep: list[tuple[int, str]]) -> np.ndarray | None:
        """The used columns of an all-numeric block (numpy's parser: no text cells held),
        or None when the block needs the cell-by-cell path (stamps, nulls words,
        quotes, comma decimals, a row of the wrong length: that path names it)."""
        if self.decimal_comma or (self.clock and self.clock.mode == "stamp"):
            return None
        n, d = self.ncols, self.delim
        for _, r in keep:
            k = r.count(d) + 1
            if '"' in r or not (k == n or (k == n + 1 and r.rstrip().endswith(d))):
                return None
        try:
            return np.loadtxt([r for _, r in keep], delimiter=d, usecols=[c.index for c in self.cols], ndmin=2,
                              comments=None, dtype=np.float64)
        except ValueError:
            return None
