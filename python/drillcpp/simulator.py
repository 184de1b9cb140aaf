"""The simulator: step, run batches into named arrays (drillcpp.Table with the
columns of COLUMNS, SI units in the names), read profiles and scalar information."""
from __future__ import annotations

from collections.abc import Iterator
from typing import overload

import numpy as np

from ._ffi import InvalidInputError, as_double_ptr, constants, ffi, lib, lookup
from ._handle import Handle, Out, out_array
from ._stream import BLOCK_ROWS, Progress, check_array_size
from ._table import COLUMNS, INPUTS, Table
from .case import Case

assert len(COLUMNS) == lib.DRILLCPP_SIM_COLUMNS
# Scalar information (drillcpp_sim_info) by name: dt [s], steps_per_sample, nodes, cells,
# travel_time [s], time [s], length [m], breakoff_torque [N m], sliding_torque [N m],
# twist [rad], sections.
INFO = {name.lower(): v for name, v in constants("INFO").items()}


class Simulator(Handle):
    """A running simulation of one case (SI throughout: s, rad/s, N m, m, N).
    Use as a context manager or call close().

    ``run(n)`` advances n output samples (``sample_s`` apart) and returns a
    Table of COLUMNS (``out["omega_bit_rad_s"]``, or ``out[:, 4]``)."""

    _kind, _name = "sim", "simulator"

    @property
    def sample_s(self) -> float:
        """The output sample interval [s] (internal step dt times steps per sample)."""
        return self.info("dt") * self.info("steps_per_sample")

    def info(self, name: str) -> float:
        """One scalar, SI: "dt" [s], "steps_per_sample", "nodes", "cells", "travel_time" [s],
        "time" (simulated so far) [s], "length" [m], "breakoff_torque" [N m] (static
        analysis), "sliding_torque" [N m], "twist" [rad] (at break-off), "sections"."""
        v = ffi.new("double *")
        self._call("info", lookup(INFO, name, "info"), v)
        return float(v[0])

    def reset(self) -> None:
        """Back to rest at t = 0 s, schedules restarted."""
        self._call("reset")

    def step(self) -> Table:
        """Advances one output sample; returns one row (a one-dimensional Table of COLUMNS)."""
        out = np.empty(lib.DRILLCPP_SIM_COLUMNS)
        self._call("step", as_double_ptr(out), out.size)
        return Table(out, COLUMNS)

    @overload
    def run(self, n: int, inputs: np.ndarray | None = None, out: None = None) -> Table: ...
    @overload
    def run(self, n: int, inputs: np.ndarray | None = None, *, out: Out) -> Out: ...

    def run(self, n: int, inputs: np.ndarray | None = None, out: np.ndarray | None = None) -> np.ndarray:
        """Advances n samples; returns an (n, len(COLUMNS)) Table, or `out` itself,
        written in place, when given (a writeable C-contiguous float64 (n, len(COLUMNS)) array;
        a Table of COLUMNS to keep the names).

        inputs: None (the case's schedules) or an (n, k) float64 array, k <= 3, of
        INPUTS per sample: command (the set point [rad/s] in pi and speed modes,
        the motor torque [N m] in torque mode), rop_m_s [m/s], wob_N [N]; columns
        not given follow the schedules."""
        n = int(n)
        if n < 0:
            raise InvalidInputError("run: n must be >= 0")
        out = out_array(out, n, COLUMNS, "run")
        in_ptr, in_cols = ffi.NULL, 0
        if inputs is not None:
            try:
                inputs = np.asarray(inputs, dtype=np.float64)
            except (TypeError, ValueError) as e:
                raise InvalidInputError(f"run: inputs must be numbers ({', '.join(INPUTS)}): {e}") from None
            if inputs.ndim != 2 or inputs.shape[0] != n or not 1 <= inputs.shape[1] <= lib.DRILLCPP_SIM_INPUTS:
                raise InvalidInputError(f"run: inputs must have shape ({n}, k), k <= {lib.DRILLCPP_SIM_INPUTS} "
                                        f"({', '.join(INPUTS)}), got {inputs.shape}")
            inputs = np.ascontiguousarray(inputs, dtype=np.float64)
            in_ptr, in_cols = as_double_ptr(inputs), inputs.shape[1]
        if n:
            self._call("run", n, in_ptr, in_cols, as_double_ptr(out), lib.DRILLCPP_SIM_COLUMNS)
        return out

    def samples_for(self, duration_s: float) -> int:
        """The number of samples (rows) in duration_s [s]."""
        d = float(duration_s)
        if not (d >= 0) or d == float("inf"):
            raise InvalidInputError(f"duration must be a finite number of seconds >= 0, got {duration_s}")
        return int(round(d / self.sample_s))

    def blocks(self, duration_s: float, block: int = BLOCK_ROWS, progress: Progress | None = None) -> Iterator[Table]:
        """Runs the case's schedules for duration_s [s], yielding (<= block, len(COLUMNS))
        Tables one after the other: memory stays bounded whatever the duration.
        The same buffer is reused: copy a block you want to keep."""
        n = self.samples_for(duration_s)
        buf = Table(np.empty((max(1, min(n, int(block))), lib.DRILLCPP_SIM_COLUMNS)), COLUMNS)
        for i in range(0, n, len(buf)):
            j = min(n, i + len(buf))
            out = self.run(j - i, out=buf[:j - i])
            if progress:
                progress(j, n)
            yield out

    def run_for(self, duration_s: float, progress: Progress | None = None) -> Table:
        """Runs the case's schedules for duration_s [s] into one Table of COLUMNS
        (progress(done, total) after each block). Refuses results over 2 GiB
        (ResourceError): use blocks() or the CLI."""
        n = self.samples_for(duration_s)
        check_array_size(n, lib.DRILLCPP_SIM_COLUMNS, f"simulate {duration_s} s at sample_s {self.sample_s:g}")
        out = Table(np.empty((n, lib.DRILLCPP_SIM_COLUMNS)), COLUMNS)
        chunk = max(1, min(n, int(round(1.0 / self.sample_s))))
        for i in range(0, n, chunk):
            j = min(n, i + chunk)
            self.run(j - i, out=out[i:j])
            if progress:
                progress(j, n)
        return out


def simulate(case: Case, duration_s: float | None = None, progress: Progress | None = None) -> Table:
    """Runs a case from rest for duration_s [s] (default: [numerics] duration_s);
    returns the (n, len(COLUMNS)) Table, one row per sample_s."""
    with Simulator(case) as sim:
        return sim.run_for(case.numerics.duration_s if duration_s is None else duration_s, progress)
