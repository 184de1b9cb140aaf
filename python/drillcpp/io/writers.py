"""Writing tables: CSV or LAS 2.0 (by the extension), SI or field units, to
PATH.part renamed to PATH when complete (Output, open_output, write_table)."""
from __future__ import annotations

import importlib.util
from collections.abc import Mapping, Sequence
from functools import lru_cache
from typing import Any

import numpy as np

from .._ffi import InvalidInputError, MissingDependencyError
from .._stream import BLOCK_ROWS, Committed, CsvWriter, LiveCsvWriter, PartFile, check_array_size
from ..units import _registry


# SI column-name suffixes (longest first) with their LAS unit, and the field unit
# of each: (SI suffix, SI unit label, field suffix, field unit label, pint unit).
_SUFFIXES = [("_rad_s", "rad/s", "_rpm", "rpm", "rpm"), ("_N_m", "N/m", "_lbf_ft", "lbf/ft", "lbf/ft"),
             ("_m_s", "m/s", "_ft_h", "ft/h", "ft/hour"), ("_Nm", "N.m", "_kft_lbf", "kft.lbf", "kft*lbf"),
             ("_N", "N", "_klbf", "klbf", "kip"), ("_m", "m", "_ft", "ft", "ft"), ("_rad", "rad", "_rad", "rad", ""),
             ("_s", "s", "_s", "s", ""), ("_Pa", "Pa", "_psi", "psi", "psi")]
_SI_PINT = {"rad/s": "rad/s", "N/m": "N/m", "m/s": "m/s", "N.m": "N*m", "N": "N", "m": "m", "Pa": "Pa"}
UNIT_SYSTEMS = ("si", "field")


def output_column(name: str, units: str = "si") -> tuple[str, str, float]:
    """(column name, unit label, factor from SI) of an SI-named column in a unit
    system: "si" leaves it as it is; "field" gives rpm, kft.lbf, klbf, ft/h, ft,
    lbf/ft (``omega_bit_rad_s`` -> ``omega_bit_rpm``, the value / 0.10472)."""
    if units not in UNIT_SYSTEMS:
        raise InvalidInputError(f"--units must be one of {', '.join(UNIT_SYSTEMS)}, got {units!r}")
    for bound in ("_lo", "_hi"):  # an interval's bound is in its estimate's unit: a1_N_lo -> a1_klbf_lo
        if name.endswith(bound) and len(name) > len(bound):
            stem, label, factor = output_column(name[:-len(bound)], units)
            if label:
                return stem + bound, label, factor
    for si, si_label, fs, field_label, unit in _SUFFIXES:
        if name.endswith(si) and len(name) > len(si):
            if units == "si" or not unit:
                return name, si_label, 1.0
            return name[:-len(si)] + fs, field_label, 1.0 / _si_per(unit, _SI_PINT[si_label])
    return name, "", 1.0


@lru_cache(maxsize=32)
def _si_per(unit: str, si: str) -> float:
    return float(_registry().Quantity(1.0, unit).to(si).magnitude)


def _mnemonic(name: str) -> str:
    """A LAS mnemonic: the column name without its unit suffix, upper case (omega_bit_rpm -> OMEGA_BIT;
    a1_klbf_lo -> A1_LO)."""
    for bound in ("_lo", "_hi"):
        if name.endswith(bound) and _mnemonic(name[:-len(bound)]) != name[:-len(bound)].upper():
            return _mnemonic(name[:-len(bound)]) + bound.upper()
    for suffix in sorted({x for s in _SUFFIXES for x in (s[0], s[2])}, key=len, reverse=True):
        if name.endswith(suffix) and len(name) > len(suffix):
            return name[:-len(suffix)].upper()
    return name.upper()


class LasWriter(PartFile):
    """Writes rows as a LAS 2.0 file (lasio): the first column is the index
    (TIME for t_s), each curve's mnemonic the column name without its unit and
    its unit in the unit field; NaN is written as NULL (-999.25). The rows are
    held in memory (LAS needs its start and stop in the header) and the file goes
    to PATH.part, renamed to PATH by close(); abort() removes it."""

    def __init__(self, path: str, columns: Sequence[str], units: Sequence[str], meta: Mapping[str, str] | None = None):
        if importlib.util.find_spec("lasio") is None:  # checked before the run, not at its end
            raise MissingDependencyError("writing LAS needs lasio: pip install lasio")
        super().__init__(path, "out.las")
        self.columns, self.units, self.meta = list(columns), list(units), dict(meta or {})
        open(self.tmp, "w").close()  # fails now if the directory cannot be written
        self.parts: list[np.ndarray] = []
        self.rows = 0

    def write(self, block: np.ndarray) -> None:
        """Appends the rows of a (m, columns) block."""
        check_array_size(self.rows + len(block), len(self.columns), f"LAS output {self.path}")
        self.parts.append(np.array(block, dtype=np.float64))
        self.rows += len(block)

    def close(self) -> None:
        """Writes the file: PATH.part becomes PATH."""
        import lasio
        data = np.concatenate(self.parts) if self.parts else np.empty((0, len(self.columns)))
        las = lasio.LASFile()
        las.well["NULL"].value = -999.25
        for k, v in self.meta.items():
            las.params.append(lasio.HeaderItem(k.upper()[:8], value=v, descr=k))
        for i, (name, unit) in enumerate(zip(self.columns, self.units)):
            mnem = "TIME" if i == 0 and name.startswith("t_") else _mnemonic(name)
            las.append_curve(mnem, data[:, i], unit=unit, descr=name)
        with open(self.tmp, "w", encoding="utf-8", newline="\n") as f:
            las.write(f, version=2.0, wrap=False, fmt="%.9g")
        self._commit()

    def abort(self) -> None:
        """Removes PATH.part (PATH is left as it was)."""
        self.parts = []
        self._discard()


class Output(Committed):
    """A table written block by block to CSV or LAS 2.0 (by the extension: .las is
    LAS), in SI or field units: write(block of SI rows), close() (the file appears
    complete under its name), abort() (nothing is left). A context manager."""

    def __init__(self, path: str, columns: Sequence[str], units: str = "si", meta: Mapping[str, str] | None = None,
                 live: bool = False):
        conv = [output_column(c, units) for c in columns]
        self.names = [n for n, _, _ in conv]
        self.units = [u for _, u, _ in conv]
        self.factors = np.array([f for _, _, f in conv])
        self.format = "las" if path.lower().endswith(".las") else "csv"
        if live:
            if self.format == "las":
                raise InvalidInputError(f"output {path}: a live feed (--follow) writes CSV rows as they come, "
                                        f"not LAS (written whole at the end)")
            self.w = LiveCsvWriter(path, self.names)
        elif self.format == "las":
            self.w: Any = LasWriter(path, self.names, self.units, meta)
        else:
            self.w = CsvWriter(path, self.names)

    def write(self, block: np.ndarray) -> None:
        """Appends SI rows (converted to the output's units)."""
        self.w.write(block if np.all(self.factors == 1.0) else np.asarray(block) * self.factors)

    def close(self) -> None:
        """Completes the file under its name."""
        self.w.close()

    def abort(self) -> None:
        """Removes the partial file."""
        self.w.abort()


def open_output(path: str, columns: Sequence[str], units: str = "si", meta: Mapping[str, str] | None = None,
                live: bool = False) -> Output:
    """An Output for SI-named columns: CSV (SI: today's format, names with their SI
    unit; field: names with field units) or LAS 2.0 (path ending .las; meta goes to
    the ~Parameter section). live: CSV rows flushed as written, to the file or to
    standard output ("-"), for a live feed."""
    return Output(path, columns, units, meta, live)


def write_table(path: str, columns: Sequence[str], data: np.ndarray, units: str = "si",
                meta: Mapping[str, str] | None = None) -> None:
    """Writes a whole table of SI-named columns (CSV or LAS, SI or field units)."""
    with open_output(path, columns, units, meta) as w:
        for i in range(0, len(data), BLOCK_ROWS):
            w.write(data[i:i + BLOCK_ROWS])
