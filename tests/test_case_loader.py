"""The case file read by the core (issue 10): one loader for C, Python and the
CLI; the parameter table's ids, units, defaults and bounds; field units; the
common slips named with field and unit."""
import math
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import drillcpp as dc
from drillcpp import ffi, lib

CASES = Path(__file__).resolve().parents[1] / "cases"

# Well B in SI, and the same well as a driller types it (feet, inches, a
# survey CSV in feet, mud in ppg, WOB in klbf).
SI = """
[[section]]
name = "drill pipe"
length_m = 2270.0
od_m = 0.127
id_m = 0.1086
contact_radius_m = 0.0841375
[[section]]
name = "collars"
length_m = 228.6
od_m = 0.17145
id_m = 0.0714375
[survey]
{survey}
[friction]
normal_force = "soft-string"
mud_density_kg_m3 = 1198.26427
mu_static = 0.3
mu_kinetic = 0.2
omega_threshold_rad_s = 1.0
[top_drive]
setpoint_rpm = [[0.0, 0.0], [3.0, 60.0]]
[bit]
a1_N = 2.2e6
a2_Nm = 4.6e3
[drilling]
wob_kN = [[0.0, 0.0], [1.0, 88.964432305]]
rop_m_h = 10.0
bit_depth_m = 2498.6
hole_depth_m = 2498.605
[numerics]
cells = 200
sample_s = 0.01
duration_s = 4.0
"""
SURVEY_M = "md_m = [0.0, 152.4, 762.0, 3048.0]\ninclination_deg = [0.0, 0.0, 40.0, 40.0]\nazimuth_deg = [0.0, 0.0, 30.0, 30.0]"
FIELD = (SI.replace("length_m = 2270.0", "length_ft = 7447.506561679790")
         .replace("od_m = 0.127", "od_in = 5.0").replace("id_m = 0.1086", "id_in = 4.275590551181102")
         .replace("contact_radius_m = 0.0841375", "contact_od_in = 6.625")
         .replace("length_m = 228.6", "length_ft = 750.0").replace("od_m = 0.17145", "od_in = 6.75")
         .replace("id_m = 0.0714375", "id_in = 2.8125")
         .replace("mud_density_kg_m3 = 1198.26427", "mud_density_ppg = 10.0")
         .replace("wob_kN = [[0.0, 0.0], [1.0, 88.964432305]]", "wob_klbf = [[0.0, 0.0], [1.0, 20.0]]")
         .replace("rop_m_h = 10.0", "rop_ft_h = 32.80839895013123")
         .replace("bit_depth_m = 2498.6", "bit_depth_ft = 8197.506561679790")
         .replace("hole_depth_m = 2498.605", "hole_depth_ft = 8197.522965879265"))
SURVEY_CSV_FT = "MD_ft,Azimuth_deg,Inclination_deg,TVD_ft\n0,0,0,0\n500,0,0,500\n2500,30,40,2400\n10000,30,40,8000\n"


def c_load(path_or_text, from_file=True):
    """A case handle straight from the C loader (no Python on the way)."""
    p = ffi.new("drillcpp_case **")
    fn = lib.drillcpp_case_load_file if from_file else lib.drillcpp_case_load_string
    st = fn(str(path_or_text).encode(), p)
    assert p[0] != ffi.NULL
    h = ffi.gc(p[0], lib.drillcpp_case_destroy)
    return st, h, ffi.string(lib.drillcpp_case_errmsg(h)).decode()


def c_run(h, n):
    s = ffi.new("drillcpp_sim **")
    assert lib.drillcpp_sim_create(h, s) == lib.DRILLCPP_OK, ffi.string(lib.drillcpp_case_errmsg(h)).decode()
    s = ffi.gc(s[0], lib.drillcpp_sim_destroy)
    out = np.empty((n, lib.DRILLCPP_SIM_COLUMNS))
    assert lib.drillcpp_sim_run(s, n, ffi.NULL, 0, ffi.cast("double *", ffi.from_buffer(out)), out.shape[1]) == 0
    return out


def write_case(tmp_path, text, name="c.toml"):
    (tmp_path / "survey_ft.csv").write_text(SURVEY_CSV_FT)
    f = tmp_path / name
    f.write_text(text)
    return f


@pytest.fixture
def si_file(tmp_path):
    return write_case(tmp_path, SI.format(survey=SURVEY_M))


def test_same_file_is_bit_identical_from_c_python_and_the_cli(tmp_path, si_file):
    st, h, msg = c_load(si_file)
    assert st == lib.DRILLCPP_OK, msg
    n = 400
    from_c = c_run(h, n)
    from_py = dc.simulate(dc.Case.load(str(si_file)))   # duration_s = 4 s from the file: 400 samples
    assert from_py.shape == from_c.shape
    assert np.array_equal(from_c, from_py, equal_nan=True)
    assert from_c[-1, lib.DRILLCPP_COL_OMEGA_TD] > 5.0  # it ran: the top drive spun up
    out = tmp_path / "cli.csv"
    r = subprocess.run([sys.executable, "-m", "drillcpp", "simulate", str(si_file), "-o", str(out)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    lines = out.read_text().splitlines()[1:]
    # the CLI writes %.9g: every value of every row equals the C run so formatted
    fmt = ",".join(["%.9g"] * from_c.shape[1])
    assert lines == [fmt % tuple(row) for row in from_c]


def test_field_units_give_the_si_run(tmp_path):
    si = write_case(tmp_path, SI.format(survey=SURVEY_M), "si.toml")
    field = write_case(tmp_path, FIELD.format(survey='file = "survey_ft.csv"'), "field.toml")
    a = dc.simulate(dc.Case.load(str(si)))
    b = dc.simulate(dc.Case.load(str(field)))
    # same numbers up to the rounding of the unit factors (1e-12 relative on inputs)
    assert np.allclose(a, b, rtol=1e-7, atol=1e-7, equal_nan=True)
    assert b[:, lib.DRILLCPP_COL_WOB].max() == pytest.approx(20 * 4448.2216152605, rel=1e-12)
    _, h, _ = c_load(field)
    v = ffi.new("double *")
    assert lib.drillcpp_case_get(h, lib.DRILLCPP_P_MUD_DENSITY, v) == 0 and v[0] == pytest.approx(1198.26427)
    assert lib.drillcpp_case_get_section(h, 0, lib.DRILLCPP_SEC_OD, v) == 0 and v[0] == pytest.approx(0.127, rel=1e-15)
    assert lib.drillcpp_case_get_section(h, 0, lib.DRILLCPP_SEC_CONTACT_RADIUS, v) == 0
    assert v[0] == pytest.approx(6.625 * 0.0254 / 2, rel=1e-15)


def test_survey_csv_in_feet_by_header_name_equals_the_stations_in_metres(tmp_path):
    f = write_case(tmp_path, SI.format(survey='file = "survey_ft.csv"'))
    _, h, msg = c_load(f)
    n = ffi.new("size_t *")
    md, inc, azi = (np.empty(4) for _ in range(3))
    ptr = [ffi.cast("double *", ffi.from_buffer(a)) for a in (md, inc, azi)]
    assert lib.drillcpp_case_get_survey(h, 4, *ptr, n) == lib.DRILLCPP_OK and n[0] == 4, msg
    assert md == pytest.approx([0, 152.4, 762.0, 3048.0], rel=1e-15)
    assert np.degrees(inc) == pytest.approx([0, 0, 40, 40])   # Inclination_deg, not the azimuth beside it
    assert np.degrees(azi) == pytest.approx([0, 0, 30, 30])


SLIPS = [
    # (what the user typed, replacement in the SI case, what the message must say)
    ("OD in inches", ("od_m = 0.127", "od_m = 5.0"),
     r"\[section 0 \(drill pipe\)\]|section\[0\] \(drill pipe\)\.od_m = 5 m is beyond 1 m: .*looks like inches: write od_in"),
    ("ID in inches", ("id_m = 0.1086", "id_m = 4.276"), r"id_m = 4.276 m is beyond 1 m: .*write id_in"),
    ("mud in ppg", ("mud_density_kg_m3 = 1198.26427", "mud_density_kg_m3 = 10.0"),
     r"\[friction\] mud_density_kg_m3 = 10 kg/m\^3 must be >= 100 kg/m\^3: .*ppg or sg"),
    ("mud beyond 3000", ("mud_density_kg_m3 = 1198.26427", "mud_density_kg_m3 = 10000.0"),
     r"mud_density_kg_m3 = 10000 kg/m\^3 is beyond 3000 kg/m\^3: .*mud_density_ppg"),
    ("WOB in N", ("wob_kN = [[0.0, 0.0], [1.0, 88.964432305]]", "wob_kN = 30000.0"),
     r"drilling.wob_kN = 30000 kN is beyond the weight of the string \(\d+ kN in air\)"),
    ("unit in a string", ("od_m = 0.127", 'od_m = "5in"'),
     r"od_m must be a number, got a string: the unit is in the key's name"),
    ("both spellings", ("od_m = 0.127", "od_m = 0.127\nod_in = 5.0"), r"has both od_m and od_in .*keep one"),
    ("unknown key", ("mu_static = 0.3", "mu_statc = 0.3"), r"\[friction\] has an unknown key 'mu_statc' \(known: .*mu_static"),
    ("set point in rad/s x 100", ("[3.0, 60.0]", "[3.0, 6000.0]"), r"setpoint_rpm\[1\] = 6000 rpm is beyond 1000 rpm"),
    ("ROP in m/s x 3600", ("rop_m_h = 10.0", "rop_m_h = 36000.0"), r"rop_m_h = 36000 m/h is beyond 3600 m/h"),
    ("enum spelling", ('normal_force = "soft-string"', 'normal_force = "softstring"'),
     r"normal_force must be one of weight-only,soft-string .*got 'softstring'"),
    ("G in GPa", ("id_m = 0.0714375", "id_m = 0.0714375\nshear_modulus_Pa = 79.3"),
     r"shear_modulus_Pa = 79.3 Pa must be >= 1000000 Pa"),
    # 0 is the "not given" of an optional key: written in the file it read as
    # absent, and the grid blamed cells (issue 18 review)
    ("cell size 0", ("cells = 200", "cell_size_m = 0.0"),
     r"\[numerics\] cell_size_m = 0 must be > 0 \(leave the key out instead\)"),
]


@pytest.mark.parametrize("name,edit,needle", SLIPS, ids=[s[0] for s in SLIPS])
def test_slips_name_the_field_the_unit_and_the_line(tmp_path, name, edit, needle):
    text = SI.format(survey=SURVEY_M)
    assert edit[0] in text
    bad = text.replace(edit[0], edit[1], 1)
    f = write_case(tmp_path, bad)
    # C: status and message on the handle
    st, _, msg = c_load(f)
    assert st == lib.DRILLCPP_ERR_INVALID and re.search(needle, msg), msg
    if "weight of the string" not in needle:   # a relation between tables has no one line
        line = int(re.match(rf"{re.escape(str(f))}:(\d+): ", msg).group(1))
        assert edit[1].split("\n")[-1] == bad.splitlines()[line - 1] or edit[1].split("\n")[0] in bad.splitlines()[line - 1]
    # Python: CaseError with the same message
    with pytest.raises(dc.CaseError) as e:
        dc.Case.load(str(f))
    assert str(e.value) == msg
    # CLI: one line, exit 2
    r = subprocess.run([sys.executable, "-m", "drillcpp", "simulate", str(f), "-o", str(tmp_path / "o.csv")],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and r.stderr.strip() == f"drillcpp: error: {msg}", r.stderr


def test_python_built_case_goes_through_the_same_validator():
    """Section(2700, 5.0, 4.276, ...) with inches typed by habit: the core refuses it."""
    case = dc.Case(sections=[dc.Section(2700.0, 5.0, 4.276)],
                   survey=dc.Survey(md_m=[0.0, 3000.0], inclination_deg=[0.0, 0.0], azimuth_deg=[0.0, 0.0]))
    with pytest.raises(dc.CaseError, match=r"section\[0\]\.od_m = 5 m is beyond 1 m: .*od_in"):
        dc.Simulator(case)
    case.sections[0].od_in = 5.0      # replaces od_m
    case.sections[0].id_in = 4.276
    assert case.sections[0].od_m == pytest.approx(0.127) and not case.sections[0].is_set("od_m")
    with dc.Simulator(case) as sim:
        assert sim.nodes > 10
    case.friction.mud_density_kg_m3 = 10.0
    with pytest.raises(dc.CaseError, match="ppg or sg"):
        dc.Simulator(case)


def test_steel_defaults_for_shear_modulus_and_density_are_the_tables():
    _, h, _ = c_load("[[section]]\nlength_m = 100.0\nod_m = 0.127\nid_m = 0.1\n"
                     "[survey]\nmd_m = [0.0, 200.0]\ninclination_deg = [0.0, 0.0]\nazimuth_deg = [0.0, 0.0]\n",
                     from_file=False)
    v = ffi.new("double *")
    assert lib.drillcpp_case_get_section(h, 0, lib.DRILLCPP_SEC_SHEAR_MODULUS, v) == 0 and v[0] == 79.3e9
    assert lib.drillcpp_case_get_section(h, 0, lib.DRILLCPP_SEC_DENSITY, v) == 0 and v[0] == 7850.0


def test_param_info_bounds_are_the_ones_the_setter_enforces():
    """For every case parameter: the default is what a fresh case holds, the
    maximum is accepted and just beyond it is refused with the key named."""
    c = ffi.new("drillcpp_case **")
    assert lib.drillcpp_case_create(c) == 0
    h = ffi.gc(c[0], lib.drillcpp_case_destroy)
    key, unit = ffi.new("const char **"), ffi.new("const char **")
    d, lo, hi, v = (ffi.new("double *") for _ in range(4))
    seen = set()
    for pid in range(lib.DRILLCPP_P_COUNT):
        assert lib.drillcpp_param_info(pid, key, unit, d, lo, hi) == lib.DRILLCPP_OK
        name = ffi.string(key[0]).decode()
        assert re.fullmatch(r"[a-z_]+\.[A-Za-z0-9_]+", name) and name not in seen
        seen.add(name)
        assert lib.drillcpp_case_get(h, pid, v) == 0
        assert (math.isnan(v[0]) and math.isnan(d[0])) or v[0] == pytest.approx(d[0], rel=1e-15), name
        if pid in (lib.DRILLCPP_P_CELLS, lib.DRILLCPP_P_CELL_SIZE):
            continue  # setting one clears the other
        assert lib.drillcpp_case_set(h, pid, hi[0]) == lib.DRILLCPP_OK, name
        beyond = hi[0] + max(abs(hi[0]) * 1e-6, 1.0)
        assert lib.drillcpp_case_set(h, pid, beyond) == lib.DRILLCPP_ERR_INVALID, name
        assert name in ffi.string(lib.drillcpp_case_errmsg(h)).decode()
        if not math.isnan(d[0]):
            assert lib.drillcpp_case_set(h, pid, d[0]) == lib.DRILLCPP_OK
    assert lib.drillcpp_param_info(lib.DRILLCPP_P_COUNT, key, unit, d, lo, hi) == lib.DRILLCPP_ERR_INVALID


def test_setter_messages_use_the_keys_unit():
    c = ffi.new("drillcpp_case **")
    assert lib.drillcpp_case_create(c) == 0
    h = ffi.gc(c[0], lib.drillcpp_case_destroy)
    assert lib.drillcpp_case_set(h, lib.DRILLCPP_P_OBS_OMEGA_ON, 200.0) == lib.DRILLCPP_ERR_INVALID  # rad/s
    msg = ffi.string(lib.drillcpp_case_errmsg(h)).decode()
    assert msg.startswith("observer.rpm_on_threshold = 1909.85") and "rpm is beyond 955 rpm" in msg


def test_python_tables_are_generated_from_the_core_table():
    """Every key of the core's table is an attribute of its Python table, with
    the core's default; no key exists only in Python."""
    classes = {"section": dc.Section, "survey": dc.Survey, "friction": dc.Friction, "top_drive": dc.TopDrive,
               "numerics": dc.Numerics, "bit": dc.Bit, "drilling": dc.Drilling, "observer": dc.ObserverSettings,
               "axial": dc.AxialSettings}
    keys = {(k.table, k.key) for k in dc.case.KEYS}
    assert {(t, k) for t, c in classes.items() for k in c._keys} == keys
    for k in dc.case.KEYS:
        assert k.key in classes[k.table].__doc__
    f = dc.Friction()
    assert f.mu_static == 0.0 and f.normal_force == "weight-only" and f.gravity_m_s2 == 9.81
    assert dc.ObserverSettings().rpm_on_threshold == 5.0 and dc.Numerics().cells == 1000
    with pytest.raises(dc.CaseError, match=r"\[friction\] has no key 'mu_statc' \(known: .*mu_static"):
        dc.Friction(mu_statc=0.3)


def test_loader_survives_non_toml_and_binary_input():
    for text in ["[[section]\n", "\x00\x01\x02", "a = 1\n" * 3, "[section]\nlength_m = 1\n", ""]:
        st, _, msg = c_load(text, from_file=False)
        assert st == lib.DRILLCPP_ERR_INVALID and msg.startswith("<string>:"), (text, msg)


def test_shipped_cases_load_in_c(tmp_path):
    for f in sorted(CASES.glob("*.toml")):
        st, _, msg = c_load(f)
        assert st == lib.DRILLCPP_OK, (f, msg)


def test_non_ascii_is_refused_before_the_parser_except_in_names_and_comments():
    """toml++ 3.3.0 reached __builtin_unreachable on a degree sign typed after a
    number (kept crash inputs in tests/fuzz/crashes/case_load/); the loader
    refuses such text with its line, and keeps names, comments and a BOM."""
    base = (CASES / "well_b.toml").read_text()
    ok = "\ufeff# build 0\u00b0 to 60\u00b0\n" + base.replace('name = "collars"', 'name = "Schwerstange \u00fc"')
    st, _, msg = c_load(ok, from_file=False)
    assert st == lib.DRILLCPP_OK, msg
    for bad, line in [(base.replace("60.0, 60.0]", "60.0, 60\u00b0]"), 28), ('s = """\\\n\u00a7"""\n', 2),
                      ("[[sect\u00e4on]]\n", 1)]:
        st, _, msg = c_load(bad, from_file=False)
        assert st == lib.DRILLCPP_ERR_INVALID and msg.startswith(f"<string>:{line}: a non-ASCII character"), msg
    for crash in sorted((Path(__file__).parent / "fuzz" / "crashes" / "case_load").glob("*")):
        p = ffi.new("drillcpp_case **")
        st = lib.drillcpp_case_load_string(crash.read_bytes(), p)
        h = ffi.gc(p[0], lib.drillcpp_case_destroy)
        msg = ffi.string(lib.drillcpp_case_errmsg(h)).decode()
        assert st == lib.DRILLCPP_ERR_INVALID and msg.startswith("<string>:") and "\n" not in msg, (crash.name, msg)


def test_loader_messages_found_by_the_fuzzer(si_file):
    text = SI.format(survey=SURVEY_M)
    cases = [
        (text.replace('normal_force = "soft-string"', "normal_force = 1"), "got a number"),
        # a field-unit spelling does not repeat the primary's advice
        (text.replace("mud_density_kg_m3 = 1198.26427", "mud_density_ppg = 30.0"),
         r"mud_density_ppg = 30 ppg is beyond 25\.03\d* ppg$"),
        # a relation between values names the source, if not a line
        (text.replace("mu_kinetic = 0.2", "mu_kinetic = 0.4"), r"^<string>: friction.mu_kinetic \(0.4\) must not exceed"),
    ]
    for bad, needle in cases:
        st, _, msg = c_load(bad, from_file=False)
        assert st == lib.DRILLCPP_ERR_INVALID and re.search(needle, msg), msg
    c = ffi.new("drillcpp_case **")
    assert lib.drillcpp_case_create(c) == 0
    h = ffi.gc(c[0], lib.drillcpp_case_destroy)
    assert lib.drillcpp_case_set(h, lib.DRILLCPP_P_CELLS, math.nan) == lib.DRILLCPP_ERR_INVALID  # was a UB cast
    assert lib.drillcpp_case_set(h, lib.DRILLCPP_P_BIT_DEPTH, math.nan) == lib.DRILLCPP_OK       # NaN: not set


@pytest.mark.parametrize("text,needle", [
    # a length in the wrong unit so small that the step needed was blamed on sample_s
    ('[[section]]\nname = "dp"\nlength_ft = 1e-300\nod_m = 0.127\nid_m = 0.1\n',
     r"section\[0\] \(dp\)\.length_m = 3\.048e-301 m: the string is 3\.048e-301 m long in all, shorter than any "
     r"drill string \(1 m at least\)"),
    # CASE_FILE.md: each formation top >= 0 (a negative top was simulated)
    ('[[section]]\nlength_m = 1000\nod_m = 0.127\nid_m = 0.1\n[bit]\nradius_m = 0.108\nspecific_energy_Pa = 60e6\n'
     'mu_gamma = 0.6\nwear_flat_m = 0.011\ncontact_stress_Pa = 60e6\nformations = [[-5.0, 60e6, 60e6]]\n',
     r"bit\.formations\[0\] top_md_m = -5 m must be >= 0"),
])
def test_cases_the_hostile_review_found_are_refused_naming_the_field(tmp_path, text, needle):
    f = write_case(tmp_path, text + '[survey]\nmd_m = [0, 2000]\ninclination_deg = [0, 0]\nazimuth_deg = [0, 0]\n')
    st, h, msg = c_load(f)
    if st == lib.DRILLCPP_OK:  # the loader takes it; the grid (make_grid) refuses at create
        s = ffi.new("drillcpp_sim **")
        st = lib.drillcpp_sim_create(h, s)
        msg = ffi.string(lib.drillcpp_case_errmsg(h)).decode()
    assert st == lib.DRILLCPP_ERR_INVALID and re.search(needle, msg), msg
    r = subprocess.run([sys.executable, "-m", "drillcpp", "simulate", str(f), "-o", str(tmp_path / "o.csv")],
                       capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and re.search(needle, r.stderr) and len(r.stderr.strip().splitlines()) == 1, r.stderr
