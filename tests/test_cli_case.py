"""Case files, the CLI and the numpy interface."""
import csv
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import drillcpp as dc
from conftest import well_b_case

CASES = Path(__file__).parents[1] / "cases"


def test_case_round_trip(tmp_path):
    case = dc.Case.load(str(CASES / "paper_1750m.toml"))
    f = tmp_path / "c.toml"
    case.save(str(f))
    again = dc.Case.load(str(f))
    assert again == case
    a = dc.simulate(case, 2.0)
    b = dc.simulate(again, 2.0)
    assert np.array_equal(a, b, equal_nan=True)


def test_survey_from_csv_file(tmp_path):
    (tmp_path / "s.csv").write_text("md_m,inclination_deg,azimuth_deg\n0,0,0\n500,0,0\n1600,60,0\n3000,60,0\n")
    case = well_b_case(cells=200)
    d = case.to_dict()
    d["survey"] = {"file": "s.csv"}
    case2 = dc.Case.from_dict(d, base_dir=str(tmp_path))
    with dc.Simulator(case) as s1, dc.Simulator(case2) as s2, dc.Simulator(case2.copy()) as s3:
        breakoff = s1.info("breakoff_torque")
        assert breakoff == s2.info("breakoff_torque") == s3.info("breakoff_torque")
    (tmp_path / "saved").mkdir()
    case2.save(str(tmp_path / "saved" / "c.toml"))  # elsewhere: the stations go inline
    with dc.Simulator(dc.Case.load(str(tmp_path / "saved" / "c.toml"))) as s4:
        assert s4.info("breakoff_torque") == breakoff  # stations saved inline


def test_cli_simulate_writes_csv_and_plot(tmp_path):
    out, png = tmp_path / "o.csv", tmp_path / "o.png"
    r = subprocess.run([sys.executable, "-m", "drillcpp", "simulate", str(CASES / "well_b.toml"), "-o", str(out),
                        "--duration", "3", "--plot", str(png)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    with open(out) as f:
        header = next(csv.reader(f))
    assert header[:11] == ["t_s", "omega_td_rad_s", "tau_motor_Nm", "tau_top_Nm", "omega_bit_rad_s", "tau_bit_Nm",
                           "rop_m_s", "bit_depth_m", "on_bottom", "bit_angle_rad", "ssi"]
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    assert data.shape == (300, len(dc.COLUMNS))
    assert np.allclose(data[:, 0], np.arange(1, 301) * 0.01)
    # same numbers as the library called directly
    direct = dc.simulate(dc.Case.load(str(CASES / "well_b.toml")), 3.0)
    assert np.allclose(data[:, 1], direct[:, 1], rtol=1e-8, atol=1e-12)
    assert png.stat().st_size > 10_000 and png.read_bytes()[:4] == b"\x89PNG"


def test_run_writes_into_caller_array_without_copy():
    with dc.Simulator(well_b_case(cells=200)) as sim:
        buf = np.zeros((50, len(dc.COLUMNS)))
        ret = sim.run(50, out=buf)
        assert ret is buf and np.all(buf[:, 0] > 0)
        prof = np.zeros(sim.nodes)
        assert sim.profile("x", out=prof) is prof and prof[-1] == pytest.approx(2500.0)


def test_run_with_input_arrays_matches_schedules():
    """Driving the run with per-sample arrays equals the same inputs as a schedule."""
    case = well_b_case(cells=200)
    case.top_drive.setpoint_rpm = [[0.0, 30.0]]
    case.top_drive.setpoint_filter_s = 0.5
    with dc.Simulator(case) as sim:
        a = sim.run(300)
        sim.reset()
        inputs = np.zeros((300, 3))
        inputs[:, 0] = 30.0 * dc.RPM
        b = sim.run(300, inputs)
    assert np.array_equal(a, b, equal_nan=True)


def test_python_header_matches_library():
    from drillcpp import _ffi
    assert dc.lib.drillcpp_version_number() == dc.lib.DRILLCPP_VERSION_NUMBER
    repo_header = (Path(__file__).parents[1] / "include" / "drillcpp.h").read_text()
    assert _ffi.cdef_text(repo_header) == _ffi.cdef_text(_ffi.header_text())


def test_cli_simulate_log_feeds_estimate(tmp_path):
    """`drillcpp simulate` writes a log that `drillcpp estimate` reads directly."""
    log, est, png = tmp_path / "log.csv", tmp_path / "est.csv", tmp_path / "est.png"
    case = CASES / "well_b.toml"
    r = subprocess.run([sys.executable, "-m", "drillcpp", "simulate", str(case), "-o", str(log), "--duration", "20"],
                       capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    r = subprocess.run([sys.executable, "-m", "drillcpp", "estimate", str(case), "--data", str(log), "-o", str(est),
                        "--plot", str(png)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    with open(est) as f:
        header = next(csv.reader(f))
    assert header[:10] == ["t_s", "omega_td_est_rad_s", "omega_bit_rad_s", "tau_bit_Nm", "bit_angle_rad", "mu_static",
                           "mu_kinetic", "a1_N", "a2_Nm", "phase"]
    e = np.loadtxt(est, delimiter=",", skiprows=1)
    truth = np.loadtxt(log, delimiter=",", skiprows=1)
    assert e.shape[0] == truth.shape[0]
    # the CLI gives the library's numbers for the same log
    from drillcpp.estimate import read_log
    direct = dc.estimate(dc.Case.load(str(case)), read_log(str(log)))
    assert np.allclose(e, direct, rtol=1e-7, atol=1e-9, equal_nan=True)  # the interval columns are NaN until a fit holds
    assert np.all(e[:, 5] >= e[:, 6])  # mu_s >= mu_k throughout
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_cli_estimate_bad_log(tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("t_s,omega_td_rad_s\n0.0,1.0\n0.01,1.0\n")
    r = subprocess.run([sys.executable, "-m", "drillcpp", "estimate", str(CASES / "well_b.toml"), "--data", str(bad),
                        "-o", str(tmp_path / "e.csv")], capture_output=True, text=True, timeout=60)
    assert r.returncode != 0 and "torque column" in r.stderr and "Traceback" not in r.stderr
    back = tmp_path / "back.csv"
    back.write_text("t_s,omega_td_rad_s,tau_top_Nm\n0.0,1.0,10\n0.02,1.0,10\n0.01,1.0,10\n")
    r = subprocess.run([sys.executable, "-m", "drillcpp", "estimate", str(CASES / "well_b.toml"), "--data", str(back),
                        "-o", str(tmp_path / "e.csv")], capture_output=True, text=True, timeout=60)
    assert r.returncode != 0 and "backwards" in r.stderr and len(r.stderr.strip().splitlines()) == 1


def test_unsetting_one_side_of_a_group_keeps_the_other():
    """`cells` or `cell_size_m` (an either/or group): giving one replaces the other,
    but unsetting one (None) must leave the other as given. It used to clear both,
    so `numerics.cell_size_m, numerics.cells = 1.0, None` ran the default 1000
    cells (1048 nodes on the paper's string) instead of 1 m cells (1764 nodes):
    the demo's "1 m truth" was a 1.75 m truth."""
    c = dc.Case.load(str(CASES / "paper_1750m.toml"))
    c.numerics.cell_size_m, c.numerics.cells = 1.0, None
    assert c.numerics.is_set("cell_size_m") and not c.numerics.is_set("cells")
    with dc.Simulator(c) as s:
        assert s.info("nodes") == 1764          # 1750 m of string on 1 m cells, plus one node per section
    c.numerics.cells = 700                      # a value replaces the other side
    assert not c.numerics.is_set("cell_size_m") and c.numerics.cells == 700
    c.numerics.cell_size_m = None               # unsetting the side that is not set changes nothing
    assert c.numerics.cells == 700 and c.numerics.is_set("cells")
