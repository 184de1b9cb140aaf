"""The observer's a1/a2 split from operating points (observer.split = "fit",
docs/OBSERVER.md "The split from operating points"): on the paper's own truth
(the coupled axial-torsional model, depth-of-cut bit) the gradient law alone
fails and the fit holds; at one operating point nothing is pinned and the
observer's rows are those of the gradient law, to the bit; in stick-slip
no window makes a point."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import drillcpp as dc
from drillcpp import demo
from drillcpp.estimate import measurement_matrix

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "cases" / "paper_1750m.toml"


@pytest.fixture(scope="module")
def step_truth():
    """make demo's driller's step test on the coupled truth, 1 m cells."""
    case = demo.step_test_case(dc.Case.load(demo.default_case_path()))
    tc = case.copy()
    tc.numerics.cell_size_m = 1.0
    truth, hook0 = demo.simulate_truth(tc, case.numerics.duration_s)
    return case, truth, hook0


def test_coupled_truth_fit_holds_and_the_gradient_law_alone_does_not(step_truth):
    """Tolerance 5 % with the truth inside the 90 % intervals (measured -1.1 % and
    -2.7 %); the gradient law on the same rows misses a1 by over 30 % (measured
    -49 %), which is what the fit is for."""
    case, truth, hook0 = step_truth
    a1t, a2t = case.bit.coefficients()
    fit = demo.step_test_observer(case, truth, hook0)
    assert fit["reason"] == "ok", fit
    assert fit["a1_N"] == pytest.approx(a1t, rel=0.05) and fit["a2_Nm"] == pytest.approx(a2t, rel=0.05), fit
    assert fit["a1_N_lo"] < a1t < fit["a1_N_hi"] and fit["a2_Nm_lo"] < a2t < fit["a2_Nm_hi"], fit
    assert fit["mu_kinetic"] == pytest.approx(case.friction.mu_kinetic, rel=0.01)
    grad = demo.step_test_observer(case, truth, hook0, split="gradient")
    assert grad["reason"] == "gradient" and np.isnan(grad["a1_N_lo"]) and np.isnan(grad["a2_Nm_hi"])
    assert abs(grad["a1_N"] / a1t - 1) > 0.30, grad


def rate_law_case(levels, rpm=80.0, smooth=False):
    """The torsional paper case (its own rate law is the truth) under ROP levels
    (hold s, ROP m/h) at rpm, after 60 s rotating off bottom. smooth: half the
    rock's specific energy and 50 times the viscous damping (1 1/s), so that
    the bit does not stick at 100 RPM."""
    c = dc.Case.load(str(CASE))
    if smooth:
        c.bit.specific_energy_Pa = 0.5 * c.bit.specific_energy_Pa
        c.friction.viscous_damping_1_s = 1.0
    c.drilling.hole_depth_m = float(c.value("drilling.bit_depth_m")) + 0.05
    t, rop = 60.0, [[0.0, 0.0], [60.0, 0.0]]
    for hold, v in levels:
        rop += [[t + 1.0, v], [t + hold, v]]
        t += hold
    c.drilling.rop_m_h = rop
    c.top_drive.setpoint_rpm = [[0.0, 0.0], [5.0, rpm]]
    c.numerics.duration_s = t
    return c


def observe(case, split, drop=None, **settings):
    """The observer on the case's simulation (surface channels, the WOB and depths);
    drop: rows whose speed and torque are NaN (dropouts)."""
    truth = dc.simulate(case, case.numerics.duration_s)
    data = {k: np.array(truth[k]) for k in ("t_s", "omega_td_rad_s", "tau_top_Nm", "rop_m_s", "wob_N",
                                            "bit_depth_m", "hole_depth_m")}
    if drop is not None:
        data["omega_td_rad_s"][drop] = np.nan
        data["tau_top_Nm"][drop] = np.nan
    oc = case.copy()
    oc.observer = dc.ObserverSettings(input="surface-torque", split=split, **settings)
    meas, oc = measurement_matrix(oc, data)
    with dc.Observer(oc) as obs:
        return obs.run(meas)


def test_smooth_rate_law_truth_fit_recovers_the_simulated_law():
    """The observer's own model family, drilling without stick-slip (smooth:
    heavy viscous damping, 1 1/s, whose drag, 4 kN m at 100 RPM, is as large as
    a2 and must come off the measured torque): ROP 15, 30, 45 m/h give a1 and a2
    within 1 % of the simulated law (measured -0.1 %, +0.1 %), a1 pinned from the
    first holding fit to the end."""
    case = rate_law_case([(80.0, 15.0), (80.0, 30.0), (80.0, 45.0)], rpm=100.0, smooth=True)
    a1t, a2t = case.bit.coefficients()
    est = observe(case, "fit", mu_static=0.3, mu_kinetic=0.2, a1_N=0.5 * a1t, a2_Nm=0.5 * a2t)
    last = est[-1]
    assert last["split"] == 0
    assert last["a1_N"] == pytest.approx(a1t, rel=0.01) and last["a2_Nm"] == pytest.approx(a2t, rel=0.01), last
    pinned = np.flatnonzero(np.isfinite(np.asarray(est["a1_N_lo"])))
    assert len(pinned) and np.all(np.diff(pinned) == 1) and pinned[-1] == len(est) - 1


def test_a_dropout_ends_the_operating_point_window():
    """A window takes only unbroken data: a dropout (NaN speed and torque) ends
    it without a point, as in the slow-log path. Two ROP levels on the smooth
    case: clean, the second level's windows make the split (status 0); with a
    0.5 s dropout every 8 s through the second level no 20 s window completes
    there, so only the first level has points (status 2, one level)."""
    case = rate_law_case([(80.0, 15.0), (60.0, 45.0)], rpm=100.0, smooth=True)
    a1t, a2t = case.bit.coefficients()
    kw = dict(mu_static=0.3, mu_kinetic=0.2, a1_N=0.5 * a1t, a2_Nm=0.5 * a2t)
    clean = observe(case, "fit", **kw)
    t = np.arange(1, int(round(case.numerics.duration_s / 0.01)) + 1) * 0.01
    holes = (t > 143.0) & (((t - 143.0) % 8.0) < 0.5)
    broken = observe(case, "fit", drop=holes, **kw)
    assert clean[-1]["split"] == 0
    assert broken[-1]["split"] == 2 and np.all(np.isnan(np.asarray(broken["a1_N_lo"])))


def test_stick_slip_windows_make_no_point_and_pin_nothing():
    """The paper's torsional case at 80 RPM sticks and slips on bottom (the bit
    stops every cycle): mean torques there do not follow a2 + a1 V/omega-bar
    (measured: a fit over them put a1 at -56 %), so every window is left out
    for stick-slip (torque std over mean above torque_cv_max = 0.3; measured
    0.45 to 0.75 of the torque on bit), the status says so, and a1 stays the
    gradient law's, to the bit."""
    case = rate_law_case([(80.0, 15.0), (80.0, 30.0), (80.0, 45.0)])
    a1t, a2t = case.bit.coefficients()
    kw = dict(mu_static=0.3, mu_kinetic=0.2, a1_N=0.5 * a1t, a2_Nm=0.5 * a2t)
    fit, grad = observe(case, "fit", **kw), observe(case, "gradient", **kw)
    split = np.asarray(fit["split"])
    assert split[-1] == dc.operating_points.STATUS["stick_slip"] and not np.any(split == 0)
    assert "stick-slip" in dc.operating_points.status_text(int(split[-1]))
    assert np.all(np.isnan(np.asarray(fit["a1_N_lo"])))
    np.testing.assert_array_equal(np.asarray(fit["a1_N"]), np.asarray(grad["a1_N"]))


def test_one_operating_point_pins_nothing_and_matches_the_gradient_law_bit_for_bit():
    """A single ROP level: the fit cannot split (one level), so a1 stays the
    gradient law's and every estimate equals observer.split = gradient's."""
    case = rate_law_case([(120.0, 30.0)], rpm=100.0, smooth=True)
    a1t, a2t = case.bit.coefficients()
    kw = dict(mu_static=0.3, mu_kinetic=0.2, a1_N=0.5 * a1t, a2_Nm=0.5 * a2t)
    fit, grad = observe(case, "fit", **kw), observe(case, "gradient", **kw)
    split = np.asarray(fit["split"])
    assert set(np.unique(split)) == {1.0, 2.0} and split[-1] == 2  # no points, then one level
    assert np.all(np.asarray(grad["split"]) == -1)
    for c in ("a1_N_lo", "a1_N_hi", "a2_Nm_lo", "a2_Nm_hi"):
        assert np.all(np.isnan(np.asarray(fit[c])))
    same = [c for c in dc.EST_COLUMNS if c not in ("split",)]
    a, b = np.asarray(fit)[:, [dc.EST_COLUMNS.index(c) for c in same]], np.asarray(grad)[:, [dc.EST_COLUMNS.index(c)
                                                                                              for c in same]]
    np.testing.assert_array_equal(a, b)


def test_a_misspelt_split_is_refused_naming_the_choices(tmp_path):
    c = dc.Case.load(str(CASE))
    c.observer = dc.ObserverSettings(split="fitted")
    with pytest.raises(dc.DrillcppError, match=r"\[observer\] split must be one of fit,gradient.*fitted"):
        dc.Observer(c)


def test_mu_k_interval_from_off_bottom_windows_holds_the_truth():
    """mu_kinetic_lo/_hi (cpp/obs_friction.hpp): NaN until three steady 20 s
    windows off bottom, then Student's t over the window estimates. On the paper
    case rotating off bottom at 100 RPM, with 1 % noise on speed and torque, the
    truth 0.29 lies inside in at least 18 of 20 noise draws (measured 20 of 20;
    the half-width is about 1.3e-4: the windows of a steady simulation agree)."""
    c = dc.Case.load(str(CASE))
    c.drilling.rop_m_h = 0.0
    c.drilling.hole_depth_m = float(c.value("drilling.bit_depth_m")) + 50.0
    c.top_drive.setpoint_rpm = [[0.0, 0.0], [5.0, 100.0]]
    truth = dc.simulate(c, 300.0)
    base = {k: np.array(truth[k]) for k in ("t_s", "omega_td_rad_s", "tau_top_Nm", "rop_m_s", "wob_N",
                                            "bit_depth_m", "hole_depth_m")}
    inside = 0
    for seed in range(20):
        rng = np.random.default_rng(seed)
        d = dict(base)
        for k in ("omega_td_rad_s", "tau_top_Nm"):
            d[k] = base[k] * (1 + 0.01 * rng.standard_normal(len(base[k])))
        oc = c.copy()
        oc.observer = dc.ObserverSettings(mu_static=0.3, mu_kinetic=0.2, input="surface-torque")
        meas, oc = measurement_matrix(oc, d)
        with dc.Observer(oc) as obs:
            est = obs.run(meas)
        lo, hi = np.asarray(est["mu_kinetic_lo"]), np.asarray(est["mu_kinetic_hi"])
        assert np.all(np.isnan(lo[: int(40 / 0.01)]))          # fewer than three windows in the first 40 s
        assert np.isfinite(lo[-1]) and lo[-1] < hi[-1] and hi[-1] - lo[-1] < 0.01
        inside += lo[-1] < c.friction.mu_kinetic < hi[-1]
    assert inside >= 18, inside
