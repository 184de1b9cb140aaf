"""Side friction along a log (drillcpp.friction over the core's
drillcpp_string_*, docs/OPERATING_POINTS.md "Side friction along a log"):
the string at any bit depth against closed forms, the torque tare, mu_k per
off-bottom window with calibrated intervals on a simulation, and the real
Volve log."""
import math
from pathlib import Path

import numpy as np
import pytest

import drillcpp as dc
from drillcpp.friction import (StringAtDepth, broomstick_curves, log_friction, off_bottom_friction,
                               t_quantile, tare_per_row, torque_tare)
from drillcpp.plotting import broomstick_plot
from drillcpp.rigstate import STATES, read_rig_log, rig_states

ROOT = Path(__file__).resolve().parents[1]
G = 9.81
OFF, SLIPS = STATES.index("rotating_off_bottom"), STATES.index("in_slips")


def one_section_case(md, inc, length=1000.0, od=0.127, id_=0.1, density=7850.0, mud=0.0, sections=None):
    text = "".join(f"""
[[section]]
name = "{name}"
length_m = {ln}
od_m = {o}
id_m = {i}
shear_modulus_Pa = 79.3e9
density_kg_m3 = {rho}
""" for name, ln, o, i, rho in (sections or [("pipe", length, od, id_, density)]))
    text += f"""
[survey]
md_m = {list(map(float, md))}
inclination_deg = {list(map(float, inc))}
azimuth_deg = {[0.0] * len(md)}

[friction]
normal_force = "soft-string"
mud_density_kg_m3 = {mud}
gravity_m_s2 = {G}
mu_static = 0.3
mu_kinetic = 0.25
viscous_damping_1_s = 0.0

[numerics]
cell_size_m = 5.0
"""
    return dc.Case.loads(text)


def test_t_quantile_against_scipy():
    from scipy import stats
    for p in (0.95, 0.975, 0.995):
        for dof in (1, 2, 3, 5, 10, 30, 200):
            tol = 8e-3 if dof < 5 else 1e-3 if dof < 10 else 3e-5
            assert t_quantile(p, dof) == pytest.approx(stats.t.ppf(p, dof), rel=tol), (p, dof)


def test_straight_inclined_hole_matches_the_closed_form_at_every_depth():
    """In a straight hole at inclination theta the normal force is the
    weight's cross component w sin(theta), the tension the axial one: the
    torque per mu is r_o w sin(theta) L, the hook loads w L (cos(theta) +/-
    mu sin(theta)), for a string whose length follows the bit (to 1e-9)."""
    th = math.radians(40.0)
    od, id_, rho, mud = 0.127, 0.1, 7850.0, 1200.0
    case = one_section_case([0, 3000], [40, 40], 1000.0, od, id_, rho, mud)
    w = G * math.pi / 4 * (od ** 2 - id_ ** 2) * (rho - mud)
    with StringAtDepth(case) as s:
        assert s.case_bit_depth == pytest.approx(1000.0) and s.min_bit_depth == pytest.approx(0.0)
        for d in (400.0, 1000.0, 2500.0):
            mu = 0.3
            l = s.loads(d, 0.0, mu)
            assert l["length_m"] == pytest.approx(d)
            assert l["torque_per_mu_Nm"] == pytest.approx(od / 2 * w * math.sin(th) * d, rel=1e-9)
            assert l["hanging_N"] == pytest.approx(w * math.cos(th) * d, rel=1e-9)
            assert l["pick_up_N"] == pytest.approx(w * d * (math.cos(th) + mu * math.sin(th)), rel=1e-9)
            assert l["slack_off_N"] == pytest.approx(w * d * (math.cos(th) - mu * math.sin(th)), rel=1e-9)
        # a WOB takes the same off the tension all along: the hook load drops by it
        assert s.loads(1000.0, 2e4)["hanging_N"] == pytest.approx(w * math.cos(th) * 1000.0 - 2e4, rel=1e-9)


def test_pick_up_through_a_bend_follows_the_capstan_law():
    """Weightless pipe (as dense as the mud) through a 90 deg build over 300 m,
    heavy collars lying in the horizontal below: the pick-up tension at the
    heel is mu w_c L_c, and the bend multiplies it by exp(mu pi/2) (the
    capstan law); rotating, the tension is 0 in the bend, so only the collars
    press on the wall (to 0.2 %: Heun's step on 1 m nodes)."""
    mud = 2000.0
    od_c, id_c, rho_c, lc = 0.2, 0.07, 7850.0, 200.0
    case = one_section_case([0, 100, 400, 2000], [0, 0, 90, 90], mud=mud,
                            sections=[("pipe", 800.0, 0.127, 0.1, mud), ("collars", lc, od_c, id_c, rho_c)])
    wc = G * math.pi / 4 * (od_c ** 2 - id_c ** 2) * (rho_c - mud)
    mu = 0.3
    with StringAtDepth(case) as s:
        l = s.loads(1000.0, 0.0, mu)
        assert l["pick_up_N"] == pytest.approx(mu * wc * lc * math.exp(mu * math.pi / 2), rel=2e-3)
        assert l["hanging_N"] == pytest.approx(0.0, abs=1e-6 * wc * lc)
        assert l["torque_per_mu_Nm"] == pytest.approx(od_c / 2 * wc * lc, rel=2e-3)


def test_at_the_cases_own_depth_it_is_the_observers_string_torque():
    """Two quadratures of the same soft-string normal force (the observer's
    grid, this one's 1 m nodes) agree within 0.1 %, on bottom too."""
    case = dc.Case.load(str(ROOT / "cases" / "paper_1750m.toml"))
    with StringAtDepth(case) as s, dc.Observer(case) as o:
        for wob in (0.0, 1e5):
            assert s.loads(s.case_bit_depth, wob)["torque_per_mu_Nm"] == pytest.approx(o.string_torque(wob), rel=1e-3)
        # the string grows with the hole: deeper in the build, more contact
        t = s.table([1200.0, 1500.0, 1750.0])["torque_per_mu_Nm"]
        assert t[0] < t[1] < t[2]


@pytest.mark.parametrize("args, words", [
    ((100.0,), "leaves no room for the top section"),
    ((1e6,), "beyond the survey's last station"),
    ((float("nan"),), "bit_depth = nan"),
    ((1700.0, -5.0), "wob = -5 N must be >= 0"),
    ((1700.0, 1e9), "exceeds the string's hanging weight"),
    ((1700.0, 0.0, 1.5), "mu_axial = 1.5 must be in [0, 1]"),
])
def test_bad_loads_are_refused_by_name(args, words):
    case = dc.Case.load(str(ROOT / "cases" / "paper_1750m.toml"))
    with StringAtDepth(case) as s:
        with pytest.raises(dc.InvalidInputError, match=words.replace("[", r"\[").replace("]", r"\]")) as e:
            s.loads(*args)
        assert e.value.field == ("bit_depth" if len(args) == 1 else "wob" if len(args) == 2 else "mu_axial")


def test_the_tare_is_the_median_of_still_in_slips_rows():
    """A sensor reading -1.2 kN m at rest: each in-slips period gives it back
    through its make-up spikes and the spin-down a 30 s RPM average shows
    (rows still reading rotation are left out); before the first period the
    first period's tare, after it the latest."""
    rng = np.random.default_rng(1)
    n = 600
    t = np.arange(n) * 4.0
    state = np.full(n, OFF)
    omega = np.full(n, 10.0)
    tq = 5000.0 + rng.normal(0, 100, n)
    tares = {100: -1200.0, 400: -800.0}
    for a, tare in tares.items():
        state[a:a + 30] = SLIPS
        omega[a:a + 30] = 0.0
        omega[a:a + 5] = 8.0  # the average still spinning down: the top drive braking reads other torque
        tq[a:a + 5] = -3000.0
        tq[a + 5:a + 30] = tare + rng.normal(0, 30, 25)
        tq[a + 12] = 25e3  # make-up spike
    log = {"t_s": t, "tau_top_Nm": tq, "omega_td_rad_s": omega}
    tab = torque_tare(log, {"rig_state": state})
    assert len(tab["tare_Nm"]) == 2
    assert tab["tare_Nm"] == pytest.approx(list(tares.values()), abs=30.0)
    assert tab["rows"] == pytest.approx([25, 25])
    per_row = tare_per_row(t, tab)
    assert per_row[0] == per_row[399] == tab["tare_Nm"][0] and per_row[400] == per_row[-1] == tab["tare_Nm"][1]
    assert len(torque_tare(log, {"rig_state": np.full(n, OFF)})["tare_Nm"]) == 0
    assert np.all(tare_per_row(t, torque_tare(log, {"rig_state": np.full(n, OFF)})) == 0)


@pytest.fixture(scope="module")
def off_bottom_truth():
    """The paper's string turning off bottom at 90 RPM for 200 s (no ROP, no
    WOB), 1 m cells: the surface torque the simulator gives, in 1 s means."""
    case = dc.Case.load(str(ROOT / "cases" / "paper_1750m.toml"))
    case.drilling.rop_m_h = [[0.0, 0.0]]
    case.drilling.wob_kN = [[0.0, 0.0]]
    case.drilling.hole_depth_m = 1760.0
    case.top_drive.setpoint_rpm = [[0.0, 0.0], [5.0, 90.0]]
    case.numerics.cell_size_m = 1.0
    case.numerics.duration_s = 200.0
    with dc.Simulator(case) as sim:
        tr = sim.run_for(200.0)
    t = np.asarray(tr["t_s"])
    k = int(round(1.0 / (t[1] - t[0])))
    n = len(t) // k
    mean = lambda c: np.asarray(tr[c])[:n * k].reshape(n, k).mean(axis=1)  # noqa: E731
    return case, mean("t_s"), mean("tau_top_Nm"), mean("omega_td_rad_s")


def test_off_bottom_mu_from_a_simulation_is_unbiased_and_its_interval_calibrated(off_bottom_truth):
    """Truth: the simulator's own string at mu_k = 0.29. The steady torque of
    each window, less the tare and the drag, over the string's torque per mu
    gives mu_k within 1 %; with measurement noise (250 N m, white, on 1 s
    means) and a tare of +1.5 kN m seen in an in-slips period, the 90 %
    interval holds the truth in 84 to 96 % of 300 noise draws (the binomial
    spread at n = 300 is 1.7 %)."""
    case, t, tq, w = off_bottom_truth
    steady = t >= 40.0
    t, tq, w = t[steady], tq[steady], w[steady]
    n = len(t)
    state = np.full(n, OFF)
    state[:20] = SLIPS  # an in-slips period first: the tare
    depth = np.full(n, 1750.0)
    states = {"rig_state": state, "bit_depth_m": depth}
    w_log = w.copy()
    w_log[:20] = 0.0
    tare = 1500.0
    rng = np.random.default_rng(7)
    inside, mus = 0, []
    with StringAtDepth(case) as s:
        exact = off_bottom_friction({"t_s": t, "tau_top_Nm": np.where(state == SLIPS, 0.0, tq), "omega_td_rad_s": w_log},
                                    states, s, settle_s=0.0)
        assert len(exact["mu_kinetic"]) == 1
        assert exact["mu_kinetic"][0] == pytest.approx(0.29, rel=0.01)
        assert exact["drag_Nm"][0] > 0  # the paper case has viscous damping: it is taken off
        draws = 300
        for _ in range(draws):
            meas = np.where(state == SLIPS, 0.0, tq) + tare + rng.normal(0, 250.0, n)
            win = off_bottom_friction({"t_s": t, "tau_top_Nm": meas, "omega_td_rad_s": w_log}, states, s, settle_s=0.0)
            mu, lo, hi = win["mu_kinetic"][0], win["mu_kinetic_lo"][0], win["mu_kinetic_hi"][0]
            inside += lo <= exact["mu_kinetic"][0] <= hi
            mus.append(mu)
    assert 0.84 <= inside / draws <= 0.96
    assert np.mean(mus) == pytest.approx(exact["mu_kinetic"][0], abs=0.002)


def test_no_off_bottom_rotation_gives_no_window_not_a_number(off_bottom_truth):
    case, t, tq, w = off_bottom_truth
    n = len(t)
    with StringAtDepth(case) as s:
        for state in (np.full(n, STATES.index("rotating_on_bottom")), np.full(n, OFF)):
            ww = w if state[0] == OFF else w
            log = {"t_s": t, "tau_top_Nm": tq, "omega_td_rad_s": ww * (0.0 if state[0] == OFF else 1.0)}
            win = off_bottom_friction(log, {"rig_state": state, "bit_depth_m": np.full(n, 1750.0)}, s)
            assert len(win["mu_kinetic"]) == 0
    with pytest.raises(dc.InvalidInputError, match="no tau_top_Nm"):
        off_bottom_friction({"t_s": t}, {"rig_state": np.full(n, OFF), "bit_depth_m": np.full(n, 1750.0)}, s)


REAL = ROOT.parent / "shared" / "data" / "real" / "volve_TSPP3_F-9A_2009-07-03_4s.csv"


@pytest.mark.parametrize("path", [
    pytest.param(REAL, marks=pytest.mark.skipif(not REAL.exists(), reason="needs ../shared/data/real"), id="whole-14h"),
    pytest.param(ROOT / "examples" / "real" / "volve_f9a_4s.csv", id="shipped-cut")])
def test_the_real_volve_log_gives_mu_along_depth(path, tmp_path):
    """The shipped real log (14 h at 4 s): every row classified, the tare
    from its connections, and mu_k per off-bottom window; the windows the
    function trusts carry an interval, their rows-weighted median (the log's
    mu_k) lies in 0.1 to 0.5, and the broomstick plot is written."""
    log = read_rig_log(str(path), str(ROOT / "tests" / "data" / "volve_f9a_map.toml"))
    states = rig_states(log)
    assert np.all(np.isin(states["rig_state"], range(len(STATES))))
    tare = torque_tare(log, states)
    assert len(tare["tare_Nm"]) >= 2 and np.all(np.abs(tare["tare_Nm"]) < 3e3)
    case = dc.Case.load(str(ROOT / "cases" / "volve_f9a.toml"))
    with StringAtDepth(case) as s:
        win = off_bottom_friction(log, states, s, tare)
        ok = np.asarray(win["trusted"]) == 1
        assert ok.sum() >= 2
        mu = np.asarray(win["mu_kinetic"])[ok]
        summary = log_friction(win)
        assert summary["windows"] == ok.sum() and 0.1 <= summary["mu_kinetic"] <= 0.5
        assert summary["mu_kinetic_lo"] <= summary["mu_kinetic"] <= summary["mu_kinetic_hi"]
        assert np.all(np.asarray(win["mu_kinetic_lo"])[ok] < mu) and np.all(mu < np.asarray(win["mu_kinetic_hi"])[ok])
        broomstick_plot(str(tmp_path / "broom.png"), log, states, s, win, tare)
        assert (tmp_path / "broom.png").stat().st_size > 10_000
        c = broomstick_curves(s, [800.0, 900.0], 6e5)
        assert np.all(c["pick_up_N_mu0.3"] > c["rotating_N"]) and np.all(c["rotating_N"] > c["slack_off_N_mu0.3"])
