"""docs/CASE_FILE.md, generated from the core's parameter table.

    python -m drillcpp.reference > docs/CASE_FILE.md     # write the reference
    python -m drillcpp.reference --check docs/CASE_FILE.md  # exit 1 when it is stale

Every key, unit, default, range, enum choice, field-unit spelling and doc line
comes from ``drillcpp.case.KEYS`` (the rows of ``cpp/params.def`` read through
``drillcpp_key_*``), the either/or groups from ``drillcpp.case.GROUPS`` (its
GROUP_ROWs, ``drillcpp_group_text``) and the tables from ``drillcpp.case.TABLES``.
Only the prose around the tables is written here. The worked example is loaded by the core while the
reference is generated, so a reference with an example the core refuses is
never written.
"""
from __future__ import annotations

import argparse
import difflib
import math
import sys
from typing import Iterable

from . import case as _case
from .case import KEYS, KeyInfo

GENERATOR = "python -m drillcpp.reference"

# Flag bits (DRILLCPP_KEYFLAG_*), from the library.
_lib = _case.lib
F_INT = _lib.DRILLCPP_KEYFLAG_INT
F_ENUM = _lib.DRILLCPP_KEYFLAG_ENUM
F_TEXT = _lib.DRILLCPP_KEYFLAG_TEXT
F_SCHEDULE = _lib.DRILLCPP_KEYFLAG_SCHEDULE
F_OPEN_MIN = _lib.DRILLCPP_KEYFLAG_OPEN_MIN
F_OPTIONAL = _lib.DRILLCPP_KEYFLAG_OPTIONAL
F_ALT = _lib.DRILLCPP_KEYFLAG_ALT
F_LIST = _lib.DRILLCPP_KEYFLAG_LIST
DOMAIN_SECTION = _lib.DRILLCPP_DOMAIN_SECTION

# Python class of each table (drillcpp.Section, ...), for the "in Python" line.
_CLASSES = _case._CLASSES

# Header names the survey CSV reader accepts besides the keys' own names
# (cpp/survey_csv.cpp); the keys themselves come from the table.
_CSV_ALIASES = {"inclination_deg": ("inc_deg", "incl_deg"), "azimuth_deg": ("azi_deg", "az_deg")}

EXAMPLE = '''\
# 10000 ft of string in field units, building to 30 deg; started at 60 rpm
# off bottom, then drilling at 50 ft/h with 25 klbf on the bit.
[[section]]
name = "drill pipe 5in"
length_ft = 9300
od_in = 5.0
id_in = 4.276
contact_od_in = 6.625            # tool joints touch the wall
# shear_modulus_Pa and density_kg_m3 left out: steel

[[section]]
name = "collars 6.75in"
length_ft = 700
od_in = 6.75
id_in = 2.8125

[survey]
md_ft = [0, 2000, 5000, 12000]
inclination_deg = [0, 0, 30, 30]
azimuth_deg = [0, 0, 45, 45]

[friction]
normal_force = "soft-string"
mud_density_ppg = 10.5
mu_static = 0.35
mu_kinetic = 0.25

[top_drive]
setpoint_rpm = [[0, 0], [10, 60]]  # ramp to 60 rpm in 10 s, then held

[numerics]
cell_size_m = 5.0                  # instead of cells
duration_s = 120

[bit]
a1_N = 2.0e6
a2_Nm = 4.0e3

[drilling]
hole_depth_ft = 10000.5            # the bit (at the string length) is 0.5 ft off bottom
rop_ft_h = [[0, 0], [60, 0], [70, 50]]
wob_klbf = [[0, 0], [60, 0], [70, 25]]

[observer]
mu_static = 0.3                    # initial estimates
mu_kinetic = 0.2
'''


# Mistakes whose messages the reference shows: each replaces one line of
# _MINIMAL (the core's message, read at generation time).
_MINIMAL = """\
[[section]]
length_m = 3000
od_in = 5.0
id_in = 4.276
[survey]
md_m = [0, 4000]
inclination_deg = [0, 0]
azimuth_deg = [0, 0]
"""
_MISTAKES = [
    ("od_in = 5.0", "od_m = 5.0", "an outer diameter in inches under a metre key"),
    ("od_in = 5.0", "od_in = \"5in\"", "a unit in the value"),
    ("od_in = 5.0", "od_in = 5.0\nod_m = 0.127", "one value in two spellings"),
    ("length_m = 3000", "lenght_m = 3000", "a misspelt key"),
    ("azimuth_deg = [0, 0]", "azimuth_deg = [0, 0]\n[numerics]\ncells = 500\ncell_size_m = 5",
     "an either/or rule"),
    ("azimuth_deg = [0, 0]", "azimuth_deg = [0, 0]\n[top_drive]\nsetpoint_rpm = [[0, 0], [0, 60]]",
     "a schedule whose times do not increase"),
]


def _messages() -> list[str]:
    """The core's message for each of _MISTAKES (loaded as text; the source shown as case.toml)."""
    _case.Case.loads(_MINIMAL)  # the minimal case itself loads
    lines = ["| mistake | message |", "|---|---|"]
    for old, new, what in _MISTAKES:
        assert old in _MINIMAL, old
        try:
            _case._load(_lib.drillcpp_case_load_string, _MINIMAL.replace(old, new, 1).encode())
        except _case.CaseError as e:
            msg = str(e).replace("<string>:", "case.toml:", 1).replace("|", "\\|")
        else:
            raise AssertionError(f"the core accepted the mistake '{what}'")
        lines.append(f"| {what} (`{new.splitlines()[-1]}`) | `{msg}` |".replace("|`", "| `"))
    return lines


def fmt(v: float) -> str:
    """A number as a case file would write it: 7850, 0.02, 7.93e10, 2e6."""
    if v == 0:
        return "0"
    text = f"{v:.6g}"
    if "e" in text:
        mant, exp = text.split("e")
        return f"{mant}e{int(exp)}"
    return text


def _code(s: str) -> str:
    return f"`{s}`"


def _unit(k: KeyInfo) -> str:
    if k.flags & F_ENUM:
        return "(choice)"
    if k.flags & F_TEXT:
        return "(text)"
    return k.unit or "–"


def _required(k: KeyInfo) -> bool:
    """A [[section]] value with no default must be given (in one of its spellings)."""
    return (k.domain == DOMAIN_SECTION and not k.flags & (F_ALT | F_TEXT | F_OPTIONAL)
            and math.isnan(k.default))


def _default(k: KeyInfo) -> str:
    if k.flags & F_ALT:
        return f"see {_code(k.primary)}"
    if k.flags & F_ENUM:
        return _code(f'"{k.choices[int(k.default)]}"')
    if math.isnan(k.default):
        if _required(k):
            return "**required**"
        if k.flags & F_LIST and k.table == "survey":
            return "required (or `file`)"
        return "not set"
    if k.flags & F_OPTIONAL and k.default == 0:
        return "0 (not set)"
    return fmt(k.default)


def _range(k: KeyInfo) -> str:
    if k.flags & F_ENUM:
        return ", ".join(_code(f'"{c}"') for c in k.choices)
    if k.flags & F_TEXT:
        return "a string in quotes"
    lo = ("> " if k.flags & F_OPEN_MIN else "≥ ") + fmt(k.minimum)
    text = f"{lo}, ≤ {fmt(k.maximum)}"
    if k.flags & F_INT:
        text = "whole number " + text
    if k.flags & F_OPTIONAL:
        text = "0 (not set) or " + text
    if k.flags & F_LIST:
        text = "list, each " + text
    if k.flags & F_SCHEDULE:
        text = "values " + text
    return text


def _meaning(k: KeyInfo) -> str:
    doc = k.doc[0].upper() + k.doc[1:] if k.doc else ""
    parts = []
    if k.flags & F_ALT:
        parts.append(f"Field-unit spelling of {_code(k.primary)} ({_factor(k)}); never both.")
    parts.append(doc.rstrip(".") + ".")
    if k.flags & F_SCHEDULE and not k.flags & F_ALT:
        parts.append("Schedule.")
    if k.hint and not k.flags & F_ALT:
        parts.append(f"Beyond the maximum the message says: “{k.hint}”.")
    return " ".join(parts).replace("|", "\\|")


def _factor(k: KeyInfo) -> str:
    """How a field-unit spelling converts: "`od_m` = `od_in` × 0.0254"."""
    p = _key(k.table, k.primary)
    return f"{_code(p.key)} = {_code(k.key)} × {fmt(k.scale / p.scale)}"


def _tables() -> list[str]:
    """The tables with keys, in the core's order ("section" is [[section]])."""
    return [t for t in _case.TABLES if any(k.table == t for k in KEYS)]


def _heading(table: str) -> str:
    return f"[[{table}]]" if table == "section" else f"[{table}]"


def _key_table(keys: list[KeyInfo]) -> list[str]:
    lines = ["| key | unit | default | valid range | meaning |", "|---|---|---|---|---|"]
    for k in keys:
        lines.append(f"| {_code(k.key)} | {_unit(k)} | {_default(k)} | {_range(k)} | {_meaning(k)} |")
    return lines


def _keys_of(table: str) -> list[KeyInfo]:
    return [k for k in KEYS if k.table == table]


def _key(table: str, key: str) -> KeyInfo:
    for k in KEYS:
        if k.table == table and k.key == key:
            return k
    raise KeyError(f"{table}.{key} is not in the parameter table")


def _spellings(k: KeyInfo) -> list[KeyInfo]:
    """The field-unit spellings of a primary key."""
    return [a for a in KEYS if a.flags & F_ALT and a.table == k.table and a.primary == k.key]


def _names(keys: Iterable[str]) -> str:
    keys = [_code(k) for k in keys]
    return keys[0] if len(keys) == 1 else ", ".join(keys[:-1]) + " and " + keys[-1]


def _group(table: str, group: Iterable[str]) -> str:
    """Keys of an either/or group in the table's order; a field-unit spelling
    folded into its primary key ("`md_m` (or `md_ft`)")."""
    keys = [k for k in KEYS if k.table == table and k.key in group]
    names = {k.key for k in keys}
    unknown = set(group) - names
    if unknown:
        raise KeyError(f"either/or rule of [{table}] names keys not in the table: {sorted(unknown)}")
    shown = []
    for k in keys:
        if k.flags & F_ALT and k.primary in names:
            continue
        alts = [a.key for a in _spellings(k) if a.key in names]
        shown.append(_code(k.key) + (" (or " + " or ".join(_code(a) for a in alts) + ")" if alts else ""))
    return _names_plain(shown)


def _names_plain(items: list[str]) -> str:
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def _either_or() -> list[str]:
    """The either/or rules: the core's groups (drillcpp.case.GROUPS)."""
    return [f"* {_heading(g.table)}: {_group(g.table, g.first)} **or** {_group(g.table, g.second)}, not both."
            for g in _case.GROUPS]


def _alt_rules() -> list[str]:
    lines = []
    for k in KEYS:
        if k.flags & F_ALT:
            continue
        alts = _spellings(k)
        if alts:
            spelled = "; ".join(f"{_code(a.key)} ({a.unit}): {_factor(a)}" for a in alts)
            lines.append(f"| {_heading(k.table)} | {_code(k.key)} ({k.unit}) | {spelled} |")
    return ["| table | key | field-unit spellings |", "|---|---|---|", *lines]


def _required_rules() -> list[str]:
    sec = [k for k in _keys_of("section") if _required(k)]
    need = []
    for k in sec:
        alts = _spellings(k)
        need.append(_code(k.key) + (" (or " + " or ".join(_code(a.key) for a in alts) + ")" if alts else ""))
    survey_lists = [k for k in _keys_of("survey") if k.flags & F_LIST and not k.flags & F_ALT]
    file_key = [k for k in _keys_of("survey") if k.flags & F_TEXT]
    return [
        f"* At least one `[[section]]`; each needs {', '.join(need)}.",
        f"* A `[survey]`: the lists {_names(k.key for k in survey_lists)} (one value per station, the same "
        f"length), or {_code(file_key[0].key) if file_key else 'a file'} alone.",
        "* Everything else has a default (the tables below); a table may be left out.",
    ]


def _steel() -> list[str]:
    g = _key("section", "shear_modulus_Pa")
    rho = _key("section", "density_kg_m3")
    return [f"Sections are steel unless they say otherwise: {_code(g.key)} defaults to {fmt(g.default)} {g.unit} "
            f"and {_code(rho.key)} to {fmt(rho.default)} {rho.unit}. Aluminium or titanium pipe, or a "
            f"model calibrated to a measured wave speed, gives both."]


def _survey_csv() -> list[str]:
    md = _key("survey", "md_m")
    md_alts = _spellings(md)
    inc = _key("survey", "inclination_deg")
    azi = _key("survey", "azimuth_deg")
    f = _key("survey", "file")

    def names(k: KeyInfo) -> str:
        out = _code(k.key)
        al = _CSV_ALIASES.get(k.key, ())
        return out + (f" (also {', '.join(_code(a) for a in al)})" if al else "")

    md_names = " or ".join([_code(md.key)] + [f"{_code(a.key)} (× {fmt(a.scale / md.scale)})" for a in md_alts])
    return [
        f"`[survey] {f.key} = \"stations.csv\"` reads the stations from a CSV file instead of the lists; it takes "
        "no other key. A relative path is read from the case file's directory "
        "(`drillcpp_case_load_string` and `Case.loads`: from the current directory, or `base_dir`).",
        "",
        "* **With a header line** (its first cell is not a number) the columns are found **by name**, in any "
        "order, names case-insensitive, other columns ignored:",
        f"  measured depth {md_names}; inclination {names(inc)}; azimuth {names(azi)}; all angles in degrees.",
        "  A depth in another unit (`md_yd`, `md`) or angles not in degrees are errors naming the column, "
        "and so is a column given twice (`md_m` and `md_ft`).",
        "* **Without a header** the first three columns are md [m], inclination [deg], azimuth [deg], by position.",
        "* Lines starting with `#` and blank lines are skipped; cells may be quoted; CRLF line ends and a UTF-8 "
        "byte-order mark are accepted. Every station needs three finite numbers (the message names the line).",
        f"* At least two stations, measured depth strictly increasing, inclination in [{fmt(inc.minimum)}, "
        f"{fmt(inc.maximum)}] deg (as for the lists).",
        "",
        "```",
        f"# stations.csv",
        f"{md_alts[0].key if md_alts else md.key},inclination_deg,azimuth_deg,tvd_ft",
        "0,0,0,0",
        "2000,0,0,2000",
        "5000,30,45,4860",
        "```",
    ]


def _schedules() -> list[str]:
    sched = [k for k in KEYS if k.flags & F_SCHEDULE and not k.flags & F_ALT]
    listed = ", ".join(f"{_code(k.key)} ({_heading(k.table)})" for k in sched)
    return [
        f"The schedules {listed} (and their field-unit spellings) take either",
        "",
        "* **a number**: the value held for all time (`setpoint_rpm = 60`), or",
        "* **a list of `[time_s, value]` pairs**: `setpoint_rpm = [[0, 0], [5, 60]]` (time in s, value in the "
        "key's unit), times strictly increasing, at least one pair; piecewise linear between the points and held "
        "before the first and after the last.",
        "",
        "Every value of a schedule is checked against the key's range; times must be finite.",
    ]


def render() -> str:
    """The whole reference as Markdown."""
    _case.Case.loads(EXAMPLE)  # the example must load through the core (raises CaseError otherwise)
    out = [
        "# Case files: the reference",
        "",
        f"<!-- generated by `{GENERATOR} > docs/CASE_FILE.md` from the core's parameter table "
        "(cpp/params.def); do not edit by hand: tests/test_case_reference.py fails when it is stale -->",
        "",
        "A case is a TOML file (UTF-8) read by the C core (`drillcpp_case_load_file`, `drillcpp simulate "
        "CASE.toml`, `drillcpp.Case.load`): the same file gives the same run from C, Python and the CLI. "
        "Every key carries its unit in its name (`length_m`, `od_in`, `setpoint_rpm`, `wob_kN`); inside the "
        "core everything is SI. Unknown tables and unknown keys are errors (the message lists the known ones), "
        "and every error is one line naming the file, the line, the table, the key, the value with its unit "
        "and, where one is likely, the mistake (examples under [Errors](#errors)).",
        "",
        "Tables: " + ", ".join(_code(_heading(t)) for t in _tables()) + ".",
        "",
        "## Rules",
        "",
        "### What a case needs",
        "",
        *_required_rules(),
        "",
        "### Either/or",
        "",
        *_either_or(),
        "* A value and its field-unit spelling, never both (`od_m` and `od_in` in one section is an error); "
        "the spellings are:",
        "",
        *_alt_rules(),
        "",
        "A field-unit spelling is converted to SI when read and checked against the same range as its "
        "primary key (shown in the spelling's unit below).",
        "",
        "### Numbers",
        "",
        "* Values are TOML numbers: `5`, `5.0`, `79.3e9`; never strings with units (`\"5in\"` is an error).",
        "* *whole number*: an integer (`cells = 1000`; `1000.0` also passes, `1000.5` does not).",
        "* *0 (not set)*: the value 0 means \"not given\" or \"computed\" (for example `contact_radius_m = 0`: "
        "od/2).",
        "* Ranges are checked when the file is read, and so are relations between values such as "
        "`mu_kinetic ≤ mu_static` and a bit depth at least the string length; the survey covering the string "
        "and the grid are checked when a simulator or observer is built from the case (`drillcpp_sim_create`, "
        "`drillcpp_obs_create`; `Simulator`, `Observer` in Python).",
        "",
        "### Schedules",
        "",
        *_schedules(),
        "",
        "### Steel defaults",
        "",
        *_steel(),
        "",
    ]
    for t in _tables():
        keys = _keys_of(t)
        cls = _CLASSES.get(t)
        doc = (cls.__doc__ or "").strip().splitlines()[0] if cls is not None else ""
        out += [f"## {_heading(t)}", ""]
        if doc:
            out += [doc, ""]
        if cls is not None:
            out += [f"Python: `drillcpp.{cls.__name__}(...)`, keyword arguments named as the keys.", ""]
        if t == "section":
            out += ["One table per section, from the top drive down; the string's length is the sum of "
                    "`length_m`.", ""]
        rules = [r for r in _either_or() if r.startswith(f"* {_heading(t)}:")]
        if rules:
            out += [r.replace(f"* {_heading(t)}: ", "Give ", 1) for r in rules] + [""]
        if t == "bit":
            phys = [k.key for k in keys if not k.flags & F_ALT and any(
                k.key in g.second for g in _case.GROUPS if g.table == "bit")]
            out += [f"The physical bit and rock data go together (all of {_names(phys)}); the core computes "
                    "a1 = π a² ε and a2 = μγ a² l σ from them (docs/MODEL.md §8). With neither given, "
                    f"a1_N = a2_Nm = 0: no torque at the bit. {_code(phys[0])} alone is a bit size: an observer's "
                    "case takes it (the observer estimates a1 and a2 itself), a simulator refuses it, naming the "
                    "keys it needs.", ""]
        if t == "observer":
            out += ["These are the observer's settings, not the truth: the side friction and bit of the model "
                    "being simulated are in [friction] and [bit] (docs/OBSERVER.md).", ""]
        out += _key_table(keys) + [""]
        if t == "survey":
            out += ["### Survey CSV files", "", *_survey_csv(), ""]
    out += [
        "## Errors",
        "",
        "A refused case gets one line from the core: `drillcpp_case_errmsg` of the handle that "
        "`drillcpp_case_load_file` returns even on failure, `CaseError` in Python, `drillcpp: error: ...` from "
        "the CLI. For a minimal case (one section given in inches, a two-station survey) with one mistake:",
        "",
        *_messages(),
        "",
        "## A worked example",
        "",
        "Field units throughout (each key converted to SI by the core); the core loads this example every time "
        "the reference is generated.",
        "",
        "```toml",
        EXAMPLE.rstrip("\n"),
        "```",
        "",
        "In Python: `drillcpp.Case.load(\"example.toml\")`; `case.value(\"numerics.sample_s\")` gives "
        "the effective value of a key (here the default, 0.01 s).",
        "",
    ]
    return "\n".join(out)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(prog=GENERATOR, description="Write docs/CASE_FILE.md from the parameter table.")
    ap.add_argument("--check", metavar="FILE", help="exit 1 if FILE differs from what would be generated")
    args = ap.parse_args(argv)
    text = render()
    if args.check:
        try:
            with open(args.check, encoding="utf-8") as f:
                have = f.read()
        except OSError as e:
            print(f"{GENERATOR}: cannot read {args.check}: {e}", file=sys.stderr)
            return 1
        if have != text:
            diff = difflib.unified_diff(have.splitlines(), text.splitlines(), args.check, "generated", lineterm="",
                                        n=1)
            sys.stderr.write("\n".join(list(diff)[:40]) + "\n")
            print(f"{GENERATOR}: {args.check} is stale: run `{GENERATOR} > {args.check}`", file=sys.stderr)
            return 1
        return 0
    sys.stdout.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
