"""The adaptive observer and the self-tuning supervisor (MODEL.md §9).

Truth runs use a finer grid than the observer, so no test is the model
checking itself on its own grid; measurements carry 1% noise."""
import math
from pathlib import Path

import numpy as np
import pytest

import drillcpp as dc
from test_bit import drilling_case

CASES = Path(__file__).parents[1] / "cases"
PHASE = {name: i for i, name in enumerate(dc.PHASES)}


def noisy_log(truth, seed=1, level=0.01):
    rng = np.random.default_rng(seed)
    data = {c: truth[:, i].copy() for i, c in enumerate(dc.COLUMNS)}
    for k in ("omega_td_rad_s", "tau_motor_Nm", "tau_top_Nm"):
        data[k] *= 1 + level * rng.standard_normal(len(truth))
    return data


def off_bottom_truth():
    """Well B string (MODEL.md §11) with mu_s = 0.42, mu_k = 0.29 at 60 RPM: torsional stick-slip."""
    case = dc.Case.load(str(CASES / "well_b.toml"))
    case.friction.mu_static, case.friction.mu_kinetic = 0.42, 0.29
    case.top_drive.setpoint_rpm = [[0.0, 0.0], [5.0, 60.0]]
    case.numerics.cells = 2000
    return case, dc.simulate(case, 60.0)


@pytest.fixture(scope="module")
def off_bottom():
    return off_bottom_truth()


def observer_case(case, cells=700, **settings):
    o = case.copy()
    o.numerics.cells = cells  # replaces the case's cell_size_m (one of the two)
    o.observer = dc.ObserverSettings(**settings)
    return o


def at(est, t):
    return est[int(round(t / 0.01)) - 1]


# Motor-torque mode reconstructs the string torque from J_TD d(omega)/dt of a
# noisy speed: looser tolerances, stated here.
@pytest.mark.parametrize("mode,mu_tol,rms_limit", [("surface-torque", 0.05, 0.05), ("motor-torque", 0.08, 0.10)])
def test_off_bottom_side_friction_converges(off_bottom, mode, mu_tol, rms_limit):
    case, truth = off_bottom
    data = noisy_log(truth)
    data.pop("on_bottom")
    if mode == "surface-torque":
        data.pop("tau_motor_Nm")
    else:
        data.pop("tau_top_Nm")
    est = dc.estimate(observer_case(case, mu_static=0.3, mu_kinetic=0.2, input=mode), data)
    mu_s, mu_k = at(est, 60.0)[5], at(est, 60.0)[6]
    assert mu_s == pytest.approx(0.42, rel=mu_tol)
    assert mu_k == pytest.approx(0.29, rel=mu_tol)
    late = truth[:, 0] > 40.0
    rms = np.sqrt(np.mean((est[late, 2] - truth[late, 4]) ** 2))
    assert rms < rms_limit * np.mean(truth[late, 4])
    # noise does not make the converged estimates wander
    last = truth[:, 0] > 50.0
    assert np.std(est[last, 5]) < 0.01 * mu_s and np.std(est[last, 6]) < 0.01 * mu_k
    # idle until the top drive turns faster than 5 RPM, then off-bottom tuning to the end
    k = np.argmax(est[:, 9] != PHASE["idle"])
    assert k > 0 and np.all(est[:k, 9] == PHASE["idle"]) and np.all(est[k:, 9] == PHASE["off-bottom tuning"])
    assert est[k, 0] == pytest.approx(truth[np.argmax(truth[:, 1] > 5 * dc.RPM), 0], abs=0.1)


def test_dropout_runs_open_loop_then_recovers(off_bottom):
    case, truth = off_bottom
    data = noisy_log(truth, seed=4)
    data.pop("on_bottom"), data.pop("tau_motor_Nm")
    gap = (truth[:, 0] > 30.0) & (truth[:, 0] <= 32.0)
    data["omega_td_rad_s"][gap] = np.nan
    data["tau_top_Nm"][gap] = np.nan
    est = dc.estimate(observer_case(case, input="surface-torque"), data)
    assert np.all(np.isfinite(est[:, :9]))
    assert np.all(est[gap, 11] == 0.0) and np.all(est[~gap, 11] == 1.0)  # flagged
    # estimates frozen through the gap
    first, last = np.argmax(gap), len(gap) - 1 - np.argmax(gap[::-1])
    assert np.all(est[first:last + 1, 5] == est[first - 1, 5])
    assert np.all(est[first:last + 1, 6] == est[first - 1, 6])
    assert np.all(est[gap, 10] == 0.0)  # no correction
    assert at(est, 60.0)[5] == pytest.approx(0.42, rel=0.05)
    assert at(est, 60.0)[6] == pytest.approx(0.29, rel=0.05)


def test_irregular_sample_intervals(off_bottom):
    case, truth = off_bottom
    rng = np.random.default_rng(7)
    keep = np.sort(rng.choice(len(truth), size=int(0.6 * len(truth)), replace=False))  # 40% lost, jittered gaps
    data = {k: v[keep] for k, v in noisy_log(truth, seed=7).items()}
    data.pop("on_bottom"), data.pop("tau_motor_Nm")
    est = dc.estimate(observer_case(case, input="surface-torque"), data)
    assert est[-1, 5] == pytest.approx(0.42, rel=0.05) and est[-1, 6] == pytest.approx(0.29, rel=0.05)


def test_on_bottom_paper_scenario_bit_rock_parameters():
    """Side friction known (and frozen), off bottom 30 s at 65 RPM, then the ROP ramp."""
    case = dc.Case.load(str(CASES / "paper_1750m.toml"))
    case.numerics.cell_size_m = 1.0
    truth = dc.simulate(case, 150.0)
    a1, a2 = case.bit.coefficients()
    data = noisy_log(truth, seed=2)
    data.pop("on_bottom"), data.pop("tau_motor_Nm")  # the observer tracks bit and hole depth itself
    ocase = case.copy()
    ocase.numerics.cell_size_m = 2.5
    ocase.observer = dc.ObserverSettings(mu_static=0.42, mu_kinetic=0.29, a1_N=0.5 * a1, a2_Nm=0.5 * a2,
                                         input="surface-torque")
    from drillcpp.estimate import measurement_matrix
    meas, ocase = measurement_matrix(ocase, data)
    with dc.Observer(ocase) as obs:
        obs.freeze("side-friction")
        est = obs.run(meas)
        log = obs.phase_log()
    final = at(est, 150.0)
    assert final[5] == 0.42 and final[6] == 0.29  # frozen
    assert final[7] == pytest.approx(a1, rel=0.05)
    assert final[8] == pytest.approx(a2, rel=0.05)
    assert at(est, 29.0)[7] == 0.5 * a1 and at(est, 29.0)[8] == 0.5 * a2  # nothing moves off bottom
    # the supervisor's phases, in order, with the tag near 34 s
    names = [p for _, p in log]
    assert names[:5] == ["idle", "off-bottom tuning", "axial motion", "on-bottom settling", "on-bottom tuning"]
    times = dict((p, t) for t, p in log)
    assert times["axial motion"] == pytest.approx(30.0, abs=0.5)
    assert times["on-bottom settling"] == pytest.approx(34.0, abs=0.5)
    assert times["on-bottom tuning"] == pytest.approx(39.0, abs=0.5)
    # bit speed and torque tracked after convergence
    late = truth[:, 0] > 120.0
    assert np.sqrt(np.mean((est[late, 2] - truth[late, 4]) ** 2)) < 0.1 * np.mean(truth[late, 4])
    assert np.mean(est[late, 3]) == pytest.approx(np.mean(truth[late, 5]), rel=0.02)


def quasi_steady_drilling():
    case = drilling_case(kt=0.3, cells=1000)
    case.drilling.rop_m_h = [[0.0, 0.0], [60.0, 0.0], [61.0, 10.0], [150.0, 40.0]]
    return case, dc.simulate(case, 120.0)


@pytest.fixture(scope="module")
def drilling():
    return quasi_steady_drilling()


@pytest.mark.parametrize("param,col,factors", [
    ("a2_Nm", 8, (1.5, 0.6)), ("a1_N", 7, (1.5, 0.6))])
def test_bit_rock_law_signs(drilling, param, col, factors):
    case, truth = drilling
    a1, a2 = case.bit.coefficients()
    truth_val = {"a1_N": a1, "a2_Nm": a2}[param]
    for f in factors:
        init = {"a1_N": a1, "a2_Nm": a2, param: f * truth_val}
        est = dc.estimate(observer_case(case, cells=400, mu_static=0.3, mu_kinetic=0.195, input="surface-torque",
                                        **init), noisy_log(truth))
        final = est[-1, col]
        if f > 1:
            assert final < 0.97 * f * truth_val  # started above the truth: went down
        else:
            assert final > 1.03 * f * truth_val  # started below: went up
        assert abs(final - truth_val) < abs(f * truth_val - truth_val)


@pytest.mark.parametrize("param,col,init", [
    ("mu_kinetic", 6, (0.4, 0.35)), ("mu_kinetic", 6, (0.42, 0.2)),
    ("mu_static", 5, (0.6, 0.29)), ("mu_static", 5, (0.32, 0.29))])
def test_side_friction_law_signs(off_bottom, param, col, init):
    case, truth = off_bottom
    data = noisy_log(truth)
    data.pop("on_bottom"), data.pop("tau_motor_Nm")
    est = dc.estimate(observer_case(case, mu_static=init[0], mu_kinetic=init[1], input="surface-torque"), data)
    start = init[0] if param == "mu_static" else init[1]
    truth_val = 0.42 if param == "mu_static" else 0.29
    final = at(est, 30.0)[col]
    assert (final < start) if start > truth_val else (final > start)
    assert abs(final - truth_val) < abs(start - truth_val)


def test_a1_is_held_at_one_operating_point(drilling):
    """Constant ROP and steady speed: v/omega_b settles, a1 cannot be separated from a2;
    the estimator says so and a1 does not move while the level is still fitted."""
    case, _ = drilling
    case = case.copy()
    case.drilling.rop_m_h = [[0.0, 0.0], [60.0, 0.0], [61.0, 30.0]]
    truth = dc.simulate(case, 200.0)
    a1, a2 = case.bit.coefficients()
    est = dc.estimate(observer_case(case, cells=400, mu_static=0.3, mu_kinetic=0.195, a1_N=0.7 * a1, a2_Nm=a2,
                                    input="surface-torque"), noisy_log(truth))
    held = (est[:, 0] > 100) & (est[:, 12] == 0.0)
    assert held.sum() > 0.5 * np.sum(est[:, 0] > 100)  # not excited for most of the steady part
    assert np.ptp(est[held & (est[:, 0] > 150), 7]) == 0.0  # a1 does not drift while not excited
    assert np.mean(est[-500:, 3]) == pytest.approx(np.mean(truth[-500:, 5]), rel=0.02)  # torque on bit fitted


def test_wrong_initial_state_error_decays():
    """Linear, frictionless string: from a wrong state the error leaves within a few
    round trips (the top reflects it with -kappa = -0.2) down to the floor set by the
    grid difference, which a start from the right state shows."""
    case = dc.Case.load(str(CASES / "well_b.toml"))
    case.friction = dc.Friction(mu_static=0.0, mu_kinetic=0.0, viscous_damping_1_s=0.0)
    case.top_drive.setpoint_rpm = [[0.0, 0.0], [5.0, 60.0], [20.0, 60.0], [22.0, 40.0]]
    case.numerics.cells = 2000
    trips = 6
    with dc.Simulator(case) as sim:
        sim.run(2500)  # 25 s: lossless, still ringing from the set-point changes
        round_trip = 2 * sim.info("travel_time")
        x_true, w_start, tau_start = sim.profile("x"), sim.profile("omega"), sim.profile("tau")
        chunks, profiles = [], []
        for _ in range(trips):
            chunks.append(sim.run(int(round(round_trip / 0.01))))
            profiles.append(sim.profile("omega"))

    def errors(wrong):
        with dc.Observer(observer_case(case, input="surface-torque", mu_static=0.0, mu_kinetic=0.0)) as obs:
            obs.freeze("side-friction")  # the linear part alone
            x = obs.profile("x")
            if wrong:
                obs.set_state(np.full(obs.nodes, 9.0), np.zeros(obs.nodes))
            else:
                obs.set_state(np.interp(x, x_true, w_start), np.interp(x, x_true, tau_start))
            out = []
            for c, ref in zip(chunks, profiles):
                m = np.full((len(c), 8), np.nan)
                m[:, 0], m[:, 1], m[:, 2] = c[:, 0], c[:, 1], c[:, 3]
                obs.run(m)
                out.append(np.sqrt(np.mean((obs.profile("omega") - np.interp(x, x_true, ref)) ** 2)))
            return np.array(out)

    wrong, right = errors(True), errors(False)
    initial = np.sqrt(np.mean((9.0 - w_start) ** 2))
    assert np.all(np.diff(wrong[1:5]) < 0)           # decays trip after trip
    assert wrong[-1] < 0.01 * initial                # gone within six round trips
    assert wrong[-1] < 2.0 * right.max() + 1e-3      # down to the tracking floor


def test_bad_observer_inputs():
    case = dc.Case.load(str(CASES / "well_b.toml"))
    for field, value, needle in [("top_reflection", 1.0, "top_reflection"), ("adapt_time_mu_s", 0.0, "adapt_time_mu_s"),
                                 ("a1_N", -1.0, "a1_N"), ("input_filter_s", math.nan, "input_filter_s"),
                                 ("input", "torque", "input")]:
        o = case.copy()
        setattr(o.observer, field, value)
        with pytest.raises(dc.DrillcppError, match=needle):
            dc.Observer(o)
    with dc.Observer(case) as obs:
        obs.update(1.0, 1.0, 100.0)
        with pytest.raises(dc.DrillcppError, match="backwards"):
            obs.update(0.5, 1.0, 100.0)
        with pytest.raises(dc.DrillcppError, match="finite"):
            obs.update(math.nan, 1.0, 100.0)
        bad = np.array([[2.0, 1, 1, 0, 0, 0, 0, 0], [1.5, 1, 1, 0, 0, 0, 0, 0]], dtype=float)
        with pytest.raises(dc.DrillcppError, match=r"measurements\[1\]"):
            obs.run(bad)
        est = obs.update(2.0, 1.0, 100.0)  # the bad batch changed nothing: time 2.0 still accepted
        assert est[0] == 2.0
