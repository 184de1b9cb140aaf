"""Issue 20 part 2, "one owner per rule": the parameter table (cpp/params.def)
carries the groups of keys that exclude each other, the tables, the unit
factors and the columns; errors carry their field through the ABI
(drillcpp_*_errfield); Python builds a case key by key (drillcpp_case_set_key)
with no TOML in between; a bit size alone serves an observer (issue 19).
Everything through the real library (cffi), no mocks."""
import math
import sys

import numpy as np
import pytest

import drillcpp as dc
from drillcpp import case as case_mod
from drillcpp import reference
from drillcpp._ffi import ffi, lib

from conftest import well_b_case

MINIMAL = reference._MINIMAL  # one section given in inches, a two-station survey


def new_case():
    p = ffi.new("drillcpp_case **")
    assert lib.drillcpp_case_create(p) == lib.DRILLCPP_OK
    return ffi.gc(p[0], lib.drillcpp_case_destroy)


def text(p):
    return ffi.string(p).decode()


def row(table, key):
    return next(i for i, k in enumerate(case_mod.KEYS) if (k.table, k.key) == (table, key))


def set_key(h, table, key, value, section=0):
    return lib.drillcpp_case_set_key(h, row(table, key), section, 1, ffi.NULL, ffi.new("double[]", [value]))


def get(h, pid):
    v = ffi.new("double *")
    assert lib.drillcpp_case_get(h, pid, v) == lib.DRILLCPP_OK
    return v[0]


# ---- the field of an error, through the ABI ----

def test_case_errfield_names_the_key_as_given():
    h = new_case()
    assert text(lib.drillcpp_case_errfield(h)) == ""
    assert lib.drillcpp_case_set(h, lib.DRILLCPP_P_MU_STATIC, -1.0) == lib.DRILLCPP_ERR_INVALID
    assert text(lib.drillcpp_case_errfield(h)) == "friction.mu_static"
    # a field-unit spelling is named as given, with its unit in the message
    assert lib.drillcpp_case_add_section(h, b"pipe", ffi.NULL) == lib.DRILLCPP_OK
    assert set_key(h, "section", "od_in", 500.0) == lib.DRILLCPP_ERR_INVALID
    assert text(lib.drillcpp_case_errfield(h)) == "section[0].od_in"
    assert "section[0] (pipe).od_in = 500 in is beyond" in text(lib.drillcpp_case_errmsg(h))
    # a failure that names no value clears the field
    assert lib.drillcpp_case_set(h, 9999, 1.0) == lib.DRILLCPP_ERR_INVALID
    assert text(lib.drillcpp_case_errfield(h)) == ""
    assert text(lib.drillcpp_case_errfield(ffi.NULL)) == ""


def test_loader_errors_carry_the_field():
    p = ffi.new("drillcpp_case **")
    st = lib.drillcpp_case_load_string(MINIMAL.replace("od_in = 5.0", "od_m = 5.0").encode(), p)
    h = ffi.gc(p[0], lib.drillcpp_case_destroy)
    assert st == lib.DRILLCPP_ERR_INVALID
    assert text(lib.drillcpp_case_errfield(h)) == "section[0].od_m"
    st = lib.drillcpp_case_load_string((MINIMAL + "[drilling]\nwob_klbf = -1\n").encode(), p)
    h = ffi.gc(p[0], lib.drillcpp_case_destroy)
    assert st == lib.DRILLCPP_ERR_INVALID and text(lib.drillcpp_case_errfield(h)) == "drilling.wob_klbf"


def test_sim_and_obs_errfields_name_the_row_value():
    c = well_b_case(cells=200)
    with dc.Simulator(c) as sim:
        rows = np.array([[6.0, 0.0, 0.0], [6.0, 2.0, 0.0]])  # 2 m/s: m/h given as m/s?
        with pytest.raises(dc.InvalidInputError, match=r"inputs\[1\]\.rop_m_s = 2 m/s is beyond 1 m/s \(3600 m/h\)") as e:
            sim.run(2, inputs=rows)
        assert e.value.field == "inputs[1].rop_m_s"
        assert text(lib.drillcpp_sim_errfield(sim._h)) == "inputs[1].rop_m_s"
    with dc.Observer(c) as obs:
        with pytest.raises(dc.InvalidInputError, match="backwards") as e:
            obs.run(np.array([[1.0, 0.0, 0.0], [0.5, 0.0, 0.0]]))
        assert text(lib.drillcpp_obs_errfield(obs._h)) == "measurements[1].t_s" == e.value.field


def test_python_errors_take_the_field_from_the_library():
    c = well_b_case(cells=200)
    c.sections[1].od_in = 500.0  # a diameter in mm under an inch key
    with pytest.raises(dc.CaseError, match=r"od_in = 500 in is beyond") as e:
        dc.Simulator(c)
    assert e.value.field == "section[1].od_in"
    c = well_b_case(cells=200)
    c.friction.mu_kinetic = 0.5  # a relation, checked when the case is complete
    with pytest.raises(dc.CaseError, match="must not exceed mu_static") as e:
        c.build_handle()
    assert e.value.field == "friction.mu_kinetic"


# ---- the groups of keys that exclude each other ----

def test_groups_come_from_the_library():
    groups = [(text(lib.drillcpp_group_text(i, lib.DRILLCPP_GROUPTEXT_TABLE)),
               text(lib.drillcpp_group_text(i, lib.DRILLCPP_GROUPTEXT_FIRST)).split(),
               text(lib.drillcpp_group_text(i, lib.DRILLCPP_GROUPTEXT_SECOND)).split())
              for i in range(lib.drillcpp_group_count())]
    assert [g.table for g in case_mod.GROUPS] == [t for t, _, _ in groups]
    assert ("numerics", ["cells"], ["cell_size_m"]) in groups
    for g, (_, first, second) in zip(case_mod.GROUPS, groups):
        assert set(first) <= g.first and set(second) <= g.second  # plus their spellings
    bit = next(g for g in case_mod.GROUPS if g.table == "bit")
    assert "diameter_in" in bit.second and "a1_N" in bit.first
    assert lib.drillcpp_group_text(lib.drillcpp_group_count(), 0) == ffi.NULL


@pytest.mark.parametrize("g", case_mod.GROUPS, ids=[g.table for g in case_mod.GROUPS])
def test_the_loader_refuses_both_sides_of_every_group(g):
    def line(key):
        k = next(k for k in case_mod.KEYS if (k.table, k.key) == (g.table, key))
        value = "[0, 1200]" if k.flags & lib.DRILLCPP_KEYFLAG_LIST else '"x.csv"' if k.flags & lib.DRILLCPP_KEYFLAG_TEXT else "1"
        return f"{key} = {value}"
    a, b = sorted(g.first)[0], sorted(g.second)[0]
    if g.table == "survey":
        doc = MINIMAL.replace("[survey]\n", f"[survey]\n{line(a)}\n")
    else:
        doc = MINIMAL + f"[{g.table}]\n{line(a)}\n{line(b)}\n"
    with pytest.raises(dc.CaseError, match=rf"\[{g.table}\] {g.rule.replace('.', '[.]')}"):
        dc.Case.loads(doc)


def test_a_c_setter_clears_the_other_side():
    h = new_case()
    assert lib.drillcpp_case_set(h, lib.DRILLCPP_P_CELL_SIZE, 2.0) == lib.DRILLCPP_OK
    assert get(h, lib.DRILLCPP_P_CELLS) == 0
    assert lib.drillcpp_case_set(h, lib.DRILLCPP_P_CELLS, 500) == lib.DRILLCPP_OK
    assert get(h, lib.DRILLCPP_P_CELL_SIZE) == 0


def test_a1_after_the_physical_bit_clears_it():
    """Bug: setting a1 through the C setters after the physical bit kept the
    physical data (the simulator then ran a1 with a2 = 0 while the case still
    reported the bit's radius); the group now clears the other side."""
    h = new_case()
    for pid, v in ((lib.DRILLCPP_P_BIT_RADIUS, 0.1), (lib.DRILLCPP_P_BIT_EPS, 6e7), (lib.DRILLCPP_P_BIT_MU_GAMMA, 0.6),
                   (lib.DRILLCPP_P_BIT_WEAR_FLAT, 0.01), (lib.DRILLCPP_P_BIT_SIGMA, 6e7)):
        assert lib.drillcpp_case_set(h, pid, v) == lib.DRILLCPP_OK
    assert lib.drillcpp_case_set(h, lib.DRILLCPP_P_BIT_A1, 2e6) == lib.DRILLCPP_OK
    assert math.isnan(get(h, lib.DRILLCPP_P_BIT_RADIUS)) and math.isnan(get(h, lib.DRILLCPP_P_BIT_SIGMA))
    assert get(h, lib.DRILLCPP_P_BIT_A1) == 2e6


def test_python_drops_the_other_side_of_a_group():
    b = dc.Bit(a1_N=1e6, a2_Nm=2e3)
    b.diameter_in = 8.5
    assert not b.is_set("a1_N") and not b.is_set("a2_Nm") and b.radius_m == pytest.approx(8.5 * 0.0254 / 2)


# ---- a bit size alone (issue 19) ----

def test_a_bit_radius_alone_serves_an_observer():
    c = well_b_case(cells=200)
    c.bit = dc.Bit(radius_m=0.108)
    with dc.Observer(c) as obs:
        obs.run(np.array([[0.01, 0.0, 0.0], [0.02, 0.0, 0.0]]))
    with pytest.raises(dc.InvalidInputError, match="radius_m alone serves an observer.*physical parameters need") as e:
        dc.Simulator(c)
    assert e.value.field == "bit.specific_energy_Pa"


def test_a_bit_diameter_in_inches_loads_for_an_observer(tmp_path):
    path = tmp_path / "obs.toml"
    path.write_text(MINIMAL + "[bit]\ndiameter_in = 8.5\n")
    c = dc.Case.load(str(path))
    assert c.bit.radius_m == pytest.approx(0.10795)
    h = c.build_handle()
    assert get(h, lib.DRILLCPP_P_BIT_RADIUS) == pytest.approx(0.10795)
    with dc.Observer(c):
        pass
    p = ffi.new("drillcpp_case **")
    assert lib.drillcpp_case_load_file(str(path).encode(), p) == lib.DRILLCPP_OK
    h = ffi.gc(p[0], lib.drillcpp_case_destroy)
    s = ffi.new("drillcpp_sim **")
    assert lib.drillcpp_sim_create(h, s) == lib.DRILLCPP_ERR_INVALID and s[0] == ffi.NULL
    assert "a simulator needs the bit law" in text(lib.drillcpp_case_errmsg(h))


def test_part_of_the_physical_bit_is_refused_through_the_setters_too():
    """Bug: through the C setters a partial physical bit (eps without a radius)
    was accepted and silently ignored (the bit law a1 = a2 = 0); only the
    case-file loader refused it."""
    c = well_b_case(cells=200)
    h = c.build_handle()
    assert lib.drillcpp_case_set(h, lib.DRILLCPP_P_BIT_EPS, 6e7) == lib.DRILLCPP_OK
    s = ffi.new("drillcpp_sim **")
    assert lib.drillcpp_sim_create(h, s) == lib.DRILLCPP_ERR_INVALID
    assert "the physical parameters need radius_m" in text(lib.drillcpp_case_errmsg(h))
    assert text(lib.drillcpp_case_errfield(h)) == "bit.radius_m"
    with pytest.raises(dc.CaseError, match=r"\[bit\] the physical parameters need"):
        dc.Case.loads(MINIMAL + "[bit]\nradius_m = 0.1\nmu_gamma = 0.5\n")


# ---- a case becomes a handle key by key ----

def test_build_handle_writes_no_toml(monkeypatch):
    monkeypatch.setitem(sys.modules, "tomli_w", None)  # any TOML writing would fail to import
    c = well_b_case(cells=200)
    c.drilling.rop_ft_h = [[0.0, 0.0], [10.0, 30.0]]
    c.top_drive.setpoint_rpm = 80.0
    c.friction.normal_force = "soft-string"
    h = c.build_handle()
    assert get(h, lib.DRILLCPP_P_NORMAL_FORCE) == 1
    with dc.Simulator(c) as sim:
        assert sim.run(5).shape == (5, len(dc.COLUMNS))


def test_set_key_checks_as_the_loader_does():
    h = new_case()
    assert set_key(h, "numerics", "cell_size_m", 0.0) == lib.DRILLCPP_ERR_INVALID
    assert "leave the key out" in text(lib.drillcpp_case_errmsg(h))
    k = row("friction", "normal_force")
    assert lib.drillcpp_case_set_key_text(h, k, 0, b"soft") == lib.DRILLCPP_ERR_INVALID
    assert "must be one of weight-only,soft-string" in text(lib.drillcpp_case_errmsg(h))
    assert lib.drillcpp_case_set_key_text(h, row("friction", "mu_static"), 0, b"0.3") == lib.DRILLCPP_ERR_INVALID
    assert "the unit is in the key's name" in text(lib.drillcpp_case_errmsg(h))
    t, v = ffi.new("double[]", [0.0, 10.0]), ffi.new("double[]", [0.0, 30.0])
    assert lib.drillcpp_case_set_key(h, row("drilling", "rop_ft_h"), 0, 2, t, v) == lib.DRILLCPP_OK
    assert lib.drillcpp_case_set_key(h, row("drilling", "rop_m_h"), 0, 2, t, ffi.new("double[]", [0.0, 1e5])) \
        == lib.DRILLCPP_ERR_INVALID
    assert text(lib.drillcpp_case_errfield(h)) == "drilling.rop_m_h"


# ---- tables, units and columns ----

def test_tables_units_and_columns_come_from_the_library():
    names = [text(lib.drillcpp_table_text(i, lib.DRILLCPP_TABLETEXT_NAME)) for i in range(lib.drillcpp_table_count())]
    assert list(case_mod.TABLES) == names
    with pytest.raises(dc.CaseError, match="known tables: " + ", ".join(names) + r"\)"):
        dc.Case.loads(MINIMAL + "[nonsense]\nx = 1\n")
    si, f = ffi.new("char **"), ffi.new("double *")
    assert lib.drillcpp_unit_info(b"m/h", ffi.cast("const char **", si), f) == lib.DRILLCPP_OK
    assert (text(si[0]), f[0]) == ("m/s", dc.M_H)
    assert dc.M_H == next(k.scale for k in case_mod.KEYS if k.key == "rop_m_h")
    assert lib.drillcpp_unit_info(b"furlong", ffi.NULL, ffi.NULL) == lib.DRILLCPP_ERR_INVALID
    for prefix, cols in (("COL", dc.COLUMNS), ("EST", dc.EST_COLUMNS), ("PROF", dc.PROFILE_COLUMNS)):
        assert [text(lib.drillcpp_column_text(prefix.encode(), i, lib.DRILLCPP_COLTEXT_NAME))
                for i in range(len(cols))] == list(cols)
        assert lib.drillcpp_column_text(prefix.encode(), len(cols), 0) == ffi.NULL
    assert text(lib.drillcpp_column_text(b"COL", lib.DRILLCPP_COL_OMEGA_BIT, lib.DRILLCPP_COLTEXT_UNIT)) == "rad/s"
    from drillcpp import sweeps
    assert sweeps.ZETA_CUT == next(k.default for k in case_mod.KEYS if k.key == "cutting_ratio_zeta")
