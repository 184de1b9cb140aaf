"""The simulator handle: step, run batches into numpy arrays, read profiles."""
from __future__ import annotations

import numpy as np

from ._lib import DrillcppError, Handle, as_double_ptr, ffi, lib, out_array
from ._stream import BLOCK_ROWS, check_array_size
from .case import Case

COLUMNS = ["t_s", "omega_td_rad_s", "tau_motor_Nm", "tau_top_Nm", "omega_bit_rad_s", "tau_bit_Nm",
           "rop_m_s", "bit_depth_m", "on_bottom", "bit_angle_rad", "ssi", "hole_depth_m", "wob_N"]
assert len(COLUMNS) == lib.DRILLCPP_SIM_COLUMNS
INPUTS = ["command", "rop_m_s", "wob_N"]
INFO = {"dt": lib.DRILLCPP_INFO_DT, "steps_per_sample": lib.DRILLCPP_INFO_STEPS_PER_SAMPLE,
        "nodes": lib.DRILLCPP_INFO_NODES, "cells": lib.DRILLCPP_INFO_CELLS,
        "travel_time": lib.DRILLCPP_INFO_TRAVEL_TIME, "time": lib.DRILLCPP_INFO_TIME,
        "length": lib.DRILLCPP_INFO_LENGTH, "breakoff_torque": lib.DRILLCPP_INFO_BREAKOFF_TORQUE,
        "sliding_torque": lib.DRILLCPP_INFO_SLIDING_TORQUE, "twist": lib.DRILLCPP_INFO_TWIST,
        "sections": lib.DRILLCPP_INFO_SECTIONS}


class Simulator(Handle):
    """A running simulation of one case. Use as a context manager or call close()."""

    _kind, _name = "sim", "simulator"

    @property
    def sample_s(self) -> float:
        return self.info("dt") * self.info("steps_per_sample")

    def info(self, name: str) -> float:
        v = ffi.new("double *")
        self._call("info", INFO[name], v)
        return float(v[0])

    def reset(self) -> None:
        self._call("reset")

    def step(self) -> np.ndarray:
        out = np.empty(lib.DRILLCPP_SIM_COLUMNS)
        self._call("step", as_double_ptr(out), out.size)
        return out

    def run(self, n: int, inputs: np.ndarray | None = None, out: np.ndarray | None = None) -> np.ndarray:
        """Advances n samples; returns an (n, len(COLUMNS)) array (written in place into `out` if given).

        inputs: None (the case's schedules) or an (n, 3) float64 array of
        [command, rop_m_s, wob_N] per sample, command being the set point in
        rad/s (pi, speed) or the motor torque in N m (torque mode)."""
        n = int(n)
        if n < 0:
            raise DrillcppError("run: n must be >= 0")
        out = out_array(out, n, lib.DRILLCPP_SIM_COLUMNS, "run")
        in_ptr, in_cols = ffi.NULL, 0
        if inputs is not None:
            try:
                inputs = np.asarray(inputs, dtype=np.float64)
            except (TypeError, ValueError) as e:
                raise DrillcppError(f"run: inputs must be numbers (command, rop_m_s, wob_N): {e}") from None
            if inputs.ndim != 2 or inputs.shape[0] != n or not 1 <= inputs.shape[1] <= lib.DRILLCPP_SIM_INPUTS:
                raise DrillcppError(f"run: inputs must have shape ({n}, k), k <= {lib.DRILLCPP_SIM_INPUTS} "
                                    f"(command, rop_m_s, wob_N), got {inputs.shape}")
            inputs = np.ascontiguousarray(inputs, dtype=np.float64)
            in_ptr, in_cols = as_double_ptr(inputs), inputs.shape[1]
        if n:
            self._call("run", n, in_ptr, in_cols, as_double_ptr(out), lib.DRILLCPP_SIM_COLUMNS)
        return out

    def samples_for(self, duration_s: float) -> int:
        """The number of samples (rows) in duration_s."""
        d = float(duration_s)
        if not (d >= 0) or d == float("inf"):
            raise DrillcppError(f"duration must be a finite number of seconds >= 0, got {duration_s}")
        return int(round(d / self.sample_s))

    def blocks(self, duration_s: float, block: int = BLOCK_ROWS, progress=None):
        """Runs the case's schedules for duration_s, yielding (<= block, len(COLUMNS))
        arrays one after the other: memory stays bounded whatever the duration.
        The same buffer is reused: copy a block you want to keep."""
        n = self.samples_for(duration_s)
        buf = np.empty((max(1, min(n, int(block))), lib.DRILLCPP_SIM_COLUMNS))
        for i in range(0, n, len(buf)):
            j = min(n, i + len(buf))
            out = self.run(j - i, out=buf[:j - i])
            if progress:
                progress(j, n)
            yield out

    def run_for(self, duration_s: float, progress=None) -> np.ndarray:
        """Runs the case's schedules for duration_s into one array (progress(done, total)
        after each block). Refuses results over 2 GiB: use blocks() or the CLI."""
        n = self.samples_for(duration_s)
        check_array_size(n, lib.DRILLCPP_SIM_COLUMNS, f"simulate {duration_s} s at sample_s {self.sample_s:g}")
        out = np.empty((n, lib.DRILLCPP_SIM_COLUMNS))
        chunk = max(1, min(n, int(round(1.0 / self.sample_s))))
        for i in range(0, n, chunk):
            j = min(n, i + chunk)
            self.run(j - i, out=out[i:j])
            if progress:
                progress(j, n)
        return out


def simulate(case: Case, duration_s: float | None = None, progress=None) -> np.ndarray:
    """Runs a case from rest; returns the (n, len(COLUMNS)) output array."""
    with Simulator(case) as sim:
        return sim.run_for(case.numerics.duration_s if duration_s is None else duration_s, progress)
