"""Drilling on bottom: bit-rock law, stick at the bit, tagging bottom, SSI (MODEL.md §8)."""
import math
from pathlib import Path

import numpy as np
import pytest

import drillcpp as dc
from conftest import well_b_case

CASES = Path(__file__).parents[1] / "cases"


def drilling_case(rpm=120.0, a1=2.2e6, a2=4.6e3, rop_m_h=30.0, wob_kN=80.0, cells=500, kt=0.1):
    case = well_b_case(cells=cells, normal_force="soft-string", mud_density_kg_m3=1200.0,
                       omega_threshold_rad_s=0.1, viscous_damping_1_s=kt)
    case.top_drive.setpoint_rpm = [[0.0, 0.0], [10.0, rpm]]
    # omega_c sets the torque that restarts a stuck bit while the block moves: a2 + a1 v / omega_c
    case.bit = dc.Bit(a1_N=a1, a2_Nm=a2, omega_threshold_rad_s=1.0)
    # rotating off bottom until the start-up has settled; the block starts at 60 s
    # and the bit tags 1 cm lower
    case.drilling = dc.Drilling(rop_m_h=[[0.0, 0.0], [60.0, 0.0], [61.0, rop_m_h]], wob_kN=wob_kN,
                                bit_depth_m=2500.0, hole_depth_m=2500.01)
    return case


def test_bit_coefficients_helper_model_numbers():
    a1, a2 = dc.bit_coefficients(0.108, 60e6, 0.6, 0.011, 60e6)
    assert a1 == pytest.approx(2.2e6, rel=0.005)
    assert a2 == pytest.approx(4.6e3, rel=0.005)
    tob = a2 + a1 * (30 / 3600) / (30 * dc.RPM)
    assert tob == pytest.approx(10.5e3, rel=0.005)
    case = drilling_case()
    case.bit = dc.Bit(radius_m=0.108, specific_energy_Pa=60e6, mu_gamma=0.6, wear_flat_m=0.011,
                      contact_stress_Pa=60e6)
    assert case.bit.coefficients() == (a1, a2)


@pytest.mark.parametrize("args,field,value", [
    ((-0.108, 60e6, 0.6, 0.011, 60e6), "bit.radius_m", "-0.108"),
    ((0.108, 0.0, 0.6, 0.011, 60e6), "bit.specific_energy_Pa", "0"),
    ((0.108, 60e6, 0.6, float("nan"), 60e6), "bit.wear_flat_m", "nan"),
])
def test_bit_coefficients_refusal_is_the_libraries_message(args, field, value):
    # The message comes from the C library (drillcpp_bit_params_msg), naming
    # the field and the value, not a paraphrase of the rules written in Python.
    with pytest.raises(dc.CaseError) as e:
        dc.bit_coefficients(*args)
    assert field in str(e.value) and value in str(e.value).lower()


def test_steady_drilling_torque_balance():
    case = drilling_case(kt=0.3)  # damped enough to settle on bottom (0.1 gives bit stick-slip)
    with dc.Simulator(case) as sim:
        out = sim.run(int(150 / sim.sample_s))
        sliding = sim.info("sliding_torque")  # with the WOB in the soft-string tension
        w = sim.profile("omega")
    tail = out[-500:]
    w_b, tau_b, v = tail[:, 4], tail[:, 5], tail[:, 6]
    assert np.all(tail[:, 8] == 1.0) and np.all(w_b > 1.0)
    assert np.allclose(tau_b, 4.6e3 + 2.2e6 * v / w_b, rtol=0.005)
    # surface torque = side friction (kinetic) + torque on bit + viscous losses
    Jp = math.pi * (0.146529 ** 4 - 0.123024 ** 4) / 32
    visc = 0.3 * 7850 * (Jp * 2270 + 4.7067e-4 * 230) * np.mean(w)
    assert np.std(w) < 2e-3 * np.mean(w)
    assert tail[:, 3].mean() == pytest.approx(sliding + tau_b.mean() + visc, rel=0.01)


def soft_string_sliding_torque(wob_N, mu_k=0.195, mud=1200.0):
    """Independent quadrature of mu_k int r_o F_N dx for drilling_case's string in the
    planar Well B survey (inclination linear in MD between stations, which is what
    minimum curvature gives in a plane): F_N = |w_b sin(inc) - T inc'|,
    T(x) = int_x^L w_b cos(inc) - WOB (MODEL.md §5)."""
    x = np.linspace(0.0, 2500.0, 250001)
    md, inc_deg = [0.0, 500.0, 1600.0, 3000.0], [0.0, 0.0, 60.0, 60.0]
    inc = np.radians(np.interp(x, md, inc_deg))
    dinc = np.where((x >= 500.0) & (x < 1600.0), math.radians(60.0) / 1100.0, 0.0)
    pipe = x < 2270.0
    wb = 9.81 * np.where(pipe, 4.9762e-3, 0.0228662) * (7850.0 - mud)
    ro = np.where(pipe, 0.0732645, 0.0971289)
    f = wb * np.cos(inc)
    seg = 0.5 * (f[1:] + f[:-1]) * np.diff(x)
    T = np.concatenate([np.cumsum(seg[::-1])[::-1], [0.0]]) - wob_N
    return mu_k * np.trapezoid(ro * np.abs(wb * np.sin(inc) - T * dinc), x)


def test_wob_changes_soft_string_side_friction():
    """WOB lowers the effective tension everywhere by WOB, which changes the
    soft-string normal force in the build section by WOB * inc': the library's
    sliding torque with and without WOB against an independent quadrature
    (relative 1e-3 each; the change itself to 2%)."""
    slides = []
    for wob in (0.0, 150.0):
        case = drilling_case(wob_kN=wob, cells=5000)
        case.drilling.hole_depth_m = 2500.0  # on bottom from the start
        with dc.Simulator(case) as sim:
            sim.run(10)
            slides.append(sim.info("sliding_torque"))
    expected = [soft_string_sliding_torque(w * 1e3) for w in (0.0, 150.0)]
    assert slides[0] == pytest.approx(expected[0], rel=1e-3)
    assert slides[1] == pytest.approx(expected[1], rel=1e-3)
    assert slides[1] - slides[0] == pytest.approx(expected[1] - expected[0], rel=0.02)


def test_bit_sticks_when_string_cannot_overcome_a2_then_breaks_free():
    # off-bottom friction small, a2 = 15 kN m: the string winds up while the bit is held
    case = drilling_case(rpm=60.0, a1=0.0, a2=15e3, rop_m_h=0.0, wob_kN=0.0, kt=0.0)
    case.drilling.hole_depth_m = 2500.0  # on bottom from the start
    case.friction.mu_static, case.friction.mu_kinetic = 0.05, 0.04
    case.top_drive = dc.TopDrive(mode="torque", torque_Nm=[[0.0, 0.0], [100.0, 25e3]])
    with dc.Simulator(case) as sim:
        breakoff_side = sim.info("breakoff_torque")
        out = sim.run(int(100 / sim.sample_s))
    w_td, tau_top, w_b, tau_b = out[:, 1], out[:, 3], out[:, 4], out[:, 5]
    free = np.argmax(w_b > 0.0)
    assert free > 0
    assert np.all(w_b[:free] == 0.0)                      # stuck, not creeping
    assert np.sum(w_td[:free]) * 0.01 > 5.0                # while the top drive turned several radians
    assert tau_b[free - 1] == pytest.approx(15e3, rel=0.01)  # bit held up to a2
    assert tau_b[free - 200] < 15e3                           # ... and not beyond
    # the top carries the bit's torque plus side friction, at most its static capacity
    assert 0.0 < tau_top[free] - tau_b[free - 1] < breakoff_side * 1.02
    assert w_b[free + 300:].max() > 1.0                       # then it turns


def test_tag_bottom_transition_and_torque_jump():
    case = drilling_case(rpm=120.0)
    case.drilling = dc.Drilling(rop_m_h=[[0.0, 0.0], [60.0, 0.0], [61.0, 36.0]], wob_kN=50.0,
                                bit_depth_m=2500.0, hole_depth_m=2500.1)
    with dc.Simulator(case) as sim:
        out = sim.run(int(90 / sim.sample_s))
    t, depth, on, tau_b, hole = out[:, 0], out[:, 7], out[:, 8], out[:, 5], out[:, 11]
    i = np.argmax(on == 1.0)
    assert i > 0 and np.all(on[i:] == 1.0) and np.all(on[:i] == 0.0)
    # the bit moved 0.1 m at 36 m/h (0.01 m/s) after a 1 s ramp: tags at about 71.5 s
    assert depth[i] >= 2500.1 - 1e-9 and depth[i - 1] < 2500.1
    assert t[i] == pytest.approx(60.0 + 0.5 + 10.0, abs=0.05)
    assert np.all(tau_b[:i] == 0.0) and tau_b[i + 10] > 4.6e3
    assert np.all(np.diff(hole[i:]) >= 0) and hole[-1] == pytest.approx(depth[-1])


def test_picking_up_off_bottom_frees_the_bit():
    case = drilling_case(rpm=120.0)
    case.drilling = dc.Drilling(rop_m_h=[[0.0, 0.0], [60.0, 0.0], [61.0, 30.0], [80.0, 30.0], [81.0, -60.0]],
                                wob_kN=50.0, bit_depth_m=2500.0, hole_depth_m=2500.01)
    with dc.Simulator(case) as sim:
        out = sim.run(int(90 / sim.sample_s))
    on, tau_b = out[:, 8], out[:, 5]
    assert on[7500] == 1.0 and on[-1] == 0.0 and tau_b[-1] == 0.0


def test_ssi_column_against_independent_window():
    case = dc.Case.load(str(CASES / "well_b.toml"))
    case.drilling.ssi_window_s = 20.0
    out = dc.simulate(case, 60.0)
    rpm = out[:, 4]
    for k in (2500, 4000, 5999):
        win = rpm[max(0, k - 1999): k + 1]
        assert out[k, 10] == pytest.approx((win.max() - win.min()) / (2 * win.mean()), rel=1e-9)
    assert out[-1, 10] > 0.5  # strong stick-slip in Well B at 40 RPM


def test_bit_angle_is_integral_of_bit_speed():
    out = dc.simulate(dc.Case.load(str(CASES / "well_b.toml")), 30.0)
    assert out[-1, 9] == pytest.approx(np.sum(out[:, 4]) * 0.01, rel=0.01)


BAD_BIT = [
    (lambda c: setattr(c.bit, "a1_N", -1.0), "a1_N"),
    (lambda c: setattr(c.bit, "a2_Nm", math.nan), "a2_Nm"),
    (lambda c: setattr(c.bit, "omega_threshold_rad_s", 0.0), r"\[bit\] omega_threshold_rad_s = 0 rad/s must be > 0"),
    (lambda c: setattr(c, "bit", dc.Bit(radius_m=-0.1, specific_energy_Pa=6e7, mu_gamma=0.6, wear_flat_m=0.01,
                                         contact_stress_Pa=6e7)), "radius"),
    (lambda c: setattr(c, "bit", dc.Bit(radius_m=0.1)), "physical parameters need"),
    (lambda c: setattr(c.drilling, "wob_kN", [[0.0, -10.0]]), "wob"),
    (lambda c: setattr(c.drilling, "rop_m_h", [[0.0, math.nan]]), "rop"),
    (lambda c: setattr(c.drilling, "rop_m_h", [[0.0, 1e5]]), "rop"),
    (lambda c: setattr(c.drilling, "hole_depth_m", 2000.0), "hole_depth_m"),
    (lambda c: setattr(c.drilling, "bit_depth_m", 100.0), "bit_depth_m"),
]


@pytest.mark.parametrize("fn,needle", BAD_BIT)
def test_bad_bit_and_drilling_inputs(fn, needle):
    case = drilling_case(cells=100)
    fn(case)
    with pytest.raises(dc.DrillcppError, match=needle):
        dc.Simulator(case)
