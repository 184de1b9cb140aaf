"""The case: a TOML document read and validated by the C core.

A case file (docs/CASE_FILE.md) has ``[[section]]`` tables (top to bottom), a
``[survey]``, and ``[friction]``, ``[top_drive]``, ``[numerics]``, ``[bit]``,
``[drilling]``, ``[observer]``. Every key is a row of the core's parameter
table (``cpp/params.def``): its unit is in its name (``_m``, ``_in``, ``_rpm``,
``_kN`` ...), field-unit spellings (``od_in``, ``length_ft``,
``mud_density_ppg``, ``wob_klbf``, ``rop_ft_h``, ``md_ft``) stand beside the SI
ones (never both for one value).

The core validates the values; nothing is written here twice. The classes
below, their keys, the tables, the keys that exclude each other (``GROUPS``)
and the unit factors (``RPM``, ``DEG``, ``M_H``) are read from the core's
table at import (``drillcpp_key_*``, ``drillcpp_table_text``,
``drillcpp_group_text``, ``drillcpp_unit_info``). A case becomes a C handle
key by key (``drillcpp_case_set_key``, by the key's row, in the key's unit),
and the core's messages name the table, key, value, unit and the likely
mistake. ``Case.load`` goes through the core's loader
(``drillcpp_case_load_file``), so a file gives the same run from C, Python
and the CLI; a document given as text or a dict (``Case.loads``,
``Case.from_dict``) is checked by the same loader (``_load_string``).

Build a case in code::

    import drillcpp as dc
    case = dc.Case(
        sections=[dc.Section(name="pipe", length_ft=7000, od_in=5, id_in=4.276),
                  dc.Section(name="collars", length_m=200, od_in=6.75, id_in=2.8125)],
        survey=dc.Survey(md_m=[0, 3000], inclination_deg=[0, 0], azimuth_deg=[0, 0]),
        friction=dc.Friction(mu_static=0.3, mu_kinetic=0.2, mud_density_sg=1.2),
        top_drive=dc.TopDrive(setpoint_rpm=[[0, 0], [5, 60]]))
    case.drilling.wob_klbf = 20           # replaces any other spelling of WOB
    print(case.value("numerics.duration_s"))   # effective value (the table's default)
"""
from __future__ import annotations

import copy
import math
import os
import tomllib
from typing import Iterable, NamedTuple

import numpy as np

from ._ffi import InvalidInputError, check, ffi, lib
from .units import DEG


class CaseError(InvalidInputError):
    """A case description that cannot be used (the message names the table, key and value)."""


class KeyInfo(NamedTuple):
    """One row of the core's parameter table (values in the key's unit)."""
    table: str
    key: str
    unit: str
    doc: str
    choices: tuple      # enum choices (the TOML strings), else ()
    hint: str           # the likely mistake named beyond the maximum
    primary: str        # for a field-unit spelling: the primary key, else ""
    si_unit: str
    domain: int         # DRILLCPP_DOMAIN_*
    id: int
    scale: float        # SI value of one key unit
    default: float      # NaN: required, or not set
    minimum: float
    maximum: float
    flags: int          # DRILLCPP_KEYFLAG_*


def _keys() -> list[KeyInfo]:
    out = []
    v = ffi.new("double *")
    for i in range(lib.drillcpp_key_count()):
        txt = [ffi.string(lib.drillcpp_key_text(i, w)).decode() for w in range(8)]
        num = []
        for w in range(7):
            check(lib.drillcpp_key_value(i, w, v), lambda _h: b"key table", None)
            num.append(v[0])
        out.append(KeyInfo(txt[0], txt[1], txt[2], txt[3], tuple(txt[4].split("|")) if txt[4] else (), txt[5],
                           txt[6], txt[7], int(num[0]), int(num[1]), num[2], num[3], num[4], num[5], int(num[6])))
    return out


KEYS: list[KeyInfo] = _keys()
"""Every case-file key, in the table's order (the reference in docs/CASE_FILE.md)."""

F_INT, F_ENUM, F_TEXT, F_SCHEDULE = (lib.DRILLCPP_KEYFLAG_INT, lib.DRILLCPP_KEYFLAG_ENUM,
                                     lib.DRILLCPP_KEYFLAG_TEXT, lib.DRILLCPP_KEYFLAG_SCHEDULE)
F_ALT, F_LIST = lib.DRILLCPP_KEYFLAG_ALT, lib.DRILLCPP_KEYFLAG_LIST
F_BOOL = getattr(lib, "DRILLCPP_KEYFLAG_BOOL", 512)



def _text(fn, i: int, what: int) -> str:
    p = fn(i, what)
    return ffi.string(p).decode() if p != ffi.NULL else ""


class Group(NamedTuple):
    """Keys of one table that exclude each other (the core's GROUP_ROW): giving
    a key of one side drops the other side's keys; a file with both is refused."""
    table: str
    first: frozenset    # every spelling of one side's keys
    second: frozenset
    rule: str           # the core's message after "[table] "


def _spelled(table: str, names: str) -> frozenset:
    keys = names.split()
    return frozenset(k.key for k in KEYS if k.table == table and (k.key in keys or k.primary in keys))


def _groups() -> list[Group]:
    out = []
    for i in range(lib.drillcpp_group_count()):
        table, first, second, rule = (_text(lib.drillcpp_group_text, i, w) for w in (
            lib.DRILLCPP_GROUPTEXT_TABLE, lib.DRILLCPP_GROUPTEXT_FIRST, lib.DRILLCPP_GROUPTEXT_SECOND,
            lib.DRILLCPP_GROUPTEXT_RULE))
        out.append(Group(table, _spelled(table, first), _spelled(table, second), rule))
    return out


GROUPS: list[Group] = _groups()
"""The core's either/or groups, in its order."""

TABLES: dict[str, str] = {_text(lib.drillcpp_table_text, i, lib.DRILLCPP_TABLETEXT_NAME):
                          _text(lib.drillcpp_table_text, i, lib.DRILLCPP_TABLETEXT_DOC)
                          for i in range(lib.drillcpp_table_count())}
"""The tables of a case file and their doc lines, in the core's order ("section" is [[section]])."""

# The row index of each key (drillcpp_case_set_key takes it).
_ROW = {(k.table, k.key): i for i, k in enumerate(KEYS)}


class _Table:
    """A view of one case-file table: attributes are its keys (see the class doc)."""

    _table = ""
    _keys: dict = {}

    def __init__(self, *args, **values):
        object.__setattr__(self, "_values", {})
        positional = [k for k, info in self._keys.items() if not info.flags & F_ALT]
        if len(args) > len(positional):
            raise CaseError(f"[{self._table}] takes at most {len(positional)} positional values "
                            f"({', '.join(positional)}), got {len(args)}")
        for k, v in zip(positional, args):
            setattr(self, k, v)
        for k, v in values.items():
            setattr(self, k, v)

    @classmethod
    def _from_toml(cls, d: dict):
        t = cls()
        t._values.update(d)  # as written: the core reports unknown keys and both spellings
        return t

    def _spellings(self, key: str) -> list[str]:
        info = self._keys[key]
        return [k for k, i in self._keys.items() if (i.domain, i.id) == (info.domain, info.id)]

    def __setattr__(self, key: str, value) -> None:
        if key not in self._keys:
            raise CaseError(f"[{self._table}] has no key '{key}' (known: {', '.join(self._keys)})")
        for other in self._spellings(key):
            self._values.pop(other, None)
        if value is None:  # unset this key alone: the other side of its group stays as given
            return
        for g in GROUPS:  # a value given replaces the other side of its either/or group
            if g.table == self._table and key in g.first | g.second:
                for k in g.second if key in g.first else g.first:
                    self._values.pop(k, None)
        self._values[key] = value

    def __getattr__(self, key: str):
        if key.startswith("_") or key not in self._keys:
            raise AttributeError(f"[{self._table}] has no key '{key}' (known: {', '.join(self._keys)})")
        if key in self._values:
            return self._values[key]
        info = self._keys[key]
        for other in self._spellings(key):  # another spelling of the same value: converted
            if other in self._values:
                return _convert(self._values[other], self._keys[other].scale / info.scale, info.flags)
        if info.flags & F_ALT or math.isnan(info.default):
            return None
        if info.flags & F_ENUM:
            return info.choices[int(info.default)]
        if info.flags & F_BOOL:
            return bool(info.default)
        if info.flags & F_INT:
            return int(info.default)
        return info.default

    def is_set(self, key: str) -> bool:
        """True when `key` was given (in the file or in code), False when the core's default applies."""
        return key in self._values

    def to_dict(self) -> dict:
        """The keys that were given, as TOML values."""
        return {k: _plain(v) for k, v in self._values.items()}

    def __repr__(self) -> str:
        return f"{type(self).__name__}({', '.join(f'{k}={v!r}' for k, v in self._values.items())})"

    def __eq__(self, other) -> bool:
        return type(other) is type(self) and self.to_dict() == other.to_dict()

    def __deepcopy__(self, memo):
        return type(self)._from_toml(copy.deepcopy(self._values, memo))


def _convert(v, factor: float, flags: int):
    if factor == 1.0:
        return v
    if isinstance(v, (int, float)) and not isinstance(v, bool):
        return v * factor
    if flags & F_SCHEDULE:
        try:
            return [[t, x * factor] for t, x in v]
        except (TypeError, ValueError):
            return v
    try:
        return [x * factor for x in v]
    except TypeError:
        return v


def _plain(v):
    """numpy scalars and arrays to TOML-writable Python values."""
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    return v


def _make_table(cls_name: str, table: str, doc: str):
    keys = {k.key: k for k in KEYS if k.table == table}
    lines = [doc, "", f"Keys of [{table}] (from the core's parameter table; unset keys take the default):", ""]
    for k in keys.values():
        unit = f" [{k.unit}]" if k.unit else ""
        if k.flags & F_ALT:
            dflt = f" (spelling of {k.primary})"
        elif k.choices:
            dflt = f" (one of {', '.join(k.choices)}; default {k.choices[int(k.default)]})"
        elif math.isnan(k.default):
            dflt = ""
        else:
            dflt = f" (default {k.default:g})"
        lines.append(f"    {k.key}{unit}: {k.doc}{dflt}")
    return type(cls_name, (_Table,), {"_table": table, "_keys": keys, "__doc__": "\n".join(lines),
                                      "__module__": __name__})


def _class_name(table: str) -> str:
    """top_drive -> TopDrive; the settings of a component: observer -> ObserverSettings."""
    return "".join(w.title() for w in table.split("_")) + ("Settings" if table in ("observer", "axial") else "")


# One class per table of the core's list that has keys ([log] has none: the I/O
# layer reads it): Section, Survey, Friction, TopDrive, Numerics, Bit,
# Drilling, ObserverSettings, AxialSettings.
_CLASSES = {t: _make_table(_class_name(t), t, doc) for t, doc in TABLES.items() if any(k.table == t for k in KEYS)}
globals().update({c.__name__: c for c in _CLASSES.values()})
# The tables a Case holds as attributes besides its sections and survey.
_TABLES = {t: c for t, c in _CLASSES.items() if t not in ("section", "survey")}


def _stations(path: str) -> np.ndarray:
    """(md m, inclination deg, azimuth deg) rows of a survey CSV, read by the core."""
    h = _new_case()
    check(lib.drillcpp_case_set_survey_file(h, os.fsencode(path)), lib.drillcpp_case_errmsg, h, CaseError)
    n = ffi.new("size_t *")
    check(lib.drillcpp_case_get_survey(h, 0, ffi.NULL, ffi.NULL, ffi.NULL, n), lib.drillcpp_case_errmsg, h)
    arr = np.empty((3, n[0]))
    p = [ffi.cast("double *", ffi.from_buffer(arr[k])) for k in range(3)]
    check(lib.drillcpp_case_get_survey(h, n[0], p[0], p[1], p[2], n), lib.drillcpp_case_errmsg, h)
    # degrees as typed (12 significant digits undo the round trip through radians)
    arr[1:] = [[float(f"{x / DEG:.12g}") for x in row] for row in arr[1:]]
    return arr


class Survey(Survey):  # noqa: F811,F821 (the generated class, plus the stations of a file)
    __doc__ = Survey.__doc__

    @classmethod
    def from_csv(cls, path: str) -> "Survey":
        """A survey from a CSV file, read by the core (columns by header name:
        md_m or md_ft, inclination_deg, azimuth_deg; other columns ignored;
        without a header: md m, inclination deg, azimuth deg by position). The
        case keeps the file (absolute path); md_m, inclination_deg and
        azimuth_deg read its stations."""
        path = os.path.abspath(path)
        _stations(path)  # errors now
        return cls(file=path)

    def __getattr__(self, key: str):
        f = self._values.get("file")
        if key in ("md_m", "inclination_deg", "azimuth_deg") and isinstance(f, str) and f.strip():
            return _stations(f)[("md_m", "inclination_deg", "azimuth_deg").index(key)].tolist()
        return super().__getattr__(key)


_CLASSES["survey"] = Survey


def bit_coefficients(radius_m, specific_energy_Pa, mu_gamma, wear_flat_m, contact_stress_Pa):
    """(a1 [N], a2 [N m]) from bit and rock data through the C library
    (docs/MODEL.md §8: a1 = pi a^2 eps, a2 = mu_gamma a^2 l sigma)."""
    a1 = ffi.new("double *")
    a2 = ffi.new("double *")
    msg = ffi.new("char[]", 512)
    st = lib.drillcpp_bit_params_msg(float(radius_m), float(specific_energy_Pa), float(mu_gamma), float(wear_flat_m),
                                     float(contact_stress_Pa), a1, a2, msg, len(msg))
    if st != lib.DRILLCPP_OK:
        raise CaseError(ffi.string(msg).decode("utf-8", "replace"), st)
    return a1[0], a2[0]


def _coefficients(self) -> tuple[float, float]:
    """(a1 [N], a2 [N m]) this [bit] table gives (from the physical data when given)."""
    phys = ["radius_m", "specific_energy_Pa", "mu_gamma", "wear_flat_m", "contact_stress_Pa"]
    if any(self.is_set(k) for k in phys):
        return bit_coefficients(*(getattr(self, k) for k in phys))
    return float(self.a1_N), float(self.a2_Nm)


Bit.coefficients = _coefficients


def _new_case():
    p = ffi.new("drillcpp_case **")
    check(lib.drillcpp_case_create(p), lib.drillcpp_case_errmsg, ffi.NULL)
    return ffi.gc(p[0], lib.drillcpp_case_destroy)


def _load(fn, arg: bytes):
    """A case handle from drillcpp_case_load_file/_string; CaseError with the core's message."""
    p = ffi.new("drillcpp_case **")
    st = fn(arg, p)
    if p[0] == ffi.NULL:
        check(st, lambda _h: b"out of memory", None)
    h = ffi.gc(p[0], lib.drillcpp_case_destroy)
    check(st, lib.drillcpp_case_errmsg, h, CaseError)
    return h


class Case:
    """A drilling case: sections (top to bottom), survey and the tables of
    docs/CASE_FILE.md. The object is the document: attributes of its tables
    are the keys as given (in the units of their names); the core supplies
    defaults and validates when the case is used (`build_handle`, `Simulator`,
    `Observer`) or when it is created from a file or a dict."""

    def __init__(self, sections: Iterable, survey, friction=None, top_drive=None, numerics=None, bit=None,
                 drilling=None, observer=None, axial=None):
        self.sections = list(sections)
        self.survey = survey
        self.friction = friction if friction is not None else Friction()
        self.top_drive = top_drive if top_drive is not None else TopDrive()
        self.numerics = numerics if numerics is not None else Numerics()
        self.bit = bit if bit is not None else Bit()
        self.drilling = drilling if drilling is not None else Drilling()
        self.observer = observer if observer is not None else ObserverSettings()
        self.axial = axial if axial is not None else AxialSettings()
        self._extra = {}   # tables the core does not know: passed on, so it names them

    # ---- files ----
    @classmethod
    def load(cls, path: str) -> "Case":
        """Reads a TOML case file through the core (drillcpp_case_load_file):
        errors name the file, line, table, key and value."""
        _load(lib.drillcpp_case_load_file, os.fsencode(path))
        try:
            with open(path, "rb") as f:
                d = tomllib.load(f)
        except (OSError, tomllib.TOMLDecodeError, UnicodeDecodeError) as e:
            raise CaseError(f"case file {path}: {e}") from None
        return cls._from_doc(d, os.path.dirname(os.path.abspath(path)))

    @classmethod
    def loads(cls, text: str, base_dir: str = ".") -> "Case":
        """A case from TOML text (a relative survey file is taken from base_dir)."""
        try:
            d = tomllib.loads(text)
        except tomllib.TOMLDecodeError as e:
            raise CaseError(f"case text is not valid TOML: {e}") from None
        return cls.from_dict(d, base_dir)

    @classmethod
    def from_dict(cls, d: dict, base_dir: str = ".") -> "Case":
        """A case from a TOML document as a dict; validated by the core's loader
        now (the document as TOML text: unknown tables and keys, two spellings of
        a value and both sides of a group are the loader's to refuse)."""
        case = cls._from_doc(d, base_dir)
        _load(lib.drillcpp_case_load_string, case.to_toml().encode())
        return case

    @classmethod
    def _from_doc(cls, d: dict, base_dir: str) -> "Case":
        if not isinstance(d, dict):
            raise CaseError(f"a case is a TOML table, got {type(d).__name__}")
        secs = d.get("section", [])
        secs = [Section._from_toml(s) if isinstance(s, dict) else s for s in (secs if isinstance(secs, list) else [secs])]
        sv = d.get("survey")
        survey = Survey._from_toml(dict(sv)) if isinstance(sv, dict) else sv
        if isinstance(survey, Survey) and isinstance(survey._values.get("file"), str):
            f = survey._values["file"]
            if f.strip() and not os.path.isabs(f):  # the core reads it relative to the case file
                survey._values["file"] = os.path.join(os.path.abspath(base_dir), f)
        kw = {name: (c._from_toml(d[name]) if isinstance(d[name], dict) else d[name])
              for name, c in _TABLES.items() if name in d}
        case = cls(sections=secs, survey=survey, **kw)
        case._extra = {k: v for k, v in d.items() if k not in ("section", "survey", *_TABLES)}
        return case

    def to_dict(self) -> dict:
        """The TOML document (only the keys that were given)."""
        def table(t):
            return t.to_dict() if isinstance(t, _Table) else t
        d = dict(copy.deepcopy(self._extra))
        d["section"] = [table(s) for s in self.sections]
        if self.survey is not None:
            d["survey"] = table(self.survey)
        for name in _TABLES:
            t = table(getattr(self, name))
            if t:
                d[name] = t
        return d

    def to_toml(self) -> str:
        """The case as a case file's TOML text (what Case.save writes and Case.loads reads)."""
        import tomli_w
        try:
            return tomli_w.dumps(self.to_dict())
        except TypeError as e:
            raise CaseError(f"the case holds a value TOML cannot write: {e}") from None

    def save(self, path: str) -> None:
        """Writes the case as a TOML file."""
        text = self.to_toml()
        with open(path, "w", encoding="utf-8") as f:
            f.write(text)

    def copy(self) -> "Case":
        """An independent copy."""
        return copy.deepcopy(self)

    def value(self, name: str):
        """The effective value of a case parameter "table.key" in the key's unit
        (the given value, or the core's default)."""
        table, _, key = name.partition(".")
        t = getattr(self, table, None) if table in _TABLES or table == "survey" else None
        if not isinstance(t, _Table):
            raise CaseError(f"no case table '{table}' (known: {', '.join(['survey', *_TABLES])})")
        return getattr(t, key)

    def __eq__(self, other) -> bool:
        return isinstance(other, Case) and self.to_dict() == other.to_dict()

    # ---- the C handle ----
    def build_handle(self):
        """A drillcpp_case* built from this case key by key (drillcpp_case_set_key:
        each value as given, in its key's unit, checked by the core as its loader
        checks it); freed by the garbage collector."""
        h = _new_case()
        for i, sec in enumerate(self.sections):
            sec = Section._from_toml(sec) if isinstance(sec, dict) else sec
            if not isinstance(sec, Section):
                raise CaseError(f"section[{i}] must be a Section ([[section]] table), got {type(sec).__name__}")
            check(lib.drillcpp_case_add_section(h, ffi.NULL, ffi.NULL), lib.drillcpp_case_errmsg, h, CaseError)
            _put(h, sec, i)
        if not self.sections:
            raise CaseError("the case needs at least one section ([[section]] table)")
        survey = Survey._from_toml(dict(self.survey)) if isinstance(self.survey, dict) else self.survey
        if not isinstance(survey, Survey):
            raise CaseError("the case needs a [survey] table (md_m, inclination_deg, azimuth_deg, or file)")
        _put(h, survey, 0)
        for name, cls in _TABLES.items():
            t = getattr(self, name)
            t = cls._from_toml(t) if isinstance(t, dict) else t
            if not isinstance(t, cls):
                raise CaseError(f"[{name}] must be a table ({cls.__name__}), got {type(t).__name__}")
            _put(h, t, 0)
        check(lib.drillcpp_case_validate(h), lib.drillcpp_case_errmsg, h, CaseError)
        return h


def _put(h, table: _Table, section: int) -> None:
    """Every value given in `table` into the case handle h, by its key's row."""
    where = f"section[{section}]" if table._table == "section" else f"[{table._table}]"
    for key, value in table._values.items():
        info, row = table._keys[key], _ROW[(table._table, key)]
        value = _plain(value)
        if isinstance(value, str) or (info.flags & F_ENUM and not isinstance(value, (list, dict))):
            st = lib.drillcpp_case_set_key_text(h, row, section, str(value).encode())
        elif key == "formations" and info.flags & F_LIST:
            st = _set_formations(h, value, f"{where} {key}")
        else:
            t, x = _numbers(value, info, f"{where} {key}")
            st = lib.drillcpp_case_set_key(h, row, section, len(x), t, x)
        check(st, lib.drillcpp_case_errmsg, h, CaseError)


def _numbers(value, info: KeyInfo, where: str):
    """(times or NULL, values) of a key's value: a number, [[time_s, value], ...]
    for a schedule, a list for a list key; CaseError for anything else."""
    if isinstance(value, bool) != bool(info.flags & F_BOOL):
        want = "true or false" if info.flags & F_BOOL else "a number"
        raise CaseError(f"{where} must be {want}, got {_kind(value)}", field=f"{info.table}.{info.key}")
    if isinstance(value, (int, float)):
        return ffi.NULL, ffi.new("double[]", [float(value)])
    try:
        if info.flags & F_SCHEDULE:
            pts = [(float(a), float(b)) for a, b in value] if isinstance(value, list) else None
            if pts:
                return ffi.new("double[]", [a for a, _ in pts]), ffi.new("double[]", [b for _, b in pts])
        elif info.flags & F_LIST and isinstance(value, list):
            return ffi.NULL, ffi.new("double[]", [float(v) for v in value])
    except (TypeError, ValueError):
        pass
    shape = "a list of numbers" if info.flags & F_LIST else \
        "a number or a non-empty list of [time_s, value] pairs" if info.flags & F_SCHEDULE else "a number"
    raise CaseError(f"{where} must be {shape}, got {_kind(value)}", field=f"{info.table}.{info.key}")


def _kind(v) -> str:
    return ("a boolean" if isinstance(v, bool) else "a number" if isinstance(v, (int, float)) else
            "a string" if isinstance(v, str) else "a list" if isinstance(v, list) else
            "a table" if isinstance(v, dict) else type(v).__name__)


def _set_formations(h, value, where: str) -> int:
    try:
        layers = np.array(value, dtype=float).reshape(-1, 3) if len(value) else np.empty((0, 3))
        if layers.shape[0] != len(value):
            raise ValueError
    except (TypeError, ValueError):
        raise CaseError(f"{where} must be a list of [top_md_m, specific_energy_Pa, contact_stress_Pa] triples",
                        field="bit.formations") from None
    cols = [np.ascontiguousarray(layers[:, k]) for k in range(3)]
    p = [ffi.cast("double *", ffi.from_buffer(c)) for c in cols]
    return lib.drillcpp_case_set_formations(h, len(layers), p[0], p[1], p[2])
