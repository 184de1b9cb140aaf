"""The simulator handle: step, run batches into numpy arrays, read profiles."""
from __future__ import annotations

import numpy as np

from ._lib import DrillcppError, Handle, as_double_ptr, ffi, lib, out_array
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
            inputs = np.asarray(inputs)
            if inputs.ndim != 2 or inputs.shape[0] != n or not 1 <= inputs.shape[1] <= lib.DRILLCPP_SIM_INPUTS:
                raise DrillcppError(f"run: inputs must have shape ({n}, k), k <= {lib.DRILLCPP_SIM_INPUTS} "
                                    f"(command, rop_m_s, wob_N), got {inputs.shape}")
            inputs = np.ascontiguousarray(inputs, dtype=np.float64)
            in_ptr, in_cols = as_double_ptr(inputs), inputs.shape[1]
        if n:
            self._call("run", n, in_ptr, in_cols, as_double_ptr(out), lib.DRILLCPP_SIM_COLUMNS)
        return out

    def run_for(self, duration_s: float, progress=None) -> np.ndarray:
        """Runs the case's schedules for duration_s, in chunks (progress(done, total) after each)."""
        n = int(round(duration_s / self.sample_s))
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
