"""Rig data through drillcpp.io: every shipped example export (examples/data/,
written by bench/make_example_data.py from one simulated run) to an estimate,
the same log in every format giving the same estimates, the channel map and
aliases, units through pint, times, nulls, surveys, outputs (CSV and LAS, SI
and field units), and bad files (one line naming the column and the line,
exit 2, nothing left behind). Real files, the real library."""
from __future__ import annotations

import datetime
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import drillcpp as dc
from drillcpp import cli, io
from test_cli_errors import one_error

ROOT = Path(__file__).resolve().parents[1]
DATA = ROOT / "examples" / "data"
CASE = ROOT / "cases" / "paper_1750m.toml"
SEMI_MAP = DATA / "paper_1750m_semicolon.map.toml"
# Each shipped export of the same log, with the map file it needs.
EXPORTS = {"si": ("paper_1750m_si.csv", None), "field": ("paper_1750m_field.csv", None),
           "las": ("paper_1750m.las", None), "witsml": ("paper_1750m_witsml.xml", None),
           "semicolon": ("paper_1750m_semicolon.csv", SEMI_MAP)}
FT, LBF, G0 = 0.3048, 4.4482216152605, 9.80665   # exact definitions: m, N, m/s^2
RPM = 2 * math.pi / 60


def export(name):
    f, m = EXPORTS[name]
    return str(DATA / f), (str(m) if m else None)


@pytest.fixture(scope="module")
def case():
    return dc.Case.load(str(CASE))


@pytest.fixture(scope="module")
def reference(case):
    """The SI export's data and its estimates, in memory (full precision)."""
    data = io.read_log(export("si")[0])
    return data, dc.estimate(case, data)


def same(a, b, rtol):
    a, b = np.asarray(a, float), np.asarray(b, float)
    assert a.shape == b.shape
    assert np.array_equal(np.isnan(a), np.isnan(b))
    ok = ~np.isnan(a)
    err = np.abs(a[ok] - b[ok]) / np.maximum(np.abs(b[ok]), 1e-300)
    return float(err[np.abs(a[ok] - b[ok]) > 0].max(initial=0.0))


# ---- 1. the shipped exports ----

def test_the_exports_are_what_the_generator_writes(tmp_path):
    """examples/data/ can be regenerated: the generator writes the same files."""
    r = subprocess.run([sys.executable, str(ROOT / "bench" / "make_example_data.py"), str(tmp_path)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    shipped = sorted(p.name for p in DATA.iterdir())
    assert sorted(p.name for p in tmp_path.iterdir()) == shipped
    for name in shipped:
        if name.endswith(".las"):  # lasio's layout may move between versions: the curves must not
            import lasio
            a, b = lasio.read(str(tmp_path / name)), lasio.read(str(DATA / name))
            assert [(c.mnemonic, c.unit) for c in a.curves] == [(c.mnemonic, c.unit) for c in b.curves], name
            assert all(same(x.data, y.data, 0) == 0 for x, y in zip(a.curves, b.curves)), name
        else:
            assert (tmp_path / name).read_bytes() == (DATA / name).read_bytes(), name


@pytest.mark.parametrize("name", list(EXPORTS))
def test_every_export_gives_the_same_inputs_and_estimates(case, reference, name):
    """The same log as SI CSV, field-unit CSV (units row, ISO times, -999.25 nulls),
    LAS, WITSML and a semicolon/comma-decimal export: the same SI inputs and the
    same estimates to 1e-9 relative (field and LAS hold the rig's numbers exactly;
    the metric files hold 17 digits)."""
    path, m = export(name)
    data = io.read_log(path, m)
    ref_data, ref_est = reference
    assert list(data) == list(ref_data)
    for k in data:
        assert same(data[k], ref_data[k], 0) <= 4e-16, k
    est = dc.estimate(case, data)
    assert same(est, ref_est, 0) <= 1e-9
    assert np.isnan(data["omega_td_rad_s"]).sum() == 3 and np.isnan(data["wob_N"]).sum() == 2  # the dropouts


@pytest.mark.parametrize("name", list(EXPORTS))
def test_every_export_through_the_cli(tmp_path, capsys, name, reference):
    path, m = export(name)
    out = tmp_path / "est.csv"
    argv = ["estimate", str(CASE), "--data", path, "-o", str(out)] + (["--map", m] if m else [])
    assert cli.main(argv) == 0, capsys.readouterr().err
    io_ = capsys.readouterr()
    assert io_.out.startswith("wrote 900 estimates")
    assert ("t_s = 0 at 2025-03-14T08:00:00.100Z" in io_.out) == (name in ("field", "witsml", "semicolon"))
    warn = [w for w in io_.err.splitlines() if w]
    assert all(w.startswith("drillcpp: warning:") and "degraded or lost" in w for w in warn), io_.err
    e = np.loadtxt(out, delimiter=",", skiprows=1)
    assert same(e, reference[1], 0) <= 5e-9  # the CSV's "%.9g"


def test_a_real_process_reads_the_field_export_with_no_map(tmp_path):
    out, png = tmp_path / "est.csv", tmp_path / "est.png"
    r = subprocess.run([sys.executable, "-m", "drillcpp", "estimate", str(CASE), "--data",
                        str(DATA / "paper_1750m_field.csv"), "-o", str(out), "--plot", str(png)],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert out.read_text().splitlines()[0] == ",".join(dc.EST_COLUMNS)  # the SI format, unchanged
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_the_case_files_log_table_maps_the_semicolon_export(tmp_path, capsys, reference):
    """A [log] table in the case file does what --map does; --map entries win over it."""
    text = CASE.read_text() + "\n[log]\n" + SEMI_MAP.read_text()
    rig = tmp_path / "rig.toml"
    rig.write_text(text)
    out = tmp_path / "e.csv"
    assert cli.main(["estimate", str(rig), "--data", export("semicolon")[0], "-o", str(out)]) == 0
    assert same(np.loadtxt(out, delimiter=",", skiprows=1), reference[1], 0) <= 5e-9
    assert io.case_log_map(dc.Case.load(str(rig))).entries["omega_td"] == ("Drehzahl", None, None)
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace('omega_td = "Drehzahl"', 'omega_td = "Drehzahl_typo"'))
    capsys.readouterr()
    one_error(capsys, cli.main(["estimate", str(bad), "--data", export("semicolon")[0], "-o", str(out)]),
              "[log] omega_td: no column 'Drehzahl_typo'")
    override = tmp_path / "override.toml"
    override.write_text('omega_td = {column = "Drehzahl", unit = "1/min"}\n')
    capsys.readouterr()
    assert cli.main(["estimate", str(bad), "--data", export("semicolon")[0], "-o", str(out), "--map",
                     str(override)]) == 0
    assert "final" in capsys.readouterr().out
    override.write_text('omega_td = {column = "Drehzahl", unit = "rad/s"}\n')  # the file's units row says 1/min
    one_error(capsys, cli.main(["estimate", str(bad), "--data", export("semicolon")[0], "-o", str(out), "--map",
                                str(override)]), "'rad/s' in --map")


# ---- 2. outputs ----

def test_field_units_and_las_outputs(tmp_path, capsys, reference):
    si_csv, field_csv, las, field_las = (tmp_path / n for n in ("si.csv", "f.csv", "e.las", "f.las"))
    for out, units in ((si_csv, "si"), (field_csv, "field"), (las, "si"), (field_las, "field")):
        assert cli.main(["estimate", str(CASE), "--data", export("las")[0], "-o", str(out), "--units", units]) == 0
    si = np.loadtxt(si_csv, delimiter=",", skiprows=1)
    header = field_csv.read_text().splitlines()[0].split(",")
    assert header[:9] == ["t_s", "omega_td_est_rpm", "omega_bit_rpm", "tau_bit_kft_lbf", "bit_angle_rad",
                          "mu_static", "mu_kinetic", "a1_klbf", "a2_kft_lbf"]
    assert header[14] == "tau_top_est_kft_lbf" and header[10] == "error_rpm"
    # an interval's bounds in their estimate's unit (they stayed in N and N m, unlabelled in LAS, before)
    assert header[18:22] == ["a1_klbf_lo", "a1_klbf_hi", "a2_kft_lbf_lo", "a2_kft_lbf_hi"]
    assert io.output_column("eps_Pa_lo", "field")[:2] == ("eps_psi_lo", "psi")
    f = np.loadtxt(field_csv, delimiter=",", skiprows=1)
    scale = {1: RPM, 2: RPM, 3: 1000 * FT * LBF, 7: 1000 * LBF, 8: 1000 * FT * LBF, 10: RPM, 14: 1000 * FT * LBF,
             18: 1000 * LBF, 19: 1000 * LBF, 20: 1000 * FT * LBF, 21: 1000 * FT * LBF}
    for j in range(si.shape[1]):
        assert np.allclose(f[:, j] * scale.get(j, 1.0), si[:, j], rtol=2e-8, atol=1e-12, equal_nan=True), j
    import lasio
    for path, table, units in ((las, si, "N.m"), (field_las, f, "kft.lbf")):
        lf = lasio.read(str(path))
        assert lf.curves[0].mnemonic == "TIME" and lf.curves[0].unit == "s"
        assert lf.curves["TAU_BIT"].unit == units and lf.curves["MU_STATIC"].unit == ""
        assert lf.curves["A2_LO"].unit == units and lf.curves["A2_LO"].descr.startswith("a2_")
        assert np.allclose(np.column_stack([c.data for c in lf.curves]), table, rtol=2e-8, atol=1e-12,
                           equal_nan=True)
    assert not list(tmp_path.glob("*.part"))


def test_simulate_writes_las_and_field_units(tmp_path, capsys):
    out = tmp_path / "sim.las"
    assert cli.main(["simulate", str(CASE), "-o", str(out), "--duration", "1", "--units", "field"]) == 0
    data = io.read_log(str(out), needs=())
    assert "t_s" in data and len(data["t_s"]) == 100


def test_demo_writes_its_series_through_io(tmp_path):
    pytest.importorskip("matplotlib")
    from drillcpp.demo import run_demo
    s = run_demo(str(tmp_path), duration_s=1.0)
    series = [f for f in s["files"] if f.endswith(".csv")][0]
    assert Path(series).read_text().splitlines()[0].startswith("t_s,omega_bit_true_rad_s")


def test_the_plot_shows_measured_against_model_and_health(case, reference, tmp_path):
    pytest.importorskip("matplotlib")
    from drillcpp import plotting
    data, est = reference
    fig = plotting.plot_estimates(est, str(tmp_path / "e.png"), log=data)
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert labels[0] == "surface RPM" and labels[1].startswith("surface torque")
    assert [t.get_text() for t in fig.axes[0].get_legend().get_texts()] == ["measured", "model"]
    ticks = [t.get_text() for t in fig.axes[-1].get_yticklabels()]
    raised = {n for f in np.unique(est["flags"]) for n in dc.flag_names(f)}
    assert ticks[0] == "health" and set(ticks[1:]) == raised and raised


# ---- 3. the channel map, aliases, units ----

UNITS = [  # (spelling, quantity, SI value of 1 of it)
    ("rpm", "speed", RPM), ("RPM", "speed", RPM), ("1/min", "speed", RPM), ("rad/s", "speed", 1.0),
    ("N.m", "torque", 1.0), ("Nm", "torque", 1.0), ("kN.m", "torque", 1e3), ("kNm", "torque", 1e3),
    ("kN-m", "torque", 1e3), ("kN·m", "torque", 1e3), ("ft.lbf", "torque", FT * LBF), ("ft-lbf", "torque", FT * LBF),
    ("ftlbf", "torque", FT * LBF), ("lbf.ft", "torque", FT * LBF), ("FT.LBF", "torque", FT * LBF),
    ("kft.lbf", "torque", 1e3 * FT * LBF), ("kft-lbf", "torque", 1e3 * FT * LBF), ("KFT.LBF", "torque", 1e3 * FT * LBF),
    ("N", "force", 1.0), ("kN", "force", 1e3), ("daN", "force", 10.0), ("lbf", "force", LBF), ("lb", "force", LBF),
    ("klbf", "force", 1e3 * LBF), ("klb", "force", 1e3 * LBF), ("kips", "force", 1e3 * LBF), ("kgf", "force", G0),
    ("kg", "force", G0), ("t", "force", 1e3 * G0), ("tonne-force", "force", 1e3 * G0), ("tf", "force", 1e3 * G0),
    ("m/h", "velocity", 1 / 3600), ("m/hr", "velocity", 1 / 3600), ("ft/h", "velocity", FT / 3600),
    ("ft/hr", "velocity", FT / 3600), ("F/HR", "velocity", FT / 3600), ("fph", "velocity", FT / 3600),
    ("m/s", "velocity", 1.0), ("m", "length", 1.0), ("M", "length", 1.0), ("ft", "length", FT),
    ("F", "length", FT), ("feet", "length", FT), ("s", "time", 1.0), ("ms", "time", 1e-3), ("min", "time", 60.0),
    ("deg", "angle", 1.0), ("dega", "angle", 1.0), ("rad", "angle", 180 / math.pi), ("", "flag", 1.0),
]


@pytest.mark.parametrize("unit,quantity,value", UNITS, ids=[f"{u or 'none'}-{q}" for u, q, _ in UNITS])
def test_rig_spellings_of_units(unit, quantity, value):
    assert io.unit_factor(unit, quantity) == pytest.approx(value, rel=1e-12)


@pytest.mark.parametrize("unit,quantity,needle", [("blorps", "length", "unknown unit 'blorps'"),
                                                  ("rpm", "velocity", "is not a velocity"),
                                                  ("1/s", "speed", "names no angle"), ("%", "angle", "no angle"),
                                                  ("kN", "torque", "is not a torque"), ("ft", "flag", "0/1 flag"),
                                                  ("mph", "velocity", "ambiguous"), ("ton", "force", "ambiguous")])
def test_bad_units(unit, quantity, needle):
    with pytest.raises(dc.InvalidInputError, match=needle):
        io.unit_factor(unit, quantity)


def write(tmp_path, text, name="log.csv", encoding="utf-8", newline="\n"):
    p = tmp_path / name
    with open(p, "w", encoding=encoding, newline=newline) as f:
        f.write(text)
    return str(p)


RIG = ("Time,RPM,TQ,ROP,WOB,BDEP,DMEA,HKLD\n"
       "s,rpm,kft.lbf,ft/h,klbf,ft,ft,klbf\n"
       "0,60,10,50,20,1000,1000.5,300\n"
       "0.1,60.5,10.5,55,21,1000.1,1000.5,299\n")


def test_aliases_and_a_units_row(tmp_path):
    d = io.read_log(write(tmp_path, RIG))
    assert list(d) == ["t_s", "omega_td_rad_s", "tau_top_Nm", "rop_m_s", "bit_depth_m", "hole_depth_m", "wob_N",
                       "hook_load_N"]
    expect = {"omega_td_rad_s": 60.5 * RPM, "tau_top_Nm": 10.5e3 * FT * LBF, "rop_m_s": 55 * FT / 3600,
              "bit_depth_m": 1000.1 * FT, "hole_depth_m": 1000.5 * FT, "wob_N": 21e3 * LBF, "hook_load_N": 299e3 * LBF}
    for k, v in expect.items():
        assert d[k][1] == pytest.approx(v, rel=1e-12), k


@pytest.mark.parametrize("variant", ["semicolon", "tab", "bom-crlf", "quoted", "units-in-names", "mnemonics",
                                     "preamble", "cp1252", "trailing-delimiter"])
def test_csv_dialects_give_the_same_numbers(tmp_path, variant):
    ref = io.read_log(write(tmp_path, RIG, "ref.csv"))
    text, enc, nl = RIG, "utf-8", "\n"
    if variant == "semicolon":
        text = RIG.replace(",", ";").replace("10.5", "10,5").replace("60.5", "60,5").replace("1000.1", "1000,1") \
            .replace("1000.5", "1000,5")
    elif variant == "tab":
        text = RIG.replace(",", "\t")
    elif variant == "bom-crlf":
        enc, nl, text = "utf-8-sig", "\r\n", RIG.replace("\n", "\r\n")
    elif variant == "quoted":
        lines = RIG.splitlines(keepends=True)
        text = ",".join(f'"{c}"' for c in lines[0].strip().split(",")) + "\n" + "".join(lines[1:])
    elif variant == "units-in-names":
        text = ("Time (s),Surface RPM [rpm],Surface Torque (kft.lbf),ROP (ft/h),WOB (klbf),Bit Depth (ft),"
                "Hole Depth (ft),Hook Load (klbf)\n") + "".join(RIG.splitlines(keepends=True)[2:])
    elif variant == "mnemonics":
        text = "TIME,SRPM,STOR,ROPA,SWOB,BITDEP,HDTH,HKLA\n" + "".join(RIG.splitlines(keepends=True)[1:])
    elif variant == "preamble":
        text = "Rig: example\nExported: 2025-03-14\n\n" + RIG
    elif variant == "cp1252":
        enc, text = "cp1252", RIG.replace("kft.lbf", "kft·lbf")
    elif variant == "trailing-delimiter":
        text = "".join(line.rstrip("\n") + ",\n" for line in RIG.splitlines(keepends=True))
    d = io.read_log(write(tmp_path, text, encoding=enc, newline=nl))
    assert list(d) == list(ref) and all(same(d[k], ref[k], 0) == 0 for k in ref)


def test_empty_cells_and_null_values_are_dropouts(tmp_path):
    body = "".join(f"{i * 0.1:.1f},{v},1000\n" for i, v in enumerate(["", "-999.25", "-9999", "NaN", "NULL",
                                                                      "nan", "n/a", "60"]))
    d = io.read_log(write(tmp_path, "TIME,RPM,TQ (N.m)\n" + body))
    assert np.isnan(d["omega_td_rad_s"][:7]).all() and d["omega_td_rad_s"][7] == pytest.approx(60 * RPM)
    m = io.parse_map({"null": [-1, "void"]}, "test map")
    d = io.read_log(write(tmp_path, "TIME,RPM,TQ (N.m)\n0,-1,5\n0.1,void,5\n0.2,-999.25,5\n"), m)
    assert np.isnan(d["omega_td_rad_s"][:2]).all() and d["omega_td_rad_s"][2] == pytest.approx(-999.25 * RPM)


def test_a_map_file_with_units_and_optional_columns(tmp_path):
    log = write(tmp_path, "Zeit;Drehzahl;Moment;Bohrfortschritt;Last\n0;60;10;5;300\n0,1;61;11;6;301\n")
    m = write(tmp_path, 'time = "Zeit"\nomega_td = {column = "Drehzahl", unit = "rpm"}\n'
                        'torque = {column = "Moment", unit = "kN.m"}\nrop = {column = "Bohrfortschritt", unit = "m/h"}\n'
                        'hook_load = {column = "Last", unit = "kN"}\n', "map.toml")
    d = io.read_log(log, m)
    assert d["t_s"][1] == 0.1 and d["tau_top_Nm"][1] == 11e3 and d["hook_load_N"][0] == 300e3
    assert d["rop_m_s"][0] == pytest.approx(5 / 3600)


def test_unused_columns_are_warned_once(tmp_path, capsys):
    log = write(tmp_path, "t_s,omega_td_rad_s,tau_top_Nm,SPP,Activity\n" +
                "".join(f"{i * 0.01:.2f},1,1000,200,DRILL\n" for i in range(1, 300)))
    with pytest.warns(dc.DrillcppWarning, match="columns not used: SPP, Activity"):
        io.read_log(log)
    path = tmp_path / "c.toml"
    from conftest import well_b_case
    well_b_case(cells=50).save(str(path))
    assert cli.main(["estimate", str(path), "--data", log, "-o", str(tmp_path / "e.csv")]) == 0
    err = [w for w in capsys.readouterr().err.splitlines() if "columns not used" in w]
    assert len(err) == 1 and err[0].startswith("drillcpp: warning:")


def stamps_log(tmp_path, stamps, name="log.csv"):
    return write(tmp_path, "Time,RPM,TQ (N.m)\n" + "".join(f"{s},60,1000\n" for s in stamps), name)


def test_times_iso_epoch_and_elapsed(tmp_path):
    t = np.arange(5) * 0.1
    iso_z = [f"2025-03-14T08:00:{s:06.3f}Z" for s in t]
    naive = [f"2025-03-14 08:00:{s:06.3f}" for s in t]
    offset = [f"2025-03-14T09:00:{s:06.3f}+01:00" for s in t]
    epoch0 = 1741939200  # 2025-03-14T08:00:00Z
    logs = {"z": stamps_log(tmp_path, iso_z, "z.csv"), "naive": stamps_log(tmp_path, naive, "n.csv"),
            "offset": stamps_log(tmp_path, offset, "o.csv"),
            "epoch": stamps_log(tmp_path, [f"{epoch0 + s:.1f}" for s in t], "e.csv")}
    for name, path in logs.items():
        with io.open_log(path) as log:
            ts = np.concatenate([b[:, 0] for _, b in log.blocks()])
            assert io.iso(log.time_origin) == "2025-03-14T08:00:00.000Z", name
        assert np.allclose(ts, t, atol=1e-6, rtol=0), name
    unit_epoch = write(tmp_path, "Time,RPM,TQ (N.m)\nunix s,rpm,\n100.5,60,1\n101,60,1\n", "u.csv")
    with io.open_log(unit_epoch) as log:
        assert [b[:, 0].tolist() for _, b in log.blocks()] == [[0.0, 0.5]]
        assert io.iso(log.time_origin) == "1970-01-01T00:01:40.500Z"
    elapsed_ms = write(tmp_path, "Time (ms),RPM,TQ (N.m)\n0,60,1\n100,60,1\n", "ms.csv")
    assert io.read_log(elapsed_ms)["t_s"].tolist() == [0.0, 0.1]
    ours = write(tmp_path, "t_s,omega_td_rad_s,tau_top_Nm\n1741939200,1,1\n1741939200.5,1,1\n", "ours.csv")
    assert io.read_log(ours)["t_s"].tolist() == [1741939200.0, 1741939200.5]  # our t_s is passed as it is


def test_irregular_and_repeated_stamps_reach_the_observer(tmp_path, capsys):
    from conftest import well_b_case
    path = tmp_path / "c.toml"
    well_b_case(cells=50).save(str(path))
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.005, 0.03, 400))
    t[100] = t[99]  # a repeated stamp
    start = datetime.datetime(2025, 3, 14, 8, 0, tzinfo=datetime.timezone.utc)
    stamps = [io.iso(start)] + [io.iso(start + datetime.timedelta(seconds=float(s))) for s in t]
    log = stamps_log(tmp_path, stamps)
    out = tmp_path / "e.csv"
    assert cli.main(["estimate", str(path), "--data", log, "-o", str(out)]) == 0, capsys.readouterr().err
    e = np.loadtxt(out, delimiter=",", skiprows=1)
    assert len(e) == 401 and np.all(np.diff(e[:, 0]) >= 0) and np.isfinite(e[:, 2]).all()


def test_las_nulls_mnemonics_and_units(tmp_path):
    las = write(tmp_path, "~Version\nVERS. 2.0 :\nWRAP. NO :\n~Well\nNULL. -999.25 :\n~Curve\nTIME.s : time\n"
                          "RPM.rpm : speed\nSTOR.kN.m : torque\nWOBA.klb : wob\n~A\n0 60 10 20\n0.1 -999.25 11 21\n",
                "log.las")
    d = io.read_log(las)
    assert np.isnan(d["omega_td_rad_s"][1]) and d["tau_top_Nm"][1] == 11e3
    assert d["wob_N"][0] == pytest.approx(20e3 * LBF)


def witsml(rows, curves="TIME,RPM,TQ", units=",rpm,kN.m", null="-999.25", head=""):
    data = "".join(f"      <data>{r}</data>\n" for r in rows)
    infos = "".join(f"    <logCurveInfo uid='{m}'><mnemonic>{m}</mnemonic>{f'<unit>{u}</unit>' if u else ''}"
                    f"</logCurveInfo>\n" for m, u in zip(curves.split(","), units.split(",")))
    return (f"<?xml version='1.0' encoding='utf-8'?>\n{head}<logs xmlns='http://www.witsml.org/schemas/1series' "
            f"version='1.4.1.1'>\n  <log uid='L1'>\n    <nullValue>{null}</nullValue>\n{infos}    <logData>\n"
            f"      <mnemonicList>{curves}</mnemonicList>\n      <unitList>{units}</unitList>\n{data}"
            f"    </logData>\n  </log>\n</logs>\n")


def test_witsml_nulls_empty_cells_and_curve_info_units(tmp_path):
    rows = ["2025-03-14T08:00:00Z,60,10", "2025-03-14T08:00:00.1Z,-999.25,", "2025-03-14T08:00:00.2Z,61,12"]
    d = io.read_log(write(tmp_path, witsml(rows), "log.xml"))
    assert d["t_s"].tolist() == [0.0, 0.1, 0.2] and np.isnan(d["omega_td_rad_s"][1]) and np.isnan(d["tau_top_Nm"][1])
    no_unit_list = witsml(rows).replace("      <unitList>,rpm,kN.m</unitList>\n", "")
    d2 = io.read_log(write(tmp_path, no_unit_list, "log2.xml"))
    assert d2["tau_top_Nm"][2] == 12e3  # units from logCurveInfo


@pytest.mark.parametrize("attack", ["billion laughs", "external entity"])
def test_witsml_xml_attacks_are_refused(tmp_path, attack):
    if attack == "billion laughs":
        head = ("<!DOCTYPE logs [<!ENTITY a 'aaaaaaaaaa'><!ENTITY b '&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;'>"
                "<!ENTITY c '&b;&b;&b;&b;&b;&b;&b;&b;&b;&b;'>]>\n")
    else:
        head = "<!DOCTYPE logs [<!ENTITY x SYSTEM 'file:///etc/passwd'>]>\n"
    text = witsml(["2025-03-14T08:00:00Z,&c;,1" if attack == "billion laughs" else "&x;,1,1"], head=head)
    with pytest.raises(dc.InvalidInputError, match="refused XML"):
        io.read_log(write(tmp_path, text, "attack.xml"))


# ---- 4. surveys ----

@pytest.mark.parametrize("name", ["survey_vendor.csv", "survey_vendor.las"])
def test_vendor_surveys_to_the_cores_format(tmp_path, capsys, case, name):
    s = io.read_survey(str(DATA / name))
    assert isinstance(s, dc.Survey)
    assert np.allclose(s.md_m, case.survey.md_m, atol=0.005 * FT)  # 0.01 ft rounding of the export
    assert s.inclination_deg == list(map(float, case.survey.inclination_deg))
    out = tmp_path / "survey.csv"
    assert cli.main(["survey", str(DATA / name), "-o", str(out)]) == 0
    assert capsys.readouterr().out.startswith(f"wrote 4 stations (MD 0 to 2500 m) to {out}")
    assert out.read_text().splitlines()[0] == "md_m,inclination_deg,azimuth_deg"
    d = case.to_dict()
    d["survey"] = {"file": str(out)}
    c = dc.Case.from_dict(d)  # the core reads it
    assert np.allclose(c.survey.md_m, case.survey.md_m, atol=0.005 * FT)


@pytest.mark.parametrize("text,needle", [
    ("MD,Inc,Azi\n0,0,0\n100,1,2\n", "column 'MD' (md) has no unit"),
    ("MD (ft),Inc,Azi\n0,0,0\n100,,2\n", "survey.csv line 3: a station needs md, inclination and azimuth"),
    ("MD (ft),Inc,Azi\n0,0,0\n0,1,2\n", "line 3: md 0 m does not increase"),
    ("MD (ft),Inc (blorp),Azi\n0,0,0\n", "unknown unit 'blorp'"),
    ("Depth (m),Azi\n0,0\n", "no inclination column"),
])
def test_bad_surveys(tmp_path, capsys, text, needle):
    one_error(capsys, cli.main(["survey", write(tmp_path, text, "survey.csv"), "-o", str(tmp_path / "s.csv")]),
              needle)
    assert not (tmp_path / "s.csv").exists()


def test_survey_map_names_the_columns(tmp_path):
    m = write(tmp_path, 'md = {column = "Depth", unit = "ft"}\ninclination = "Angle"\nazimuth = "Dir"\n', "m.toml")
    s = io.read_survey(write(tmp_path, "Depth,Angle,Dir\n0,0,0\n1000,10,20\n", "s.csv"), m)
    assert s.md_m == pytest.approx([0.0, 1000 * FT], rel=1e-15) and s.azimuth_deg == [0.0, 20.0]


# ---- 5. bad files: one line naming the column and the line, exit 2, nothing written ----

HEAD = "Time,RPM,TQ,ROP\n,rpm,kN.m,ft/h\n"
ISO = "2025-03-14T08:00:{:06.3f}Z"
GOOD = "".join(f"{ISO.format(i * 0.1)},60,10,20\n" for i in range(30))
BAD = [
    ("unknown unit", HEAD.replace("ft/h", "ft/blorp") + GOOD, "column 'ROP' (rop): unknown unit 'ft/blorp'"),
    ("wrong kind of unit", HEAD.replace("kN.m", "klbf") + GOOD, "column 'TQ' (torque): unit 'klbf' is not a torque"),
    ("no unit", "Time,RPM,TQ\n" + GOOD.replace(",20\n", "\n"), "column 'TQ' (torque) has no unit"),
    ("missing channel", "Time,RPM,ROP\n,rpm,ft/h\n" + GOOD.replace(",10,", ","), "no torque column"),
    ("missing speed", "Time,TQ\n,kN.m\n2025-03-14T08:00:00Z,1\n", "no surface (top-drive) speed column"),
    ("non-numeric cell", HEAD + GOOD + f"{ISO.format(3.0)},60,1O,20\n", "line 33: TQ = '1O' is not a number"),
    ("bad stamp", HEAD + GOOD + "2025-03-14T08:00:03.1Q,60,10,20\n",
     "line 33: Time = '2025-03-14T08:00:03.1Q' is not a time"),
    ("time backwards", HEAD + GOOD + f"{ISO.format(1.0)},60,10,20\n",
     "line 33: Time = 2025-03-14T08:00:01.000Z goes backwards"),
    ("duplicated channel", "Time,RPM,SRPM,TQ\n,rpm,rpm,kN.m\n" + GOOD.replace(",20\n", "\n").replace(",60,", ",60,60,"),
     "columns 'RPM' and 'SRPM' both look like omega_td"),
    ("duplicated name", "Time,RPM,TQ,RPM\n,rpm,kN.m,rpm\n" + GOOD, "the header names RPM more than once"),
    ("short row", HEAD + GOOD + f"{ISO.format(3.0)},60\n", "line 33: 2 values but the header names 4 columns"),
]


@pytest.mark.parametrize("name,text,needle", BAD, ids=[b[0] for b in BAD])
@pytest.mark.parametrize("output", ["e.csv", "e.las"])
def test_bad_rig_logs(tmp_path, capsys, name, text, needle, output):
    out = tmp_path / output
    line = one_error(capsys, cli.main(["estimate", str(CASE), "--data", write(tmp_path, text), "-o", str(out)]),
                     needle)
    assert "log.csv" in line
    assert not out.exists() and not list(tmp_path.glob("*.part"))


def test_a_bad_cell_past_the_first_block_names_its_file_line(tmp_path, capsys):
    """Line numbers count the preamble, the header, the units row and blank lines."""
    rows = [f"{i * 0.01:.2f},1,1000" for i in range(1, 4001)]
    rows[3210] = "32.11,1,x"
    text = "# exported by a rig\n\nt_s,omega_td_rad_s,tau_top_Nm\ns,rad/s,N.m\n" + "\n".join(rows[:2000]) + \
        "\n\n" + "\n".join(rows[2000:]) + "\n"
    from conftest import well_b_case
    path = tmp_path / "c.toml"
    well_b_case(cells=50).save(str(path))
    one_error(capsys, cli.main(["estimate", str(path), "--data", write(tmp_path, text), "-o", str(tmp_path / "e")]),
              "line 3216: tau_top_Nm = 'x' is not a number")
    assert text.splitlines()[3215] == "32.11,1,x"


def test_bad_las_and_witsml_name_the_line(tmp_path, capsys):
    las = write(tmp_path, "~Version\nVERS. 2.0 :\nWRAP. NO :\n~Well\nNULL. -999.25 :\n~Curve\nTIME.s : t\n"
                          "RPM.rpm : r\nTQ.kN.m : q\n~A\n0 60 10\n0.1 abc 11\n", "log.las")
    one_error(capsys, cli.main(["estimate", str(CASE), "--data", las, "-o", str(tmp_path / "e.csv")]),
              "log.las line 12: RPM = 'abc' is not a number")
    rows = ["2025-03-14T08:00:00Z,60,10", "2025-03-14T08:00:00.2Z,60,10", "2025-03-14T08:00:00.1Z,60,10"]
    xml = write(tmp_path, witsml(rows), "log.xml")
    one_error(capsys, cli.main(["estimate", str(CASE), "--data", xml, "-o", str(tmp_path / "e.csv")]),
              "log.xml line 13: TIME = 2025-03-14T08:00:00.100Z goes backwards")
    assert Path(xml).read_text().splitlines()[12].strip().startswith("<data>2025-03-14T08:00:00.1Z")
    one_error(capsys, cli.main(["estimate", str(CASE), "--data", write(tmp_path, "~Version\nnonsense\n", "x.las"),
                                "-o", str(tmp_path / "e.csv")]), "not a LAS 2.0 file")
    one_error(capsys, cli.main(["estimate", str(CASE), "--data", write(tmp_path, "<logs><log>", "x.xml"),
                                "-o", str(tmp_path / "e.csv")]), "not well-formed XML")
    assert not (tmp_path / "e.csv").exists()


@pytest.mark.parametrize("table,needle", [
    ({"omgea_td": "RPM"}, "unknown channel 'omgea_td'"),
    ({"omega_td": {"column": "RPM", "units": "rpm"}}, "unknown key 'units'"),
    ({"omega_td": 5}, "must be a column name or a table"),
    ({"rop": {"format": "%H"}}, "only the time channel takes a format"),
    ({"delimiter": ":"}, "delimiter must be one of"),
    ({"omega_td": "RPM", "torque": "RPM"}, "omega_td and torque both name the column 'RPM'"),
])
def test_bad_maps(tmp_path, table, needle):
    with pytest.raises(dc.InvalidInputError, match=needle):
        io.read_log(write(tmp_path, RIG), io.parse_map(table, "test map"))
