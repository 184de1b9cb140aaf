"""First torsional mode and static break-off analysis (MODEL.md §11)."""
import math

import numpy as np
import pytest

import drillcpp as dc
from conftest import PIPE, vertical_survey, well_b_case


def bisect(f, a, b, tol=1e-12):
    fa = f(a)
    for _ in range(200):
        m = 0.5 * (a + b)
        fm = f(m)
        if (fm > 0) == (fa > 0):
            a, fa = m, fm
        else:
            b = m
        if b - a < tol:
            break
    return 0.5 * (a + b)


def test_first_mode_two_sections():
    Lp, Lc, Jc, Gc, rho = 2270.0, 230.0, 8.4937e-5, 67e9, 7850.0
    Jp = math.pi * (PIPE["od_m"] ** 4 - PIPE["id_m"] ** 4) / 32
    cp, cc = math.sqrt(61e9 / rho), math.sqrt(Gc / rho)
    zp, zc = Jp * math.sqrt(61e9 * rho), Jc * math.sqrt(Gc * rho)
    # Independent root of zeta_p cot(w Lp/cp) = zeta_c tan(w Lc/cc), top fixed, bit free.
    f = lambda w: zp / math.tan(w * Lp / cp) - zc * math.tan(w * Lc / cc)
    w1 = bisect(f, 1e-3, 0.99 * math.pi / 2 * cp / Lp)
    f_analytic = w1 / (2 * math.pi)
    assert f_analytic == pytest.approx(0.2261, abs=5e-5)  # the number MODEL.md states

    case = dc.Case(
        sections=[dc.Section(name="dp", length_m=Lp, **PIPE),
                  dc.Section(name="dc", length_m=Lc, od_m=0.17, id_m=0.07, shear_modulus_Pa=Gc, density_kg_m3=rho,
                             polar_moment_m4=Jc)],
        survey=vertical_survey(Lp + Lc),
        # speed-held top drive: a smooth 2 s ramp to 1 rad/s excites mostly the first mode
        top_drive=dc.TopDrive(mode="speed", setpoint_rpm=[[0.0, 0.0], [2.0, 1.0 / dc.RPM]], setpoint_filter_s=0.0),
        numerics=dc.Numerics(cells=1000, sample_s=0.01),
    )
    with dc.Simulator(case) as sim:
        out = sim.run(int(400 / sim.sample_s))
    t, wb = out[:, 0], out[:, 4]
    sel = t > 5
    sig = wb[sel] - wb[sel].mean()
    spec = np.abs(np.fft.rfft(sig * np.hanning(sig.size)))
    freqs = np.fft.rfftfreq(sig.size, d=0.01)
    k = np.argmax(spec[1:]) + 1
    a, b, c = np.log(spec[k - 1:k + 2])
    peak = freqs[k] + 0.5 * (a - c) / (a - 2 * b + c) * (freqs[1] - freqs[0])  # parabolic interpolation
    assert peak == pytest.approx(f_analytic, rel=0.01)


def test_static_analysis_matches_model_numbers(wellb):
    with dc.Simulator(wellb) as sim:
        assert sim.info("breakoff_torque") == pytest.approx(19.53e3, rel=0.005)
        assert sim.info("sliding_torque") == pytest.approx(12.70e3, rel=0.005)
        assert sim.info("twist") == pytest.approx(27.4, rel=0.005)


def test_static_analysis_against_independent_quadrature(wellb):
    """Break-off torque by direct quadrature of mu_s r_o g A rho sin(inc) in numpy."""
    x = np.linspace(0, 2500, 250001)
    inc = np.radians(np.clip((x - 500) / 1100 * 60, 0, 60))
    pipe = x < 2270
    w_ro = np.where(pipe, 9.81 * 4.9762e-3 * 7850 * 0.0732645, 9.81 * 0.0228662 * 7850 * 0.0971289)
    breakoff = 0.3 * np.trapezoid(w_ro * np.sin(inc), x)
    with dc.Simulator(wellb) as sim:
        assert sim.info("breakoff_torque") == pytest.approx(breakoff, rel=1e-4)


def test_slow_torque_ramp_breaks_off_at_static_torque():
    case = well_b_case(cells=1000, omega_threshold_rad_s=1.0)
    case.top_drive = dc.TopDrive(mode="torque", torque_Nm=[[0.0, 0.0], [200.0, 25e3]])
    with dc.Simulator(case) as sim:
        breakoff, twist = sim.info("breakoff_torque"), sim.info("twist")
        out = sim.run(int(200 / sim.sample_s))
    w_td, tau_top, w_bit = out[:, 1], out[:, 3], out[:, 4]
    i = np.argmax(w_bit > 0.05)  # the bit starts to turn
    assert i > 0
    assert tau_top[i] == pytest.approx(19.53e3, rel=0.02)
    wound = np.sum(w_td[:i]) * 0.01  # top-drive angle while the bit is still
    assert wound == pytest.approx(27.4, rel=0.02)
    assert breakoff == pytest.approx(19.53e3, rel=0.005) and twist == pytest.approx(27.4, rel=0.005)


def test_steady_rotation_torque_is_sliding_plus_viscous():
    kt = 0.1
    case = well_b_case(cells=1000, omega_threshold_rad_s=0.1, viscous_damping_1_s=kt)
    case.top_drive.setpoint_rpm = [[0.0, 0.0], [10.0, 120.0]]
    with dc.Simulator(case) as sim:
        out = sim.run(int(150 / sim.sample_s))
        w = sim.profile("omega")
    tail = out[-1000:]
    assert np.all(tail[:, 4] > 1.0)  # sliding everywhere, no stick-slip at 120 RPM
    # viscous torque: int k_t rho J omega dx with the whole string at the top-drive speed
    Jp = math.pi * (0.146529 ** 4 - 0.123024 ** 4) / 32
    visc = kt * 7850 * (Jp * 2270 + 4.7067e-4 * 230) * 120 * dc.RPM
    assert np.std(w) < 1e-3 * np.mean(w)  # steady: uniform speed
    assert tail[:, 3].mean() == pytest.approx(12.70e3 + visc, rel=0.02)
