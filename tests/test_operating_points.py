"""The bit-rock law from operating points (cpp/operating_points.cpp through
drillcpp_opfit, docs/OPERATING_POINTS.md): tau_b = a2 + a1 V / omega fitted
across the ROP and RPM levels a driller holds, with 90 % intervals."""
from pathlib import Path

import numpy as np
import pytest
from scipy import stats

import drillcpp as dc
from drillcpp.operating_points import STATUS

CASES = Path(__file__).resolve().parents[1] / "cases"
A1, A2 = 2.2e6, 4.6e3  # N, N m: the paper's bit (docs/MODEL.md §8)


def law_log(levels, rng, dt=1.0, hold=100.0, noise=150.0, swing=0.3, wob=True):
    """A synthetic log that follows the rate law exactly at each level (ROP m/h,
    RPM), with stick-slip-like swings of omega (a share `swing` of the mean at
    0.2 Hz, which average out over a cycle) and Gaussian torque noise."""
    rows = []
    t0 = 0.0
    for rop_m_h, rpm in levels:
        t = t0 + np.arange(0.0, hold, dt)
        v = np.full(t.size, rop_m_h / 3600.0)
        w_mean = rpm * dc.RPM
        w = w_mean * (1 + swing * np.sin(2 * np.pi * 0.2 * t))
        tau = A2 + A1 * v / w_mean + rng.normal(0, noise, t.size)
        rows.append(np.column_stack([t, v, w, tau, np.ones(t.size), 1000 + 0.01 * t, np.full(t.size, 1e5)]))
        t0 = t[-1] + dt
    r = np.vstack(rows)
    if not wob:
        r[:, 6] = np.nan
    return r


def fit_of(rows, **settings):
    f = dc.OperatingPointFit(**settings)
    f.add(*rows.T)
    return f


STEPS = [(20, 65), (30, 65), (40, 65), (30, 50), (30, 80)]


def test_recovers_the_law_across_levels_at_1_hz():
    # The law holds exactly at each level: the fit on the windows' means finds
    # a1 and a2 to the noise (150 N m per sample, 5 windows of 20 s per level:
    # about 1 % of a2), and eps = a1 / (pi a^2).
    r = fit_of(law_log(STEPS, np.random.default_rng(1)), bit_radius=0.108).result()
    assert r["identifiable"] and r["levels"] == 5 and r["points"] >= 20
    assert r["a1_N"] == pytest.approx(A1, rel=0.03) and r["a2_Nm"] == pytest.approx(A2, rel=0.02)
    assert r["a1_N_lo"] < A1 < r["a1_N_hi"] and r["a2_Nm_lo"] < A2 < r["a2_Nm_hi"]
    assert r["eps_Pa"] == pytest.approx(r["a1_N"] / (np.pi * 0.108 ** 2), rel=1e-12)


def test_intervals_are_calibrated():
    # 300 logs with independent noise: the 90 % intervals hold the truth in
    # about 90 % of them (binomial sd at n = 300 is 1.7 %: 84 % to 95 %).
    rng = np.random.default_rng(2)
    hit1 = hit2 = 0
    n = 300
    for _ in range(n):
        r = fit_of(law_log(STEPS[:4], rng, hold=60.0, noise=400.0)).result()
        hit1 += r["a1_N_lo"] <= A1 <= r["a1_N_hi"]
        hit2 += r["a2_Nm_lo"] <= A2 <= r["a2_Nm_hi"]
    assert 0.84 <= hit1 / n <= 0.95 and 0.84 <= hit2 / n <= 0.95, (hit1 / n, hit2 / n)


def test_intervals_equal_an_independent_least_squares_with_scipy():
    # The same fit written out with numpy and scipy.stats.t on the library's
    # own points (levels grouped as documented): a1, a2 to rounding, the
    # interval half-widths to the t table's 3 decimals.
    f = fit_of(law_log(STEPS, np.random.default_rng(3), noise=600.0))
    r = f.result()
    p = np.asarray(f.points())
    x, y = p[:, 0], p[:, 1]
    order = np.argsort(x)
    x, y = x[order], y[order]
    levels, j = [], 0
    while j < len(x):
        k = j
        k += 1
        while k < len(x) and x[k] <= x[k - 1] * 1.02:
            k += 1
        levels.append((x[j:k].mean(), y[j:k].mean()))
        j = k
    lx, ly = np.array(levels).T
    L = len(lx)
    a1, a2 = np.polyfit(lx, ly, 1)
    s2 = np.sum((ly - (a2 + a1 * lx)) ** 2) / (L - 2)
    sxx = np.sum((lx - lx.mean()) ** 2)
    tq = stats.t.ppf(0.95, L - 2)
    assert r["a1_N"] == pytest.approx(a1, rel=1e-9) and r["a2_Nm"] == pytest.approx(a2, rel=1e-9)
    assert (r["a1_N_hi"] - r["a1_N"]) == pytest.approx(tq * np.sqrt(s2 / sxx), rel=2e-3)
    assert (r["a2_Nm_hi"] - r["a2_Nm"]) == pytest.approx(tq * np.sqrt(s2 * (1 / L + lx.mean() ** 2 / sxx)), rel=2e-3)


@pytest.mark.parametrize("levels,status,needle", [
    ([(30, 65)], "one level", "one level of V/omega"),
    ([(30, 65), (33, 65)], "narrow", "span too little"),  # two levels 10 % apart: below min_span 0.15
])
def test_not_identifiable_says_why(levels, status, needle):
    r = fit_of(law_log(levels, np.random.default_rng(4))).result()
    assert not r["identifiable"] and needle in r["reason"]
    assert np.isnan(r["a1_N"]) and np.isnan(r["a2_Nm"]) and np.isnan(r["a1_N_lo"])  # no number to trust


def test_off_bottom_or_no_rotation_gives_no_points():
    rows = law_log(STEPS, np.random.default_rng(5))
    off = rows.copy()
    off[:, 4] = 0.0  # off bottom all along
    still = rows.copy()
    still[:, 2] = 0.0  # not rotating
    for r in (off, still):
        res = fit_of(r).result()
        assert res["points"] == 0 and not res["identifiable"] and "no steady window" in res["reason"]


def test_a_building_wob_is_not_steady():
    # While the wear flats hold the bit, the WOB climbs as the string
    # compresses: no window of that transient may become a point.
    rows = law_log(STEPS[:3], np.random.default_rng(6), wob=False)
    t = rows[:, 0]
    rows[:, 6] = np.where(t < 100, 2e4 + 600.0 * t, 1e5)  # 600 N/s for the first level, then steady
    pts = np.asarray(fit_of(rows).points())
    assert len(pts) > 0 and pts[:, 4].min() >= 100.0


@pytest.fixture(scope="module")
def step_test():
    """The paper's coupled truth (2.5 m cells) under a driller's step test: off
    bottom at 65 RPM to 30 s, then ROP 20, 30, 40 m/h at 65 RPM for 80 s each,
    30 m/h at 65, 50 and 80 RPM."""
    case = dc.Case.load(str(CASES / "paper_1750m_coupled.toml"))
    case.numerics.cell_size_m = 2.5
    case.drilling.rop_m_h = [[0, 0], [30, 0], [31, 20], [110, 20], [111, 30], [190, 30], [191, 40], [270, 40],
                             [271, 30], [430, 30]]
    case.top_drive.setpoint_rpm = [[0, 0], [5, 65], [350, 65], [351, 50], [390, 50], [391, 80], [430, 80]]
    return case, np.asarray(dc.simulate(case, 430.0))


def test_coupled_truth_driller_step_test(step_test):
    # The paper's truth (the coupled axial-torsional model, depth-of-cut bit)
    # under a driller's step test: ROP 20/30/40 m/h at 65 RPM, then 50 and 80
    # RPM at 30 m/h. The fit of the truth's torque on bit on V / mean(omega)
    # recovers a1 = pi a^2 eps and a2 = mu_gamma a^2 l sigma within 5 % at
    # 100 Hz, 10 % from 1 s means and 15 % from 4 s means (the depth-of-cut
    # bit departs from the rate law across RPM: at 1 s about -4 % on a1), and
    # the intervals hold the truth. (The observer's torque on bit from
    # surface torque alone is not wired to this fit yet: docs/OPERATING_POINTS.md.)
    case, out = step_test
    c = dc.COLUMNS.index
    a1t, a2t = dc.bit_coefficients(0.108, 60e6, 0.6, 0.011, 60e6)
    for k, tol in [(1, 0.05), (100, 0.10), (400, 0.15)]:
        n = len(out) // k * k
        o = out[:n].reshape(-1, k, out.shape[1]).mean(axis=1)
        f = dc.OperatingPointFit(bit_radius=0.108)
        f.add(o[:, c("t_s")], o[:, c("rop_m_s")], o[:, c("omega_td_rad_s")], o[:, c("tau_bit_Nm")],
              o[:, c("on_bottom")] > 0.5, o[:, c("bit_depth_m")], o[:, c("wob_N")])
        r = f.result()
        assert r["identifiable"] and r["levels"] >= 4, (k, r)
        assert r["a1_N"] == pytest.approx(a1t, rel=tol) and r["a2_Nm"] == pytest.approx(a2t, rel=tol), (k, r)
        assert r["a1_N_lo"] < a1t < r["a1_N_hi"] and r["a2_Nm_lo"] < a2t < r["a2_Nm_hi"], (k, r)
        assert r["eps_Pa"] == pytest.approx(60e6, rel=tol)


def test_coupled_truth_step_test_from_rig_channels(step_test):
    # The same step test with only what a rig logs: surface torque, surface
    # RPM, block velocity, hook load. mu_k from the off-bottom torque before
    # the tag (the string turning at 65 RPM), the WOB from the hook load's
    # drop against off bottom, the torque on bit as the surface torque less
    # mu_k times the string's sliding torque at that WOB (the case's
    # soft-string model): a1 and a2 within 5 % at 100 Hz, 10 % from 1 s means
    # and 15 % from 4 s means, the truth inside the intervals.
    from drillcpp.operating_points import off_bottom_mu, torque_on_bit
    case, out = step_test
    c = dc.COLUMNS.index
    a1t, a2t = dc.bit_coefficients(0.108, 60e6, 0.6, 0.011, 60e6)
    t = out[:, c("t_s")]
    off = (t > 20) & (t < 30)
    hook_off = out[off, c("hook_load_N")].mean()
    with dc.Observer(case) as obs:
        mu = off_bottom_mu(obs, out[off, c("tau_top_Nm")].mean())
        assert mu == pytest.approx(0.29, rel=0.01)  # the case's mu_kinetic
        for k, tol in [(1, 0.05), (100, 0.10), (400, 0.15)]:
            n = len(out) // k * k
            o = out[:n].reshape(-1, k, out.shape[1]).mean(axis=1)
            wob = np.clip(hook_off - o[:, c("hook_load_N")], 0.0, 3e5)
            tob = torque_on_bit(obs, o[:, c("tau_top_Nm")], wob, mu)
            on = o[:, c("on_bottom")] > 0.5
            assert abs(np.mean(tob[on] - o[on, c("tau_bit_Nm")])) < 150.0  # N m, against 5-8 kN m on bit
            f = dc.OperatingPointFit(bit_radius=0.108)
            f.add(o[:, c("t_s")], o[:, c("rop_m_s")], o[:, c("omega_td_rad_s")], tob, on, o[:, c("bit_depth_m")], wob)
            r = f.result()
            assert r["identifiable"], (k, r)
            assert r["a1_N"] == pytest.approx(a1t, rel=tol) and r["a2_Nm"] == pytest.approx(a2t, rel=tol), (k, r)
            assert r["a1_N_lo"] < a1t < r["a1_N_hi"] and r["a2_Nm_lo"] < a2t < r["a2_Nm_hi"], (k, r)
        with pytest.raises(dc.InvalidInputError, match=r"wob = -5 N must be in \[0, "):
            obs.string_torque(-5.0)


def test_bad_input_is_refused_with_the_field():
    f = dc.OperatingPointFit()
    with pytest.raises(dc.InvalidInputError, match=r"rows\[1\]\.time = 1 s does not increase"):
        f.add([1.0, 1.0], [0.01, 0.01], [7.0, 7.0], [5e3, 5e3])
    assert f.result()["points"] == 0
    with pytest.raises(dc.InvalidInputError, match=r"bit_radius = 4\.25 m .*inches"):
        f.set("bit_radius", 4.25)
    with pytest.raises(dc.InvalidInputError, match=r"confidence = 0\.5 must be 0\.90, 0\.95 or 0\.99"):
        f.set("confidence", 0.5)
    with pytest.raises(dc.InvalidInputError, match="unknown setting 'windw'"):
        f.set("windw", 10)
    assert f.get("window") == 20.0 and f.get("min_levels") == 2


def test_a_negative_coefficient_is_not_trusted():
    """Torque on bit that falls with V/omega (a negative a1), or a line that
    crosses zero torque at a V/omega above 0 (a negative a2): the fit gives
    its numbers for diagnosis and says they are not the law (status
    unphysical, not identifiable), as the real Volve log does with a side
    friction that is off."""
    rng = np.random.default_rng(3)
    levels = [(20, 65), (30, 65), (40, 65), (30, 50), (30, 80)]
    for sign_a1, a2 in ((1.0, -3000.0), (-1.0, 9000.0)):
        rows = law_log(levels, rng, noise=20.0)
        v, w = rows[:, 1], rows[:, 2]
        w_mean = np.repeat([rpm * dc.RPM for _, rpm in levels], len(rows) // len(levels))
        rows[:, 3] = a2 + sign_a1 * A1 * v / w_mean + rng.normal(0, 20.0, len(rows))
        r = fit_of(rows).result()
        assert r["status"] == STATUS["unphysical"] and not r["identifiable"], r
        assert "not trusted" in r["reason"] and np.isfinite(r["a1_N"]) and np.isfinite(r["a2_Nm"])
        assert (r["a2_Nm_hi"] < 0) if sign_a1 > 0 else (r["a1_N_hi"] < 0)


def test_a_negative_coefficient_inside_a_wide_interval_is_not_trusted_either():
    """An intercept a little below zero with an interval reaching above it
    (a2 = -150 N m against 400 N m of noise): the law's coefficients are
    positive, so a negative estimate is not the law whatever its interval."""
    rng = np.random.default_rng(0)
    levels = [(20, 65), (30, 65), (40, 65)]
    rows = law_log(levels, rng, noise=400.0, hold=60.0)
    w_mean = np.repeat([rpm * dc.RPM for _, rpm in levels], len(rows) // len(levels))
    rows[:, 3] = -150.0 + A1 * rows[:, 1] / w_mean + rng.normal(0, 400.0, len(rows))
    r = fit_of(rows).result()
    assert r["a2_Nm"] < 0 < r["a2_Nm_hi"], r
    assert r["status"] == STATUS["unphysical"] and not r["identifiable"]
