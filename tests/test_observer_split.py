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
    """Tolerance 5 % with the truth inside the 90 % intervals (measured -1.6 % and
    -2.5 %); the gradient law on the same rows misses a1 by over 30 % (measured
    -53 %), which is what the fit is for."""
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


def observe(case, split, **settings):
    truth = dc.simulate(case, case.numerics.duration_s)
    data = {k: np.asarray(truth[k]) for k in ("t_s", "omega_td_rad_s", "tau_top_Nm", "rop_m_s", "wob_N",
                                              "bit_depth_m", "hole_depth_m")}
    oc = case.copy()
    oc.observer = dc.ObserverSettings(input="surface-torque", split=split, **settings)
    meas, oc = measurement_matrix(oc, data)
    with dc.Observer(oc) as obs:
        return obs.run(meas)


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
