"""Guards and caps of the core (a min, a max, a run counter, a clamp) in the
situations they exist for (docs/TESTING.md "Guards and caps and the tests
that reach them"; the mutants in tests/mutate.py). Each compares with an
independent calculation or with the truth the observer's data came from,
with the tolerance and its reason stated."""
import math
from pathlib import Path

import numpy as np
import pytest

import drillcpp as dc
from conftest import PIPE, well_b_case

CASES = Path(__file__).parents[1] / "cases"
EST = {c: i for i, c in enumerate(dc.EST_COLUMNS)}
COL = {c: i for i, c in enumerate(dc.COLUMNS)}
SPIKE = dc.FLAGS["spike"]
NAN = math.nan


# ---------------------------------------------------------------- Coulomb friction in one step
@pytest.mark.parametrize("seed", range(4))
def test_coulomb_step_is_the_backward_euler_update_at_every_node(seed):
    """One internal step from a random state of a string through a dogleg
    (soft-string normal force, vertical, a 90 deg build, horizontal) on a
    coarse grid (40 cells for 1000 m): the friction impulse per step mu_k C =
    mu_k r_o F_N dt / (rho J) reaches 0.49 rad/s, far more than omega_c =
    0.05, and the speeds are drawn up to 3 mu_k C, so many nodes above omega_c
    carry less speed than one step of kinetic friction takes. The exact
    implicit (backward-Euler) Coulomb update of each node is
    w' = sign(ws) max(|ws| - c, 0), ws = exp(-k dt) w, c = mu_k C above
    omega_c and mu_s C at or below it: friction stops a node within the step,
    it never pushes it through zero. With that source and the transport
    (alpha from node k-1, beta from k+1), every interior node's speed and
    torque after the step are known in closed form; they agree to round-off
    (1e-12 of the largest speed, 1e-12 zeta of it for the torque: the same
    additions in another order). A node reversed in the step (kinetic
    friction applied in full, mutant 1) would be off by up to 2 mu_k C.
    Dropping the cap min(mu_k C, |ws|) itself (mutant 78) changes nothing:
    ws - clamp(ws, -mu_k C, mu_k C) is already 0 for |ws| <= mu_k C, so that
    mutant is equivalent (tests/mutate.py)."""
    L, cells = 1000.0, 40
    J = math.pi * (PIPE["od_m"] ** 4 - PIPE["id_m"] ** 4) / 32
    rho, G = PIPE["density_kg_m3"], PIPE["shear_modulus_Pa"]
    zeta, ro = J * math.sqrt(G * rho), PIPE["od_m"] / 2
    mu_s, mu_k, wc, k_visc = 0.45, 0.35, 0.05, 0.05
    case = dc.Case(
        sections=[dc.Section(length_m=L, **PIPE)],
        survey=dc.Survey([0.0, 300.0, 450.0, L + 100.0], [0.0, 0.0, 90.0, 90.0], [0.0] * 4),
        friction=dc.Friction(normal_force="soft-string", mu_static=mu_s, mu_kinetic=mu_k,
                             omega_threshold_rad_s=wc, viscous_damping_1_s=k_visc),
        numerics=dc.Numerics(cells=cells, sample_s=L / math.sqrt(G / rho) / cells),
        observer=dc.ObserverSettings(mu_static=mu_s, mu_kinetic=mu_k),
    )
    with dc.Simulator(case) as sim:
        dt = sim.info("dt")
        assert sim.info("steps_per_sample") == 1
    with dc.Observer(case) as obs:
        n = obs.nodes
        c = ro * obs.profile("normal_force") * dt / (rho * J)  # friction impulse per unit mu in one step, rad/s
        rng = np.random.default_rng(seed)
        omega = mu_k * c * rng.uniform(-3, 3, n)
        tau = zeta * mu_k * c * rng.uniform(-1, 1, n)
        obs.set_state(omega, tau)
        obs.update(0.0, NAN, NAN)  # the clock starts: no step yet
        obs.update(dt, NAN, NAN)   # one step, open loop (no measurement), bit off bottom
        w1, t1 = obs.profile("omega"), obs.profile("tau")
    assert (mu_k * c).max() > 9 * wc  # coarse: one step of friction is many thresholds
    alpha, beta = omega + tau / zeta, omega - tau / zeta
    ws = math.exp(-k_visc * dt) * omega
    moving = np.abs(ws) > wc
    cap = np.where(moving, mu_k * c, mu_s * c)
    d = np.sign(ws) * np.maximum(np.abs(ws) - cap, 0.0) - omega  # the source: exact implicit update minus w
    k = np.arange(2, n - 2)
    w_exp = 0.5 * (alpha[k - 1] + d[k - 1] + beta[k + 1] + d[k + 1])
    t_exp = 0.5 * zeta * (alpha[k - 1] + d[k - 1] - beta[k + 1] - d[k + 1])
    stops = moving & (np.abs(ws) < mu_k * c)  # above omega_c, stopped by less than one step of friction
    assert stops[1:-1].sum() >= 5
    scale = np.abs(omega).max()
    np.testing.assert_allclose(w1[k], w_exp, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(t1[k], t_exp, rtol=0, atol=1e-12 * zeta * scale)


# ---------------------------------------------------------------- the observer's spike run
def stiff_drive_case():
    """The paper case with a speed-mode top drive and no set-point filter (the
    drive holds the set point exactly: a stiff top) and light side friction
    (mu_s = 0.12, mu_k = 0.1): off bottom the surface torque is small, so a
    change of the top speed or the arrival of the bit's torque is a step at
    the surface beyond the spike threshold (half the torque)."""
    case = dc.Case.load(str(CASES / "paper_1750m.toml"))
    case.top_drive.mode = "speed"
    case.top_drive.setpoint_filter_s = 0.0
    case.friction.mu_static = 0.12
    case.friction.mu_kinetic = 0.1
    case.drilling.wob_kN = [[0.0, 60.0]]
    return case


def observe_truth(case, truth):
    """The observer on the truth's surface speed, surface torque, ROP and
    on-bottom flag, with the truth's own parameters frozen (same grid, same
    side friction and bit law): what is left to test is the data path."""
    meas = np.full((len(truth), 8), NAN)
    meas[:, 0] = truth[:, COL["t_s"]]
    meas[:, 1] = truth[:, COL["omega_td_rad_s"]]
    meas[:, 2] = truth[:, COL["tau_top_Nm"]]
    meas[:, 3] = truth[:, COL["rop_m_s"]]
    meas[:, 7] = truth[:, COL["on_bottom"]]
    b = case.bit
    a1, a2 = dc.bit_coefficients(b.radius_m, b.specific_energy_Pa, b.mu_gamma, b.wear_flat_m, b.contact_stress_Pa)
    oc = case.copy()
    oc.observer = dc.ObserverSettings(mu_static=case.friction.mu_static, mu_kinetic=case.friction.mu_kinetic,
                                      a1_N=a1, a2_Nm=a2, input="surface-torque")
    with dc.Observer(oc) as o:
        o.freeze("side-friction")
        o.freeze("bit")
        return o.run(meas)


def spike_rows(est):
    return np.flatnonzero(est[:, EST["flags"]].astype(np.int64) & SPIKE)


def test_lasting_speed_step_is_accepted_after_the_spike_run():
    """The stiff drive steps from 65 to 130 RPM within one sample at 20 s and
    stays there (off bottom): a change of the top speed by its own size, which
    the spike check (half the speed beyond 20 typical changes) refuses, but a
    lasting one. The observer may hold it as a spike for at most three
    samples (docs/OBSERVER.md: a longer run is a real step) and must then run
    on it: the spike flag on exactly the three samples of the step and never
    after, the estimated top speed within 0.5 rad/s RMS (4 % of the new speed:
    the top boundary blends the measured invariant with the model's, so the
    estimate settles over a round trip, ~1 s) from 0.2 s after, and the
    estimated bit speed's mean over the last 5 s within 1 % of the truth's
    (same model, same parameters). Holding the old speed would leave both
    off by half."""
    case = stiff_drive_case()
    case.top_drive.setpoint_rpm = [[0.0, 0.0], [5.0, 65.0], [20.0, 65.0], [20.005, 130.0]]
    case.drilling.rop_m_h = [[0.0, 0.0]]
    truth = dc.simulate(case, 30.0)
    est = observe_truth(case, truth)
    t, w = truth[:, 0], truth[:, COL["omega_td_rad_s"]]
    k = int(np.argmax(np.abs(np.diff(w)))) + 1
    assert t[k] == pytest.approx(20.01) and w[k] - w[k - 1] > 0.9 * w[k - 1]  # the step, and its size
    assert np.all(w[k:] == w[k])                                               # lasting
    np.testing.assert_array_equal(spike_rows(est), [k, k + 1, k + 2])
    after = t > t[k] + 0.2
    assert np.sqrt(np.mean((est[after, EST["omega_td_est_rad_s"]] - w[after]) ** 2)) < 0.5
    last = t > 25.0
    assert est[last, EST["omega_bit_rad_s"]].mean() == pytest.approx(truth[last, COL["omega_bit_rad_s"]].mean(),
                                                                     rel=0.01)


def test_lasting_torque_step_at_a_tag_is_accepted_after_the_spike_run():
    """The bit tags bottom at 20 s (ROP 30 m/h from then on, the bit law's
    torque a2 + a1 v / omega appears at once); the torque front reaches the
    surface one travel time later and the stiff top doubles it: the surface
    torque rises from 4.3 to 7.6 kN m within one sample and stays above (the
    string goes into stick-slip on bottom). The step is beyond the spike
    threshold (half the torque), but it lasts: after at most three held
    samples the observer must take it. Spike flag on exactly the three
    samples of the step, never after; the estimated top torque follows the
    measured one within a quarter of the step RMS from 0.2 s after (the
    blended top boundary and the stick-slip cycles leave ~14 %), and the
    estimated torque on bit's mean over the last 5 s is within 5 % of the
    truth's. Held at the value before the tag, the top torque estimate would
    be off by the whole step and more."""
    case = stiff_drive_case()
    case.drilling.rop_m_h = [[0.0, 0.0], [20.0, 0.0], [20.01, 30.0]]
    case.drilling.hole_depth_m = 1750.001
    truth = dc.simulate(case, 30.0)
    est = observe_truth(case, truth)
    t, tq = truth[:, 0], truth[:, COL["tau_top_Nm"]]
    k = int(np.argmax(np.abs(np.diff(tq)))) + 1
    step = tq[k] - tq[k - 1]
    assert 20.5 < t[k] < 21.0 and step > 0.5 * tq[k - 1]  # the front's arrival is a spike-sized step
    assert np.all(tq[k:k + 150] > tq[k - 1] + 0.75 * step)  # lasting: 1.5 s, many more than three samples,
    assert tq[k:].mean() > tq[k - 1] + step                  # and a higher level on bottom from then on
    np.testing.assert_array_equal(spike_rows(est), [k, k + 1, k + 2])
    after = t > t[k] + 0.2
    assert np.sqrt(np.mean((est[after, EST["tau_top_est_Nm"]] - tq[after]) ** 2)) < 0.25 * step
    last = t > 25.0
    assert est[last, EST["tau_bit_Nm"]].mean() == pytest.approx(truth[last, COL["tau_bit_Nm"]].mean(), rel=0.05)


def noisy_measurements(truth, seed, noise=0.01):
    """The truth's surface speed and torque with 1 % Gaussian noise (seeded), ROP and on-bottom flag."""
    rng = np.random.default_rng(seed)
    meas = np.full((len(truth), 8), NAN)
    meas[:, 0] = truth[:, COL["t_s"]]
    meas[:, 1] = truth[:, COL["omega_td_rad_s"]] * (1 + noise * rng.standard_normal(len(truth)))
    meas[:, 2] = truth[:, COL["tau_top_Nm"]] * (1 + noise * rng.standard_normal(len(truth)))
    meas[:, 3] = truth[:, COL["rop_m_s"]]
    meas[:, 7] = truth[:, COL["on_bottom"]]
    return meas


def run_observer(case, meas, freeze=(), **settings):
    s = dict(mu_static=case.friction.mu_static, mu_kinetic=case.friction.mu_kinetic, input="surface-torque")
    s.update(settings)
    oc = case.copy()
    oc.observer = dc.ObserverSettings(**s)
    with dc.Observer(oc) as o:
        for g in freeze:
            o.freeze(g)
        return o.run(meas)


def test_a_spike_after_a_dropout_is_still_refused():
    """A dropout (speed and torque NaN for 0.2 s, time running on) and, 5 s
    later, one torque sample at 10x. A dropout is not a spike: its NaN rows
    must leave the spike statistics (the typical sample-to-sample changes)
    alone, so that the later glitch is still recognised. The spike flag on
    exactly that row, and the estimated top torque at every row within 0.5 %
    of the run without the glitch (the held value stands in for one noisy
    sample: 1 % noise through the 0.02 s input filter moves it by ~0.2 %);
    taken as data, the 10x sample would move it by about the torque itself."""
    case = stiff_drive_case()
    case.drilling.rop_m_h = [[0.0, 0.0]]
    truth = dc.simulate(case, 20.0)
    meas = noisy_measurements(truth, seed=4)
    t = meas[:, 0]
    meas[(t > 10.0) & (t < 10.2), 1:3] = NAN
    clean = run_observer(case, meas.copy(), freeze=["side-friction"])
    k = int(np.searchsorted(t, 15.0))
    meas[k, 2] *= 10
    est = run_observer(case, meas, freeze=["side-friction"])
    assert (dc.FLAGS["gap"] & est[(t > 10.0) & (t < 10.2), EST["flags"]].astype(np.int64)).all()  # the dropout seen
    np.testing.assert_array_equal(spike_rows(est), [k])
    diff = np.abs(est[:, EST["tau_top_est_Nm"]] - clean[:, EST["tau_top_est_Nm"]])
    assert diff.max() < 0.005 * np.abs(truth[k, COL["tau_top_Nm"]])


def test_rate_law_on_bottom_with_the_block_moving_up_cuts_nothing():
    """On bottom without ROP the rate law's torque is the wear-flat friction
    a2 alone (MODEL.md §8; the truth's bit sits at +a2 while it turns). Fed the
    truth's speed and torque with the on-bottom flag still 1 but the block
    moving up (ROP -18 m/h: a pick-up the flag has not caught yet), the
    observer's bit must not cut backwards: the law takes v <- max(v, 0)
    (MODEL.md §8 "Solving the boundary"), so its torque on bit stays the
    truth's a2, mean over the last 5 s within 0.5 % (same model, known
    parameters). With v < 0 the restart level a2 + a1 v / omega_c and the
    forward root would fall by up to a1 |v| / omega_c ~ 2.2 kN m (half of a2)."""
    case = stiff_drive_case()
    case.drilling.rop_m_h = [[0.0, 0.0]]
    case.drilling.hole_depth_m = 1750.0  # the bit on bottom from the start
    truth = dc.simulate(case, 30.0)
    b = case.bit
    a1, a2 = dc.bit_coefficients(b.radius_m, b.specific_energy_Pa, b.mu_gamma, b.wear_flat_m, b.contact_stress_Pa)
    last = truth[:, 0] > 25.0
    assert np.all(truth[:, COL["on_bottom"]] == 1.0)
    assert truth[last, COL["tau_bit_Nm"]].mean() == pytest.approx(a2, rel=1e-6)
    meas = noisy_measurements(truth, seed=7, noise=0.0)
    meas[:, 3] = -0.005
    est = run_observer(case, meas, freeze=["side-friction", "bit"], a1_N=a1, a2_Nm=a2)
    assert np.all(est[:, EST["on_bottom"]] == 1.0)
    assert est[last, EST["tau_bit_Nm"]].mean() == pytest.approx(a2, rel=0.005)


def test_side_friction_is_not_adapted_without_contact():
    """The stiff-drive case in a vertical hole, off bottom: the soft-string
    normal force is zero along the whole string (no inclination, no
    curvature, no WOB), so the side-friction torque is mu times nothing and
    the measured torque says nothing about mu. The observer must keep mu_s
    and mu_k at their initial values, exactly, at every row (the adaptation
    is gated on int r_o F_N dx > 100 N m per unit mu), while it runs in the
    off-bottom tuning phase on 1 % noise. Adapted anyway, the gain (normalised
    by that contact, floored at 1 N m) would random-walk both into their
    bounds within seconds."""
    case = stiff_drive_case()
    case.survey = dc.Survey([0.0, 2500.0], [0.0, 0.0], [0.0, 0.0])
    case.drilling.rop_m_h = [[0.0, 0.0]]
    with dc.Simulator(case) as sim:
        assert sim.info("sliding_torque") == 0.0
    truth = dc.simulate(case, 30.0)
    est = run_observer(case, noisy_measurements(truth, seed=6), mu_static=0.3, mu_kinetic=0.2)
    assert (est[:, EST["phase"]] == dc.PHASES.index("off-bottom tuning")).mean() > 0.9
    assert np.all(est[:, EST["mu_static"]] == 0.3) and np.all(est[:, EST["mu_kinetic"]] == 0.2)


def test_kinetic_friction_estimate_stays_non_negative_on_a_frictionless_string():
    """Truth without side friction (mu_s = mu_k = 0, but the inclined paper
    survey gives the string its contact), observed on 1 % noise from mu_k =
    0.01: the mu_k law drives the estimate down to the truth, 0, where the
    noise pushes it both ways. A friction coefficient is not negative (the
    friction would push the string along its motion: energy from nowhere), so
    the estimate must sit on its bound: in [0, 1] at every row, exactly 0 on
    at least 50 rows (the bound reached: without it those rows go negative),
    and below 0.001 over the last 10 s."""
    case = stiff_drive_case()
    case.friction.mu_static = 0.0
    case.friction.mu_kinetic = 0.0
    case.drilling.rop_m_h = [[0.0, 0.0]]
    unit = case.copy()
    unit.friction.mu_static = unit.friction.mu_kinetic = 1.0
    with dc.Simulator(unit) as sim:
        assert sim.info("sliding_torque") > 1e4  # int r_o F_N dx, N m per unit mu: the contact mu_k is seen through
    truth = dc.simulate(case, 40.0)
    est = run_observer(case, noisy_measurements(truth, seed=5), mu_static=0.012, mu_kinetic=0.01)
    mu_k = est[:, EST["mu_kinetic"]]
    assert np.all((mu_k >= 0.0) & (mu_k <= 1.0))
    assert np.sum(mu_k == 0.0) >= 50
    assert np.all(mu_k[est[:, 0] > 30.0] < 0.001)


def test_bit_level_at_a_join_is_carried_by_a1_when_a2_would_go_negative():
    """Joining a log at 15 s while drilling (stiff drive at 130 RPM, 30 m/h,
    on bottom from the start; the truth in stick-slip) with a1 guessed 9x too
    high (2e7 N): the bit law's level is set from the first 8 s of averaged
    measurements (adaptation held off by settle_s = 3600 s, side friction
    frozen at the truth's), tau_b = mean torque - string load. That level is
    below a1 v / omega alone, so a2 cannot carry the rest (it would go
    negative: a2 = 0) and a1 must carry it all: a1 v / omega = tau_b. The
    string load computed here independently (mu_k int r_o F_N dx at the WOB,
    from the simulator's static analysis, plus the viscous k rho J L omega),
    the level within 1 % (averaging: the observer weights by sample interval
    and filters at 0.02 s). Kept at 2e7, a1 would put the level at 2.2x."""
    case = stiff_drive_case()
    case.top_drive.setpoint_rpm = [[0.0, 0.0], [5.0, 130.0]]
    case.drilling.rop_m_h = [[0.0, 30.0]]
    case.drilling.hole_depth_m = 1750.0
    truth = dc.simulate(case, 40.0)
    log = truth[truth[:, 0] > 15.0]
    meas = noisy_measurements(log, seed=8)
    meas[:, 6] = log[:, COL["wob_N"]]
    est = run_observer(case, meas, freeze=["side-friction"], a1_N=2e7, a2_Nm=2000.0, settle_s=3600.0)
    j = int(np.argmax(est[:, EST["a2_Nm"]] != 2000.0))  # the row the level is set at
    assert est[j, 0] == pytest.approx(log[0, 0] + 8.0, abs=0.02)
    assert est[j, EST["a2_Nm"]] == 0.0 and np.all(est[:j, EST["a1_N"]] == 2e7)
    with dc.Simulator(case) as sim:
        sim.step()  # on bottom: the normal force at the WOB
        sliding = sim.info("sliding_torque")
    w, tq = meas[:j + 1, 1].mean(), meas[:j + 1, 2].mean()
    drag = case.friction.viscous_damping_1_s * abs(w) * sum(
        s.density_kg_m3 * math.pi * (s.od_m ** 4 - s.id_m ** 4) / 32 * s.length_m for s in case.sections)
    rop = 30.0 / 3600.0
    assert est[j, EST["a1_N"]] * rop / abs(w) == pytest.approx(tq - sliding - drag, rel=0.01)


@pytest.fixture(scope="module")
def axial_limit_cycle():
    """The 2019 axial case (depth-of-cut law) at 20 RPM and 60 m/h, 120 s."""
    case = dc.Case.load(str(CASES / "axial_2019.toml"))
    case.top_drive.setpoint_rpm = [[0.0, 0.0], [5.0, 20.0]]
    case.drilling.rop_m_h = [[0.0, 0.0], [10.0, 0.0], [12.0, 100.0], [30.0, 100.0], [32.0, 60.0]]
    with dc.Simulator(case) as sim:
        out = sim.run(int(120 / sim.sample_s))
    return out


def test_hole_bottom_never_rises_when_the_bit_lifts_in_contact(axial_limit_cycle):
    """The 2019 axial case (depth-of-cut law) at 20 RPM and 60 m/h: in its
    axial-torsional limit cycle the bit moves up while still in contact with
    the cut surface (it rides on the previous blade's trail) on more than 50
    samples. Rock once cut stays cut: the hole bottom is the deepest point the
    bit has reached, so it never decreases, and while the bit lifts in contact
    it stays below the bit (hole depth >= bit depth at every sample, strictly
    on at least half of those samples). Following the bit back up would
    un-drill the hole."""
    out = axial_limit_cycle
    hole, bit = out["hole_depth_m"], out["bit_depth_m"]
    lifting = (out["bit_contact"] == 1.0) & (out["v_bit_m_s"] < 0.0)
    assert lifting.sum() > 50
    assert np.all(np.diff(hole) >= 0.0)
    assert np.all(hole >= bit)
    assert np.mean(hole[lifting] > bit[lifting]) > 0.5


def test_a_lasting_absurd_torque_is_refused_for_its_whole_length():
    """A torque channel reading 1e9 N m for 0.5 s (50 samples: a sensor fault
    or a wrong scale factor on the logger), then back to normal. A surface
    torque of 1e9 N m is not physical on any rig (kTorqueAbsurd = 1e7 N m), so,
    unlike a lasting real step, it is refused however long it lasts: the spike
    flag on every one of those rows, and the estimated top torque and the
    friction estimates (adapting, not frozen) close to the run without the
    fault at every row after it: mu within 1 %, the top torque within 5 %
    of its mean (the held values stand in for 0.5 s of data; the string's
    small torque oscillation comes back 2 % out of step). Taken as data after three samples, 1e9 N m would drive mu_k
    to its bound."""
    case = stiff_drive_case()
    case.drilling.rop_m_h = [[0.0, 0.0]]
    truth = dc.simulate(case, 20.0)
    meas = noisy_measurements(truth, seed=9)
    clean = run_observer(case, meas.copy())
    t = meas[:, 0]
    fault = (t > 12.0) & (t <= 12.5)
    meas[fault, 2] = 1e9
    est = run_observer(case, meas)
    rows = np.flatnonzero(fault)
    np.testing.assert_array_equal(spike_rows(est), rows)
    after = t > 12.5
    scale = np.abs(truth[after, COL["tau_top_Nm"]]).mean()
    assert np.abs(est[after, EST["tau_top_est_Nm"]] - clean[after, EST["tau_top_est_Nm"]]).max() < 0.05 * scale
    for col in ("mu_kinetic", "mu_static"):
        np.testing.assert_allclose(est[after, EST[col]], clean[after, EST[col]], rtol=0.01)


def test_warm_start_on_bottom_never_gives_the_bit_a_negative_torque():
    """Joining while drilling (the join test's truth, at 23 s), the observer
    starts quasi-steady: every node at the measured speed, the torque at each
    node the string's load below it plus the bit's, the bit's being what the
    measured torque leaves over: tau_b = tau_0 - mu_k int r_o F_N dx - k rho J
    L omega. The first row (no step yet: the clock starts at it) shows that
    value: within 1 % of the independent balance with the right mu_k (0.1)
    (one noisy sample: 1 % noise on a torque twice tau_b). With mu_k guessed
    at 0.9 the string's load alone exceeds the measured torque; a bit turning
    forward cannot carry a negative torque (the rate law's forward torque is
    a2 + a1 v / omega > 0), so it starts at 0, not at the negative remainder."""
    case = stiff_drive_case()
    case.top_drive.setpoint_rpm = [[0.0, 0.0], [5.0, 130.0]]
    case.drilling.rop_m_h = [[0.0, 30.0]]
    case.drilling.hole_depth_m = 1750.0
    truth = dc.simulate(case, 25.0)
    log = truth[truth[:, 0] > 23.0]
    meas = noisy_measurements(log, seed=10)
    meas[:, 6] = log[:, COL["wob_N"]]
    with dc.Simulator(case) as sim:
        sim.step()  # on bottom: the normal force at the WOB
        contact = sim.info("sliding_torque") / case.friction.mu_kinetic
    w, tq = meas[0, 1], meas[0, 2]
    drag = case.friction.viscous_damping_1_s * abs(w) * sum(
        s.density_kg_m3 * math.pi * (s.od_m ** 4 - s.id_m ** 4) / 32 * s.length_m for s in case.sections)
    for mu_k, expected in ((0.1, tq - 0.1 * contact - drag), (0.9, 0.0)):
        est = run_observer(case, meas[:5], freeze=["side-friction"], mu_static=mu_k, mu_kinetic=mu_k)
        assert int(est[0, EST["flags"]]) & dc.FLAGS["warm_start"]
        if expected > 0:
            assert est[0, EST["tau_bit_Nm"]] == pytest.approx(expected, rel=0.01)
        else:
            assert tq - mu_k * contact - drag < -0.5 * tq  # the string's load alone is more than the measured torque
            assert est[0, EST["tau_bit_Nm"]] == 0.0


def test_every_isolated_spike_of_a_log_is_refused():
    """Ten single torque samples at 10x, 0.7 s apart, in steady rotation with
    1 % noise. The spike run (at most three held samples in a row) counts
    consecutive refusals only: each glitch is a run of one, so all ten are
    refused, the spike flag on exactly those ten rows and the estimated top
    torque within 2 % of its mean of the run without them at every row (ten
    held values for ten noisy samples: 0.8 % found; one 10x sample taken as
    data moves it by about the torque itself). A count that never restarted would let the fourth and
    every later glitch through as data."""
    case = stiff_drive_case()
    case.drilling.rop_m_h = [[0.0, 0.0]]
    truth = dc.simulate(case, 20.0)
    meas = noisy_measurements(truth, seed=11)
    clean = run_observer(case, meas.copy(), freeze=["side-friction"])
    t = meas[:, 0]
    rows = np.searchsorted(t, 10.0 + 0.7 * np.arange(10))
    meas[rows, 2] *= 10
    est = run_observer(case, meas, freeze=["side-friction"])
    np.testing.assert_array_equal(spike_rows(est), rows)
    diff = np.abs(est[:, EST["tau_top_est_Nm"]] - clean[:, EST["tau_top_est_Nm"]])
    assert diff.max() < 0.02 * np.abs(truth[t > 9.0, COL["tau_top_Nm"]]).mean()


def test_static_friction_gain_grows_at_most_2_5_times_as_the_string_breaks_free():
    """The mu_s law (MODEL.md §9, cpp/obs_laws.hpp) runs while the model's BHA
    sticks and for two round trips after it breaks free; its gain is
    normalised by the contact still at rest (the part whose friction mu_s
    sets), mu_s -= g C / max(C_rest, 0.4 C) dt e, g = 1 / (T_mu C e_per_Nm),
    e_per_Nm = (1 - kappa) / (zeta_0 (1 + kappa)). As the string breaks free
    C_rest falls to 0: without the floor the gain would grow without bound
    (to infinity at the last node's release). Well B in stick-slip at 60 RPM
    (truth mu_s = 0.42, mu_k = 0.29), observed from 0.3 / 0.2 on 1 % noise
    with one internal step per sample, so each row's change of mu_s is one
    step of the law: |d mu_s| <= 2.5 g dt |e| on every row where mu_s adapts
    (relative 1e-6: g from the case here, C from the simulator's static
    analysis), with the bound reached (the floor active) on at least 5 % of
    them."""
    case = well_b_case(cells=700, mu_static=0.42, mu_kinetic=0.29, omega_threshold_rad_s=1.5,
                       viscous_damping_1_s=0.0833)
    case.top_drive.setpoint_rpm = [[0.0, 0.0], [5.0, 60.0]]
    with dc.Simulator(case) as sim:
        case.numerics.sample_s = sim.info("travel_time") / 700
    with dc.Simulator(case) as sim:
        assert sim.info("steps_per_sample") == 1
    truth = dc.simulate(case, 40.0)
    rng = np.random.default_rng(5)
    meas = np.full((len(truth), 8), NAN)
    meas[:, 0] = t = truth[:, COL["t_s"]]
    meas[:, 1] = truth[:, COL["omega_td_rad_s"]] * (1 + 0.01 * rng.standard_normal(len(t)))
    meas[:, 2] = truth[:, COL["tau_top_Nm"]] * (1 + 0.01 * rng.standard_normal(len(t)))
    est = run_observer(case, meas, mu_static=0.3, mu_kinetic=0.2)
    unit = case.copy()
    unit.friction.mu_static = unit.friction.mu_kinetic = 1.0
    with dc.Simulator(unit) as sim:
        contact = sim.info("sliding_torque")  # C = int r_o F_N dx, N m per unit mu
    J = math.pi * (PIPE["od_m"] ** 4 - PIPE["id_m"] ** 4) / 32
    zeta0 = J * math.sqrt(PIPE["shear_modulus_Pa"] * PIPE["density_kg_m3"])
    kappa, t_mu = 0.2, 3.0  # the observer's defaults: top_reflection, adapt_time_mu_s
    g = 1.0 / (t_mu * contact * (1 - kappa) / (zeta0 * (1 + kappa)))
    adapting = est[1:, EST["mu_excited"]] == 2
    d_mu = np.abs(np.diff(est[:, EST["mu_static"]]))[adapting]
    step = (g * np.diff(t) * np.abs(est[1:, EST["error_rad_s"]]))[adapting]
    assert adapting.sum() > 1000 and np.all(step > 0)
    ratio = d_mu / step
    assert ratio.max() <= 2.5 * (1 + 1e-6)
    assert np.mean(ratio > 2.5 * (1 - 1e-6)) > 0.05


def test_depth_of_cut_and_torque_on_bit_are_never_negative(axial_limit_cycle):
    """The same limit cycle: the bit lands on the cut surface (v_b = the
    velocity that puts it on the surface), lifts while touching it and cuts.
    A blade cannot cut a negative depth (the penetration is x_b - s >= 0 for
    a bit on or in the surface), nor does the rock drive the bit: depth of
    cut >= 0 and torque on bit >= 0 at every sample, with the bit cutting
    (d > 0) on most samples and not cutting (d = 0) on some."""
    out = axial_limit_cycle
    d = out["depth_of_cut_m"]
    assert np.all(d >= 0.0) and np.all(out["tau_bit_Nm"] >= 0.0)
    assert np.mean(d > 0.0) > 0.5 and np.any(d == 0.0)
