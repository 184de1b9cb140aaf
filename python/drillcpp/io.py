"""Rig data in and out: the one reader and writer of logs and surveys that the
CLI, ``drillcpp.estimate`` and the demo use.

Reading a log (``open_log``, ``read_log``): CSV (any delimiter of ``,`` ``;``
tab, a BOM, CRLF, quoted headers, an optional units row under the header,
comma decimals in ``;``/tab files), LAS 2.0 (lasio) and WITSML 1.4.1 ``log``
objects (defusedxml). Columns are found by a channel map (a ``[log]`` table of
the case file, or ``--map FILE.toml``) or by the usual mnemonics (``ALIASES``);
units go through pint (``unit_factor``): the file's units (units row, header
``"ROP (ft/h)"``, LAS/WITSML curve units, or the map's) are converted to SI.
Empty cells and the usual null values (-999.25, -9999, NaN, NULL) are dropouts
(NaN). Time: elapsed seconds (any time unit), Unix epoch seconds or ISO 8601
stamps (naive stamps are UTC); absolute times become seconds since the log's
first row (``Log.time_origin``). The rows come out in SI, named as the
observer's measurement columns (``t_s``, ``omega_td_rad_s``, ``tau_top_Nm`` or
``tau_motor_Nm``, ``rop_m_s``, ``bit_depth_m``, ``hole_depth_m``, ``wob_N``,
``on_bottom``; ``hook_load_N`` is read but not used by the observer).

Writing (``open_output``, ``write_table``): CSV or LAS 2.0 (by the extension),
in SI (the names carry the unit: today's format) or field units (rpm, kft.lbf,
klbf, ft/h, ft; the names carry those units). Output goes to PATH.part and is
renamed to PATH when complete.

Surveys (``read_survey``, ``write_survey``): vendor CSV or LAS exports
("MD (ft)", "Inc", "Azi"...) to a ``drillcpp.Survey`` or to the core's
``md_m,inclination_deg,azimuth_deg`` CSV.

CSV is read block by block (bounded memory); LAS and WITSML files are read
whole (refused over ``MAX_WHOLE_FILE_BYTES``; WITSML parsed as it streams, its
rows held as numbers). Every bad input raises
InvalidInputError naming the file, the line and the column."""
from __future__ import annotations

import csv
import datetime as _dt
import importlib.util
import io as _stdio  # the standard library's (this module is drillcpp.io)
import itertools
import logging
import math
import os
import re
import sys
import time
import tomllib
import warnings
from collections.abc import Callable, Iterable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import numpy as np

from ._lib import DrillcppWarning, InvalidInputError, MissingDependencyError
from ._stream import BLOCK_ROWS, LOG_BLOCK_ROWS, Committed, CsvWriter, LiveCsvWriter, PartFile, check_array_size
from ._table import COLUMNS

#: Null values of rig exports read as dropouts (NaN), numbers and (lower-case) words.
NULL_NUMBERS = (-999.25, -9999.0)
NULL_WORDS = frozenset({"", "nan", "-nan", "null", "none", "n/a", "na", "#n/a", "-", "--", "missing"})
#: LAS and WITSML files are read whole: larger ones are refused (CSV streams).
MAX_WHOLE_FILE_BYTES = 512 << 20
#: Lines searched for the header row of a CSV (a vendor preamble may come first).
HEADER_SEARCH_LINES = 100
#: A LAS header (~Version, ~Well, ~Curve, ~Parameter) is refused past these bounds before lasio
#: reads it: lasio's time grows with the square of a line's length and of a section's items (a
#: 256 kB line took 3-9 s, 1 MB a minute; 13,000 parameters 200 s); at the bounds it is ~2 s.
MAX_LAS_HEADER_LINE = 1024
MAX_LAS_HEADER_ITEMS = 1000
#: The LAS versions lasio reads (VERS in ~Version).
LAS_VERSIONS = (1.2, 2.0, 3.0)
UTC = _dt.timezone.utc

# ---------------------------------------------------------------- units ----

#: SI unit (pint) and a description of each kind of quantity a channel holds.
QUANTITIES = {
    "time": ("s", "a time (s, ms, min, h; or ISO 8601 stamps, epoch seconds)"),
    "speed": ("rad/s", "a rotation speed (rpm, rad/s)"),
    "torque": ("N*m", "a torque (N.m, kN.m, ft.lbf, kft.lbf)"),
    "velocity": ("m/s", "a velocity (m/h, ft/h, m/s)"),
    "length": ("m", "a length (m, ft)"),
    "force": ("N", "a force (N, kN, lbf, klbf, kgf, tonne-force)"),
    "angle": ("degree", "an angle (deg, rad)"),
    "flag": ("", "a 0/1 flag (no unit)"),
    # rig-state channels (drillcpp rigstate, docs/RIGSTATE.md)
    "pressure": ("Pa", "a pressure (Pa, kPa, bar, psi)"),
    "flow": ("m**3/s", "a volume flow (m3/s, L/min, gal/min)"),
    "rate": ("1/s", "a pump stroke rate (spm, 1/s)"),
    "percent": ("percent", "a percentage (%)"),
}
# Whole rig spellings (lower case, spaces removed) pint would not read as meant.
_WHOLE_UNITS = {
    "rpm": "rpm", "r/min": "rpm", "rev/min": "rpm", "1/min": "rpm", "/min": "rpm", "c/min": "rpm",
    "rps": "revolution/second", "rev/s": "revolution/second", "r/s": "revolution/second",
    "fph": "ft/hour",
    "tonne-force": "metric_ton_force", "tonneforce": "metric_ton_force", "tonnes-force": "metric_ton_force",
    "tf": "metric_ton_force", "tonf(metric)": "metric_ton_force",
    "-": "", "1": "", "none": "", "unitless": "", "dimensionless": "", "flag": "", "bool": "", "0/1": "",
    "euc": "", "dega": "degree", "°": "degree",
    "kkgf": "metric_ton_force", "spm": "1/minute", "%": "percent", "pct": "percent",
    "m**3/s": "m**3/s", "m3/s": "m**3/s", "gpm": "gallon/minute",
}
# Spellings that mean different things on different rigs: refused rather than guessed.
_AMBIGUOUS = {"mph": "metres or miles per hour? write m/h (or mi/h)", "ton": "write t or tonne-force (metric), "
              "or ton_force (US short ton)", "tons": "write t or tonne-force (metric), or ton_force (US short ton)"}
# Tokens (lower case) of products and quotients: "kft.lbf" -> kft * lbf.
_TOKENS = {
    "s": "s", "sec": "s", "secs": "s", "second": "s", "seconds": "s", "ms": "ms", "msec": "ms",
    "min": "minute", "mins": "minute", "minute": "minute", "minutes": "minute",
    "h": "hour", "hr": "hour", "hrs": "hour", "hour": "hour", "hours": "hour", "d": "day", "day": "day",
    "m": "m", "meter": "m", "meters": "m", "metre": "m", "metres": "m", "mtr": "m",
    "ft": "ft", "f": "ft", "feet": "ft", "foot": "ft", "kft": "kft", "in": "inch", "inch": "inch", "km": "km",
    "usft": "survey_foot", "sft": "survey_foot", "ftus": "survey_foot", "usfeet": "survey_foot",
    "usfoot": "survey_foot", "surveyft": "survey_foot", "surveyfoot": "survey_foot", "surveyfeet": "survey_foot",
    "n": "N", "newton": "N", "newtons": "N", "kn": "kN", "kilonewton": "kN", "dan": "daN",
    "lbf": "lbf", "lb": "lbf", "lbs": "lbf", "lbsf": "lbf", "klbf": "kip", "klb": "kip", "klbs": "kip",
    "kip": "kip", "kips": "kip", "kgf": "kgf", "kg": "kg", "t": "tonne", "tonne": "tonne", "tonnes": "tonne",
    "nm": "N*m", "knm": "kN*m", "danm": "daN*m", "ftlbf": "ft*lbf", "ftlb": "ft*lbf", "ftlbs": "ft*lbf",
    "kftlbf": "kft*lbf", "kftlb": "kft*lbf", "kftlbs": "kft*lbf", "lbft": "ft*lbf", "klbft": "kft*lbf",
    "rad": "radian", "radian": "radian", "radians": "radian", "deg": "degree", "degree": "degree",
    "degrees": "degree", "dega": "degree", "rev": "revolution", "revs": "revolution",
    "revolution": "revolution", "rpm": "rpm", "m3": "m**3",
}
# Tokens whose case is their meaning (m milli, M mega): matched as written, before _TOKENS.
_CASE_TOKENS = {"MN": "MN", "mN": "mN", "MNm": "MN*m", "mNm": "mN*m"}
# The unit names our tables produce (a prefix there is meant: kft, kN, ms, daN, ...).
_OUR_NAMES = frozenset(n for v in [*_TOKENS.values(), *_CASE_TOKENS.values(), *_WHOLE_UNITS.values()]
                       for n in re.split(r"[*/]", v) if n)
# pint units a prefix (k, m, M, u, ...) is ever put on by a rig; on any other unit ("usft": micro-survey-foot,
# "Mft") a prefix read out of a spelling our tables do not know is refused rather than believed.
_PREFIXABLE = frozenset({"meter", "second", "newton", "gram", "pascal", "joule", "watt", "radian", "hertz",
                         "liter", "bar", "tonne", "metric_ton"})
# normalise_unit's spellings of each SI unit.
_SI_SPELLINGS = {"time": {"s"}, "speed": {"radian/s", "rad/s"}, "torque": {"N*m", "m*N"}, "velocity": {"m/s"},
                 "length": {"m"}, "force": {"N"}, "angle": {"degree"}, "flag": {""}, "pressure": {"Pa"},
                 "flow": {"m**3/s"}, "rate": {"1/s"}, "percent": {"percent"}}
_ANGLE_UNIT = re.compile(r"revolution|turn|radian|degree|grad|gon|arcminute|arcsecond")
_EPOCH = re.compile(r"epoch|unix|posix|1970", re.I)


@lru_cache(maxsize=1)
def _registry():
    try:
        import pint
    except ImportError:
        raise MissingDependencyError("reading units needs pint: pip install pint") from None
    return pint.UnitRegistry()


def normalise_unit(unit: str) -> str:
    """A rig spelling of a unit as a pint expression: "ft.lbf" -> "ft*lbf",
    "kft-lbf" -> "kft*lbf", "klb" -> "kip", "m/hr" -> "m/hour", "RPM" -> "rpm",
    "kNm" -> "kN*m", "F" (LAS feet) -> "ft", "usft" -> "survey_foot"; "" for no
    unit. Tokens are matched without case, except those whose case is their
    meaning ("mN" milli-, "MN" meganewton); tokens it does not know are passed
    on as written (pint decides, but unit_factor refuses a prefix pint would
    read off a non-SI unit: "uft", "Mft")."""
    s = unit.strip()
    while len(s) >= 2 and s[0] + s[-1] in ("()", "[]", "{}"):
        s = s[1:-1].strip()
    s = s.replace("·", ".").replace("⋅", ".").replace("×", ".").replace("^", "**")
    key = re.sub(r"\s+", "", s.lower())
    if not key:
        return ""
    if key in _WHOLE_UNITS:
        return _WHOLE_UNITS[key]
    parts = []
    for part in re.split(r"\s*/\s*", s):
        tokens = [t for t in re.split(r"[.\-*\s]+", part) if t]
        parts.append("*".join(_CASE_TOKENS.get(t) or _TOKENS.get(t.lower(), t) for t in tokens) or "1")
    return "/".join(parts)


@lru_cache(maxsize=256)
def unit_factor(unit: str, quantity: str) -> float:
    """The factor from `unit` (a rig spelling, see normalise_unit) to the SI unit of
    `quantity` (a key of QUANTITIES): SI value = value * factor. A mass unit given
    for a force is read as its weight (kg -> kgf, t -> tonne-force). Raises
    InvalidInputError for a unit pint does not know or of another kind."""
    si, what = QUANTITIES[quantity]
    why = _AMBIGUOUS.get(re.sub(r"\s+", "", unit.lower()))
    if why:
        raise InvalidInputError(f"unit {unit!r} is ambiguous: {why}")
    expr = normalise_unit(unit)
    if quantity == "flag":
        if expr:
            raise InvalidInputError(f"unit {unit!r}: {what}")
        return 1.0
    if not expr:
        raise InvalidInputError(f"no unit: needs {what}")
    if quantity == "rate" and expr == "rpm":
        expr = "1/minute"  # strokes per minute, not revolutions (pint's rpm carries 2 pi)
    if expr in _SI_SPELLINGS[quantity]:
        return 1.0  # the SI unit itself: no units registry needed
    ureg = _registry()
    try:
        q = ureg.Quantity(expr)
    except Exception:  # pint's parser raises several kinds (undefined unit, syntax, ...)
        raise InvalidInputError(f"unknown unit {unit!r} (needs {what})") from None
    for name in re.findall(r"[^\W\d]\w*", expr):
        if name in _OUR_NAMES:
            continue
        reads = ureg.parse_unit_name(name)
        if reads and all(p for p, _, _ in reads) and any(b not in _PREFIXABLE for _, b, _ in reads):
            prefix, base, _ = next(r for r in reads if r[1] not in _PREFIXABLE)
            raise InvalidInputError(f"unit {unit!r}: {name!r} would be read as {prefix}-{base}, which no rig "
                                    f"means: write it without the prefix, or by its rig name (usft: US survey "
                                    f"foot)")
    if quantity in ("speed", "angle") and not _ANGLE_UNIT.search(str(q.units)):
        # pint's radian is dimensionless: "1/s", "Hz" or "%" would pass as rad/s or degrees
        raise InvalidInputError(f"unit {unit!r} is not {what}: it names no angle (rev, rad, deg)")
    try:
        if quantity == "force" and q.check("[mass]"):
            q = q * ureg.Quantity(1.0, "standard_gravity")
        factor = float(q.to(si).magnitude)
    except Exception:
        raise InvalidInputError(f"unit {unit!r} is not {what}") from None
    if not (math.isfinite(factor) and factor > 0):
        raise InvalidInputError(f"unit {unit!r}: not a usable scale ({factor})")
    return factor


# ------------------------------------------------------------- channels ----

@dataclass(frozen=True)
class Channel:
    """One quantity a log or survey can hold: its map key, SI column name,
    kind of quantity (QUANTITIES), the column names that find it without a map
    (aliases; compared without case, spaces or punctuation) and the unit an
    alias implies (``RPM`` is rpm, ``t_s`` s). `stated`: the implied units a
    name states (drillcpp's ``omega_td_rad_s``: a file unit that disagrees is
    an error), not only suggests (``RPM`` alone means rpm: a file unit wins)."""
    key: str
    si: str
    quantity: str
    aliases: tuple[str, ...]
    implied: Mapping[str, str] = field(default_factory=dict)
    doc: str = ""
    stated: frozenset[str] = frozenset()


def _key(name: str) -> str:
    return re.sub(r"[^0-9A-Z]", "", name.upper())


def _channel(key, si, quantity, aliases, implied=None, doc=""):
    stated = frozenset(_key(k) for k in (implied or {}) if "_" in k)  # t_s, omega_td_rad_s, md_ft: the unit in the name
    implied = {_key(k): v for k, v in (implied or {}).items()}
    return Channel(key, si, quantity, tuple(aliases) + tuple(k for k in (implied or {})), implied, doc, stated)


#: The channels of a time-based rig log, by map key.
LOG_CHANNELS = {c.key: c for c in [
    _channel("time", "t_s", "time", ["TIME", "DATETIME", "DATE TIME", "TIMESTAMP", "TIME STAMP", "ETIM", "TIM",
                                     "ELAPSED TIME", "RIG TIME"], {"t_s": "s"}, "time"),
    _channel("omega_td", "omega_td_rad_s", "speed",
             ["SRPM", "TDRPM", "TD RPM", "SURFACE RPM", "TOP DRIVE RPM", "ROTARY RPM", "TOP DRIVE SPEED",
              "ROTARY SPEED", "SURFACE ROTARY SPEED"],
             {"RPM": "rpm", "RPMA": "rpm", "omega_td_rad_s": "rad/s"}, "surface (top-drive) speed"),
    _channel("torque", "tau_top_Nm", "torque",
             ["TQ", "STOR", "TORQ", "STQ", "TQA", "TORQUE", "SURFACE TORQUE", "TOP DRIVE TORQUE", "TD TORQUE",
              "ROTARY TORQUE"], {"tau_top_Nm": "N*m"}, "surface torque"),
    _channel("motor_torque", "tau_motor_Nm", "torque", ["MOTOR TORQUE", "TD MOTOR TORQUE", "MTQ"],
             {"tau_motor_Nm": "N*m"}, "motor torque"),
    _channel("rop", "rop_m_s", "velocity", ["ROP", "ROPA", "RATE OF PENETRATION", "BLOCK VELOCITY"],
             {"rop_m_s": "m/s"}, "rate of penetration (block velocity)"),
    _channel("bit_depth", "bit_depth_m", "length", ["BDEP", "BITDEP", "BDTH", "DBTM", "BIT DEPTH", "BIT POSITION"],
             {"bit_depth_m": "m"}, "bit depth (MD)"),
    _channel("hole_depth", "hole_depth_m", "length", ["DEPT", "DMEA", "HDTH", "DEPTH", "HOLE DEPTH", "TOTAL DEPTH"],
             {"hole_depth_m": "m"}, "hole depth (MD)"),
    _channel("wob", "wob_N", "force", ["WOB", "SWOB", "WOBA", "WEIGHT ON BIT"], {"wob_N": "N"}, "weight on bit"),
    _channel("on_bottom", "on_bottom", "flag", ["ONBOTTOM", "ON BOTTOM", "ONBTM", "BIT ON BOTTOM"], {}, "on bottom (0/1)"),
    _channel("hook_load", "hook_load_N", "force", ["HKLD", "HKLA", "HOOKLOAD", "HOOK LOAD"], {"hook_load_N": "N"},
             "hook load (read, not used by the observer)"),
    # A simulated log's truth, drawn beside the estimates (drillcpp simulate's columns).
    _channel("omega_bit", "omega_bit_rad_s", "speed", [], {"omega_bit_rad_s": "rad/s"}, "bit speed (truth)"),
    _channel("tau_bit", "tau_bit_Nm", "torque", [], {"tau_bit_Nm": "N*m"}, "torque on bit (truth)"),
]}
#: The channels of a log read for its rig state (drillcpp rigstate, docs/RIGSTATE.md): the
#: log channels and these, kept apart so that `drillcpp estimate` neither reads nor checks them.
RIG_CHANNELS = {**LOG_CHANNELS, **{c.key: c for c in [
    _channel("block_position", "block_position_m", "length", ["BPOS", "BLOCK POSITION", "BLOCK HEIGHT", "BLKPOS"],
             {"block_position_m": "m"}, "block position (height)"),
    _channel("flow_in", "flow_in_m3_s", "flow", ["MFIA", "MFI", "FLOW IN", "MUD FLOW IN", "FLOWIN"],
             {"flow_in_m3_s": "m**3/s"}, "mud flow in"),
    _channel("flow_out", "flow_out_m3_s", "flow", ["MFOA", "FLOW OUT", "MUD FLOW OUT"], {"flow_out_m3_s": "m**3/s"},
             "mud flow out (read, not used)"),
    _channel("flow_out_percent", "flow_out_pct", "percent", ["MFOP", "FLOW OUT PERCENT", "FLOW PADDLE"],
             {"flow_out_pct": "%", "MFOP": "%"}, "mud flow out, paddle % (read, not used)"),
    _channel("standpipe_pressure", "standpipe_pressure_Pa", "pressure", ["SPPA", "SPP", "STANDPIPE PRESSURE",
                                                                          "PUMP PRESSURE"],
             {"standpipe_pressure_Pa": "Pa"}, "standpipe pressure"),
    _channel("pump_spm", "pump_spm_1_s", "rate", ["SPM1", "SPM", "PUMP SPM", "TOTAL SPM", "SPMT"],
             {"pump_spm_1_s": "1/s", "SPM1": "spm", "SPM": "spm", "SPMT": "spm"}, "pump strokes (all pumps)"),
]}}
#: The channels of a survey, by map key.
SURVEY_CHANNELS = {c.key: c for c in [
    _channel("md", "md_m", "length", ["MD", "DEPT", "DEPTH", "MDEPTH", "MEASURED DEPTH", "MEAS DEPTH"],
             {"md_m": "m", "md_ft": "ft"}, "measured depth"),
    _channel("inclination", "inclination_deg", "angle", ["INC", "INCL", "INCLINATION", "DEVI", "INCLIN"],
             {"inclination_deg": "deg", "inc_deg": "deg", "incl_deg": "deg"}, "inclination"),
    _channel("azimuth", "azimuth_deg", "angle", ["AZI", "AZIM", "AZIMUTH", "HAZI", "AZ", "AZM"],
             {"azimuth_deg": "deg", "azi_deg": "deg", "az_deg": "deg"}, "azimuth"),
]}
#: Column names that find each channel without a map, by map key.
ALIASES = {k: c.aliases for k, c in {**RIG_CHANNELS, **SURVEY_CHANNELS}.items()}
#: What `drillcpp estimate` needs: a time, the surface speed and a torque.
ESTIMATE_NEEDS = ("time", "omega_td", ("torque", "motor_torque"))
SURVEY_NEEDS = ("md", "inclination", "azimuth")
# Columns of drillcpp's own outputs that are known and not warned about when unused.
_KNOWN = set(COLUMNS)
_UNIT_IN_NAME = re.compile(r"^(.*?)\s*[(\[]([^()\[\]]*)[)\]]\s*$")
# Units an angle channel takes when none is given (vendor surveys give degrees).
_DEFAULT_UNITS = {"angle": "deg"}


@dataclass
class ChannelMap:
    """A channel map: {channel key: (column name or None, unit or None, time
    format or None)}, the null values (numbers and words) and a delimiter
    (None: detected). From a ``[log]`` table or a map file (load_map)."""
    entries: dict[str, tuple[str | None, str | None, str | None]] = field(default_factory=dict)
    null_numbers: tuple[float, ...] = NULL_NUMBERS
    null_words: frozenset[str] = NULL_WORDS
    delimiter: str | None = None
    where: str = ""

    def merged(self, other: "ChannelMap | None") -> "ChannelMap":
        """This map with `other`'s entries (and nulls, delimiter if given) on top."""
        if other is None:
            return self
        return ChannelMap({**self.entries, **other.entries}, other.null_numbers, other.null_words,
                          other.delimiter or self.delimiter, other.where or self.where)


def parse_map(table: Mapping[str, Any], where: str, channels: Mapping[str, Channel] = LOG_CHANNELS) -> ChannelMap:
    """A ChannelMap from a TOML table: ``omega_td = {column = "RPM", unit = "rpm"}``,
    ``torque = "Surface Torque"`` (the unit then from the file), ``rop = {unit = "ft/h"}``
    (the column by its alias), ``time = {column = "Date", format = "%d/%m/%Y %H:%M:%S"}``
    (a strptime format for stamps that are not ISO 8601), ``null = [-999.25, "NULL"]``
    (replaces the default nulls), ``delimiter = ";"``. `where` names the table in errors."""
    if not isinstance(table, Mapping):
        raise InvalidInputError(f"{where} must be a table (omega_td = {{column = \"RPM\", unit = \"rpm\"}}, ...)")
    m = ChannelMap(where=where)
    for k, v in table.items():
        if k == "null":
            vals = v if isinstance(v, list) else [v]
            if not all(isinstance(x, (int, float, str)) and not isinstance(x, bool) for x in vals):
                raise InvalidInputError(f"{where} null must be a list of numbers and words, got {v!r}")
            m.null_numbers = tuple(float(x) for x in vals if not isinstance(x, str))
            m.null_words = frozenset({""} | {x.strip().lower() for x in vals if isinstance(x, str)})
        elif k == "delimiter":
            if v not in (",", ";", "\t", "|"):
                raise InvalidInputError(f"{where} delimiter must be one of ',', ';', '\\t', '|', got {v!r}")
            m.delimiter = v
        elif k in channels:
            if isinstance(v, str):
                v = {"column": v}
            if not isinstance(v, Mapping):
                raise InvalidInputError(f"{where} {k} must be a column name or a table "
                                        f"{{column = \"...\", unit = \"...\"}}, got {v!r}")
            bad = sorted(set(v) - {"column", "unit", "format"})
            if bad:
                raise InvalidInputError(f"{where} {k}: unknown key {bad[0]!r} (keys: column, unit, format)")
            for kk in v:
                if not isinstance(v[kk], str):
                    raise InvalidInputError(f"{where} {k}.{kk} must be a string, got {v[kk]!r}")
            if "format" in v and k != "time":
                raise InvalidInputError(f"{where} {k}.format: only the time channel takes a format")
            m.entries[k] = (v.get("column"), v.get("unit"), v.get("format"))
        else:
            raise InvalidInputError(f"{where}: unknown channel {k!r} (channels: {', '.join(channels)}; "
                                    f"also null, delimiter)")
    return m


def load_map(path: str, channels: Mapping[str, Channel] = LOG_CHANNELS) -> ChannelMap:
    """A ChannelMap from a TOML file (``--map FILE.toml``): the entries at the top
    level, or in a ``[log]`` table (a case file's map works as a map file)."""
    try:
        with open(path, "rb") as f:
            d = tomllib.load(f)
    except OSError as e:
        raise InvalidInputError(f"--map {path}: cannot read it: {e.strerror}") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
        raise InvalidInputError(f"--map {path} is not valid TOML: {e}") from None
    except RecursionError:
        raise InvalidInputError(f"--map {path} nests tables or arrays too deeply to read: a map is one level of "
                                f"channel entries") from None
    if set(d) & {"log", "survey"} and not set(d) & set(channels):
        d = d.get("survey" if channels is SURVEY_CHANNELS else "log", {})
    return parse_map(d, f"--map {path}", channels)


def case_log_map(case: Any, where: str = "case") -> ChannelMap | None:
    """The ``[log]`` table of a case as a ChannelMap (None when it has none).
    drillcpp.Case keeps the tables the core does not know in its ``_extra``
    dict (the core's loader skips ``[log]``); this helper is the one place that
    reads it."""
    table = getattr(case, "_extra", {}).get("log")
    return None if table is None else parse_map(table, f"{where} [log]")


@dataclass
class _Col:
    """A file column resolved to a channel."""
    channel: Channel
    index: int
    name: str
    unit: str | None
    fmt: str | None = None
    factor: float = 1.0


def _split_name(name: str) -> tuple[str, str | None]:
    m = _UNIT_IN_NAME.match(name)
    return (m.group(1).strip(), m.group(2).strip()) if m and m.group(1).strip() else (name, None)


def _resolve(names: Sequence[str], units: Sequence[str | None], cmap: ChannelMap, channels: Mapping[str, Channel],
             needs: Sequence[str | tuple[str, ...]], where: str) -> tuple[list[_Col], list[str]]:
    """The columns that give each channel (map first, then aliases) and the names of
    the columns left unused."""
    names = [n.strip() for n in names]
    seen: dict[str, str] = {}
    for n in names:
        if n and n.lower() in seen:
            raise InvalidInputError(f"{where}: the header names {n} more than once")
        seen[n.lower()] = n
    found: dict[str, int] = {}
    for key, (column, _, _) in cmap.entries.items():
        if column is None:
            continue
        hits = [i for i, n in enumerate(names) if n and (n.lower() == column.strip().lower()
                                                         or _split_name(n)[0].lower() == column.strip().lower())]
        if not hits:
            raise InvalidInputError(f"{cmap.where} {key}: no column {column!r} in {where} "
                                    f"(columns: {', '.join(n for n in names if n)})")
        other = [k for k, i in found.items() if i == hits[0]]
        if other:
            raise InvalidInputError(f"{cmap.where}: {other[0]} and {key} both name the column {column!r}")
        found[key] = hits[0]
    by_alias: dict[str, Channel] = {}
    for c in channels.values():
        for a in c.aliases:
            by_alias.setdefault(_key(a), c)
    implied: dict[int, tuple[str, bool]] = {}  # column: (unit, stated by the name)
    for i, n in enumerate(names):
        if not n or i in found.values():
            continue
        base = _split_name(n)[0]
        c = by_alias.get(_key(n)) or by_alias.get(_key(base))
        if c is None or (c.key in cmap.entries and cmap.entries[c.key][0] is not None):
            continue
        if c.key in found:
            raise InvalidInputError(f"{where}: columns {names[found[c.key]]!r} and {n!r} both look like "
                                    f"{c.key} ({c.doc}): name one in the map ({c.key} = {{column = \"{n}\"}})")
        found[c.key] = i
        k = _key(n) if _key(n) in c.implied else _key(base)
        if k in c.implied:
            implied[i] = (c.implied[k], k in c.stated)
    for need in needs:
        alts = need if isinstance(need, tuple) else (need,)
        if not any(a in found for a in alts):
            looked = "; or ".join(f"{channels[a].doc}: {', '.join(channels[a].aliases)}" for a in alts)
            what = "torque" if "torque" in alts else channels[alts[0]].doc
            raise InvalidInputError(f"{where}: no {what} column (looked for {looked}; columns: "
                                    f"{', '.join(n for n in names if n) or 'none'}): name it in the map "
                                    f"([log] or --map: {alts[0]} = {{column = \"...\", unit = \"...\"}})")
    cols = []
    for key, i in found.items():
        c = channels[key]
        _, map_unit, fmt = cmap.entries.get(key, (None, None, None))
        # Every statement of the column's unit, strongest first: they must agree (_agree).
        claims = [(map_unit, f"{cmap.where} {key}.unit")] if map_unit is not None else []
        claims += _unit_claims(units[i] if i < len(units) else None)
        if _split_name(names[i])[1] is not None:
            claims.append((_split_name(names[i])[1], f"the header {names[i]!r}"))
        if i in implied and implied[i][1]:
            claims.append((implied[i][0], f"the name {names[i]!r}"))
        elif i in implied and not claims:
            claims.append((implied[i][0], f"the name {names[i]!r}"))
        _agree(claims, c, names[i], where)
        unit = claims[0][0] if claims else None
        if unit is None:
            unit = _DEFAULT_UNITS.get(c.quantity)
        col = _Col(c, i, names[i], unit, fmt)
        if c.quantity not in ("time",):
            if unit is None and c.quantity != "flag":
                raise InvalidInputError(
                    f"{where}: column {names[i]!r} ({c.key}) has no unit: give it in a units row under the "
                    f"header, in the name ('{names[i]} (unit)') or in the map ({c.key} = {{column = "
                    f"\"{names[i]}\", unit = \"...\"}}); {QUANTITIES[c.quantity][1]}")
            try:
                col.factor = unit_factor(unit or "", c.quantity)
            except InvalidInputError as e:
                raise InvalidInputError(f"{where}: column {names[i]!r} ({c.key}): {e}", field=names[i]) from None
        cols.append(col)
    used = {c.index for c in cols}
    ignored = [n for i, n in enumerate(names) if n and i not in used and n not in _KNOWN]
    return sorted(cols, key=lambda c: list(channels).index(c.channel.key)), ignored


def _unit_claims(u: "str | None | Sequence[tuple[str, str]]") -> list[tuple[str, str]]:
    """A reader's unit of a column as (unit, where it is stated) pairs: a string
    is the CSV units row's; LAS and WITSML readers give the pairs."""
    if u is None:
        return []
    return [(u, "the units row")] if isinstance(u, str) else [(x, w) for x, w in u if x is not None]


def _agree(claims: Sequence[tuple[str, str]], c: Channel, name: str, where: str) -> None:
    """Refuses a column whose unit is stated twice with different meanings ("ROP (ft/h)"
    over a units row "m/h"); equal units spelled differently (ft/h, fph) agree. A
    statement that is no unit of the channel's kind ("Torque (avg)") is no claim."""
    if c.quantity == "flag" or len(claims) < 2:
        return
    known = []
    for u, src in claims:
        try:
            known.append((u, src, unit_factor(u, c.quantity)))
        except InvalidInputError:
            continue
    for u, src, f in known[1:]:
        u0, src0, f0 = known[0]
        if not math.isclose(f, f0, rel_tol=1e-9):
            raise InvalidInputError(f"{where}: column {name!r} ({c.key}) has two different units: {u0!r} in "
                                    f"{src0} and {u!r} in {src}: correct the wrong one", field=name)


# ----------------------------------------------------------------- time ----

class _Clock:
    """Turns a time column into seconds: elapsed (as they are, in any time unit)
    or absolute (epoch seconds, ISO 8601 or strptime stamps: seconds since the
    first row's time, `origin`)."""

    def __init__(self, col: _Col, decimal_comma: bool, where: str):
        self.col, self.decimal_comma, self.where = col, decimal_comma, where
        self.origin: _dt.datetime | None = None
        self.mode: str | None = None  # "elapsed", "epoch", "stamp"
        self.factor = 1.0
        self._epoch0 = 0.0

    def _decide(self, first: str) -> None:
        unit = (self.col.unit or "").strip()
        text = first.replace(",", ".") if self.decimal_comma else first
        try:
            v = float(text)
        except ValueError:
            self.mode = "stamp"
            return
        if unit and _EPOCH.search(unit):
            self.mode = "epoch"
        elif normalise_unit(unit) in ("", "s") and self.col.name != "t_s" and abs(v) >= 1e9:
            self.mode = "epoch"  # seconds past 2001-09-09: a Unix time, not a run's elapsed time
        else:
            self.mode = "elapsed"
            if normalise_unit(unit):
                try:
                    self.factor = unit_factor(unit, "time")
                except InvalidInputError as e:
                    raise InvalidInputError(f"{self.where}: column {self.col.name!r} (time): {e}",
                                            field=self.col.name) from None
        if self.mode == "epoch":
            self._epoch0 = v
            try:
                self.origin = _dt.datetime.fromtimestamp(v, UTC)
            except (OverflowError, OSError, ValueError):
                raise InvalidInputError(f"{self.where}: column {self.col.name!r} (time): {first!r} is not a Unix "
                                        f"time (seconds since 1970)", field=self.col.name) from None

    def stamp(self, text: str) -> _dt.datetime:
        """One stamp as an aware datetime (naive stamps are UTC); ValueError if not a time."""
        s = text.strip()
        d = _dt.datetime.strptime(s, self.col.fmt) if self.col.fmt else _dt.datetime.fromisoformat(s)
        return d.replace(tzinfo=UTC) if d.tzinfo is None else d

    def convert(self, cells: Sequence[str] | np.ndarray, nulls: "_Nulls", bad: Callable[[int, str], Exception]
                ) -> np.ndarray:
        """Seconds for one block of cells (NaN for a null); bad(row, cell) is raised for a cell
        that is not a time."""
        if isinstance(cells, np.ndarray) and cells.dtype.kind == "f":
            cells_f = cells.astype(np.float64)
            if self.mode is None:
                ok = np.flatnonzero(np.isfinite(cells_f))
                if len(ok):
                    self._decide(repr(float(cells_f[ok[0]])))
            return self._numbers(nulls.clean(cells_f))
        if self.mode is None:
            first = next((c for c in cells if not nulls.is_null(c)), None)
            if first is None:
                return np.full(len(cells), np.nan)
            self._decide(first.strip())
        if self.mode != "stamp":
            return self._numbers(nulls.numbers(cells, bad, self.decimal_comma))
        out = np.empty(len(cells))
        for r, c in enumerate(cells):
            if nulls.is_null(c):
                out[r] = np.nan
                continue
            try:
                d = self.stamp(c)
            except ValueError:
                raise bad(r, c) from None
            if self.origin is None:
                self.origin = d
            out[r] = (d - self.origin).total_seconds()
        return out

    def _numbers(self, v: np.ndarray) -> np.ndarray:
        if self.mode == "epoch":
            return v - self._epoch0
        return v * self.factor if self.factor != 1.0 else v

    def show(self, t: float) -> str:
        """A time in seconds as the log gives it (a stamp for absolute times)."""
        if self.origin is None or not math.isfinite(t):
            return f"{t:.9g}" if math.isfinite(t) else "empty or null"
        try:
            return iso(self.origin + _dt.timedelta(seconds=t))
        except OverflowError:
            return f"{t:.9g} s after {iso(self.origin)}"


def iso(d: _dt.datetime) -> str:
    """An aware datetime as ISO 8601 in UTC with milliseconds ("2025-03-14T08:00:00.100Z")."""
    return d.astimezone(UTC).isoformat(timespec="milliseconds").replace("+00:00", "Z")


# ------------------------------------------------------------ numbers ----

class _Nulls:
    """The null values of a log (numbers and words) and the parsing of a column of cells."""

    def __init__(self, numbers: Iterable[float], words: frozenset[str]):
        self.values = np.array(sorted(set(numbers)), dtype=np.float64)
        self.words = words

    def is_null(self, cell: str) -> bool:
        return cell.strip().lower() in self.words

    def clean(self, v: np.ndarray) -> np.ndarray:
        if len(self.values):
            v[np.isin(v, self.values)] = np.nan
        return v

    def numbers(self, cells: Sequence[str], bad: Callable[[int, str], Exception], decimal_comma: bool = False,
                flag: bool = False) -> np.ndarray:
        """The cells as floats: nulls NaN; bad(row, cell) raised for a cell that is not a number."""
        if decimal_comma:
            cells = [c.replace(",", ".") for c in cells]
        try:
            v = np.array(cells, dtype=np.float64)
        except (ValueError, TypeError):
            v = np.empty(len(cells))
            for r, c in enumerate(cells):
                try:
                    v[r] = float(c)
                except (ValueError, TypeError):
                    s = str(c).strip().lower()
                    if s in self.words:
                        v[r] = np.nan
                    elif flag and s in _BOOLS:
                        v[r] = _BOOLS[s]
                    else:
                        raise bad(r, str(c)) from None
        return self.clean(v)


_BOOLS = {"true": 1.0, "false": 0.0, "yes": 1.0, "no": 0.0, "y": 1.0, "n": 0.0, "on": 1.0, "off": 0.0}


# ----------------------------------------------------------------- logs ----

class Log:
    """An open log: its channels in SI (`names`: t_s, omega_td_rad_s, ...),
    read block by block with blocks(). `columns` says which file column (and
    unit) gave each; `ignored` the columns not used; `time_origin` the time of
    the first row when the log's times are absolute (t_s counts from it).
    Use as a context manager, or call close()."""

    format = ""
    size = 1       # bytes (CSV) or rows (LAS, WITSML) in all, and read so far: progress
    consumed = 0

    def __init__(self, path: str, header: Sequence[str], units: Sequence[str | None], cmap: ChannelMap,
                 channels: Mapping[str, Channel], needs: Sequence[str | tuple[str, ...]], decimal_comma: bool = False):
        self.path = path
        self.cols, self.ignored = _resolve(header, units, cmap, channels, needs, f"log {path}")
        self.names = [c.channel.si for c in self.cols]
        self.columns = {c.channel.si: c.name + (f" [{c.unit}]" if c.unit else "") for c in self.cols}
        self.nulls = _Nulls(cmap.null_numbers, cmap.null_words)
        self.decimal_comma = decimal_comma
        tcol = next((c for c in self.cols if c.channel.quantity == "time"), None)
        self.clock = _Clock(tcol, decimal_comma, f"log {path}") if tcol else None

    @property
    def time_origin(self) -> _dt.datetime | None:
        """The time of the log's first row when its times are absolute (None: elapsed times)."""
        return self.clock.origin if self.clock else None

    def where(self, ident: int) -> str:
        """Where a row is, for messages ("log PATH line N")."""
        return f"log {self.path} line {ident}"

    def blocks(self) -> Iterator[tuple[np.ndarray, np.ndarray]]:
        """Yields (ids, data): data an (m, len(names)) array in SI, ids each row's
        line (CSV) or row number, for where()."""
        raise NotImplementedError

    def _convert(self, cell_columns: Callable[[int], Sequence[str] | np.ndarray], ids: Sequence[int]) -> np.ndarray:
        """The block's channels in SI from cell_columns(file column index)."""
        out = np.empty((len(ids), len(self.cols)))
        for k, c in enumerate(self.cols):
            cells = cell_columns(c.index)
            what = "a time (ISO 8601 or seconds)" if c.channel.quantity == "time" else "a number"

            def bad(r: int, cell: str, name: str = c.name, what: str = what) -> InvalidInputError:
                return InvalidInputError(f"{self.where(ids[r])}: {name} = {cell.strip()[:40]!r} is not {what}",
                                         field=name)
            if c.channel.quantity == "time":
                out[:, k] = self.clock.convert(cells, self.nulls, bad)
            elif isinstance(cells, np.ndarray) and cells.dtype.kind == "f":
                out[:, k] = self.nulls.clean(cells.astype(np.float64)) * c.factor
            else:
                v = self.nulls.numbers(cells, bad, self.decimal_comma, c.channel.quantity == "flag")
                out[:, k] = v * c.factor if c.factor != 1.0 else v
        return out

    def close(self) -> None:
        """Closes the file."""

    def __enter__(self) -> "Log":
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


def _sniff_delimiter(line: str) -> str:
    counts = {d: len(_cells(line, d)) for d in (",", ";", "\t", "|")}
    best = max(counts, key=lambda d: counts[d])
    return best if counts[best] > 1 else ","


def _cells(line: str, delim: str) -> list[str]:
    line = line.rstrip("\r\n")
    if '"' not in line:
        return [c.strip() for c in line.split(delim)]
    return [c.strip() for c in next(csv.reader([line], delimiter=delim, skipinitialspace=True), [])]


def _is_number(cell: str, decimal_comma: bool = False) -> bool:
    try:
        float(cell.replace(",", ".") if decimal_comma else cell)
        return True
    except ValueError:
        return False


@dataclass(frozen=True)
class Follow:
    """A live feed (estimate --follow): the log is read as it grows, one row at a
    time. A file being appended to is polled every poll_s [s] at its end and
    ends after idle_exit_s [s] without a new line (None: never; stop with
    Ctrl-C); standard input ("-") ends when the pipe closes."""
    poll_s: float = 0.2
    idle_exit_s: float | None = None


class CsvLog(Log):
    """A CSV log read block by block: a header row naming the columns (found among
    the first lines: a vendor preamble is skipped), an optional units row, then rows.
    With follow (a Follow), rows are read one at a time as they arrive."""

    format = "csv"

    def __init__(self, path: str, cmap: ChannelMap, channels: Mapping[str, Channel], needs: Sequence,
                 block: int = LOG_BLOCK_ROWS, follow: Follow | None = None,
                 warn: Callable[[str], Any] | None = None):
        self.block = 1 if follow else block
        self.follow = follow
        self._warn_fn = warn or _warn
        self._live_lines = 0
        try:
            if path == "-" and follow:
                self.f = _stdio.open(sys.stdin.fileno(), "rb", buffering=0, closefd=False)
                self.size = 1
            else:
                self.f = open(path, "rb")
                self.size = max(1, os.fstat(self.f.fileno()).st_size)
        except OSError as e:
            raise InvalidInputError(f"cannot read log {path}: {e.strerror}") from None
        try:
            self._init(path, cmap, channels, needs)
        except BaseException:
            self.f.close()
            raise

    def _init(self, path, cmap, channels, needs):
        self.encoding = "utf-8-sig"
        if not self.follow:
            head = self.f.read(64 << 10)
            try:
                head.decode("utf-8-sig")
            except UnicodeDecodeError as e:
                if e.start < len(head) - 4:  # not a UTF-8 sequence cut by the 64 KiB read: a Windows export?
                    self.encoding = "cp1252"
            self.encoding = _bom_encoding(head) or self.encoding  # a UTF-16 export (Excel's "Unicode text")
            self.f.seek(0)
        self.text = _stdio.TextIOWrapper(self.f, encoding=self.encoding, newline="")
        self.path = path
        try:  # live: only what has arrived (read as it comes); batch: the same lines
            lines = iter(self._readline, "") if self.follow else iter(self.text)
            pre, h = self._head(lines, cmap, channels)
        except UnicodeDecodeError as e:
            utf16 = " (a UTF-16 file? --follow reads UTF-8)" if _bom_encoding(e.object[:4]) else ""
            raise InvalidInputError(f"log {path} is not a text (UTF-8) CSV file{utf16}") from None
        nul = next((i for i, r in enumerate(pre) if "\x00" in r), None)
        if nul is not None:
            raise InvalidInputError(f"log {path} line {nul + 1} has NUL characters: a UTF-16 file without a "
                                    f"byte-order mark, or not a text file? save it as UTF-8 CSV")
        candidates = [(i, r) for i, r in enumerate(pre) if r.strip() and not r.lstrip().startswith("#")]
        if not candidates:
            raise InvalidInputError(f"log {path} is empty: the first line must be a header naming the columns "
                                    f"(t_s, ...)")
        h = candidates[0][0] if h is None else h
        delim = cmap.delimiter or _sniff_delimiter(pre[h])
        header = _cells(pre[h], delim)
        if header and _is_number(header[0]):
            raise InvalidInputError(f"log {path}: the first line must be a header naming the columns (t_s, ...), "
                                    f"got {pre[h].strip()[:80]!r}")
        if header and header[-1] == "" and len(header) > 1:
            header = header[:-1]  # a delimiter at the end of every line
        self.delim, self.ncols = delim, len(header)
        rest = [(i + 1, r) for i, r in enumerate(pre) if i > h]
        data = [(j, r) for j, (_, r) in enumerate(rest) if r.strip() and not r.lstrip().startswith("#")]
        units: list[str | None] = []
        if data and self._is_units_row(_cells(data[0][1], delim), cmap, delim != ","):
            units = [u or None for u in _cells(data[0][1], delim)]
            rest = rest[data[0][0] + 1:]
            data = data[1:]
        # comma decimals: only in a ; or tab file, seen in the data lines read (live: the first one)
        decimal_comma = delim != "," and any("," in r for _, r in data[:5])
        super().__init__(path, header, units, cmap, channels, needs, decimal_comma)
        self._pending = rest
        self._next_line = len(pre) + 1
        self.consumed = sum(len(r) for r in pre[:h + 1])

    def _is_units_row(self, cells: list[str], cmap: ChannelMap, decimal_comma: bool) -> bool:
        """A row of non-numbers under the header ("s,rpm,ft.lbf,ft/h"), not a row of stamps and nulls."""
        words = [c for c in cells if c.strip().lower() not in cmap.null_words]
        if not words or any(_is_number(c, decimal_comma) for c in cells):
            return False
        for c in words:
            try:
                _dt.datetime.fromisoformat(c.strip())
                return False
            except ValueError:
                pass
        return True

    def close(self) -> None:
        self.text.close()

    def _readline(self) -> str:
        """The next whole line; live: waits for it. Live, only a line ended by a
        newline is one: a partial line at the end of the feed (the pipe closed,
        or the file idle past idle_exit_s, mid-line) is dropped with a warning."""
        if not self.follow:
            return self.text.readline()
        buf, idle = "", 0.0
        while True:
            raw = self.text.readline()
            buf += raw
            if buf.endswith("\n"):
                self._live_lines += 1
                return buf
            if not raw:
                if self.path == "-" or (self.follow.idle_exit_s is not None and idle >= self.follow.idle_exit_s):
                    if buf:
                        self._warn_fn(f"log {self.path} line {self._live_lines + 1}: the feed ended in the middle "
                                      f"of a line ({buf[:40]!r} without a newline): dropped, only a line ended by "
                                      f"a newline is a sample")
                    return ""
                time.sleep(self.follow.poll_s)
                idle += self.follow.poll_s

    def _head(self, lines: Iterator[str], cmap: ChannelMap, channels: Mapping[str, Channel]
              ) -> tuple[list[str], int | None]:
        """The lines read up to the header, its units row and the first data line (live)
        or five (batch), and the header's index (None: no line names two channels). The
        header is the first line naming two channels (aliases or the map's columns)
        that is followed by a line of as many cells, or by a line naming as many
        channels (then a vendor preamble named them, "Export of Time, RPM, Torque")."""
        by_alias = {_key(a) for c in channels.values() for a in c.aliases}
        mapped = {col.strip().lower() for col, _, _ in cmap.entries.values() if col}

        def hits(r: str) -> int:
            cells = _cells(r, cmap.delimiter or _sniff_delimiter(r))
            return sum(1 for c in cells if c.lower() in mapped or _key(c) in by_alias
                       or _key(_split_name(c)[0]) in by_alias)

        def width(r: str, d: str) -> int:
            cells = _cells(r, d)
            return len(cells) - (len(cells) > 1 and cells[-1] == "")

        want = 1 if self.follow else 5
        pre: list[str] = []
        h = first = None
        units = data = content = 0
        for raw in lines:
            pre.append(raw)
            i = len(pre) - 1
            if not raw.strip() or raw.lstrip().startswith("#"):
                continue
            content += 1
            if self.follow and content == 1 and raw.lstrip()[:1] in ("~", "<"):
                raise InvalidInputError(f"log {self.path}: --follow reads CSV rows only, and this looks like "
                                        f"{'LAS' if raw.lstrip()[:1] == '~' else 'XML (WITSML)'} (first line "
                                        f"{raw.strip()[:40]!r}): read it without --follow, or feed CSV")
            k = hits(raw)
            if h is not None and not (units or data):
                d = cmap.delimiter or _sniff_delimiter(pre[h])
                if (k >= 2 and k >= hits(pre[h])) or width(raw, d) != width(pre[h], d):
                    h = None  # the line taken for the header was a preamble's: look on from this one
            if h is None:
                if k >= 2:
                    h = i
                    first = i if first is None else first
                elif len(pre) >= HEADER_SEARCH_LINES:
                    break
                continue
            d = cmap.delimiter or _sniff_delimiter(pre[h])
            if not (units or data) and self._is_units_row(_cells(raw, d), cmap, d != ","):
                units = 1
                continue
            data += 1
            if data >= want or len(pre) >= 2 * HEADER_SEARCH_LINES:
                break
        return pre, (h if h is not None else first)

    def _lines(self) -> Iterator[tuple[int, str]]:
        yield from self._pending
        self._pending = []
        n = self._next_line
        while True:
            try:
                raw = self._readline()
            except UnicodeDecodeError:
                raise InvalidInputError(f"log {self.path}: after line {n - 1}: not UTF-8 text") from None
            if not raw:
                return
            yield n, raw
            n += 1

    def blocks(self) -> Iterator[tuple[np.ndarray, np.ndarray]]:
        lines_it = self._lines()
        while True:
            raw = list(itertools.islice(lines_it, self.block))
            if not raw:
                return
            self.consumed += sum(len(r) for _, r in raw)
            keep = [(n, r) for n, r in raw if r.strip() and not r.lstrip().startswith("#")]
            if not keep:
                continue
            ids = [n for n, _ in keep]
            fast = self._fast(keep)
            if fast is not None:
                pos = {c.index: k for k, c in enumerate(self.cols)}
                yield np.asarray(ids), self._convert(lambda i: fast[:, pos[i]], ids)
                continue
            rows = []
            for n, r in keep:
                cells = _cells(r, self.delim)
                if len(cells) == self.ncols + 1 and cells[-1] == "":
                    cells.pop()
                if len(cells) != self.ncols:
                    raise InvalidInputError(f"log {self.path} line {n}: {len(cells)} values but the header names "
                                            f"{self.ncols} columns")
                rows.append(cells)
            yield np.asarray(ids), self._convert(lambda i: [r[i] for r in rows], ids)

    def _fast(self, keep: list[tuple[int, str]]) -> np.ndarray | None:
        """The used columns of an all-numeric block (numpy's parser: no text cells held),
        or None when the block needs the cell-by-cell path (stamps, nulls words,
        quotes, comma decimals, a row of the wrong length: that path names it)."""
        if self.decimal_comma or (self.clock and self.clock.mode == "stamp"):
            return None
        n, d = self.ncols, self.delim
        for _, r in keep:
            k = r.count(d) + 1
            if '"' in r or not (k == n or (k == n + 1 and r.rstrip().endswith(d))):
                return None
        try:
            return np.loadtxt([r for _, r in keep], delimiter=d, usecols=[c.index for c in self.cols], ndmin=2,
                              comments=None, dtype=np.float64)
        except ValueError:
            return None


class _WholeLog(Log):
    """A log read whole (LAS, WITSML): columns of cells or floats, row ids for where()."""

    def __init__(self, path, header, units, columns, cmap, channels, needs, lines: Callable[[], list[int] | None],
                 block=LOG_BLOCK_ROWS):
        super().__init__(path, header, units, cmap, channels, needs)
        self._data, self.block, self._line_fn, self._lines = columns, block, lines, None
        self.size = max(1, len(columns[0]) if columns else 1)

    def where(self, ident: int) -> str:
        if self._lines is None:
            self._lines = self._line_fn() or []
        if ident < len(self._lines):
            return f"log {self.path} line {self._lines[ident]}"
        return f"log {self.path} data row {ident + 1}"

    def blocks(self) -> Iterator[tuple[np.ndarray, np.ndarray]]:
        n = len(self._data[0]) if self._data else 0
        for a in range(0, n, self.block):
            ids = np.arange(a, min(n, a + self.block))
            self.consumed = ids[-1] + 1
            yield ids, self._convert(lambda i: self._data[i][a:a + len(ids)], ids)


def _check_whole_size(path: str, what: str) -> None:
    try:
        size = os.path.getsize(path)
    except OSError as e:
        raise InvalidInputError(f"cannot read log {path}: {e.strerror}") from None
    if size > MAX_WHOLE_FILE_BYTES:
        raise InvalidInputError(f"{what} {path} is {size >> 20} MiB: {what} files are read whole, at most "
                                f"{MAX_WHOLE_FILE_BYTES >> 20} MiB (split it, or export CSV, which is streamed)")


def _bom_encoding(head: bytes) -> str | None:
    """The encoding a UTF-16 or UTF-32 byte-order mark at the start of `head` names."""
    if head[:4] in (b"\xff\xfe\x00\x00", b"\x00\x00\xfe\xff"):
        return "utf-32"
    if head[:2] in (b"\xff\xfe", b"\xfe\xff"):
        return "utf-16"
    return None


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
             channels: Mapping[str, Channel] = LOG_CHANNELS, follow: Follow | None = None) -> Log:
    """Opens a log (CSV, LAS 2.0 or WITSML 1.4.1, by its content) for reading block
    by block. needs: the channels it must have (a tuple: one of them), e.g.
    ESTIMATE_NEEDS. The columns it leaves unused are warned once (warn(message),
    default a DrillcppWarning). follow: a live CSV feed (a Follow; path "-" is
    standard input), read row by row as it grows."""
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


def _warn(message: str) -> None:
    warnings.warn(message, DrillcppWarning, stacklevel=3)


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


# -------------------------------------------------------------- surveys ----

def read_survey(path: str, channel_map: ChannelMap | str | None = None) -> Any:
    """A vendor survey export (CSV or LAS; columns like "MD (ft)", "Inc", "Azi",
    units from the header, a units row or the map; angles in degrees unless a
    unit says otherwise) as a drillcpp.Survey(md_m=..., inclination_deg=...,
    azimuth_deg=...). channel_map: keys md, inclination, azimuth (a ChannelMap
    or a map file's path). Rows with a null are refused naming the line."""
    from .case import Survey
    cmap = load_map(channel_map, SURVEY_CHANNELS) if isinstance(channel_map, str) else channel_map
    with open_log(path, cmap, SURVEY_NEEDS, warn=lambda m: None, channels=SURVEY_CHANNELS) as log:
        ids, parts = [], []
        for i, b in log.blocks():
            ids.append(i)
            parts.append(b)
        if not parts:
            raise InvalidInputError(f"survey {path} has a header but no stations")
        ids_all, data = np.concatenate(ids), np.concatenate(parts)
        cols = {n: data[:, k] for k, n in enumerate(log.names)}
        md, inc, azi = cols["md_m"], cols["inclination_deg"], cols["azimuth_deg"]
        for r in range(len(md)):
            row = (md[r], inc[r], azi[r])
            if not all(math.isfinite(v) for v in row):
                raise InvalidInputError(f"survey {log.where(ids_all[r]).removeprefix('log ')}: a station needs md, "
                                        f"inclination and azimuth (a value is empty or null)")
            if r and md[r] <= md[r - 1]:
                raise InvalidInputError(f"survey {log.where(ids_all[r]).removeprefix('log ')}: md {md[r]:.6g} m "
                                        f"does not increase (the station before is at {md[r - 1]:.6g} m)")
    return Survey(md_m=md.tolist(), inclination_deg=inc.tolist(), azimuth_deg=azi.tolist())


def write_survey(survey: Any, path: str) -> int:
    """Writes a Survey's stations as the core's survey CSV (md_m,inclination_deg,
    azimuth_deg; ``[survey] file = "..."`` reads it); returns the station count."""
    data = np.column_stack([np.asarray(survey.md_m, float), np.asarray(survey.inclination_deg, float),
                            np.asarray(survey.azimuth_deg, float)])
    write_table(path, ["md_m", "inclination_deg", "azimuth_deg"], data)
    return len(data)


# -------------------------------------------------------------- outputs ----

# SI column-name suffixes (longest first) with their LAS unit, and the field unit
# of each: (SI suffix, SI unit label, field suffix, field unit label, pint unit).
_SUFFIXES = [("_rad_s", "rad/s", "_rpm", "rpm", "rpm"), ("_N_m", "N/m", "_lbf_ft", "lbf/ft", "lbf/ft"),
             ("_m_s", "m/s", "_ft_h", "ft/h", "ft/hour"), ("_Nm", "N.m", "_kft_lbf", "kft.lbf", "kft*lbf"),
             ("_N", "N", "_klbf", "klbf", "kip"), ("_m", "m", "_ft", "ft", "ft"), ("_rad", "rad", "_rad", "rad", ""),
             ("_s", "s", "_s", "s", ""), ("_Pa", "Pa", "_psi", "psi", "psi")]
_SI_PINT = {"rad/s": "rad/s", "N/m": "N/m", "m/s": "m/s", "N.m": "N*m", "N": "N", "m": "m", "Pa": "Pa"}
UNIT_SYSTEMS = ("si", "field")


def output_column(name: str, units: str = "si") -> tuple[str, str, float]:
    """(column name, unit label, factor from SI) of an SI-named column in a unit
    system: "si" leaves it as it is; "field" gives rpm, kft.lbf, klbf, ft/h, ft,
    lbf/ft (``omega_bit_rad_s`` -> ``omega_bit_rpm``, the value / 0.10472)."""
    if units not in UNIT_SYSTEMS:
        raise InvalidInputError(f"--units must be one of {', '.join(UNIT_SYSTEMS)}, got {units!r}")
    for si, si_label, fs, field_label, unit in _SUFFIXES:
        if name.endswith(si) and len(name) > len(si):
            if units == "si" or not unit:
                return name, si_label, 1.0
            return name[:-len(si)] + fs, field_label, 1.0 / _si_per(unit, _SI_PINT[si_label])
    return name, "", 1.0


@lru_cache(maxsize=32)
def _si_per(unit: str, si: str) -> float:
    return float(_registry().Quantity(1.0, unit).to(si).magnitude)


def _mnemonic(name: str) -> str:
    """A LAS mnemonic: the column name without its unit suffix, upper case (omega_bit_rpm -> OMEGA_BIT)."""
    for suffix in sorted({x for s in _SUFFIXES for x in (s[0], s[2])}, key=len, reverse=True):
        if name.endswith(suffix) and len(name) > len(suffix):
            return name[:-len(suffix)].upper()
    return name.upper()


class LasWriter(PartFile):
    """Writes rows as a LAS 2.0 file (lasio): the first column is the index
    (TIME for t_s), each curve's mnemonic the column name without its unit and
    its unit in the unit field; NaN is written as NULL (-999.25). The rows are
    held in memory (LAS needs its start and stop in the header) and the file goes
    to PATH.part, renamed to PATH by close(); abort() removes it."""

    def __init__(self, path: str, columns: Sequence[str], units: Sequence[str], meta: Mapping[str, str] | None = None):
        if importlib.util.find_spec("lasio") is None:  # checked before the run, not at its end
            raise MissingDependencyError("writing LAS needs lasio: pip install lasio")
        super().__init__(path, "out.las")
        self.columns, self.units, self.meta = list(columns), list(units), dict(meta or {})
        open(self.tmp, "w").close()  # fails now if the directory cannot be written
        self.parts: list[np.ndarray] = []
        self.rows = 0

    def write(self, block: np.ndarray) -> None:
        """Appends the rows of a (m, columns) block."""
        check_array_size(self.rows + len(block), len(self.columns), f"LAS output {self.path}")
        self.parts.append(np.array(block, dtype=np.float64))
        self.rows += len(block)

    def close(self) -> None:
        """Writes the file: PATH.part becomes PATH."""
        import lasio
        data = np.concatenate(self.parts) if self.parts else np.empty((0, len(self.columns)))
        las = lasio.LASFile()
        las.well["NULL"].value = -999.25
        for k, v in self.meta.items():
            las.params.append(lasio.HeaderItem(k.upper()[:8], value=v, descr=k))
        for i, (name, unit) in enumerate(zip(self.columns, self.units)):
            mnem = "TIME" if i == 0 and name.startswith("t_") else _mnemonic(name)
            las.append_curve(mnem, data[:, i], unit=unit, descr=name)
        with open(self.tmp, "w", encoding="utf-8", newline="\n") as f:
            las.write(f, version=2.0, wrap=False, fmt="%.9g")
        self._commit()

    def abort(self) -> None:
        """Removes PATH.part (PATH is left as it was)."""
        self.parts = []
        self._discard()


class Output(Committed):
    """A table written block by block to CSV or LAS 2.0 (by the extension: .las is
    LAS), in SI or field units: write(block of SI rows), close() (the file appears
    complete under its name), abort() (nothing is left). A context manager."""

    def __init__(self, path: str, columns: Sequence[str], units: str = "si", meta: Mapping[str, str] | None = None,
                 live: bool = False):
        conv = [output_column(c, units) for c in columns]
        self.names = [n for n, _, _ in conv]
        self.units = [u for _, u, _ in conv]
        self.factors = np.array([f for _, _, f in conv])
        self.format = "las" if path.lower().endswith(".las") else "csv"
        if live:
            if self.format == "las":
                raise InvalidInputError(f"output {path}: a live feed (--follow) writes CSV rows as they come, "
                                        f"not LAS (written whole at the end)")
            self.w = LiveCsvWriter(path, self.names)
        elif self.format == "las":
            self.w: Any = LasWriter(path, self.names, self.units, meta)
        else:
            self.w = CsvWriter(path, self.names)

    def write(self, block: np.ndarray) -> None:
        """Appends SI rows (converted to the output's units)."""
        self.w.write(block if np.all(self.factors == 1.0) else np.asarray(block) * self.factors)

    def close(self) -> None:
        """Completes the file under its name."""
        self.w.close()

    def abort(self) -> None:
        """Removes the partial file."""
        self.w.abort()


def open_output(path: str, columns: Sequence[str], units: str = "si", meta: Mapping[str, str] | None = None,
                live: bool = False) -> Output:
    """An Output for SI-named columns: CSV (SI: today's format, names with their SI
    unit; field: names with field units) or LAS 2.0 (path ending .las; meta goes to
    the ~Parameter section). live: CSV rows flushed as written, to the file or to
    standard output ("-"), for a live feed."""
    return Output(path, columns, units, meta, live)


def write_table(path: str, columns: Sequence[str], data: np.ndarray, units: str = "si",
                meta: Mapping[str, str] | None = None) -> None:
    """Writes a whole table of SI-named columns (CSV or LAS, SI or field units)."""
    with open_output(path, columns, units, meta) as w:
        for i in range(0, len(data), BLOCK_ROWS):
            w.write(data[i:i + BLOCK_ROWS])
