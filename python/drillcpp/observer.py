"""The adaptive observer and self-tuning supervisor over the C library."""
from __future__ import annotations

import numpy as np

from ._lib import DrillcppError, Handle, as_double_ptr, ffi, lib, out_array

MEAS_COLUMNS = ["t_s", "omega_td_rad_s", "torque_Nm", "rop_m_s", "bit_depth_m", "hole_depth_m", "wob_N", "on_bottom"]
EST_COLUMNS = ["t_s", "omega_td_est_rad_s", "omega_bit_rad_s", "tau_bit_Nm", "bit_angle_rad", "mu_static",
               "mu_kinetic", "a1_N", "a2_Nm", "phase", "error_rad_s", "valid", "a1_excited", "on_bottom",
               "tau_top_est_Nm", "health", "flags", "mu_excited"]
assert len(MEAS_COLUMNS) == lib.DRILLCPP_MEAS_COLUMNS and len(EST_COLUMNS) == lib.DRILLCPP_EST_COLUMNS
HEALTH = ["ok", "degraded", "lost"]
# DRILLCPP_FLAG_* bits of the "flags" column and event codes, by name.
FLAGS = {name[len("DRILLCPP_FLAG_"):].lower(): getattr(lib, name) for name in dir(lib) if name.startswith("DRILLCPP_FLAG_")}


def flag_names(flags: float) -> list[str]:
    """The names of the DRILLCPP_FLAG_* bits set in a row's flags value."""
    f = int(flags)
    return [name for name, bit in sorted(FLAGS.items(), key=lambda kv: kv[1]) if f & bit]
PHASES = ["idle", "off-bottom tuning", "axial motion", "on-bottom settling", "on-bottom tuning"]
GROUPS = {"side-friction": lib.DRILLCPP_GROUP_SIDE_FRICTION, "bit": lib.DRILLCPP_GROUP_BIT}


class Observer(Handle):
    """Estimates downhole speed and torque, side friction and bit-rock
    parameters from surface measurements, one sample (update) or a whole
    array (run) at a time. Use as a context manager or call close()."""

    _kind, _name = "obs", "observer"

    def reset(self):
        self._call("reset")

    def update(self, t, omega_td, torque, rop=np.nan, bit_depth=np.nan, hole_depth=np.nan, wob=np.nan,
               on_bottom=np.nan) -> np.ndarray:
        row = np.array([[t, omega_td, torque, rop, bit_depth, hole_depth, wob, on_bottom]], dtype=float)
        return self.run(row)[0]

    def run(self, meas: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """meas: (n, k) float64 rows of the first k MEAS_COLUMNS, 3 <= k <= 8 (NaN or a
        missing column = not provided). Returns (n, len(EST_COLUMNS)) rows of EST_COLUMNS."""
        try:
            meas = np.ascontiguousarray(meas, dtype=np.float64)
        except (TypeError, ValueError) as e:
            raise DrillcppError(f"observer: measurements must be numbers: {e}") from None
        if meas.ndim != 2 or not 3 <= meas.shape[1] <= lib.DRILLCPP_MEAS_COLUMNS:
            raise DrillcppError(f"observer: measurements must have shape (n, k), 3 <= k <= "
                                f"{lib.DRILLCPP_MEAS_COLUMNS} ({', '.join(MEAS_COLUMNS)}), got {meas.shape}")
        n = meas.shape[0]
        out = out_array(out, n, lib.DRILLCPP_EST_COLUMNS, "observer run")
        if n:
            self._call("run", n, as_double_ptr(meas), meas.shape[1], as_double_ptr(out), lib.DRILLCPP_EST_COLUMNS)
        return out

    def freeze(self, group: str, frozen: bool = True) -> None:
        if group not in GROUPS:
            raise DrillcppError(f"freeze: group must be one of {', '.join(GROUPS)}")
        self._call("freeze", GROUPS[group], int(bool(frozen)))

    def set_state(self, omega: np.ndarray, tau: np.ndarray) -> None:
        om = np.ascontiguousarray(omega, dtype=np.float64)
        ta = np.ascontiguousarray(tau, dtype=np.float64)
        if om.shape != (self.nodes,) or ta.shape != (self.nodes,):
            raise DrillcppError(f"set_state: omega and tau need {self.nodes} values")
        self._call("set_state", as_double_ptr(om), as_double_ptr(ta), self.nodes)

    def events(self) -> list[tuple[float, str, str]]:
        """(time, flag name, description) of every event kept (the last 256)."""
        n = ffi.new("size_t *")
        self._call("event_count", n)
        t, code = ffi.new("double *"), ffi.new("int *")
        names = {bit: name for name, bit in FLAGS.items()}
        out = []
        for i in range(max(0, n[0] - 256), n[0]):
            self._call("event", i, t, code)
            out.append((t[0], names.get(code[0], str(code[0])), ffi.string(lib.drillcpp_event_string(code[0])).decode()))
        return out

    def phase_log(self) -> list[tuple[float, str]]:
        n = ffi.new("size_t *")
        self._call("phase_count", n)
        t, ph = ffi.new("double *"), ffi.new("int *")
        out = []
        for i in range(max(0, n[0] - 256), n[0]):
            self._call("phase_change", i, t, ph)
            out.append((t[0], PHASES[ph[0]]))
        return out
