"""Streams: the progress callback of a long run (Progress), CSV written block
by block, a decimated copy of a series for plotting, early size and
disk-space checks (bounded memory for the CLI)."""
from __future__ import annotations

import csv
import os
import secrets
import shutil
from collections.abc import Callable

import numpy as np

from ._ffi import InvalidInputError, ResourceError

BLOCK_ROWS = 10_000          # rows per block simulated
LOG_BLOCK_ROWS = 2_000       # rows per block read from a log (its text, parsed numbers and estimates are held)
PLOT_POINTS = 20_000         # a plot keeps at most this many rows
BYTES_PER_VALUE = 16         # "%.9g," is at most 16 characters ("-1.23456789e+06,")
MAX_ARRAY_BYTES = 2 << 30    # the in-memory API refuses results larger than this

Progress = Callable[[int, int], object]  # progress(done, total) after each block of a run, a log or a batch


def check_array_size(rows: int, cols: int, what: str) -> None:
    """The in-memory API (drillcpp.simulate, drillcpp.estimate) refuses results over
    MAX_ARRAY_BYTES (2 GiB) with ResourceError."""
    need = rows * cols * 8
    if need > MAX_ARRAY_BYTES:
        raise ResourceError(f"{what}: {rows} rows x {cols} columns would need {need / 2**30:.3g} GiB in memory "
                            f"(limit {MAX_ARRAY_BYTES / 2**30:.3g} GiB): use the CLI, which streams to a file, "
                            f"or Simulator.run / Observer.run in blocks")


def check_disk(path: str, rows: int, cols: int) -> None:
    """Fails early (ResourceError) when rows of CSV output cannot fit on the disk holding path."""
    d = os.path.dirname(os.path.abspath(path))
    probe = d
    while not os.path.isdir(probe) and os.path.dirname(probe) != probe:
        probe = os.path.dirname(probe)  # the output directory may not exist yet
    need = rows * cols * BYTES_PER_VALUE
    free = shutil.disk_usage(probe).free
    if need > free:
        raise ResourceError(f"output {path}: {rows} rows need about {_size(need)} but only {_size(free)} is free "
                            f"in {probe}: shorten --duration, use a larger sample_s, or write elsewhere")


def _size(b: float) -> str:
    for unit in ("B", "KB", "MB", "GB", "TB"):
        if b < 1000:
            return f"{b:.3g} {unit}"
        b /= 1000
    return f"{b:.3g} PB"


class Committed:
    """A writer that completes with close() and leaves nothing with abort(); as a
    context manager it closes on success and aborts on an error."""

    def close(self) -> None:
        raise NotImplementedError

    def abort(self) -> None:
        raise NotImplementedError

    def __enter__(self):
        return self

    def __exit__(self, exc_type, *exc):
        if exc_type is None:
            self.close()
        else:
            self.abort()


class PartFile(Committed):
    """An output file written as PATH.part (PATH.<pid>-<random>.part: two writers of
    one path never share it) and renamed to PATH when complete, so a failed run
    leaves no truncated file under the output name."""

    def __init__(self, path: str, example: str = "out.csv"):
        if os.path.isdir(path):
            raise InvalidInputError(f"output {path} is a directory: give a file name (-o DIR/{example})")
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        self.path, self.tmp = path, f"{path}.{os.getpid()}-{secrets.token_hex(4)}.part"

    def _commit(self) -> None:
        os.replace(self.tmp, self.path)

    def _discard(self) -> None:
        try:
            os.remove(self.tmp)
        except OSError:
            pass


class _OpenPart(PartFile):
    """A PartFile written through an open text file `self.f`: close() finishes
    it (PATH.part becomes PATH), abort() removes PATH.part."""

    def close(self) -> None:
        """Finishes the file: PATH.part becomes PATH."""
        self.f.close()
        self._commit()

    def abort(self) -> None:
        """Removes PATH.part (PATH is left as it was)."""
        self.f.close()
        self._discard()


class TextCsvWriter(_OpenPart):
    """A CSV of text cells (a header, then rows as lists of strings: names
    beside numbers, as the rig-state outputs), quoted where needed (csv),
    written to PATH.part and renamed to PATH by close(); abort() removes it."""

    def __init__(self, path: str, header: list[str]):
        super().__init__(path)
        self.f = open(self.tmp, "w", encoding="utf-8", newline="")
        self.w = csv.writer(self.f)
        self.w.writerow(header)

    def write(self, cells: list[str]) -> None:
        """Appends one row."""
        self.w.writerow(cells)


class LiveCsvWriter(Committed):
    """The CSV rows of a live feed (estimate --follow): written straight to the
    file (or standard output for "-") and flushed after every block, so a
    reader sees each row as soon as it is estimated. There is no PATH.part:
    a live output is complete up to its last line at any time."""

    def __init__(self, path: str, columns: list[str]):
        if path != "-" and os.path.isdir(path):
            raise InvalidInputError(f"output {path} is a directory: give a file name (-o DIR/out.csv)")
        self.f = open(1 if path == "-" else path, "w", encoding="utf-8", newline="\n", closefd=path != "-")
        self._fmt = ",".join(["%.9g"] * len(columns)) + "\n"
        self.f.write(",".join(columns) + "\n")
        self.f.flush()

    def write(self, block: np.ndarray) -> None:
        """Appends and flushes the rows of a (m, columns) block."""
        if len(block):
            self.f.write((self._fmt * len(block)) % tuple(np.asarray(block).ravel().tolist()))
        self.f.flush()

    def close(self) -> None:
        self.f.close()  # for "-", flushes and leaves descriptor 1 open

    abort = close  # what was written stays: it was live


class CsvWriter(_OpenPart):
    """Writes a header of column names, then blocks of rows as "%.9g" (the
    format of np.savetxt(fmt="%.9g")). The rows go to PATH.part, renamed to
    PATH by close(); abort() removes it, so a failed run leaves no
    truncated file under the output name."""

    CHUNK = 1000

    def __init__(self, path: str, columns: list[str]):
        super().__init__(path)
        self.cols = len(columns)
        self.f = open(self.tmp, "w", encoding="utf-8", newline="\n")
        self.f.write(",".join(columns) + "\n")
        self.rows = 0
        self._fmt = ",".join(["%.9g"] * self.cols) + "\n"

    def write(self, block: np.ndarray) -> None:
        """Appends the rows of a (m, columns) block."""
        for i in range(0, len(block), self.CHUNK):  # small chunks: the text of a chunk is held in memory
            part = block[i:i + self.CHUNK]
            self.f.write((self._fmt * len(part)) % tuple(part.ravel().tolist()))
        self.rows += len(block)


class Decimator:
    """Keeps every k-th row of a stream, k doubling whenever more than
    max_rows would be kept, so at most max_rows rows are held whatever the
    stream's length (and at least max_rows/2 once the stream is longer)."""

    def __init__(self, cols: int, max_rows: int = PLOT_POINTS):
        self.max_rows = max_rows
        self.buf = np.empty((max_rows, cols))
        self.n = 0       # rows kept
        self.k = 1       # stride
        self.seen = 0    # rows offered

    def add(self, block: np.ndarray) -> None:
        """Offers the next rows of the stream."""
        # Invariant: the rows kept are those with stream index 0, k, 2k, ..., (n-1)k.
        start = self.seen
        self.seen += len(block)
        while True:
            idx = np.arange((-start) % self.k, len(block), self.k)
            if self.n + len(idx) <= self.max_rows:
                self.buf[self.n:self.n + len(idx)] = block[idx]
                self.n += len(idx)
                return
            kept = self.buf[:self.n:2].copy()   # indices 0, 2k, 4k, ...
            self.n = len(kept)
            self.buf[:self.n] = kept
            self.k *= 2

    @property
    def rows(self) -> np.ndarray:
        """The rows kept, in stream order (a view of the buffer)."""
        return self.buf[:self.n]

