"""Sweeps and the stick-slip map (drillcpp.sweeps, `drillcpp map`, `drillcpp replay`):
real library, real processes, a real Dask LocalCluster on 127.0.0.1."""
import math
import os
import warnings

import numpy as np
import pytest
from pathlib import Path

import drillcpp as dc
from drillcpp import sweeps
from drillcpp._stream import CsvWriter
from drillcpp.cli import main
from drillcpp.estimate import settled_estimates


def write_csv(path, columns, data):
    with CsvWriter(path, columns) as w:
        w.write(data)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
WELL_B = os.path.join(ROOT, "cases", "well_b.toml")
PAPER = os.path.join(ROOT, "cases", "paper_1750m.toml")
GRID = {"top_drive.setpoint_rpm": [40.0, 120.0], "friction.mu_static": [0.3, 0.35]}


@pytest.fixture(scope="module")
def well_b():
    case = dc.Case.load(WELL_B)
    case.numerics.cells = 400   # short runs: a coarser grid
    return case


def test_grid_points_product_and_list():
    pts = sweeps.grid_points({"a.x": [1, 2], "b.y": [3, 4, 5]})
    assert pts[:4] == [{"a.x": 1, "b.y": 3}, {"a.x": 1, "b.y": 4}, {"a.x": 1, "b.y": 5}, {"a.x": 2, "b.y": 3}]
    assert len(pts) == 6
    assert sweeps.grid_points([{"a.x": 1}, {"a.x": 7}]) == [{"a.x": 1}, {"a.x": 7}]
    with pytest.raises(dc.InvalidInputError):
        sweeps.grid_points([{"a.x": 1}, {"b.y": 2}])


def test_set_value_tables_and_sections(well_b):
    c = sweeps.with_values(well_b, {"friction.mu_static": 0.4, "section[1].length_m": 200.0,
                                    "top_drive.mode": "speed"})
    assert c.friction.mu_static == 0.4 and c.sections[1].length_m == 200.0 and c.top_drive.mode == "speed"
    assert well_b.friction.mu_static == 0.3  # a copy
    for bad in ("friction.nope", "nosuch.key", "section[5].length_m", "mu_static"):
        with pytest.raises(dc.CaseError):
            sweeps.with_values(well_b, {bad: 1.0})


def test_sweep_metrics_match_a_direct_run(well_b):
    res = dc.sweep(well_b, {"top_drive.setpoint_rpm": [40.0]}, duration_s=30.0, transient_s=10.0, workers=1)
    c = well_b.copy()
    c.top_drive.setpoint_rpm = 40.0
    out = dc.simulate(c, 30.0)
    w = out["omega_bit_rad_s"][out["t_s"] > 10.0]
    assert res["ssi"][0] == (w.max() - w.min()) / (2 * w.mean())
    assert res["bit_peak_rpm"][0] == pytest.approx(w.max() / dc.RPM, rel=1e-12)
    assert res["top_drive.setpoint_rpm"][0] == 40.0 and res["error"][0] == ""
    assert res.rows == 1 and set(sweeps.METRICS) <= set(res.columns)


def test_serial_processes_and_dask_identical(well_b):
    """The same sweep in this process, in local processes and on a Dask cluster
    (a LocalCluster on 127.0.0.1, two worker processes): bit-identical."""
    distributed = pytest.importorskip("distributed")
    serial = dc.sweep(well_b, GRID, duration_s=20.0, workers=1)
    local = dc.sweep(well_b, GRID, duration_s=20.0, workers=2)
    calls = []
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        on_dask = dc.sweep(well_b, GRID, duration_s=20.0, scheduler=cluster.scheduler_address,
                           progress=lambda d, n: calls.append((d, n)))
        with distributed.Client(cluster) as client:   # a Client works as well as an address
            again = dc.sweep(well_b, GRID, duration_s=20.0, scheduler=client)
    assert calls[-1] == (4, 4) and len(calls) == 4
    assert serial.rows == 4
    for k in serial.columns:
        for other in (local, on_dask, again):
            assert np.array_equal(serial[k], other[k]), k
    # the points differ (the sweep did vary the case)
    assert len(set(serial["ssi"].tolist())) == 4


def test_unreachable_scheduler(well_b):
    pytest.importorskip("distributed")
    with pytest.raises(dc.InvalidInputError, match="Dask scheduler"):
        sweeps.run_tasks(abs, [1], scheduler="tcp://127.0.0.1:9")


def test_failed_point_is_nan_and_warned(well_b):
    with pytest.warns(dc.DrillcppWarning, match="1 of 2 points failed"):
        res = dc.sweep(well_b, [{"friction.mu_kinetic": 0.1}, {"friction.mu_kinetic": 0.5}], duration_s=20.0,
                       workers=1)
    assert res["error"][0] == "" and "mu_kinetic" in res["error"][1]
    assert math.isfinite(res["ssi"][0]) and math.isnan(res["ssi"][1])


def test_bad_durations(well_b):
    for kw in (dict(duration_s=0.0), dict(duration_s=10.0, transient_s=10.0), dict(duration_s=math.nan)):
        with pytest.raises(dc.InvalidInputError):
            dc.sweep(well_b, {"top_drive.setpoint_rpm": [40]}, workers=1, **kw)


def test_parse_range():
    assert sweeps.parse_range("30:200:10").tolist() == list(range(30, 201, 10))
    assert sweeps.parse_range("0:1:0.25").tolist() == [0, 0.25, 0.5, 0.75, 1.0]
    assert sweeps.parse_range("5,7").tolist() == [5, 7] and sweeps.parse_range("40").tolist() == [40]
    for bad in ("1:2", "2:1:1", "0:10:0", "a", "1,,2"):
        with pytest.raises(dc.InvalidInputError):
            sweeps.parse_range(bad)


def test_drilling_case_starts_on_bottom(well_b):
    c = sweeps.drilling_case(well_b, 60.0, rop_m_h=20.0, duration_s=2.0)
    out = dc.simulate(c, 2.0)
    assert np.all(out["on_bottom"] == 1) and np.allclose(out["rop_m_s"], 20.0 / 3600)
    assert out["bit_depth_m"][-1] == pytest.approx(2500.0 + 2.0 * 20.0 / 3600, rel=1e-9)
    assert c.top_drive.setpoint_rpm == 60.0 and c.drilling.wob_kN == 0.0


def test_bit_response_wob_to_rop():
    paper = dc.Case.load(PAPER)
    rop = sweeps.bit_response(paper)
    a, eps, l, sigma, mg = 0.108, 60e6, 0.011, 60e6, 0.6
    w = 65 * dc.RPM
    # V = omega (W - a l sigma) / (2 pi a zeta eps): the case's 100 kN at 65 RPM drills ~29 m/h
    assert rop(100e3, w) == pytest.approx(w * (100e3 - a * l * sigma) / (2 * math.pi * a * 0.6 * eps), rel=1e-12)
    assert rop(100e3, w) * 3600 == pytest.approx(28.8, abs=0.1)
    assert rop(a * l * sigma * 0.99, w) == 0.0
    with pytest.raises(dc.CaseError, match="physical bit"):
        sweeps.bit_response(dc.Case.load(WELL_B))
    c = sweeps.drilling_case(paper, 65.0, wob_kN=100.0)
    assert c.drilling.rop_m_h == pytest.approx(rop(100e3, w) * 3600, rel=1e-12) and c.drilling.wob_kN == 100.0


def test_well_b_map_pi(well_b):
    """Well B under PI stick-slips at 40 RPM (ssi > 1) and not at 160 RPM; the map's table."""
    maps = dc.stick_slip_map(well_b, [40.0, 160.0], rop_m_h=[0.0, 10.0], top_drive="pi", duration_s=40.0,
                             transient_s=20.0, workers=2)
    res = maps["pi"]
    assert list(maps) == ["pi"] and res.rows == 4
    assert res["setpoint_rpm"].tolist() == [40, 40, 160, 160] and res["rop_m_h"] == pytest.approx([0, 10, 0, 10])
    ssi = res["ssi"]
    assert ssi[0] > 1.2 and ssi[2] < 0.5
    assert res["stick_fraction"][0] > 0.2 and res["bit_peak_rpm"][0] > 80
    assert sweeps.boundary_rpm(res) == {0.0: 160.0, 10.0: 160.0}
    assert sweeps.free_ranges(res) == {0.0: [(160.0, 160.0)], 10.0: [(160.0, 160.0)]}
    res.grid = (np.array([10.0, 20, 30, 40]), np.array([1.0, 2.0]), "rop_m_h")
    res._cols["ssi"] = np.array([0.1, 2, 0.2, 0.5, 2, 2, 0.1, 0.1])
    assert sweeps.format_ranges(sweeps.free_ranges(res)) == "1: 10-20, 40; 2: 20, 40"
    assert sweeps.boundary_rpm(res) == {1.0: 40.0, 2.0: 40.0}
    assert res.grid[2] == "rop_m_h"


def test_with_estimates_last_healthy_settled():
    paper = dc.Case.load(PAPER)
    est = {"t_s": np.arange(6.0), "mu_static": [0.3, 0.40, 0.41, 0.41, 0.41, 0.9],
           "mu_kinetic": [0.2, 0.28, 0.29, 0.29, 0.29, 0.9], "a1_N": [1e6, 1e6, 1e6, 1.5e6, 2.1e6, 9e9],
           "a2_Nm": [2e3, 2e3, 2e3, 3e3, 4.4e3, 9e9], "phase": [0, 1, 1, 4, 4, 4], "health": [0, 0, 1, 0, 0, 2]}
    vals = settled_estimates(est)
    assert vals == {"mu_static": 0.41, "mu_kinetic": 0.29, "a1_N": 2.1e6, "a2_Nm": 4.4e3}
    c = dc.with_estimates(paper, est)
    assert c.friction.mu_static == 0.41 and c.friction.mu_kinetic == 0.29
    a1, a2 = c.bit.coefficients()   # the physical bit kept, its rock changed
    assert a1 == pytest.approx(2.1e6, rel=1e-12) and a2 == pytest.approx(4.4e3, rel=1e-12)
    assert c.bit.radius_m == 0.108
    sweeps.bit_response(c)   # still defined
    c2 = dc.with_estimates(dc.Case.load(WELL_B), est)   # a1/a2 bit
    assert c2.bit.a1_N == 2.1e6 and c2.bit.a2_Nm == 4.4e3
    off = dict(est, phase=[0, 1, 1, 1, 1, 1])
    with pytest.warns(dc.DrillcppWarning, match="a1_N and a2_Nm never settled"):
        c3 = dc.with_estimates(paper, off)
    assert c3.bit.coefficients() == paper.bit.coefficients()
    with pytest.raises(dc.InvalidInputError, match="health"):
        settled_estimates({k: v for k, v in est.items() if k != "health"})


def test_cli_map_and_from(tmp_path, capsys, well_b):
    case = tmp_path / "wb.toml"
    well_b.save(str(case))
    est = dc.Table(np.array([[0.0, 0.32, 0.2, 1e6, 2e3, 1.0, 0.0]]),
                   ["t_s", "mu_static", "mu_kinetic", "a1_N", "a2_Nm", "phase", "health"])
    write_csv(str(tmp_path / "est.csv"), list(est.columns), np.asarray(est))
    out = tmp_path / "map"
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dc.DrillcppWarning)   # a1, a2 never settled in this log
        rc = main(["map", str(case), "--rpm", "40:160:120", "--rop", "5", "--duration", "30", "--transient", "15",
                   "--from", str(tmp_path / "est.csv"), "-o", str(out), "--workers", "2"])
    text = capsys.readouterr().out
    assert rc == 0, text
    assert "mu_static 0.32" in text and "pi: 1 of 2 points stick-slip free" in text
    assert "free set points [RPM] by ROP m/h: 5: 160;" in text
    assert (out / "map_pi.png").stat().st_size > 1000
    rows = np.genfromtxt(out / "map_pi.csv", delimiter=",", names=True)
    assert rows["setpoint_rpm"].tolist() == [40, 160] and rows["ssi"][0] > 1 > rows["ssi"][1]


def test_cli_map_errors(tmp_path, capsys):
    assert main(["map", WELL_B, "--rpm", "1:2", "--rop", "5", "-o", str(tmp_path)]) == 2
    assert "start:stop:step" in capsys.readouterr().err
    assert main(["map", WELL_B, "--rpm", "40", "--wob", "50", "-o", str(tmp_path), "--no-plot"]) == 2
    assert "physical bit" in capsys.readouterr().err
    assert main(["map", WELL_B, "--rpm", "40", "--rop", "5", "--top-drive", "pid", "-o", str(tmp_path),
                 "--no-plot"]) == 2
    assert "[top_drive] mode" in capsys.readouterr().err


def test_replay_folder_matches_estimate(tmp_path, capsys, well_b):
    logs = tmp_path / "logs"
    logs.mkdir()
    for rpm in (40.0, 60.0):
        c = well_b.copy()
        c.top_drive.setpoint_rpm = [[0.0, 0.0], [2.0, rpm]]
        out = dc.simulate(c, 8.0)
        write_csv(str(logs / f"run{int(rpm)}.csv"), list(out.columns), np.asarray(out))
    (logs / "notes.txt").write_text("not a log")
    case = tmp_path / "wb.toml"
    well_b.save(str(case))
    assert main(["replay", str(case), str(logs), "-o", str(tmp_path / "est"), "--workers", "2"]) == 0
    text = capsys.readouterr().out
    assert "run40.csv: wrote 800 estimates" in text and "run60.csv" in text
    from drillcpp.estimate import estimate_file
    estimate_file(str(case), str(logs / "run60.csv"), str(tmp_path / "direct.csv"), warn=lambda m: None)
    assert (tmp_path / "direct.csv").read_bytes() == (tmp_path / "est" / "run60_est.csv").read_bytes()
    (logs / "bad.csv").write_text("t_s,omega_td_rad_s,tau_top_Nm\n0,x,1\n")
    assert main(["replay", str(case), str(logs), "-o", str(tmp_path / "est")]) == 2
    assert "bad.csv" in capsys.readouterr().err
    assert main(["replay", str(case), str(tmp_path / "nothing"), "-o", str(tmp_path / "e")]) == 2


def test_with_estimates_of_values_puts_them_into_a_copy():
    """drillcpp.with_estimates (drillcpp.estimate; Case itself knows no estimates) puts the values into a copy."""
    case = dc.Case.load(str(Path(__file__).resolve().parents[1] / "cases" / "paper_1750m.toml"))
    tuned = dc.with_estimates(case, {"mu_static": 0.4, "mu_kinetic": 0.3, "a1_N": 2e6, "a2_Nm": 4000.0})
    assert (tuned.friction.mu_static, tuned.friction.mu_kinetic) == (0.4, 0.3)
    assert tuned.bit.coefficients() == pytest.approx((2e6, 4000.0), rel=1e-12)
    assert case.friction.mu_static == 0.42  # the original is untouched
