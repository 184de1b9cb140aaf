"""Named columns: the column names of every row the C library reads or writes,
in the order of the header's macros, and ``Table``, the numpy array that
carries them.

The C header fixes the order (``DRILLCPP_COL_*``, ``DRILLCPP_EST_*``,
``DRILLCPP_MEAS_*``, ``DRILLCPP_IN_*``, ``DRILLCPP_PROF_*``: each macro's value
is its column) and the core's table names each column with its unit
(``drillcpp_column_text``; SI, the unit last: ``omega_bit_rad_s`` is rad/s,
``tau_bit_Nm`` N m, ``a1_N`` N; names without a unit are dimensionless, counts
or codes). A column the library does not name is called by its macro
(``DRILLCPP_EST_FOO``: "foo"), so names can lag the header but never shift.
"""
from __future__ import annotations

import itertools
from collections.abc import Iterable
from typing import Any

import numpy as np

from ._ffi import InvalidInputError, MissingDependencyError, constants, ffi, lib

def _column_names(prefix: str) -> dict[str, str]:
    """{macro suffix: name} of the DRILLCPP_<prefix>_* columns, from the core's
    table (drillcpp_column_text: params.def's COLUMN_ROWs)."""
    out = {}
    for i in itertools.count():
        name = lib.drillcpp_column_text(prefix.encode(), i, lib.DRILLCPP_COLTEXT_NAME)
        if name == ffi.NULL:
            return out
        out[ffi.string(lib.drillcpp_column_text(prefix.encode(), i, lib.DRILLCPP_COLTEXT_MACRO)).decode()] = \
            ffi.string(name).decode()


# The macro that counts each kind's columns (PROF has none: its ids are 0..n-1).
COUNTS = {"COL": "SIM_COLUMNS", "EST": "EST_COLUMNS", "MEAS": "MEAS_COLUMNS", "IN": "SIM_INPUTS", "PROF": None}
# Name (with unit) of each column macro, by the macro's suffix: the core's.
NAMES: dict[str, dict[str, str]] = {prefix: _column_names(prefix) for prefix in COUNTS}


def header_columns(prefix: str) -> list[str]:
    """The names of the DRILLCPP_<prefix>_* columns, in the header's order (each
    macro's value is its column); a macro NAMES does not know is named by its suffix."""
    count = COUNTS[prefix]
    macros = {v: k for k, v in constants(prefix).items() if f"{prefix}_{k}" != count}
    n = getattr(lib, f"DRILLCPP_{count}") if count else len(macros)
    if sorted(macros) != list(range(n)):
        raise ImportError(f"drillcpp.h: the DRILLCPP_{prefix}_* columns are not numbered 0..{n - 1}")
    return [NAMES[prefix].get(macros[i], macros[i].lower()) for i in range(n)]


#: Simulator output columns (DRILLCPP_COL_*): time [s], top-drive speed [rad/s],
#: motor and top-of-string torque [N m], bit speed [rad/s], torque on bit [N m],
#: block velocity ROP [m/s], bit depth [m MD], on bottom (0/1), bit angle [rad],
#: stick-slip index (dimensionless, NaN at rest), hole depth [m MD], weight on bit [N]
#: (the dynamic one with [axial] enabled), axial bit velocity [m/s], depth of cut [m]
#: (NaN without the depth-of-cut law), hook load [N], bit in contact with the rock (0/1).
COLUMNS = header_columns("COL")
#: Observer estimate columns (DRILLCPP_EST_*): time [s], estimated top-drive and bit
#: speed [rad/s], torque on bit [N m], bit angle [rad], side friction mu_static,
#: mu_kinetic (dimensionless), bit-rock a1 [N] and a2 [N m], phase (index into PHASES),
#: output error [rad/s], valid (0/1), a1_excited (0/1), on_bottom (0/1), estimated
#: top-of-string torque [N m], health (index into HEALTH), flags (DRILLCPP_FLAG_* bits),
#: mu_excited (0 none, 1 mu_kinetic, 2 mu_static).
EST_COLUMNS = header_columns("EST")
#: Observer measurement columns (DRILLCPP_MEAS_*): time [s], top-drive speed [rad/s],
#: torque [N m] (motor or surface, by [observer] input), ROP [m/s], bit and hole depth
#: [m MD], weight on bit [N], on bottom (0/1); NaN = not provided.
MEAS_COLUMNS = header_columns("MEAS")
#: Simulator input columns (DRILLCPP_IN_*): command (set point [rad/s] in pi and speed
#: modes, motor torque [N m] in torque mode), ROP [m/s], weight on bit [N].
INPUTS = header_columns("IN")
#: Profile columns (DRILLCPP_PROF_*): position from the top drive [m], speed [rad/s],
#: torque [N m], normal force per length [N/m], tension [N], inclination [rad], MD [m].
PROFILE_COLUMNS = header_columns("PROF")


class Table(np.ndarray):
    """A float64 array whose last axis has named columns (names carry SI units:
    ``omega_bit_rad_s``, ``tau_bit_Nm``; see COLUMNS, EST_COLUMNS).

    It is a numpy array: ``t[:, 4]``, ``t[10:20]``, arithmetic and numpy
    functions work as on any array. In addition ``t["omega_bit_rad_s"]`` is
    that column (a view), ``t[["t_s", "tau_bit_Nm"]]`` a Table of those
    columns, ``t.columns`` the names and ``t.to_pandas()`` a pandas DataFrame
    (a Series for one row). A row (``t[5]``) is a one-dimensional Table whose
    ``row["t_s"]`` is a number. Reductions (``t.mean(axis=0)``) and indexing that
    drops or mixes the columns return plain arrays."""

    _names: tuple[str, ...] | None = None

    def __new__(cls, data: Any, columns: Iterable[str]) -> "Table":
        """A Table view of `data` (no copy when it is already a float array) with
        one name per element of its last axis."""
        arr = np.asarray(data).view(cls)
        cols = tuple(columns)
        if arr.ndim not in (1, 2) or arr.shape[-1] != len(cols):
            raise InvalidInputError(f"Table: {len(cols)} column names for an array of shape {arr.shape}")
        if len(set(cols)) != len(cols):
            raise InvalidInputError(f"Table: column names must be unique, got {cols}")
        arr._names = cols
        return arr

    def __array_finalize__(self, obj) -> None:
        self._names = getattr(obj, "_names", None)

    @property
    def columns(self) -> tuple[str, ...] | None:
        """The column names (with units), or None once the array's last axis is not
        the columns any more (a transpose, a reshape)."""
        cols = self._names
        return cols if cols is not None and self.ndim in (1, 2) and self.shape[-1] == len(cols) else None

    def __array_ufunc__(self, ufunc, method, *inputs, out=None, **kwargs):
        # Computed on plain arrays; an element-wise result of the same shape keeps the names.
        args = [x.view(np.ndarray) if isinstance(x, Table) else x for x in inputs]
        if out is not None:
            kwargs["out"] = tuple(o.view(np.ndarray) if isinstance(o, Table) else o for o in out)
        result = getattr(ufunc, method)(*args, **kwargs)
        if out is not None:
            return out[0] if len(out) == 1 else out

        def wrap(r):
            if method == "__call__" and self.columns is not None and isinstance(r, np.ndarray) \
                    and r.shape == self.shape:
                return Table(r, self.columns)
            return r
        return tuple(map(wrap, result)) if isinstance(result, tuple) else wrap(result)

    def index(self, name: str) -> int:
        """The position of a column by name (InvalidInputError naming the columns if unknown)."""
        if self.columns is None:
            raise InvalidInputError(f"this array of shape {self.shape} has no column names")
        try:
            return self.columns.index(name)
        except ValueError:
            raise InvalidInputError(f"no column {name!r} (columns: {', '.join(self.columns)})") from None

    def __getitem__(self, key):
        if isinstance(key, str):
            return self._column(self.index(key))
        if isinstance(key, list) and key and all(isinstance(k, str) for k in key):
            idx = [self.index(k) for k in key]
            return Table(self._column(idx), [self.columns[i] for i in idx])
        result = super().__getitem__(key)
        if isinstance(result, Table):
            result._names = self._columns_after(key, result)
            if result._names is None:
                return result.view(np.ndarray)
        return result

    def _column(self, idx):
        """Column(s) idx as a plain view: a number for a row, an array for a table."""
        plain = self.view(np.ndarray)
        return plain[idx] if self.ndim == 1 else plain[:, idx]

    def __setitem__(self, key, value) -> None:
        if isinstance(key, str):
            key = self.index(key) if self.ndim == 1 else (slice(None), self.index(key))
        super().__setitem__(key, value)

    def _columns_after(self, key, result) -> tuple[str, ...] | None:
        """The names of result = self[key]'s last axis, or None when the key drops,
        mixes or cannot be followed through the columns."""
        if self.columns is None:
            return None
        k = key if isinstance(key, tuple) else (key,)
        fancy = [x for x in k if isinstance(x, (list, np.ndarray))]
        if len(k) > self.ndim or any(x is None or x is Ellipsis for x in k) or len(fancy) > 1 \
                or any(np.ndim(x) > 1 for x in fancy):
            return None
        col_key = k[self.ndim - 1] if len(k) == self.ndim else slice(None)
        try:
            cols = np.array(self.columns, dtype=object)[col_key]
        except (IndexError, TypeError, ValueError):
            return None
        if not isinstance(cols, np.ndarray) or cols.ndim != 1 or result.ndim < 1 or result.shape[-1] != len(cols):
            return None
        return tuple(cols)

    def __reduce__(self):
        fn, args, state = super().__reduce__()
        return fn, args, (state, self._names)

    def __setstate__(self, state) -> None:
        base, self._names = state
        super().__setstate__(base)

    def __repr__(self) -> str:
        body = np.array2string(self.view(np.ndarray), separator=", ", prefix="Table(")
        return f"Table({body},\n      columns={list(self.columns or ())})"

    def to_pandas(self) -> Any:
        """A pandas DataFrame with these columns (a Series for one row); pandas is
        optional: MissingDependencyError (``pip install pandas``) without it."""
        try:
            import pandas as pd
        except ImportError:
            raise MissingDependencyError("Table.to_pandas needs pandas: pip install pandas") from None
        if self.columns is None:
            raise InvalidInputError(f"this array of shape {self.shape} has no column names")
        data, names = self.view(np.ndarray), list(self.columns)
        return pd.Series(data, index=names) if self.ndim == 1 else pd.DataFrame(data, columns=names)


#: What functions that read columns by name accept: a dict of columns, a Table,
#: a pandas DataFrame or a numpy structured array.
ColumnData = Any


def as_columns(data: ColumnData, what: str = "data") -> dict[str, np.ndarray]:
    """{name: values} from a dict of columns, a Table, a pandas DataFrame or a
    numpy structured array."""
    if isinstance(data, dict):
        return data
    names = getattr(data, "columns", None)
    if names is None:
        names = getattr(getattr(data, "dtype", None), "names", None)
    if names is None or len(names) == 0:
        raise InvalidInputError(f"{what}: data must be a dict of columns, a drillcpp.Table, a pandas DataFrame "
                                f"or a structured array")
    return {n: np.asarray(data[n]) for n in names}
