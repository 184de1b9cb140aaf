"""Channels: the quantities a rig log or survey holds (LOG_CHANNELS, RIG_CHANNELS,
SURVEY_CHANNELS), channel maps (a case's ``[log]`` table or ``--map FILE``) and
the resolution of a file's columns to channels, with their units in SI."""
from __future__ import annotations

import math
import re
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

from .._ffi import InvalidInputError
from .._table import COLUMNS
from ..units import QUANTITIES, unit_factor

#: Null values of rig exports read as dropouts (NaN), numbers and (lower-case) words.
NULL_NUMBERS = (-999.25, -9999.0)
NULL_WORDS = frozenset({"", "nan", "-nan", "null", "none", "n/a", "na", "#n/a", "-", "--", "missing"})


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
