"""LAS 2.0 logs (lasio), read whole after a check of the header's bounds."""
from __future__ import annotations

import logging
import re
import warnings
from collections.abc import Callable

import numpy as np

from .._ffi import InvalidInputError, MissingDependencyError
from .log import _bom_encoding, _check_whole_size


#: A LAS header (~Version, ~Well, ~Curve, ~Parameter) is refused past these bounds before lasio
#: reads it: lasio's time grows with the square of a line's length and of a section's items (a
#: 256 kB line took 3-9 s, 1 MB a minute; 13,000 parameters 200 s); at the bounds it is ~2 s.
MAX_LAS_HEADER_LINE = 1024
MAX_LAS_HEADER_ITEMS = 1000
#: The LAS versions lasio reads (VERS in ~Version).
LAS_VERSIONS = (1.2, 2.0, 3.0)


def _las_header_check(path: str, encoding: str) -> None:
    """Refuses, before lasio reads it, a LAS header that lasio would take minutes over
    (a line over MAX_LAS_HEADER_LINE characters, more than MAX_LAS_HEADER_ITEMS items)
    or a VERS that is no LAS version (lasio's message is "np.float64(7.0)")."""
    section, items, n, line_start = "", 0, 0, True
    with open(path, encoding=encoding, errors="replace", newline=None) as f:
        while True:
            chunk = f.readline(MAX_LAS_HEADER_LINE + 2)
            if not chunk:
                return
            n += line_start
            start, line_start = line_start, chunk.endswith("\n")
            s = chunk.strip()
            if start and s.startswith("~"):
                section = s[1:2].upper()
                if section == "A":
                    return  # the data: lasio reads it with numpy
                continue
            if section in ("", "O") or not s or s.startswith("#"):
                continue  # free text (~Other) is read fast whatever its length
            if not start or len(chunk.rstrip("\r\n")) > MAX_LAS_HEADER_LINE:
                raise InvalidInputError(f"log {path} line {n}: a LAS header line (~{section} section) of more "
                                        f"than {MAX_LAS_HEADER_LINE} characters: not a header item (MNEM.UNIT "
                                        f"VALUE : DESCRIPTION); is the file cut or joined?")
            items += 1
            if items > MAX_LAS_HEADER_ITEMS:
                raise InvalidInputError(f"log {path} line {n}: more than {MAX_LAS_HEADER_ITEMS} LAS header items "
                                        f"(~Version, ~Well, ~Curve, ~Parameter lines): not a LAS header drillcpp "
                                        f"reads (is ~A missing?)")
            m = re.match(r"\s*VERS\s*\.\S*\s+(.*?)\s*:", chunk) if section == "V" else None
            if m and m.group(1):
                try:
                    ok = float(m.group(1)) in LAS_VERSIONS
                except ValueError:
                    ok = False
                if not ok:
                    raise InvalidInputError(f"log {path} line {n}: LAS version VERS = {m.group(1)[:20]} is not one "
                                            f"drillcpp reads: LAS " + ", ".join(f"{v:.1f}" for v in LAS_VERSIONS),
                                            field="VERS")


def _las(path: str):
    """lasio's reading of a LAS file (its log messages silenced: errors are ours)."""
    _check_whole_size(path, "LAS")
    with open(path, "rb") as f:
        encoding = _bom_encoding(f.read(4))
    _las_header_check(path, encoding or "utf-8-sig")
    try:
        import lasio
    except ImportError:
        raise MissingDependencyError("reading LAS needs lasio: pip install lasio") from None
    log = logging.getLogger("lasio")
    level = log.level
    log.setLevel(logging.CRITICAL)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return lasio.read(path, ignore_header_errors=False, **({"encoding": encoding} if encoding else {}))
    except Exception as e:  # lasio raises many kinds (KeyError, ValueError, LASHeaderError, ...)
        msg = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise InvalidInputError(f"log {path} is not a LAS 2.0 file lasio can read: {msg}") from None
    finally:
        log.setLevel(level)


def _las_columns(path: str) -> tuple[list[str], list[list[tuple[str | None, str]]], list, Callable[[], list[int] | None], tuple]:
    las = _las(path)
    names = [c.mnemonic for c in las.curves]
    repeated = [m.group(1) for m in map(re.compile(r"^(.*):\d+$").match, names) if m]  # lasio's RPM:1, RPM:2
    if repeated:
        raise InvalidInputError(f"log {path}: the ~Curve section names {repeated[0]} more than once")
    units = [[(c.unit or None, "the ~Curve section")] for c in las.curves]
    columns = [np.asarray(c.data) for c in las.curves]
    columns = [c.astype(str) if c.dtype.kind not in "fiu" else c.astype(np.float64) for c in columns]
    null = getattr(las.well.get("NULL", None), "value", None)
    wrapped = str(getattr(las.version.get("WRAP", None), "value", "NO")).strip().upper() == "YES"

    def lines():
        if wrapped:
            return None
        out, in_data = [], False
        with open(path, "rb") as f:
            encoding = _bom_encoding(f.read(4)) or "utf-8"
        with open(path, encoding=encoding, errors="replace") as f:
            for n, line in enumerate(f, 1):
                s = line.strip()
                if s.startswith("~"):
                    in_data = s[:2].upper() == "~A"
                elif in_data and s and not s.startswith("#"):
                    out.append(n)
        return out
    return names, units, columns, lines, (str(null),) if null not in (None, "") else ()
