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
