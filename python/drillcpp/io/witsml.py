"""WITSML 1.4.1 ``log`` objects (defusedxml), parsed as they stream."""
from __future__ import annotations

import re
from collections.abc import Callable
from typing import Any

import numpy as np

from .._ffi import InvalidInputError, MissingDependencyError
from .log import _check_whole_size


_DATA_TAG = re.compile(rb"<(?:[\w.-]+:)?data[\s>]")


#: WITSML <data> rows parsed per chunk (their text is held until then).
_WITSML_CHUNK = 2000


def _witsml_columns(path: str) -> tuple[list[str], list[list[tuple[str | None, str]]], list, Callable[[], list[int]], tuple]:
    """The first <log> of a WITSML file, parsed as it streams (defusedxml iterparse):
    each <data> row is dropped once read and every chunk of rows becomes float
    columns (text kept only for a column of stamps or null words), so the memory
    is about that of the numbers (a 52 MB file needed 450 MB read as a tree)."""
    _check_whole_size(path, "WITSML")
    try:
        from defusedxml import DefusedXmlException
        from defusedxml import ElementTree as ET
    except ImportError:
        raise MissingDependencyError("reading WITSML needs defusedxml: pip install defusedxml") from None

    def tag(e):
        return e.tag.rsplit("}", 1)[-1] if isinstance(e.tag, str) else ""

    def text(e):
        return (e.text or "").strip()

    lg: dict[str, str] = {}            # the log's dataDelimiter, nullValue (first of each)
    data_el: dict[str, str] = {}       # the first logData's mnemonicList, unitList
    info: list[dict[str, str]] = []    # each logCurveInfo's mnemonic, unit, nullValue
    parts: list[list] = []             # per column: chunks (float arrays, or lists of cells)
    chunk: list[str] = []
    head: dict[str, Any] = {}          # names and delimiter, fixed by the first chunk of rows
    nrows = 0

    def header() -> tuple[list[str], str]:
        mnemonics = data_el.get("mnemonicList")
        names = ([m.strip() for m in mnemonics.split(",")] if mnemonics
                 else [c.get("mnemonic", "") for c in info])
        return names, lg.get("dataDelimiter") or ","

    def flush() -> None:
        nonlocal nrows
        if not chunk:
            return
        if not head:
            head["names"], head["delim"] = header()
            parts.extend([] for _ in head["names"])
        names, delim = head["names"], head["delim"]
        split = [[c.strip() for c in r.split(delim)] for r in chunk]
        for k, r in enumerate(split):
            if len(r) != len(names):
                lines = _witsml_lines(path)
                where = f"line {lines[nrows + k]}" if nrows + k < len(lines) else f"data row {nrows + k + 1}"
                raise InvalidInputError(f"log {path} {where}: {len(r)} values but the log names {len(names)} "
                                        f"curves")
        for i in range(len(names)):
            cells = [r[i] for r in split]
            try:
                parts[i].append(np.array(cells, dtype=np.float64))
            except ValueError:
                parts[i].append(cells)
        nrows += len(chunk)
        chunk.clear()

    stack: list[str] = []
    log_depth = None    # the depth of the first <log>
    in_data = None      # the first logData of that log, while it is open
    seen_data = done = False
    root = ""
    try:
        for event, e in ET.iterparse(path, events=("start", "end"), forbid_dtd=True):
            if event == "start":
                root = root or tag(e)
                stack.append(tag(e))
                if log_depth is None and stack[-1] == "log":
                    log_depth = len(stack)
                elif (not done and log_depth is not None and len(stack) == log_depth + 1 and stack[-1] == "logData"
                      and not seen_data):
                    in_data, seen_data = e, True
                continue
            t, depth = tag(e), len(stack)
            stack.pop()
            if done or log_depth is None or depth <= log_depth:
                if depth == log_depth and t == "log":
                    done = True
                    flush()
                if done:
                    e.clear()
                continue
            parent = stack[-1] if stack else ""
            if depth == log_depth + 1 and t in ("dataDelimiter", "nullValue"):
                lg.setdefault(t, text(e))
            elif depth == log_depth + 1 and t == "logCurveInfo":
                c: dict[str, str] = {}
                for x in e:
                    c.setdefault(tag(x), text(x))
                info.append(c)
                e.clear()
            elif depth == log_depth + 1 and t == "logData" and e is in_data:
                in_data = None
            elif in_data is not None and depth == log_depth + 2 and parent == "logData":
                if t == "data":
                    chunk.append(e.text or "")
                    in_data.clear()  # the row's text is in the chunk: drop its element
                    if len(chunk) >= _WITSML_CHUNK:
                        flush()
                elif t in ("mnemonicList", "unitList"):
                    data_el.setdefault(t, text(e))
            if head and t in ("mnemonicList", "logCurveInfo", "dataDelimiter") and \
                    header() != (head["names"], head["delim"]):
                raise InvalidInputError(f"log {path}: the WITSML log's curves or delimiter (<mnemonicList>, "
                                        f"<logCurveInfo>, <dataDelimiter>) come after its first <data> rows: "
                                        f"they must come before them (WITSML 1.4.1)")
    except DefusedXmlException as e:
        raise InvalidInputError(f"log {path}: refused XML ({type(e).__name__}: a DTD or entities; WITSML "
                                f"needs neither)") from None
    except (ET.ParseError, LookupError, ValueError) as e:  # LookupError: an unknown encoding declared
        if isinstance(e, InvalidInputError):
            raise
        raise InvalidInputError(f"log {path} is not well-formed XML: {e}") from None
    except OSError as e:
        raise InvalidInputError(f"cannot read log {path}: {e.strerror}") from None
    if log_depth is None:
        raise InvalidInputError(f"log {path}: no WITSML <log> element (root <{root}>)")
    if not seen_data:
        raise InvalidInputError(f"log {path}: the WITSML log has no <logData>")
    flush()
    names, _ = header()
    mnemonics = data_el.get("mnemonicList")
    if mnemonics:
        ulist = data_el.get("unitList")
        units = [u.strip() or None for u in ulist.split(",")] if ulist is not None else [None] * len(names)
    else:
        units = [c.get("unit") or None for c in info]
    info_units = {c.get("mnemonic"): c.get("unit") or None for c in info}
    units = (list(units) + [None] * len(names))[:len(names)]
    claims = [[(u, "<unitList>")] if mnemonics else [(u, "<logCurveInfo>")] for u in units]
    if mnemonics:  # logCurveInfo fills gaps, and must agree
        claims = [cl + [(info_units.get(n), f"<logCurveInfo> of {n}")] for n, cl in zip(names, claims)]
    nulls = {c.get("nullValue") for c in info} | {lg.get("nullValue")}
    columns: list = []
    for i in range(len(names)):
        ps = parts[i] if i < len(parts) else []
        if all(isinstance(x, np.ndarray) for x in ps):
            columns.append(np.concatenate(ps) if ps else np.empty(0))
        else:  # a column of text (stamps, null words): every chunk as cells
            columns.append([c for x in ps for c in (x if isinstance(x, list) else map(repr, x.tolist()))])
    return names, claims, columns, lambda: _witsml_lines(path), tuple(n for n in nulls if n)


def _witsml_lines(path: str) -> list[int]:
    """The line of each <data> element of a WITSML file (for messages only)."""
    with open(path, "rb") as f:
        raw = f.read()
    out, line, pos = [], 1, 0
    for m in _DATA_TAG.finditer(raw):
        line += raw.count(b"\n", pos, m.start())
        pos = m.start()
        out.append(line)
    return out
