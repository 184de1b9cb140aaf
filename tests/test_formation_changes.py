"""Formation boundaries in the operating-point fit (cpp/operating_points.cpp
detect_change through drillcpp_opfit, docs/OPERATING_POINTS.md "Formation
boundaries"): a log that follows the rate law exactly, with its a1 changing
at a known depth, so the top and each formation's law are known answers; and
the paper's own coupled truth drilling from one rock into another, read from
the rig's channels only."""
import warnings
from pathlib import Path

import numpy as np
import pytest

import drillcpp as dc
from drillcpp._ffi import ffi, lib
from drillcpp.operating_points import POINT_COLUMNS, STATUS
from drillcpp.rig_log import FORMATIONS_COLUMNS, sense

ROOT = Path(__file__).resolve().parents[1]
A1, A2 = 2.2e6, 4.6e3  # N, N m: the paper's bit (docs/MODEL.md §8)
STEPS = [(20, 65), (30, 65), (40, 65), (30, 50), (30, 80)]
DEPTH0 = 1000.0


def two_rock_log(levels, top, a1b, rng, a2b=A2, dt=1.0, hold=100.0, noise=50.0):
    """Samples at dt of each (ROP m/h, RPM) level held for `hold` s, the bit
    drilling ahead from DEPTH0 at the ROP: torque on bit a2 + a1 V/omega with
    (A1, A2) above `top` [m] and (a1b, a2b) below it, plus Gaussian noise
    [N m]. Columns as OperatingPointFit.add takes them."""
    rows, t0, d0 = [], 0.0, DEPTH0
    for rop_m_h, rpm in levels:
        t = t0 + np.arange(dt, hold + dt / 2, dt)
        v = np.full(t.size, rop_m_h / 3600.0)
        depth = d0 + v * (t - t0)
        w = np.full(t.size, rpm * dc.RPM)
        below = depth >= top
        tau = np.where(below, a2b + a1b * v / w, A2 + A1 * v / w) + rng.normal(0, noise, t.size)
        rows.append(np.column_stack([t, v, w, tau, np.ones(t.size), depth, np.full(t.size, 1e5)]))
        t0, d0 = t[-1], depth[-1]
    return np.vstack(rows)


def fit_of(rows, **settings):
    f = dc.OperatingPointFit(**settings)
    f.add(*rows.T)
    return f


def top_after(levels, n_levels, frac):
    """The depth a share `frac` into level n_levels (0-based) of `levels` at 100 s each."""
    d = DEPTH0 + sum(rop / 3600.0 * 100.0 for rop, _ in levels[:n_levels])
    return d + frac * levels[n_levels][0] / 3600.0 * 100.0


@pytest.mark.parametrize("ratio", [1.5, 0.67, 2.0, 0.5], ids=["harder", "softer", "twice", "half"])
def test_a_new_rock_is_a_new_formation_with_its_top(ratio):
    """A step test, a hold at 30 m/h across the top, a step test below: two
    formations; the top within a window's drilled length (20 s at the ROP:
    0.17 m at 30 m/h) of the truth; each formation's a1 and a2 within 2 %
    with the truth inside the 90 % intervals. Softer rock by a third departs
    by only 9 % at 20 m/h and 65 RPM (below change_rel, 10 %): the look-back
    puts those windows in the new formation."""
    levels = STEPS + [(30, 65)] + STEPS
    top = top_after(levels, 5, 0.45)
    rows = two_rock_log(levels, top, ratio * A1, np.random.default_rng(7))
    with fit_of(rows, bit_radius=0.108) as f:
        found = f.formations()
        assert len(found) == 2, found
        assert found[-1]["formation"] == f.result()["formation"] and found[-1]["a1_N"] == f.result()["a1_N"]
        a, b = found
        assert a["formation"] == 0 and np.isnan(a["top_m"]) and b["formation"] == 1
        assert b["top_m"] == pytest.approx(top, abs=30 / 3600 * 20 + 1e-6), (b, top)
        assert b["top_m_lo"] <= b["top_m"] <= b["top_m_hi"]
        for r, a1 in ((a, A1), (b, ratio * A1)):
            assert r["identifiable"], r
            assert r["a1_N"] == pytest.approx(a1, rel=0.02) and r["a2_Nm"] == pytest.approx(A2, rel=0.02), r
            assert r["a1_N_lo"] < a1 < r["a1_N_hi"] and r["a2_Nm_lo"] < A2 < r["a2_Nm_hi"], r
            assert r["eps_Pa"] == pytest.approx(r["a1_N"] / (np.pi * 0.108 ** 2), rel=1e-12)


def test_the_softer_rocks_top_needs_the_look_back():
    """The top at the start of the lower step test, in rock a third softer:
    at 20 m/h and 65 RPM the torque departs by 9 % (below change_rel), so
    the run starts only at 30 m/h, 100 s (0.56 m) below the top; the look-back takes the 20 m/h windows back into the new
    formation and the top lands within a window of the truth."""
    levels = STEPS + [(30, 65)] + STEPS
    top = top_after(levels, 6, 0.02)
    rows = two_rock_log(levels, top, 0.67 * A1, np.random.default_rng(8), noise=20.0)
    with fit_of(rows) as f:
        b = f.formations()[-1]
        assert b["formation"] == 1 and b["top_m"] == pytest.approx(top, abs=20 / 3600 * 20 + 1e-6), (b, top)
        pts = f.points()
        below = np.asarray(pts["depth_first_m"]) >= b["top_m_hi"]
        dep = np.asarray(pts["departure"])
        # the new formation's first windows departed by between half of change_rel and change_rel
        first_rock_b = np.flatnonzero(below)[:3]
        assert np.all((-0.10 < dep[first_rock_b]) & (dep[first_rock_b] < -0.05)), dep[first_rock_b]


def test_one_odd_window_is_no_change_and_stays_out():
    """One window of +40 % torque (a spike, a mis-logged minute) among steady
    drilling in one rock: no new formation, the window flagged an outlier and
    left out, so the law is found as without it (a1 within 2 %)."""
    rng = np.random.default_rng(9)
    rows = two_rock_log(STEPS + [(30, 65)], 1e9, A1, rng)
    odd = (rows[:, 0] > 520) & (rows[:, 0] <= 540)
    rows[odd, 3] *= 1.4
    with fit_of(rows) as f:
        assert len(f.formations()) == 1
        pts = f.points()
        out = np.asarray(pts["outlier"]) == 1
        assert out.sum() == 1 and np.asarray(pts["departure"])[out][0] > 0.2  # the odd 20 s over most of a window
        r = f.result()
        assert r["a1_N"] == pytest.approx(A1, rel=0.02) and r["points"] == len(np.asarray(pts["outlier"])) - 1


def test_a_run_replaced_by_one_on_the_other_side_stays_out():
    """change_points = 3: two windows at +20 % then one at -20 % and the law
    again. Neither run is confirmed; all three departed alone (the first run
    was cut by the other side's), so all three are outliers and the law is
    found as without them (they went back into the fit before)."""
    rng = np.random.default_rng(12)
    rows = two_rock_log(STEPS + [(30, 65)] * 2, 1e9, A1, rng, noise=5.0)
    with fit_of(rows, change_points=3) as clean:
        a1_clean = clean.result()["a1_N"]
    t = rows[:, 0]
    win = [(t > 530 + 21 * i) & (t <= 550 + 21 * i) for i in range(3)]
    with fit_of(rows, change_points=3) as probe:  # where the windows of that hold close
        ends = np.asarray(probe.points()["t_s"])
    hold = ends[ends > 500][1:4]
    for end, factor in zip(hold, (1.2, 1.2, 0.8)):
        rows[(t > end - 20.0) & (t <= end), 3] *= factor
    with fit_of(rows, change_points=3) as f:
        pts = f.points()
        out = np.asarray(pts["outlier"]) == 1
        assert len(f.formations()) == 1 and out.sum() == 3, np.asarray(pts["departure"])
        assert f.result()["a1_N"] == pytest.approx(a1_clean, rel=1e-3)


def test_a_departing_window_without_depths_still_gives_a_top():
    """The first window of the new rock has no depth (the depth channel
    dropped out for it): the top is the other bound, not NaN."""
    levels = STEPS + [(30, 65)] + STEPS
    top = top_after(levels, 5, 0.45)
    rows = two_rock_log(levels, top, 1.5 * A1, np.random.default_rng(7))
    with fit_of(rows) as f:
        first_new = f.formations()[1]["top_m_hi"]
        pts = f.points()
        end = float(np.asarray(pts["t_s"])[np.asarray(pts["depth_first_m"]) == first_new][0])
    t = rows[:, 0]
    rows[(t > end - 20.5) & (t <= end), 5] = np.nan  # that window's depths gone (not the one before's)
    with fit_of(rows) as f:
        b = f.formations()[1]
        assert np.isfinite(b["top_m"]) and b["top_m_lo"] == b["top_m_hi"] == b["top_m"]
        assert b["top_m"] == pytest.approx(top, abs=30 / 3600 * 45)


def test_a_run_that_fades_below_change_rel_still_makes_the_change():
    """A departure of 15 % in the first window below the top and 7 % in the
    next (above half of change_rel): hysteresis makes the two a run, so the
    change is found; without it the second would clear the first."""
    rng = np.random.default_rng(10)
    rows = two_rock_log(STEPS + [(30, 65)] * 2, 1e9, A1, rng, noise=10.0)
    t = rows[:, 0]
    rows[(t > 500) & (t <= 520), 3] *= 1.15
    rows[t > 520, 3] *= 1.07
    with fit_of(rows) as f:
        found = f.formations()
        assert len(found) == 2 and found[1]["top_m"] == pytest.approx(rows[t > 500, 5][0], abs=30 / 3600 * 21)


def test_change_rel_zero_keeps_one_formation():
    """change_rel = 0 turns the detector off: one formation whose fit mixes
    both rocks (a1 well off both), the 1.9 behaviour."""
    levels = STEPS + [(30, 65)] + STEPS
    rows = two_rock_log(levels, top_after(levels, 5, 0.45), 1.5 * A1, np.random.default_rng(7))
    with fit_of(rows, change_rel=0) as f:
        assert len(f.formations()) == 1 and f.result()["formation"] == 0
        assert abs(f.result()["a1_N"] / A1 - 1) > 0.05


def test_a_change_at_one_level_is_found_before_the_law_is():
    """A single level (no line yet): the points at the new window's level
    predict it, so a 30 % step in torque at one ROP and RPM is a new
    formation, whose fit is not identifiable (one level) and says why."""
    rows = two_rock_log([(30, 65)] * 4, top_after([(30, 65)] * 4, 2, 0.0), 1.8 * A1, np.random.default_rng(11))
    with fit_of(rows) as f:
        found = f.formations()
        assert len(found) == 2 and found[1]["status"] == STATUS["one_level"] and not found[1]["identifiable"]
        assert np.isnan(found[1]["a1_N"]) and "one level" in found[1]["reason"]


@pytest.mark.parametrize("name, value, needle", [
    ("change_rel", -0.1, r"change_rel = -0\.1 must be in \[0, 10\]"),
    ("change_rel", float("nan"), r"change_rel = nan must be in \[0, 10\]"),
    ("change_rel", 15.0, r"change_rel = 15 must be in \[0, 10\] \(a share"),
    ("change_points", 0, r"change_points = 0 must be a whole number in \[1, 64\]"),
    ("change_points", 2.5, r"change_points = 2\.5 must be a whole number"),
    ("change_points", 65, r"change_points = 65 must be"),
])
def test_bad_change_settings_are_refused_with_the_field(name, value, needle):
    with dc.OperatingPointFit() as f:
        with pytest.raises(dc.InvalidInputError, match=needle):
            f.set(name, value)
        assert f.get("change_rel") == 0.10 and f.get("change_points") == 2


def test_the_c_formation_calls_refuse_bad_arguments():
    """drillcpp_opfit_formation(_count) through the real library: NULL
    handle, NULL out, an index past the formations, and a caller-sized row
    (3 columns get the first 3, 20 get NaN beyond DRILLCPP_OP_OUT_COLUMNS)."""
    with dc.OperatingPointFit() as f:
        h = f._h
        n = ffi.new("size_t *")
        assert lib.drillcpp_opfit_formation_count(ffi.NULL, n) == lib.DRILLCPP_ERR_NULL
        assert lib.drillcpp_opfit_formation_count(h, ffi.NULL) == lib.DRILLCPP_ERR_NULL
        assert lib.drillcpp_opfit_formation_count(h, n) == lib.DRILLCPP_OK and n[0] == 1
        out = ffi.new("double[20]", [7.0] * 20)
        assert lib.drillcpp_opfit_formation(h, 0, ffi.NULL, 20) == lib.DRILLCPP_ERR_NULL
        assert lib.drillcpp_opfit_formation(h, 1, out, 20) == lib.DRILLCPP_ERR_INVALID
        assert "index 1 of 1 formations" in ffi.string(lib.drillcpp_opfit_errmsg(h)).decode()
        assert lib.drillcpp_opfit_formation(h, 0, out, 3) == lib.DRILLCPP_OK
        assert out[0] == STATUS["no_points"] and out[3] == 7.0
        assert lib.drillcpp_opfit_formation(h, 0, out, 20) == lib.DRILLCPP_OK
        assert out[lib.DRILLCPP_OP_OUT_FORMATION] == 0 and np.isnan(out[lib.DRILLCPP_OP_OUT_TOP])
        assert all(np.isnan(out[i]) for i in range(lib.DRILLCPP_OP_OUT_COLUMNS, 20))
    assert len(POINT_COLUMNS) == lib.DRILLCPP_OP_PT_COLUMNS


# ---- the paper's own truth: the coupled model drilling into another rock ----

T0 = 150.0  # s turning off bottom before the first step test
HOLD_ACROSS_S = 90.0


def coupled_two_rocks(eps_b):
    """The paper's coupled truth (cases/paper_1750m_coupled.toml, 1 m cells):
    off bottom to 150 s, a driller's step test (20, 30, 40 m/h at 65 RPM for
    80 s each, 30 m/h at 50 and 80 RPM for 40 s), 90 s at 30 m/h and 65 RPM,
    the same step test again; eps 60 MPa above the top, eps_b below, sigma
    60 MPa in both. The top lies where the block has moved 3.04 m below the
    start (the hole 5 cm below the bit), 45 s into the hold."""
    case = dc.Case.load(str(ROOT / "cases" / "paper_1750m_coupled.toml"))
    case.numerics.cell_size_m = 1.0
    case.drilling.hole_depth_m = 1750.05
    seq = [(80, 20, 65), (80, 30, 65), (80, 40, 65), (40, 30, 50), (40, 30, 80)]
    seq = seq + [(HOLD_ACROSS_S, 30, 65)] + seq
    t, rop, rpm = T0, [[0, 0], [T0, 0]], [[0, 0], [5, 65]]
    for hold, v, w in seq:
        rop += [[t + 1, v], [t + hold, v]]
        rpm += [[t + 1, w], [t + hold, w]]
        t += hold
    case.drilling.rop_m_h, case.top_drive.setpoint_rpm = rop, rpm
    top = 1750.05 + (80 * (20 + 30 + 40) + 80 * 30 + 45 * 30) / 3600.0
    case.bit.formations = [[top, eps_b, 60e6]]
    with dc.Simulator(case) as sim:
        truth = sim.run_for(t)
        return case, top, truth, sim.info("static_hook_load")


@pytest.fixture(scope="module", params=[40e6, 90e6], ids=["softer", "harder"])
def two_rocks(request):
    case, top, truth, hook0 = coupled_two_rocks(request.param)
    return request.param, case, top, np.asarray(truth), truth, hook0


def test_coupled_truth_two_formations_from_rig_channels(two_rocks):
    """From 1 s means of the rig's channels (surface RPM and torque, hook
    load, depths, block velocity; no WOB, no downhole channel): two
    formations; the top within 1 m (measured 2 cm softer, 1 mm harder); each
    eps within 10 % with the truth inside its 90 % interval (measured softer
    -6.9 % and -6.3 %, harder -6.9 % and -10.1 %), except the harder rock's
    eps within 12 % and its interval short of the truth: there the string
    turns with omega swinging by half its mean, and the truth's own mean
    torques fall below a2 + a1 V/omega (the fit on its downhole torque gives
    -7 %; docs/OPERATING_POINTS.md "Formation boundaries")."""
    eps_b, case, top, out, _, _ = two_rocks
    c = dc.COLUMNS.index
    k = 100
    n = len(out) // k * k
    o = out[:n].reshape(-1, k, out.shape[1]).mean(axis=1)
    names = ["t_s", "omega_td_rad_s", "tau_top_Nm", "hook_load_N", "bit_depth_m", "hole_depth_m", "rop_m_s"]
    log = {name: o[:, c(name)] for name in names}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # no flow channel: the detector says so
        res = sense(log, case, friction={"settle_s": 30.0, "min_window_s": 60.0}, rig={"on_bottom_tolerance_m": 0.01})
    f = res.formations
    assert f.shape == (2, len(FORMATIONS_COLUMNS)) and res.summary["formations"] == 2
    assert abs(f["top_m"][1] - top) < 1.0 and res.summary["tops_m"] == [f["top_m"][1]]
    assert np.isnan(f["top_lo_m"][0]) and 1750.0 <= f["top_m"][0] < f["top_m"][1]  # the first: its first window
    for i, (eps, tol, inside) in enumerate(((60e6, 0.10, True), (eps_b, 0.10 if eps_b < 60e6 else 0.12, eps_b < 60e6))):
        assert f["fit_status"][i] == STATUS["ok"]
        assert f["eps_Pa"][i] == pytest.approx(eps, rel=tol), (i, f["eps_Pa"][i])
        if inside:
            assert f["eps_lo_Pa"][i] < eps < f["eps_hi_Pa"][i], (i, f["eps_lo_Pa"][i], f["eps_hi_Pa"][i])
    # each row carries its own formation's fit: the last rows are the lower rock's
    last = dict(zip(res.rows.columns, np.asarray(res.rows[-1])))
    assert last["eps_Pa"] == pytest.approx(f["eps_Pa"][1], rel=1e-12)


def test_coupled_truth_two_formations_in_the_high_rate_observer(two_rocks):
    """The high-rate observer at 100 Hz (2.5 m cells, observer.split = fit)
    on the same truth from the rig's channels with 1 % noise (the demo's
    rig_channels: the WOB from the hook load, the bit depth from the block):
    its own operating-point fit finds the two formations
    (Observer.formations()); the top within 1 m (measured 0.29 m deep in
    both: the block's depth runs ahead of the bit's by the string's
    compression, about WOB / k = 0.25 m), each eps within 10 % with the truth
    inside its interval (measured -1.2 % above; -3.5 % softer, -4.1 % harder
    below), and the last row's a1 pinned to the lower rock's fit."""
    from drillcpp import demo
    eps_b, case, top, _, truth, hook0 = two_rocks
    data = demo.rig_channels(truth, hook0, case.drilling.bit_depth_m, case.drilling.hole_depth_m,
                             np.random.default_rng(1))
    oc = demo.observer_case(case)
    oc.numerics.cell_size_m = 2.5
    a1, a2 = dc.bit_coefficients(0.108, 60e6, 0.6, 0.011, 60e6)
    oc.observer = dc.ObserverSettings(mu_static=demo.INITIAL["mu_static"], mu_kinetic=demo.INITIAL["mu_kinetic"],
                                      a1_N=demo.INITIAL["a1_fraction"] * a1, a2_Nm=demo.INITIAL["a2_fraction"] * a2,
                                      input="surface-torque", split="fit")
    meas, oc = demo.measurement_matrix(oc, data)
    area = np.pi * 0.108 ** 2
    with dc.Observer(oc) as obs:
        est = obs.run(meas)
        found = obs.formations()
        pts = obs.split_points()
        # a connection after drilling (a stand added, the string rebuilt): the
        # windows and formations carry over (docs/OBSERVER.md "The string follows the depth")
        obs.set_bit_depth(obs.bit_depth + 27.5)
        np.testing.assert_array_equal(np.asarray(obs.split_points()), np.asarray(pts))
        assert [f["a1_N"] for f in obs.formations()] == [f["a1_N"] for f in found]
    assert len(found) == 2, found
    assert abs(found[1]["top_m"] - top) < 1.0 and found[1]["top_m_lo"] <= found[1]["top_m"] <= found[1]["top_m_hi"]
    for f, eps in zip(found, (60e6, eps_b)):
        assert f["identifiable"], f
        assert f["a1_N"] / area == pytest.approx(eps, rel=0.10), f
        assert f["a1_N_lo"] / area < eps < f["a1_N_hi"] / area, f
    assert est["a1_N"][-1] == pytest.approx(found[1]["a1_N"], rel=1e-12) and est["split"][-1] == STATUS["ok"]
    assert len(pts["t_s"]) == found[0]["points"] + found[1]["points"] + int(np.sum(pts["outlier"]))
