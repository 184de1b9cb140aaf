"""The adaptive observer and self-tuning supervisor over the C library:
measurement rows (MEAS_COLUMNS) in, estimate rows (a drillcpp.Table of
EST_COLUMNS, SI units in the names) out."""
from __future__ import annotations

from typing import Any, overload

import numpy as np

from ._ffi import InvalidInputError, as_double_ptr, constants, ffi, lib, lookup
from ._handle import Handle, Out, out_array
from ._table import EST_COLUMNS, MEAS_COLUMNS, Table
from .operating_points import read_formations, read_points

assert len(MEAS_COLUMNS) == lib.DRILLCPP_MEAS_COLUMNS and len(EST_COLUMNS) == lib.DRILLCPP_EST_COLUMNS
#: Names of the health column's values (DRILLCPP_HEALTH_*), by value.
HEALTH = [name.lower() for name in constants("HEALTH")]
#: DRILLCPP_FLAG_* bits of the "flags" column and event codes, by name.
FLAGS = {name.lower(): bit for name, bit in constants("FLAG").items()}
#: A flag of the log readers, not of the core: the row's time is the row before's
#: (a clock that stopped, or stamps without a time of day); its health is degraded.
FLAG_CLOCK_STALLED = 1 << 30
assert FLAG_CLOCK_STALLED not in FLAGS.values()
FLAGS["clock_stalled"] = FLAG_CLOCK_STALLED
#: Names of the phase column's values (DRILLCPP_PHASE_*, paper section III.B), by value.
PHASES = ["idle", "off-bottom tuning", "axial motion", "on-bottom settling", "on-bottom tuning"]
assert len(PHASES) == len(constants("PHASE"))
#: Parameter groups of Observer.freeze.
GROUPS = {name.lower().replace("_", "-"): v for name, v in constants("GROUP").items()}


def flag_names(flags: float) -> list[str]:
    """The names of the DRILLCPP_FLAG_* bits (and clock_stalled) set in a row's flags value (FLAGS)."""
    f = int(flags)
    return [name for name, bit in FLAGS.items() if f & bit]


class Observer(Handle):
    """Estimates downhole speed and torque, side friction and bit-rock
    parameters from surface measurements, one sample (update) or a whole
    array (run) at a time; rows come back as Tables of EST_COLUMNS. Use as a
    context manager or call close()."""

    _kind, _name = "obs", "observer"

    def reset(self) -> None:
        """Back to rest with the initial estimates; freezes are kept."""
        self._call("reset")

    def update(self, t: float, omega_td: float, torque: float, rop: float = np.nan, bit_depth: float = np.nan,
               hole_depth: float = np.nan, wob: float = np.nan, on_bottom: float = np.nan) -> Table:
        """One measurement in, one estimate row out (a one-dimensional Table of
        EST_COLUMNS: ``row["omega_bit_rad_s"]``).

        t [s], omega_td top-drive speed [rad/s], torque [N m] (surface or motor
        torque, by the case's [observer] input), rop block velocity [m/s, down
        positive], bit_depth and hole_depth [m MD], wob weight on bit [N],
        on_bottom (0/1); NaN = not provided (NaN speed or torque: a dropout).

        A live feed's call (drillcpp_obs_update): it steps the string near the
        top and the bit, which is all the estimate needs, and leaves the rest
        for `prepare()` (or this call's successor). Rows are identical to
        `run`'s to the bit."""
        row = np.array([t, omega_td, torque, rop, bit_depth, hole_depth, wob, on_bottom], dtype=float)
        out = out_array(None, 1, EST_COLUMNS, "observer update")
        self._call("update", as_double_ptr(row), lib.DRILLCPP_MEAS_COLUMNS, as_double_ptr(out), lib.DRILLCPP_EST_COLUMNS)
        return out[0]

    def prepare(self) -> None:
        """Does now the work the last `update` left (the rest of the string
        brought to its time), so that the next `update` is quick; optional."""
        self._call("prepare")

    @overload
    def run(self, meas: np.ndarray, out: None = None) -> Table: ...
    @overload
    def run(self, meas: np.ndarray, out: Out) -> Out: ...

    def run(self, meas: np.ndarray, out: np.ndarray | None = None) -> np.ndarray:
        """meas: (n, k) float64 rows of the first k MEAS_COLUMNS, 3 <= k <= 8 (t_s [s],
        omega_td_rad_s [rad/s], torque_Nm [N m], rop_m_s [m/s], bit_depth_m [m],
        hole_depth_m [m], wob_N [N], on_bottom; NaN or a missing column = not
        provided). Returns the (n, len(EST_COLUMNS)) Table of estimates, or `out`
        itself, written in place, when given (a writeable C-contiguous float64
        (n, 18) array; a Table of EST_COLUMNS to keep the names). A bad time (not
        finite, backwards, a jump beyond [observer] max_gap_s) raises
        InvalidInputError and changes nothing."""
        try:
            meas = np.ascontiguousarray(meas, dtype=np.float64)
        except (TypeError, ValueError) as e:
            raise InvalidInputError(f"observer: measurements must be numbers: {e}") from None
        if meas.ndim != 2 or not 3 <= meas.shape[1] <= lib.DRILLCPP_MEAS_COLUMNS:
            raise InvalidInputError(f"observer: measurements must have shape (n, k), 3 <= k <= "
                                    f"{lib.DRILLCPP_MEAS_COLUMNS} ({', '.join(MEAS_COLUMNS)}), got {meas.shape}")
        n = meas.shape[0]
        out = out_array(out, n, EST_COLUMNS, "observer run")
        if n:
            self._call("run", n, as_double_ptr(meas), meas.shape[1], as_double_ptr(out), lib.DRILLCPP_EST_COLUMNS)
        return out

    def freeze(self, group: str, frozen: bool = True) -> None:
        """Freezes (or, frozen=False, releases) a parameter group: "side-friction"
        (mu_static, mu_kinetic) or "bit" (a1 [N], a2 [N m])."""
        self._call("freeze", lookup(GROUPS, group, "freeze: group"), int(bool(frozen)))

    def save(self) -> bytes:
        """A checkpoint of the observer's whole state (drillcpp_obs_save): bytes
        to keep across a restart. `load` continues from it, bit-identically."""
        n = ffi.new("size_t *")
        self._call("save", ffi.NULL, 0, n)
        buf = ffi.new("unsigned char[]", n[0])
        self._call("save", buf, n[0], n)
        return bytes(ffi.buffer(buf, n[0]))

    def _info(self, which: int) -> float:
        v = ffi.new("double *")
        self._call("info", which, v)
        return v[0]

    @property
    def last_time(self) -> float:
        """Time [s] of the last accepted sample (NaN before the first)."""
        return self._info(lib.DRILLCPP_OBS_INFO_LAST_TIME)

    @property
    def bit_depth(self) -> float:
        """MD [m] where the observer's string has its bit: the case's, or set_bit_depth's."""
        return self._info(lib.DRILLCPP_OBS_INFO_BIT_DEPTH)

    @property
    def string_length(self) -> float:
        """Length [m] of the observer's string now."""
        return self._info(lib.DRILLCPP_OBS_INFO_STRING_LENGTH)

    def set_bit_depth(self, bit_depth: float) -> None:
        """The string follows the depth (drillcpp_obs_set_bit_depth): the
        observer's string rebuilt with its bit at `bit_depth` m MD, the top
        section lengthened or shortened by as much; the estimates, phase,
        operating points, formations, health and clock carry over, the
        string's state starts afresh. Call it while the string is at rest (in
        slips, at a connection); it allocates (docs/OBSERVER.md "The string
        follows the depth")."""
        self._call("set_bit_depth", float(bit_depth))

    def string_torque(self, wob: float = 0.0) -> float:
        """The string's side-friction torque per unit friction coefficient [N m]
        at a WOB [N]: every element sliding, the normal force of the case's
        model at that WOB (drillcpp_obs_string_torque). mu_k times this is the
        string's share of the surface torque while drilling."""
        v = ffi.new("double *")
        self._call("string_torque", float(wob), v)
        return v[0]

    def split_points(self) -> Table:
        """The observer's own operating points (observer.split = fit): its
        steady windows on bottom, oldest first (the newest 256), as
        OperatingPointFit.points() gives them; none with split = gradient."""
        return read_points(self._call, "split_point")

    def formations(self) -> list[dict[str, Any]]:
        """The formations the observer's own operating-point fit found, oldest
        first, each as OperatingPointFit.result() gives it (its top, a1, a2,
        eps with their intervals; docs/OPERATING_POINTS.md "Formation boundaries")."""
        return read_formations(self._call, "split_formation")

    def load(self, checkpoint: bytes) -> None:
        """Restores a checkpoint from `save` of an observer of the same case and
        settings (another case or library version raises, leaving this one as it was)."""
        data = bytes(checkpoint)
        self._call("load", ffi.from_buffer(data), len(data))

    def set_state(self, omega: np.ndarray, tau: np.ndarray) -> None:
        """Sets the estimated state: speed omega [rad/s] and torque tau [N m] at every node (`nodes` values each)."""
        om = np.ascontiguousarray(omega, dtype=np.float64)
        ta = np.ascontiguousarray(tau, dtype=np.float64)
        if om.shape != (self.nodes,) or ta.shape != (self.nodes,):
            raise InvalidInputError(f"set_state: omega and tau need {self.nodes} values")
        self._call("set_state", as_double_ptr(om), as_double_ptr(ta), self.nodes)

    def events(self) -> list[tuple[float, str, str]]:
        """(time [s], flag name, description) of every event kept (the last 256)."""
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
        """(time [s], phase name) of every phase change kept (the last 256)."""
        n = ffi.new("size_t *")
        self._call("phase_count", n)
        t, ph = ffi.new("double *"), ffi.new("int *")
        out = []
        for i in range(max(0, n[0] - 256), n[0]):
            self._call("phase_change", i, t, ph)
            out.append((t[0], PHASES[ph[0]]))
        return out
