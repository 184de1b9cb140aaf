"""The observer on data it did not make: joining a run in progress, lock-ups
flagged and recovered, unit and channel mistakes flagged by the health column.

Truth: the simulator on 1 m cells (the observer runs on the case's 2.5 m),
paper case drilling on bottom in stick-slip at 65 RPM, 30 m/h. The truth is
not steady (the bit's speed swings over the full range every few seconds), so
the checks compare window means of the bit speed and torque on bit, with the
tolerances stated at each assertion."""
from pathlib import Path

import numpy as np
import pytest

import drillcpp as dc
from drillcpp.estimate import measurement_matrix

CASES = Path(__file__).parents[1] / "cases"
EST = {c: i for i, c in enumerate(dc.EST_COLUMNS)}


@pytest.fixture(scope="module")
def drilling():
    case = dc.Case.load(str(CASES / "paper_1750m.toml"))
    truth_case = case.copy()
    truth_case.numerics.cell_size_m = 1.0
    return case, dc.simulate(truth_case, 170.0)


def joined(case, truth, t_join, channels=("t_s", "omega_td_rad_s", "tau_top_Nm", "rop_m_s", "wob_N", "on_bottom"),
           edit=None, depths=True, freeze=(), **settings):
    """Runs the observer on the log from t_join on; returns (log, estimates, events)."""
    sel = truth[:, 0] > t_join
    log = {c: truth[sel, i].copy() for i, c in enumerate(dc.COLUMNS)}
    if edit:
        edit(log)
    oc = case.copy()
    if depths:  # the case says where the bit and the hole bottom are when the log starts
        oc.drilling.bit_depth_m = float(log["bit_depth_m"][0])
        oc.drilling.hole_depth_m = float(log["hole_depth_m"][0])
    s = dict(mu_static=0.42, mu_kinetic=0.29, input="surface-torque")
    s.update(settings)
    oc.observer = dc.ObserverSettings(**s)
    meas, oc = measurement_matrix(oc, {k: log[k] for k in channels})
    with dc.Observer(oc) as o:
        for group in freeze:  # known, not to be tuned
            o.freeze(group)
        est = o.run(meas)
        return log, est, o.events()


def window_mean(log, est, t0, a, b):
    w = (est[:, 0] >= t0 + a) & (est[:, 0] < t0 + b)
    return (est[w, EST["omega_bit_rad_s"]].mean(), log["omega_bit_rad_s"][w].mean(),
            est[w, EST["tau_bit_Nm"]].mean(), log["tau_bit_Nm"][w].mean())


def test_join_in_progress_on_bottom_converges(drilling):
    """The issue's case: joining while drilling with a1 = 1e6 N, a2 = 3000 N m
    and a bit threshold of 0.5 rad/s in the observer's case, so that a model
    bit at rest would need a2 + a1 v/omega_c ~ 20 kN m to restart (the string
    carries ~15). Before the warm start the model bit stayed stuck for the
    whole log. Now the state starts quasi-steady, the bit level is set from
    the first 8 s of averaged measurements, and the law adapts: window means
    within 15 % (bit speed) and 10 % (torque on bit) 10-30 s after joining,
    within 5 % and 5 % 30-60 s after (the truth is in stick-slip, not
    steady: the quasi-steady start is only a first guess). The observer's bit
    threshold differs from the truth's (0.5 against 5 rad/s): a model
    mismatch the residual flag reports."""
    case, truth = drilling
    case = case.copy()
    case.bit.omega_threshold_rad_s = 0.5
    log, est, events = joined(case, truth, 100.0, a1_N=1e6, a2_Nm=3000.0, freeze=["side-friction"])
    assert events[0][1] == "warm_start" and events[0][0] == pytest.approx(100.01)
    wb, tb, qb, tq = window_mean(log, est, 100.0, 10, 30)
    assert abs(wb / tb - 1) < 0.15 and abs(qb / tq - 1) < 0.10
    wb, tb, qb, tq = window_mean(log, est, 100.0, 30, 60)
    assert abs(wb / tb - 1) < 0.05 and abs(qb / tq - 1) < 0.05
    assert "lockup" not in [e[1] for e in events]
    assert "residual" in [e[1] for e in events] and est[-1, EST["health"]] == 1


def test_model_bit_cannot_stay_stuck_under_steady_rotation(drilling):
    """Started at rest (start = "rest") with a2 at 9e4 N m: the model bit
    sticks and its law cannot adapt while stuck. The lock-up is detected, the
    observer re-initialises from the measurements, the row says so (health
    lost), and the bit estimate recovers: window mean within 10 % over the
    last 20 s."""
    case, truth = drilling
    log, est, events = joined(case, truth, 100.0, a1_N=1e6, a2_Nm=9e4, start="rest")
    names = [e[1] for e in events]
    assert "lockup" in names
    t_lock = events[names.index("lockup")][0]
    assert t_lock < 100.0 + 30.0  # lock-up time 10 s after the speed average has settled
    assert est[np.searchsorted(est[:, 0], t_lock), EST["health"]] == 2
    wb, tb, qb, tq = window_mean(log, est, 100.0, 50, 70)
    assert abs(wb / tb - 1) < 0.10 and abs(qb / tq - 1) < 0.10


def test_join_off_bottom_converges(drilling):
    """Joined at 15 s off bottom, rotating steadily at 65 RPM (the string does
    not stick there, but its bit speed still swings by +-15 % as the start-up
    dies out), from mu_k = 0.2: the warm start plus the mu_k law bring mu_k
    within 3 % and the bit speed's window mean within 5 % in 15 s."""
    case, truth = drilling
    log, est, _ = joined(case, truth, 15.0, channels=("t_s", "omega_td_rad_s", "tau_top_Nm", "rop_m_s"),
                         mu_static=0.3, mu_kinetic=0.2)
    i = np.searchsorted(est[:, 0], 29.9)
    assert abs(est[i, EST["mu_kinetic"]] / 0.29 - 1) < 0.03
    w = (est[:, 0] > 25) & (est[:, 0] < 30)
    assert abs(est[w, EST["omega_bit_rad_s"]].mean() / log["omega_bit_rad_s"][w].mean() - 1) < 0.05


def _flags(est):
    names = set()
    for f in np.unique(est[:, EST["flags"]]):
        names.update(dc.flag_names(f))
    return names


@pytest.mark.parametrize("mistake,flag", [
    ("speed in RPM", "speed_scale"),
    ("torque in kN m", "torque_scale"),
    ("torque sign flipped", "torque_sign"),
    ("ROP in m/h", "rop_scale"),
    ("dead speed channel", "dead_speed"),
    ("WOB in kgf-ish units (x10)", "wob_scale"),
])
def test_unit_and_channel_mistakes_are_flagged(drilling, mistake, flag):
    """Each mistake is named by its flag and makes the rows degraded; the
    clean log raises none of these flags."""
    case, truth = drilling

    def edit(log):
        if mistake == "speed in RPM":
            log["omega_td_rad_s"] *= 60 / (2 * np.pi)
        elif mistake == "torque in kN m":
            log["tau_top_Nm"] /= 1e3
        elif mistake == "torque sign flipped":
            log["tau_top_Nm"] *= -1
        elif mistake == "ROP in m/h":
            log["rop_m_s"] *= 3600
        elif mistake.startswith("WOB"):
            log["wob_N"] *= 10  # 100 kN becomes 1000 kN: more than the 1750 m string weighs in mud
        else:
            log["omega_td_rad_s"][:] = log["omega_td_rad_s"][0]

    _, est, events = joined(case, truth, 100.0, edit=edit)
    assert flag in _flags(est)
    assert flag in [e[1] for e in events]
    late = est[:, 0] > 130
    assert np.mean(est[late, EST["health"]] >= 1) > 0.9


def test_untuned_side_friction_on_bottom_is_degraded(drilling):
    """Joined on bottom, side friction never tuned and not frozen as known:
    the bit-law estimates absorb its error, and the rows say so."""
    case, truth = drilling
    _, est, events = joined(case, truth, 100.0, mu_static=0.3, mu_kinetic=0.2)
    assert "mu_untuned" in [e[1] for e in events]
    assert np.all(est[est[:, 0] > 130, EST["health"]] >= 1)


def test_torque_spikes_are_refused_not_learned(drilling):
    """One torque sample of 1e12 N m used to drive a1 to 0 and a2 to +140 %;
    ten 10x spikes cost 16 % of a1. Now each is replaced by the held value
    (flag spike): the estimates at the end match the clean run within 2 %."""
    case, truth = drilling
    _, ref, _ = joined(case, truth, 100.0, freeze=["side-friction"])

    def spikes(log):
        rng = np.random.default_rng(3)
        log["tau_top_Nm"][1500] = 1e12
        for i in rng.integers(500, len(log["tau_top_Nm"]) - 500, 10):
            log["tau_top_Nm"][i] *= 10

    _, est, events = joined(case, truth, 100.0, edit=spikes, freeze=["side-friction"])
    assert "spike" in [e[1] for e in events]
    for k in ("a1_N", "a2_Nm"):
        assert abs(est[-1, EST[k]] / ref[-1, EST[k]] - 1) < 0.02


def test_clean_log_raises_no_input_flags(drilling):
    case, truth = drilling
    _, est, _ = joined(case, truth, 100.0)
    assert not _flags(est) & {"speed_scale", "torque_scale", "torque_sign", "rop_scale", "dead_speed", "no_on_bottom",
                              "wob_scale"}


def test_missing_on_bottom_information_is_reported(drilling):
    """A log with only t, speed and torque while drilling: the bit torque
    cannot be told from side friction; instead of silently folding it into mu
    the observer flags no_on_bottom once mu_k passes 0.4 (the truth is 0.29;
    the bit's 7 kN m on top of 12.7 kN m of sliding torque reads as 0.45)."""
    case, truth = drilling
    # the case's depths are those of its start (bit 1 cm off bottom): nothing says the bit is on bottom
    _, est, events = joined(case, truth, 100.0, channels=("t_s", "omega_td_rad_s", "tau_top_Nm"), depths=False,
                            mu_static=0.3, mu_kinetic=0.2)
    assert "no_on_bottom" in [e[1] for e in events]
    assert est[-1, EST["health"]] >= 1


def test_sparse_sampling_says_degraded(drilling):
    """At 1 Hz the intervals exceed the dropout gap: every row runs open loop
    and says degraded rather than looking like a trustworthy estimate."""
    case, truth = drilling
    sel = truth[:, 0] > 100
    sub = truth[sel][::100]
    log = {c: sub[:, i] for i, c in enumerate(dc.COLUMNS)}
    oc = case.copy()
    oc.drilling.bit_depth_m = float(log["bit_depth_m"][0])
    oc.drilling.hole_depth_m = float(log["hole_depth_m"][0])
    oc.observer = dc.ObserverSettings(input="surface-torque")
    meas, oc = measurement_matrix(oc, {k: log[k] for k in ("t_s", "omega_td_rad_s", "tau_top_Nm", "rop_m_s")})
    with dc.Observer(oc) as o:
        est = o.run(meas)
    assert np.all(est[1:, EST["health"]] >= 1)


def test_unseen_static_friction_is_reported(drilling):
    """Joined off bottom at 15 s, rotating without sticking: mu_s cannot be
    seen and stays at its initial guess; the rows say so (mu_s_unseen, an
    informational flag) while mu_k tunes (mu_excited = 1, never 2)."""
    case, truth = drilling
    _, est, events = joined(case, truth, 15.0, channels=("t_s", "omega_td_rad_s", "tau_top_Nm", "rop_m_s"),
                            mu_static=0.3, mu_kinetic=0.2)
    assert "mu_s_unseen" in [e[1] for e in events]
    assert est[-1, EST["mu_static"]] == pytest.approx(0.3)
    assert set(np.unique(est[:, EST["mu_excited"]])) <= {0.0, 1.0}
    assert np.any(est[:, EST["mu_excited"]] == 1.0)


def test_static_friction_seen_in_a_start_up(drilling):
    """From rest the BHA sticks and breaks free: mu_excited reaches 2 and no
    mu_s_unseen flag is raised."""
    case, truth = drilling
    sel = truth[:, 0] < 30
    log = {c: truth[sel, i] for i, c in enumerate(dc.COLUMNS)}
    oc = case.copy()
    oc.observer = dc.ObserverSettings(input="surface-torque")
    meas, oc = measurement_matrix(oc, {k: log[k] for k in ("t_s", "omega_td_rad_s", "tau_top_Nm", "rop_m_s")})
    with dc.Observer(oc) as o:
        est = o.run(meas)
        names = [e[1] for e in o.events()]
    assert np.any(est[:, EST["mu_excited"]] == 2.0)
    assert "mu_s_unseen" not in names


def test_join_in_progress_on_a_steady_truth_within_3_percent_in_30_s():
    """The issue's criterion where the truth is steady: drilling at 100 RPM
    with a damped string (k_t = 0.3 1/s, mu_s = mu_k, a1 at a fifth) is free
    of stick-slip (bit speed std < 0.01 rad/s). Joined at 100 s from
    a1 = 1e6 N, a2 = 3000 N m: bit speed and torque on bit within 3 % over
    10-30 s after joining (started at rest instead, still 4 % off at 30 s)."""
    case = dc.Case.load(str(CASES / "paper_1750m.toml"))
    case.top_drive.setpoint_rpm = [[0.0, 0.0], [5.0, 100.0]]
    case.friction.viscous_damping_1_s, case.friction.mu_static = 0.3, 0.29
    a1, a2 = case.bit.coefficients()
    case.bit = dc.Bit(a1_N=0.2 * a1, a2_Nm=a2, omega_threshold_rad_s=5.0)
    truth_case = case.copy()
    truth_case.numerics.cell_size_m = 1.0
    truth = dc.simulate(truth_case, 130.0)
    steady = truth[:, 0] > 100
    assert truth[steady, 4].std() < 0.01 * truth[steady, 4].mean()
    log, est, _ = joined(case, truth, 100.0, a1_N=1e6, a2_Nm=3000.0, freeze=["side-friction"])
    w = (est[:, 0] >= 110) & (est[:, 0] < 130)
    for k, c in (("omega_bit_rad_s", "omega_bit_rad_s"), ("tau_bit_Nm", "tau_bit_Nm")):
        assert np.max(np.abs(est[w, EST[k]] / log[c][w] - 1)) < 0.03
    _, est_rest, _ = joined(case, truth, 100.0, a1_N=1e6, a2_Nm=3000.0, freeze=["side-friction"], start="rest")
    assert abs(est_rest[-1, EST["omega_bit_rad_s"]] / log["omega_bit_rad_s"][-1] - 1) > 0.03
