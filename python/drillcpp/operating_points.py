"""The bit-rock law from operating points (docs/OPERATING_POINTS.md), over the
C core's drillcpp_opfit: tau_b = a2 + a1 V / omega fitted on the means of
steady on-bottom windows across the ROP, RPM and WOB levels of a log, for
data at any rate (0.2 Hz to 100 Hz), with 90 % intervals, or "not
identifiable" and why. Independent of the observer: give it torque on bit
from any source (the observer's estimate, a downhole tool, a simulation)."""
from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ._ffi import InvalidInputError, as_double_ptr, constants, ffi, lib
from ._handle import StandaloneHandle
from ._table import Table

#: Settings by name (DRILLCPP_OP_P_*): window, steady_rel, wob_drift_rel,
#: level_rel, min_levels, min_span, depth_span, bit_radius, confidence, torque_cv_max,
#: change_rel, change_points.
SETTINGS = {k.lower(): v for k, v in constants("OP_P").items() if k != "COUNT"}
#: Result keys, SI units in the names (DRILLCPP_OP_OUT_*).
RESULT_KEYS = ["status", "points", "levels", "span", "a1_N", "a1_N_lo", "a1_N_hi", "a2_Nm", "a2_Nm_lo", "a2_Nm_hi",
               "eps_Pa", "eps_Pa_lo", "eps_Pa_hi", "formation", "top_m", "top_m_lo", "top_m_hi"]
#: Fit statuses by name (DRILLCPP_OP_OK, ..._NO_POINTS, ..._ONE_LEVEL, ..._NARROW_SPAN, ..._UNPHYSICAL,
#: ..._STICK_SLIP).
STATUS = {name: getattr(lib, f"DRILLCPP_OP_{name.upper()}") for name in
          ("ok", "no_points", "one_level", "narrow_span", "unphysical", "stick_slip")}
#: Columns of `points()` (DRILLCPP_OP_PT_*).
POINT_COLUMNS = ["v_over_omega_m_rad", "tau_bit_Nm", "depth_m", "wob_N", "t_s", "depth_first_m", "depth_last_m", "departure",
                 "outlier"]
assert len(RESULT_KEYS) == lib.DRILLCPP_OP_OUT_COLUMNS and len(POINT_COLUMNS) == lib.DRILLCPP_OP_PT_COLUMNS


def status_text(status: int) -> str:
    """A fit status (DRILLCPP_OP_*: the fit's "status", the observer's "split" column) in words."""
    return ffi.string(lib.drillcpp_opfit_status_text(int(status))).decode()


def torque_on_bit(observer: Any, surface_torque: ArrayLike, wob: ArrayLike, mu_k: float) -> np.ndarray:
    """Torque on bit [N m] from the surface torque [N m] alone: the surface
    torque less the string's sliding friction mu_k * int r_o F_N(WOB) dx at
    each sample's WOB [N] (Observer.string_torque: the case's string, survey
    and normal-force model). The WOB matters: on the paper's string a
    drilling WOB of 100 kN lowers the string's torque by 1.5 kN m against
    off bottom (less tension in the build section), which an off-bottom
    torque subtracted as it is would put on the bit."""
    tau = np.asarray(surface_torque, dtype=float)
    w = np.broadcast_to(np.asarray(wob, dtype=float), tau.shape)
    per_mu = np.array([observer.string_torque(float(x)) if np.isfinite(x) else np.nan for x in w.ravel()])
    return tau - mu_k * per_mu.reshape(tau.shape)


def off_bottom_mu(observer: Any, off_bottom_torque: float, wob: float = 0.0) -> float:
    """The kinetic side-friction coefficient from a steady off-bottom surface
    torque [N m] (the string turning, not drilling, hanging with `wob` N on
    nothing: 0): mu_k = torque / int r_o F_N dx."""
    return float(off_bottom_torque) / observer.string_torque(wob)


def read_points(call: Callable[..., None], name: str) -> Table:
    """The windows of an operating-point accumulator through `call` (a
    handle's _call) of `<name>_count` and `<name>`: a Table of POINT_COLUMNS."""
    n = ffi.new("size_t *")
    call(name + "_count", n)
    out = np.empty((int(n[0]), lib.DRILLCPP_OP_PT_COLUMNS))
    for i in range(out.shape[0]):
        row = out[i]
        call(name, i, ffi.cast("double *", ffi.from_buffer(row)), row.size)
    return Table(out, POINT_COLUMNS)


def read_formations(call: Callable[..., None], name: str) -> list[dict[str, Any]]:
    """The formations of an operating-point accumulator through `call` of
    `<name>_count` and `<name>`, oldest first, each as result() gives it."""
    n = ffi.new("size_t *")
    call(name + "_count", n)
    found = []
    for i in range(int(n[0])):
        out = np.empty(lib.DRILLCPP_OP_OUT_COLUMNS)
        call(name, i, as_double_ptr(out), out.size)
        found.append(_result(out))
    return found


def _result(out: np.ndarray) -> dict[str, Any]:
    r: dict[str, Any] = dict(zip(RESULT_KEYS, (float(v) for v in out)))
    for key in ("status", "points", "levels", "formation"):
        r[key] = int(r[key])
    r["identifiable"] = r["status"] == lib.DRILLCPP_OP_OK
    r["reason"] = status_text(r["status"])
    return r


class OperatingPointFit(StandaloneHandle):
    """Feed samples with `add` (arrays or scalars: time [s], block velocity
    [m/s], speed [rad/s], torque on bit [N m], on bottom (0/1, None: all on
    bottom), bit depth [m], WOB [N]; None = not logged); read the fit with
    `result()`. Settings by name, e.g. ``OperatingPointFit(window=20,
    bit_radius=0.108)``."""

    _kind, _name = "opfit", "operating-point fit"

    def __init__(self, **settings: float):
        super().__init__()
        for name, value in settings.items():
            self.set(name, value)

    def set(self, name: str, value: float) -> None:
        """One setting (SETTINGS); resets the fit."""
        if name not in SETTINGS:
            raise InvalidInputError(f"operating points: unknown setting {name!r} (accepted: {', '.join(SETTINGS)})")
        self._call("set", SETTINGS[name], float(value))

    def get(self, name: str) -> float:
        """The value of one setting (SETTINGS)."""
        if name not in SETTINGS:
            raise InvalidInputError(f"operating points: unknown setting {name!r} (accepted: {', '.join(SETTINGS)})")
        v = ffi.new("double *")
        self._call("get", SETTINGS[name], v)
        return v[0]

    def add(self, t: ArrayLike, rop: ArrayLike, omega: ArrayLike, tau_bit: ArrayLike, on_bottom: ArrayLike | None = None,
            depth: ArrayLike | None = None, wob: ArrayLike | None = None) -> None:
        """Samples in order of time (every time is checked first: a batch whose
        times do not increase changes nothing)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        n = t.size

        def col(v, name):
            if v is None:
                return np.full(n, np.nan)
            a = np.broadcast_to(np.atleast_1d(np.asarray(v, dtype=float)), (n,)) if np.ndim(v) == 0 or np.size(v) == 1 \
                else np.asarray(v, dtype=float)
            if a.shape != (n,):
                raise InvalidInputError(f"operating points: {name} has {a.size} values for {n} times")
            return a

        rows = np.ascontiguousarray(np.column_stack([t, col(rop, "rop"), col(omega, "omega"), col(tau_bit, "tau_bit"),
                                                     col(on_bottom, "on_bottom"), col(depth, "depth"),
                                                     col(wob, "wob")]))
        if n:
            self._call("run", n, as_double_ptr(rows), lib.DRILLCPP_OP_IN_COLUMNS)

    def result(self) -> dict[str, Any]:
        """The fit now, of the current formation: RESULT_KEYS (NaN intervals
        where none can be given), plus "identifiable" (bool) and "reason"
        (the status in words)."""
        out = np.empty(lib.DRILLCPP_OP_OUT_COLUMNS)
        self._call("result", as_double_ptr(out), out.size)
        return _result(out)

    def formations(self) -> list[dict[str, Any]]:
        """Every formation found and kept (the newest 32), oldest first: the
        fit of each over its own points (as result(); the last is result())
        with its top [m] (NaN for the first) between top_m_lo and top_m_hi
        (docs/OPERATING_POINTS.md "Formation boundaries")."""
        return read_formations(self._call, "formation")

    def points(self) -> Table:
        """The steady windows kept (the newest 256), oldest first: a Table of POINT_COLUMNS."""
        return read_points(self._call, "point")

    def reset(self) -> None:
        """Forgets every window and point; the settings stay."""
        self._call("reset")

