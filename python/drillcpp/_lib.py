"""Loads libdrillcpp with cffi in ABI mode.

The cdef is the text between the CDEF markers of the installed header
``drillcpp.h``, so the Python declarations cannot drift from the C ones.
"""
from __future__ import annotations

import os
import re
from importlib import resources

import cffi


class DrillcppError(Exception):
    """An error reported by the drillcpp C library (status code and message)."""

    def __init__(self, message: str, status: int = 1):
        super().__init__(message)
        self.status = status


def _package_file(name: str) -> str:
    return str(resources.files("drillcpp").joinpath(name))


def header_text() -> str:
    with open(os.environ.get("DRILLCPP_HEADER", _package_file("drillcpp.h")), encoding="utf-8") as f:
        return f.read()


def cdef_text(header: str) -> str:
    m = re.search(r"/\* CDEF BEGIN \*/(.*)/\* CDEF END \*/", header, re.S)
    if not m:
        raise DrillcppError("drillcpp.h has no CDEF section")
    return m.group(1).replace("DRILLCPP_API ", "")


ffi = cffi.FFI()
ffi.cdef(cdef_text(header_text()))
lib = ffi.dlopen(os.environ.get("DRILLCPP_LIBRARY", _package_file("libdrillcpp.so")))

if lib.drillcpp_version_number() != lib.DRILLCPP_VERSION_NUMBER:
    raise ImportError(
        f"drillcpp: library version {lib.drillcpp_version_number()} does not match "
        f"header version {lib.DRILLCPP_VERSION_NUMBER}")


def check(status: int, errmsg, handle) -> None:
    """Turns a non-zero status into DrillcppError carrying the handle's message."""
    if status != lib.DRILLCPP_OK:
        msg = ffi.string(errmsg(handle)).decode() if handle != ffi.NULL else ""
        kind = ffi.string(lib.drillcpp_status_string(status)).decode()
        raise DrillcppError(msg or kind, status)


def as_double_ptr(arr):
    """Pointer to a C-contiguous float64 numpy array, without a copy."""
    if arr.dtype.char != "d" or not arr.flags.c_contiguous:
        raise DrillcppError("internal: array must be C-contiguous float64")
    return ffi.cast("double *", ffi.from_buffer(arr))


class Handle:
    """A C handle (`drillcpp_<kind>`) built from a case: created here, destroyed by
    close(), by the context manager or by the garbage collector."""

    _kind = ""
    _name = ""

    def __init__(self, case):
        self.case = case
        self._case_h = case.build_handle()  # kept alive: the handle was built from it
        p = ffi.new(f"drillcpp_{self._kind} **")
        check(getattr(lib, f"drillcpp_{self._kind}_create")(self._case_h, p), lib.drillcpp_case_errmsg, self._case_h)
        self._h = ffi.gc(p[0], getattr(lib, f"drillcpp_{self._kind}_destroy"))
        n = ffi.new("size_t *")
        self._call("nodes", n)
        self.nodes = int(n[0])

    def _call(self, fn: str, *args) -> None:
        """Calls drillcpp_<kind>_<fn>(handle, *args); a failure raises with the handle's message."""
        if self._h is None:
            raise DrillcppError(f"{self._name} is closed")
        check(getattr(lib, f"drillcpp_{self._kind}_{fn}")(self._h, *args),
              getattr(lib, f"drillcpp_{self._kind}_errmsg"), self._h)

    def close(self) -> None:
        if self._h is not None:
            ffi.release(self._h)  # runs the destroy function now
            self._h = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def profile(self, name: str, out=None):
        """One profile over the nodes (x, omega, tau, normal_force, tension, inclination, md)."""
        import numpy as np
        if out is None:
            out = np.empty(self.nodes)
        self._call("profile", PROFILES[name], as_double_ptr(out), out.size)
        return out


PROFILES = {"x": lib.DRILLCPP_PROF_X, "omega": lib.DRILLCPP_PROF_OMEGA, "tau": lib.DRILLCPP_PROF_TAU,
            "normal_force": lib.DRILLCPP_PROF_NORMAL_FORCE, "tension": lib.DRILLCPP_PROF_TENSION,
            "inclination": lib.DRILLCPP_PROF_INCLINATION, "md": lib.DRILLCPP_PROF_MD}
