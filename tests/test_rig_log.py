"""Formation sensing from a rig log (drillcpp.rig_log.sense, the
operating-point path for data at any rate, docs/OPERATING_POINTS.md "From a
rig log"): on the paper's own truth with the rig's channels only, on bad
logs, and on the real Volve log."""
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

import drillcpp as dc
from drillcpp.rig_log import FORMATION_COLUMNS, ROW_COLUMNS, sense
from drillcpp.rigstate import STATES, read_rig_log

ROOT = Path(__file__).resolve().parents[1]
A1, A2 = dc.bit_coefficients(0.108, 60e6, 0.6, 0.011, 60e6)  # the coupled truth's bit (paper_1750m_coupled.toml)
T0 = 150.0  # s off bottom at 65 RPM before the step test


@pytest.fixture(scope="module")
def step_test():
    """The paper's coupled truth (2.5 m cells) turning off bottom to 150 s, then
    a driller's step test: ROP 20, 30, 40 m/h at 65 RPM for 80 s each, then
    30 m/h at 65, 50 and 80 RPM. The hole bottom 5 cm below the bit."""
    case = dc.Case.load(str(ROOT / "cases" / "paper_1750m_coupled.toml"))
    case.numerics.cell_size_m = 2.5
    case.drilling.hole_depth_m = 1750.05
    case.drilling.rop_m_h = [[0, 0], [T0, 0], [T0 + 1, 20], [T0 + 80, 20], [T0 + 81, 30], [T0 + 160, 30],
                             [T0 + 161, 40], [T0 + 240, 40], [T0 + 241, 30], [T0 + 400, 30]]
    case.top_drive.setpoint_rpm = [[0, 0], [5, 65], [T0 + 320, 65], [T0 + 321, 50], [T0 + 360, 50], [T0 + 361, 80],
                                   [T0 + 400, 80]]
    return case, np.asarray(dc.simulate(case, T0 + 400.0))


def rig_log(out, k):
    """What a rig logs of the truth, as means over k samples: surface RPM and
    torque, hook load, bit and hole depth, block velocity (no WOB, no
    downhole channel)."""
    c = dc.COLUMNS.index
    n = len(out) // k * k
    o = out[:n].reshape(-1, k, out.shape[1]).mean(axis=1)
    names = ["t_s", "omega_td_rad_s", "tau_top_Nm", "hook_load_N", "bit_depth_m", "hole_depth_m", "rop_m_s"]
    return {name: o[:, c(name)] for name in names}, o


@pytest.mark.parametrize("k, tol", [(100, 0.10), (400, 0.15)], ids=["1s", "4s"])
def test_step_test_on_the_coupled_truth_from_rig_channels(step_test, k, tol):
    """mu_k from the off-bottom window (the case's 0.29 within 1 %), the WOB
    from the hook load's drop, the torque on bit within 100 N m of the
    truth's on average, and a1, a2 within 10 % from 1 s means and 15 % from
    4 s means with the truth inside their 90 % intervals; every row
    classified."""
    case, out = step_test
    log, o = rig_log(out, k)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # no flow channel: the detector says so
        res = sense(log, case, friction={"settle_s": 30.0, "min_window_s": 60.0}, rig={"on_bottom_tolerance_m": 0.01})
    assert res.rows.shape == (len(log["t_s"]), len(ROW_COLUMNS))
    assert np.all(np.isin(res.rows["rig_state"], range(len(STATES))))
    assert res.summary["windows"] == 1 and res.summary["mu_kinetic"] == pytest.approx(0.29, rel=0.01)
    on = o[:, dc.COLUMNS.index("on_bottom")] > 0.5
    got = np.asarray(res.rows["tau_bit_Nm"])
    both = on & np.isfinite(got)
    assert both.sum() > 0.9 * on.sum()
    assert abs(np.mean(got[both] - o[both, dc.COLUMNS.index("tau_bit_Nm")])) < 100.0
    last = res.rows[-1]
    r = dict(zip(ROW_COLUMNS, np.asarray(last)))
    assert res.summary["identifiable"], res.summary
    assert r["a1_N"] == pytest.approx(A1, rel=tol) and r["a2_Nm"] == pytest.approx(A2, rel=tol)
    assert r["a1_N_lo"] < A1 < r["a1_N_hi"] and r["a2_Nm_lo"] < A2 < r["a2_Nm_hi"]
    assert r["eps_Pa_lo"] < 60e6 < r["eps_Pa_hi"]
    f = res.formation
    assert f.shape[1] == len(FORMATION_COLUMNS) and len(f["eps_Pa"]) == 1
    assert f["eps_lo_Pa"][0] < 60e6 < f["eps_hi_Pa"][0]
    # Teale's MSE holds the bit's whole work per volume: above eps
    assert f["mse_Pa"][0] > f["eps_Pa"][0]


def test_one_operating_point_is_not_identifiable_with_the_reason(step_test):
    """Only the first ROP level (20 m/h at 65 RPM): no split, NaN and the reason."""
    case, out = step_test
    log, _ = rig_log(out, 100)
    keep = log["t_s"] < T0 + 80
    log = {k: v[keep] for k, v in log.items()}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = sense(log, case, friction={"settle_s": 30.0, "min_window_s": 60.0}, rig={"on_bottom_tolerance_m": 0.01})
    assert not res.summary["identifiable"] and "one level" in res.summary["reason"]
    assert np.isnan(res.rows["a1_N"][-1]) and np.isnan(res.rows["a1_N_lo"][-1])


def test_no_rotation_or_all_off_bottom_gives_no_number(step_test):
    case, out = step_test
    log, _ = rig_log(out, 100)
    off = {k: v[log["t_s"] < T0] for k, v in log.items()}
    still = {**log, "omega_td_rad_s": np.zeros_like(log["omega_td_rad_s"])}
    for lg in (off, still):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            res = sense(lg, case, friction={"settle_s": 30.0, "min_window_s": 60.0},
                        rig={"on_bottom_tolerance_m": 0.01})
        assert not res.summary["identifiable"] and "no steady window" in res.summary["reason"]
        assert np.all(np.isnan(res.rows["a1_N"]))
    assert np.isnan(sense(still, case, rig={"on_bottom_tolerance_m": 0.01}).summary["mu_kinetic"])


def test_a_log_without_torque_is_refused_by_name(step_test):
    case, out = step_test
    log, _ = rig_log(out, 100)
    del log["tau_top_Nm"]
    with pytest.raises(dc.InvalidInputError, match="rig log: no tau_top_Nm"):
        sense(log, case)


def test_the_shipped_real_log_end_to_end():
    """The Volve cut (4000 rows at 4 s): every row classified, mu_k in a
    physical range with its interval, the torque on bit on bottom, and a fit
    that is either identified with intervals or says why not."""
    log = read_rig_log(str(ROOT / "examples" / "real" / "volve_f9a_4s.csv"),
                       str(ROOT / "examples" / "real" / "volve_f9a_4s.map.toml"))
    res = sense(log, dc.Case.load(str(ROOT / "cases" / "volve_f9a.toml")))
    rows = res.rows
    assert np.all(np.isin(rows["rig_state"], range(len(STATES))))
    assert 0.1 <= res.summary["mu_kinetic"] <= 0.5
    mu, lo, hi = (np.asarray(rows[c]) for c in ("mu_kinetic", "mu_kinetic_lo", "mu_kinetic_hi"))
    assert np.all(lo < mu) and np.all(mu < hi)
    on = np.asarray(rows["on_bottom"]) == 1
    assert on.mean() > 0.5 and np.isfinite(np.asarray(rows["tau_bit_Nm"])[on]).all()
    ok = np.isfinite(np.asarray(rows["a1_N_lo"]))  # NaN where no interval can be given (two single windows)
    assert np.all(np.asarray(rows["a1_N_lo"])[ok] <= np.asarray(rows["a1_N"])[ok])
    assert res.summary["identifiable"] or res.summary["reason"]


def test_the_demos_step_test_meets_the_issue_tolerances(tmp_path):
    """`make demo`'s driller's step test (drillcpp.demo.run_step_test_demo):
    the coupled truth on 1 m cells, 100 s per ROP level and 60 s per RPM
    level, rig channels only. a1 and a2 within 5 % at 100 Hz, 10 % from 1 s
    means and 15 % from 4 s means, the truth inside each 90 % interval, mu_k
    within 1 % (measured: -1.9/-2.3 %, -2.2/-2.0 %, -4.1/-0.8 %). The fourth
    row is the high-rate observer at 100 Hz on a 2.5 m grid, its a1 split
    from its own operating-point fit (observer.split = fit): within 5 %
    (measured -1.1/-2.7 %; the gradient law alone gives -49 %)."""
    from drillcpp.demo import run_step_test_demo, step_test_lines
    s = run_step_test_demo(str(tmp_path))
    a1t, a2t = s["a1_true_N"], s["a2_true_Nm"]
    assert [r["data"] for r in s["rates"]] == ["100 Hz", "1 s means", "4 s means", "observer"]
    for r, tol in zip(s["rates"], (0.05, 0.10, 0.15, 0.05)):
        assert r["reason"] == "ok", r
        assert r["mu_kinetic"] == pytest.approx(s["mu_true"], rel=0.01)
        assert r["a1_N"] == pytest.approx(a1t, rel=tol) and r["a2_Nm"] == pytest.approx(a2t, rel=tol), r
        assert r["a1_N_lo"] < a1t < r["a1_N_hi"] and r["a2_Nm_lo"] < a2t < r["a2_Nm_hi"], r
    lines = step_test_lines(s)
    assert len(lines) == 5 and "100 Hz" in lines[1] and "[" in lines[1] and "observer" in lines[4]
    assert (tmp_path / "step_test.csv").stat().st_size > 0


def test_a_first_formation_whose_windows_fell_out_has_no_top():
    """On a long log the oldest windows fall out of the newest 256 (the full
    Volve log: 18 formations): the first formation kept with no window left
    gets no top, not the depth of a later formation's window (it read 734.6 m
    below the next top at 733.0 m)."""
    from drillcpp.rig_log import _formations_table
    gone = {k: math.nan for k in ("top_m", "top_m_lo", "top_m_hi", "a1_N", "a1_N_lo", "a1_N_hi", "a2_Nm", "a2_Nm_lo",
                                  "a2_Nm_hi", "eps_Pa", "eps_Pa_lo", "eps_Pa_hi")}
    first = {**gone, "formation": 0, "points": 0, "levels": 0, "status": 1}
    later = {**gone, "formation": 1, "points": 3, "levels": 1, "status": 2, "top_m": 733.0}
    t = _formations_table([first, later], 0.108, 734.6)
    assert np.isnan(t["top_m"][0]) and t["top_m"][1] == 733.0
    kept = _formations_table([{**first, "points": 4}, later], 0.108, 730.0)
    assert kept["top_m"][0] == 730.0

