"""WITS level 0 frames: the record 01 items drillcpp reads (ITEMS), the map of
items to channels (ItemMap: the defaults, and a channel-map file whose entries
name item codes), the incremental frame parser (FrameParser: bytes in, whole
frames out, every fault counted) and the frame writer (format_frame).

A frame is ASCII lines: ``&&``, one line per item, a 4-digit code (2-digit
record, 2-digit item) then the value (``0108 1750.2`` or ``01081750.2``),
then ``!!``. docs/WITS0.md has the item table, the units and the faults."""
from __future__ import annotations

import datetime as _dt
import math
import re
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass, field

from .._ffi import InvalidInputError
from .log import _is_number as _is_float
from .channels import RIG_CHANNELS, Channel, _channel, parse_map

#: Unit systems of a WITS0 feed (--wits0-units).
UNIT_SYSTEMS = ("metric", "imperial")

#: Record 01 (time-based drilling) items drillcpp reads by default: code ->
#: (WITS name, channel key, metric unit, imperial unit). Checked against the
#: published WITS dictionary (docs/WITS0.md). KDN (kilo-decanewtons) is 10 kN.
ITEMS: dict[str, tuple[str, str, str, str]] = {
    "0107": ("Activity Code", "activity", "", ""),
    "0108": ("Depth Bit (meas)", "bit_depth", "m", "ft"),
    "0110": ("Depth Hole (meas)", "hole_depth", "m", "ft"),
    "0112": ("Block Position", "block_position", "m", "ft"),
    "0113": ("Rate of Penetration (avg)", "rop", "m/h", "ft/h"),
    "0114": ("Hookload (avg)", "hook_load", "10*kN", "klbf"),
    "0116": ("Weight-on-Bit (surf,avg)", "wob", "10*kN", "klbf"),
    "0118": ("Rotary Torque (surf,avg)", "torque", "kN.m", "kft.lbf"),
    "0120": ("Rotary Speed (surf,avg)", "omega_td", "rpm", "rpm"),
    "0121": ("Standpipe Pressure (avg)", "standpipe_pressure", "kPa", "psi"),
    "0123": ("Pump Stroke Rate #1", "pump_spm", "spm", "spm"),
    "0130": ("Mud Flow In (avg)", "flow_in", "L/min", "gal/min"),
}
#: The date (YYMMDD) and time (HHMMSS, decimals allowed) items of record 01.
DATE_ITEM, TIME_ITEM = "0105", "0106"
#: Record 01 has items 01 to 50 (41 to 50 are spares): a map naming 0151 and up names no item.
RECORD01_ITEMS = 50

#: The activity code, a channel only WITS0 feeds have (echoed as the rig state of --wits0-out).
ACTIVITY = _channel("activity", "activity_code", "flag", [], {}, "WITS activity code (0107)")
#: The channels a WITS0 feed can carry: the rig log's, and the activity code.
WITS0_CHANNELS: dict[str, Channel] = {**RIG_CHANNELS, "activity": ACTIVITY}

_ITEM_LINE = re.compile(r"^\s*(\d{4})\s*(.*?)\s*$")
_CODE = re.compile(r"^\d{4}$")
MAX_LINE = 256                 # bytes: a longer line is garbled
MAX_ITEMS = 200                # items in one frame: more is a frame never closed


def check_code(code: str, where: str) -> str:
    """The item code as given ("0118"), or InvalidInputError naming the likely mistake."""
    c = str(code).strip()
    if not _CODE.match(c):
        raise InvalidInputError(f"{where}: {c!r} is not a WITS item code: 4 digits, the record then the item "
                                f"(0118 is record 01, item 18: rotary torque)", field=where)
    rec, item = int(c[:2]), int(c[2:])
    if rec == 0 or item == 0 or (rec == 1 and item > RECORD01_ITEMS):
        raise InvalidInputError(f"{where}: {c} names no WITS item (records and items count from 01; record 01 "
                                f"has items 01 to {RECORD01_ITEMS}, its spares 0141 to 0150)", field=where)
    return c


@dataclass
class ItemMap:
    """Which item gives each channel, in which unit: {channel key: (code, unit)},
    and the item (or None: 0105/0106, or the arrival clock) that gives the time
    with its unit."""
    items: dict[str, tuple[str, str]] = field(default_factory=dict)
    time_item: tuple[str, str] | None = None
    where: str = "the default WITS0 items"

    @classmethod
    def default(cls, units: str = "metric") -> "ItemMap":
        if units not in UNIT_SYSTEMS:
            raise InvalidInputError(f"--wits0-units must be one of {', '.join(UNIT_SYSTEMS)}, got {units!r}",
                                    field="--wits0-units")
        k = 2 if units == "metric" else 3
        return cls({v[1]: (code, v[k]) for code, v in ITEMS.items()})

    @classmethod
    def load(cls, path: str, units: str = "metric") -> "ItemMap":
        """The defaults with a map file's entries on top: the channel-map format
        (``torque = {column = "0119", unit = "kN.m"}``: the column is the item
        code), at the top level or in a ``[wits0]`` table."""
        try:
            with open(path, "rb") as f:
                d = tomllib.load(f)
        except OSError as e:
            raise InvalidInputError(f"--map {path}: cannot read it: {e.strerror}", field="--map") from None
        except (tomllib.TOMLDecodeError, UnicodeDecodeError, RecursionError) as e:
            raise InvalidInputError(f"--map {path} is not valid TOML: {e}", field="--map") from None
        table = d.get("wits0", d)
        m = cls.default(units)
        cmap = parse_map(table, f"--map {path}", WITS0_CHANNELS)
        for key, (column, unit, _) in cmap.entries.items():
            if column is None:
                if key == "time":
                    raise InvalidInputError(f"--map {path} time: name the item that carries the time (time = "
                                            f"{{column = \"0150\", unit = \"s\"}}); without it 0105/0106 or the "
                                            f"arrival clock are used", field="time")
                if key not in m.items:
                    raise InvalidInputError(f"--map {path} {key}: no default item carries it: give its column "
                                            f"(the item code, e.g. {key} = {{column = \"0141\", unit = \"...\"}})",
                                            field=key)
                m.items[key] = (m.items[key][0], unit or m.items[key][1])
                continue
            code = check_code(column, f"--map {path} {key}.column")
            ch = WITS0_CHANNELS[key]
            if key == "time":
                m.time_item = (code, unit or "s")
                continue
            if unit is None and ch.quantity != "flag":
                default = next((v for v in m.items.values() if v[0] == code), None)
                if default is None:
                    raise InvalidInputError(f"--map {path} {key}: item {code} needs a unit ({key} = {{column = "
                                            f"\"{code}\", unit = \"...\"}})", field=key)
                unit = default[1]
            for other, (c, _) in list(m.items.items()):
                if c == code and other != key:
                    del m.items[other]  # the item now carries this channel
            m.items[key] = (code, unit or "")
        m.where = f"--map {path}"
        return m

    def by_code(self) -> dict[str, str]:
        """{item code: channel key}."""
        out = {code: key for key, (code, _) in self.items.items()}
        if self.time_item:
            out[self.time_item[0]] = "time"
        return out


# ---------------------------------------------------------------- parser ----

#: The faults a WITS0 reader counts (docs/WITS0.md, "Faults").
FAULTS = {
    "cut_short": "frames cut short (a && before their !!): dropped",
    "garbled": "garbled lines (not an item code and value): ignored, the rest of the frame kept",
    "stray": "lines outside a frame (before && or after !!): ignored",
    "unknown": "items drillcpp does not read (not in the item map): ignored",
    "repeated": "items repeated in a frame: the first value kept",
    "not_number": "values that are not numbers: that item null",
    "no_time": "frames without a usable time (0105/0106 or the map's time item): dropped",
    "empty": "frames with no item drillcpp reads: dropped",
    "partial": "partial frames lost to a dropped connection or the end of the feed",
}


class FrameParser:
    """Bytes in (feed), whole frames out: each a dict {item code: value text}
    of the codes in `known` (date and time items always kept). Every fault is
    counted in `counts` (FAULTS) and the first few of each kind are given to
    note(kind, text)."""

    def __init__(self, known: set[str], note=None):
        self.known = set(known) | {DATE_ITEM, TIME_ITEM}
        self.counts = dict.fromkeys(FAULTS, 0)
        self.frames = 0
        self.note = note or (lambda kind, text: None)
        self._buf = b""
        self._skip = False          # the rest of a line over MAX_LINE, to its \n
        self._frame: dict[str, str] | None = None
        self._seen = 0

    def _fault(self, kind: str, text: str) -> None:
        self.counts[kind] += 1
        self.note(kind, text)

    def feed(self, data: bytes) -> list[dict[str, str]]:
        if self._skip:  # the rest of a line already counted garbled: never read as a line of its own
            end = data.find(b"\n")
            if end < 0:
                return []
            data, self._skip = data[end + 1:], False
        *lines, self._buf = (self._buf + data).split(b"\n")
        if len(self._buf) > MAX_LINE:
            self._fault("garbled", f"a line of over {MAX_LINE} bytes")
            self._buf, self._skip = b"", True
        out = []
        for raw in lines:
            frame = self.line(raw.decode("ascii", errors="replace").strip())
            if frame is not None:
                out.append(frame)
        return out

    def reset(self) -> None:
        """The connection dropped: a frame begun is lost (counted), the buffer cleared."""
        if self._frame is not None or self._buf.strip():
            self._fault("partial", "the frame in progress when the feed dropped")
        self._frame, self._buf, self._skip = None, b"", False

    def line(self, s: str) -> dict[str, str] | None:
        if s == "&&":
            if self._frame is not None:
                self._fault("cut_short", "a frame with no !! before the next &&")
            self._frame, self._seen = {}, 0
            return None
        if s == "!!":
            frame, self._frame = self._frame, None
            if frame is None:
                self._fault("stray", "!! without its &&")
                return None
            self.frames += 1
            return frame
        if not s:
            return None
        if self._frame is None:
            self._fault("stray", f"{s[:40]!r} outside a frame")
            return None
        m = _ITEM_LINE.match(s)
        if not m or len(s) > MAX_LINE:
            self._fault("garbled", f"{s[:40]!r}")
            return None
        code, value = m.group(1), m.group(2)
        self._seen += 1
        if self._seen > MAX_ITEMS:
            self._fault("cut_short", f"a frame of over {MAX_ITEMS} items (its !! lost)")
            self._frame = None
            return None
        if code not in self.known:
            self._fault("unknown", f"item {code}")
            return None
        if code in self._frame:
            self._fault("repeated", f"item {code} again ({value[:20]!r}; kept {self._frame[code][:20]!r})")
            return None
        if code not in (DATE_ITEM, TIME_ITEM) and value and not _is_number(value):
            self._fault("not_number", f"item {code} = {value[:20]!r}")
            value = ""
        self._frame[code] = value
        return None


def _is_number(s: str) -> bool:
    """A finite number as a CSV log's cell reads (io/log.py), without Python's digit separators:
    nan, inf, 1e400 and 1_5 are not numbers (their item null; a null time drops the frame)."""
    return "_" not in s and _is_float(s) and math.isfinite(float(s))


def frame_time(frame: Mapping[str, str]) -> _dt.datetime | None:
    """The frame's time from 0105 (YYMMDD) and 0106 (HHMMSS, decimals allowed), UTC; None if absent or bad."""
    d, t = frame.get(DATE_ITEM, "").strip(), frame.get(TIME_ITEM, "").strip()
    if not d or not t:
        return None
    try:
        dv, tv = float(d), float(t)
        if not (math.isfinite(dv) and math.isfinite(tv)) or dv < 0 or tv < 0:
            return None
        ds = f"{int(dv):06d}"
        whole = int(tv)
        ts = f"{whole:06d}"
        yy, mo, dd = int(ds[:2]), int(ds[2:4]), int(ds[4:6])
        base = _dt.datetime(2000 + yy if yy < 70 else 1900 + yy, mo, dd, int(ts[:2]), int(ts[2:4]), int(ts[4:6]),
                            tzinfo=_dt.timezone.utc)
    except (ValueError, OverflowError):
        return None
    frac = t.split(".", 1)[1] if "." in t else ""
    us = int((frac + "000000")[:6]) if frac.isdigit() else 0
    return base + _dt.timedelta(microseconds=us)


# ---------------------------------------------------------------- writer ----

def format_value(v: float) -> str:
    """A value as it goes out: every digit a double holds (repr), nulls -999.25."""
    return repr(float(v)) if math.isfinite(v) else "-999.25"


def format_frame(items: Mapping[str, str | float], when: _dt.datetime | None = None) -> bytes:
    """One frame: ``&&``, 0105/0106 when `when` is given (UTC, microseconds), the
    items in code order (numbers by format_value), ``!!``; CRLF line ends."""
    lines = ["&&"]
    if when is not None:
        w = when.astimezone(_dt.timezone.utc)
        lines += [f"{DATE_ITEM}{w:%y%m%d}", f"{TIME_ITEM}{w:%H%M%S}.{w.microsecond:06d}"]
    for code in sorted(items):
        v = items[code]
        lines.append(f"{code}{v if isinstance(v, str) else format_value(v)}")
    lines.append("!!")
    return ("\r\n".join(lines) + "\r\n").encode("ascii")
