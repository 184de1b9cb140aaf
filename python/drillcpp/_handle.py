"""The C handles: a handle built from a case (Handle: the simulator, the
observer) or made without one (StandaloneHandle: the rig-state detector, the
operating-point fit), and the checked output buffer their runs write into."""
from __future__ import annotations

import warnings
from typing import Any, TypeVar

import numpy as np

from ._ffi import DrillcppWarning, InvalidInputError, StateError, as_double_ptr, check, constants, ffi, lib, lookup
from ._table import PROFILE_COLUMNS, Table

Out = TypeVar("Out", bound=np.ndarray)  # a caller's output buffer, returned as it was given


def out_array(out: np.ndarray | None, n: int, columns: list[str], what: str) -> np.ndarray:
    """A new (n, len(columns)) Table of `columns`, or the caller's `out` once
    checked, so that C never writes past a caller's buffer."""
    cols = len(columns)
    if out is None:
        return Table(np.empty((n, cols)), columns)
    if not isinstance(out, np.ndarray) or out.shape != (n, cols) or out.dtype != np.float64 \
            or not out.flags.c_contiguous or not out.flags.writeable:
        got = (f"shape {out.shape}, dtype {out.dtype}" if isinstance(out, np.ndarray) else type(out).__name__)
        raise InvalidInputError(f"{what}: out must be a writeable C-contiguous float64 array of shape ({n}, {cols}), "
                                f"got {got}")
    return out


class StandaloneHandle:
    """A C handle made without a case (`drillcpp_<kind>_create(&h)`: the
    rig-state detector, the operating-point fit): created here, destroyed by
    close(), by the context manager or by the garbage collector; `_call`
    raises with the handle's message."""

    _kind = ""
    _name = ""

    def __init__(self) -> None:
        p = ffi.new(f"drillcpp_{self._kind} **")
        check(getattr(lib, f"drillcpp_{self._kind}_create")(p), getattr(lib, f"drillcpp_{self._kind}_errmsg"), ffi.NULL)
        self._h = ffi.gc(p[0], getattr(lib, f"drillcpp_{self._kind}_destroy"))

    def _call(self, fn: str, *args: Any) -> None:
        """Calls drillcpp_<kind>_<fn>(handle, *args); a failure raises with the handle's message."""
        if self._h is None:
            raise StateError(f"{self._name} is closed")
        check(getattr(lib, f"drillcpp_{self._kind}_{fn}")(self._h, *args),
              getattr(lib, f"drillcpp_{self._kind}_errmsg"), self._h)

    def close(self) -> None:
        """Frees the C handle now (later calls raise StateError); closing twice is harmless."""
        if self._h is not None:
            ffi.release(self._h)
            self._h = None

    def __enter__(self):
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


class Handle(StandaloneHandle):
    """A C handle (`drillcpp_<kind>`) built from a case: created here (the
    create call takes the case's handle), destroyed by close(), by the context
    manager or by the garbage collector."""

    _kind = ""
    _name = ""

    def __init__(self, case: Any):
        self.case = case
        self._case_h = case.build_handle()  # kept alive: the handle was built from it
        p = ffi.new(f"drillcpp_{self._kind} **")
        check(getattr(lib, f"drillcpp_{self._kind}_create")(self._case_h, p), lib.drillcpp_case_errmsg, self._case_h)
        self._h = ffi.gc(p[0], getattr(lib, f"drillcpp_{self._kind}_destroy"))
        n = ffi.new("size_t *")
        self._call("nodes", n)
        #: Number of profile nodes (junction nodes appear twice).
        self.nodes = int(n[0])
        for line in ffi.string(getattr(lib, f"drillcpp_{self._kind}_warnings")(self._h)).decode().splitlines():
            warnings.warn(f"{self._name}: {line}", DrillcppWarning, stacklevel=3)

    def profile(self, name: str, out: np.ndarray | None = None) -> np.ndarray:
        """One profile over the nodes, SI: "x" [m from the top drive], "omega" [rad/s],
        "tau" [N m], "normal_force" [N/m], "tension" [N], "inclination" [rad],
        "md" [m] (or the unit-bearing names of PROFILE_COLUMNS: "omega_rad_s", ...).
        Written into `out` (a float64 array of `nodes` values) if given."""
        which = lookup({**PROFILES, **{c: i for i, c in enumerate(PROFILE_COLUMNS)}}, name, "profile")
        if out is None:
            out = np.empty(self.nodes)
        self._call("profile", which, as_double_ptr(out), out.size)
        return out

    def profiles(self) -> Table:
        """Every profile over the nodes: a (nodes, len(PROFILE_COLUMNS)) Table
        with columns x_m, omega_rad_s, tau_Nm, normal_force_N_m, tension_N,
        inclination_rad, md_m."""
        out = np.empty((len(PROFILE_COLUMNS), self.nodes))
        for row, which in zip(out, PROFILES.values()):  # both in the header's order
            self._call("profile", which, as_double_ptr(row), row.size)
        return Table(out.T.copy(), PROFILE_COLUMNS)


# Profile ids by short name: "x", "omega", "tau", "normal_force", "tension", "inclination", "md".
PROFILES = {name.lower(): v for name, v in constants("PROF").items()}
