"""Random cases through the whole stack: each either raises DrillcppError with a
message or runs with finite outputs. A crash would take pytest down; a hang
would hit the timeout of the run below (short runs only).

Every key of every table of the case is a target (docs/CASE_FILE.md, the
core's parameter table): numbers get special values (NaN, inf, negative,
tiny, huge) or are scaled, any key a value of the wrong type, enums and booleans get a choice or a wrong type,
texts odd strings, lists and schedules one entry changed."""
import math

import numpy as np
import pytest

import drillcpp as dc
from drillcpp.case import F_BOOL, F_ENUM, F_INT, F_LIST, F_SCHEDULE, F_TEXT, KEYS
from conftest import well_b_case

SPECIAL = [math.nan, math.inf, -math.inf, -1.0, 0.0, 1e-12, 1e12, 1e300]
TEXTS = ["", "a\"b", "x\ny", "\u00fc\u2206", "/nonexistent/survey.csv", "[x]\nk = 1"]
ODD = ["1.0", True, [1.0], {"x": 1.0}, [[0.0, 1.0], [1.0]]]  # a value of the wrong TOML type


def tables(case):
    """The case's table objects: each section, the survey and the other tables."""
    return [*case.sections, case.survey, case.friction, case.top_drive, case.numerics, case.bit, case.drilling,
            case.observer, case.axial]


def fields(case):
    """(table object, key) for every key of every table of the case."""
    return [(t, k) for t in tables(case) for k in type(t)._keys]


def number(old, rng):
    if rng.random() < 0.5:
        return SPECIAL[int(rng.integers(len(SPECIAL)))]
    base = old if isinstance(old, (int, float)) and not isinstance(old, bool) else 1.0
    return base * float(10 ** rng.uniform(-3, 3))


def mutated(obj, f, rng):
    """A new value for key f of the table obj."""
    info = type(obj)._keys[f]
    old = getattr(obj, f)
    if rng.random() < 0.1:
        return ODD[int(rng.integers(len(ODD)))]
    if info.flags & F_ENUM:
        return [*info.choices, "nonsense", 1][int(rng.integers(len(info.choices) + 2))]
    if info.flags & F_BOOL:
        return [True, False, 2, "yes"][int(rng.integers(4))]
    if info.flags & F_TEXT:
        return TEXTS[int(rng.integers(len(TEXTS)))]
    if info.flags & (F_LIST | F_SCHEDULE):
        if not isinstance(old, list) or not old:
            return [number(old, rng)] if info.flags & F_LIST else number(old, rng)
        new = [list(x) if isinstance(x, list) else x for x in old]
        i = int(rng.integers(len(new)))
        if isinstance(new[i], list) and new[i]:
            j = int(rng.integers(len(new[i])))
            new[i][j] = number(new[i][j], rng)
        else:
            new[i] = number(new[i], rng)
        return new
    new = number(old, rng)
    if info.flags & F_INT:
        new = int(min(max(new, -5), 3000)) if math.isfinite(new) else 0
    return new


def base_case(cells):
    case = well_b_case(cells=cells)
    case.drilling = dc.Drilling(rop_m_h=[[0.0, 0.0], [0.2, 20.0]], wob_kN=50.0, bit_depth_m=2500.0,
                                hole_depth_m=2500.01)
    case.bit = dc.Bit(a1_N=2e6, a2_Nm=4e3)
    return case


def test_every_table_and_key_is_a_target():
    """The walk covers every key of every table the core knows (KEYS), once per
    section: a walk that misses a table (it once saw only the sections' 16
    fields) fails here."""
    case = base_case(100)
    targets = fields(case)
    seen = {}
    for obj, f in targets:
        name = type(obj)._table
        seen.setdefault(name, []).append(f)
    by_table = {}
    for k in KEYS:
        by_table.setdefault(k.table, []).append(k.key)
    assert set(seen) == set(by_table)
    for name, keys in by_table.items():
        copies = len(case.sections) if name == "section" else 1
        assert sorted(seen[name]) == sorted(keys * copies), name
    assert len(targets) == len(KEYS) + (len(case.sections) - 1) * len(by_table["section"])
    assert len(targets) > 100


@pytest.mark.filterwarnings("ignore::drillcpp.DrillcppWarning")  # a fuzzed grid's resolution warning is expected
@pytest.mark.parametrize("seed", range(int(__import__("os").environ.get("FUZZ_CASES", 120))))
def test_random_case_errors_or_runs(seed):
    rng = np.random.default_rng(seed)
    case = base_case(int(rng.integers(20, 400)))
    targets = fields(case)
    try:
        for _ in range(int(rng.integers(1, 4))):
            obj, f = targets[int(rng.integers(len(targets)))]
            setattr(obj, f, mutated(obj, f, rng))  # reading a survey key reads its file: may raise
        with dc.Simulator(case) as sim:
            if sim.info("nodes") > 200000:
                return  # a valid but large grid: not what this test is about
            out = sim.run(20)
        with dc.Observer(case) as obs:
            meas = np.full((20, 8), np.nan)
            meas[:, 0], meas[:, 1], meas[:, 2], meas[:, 3] = out[:, 0], out[:, 1], out[:, 2], out[:, 6]
            est = obs.run(meas)
    except dc.DrillcppError as e:
        assert str(e), "an error must carry a message"
        return
    assert np.all(np.isfinite(out[:, :11][:, [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]]))
    assert np.all(np.isfinite(est[:, :9]))
