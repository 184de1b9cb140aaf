"""Units: the factors of the case's field units (RPM, DEG, M_H) and the rig
units of logs and surveys, read through pint (normalise_unit, unit_factor:
a file's unit to the SI unit of a kind of quantity, QUANTITIES)."""
from __future__ import annotations

import math
import re
from functools import lru_cache

from ._ffi import InvalidInputError, MissingDependencyError, check, ffi, lib


def core_unit(unit: str) -> float:
    """The SI value of one `unit` of a case key's name ("rpm", "m/h", "in",
    "klbf", ...), from the core's parameter table (drillcpp_unit_info): the
    one owner of the case's unit factors."""
    f = ffi.new("double *")
    check(lib.drillcpp_unit_info(unit.encode(), ffi.NULL, f), lambda _h: b"", None)
    return f[0]


RPM = core_unit("rpm")  # rad/s per rpm
DEG = core_unit("deg")  # rad per degree
M_H = core_unit("m/h")  # m/s per m/h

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
