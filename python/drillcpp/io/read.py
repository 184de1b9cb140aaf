"""Reading a log: its format told by its content (sniff_format), opened block by
block (open_log) or read whole (read_log)."""
from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np

from .._ffi import InvalidInputError
from .._stream import LOG_BLOCK_ROWS, check_array_size
from .channels import LOG_CHANNELS, Channel, ChannelMap, load_map
from .csv import CsvLog, Follow
from .las import _las_columns
from .log import Log, _WholeLog, _bom_encoding, _is_number, _warn
from .witsml import _witsml_columns
from .wits0_source import Wits0Source, open_source


def sniff_format(path: str) -> str:
    """ "las", "witsml" or "csv": by the file's first characters (``~`` LAS, ``<`` XML)."""
    if os.path.isdir(path):
        raise InvalidInputError(f"log {path} is a directory, not a file")
    try:
        with open(path, "rb") as f:
            head = f.read(4096)
    except OSError as e:
        raise InvalidInputError(f"cannot read log {path}: {e.strerror}") from None
    enc = _bom_encoding(head)
    if enc:  # UTF-16 or UTF-32: the first characters as text
        head = head.decode(enc, errors="ignore").encode("utf-8")
    s = head.lstrip(b"\xef\xbb\xbf \t\r\n")
    while s.startswith(b"#"):  # LAS comment lines before ~Version
        s = s.split(b"\n", 1)[1].lstrip() if b"\n" in s else b""
    if s[:1] == b"~":
        return "las"
    if s[:1] == b"<":
        return "witsml"
    return "csv"


def open_log(path: str, channel_map: ChannelMap | None = None, needs: Sequence[str | tuple[str, ...]] = ("time",),
             warn: Callable[[str], Any] | None = None, block: int = LOG_BLOCK_ROWS,
             channels: Mapping[str, Channel] = LOG_CHANNELS, follow: Follow | None = None,
             wits0: Wits0Source | None = None) -> Log:
    """Opens a log (CSV, LAS 2.0 or WITSML 1.4.1, by its content) for reading block
    by block. needs: the channels it must have (a tuple: one of them), e.g.
    ESTIMATE_NEEDS. The columns it leaves unused are warned once (warn(message),
    default a DrillcppWarning). follow: a live CSV feed (a Follow; path "-" is
    standard input), read row by row as it grows. wits0: a live WITS0 feed (a
    Wits0Source: tcp://HOST:PORT, "-" or a serial device; io.wits0_source),
    one row per frame as it arrives; its own item map replaces channel_map."""
    if wits0 is not None:
        return open_source(wits0, needs, warn, channels)
    cmap = channel_map or ChannelMap()
    if follow:
        log: Log = CsvLog(path, cmap, channels, needs, block, follow, warn)
        if log.ignored:
            (warn or _warn)(f"log {path}: columns not used: {', '.join(log.ignored)}")
        return log
    fmt = sniff_format(path)
    if fmt == "csv":
        log = CsvLog(path, cmap, channels, needs, block)
    else:
        names, units, cols, lines, extra = (_las_columns if fmt == "las" else _witsml_columns)(path)
        if extra:
            more = [float(x) for x in extra if _is_number(x)]
            cmap = ChannelMap(cmap.entries, tuple(cmap.null_numbers) + tuple(more),
                              cmap.null_words | {x.lower() for x in extra if not _is_number(x)},
                              cmap.delimiter, cmap.where)
        log = _WholeLog(path, names, units, cols, cmap, channels, needs, lines, block)
        log.format = fmt
        if not cols or len(cols[0]) == 0:
            raise InvalidInputError(f"log {path} has a header but no data rows")
    if log.ignored:
        (warn or _warn)(f"log {path}: columns not used: {', '.join(log.ignored)} (one that holds a channel "
                        f"drillcpp reads needs naming in the [log] table or --map)")
    return log


def read_log(path: str, channel_map: ChannelMap | str | None = None, needs: Sequence = ("time",),
             warn: Callable[[str], Any] | None = None,
             channels: Mapping[str, Channel] = LOG_CHANNELS) -> dict[str, np.ndarray]:
    """A whole log in memory as {SI column name: values} (t_s, omega_td_rad_s, ...),
    ready for drillcpp.estimate (refused over 2 GiB). channel_map: a ChannelMap or
    the path of a map file. channels: RIG_CHANNELS for drillcpp.rig_states."""
    cmap = load_map(channel_map, channels) if isinstance(channel_map, str) else channel_map
    with open_log(path, cmap, needs, warn, channels=channels) as log:
        check_array_size(log.size // 16 if log.format == "csv" else log.size, len(log.names), f"log {path}")
        parts = [b for _, b in log.blocks()]
    if not parts:
        raise InvalidInputError(f"log {path} has a header but no data rows")
    data = np.concatenate(parts)
    return {n: data[:, i] for i, n in enumerate(log.names)}
