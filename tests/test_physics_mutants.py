"""Physics checks aimed at single-line mistakes the other tests let through
(tests/mutate.py lists them). Each compares with a closed form, a conservation
law or an independent calculation, with the tolerance stated."""
import math

import numpy as np
import pytest

import drillcpp as dc
from conftest import PIPE, well_b_case

G_ACC = 9.81
NAN = math.nan


def pipe_props(od=PIPE["od_m"], idd=PIPE["id_m"], G=PIPE["shear_modulus_Pa"], rho=PIPE["density_kg_m3"]):
    J = math.pi * (od ** 4 - idd ** 4) / 32
    A = math.pi * (od ** 2 - idd ** 2) / 4
    return J, A, math.sqrt(G / rho), J * math.sqrt(G * rho)


# ---------------------------------------------------------------- Coulomb friction
@pytest.mark.parametrize("w0", [10.0 + 0.03 * j for j in range(6)])
def test_kinetic_friction_stops_a_spinning_string_and_never_reverses_it(w0):
    """A uniform horizontal string spinning at omega0 with free ends (the observer
    run open loop: no valid measurement, so tau(0) = 0; bit off bottom) decelerates
    as a rigid body at a = mu_k r_o w / (rho J), stops at omega0 / a and stays at
    rest: Coulomb friction never reverses the motion. Friction takes 0.17 rad/s
    per step here, more than omega_c = 0.05, so a kinetic step that overshoots
    zero would show as a negative speed; the initial speeds (0.03 rad/s apart)
    make the last moving step land at different speeds in (0, 0.17)."""
    L, cells = 1000.0, 100
    J, A, c, _ = pipe_props()
    travel = L / c
    ro = PIPE["od_m"] / 2
    mu_k = 0.3
    case = dc.Case(
        sections=[dc.Section(length_m=L, **PIPE)],
        survey=dc.Survey([0.0, L + 100.0], [90.0, 90.0], [0.0, 0.0]),
        friction=dc.Friction(normal_force="weight-only", mu_static=0.4, mu_kinetic=mu_k,
                             omega_threshold_rad_s=0.05),
        numerics=dc.Numerics(cells=cells, sample_s=travel / cells),
        observer=dc.ObserverSettings(mu_static=0.4, mu_kinetic=mu_k),
    )
    dt = travel / cells
    decel = mu_k * ro * G_ACC * A * PIPE["density_kg_m3"] / (PIPE["density_kg_m3"] * J)
    assert decel * dt > 3 * 0.05
    n = int(2.0 * w0 / decel / dt)  # twice the stopping time
    with dc.Observer(case) as obs:
        obs.set_state(np.full(obs.nodes, w0), np.zeros(obs.nodes))
        speeds = []
        for k in range(n):
            obs.update(k * dt, NAN, NAN)
            speeds.append(obs.profile("omega").copy())
    w = np.array(speeds)
    t = np.arange(n) * dt
    assert np.all(w >= 0.0)                                   # never reversed
    assert np.all(np.ptp(w, axis=1) <= 1e-9 * w0)             # rigid body: no waves
    expected = np.maximum(0.0, w0 - decel * t)
    assert np.max(np.abs(w[:, 0] - expected)) <= decel * dt * (1 + 1e-9)  # within one step of friction
    stop = np.argmax(w[:, 0] == 0.0)
    assert stop * dt == pytest.approx(w0 / decel, abs=dt)
    assert np.all(w[stop:] == 0.0)                            # and stays at rest
    energy = np.sum(w ** 2, axis=1)
    assert np.all(np.diff(energy) <= 0.0)                     # friction only removes energy


# ---------------------------------------------------------------- top drive
def test_speed_mode_motor_torque_includes_top_drive_inertia():
    """Prescribed speed ramp (no filter): J_TD d(omega)/dt = tau_m - tau(0), so the
    motor torque exceeds the string torque by J_TD * slope during the ramp and
    equals it before and after (relative 1e-6 of the inertia torque)."""
    case = well_b_case(cells=500)
    J_td, w_end, t0, t1 = 2900.0, 60 * dc.RPM, 2.0, 7.0
    case.top_drive = dc.TopDrive(mode="speed", inertia_kg_m2=J_td,
                                 setpoint_rpm=[[0.0, 0.0], [t0, 0.0], [t1, 60.0]], setpoint_filter_s=0.0)
    out = dc.simulate(case, 12.0)
    t, tau_m, tau_top = out[:, 0], out[:, 2], out[:, 3]
    inertia = J_td * w_end / (t1 - t0)
    ramp = (t > t0 + 0.02) & (t < t1 - 0.02)
    steady = (t > t1 + 0.02) | (t < t0 - 0.02)
    np.testing.assert_allclose(tau_m[ramp] - tau_top[ramp], inertia, rtol=1e-6)
    np.testing.assert_allclose(tau_m[steady] - tau_top[steady], 0.0, atol=1e-6 * inertia)
    assert np.max(np.abs(tau_top[ramp])) > 0.5 * inertia  # the string torque is not negligible


@pytest.mark.parametrize("mode", ["torque", "pi"])
def test_top_drive_momentum_balance_at_every_step(mode):
    """Top-drive equation (11), J_TD d(omega)/dt = tau_m - tau(0), holds step by step
    for the reported torques (one internal step per sample; the implicit step makes
    it exact up to round-off, relative 1e-6 of the largest inertia torque), during
    a start-up through break-off and stick-slip."""
    case = well_b_case(cells=400)
    with dc.Simulator(case) as sim:
        travel = sim.info("travel_time")
    case.numerics.sample_s = travel / 400
    if mode == "torque":
        case.top_drive = dc.TopDrive(mode="torque", torque_Nm=[[0.0, 0.0], [3.0, 30e3], [10.0, 15e3]])
    else:
        case.top_drive.setpoint_rpm = [[0.0, 0.0], [5.0, 60.0]]
    with dc.Simulator(case) as sim:
        dt = sim.info("dt")
        out = sim.run(int(12.0 / dt))
    J = case.top_drive.inertia_kg_m2
    w, tau_m, tau_top = out[:, 1], out[:, 2], out[:, 3]
    lhs = J * np.diff(w) / dt
    rhs = tau_m[1:] - tau_top[1:]
    assert np.max(np.abs(lhs)) > 1e3 and np.max(w) > 3.0  # it did accelerate
    np.testing.assert_allclose(lhs, rhs, rtol=0, atol=1e-6 * np.max(np.abs(lhs)))


# ---------------------------------------------------------------- grid / travel time
def transparent_sections():
    """Ten sections with the same impedance zeta = J sqrt(G rho) (same tube, G rho
    constant) but wave speeds c = sqrt(G/rho) from 2300 to 3800 m/s: the junctions
    do not reflect. Lengths make each travel time 0.4 step beyond a whole number
    of 1 ms steps, so rounding each section on its own loses 0.4 step per section."""
    rho0, G0 = 7850.0, 61e9
    K = rho0 * G0
    dt0 = 1e-3
    rng_cells = [17, 31, 9, 24, 12, 40, 15, 27, 11, 20]
    secs, travel = [], 0.0
    for i, nc in enumerate(rng_cells):
        rho = 6000.0 + 400.0 * ((i * 7) % 10)
        G = K / rho
        c = math.sqrt(G / rho)
        L = (nc + 0.4) * c * dt0
        secs.append(dc.Section(name=f"s{i}", length_m=L, od_m=PIPE["od_m"], id_m=PIPE["id_m"],
                               shear_modulus_Pa=G, density_kg_m3=rho))
        travel += L / c
    return secs, travel, round(travel / dt0)


def test_pulse_reaches_every_junction_and_the_bit_in_sum_of_travel_times():
    """A speed pulse at the top of a transparent multi-section string reaches the
    bit in sum L_i / c_i, and every junction in the partial sum, to half a step
    (the characteristic grid carries the wave one cell per step, so the cells of
    the sections above a junction must add up to its travel time)."""
    secs, travel, cells = transparent_sections()
    L = sum(s.length_m for s in secs)
    pulse = [[0.0, 0.0], [0.01, 0.0], [0.012, 10.0], [0.018, 10.0], [0.02, 0.0]]  # 10 ms wide
    case = dc.Case(sections=secs, survey=dc.Survey([0.0, L + 10], [0.0, 0.0], [0.0, 0.0]),
                   top_drive=dc.TopDrive(mode="speed", setpoint_rpm=pulse, setpoint_filter_s=0.0),
                   numerics=dc.Numerics(cells=cells, sample_s=travel / cells))
    with dc.Simulator(case) as sim:
        dt = sim.info("dt")
        assert sim.info("steps_per_sample") == 1
        assert sim.info("travel_time") == pytest.approx(travel, rel=1e-12)
        n = int(round((travel + 0.1) / dt))
        out = np.empty((n, len(dc.COLUMNS)))
        snaps = []
        for i in range(n):
            out[i] = sim.step()
            snaps.append(sim.profile("omega").copy())
        x = sim.profile("x")
    t, w_top, w_bit = out[:, 0], out[:, 1], out[:, 4]
    first = t < travel + 0.025  # the pulse has passed the bit; its echo returns at 3 travel
    # free end: the bit sees twice the top speed, unchanged in shape (no reflections)
    assert w_bit[first].max() == pytest.approx(2 * w_top.max(), rel=1e-9)
    centre = lambda w: np.sum(t[first] * w[first]) / np.sum(w[first])
    arrival = centre(w_bit) - centre(w_top)
    assert abs(arrival - travel) <= 0.5 * dt * (1 + 1e-6)
    # every junction: the pulse centre passes x_j at the partial travel time
    snaps = np.array(snaps)
    cum_x = np.cumsum([s.length_m for s in secs])[:-1]
    cum_t = np.cumsum([s.length_m / math.sqrt(s.shear_modulus_Pa / s.density_kg_m3) for s in secs])[:-1]
    for xj, tj in zip(cum_x, cum_t):
        k = np.argmin(np.abs(x - xj))  # a node on the junction (junction nodes are exact)
        assert abs(x[k] - xj) < 1e-6 * L
        wj = snaps[:, k]
        sel = t < tj + 0.025  # the pulse has passed; its echo off the bit comes after 2 travel - tj
        assert 2 * (travel - tj) > 0.025
        passed = np.sum(t[sel] * wj[sel]) / np.sum(wj[sel]) - centre(w_top)
        assert abs(passed - tj) <= 0.5 * dt * (1 + 1e-6), (xj, passed, tj)


# ---------------------------------------------------------------- bit angle
def test_bit_angle_is_the_time_integral_of_bit_speed():
    """One internal step per sample: the bit angle is the rectangle sum of the bit
    speed column exactly (relative 1e-12), through stick-slip."""
    case = well_b_case(cells=400)
    case.top_drive.setpoint_rpm = [[0.0, 0.0], [5.0, 40.0]]
    with dc.Simulator(case) as sim:
        travel = sim.info("travel_time")
    case.numerics.sample_s = travel / 400
    with dc.Simulator(case) as sim:
        assert sim.info("steps_per_sample") == 1
        dt = sim.info("dt")
        out = sim.run(int(30.0 / dt))
    angle = np.cumsum(out[:, 4]) * dt
    assert out[-1, 9] > 50.0
    np.testing.assert_allclose(out[:, 9], angle, rtol=1e-12, atol=1e-12)


def test_bit_angle_in_steady_rotation_is_omega_t():
    """Speed-held top drive at 60 RPM, viscous damping 1/s, no Coulomb friction:
    after 40 s the whole string turns rigidly at the set point, and the bit angle
    grows by omega * dt over 10 s to 1e-6."""
    case = well_b_case(cells=300, mu_static=0.0, mu_kinetic=0.0, viscous_damping_1_s=1.0)
    w = 60 * dc.RPM
    case.top_drive = dc.TopDrive(mode="speed", setpoint_rpm=[[0.0, 0.0], [2.0, 60.0]], setpoint_filter_s=0.0)
    out = dc.simulate(case, 50.0)
    t, w_bit, angle = out[:, 0], out[:, 4], out[:, 9]
    late = t >= 40.0
    np.testing.assert_allclose(w_bit[late], w, rtol=1e-7)
    i, j = np.argmax(late), len(t) - 1
    assert (angle[j] - angle[i]) == pytest.approx(w * (t[j] - t[i]), rel=1e-6)


def test_observer_bit_angle_is_the_time_integral_of_its_bit_speed():
    """The observer's bit angle column is the rectangle sum of its bit speed
    column (one internal step per sample), relative 1e-12."""
    case = well_b_case(cells=400)
    case.top_drive.setpoint_rpm = [[0.0, 0.0], [5.0, 40.0]]
    with dc.Simulator(case) as sim:
        travel = sim.info("travel_time")
    case.numerics.sample_s = travel / 400
    case.observer = dc.ObserverSettings(mu_static=0.3, mu_kinetic=0.195, input="surface-torque")
    with dc.Simulator(case) as sim:
        dt = sim.info("dt")
        truth = sim.run(int(20.0 / dt))
    meas = np.full((len(truth), 8), NAN)
    meas[:, 0], meas[:, 1], meas[:, 2] = truth[:, 0], truth[:, 1], truth[:, 3]
    with dc.Observer(case) as obs:
        est = obs.run(meas)
    assert est[-1, 4] > 20.0
    # row 0 starts the observer's clock; each later row is one internal step
    angle = np.concatenate([[0.0], np.cumsum(est[1:, 2]) * dt])
    np.testing.assert_allclose(est[:, 4], angle, rtol=1e-12, atol=1e-12)


# ---------------------------------------------------------------- static analysis
def test_twist_of_a_uniform_inclined_string_is_closed_form():
    """Uniform string in a straight 50 deg hole: the held torque grows linearly from
    the bit, tau(x) = mu_s r_o w sin(inc) (L - x), so the break-off torque is
    mu_s r_o w sin(inc) L and the twist mu_s r_o w sin(inc) L^2 / (2 J G); the
    trapezoid rule is exact for both (relative 1e-9), on a coarse grid too."""
    L, inc, mu_s = 1800.0, 50.0, 0.35
    J, A, _, _ = pipe_props()
    ro = PIPE["od_m"] / 2
    q = mu_s * ro * G_ACC * A * PIPE["density_kg_m3"] * math.sin(math.radians(inc))
    for cells in (20, 357):
        case = dc.Case(sections=[dc.Section(length_m=L, **PIPE)],
                       survey=dc.Survey([0.0, 2000.0], [inc, inc], [0.0, 0.0]),
                       friction=dc.Friction(mu_static=mu_s, mu_kinetic=0.2),
                       numerics=dc.Numerics(cells=cells))
        with dc.Simulator(case) as sim:
            assert sim.info("breakoff_torque") == pytest.approx(q * L, rel=1e-9)
            assert sim.info("sliding_torque") == pytest.approx(0.2 / mu_s * q * L, rel=1e-9)
            assert sim.info("twist") == pytest.approx(q * L ** 2 / (2 * J * PIPE["shear_modulus_Pa"]), rel=1e-9)


# ---------------------------------------------------------------- observer
def stick_slip_truth(cells=1000, duration=45.0):
    """Well B (MODEL.md §11) with mu_s = 0.42, mu_k = 0.29 at 60 RPM: torsional stick-slip."""
    case = well_b_case(cells=cells, mu_static=0.42, mu_kinetic=0.29, omega_threshold_rad_s=1.5,
                       viscous_damping_1_s=0.0833)
    case.top_drive.setpoint_rpm = [[0.0, 0.0], [5.0, 60.0]]
    with dc.Simulator(case) as sim:
        travel = sim.info("travel_time")
        truth = sim.run(int(round(duration / sim.sample_s)))
    return case, truth, travel


def test_observer_holds_parameters_for_three_round_trips_after_a_dropout():
    """After a dropout the observer's state has to reconverge (the error leaves in
    about a round trip) before the friction estimates may move again: they stay
    exactly where they were until 3 round trips (6 sum L_i/c_i) after the data
    return, and adapt again after that."""
    case, truth, travel = stick_slip_truth()
    rng = np.random.default_rng(5)
    t = truth[:, 0]
    meas = np.full((len(t), 8), NAN)
    meas[:, 0] = t
    meas[:, 1] = truth[:, 1] * (1 + 0.01 * rng.standard_normal(len(t)))
    meas[:, 2] = truth[:, 3] * (1 + 0.01 * rng.standard_normal(len(t)))
    gap = (t > 30.0) & (t <= 31.0)
    meas[gap, 1:3] = NAN
    ocase = case.copy()
    ocase.numerics.cells = 700
    ocase.observer = dc.ObserverSettings(mu_static=0.3, mu_kinetic=0.2, input="surface-torque")
    with dc.Observer(ocase) as obs:
        est = obs.run(meas)
    back = t[np.argmax(t > 31.0)]  # first valid sample after the gap
    before = est[np.argmax(gap) - 1, 5:9]
    hold = 6 * travel
    held = (t >= 30.0) & (t < back + hold - 0.02)  # 0.02 s: the sample and step granularity
    assert np.all(est[held, 5:9] == before)
    after = (t > back + hold + 0.02) & (t < back + hold + 1.0)
    assert np.any(est[after, 5:7] != before[:2])  # adapting again
    # and it was adapting just before the gap
    assert np.any(est[(t > 29.0) & (t < 30.0), 5:7] != before[:2])


def test_motor_torque_input_subtracts_top_drive_inertia():
    """Motor-torque input: the string torque at the top is tau_m - J_TD d(omega)/dt
    (top-drive equation (11)). During a PI start-up where J_TD d(omega)/dt is about
    half the motor torque, the observer's estimated top torque follows the true
    string torque within 10% RMS of the inertia torque (the reconstruction is
    filtered at 0.1 s and differentiates the speed); without the inertia term it
    would be off by the whole inertia torque."""
    case = well_b_case(cells=1000, mu_static=0.0, mu_kinetic=0.0, viscous_damping_1_s=0.2)
    case.top_drive.setpoint_rpm = [[0.0, 0.0], [1.0, 0.0], [6.0, 80.0]]
    truth = dc.simulate(case, 12.0)
    t, w_td, tau_m, tau_top = truth[:, 0], truth[:, 1], truth[:, 2], truth[:, 3]
    inertia = case.top_drive.inertia_kg_m2 * np.gradient(w_td, t)
    assert np.allclose(tau_m - tau_top, inertia, rtol=0.05, atol=0.02 * np.abs(inertia).max())  # the truth's balance
    meas = np.full((len(t), 8), NAN)
    meas[:, 0], meas[:, 1], meas[:, 2] = t, w_td, tau_m
    ocase = case.copy()
    ocase.numerics.cells = 600
    ocase.observer = dc.ObserverSettings(mu_static=0.0, mu_kinetic=0.0, input="motor-torque")
    with dc.Observer(ocase) as obs:
        obs.freeze("side-friction")
        est = obs.run(meas)
    sel = (t > 1.5) & (t < 10.0)
    rms_inertia = np.sqrt(np.mean(inertia[sel] ** 2))
    assert rms_inertia > 0.3 * np.sqrt(np.mean(tau_m[sel] ** 2))
    err = np.sqrt(np.mean((est[sel, 14] - tau_top[sel]) ** 2))
    print(f'top torque error RMS {err:.1f} N m, inertia torque RMS {rms_inertia:.1f} N m')
    assert err < 0.1 * rms_inertia


def test_observer_static_friction_estimate_never_below_kinetic():
    """Static friction is never below kinetic (MODEL.md §9: mu_s = max(mu_s, mu_k)).
    Truth without a static excess (mu_s = mu_k = 0.3) and a high start (0.35, 0.35):
    the start-up stick pulls mu_s down (the string breaks off early), then mu_k
    settles on the truth while the string slides at 90 RPM, where mu_s has nothing
    to learn from, so the bound is what keeps mu_s >= mu_k at every sample."""
    case = well_b_case(cells=1000, mu_static=0.3, mu_kinetic=0.3, omega_threshold_rad_s=1.5,
                       viscous_damping_1_s=0.0833)
    case.top_drive.setpoint_rpm = [[0.0, 0.0], [5.0, 90.0]]
    truth = dc.simulate(case, 40.0)
    rng = np.random.default_rng(9)
    meas = np.full((len(truth), 8), NAN)
    meas[:, 0] = truth[:, 0]
    meas[:, 1] = truth[:, 1] * (1 + 0.01 * rng.standard_normal(len(truth)))
    meas[:, 2] = truth[:, 3] * (1 + 0.01 * rng.standard_normal(len(truth)))
    ocase = case.copy()
    ocase.numerics.cells = 700
    ocase.observer = dc.ObserverSettings(mu_static=0.35, mu_kinetic=0.35, input="surface-torque")
    with dc.Observer(ocase) as obs:
        est = obs.run(meas)
    assert est[-1, 6] == pytest.approx(0.3, rel=0.1)  # mu_k learnt
    assert np.all(est[:, 5] >= est[:, 6])
