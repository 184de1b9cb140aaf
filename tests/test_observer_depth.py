"""The observer's string follows the depth (drillcpp_obs_set_bit_depth,
Observer.set_bit_depth, and drillcpp.estimate moving it at connections;
docs/OBSERVER.md "The string follows the depth"): a rig adds a stand at each
connection, and a string modelled 28 m short reads the side friction 1.6 %
high (2.9 % for 50 m: the extra pipe's tension presses the build section).
Known answers: an observer moved to a depth is the one built there, to the
bit; on a simulated string of that length mu_k is the truth's."""
import json
from pathlib import Path

import numpy as np
import pytest

import drillcpp as dc
from drillcpp.depth_follow import FOLLOW_DEPTH_M
from drillcpp.estimate import estimate_file, measurement_matrix

ROOT = Path(__file__).resolve().parents[1]
KEYS = ("t_s", "omega_td_rad_s", "tau_top_Nm", "bit_depth_m", "hole_depth_m")
MU_K = 0.29  # the paper case's side friction (cases/paper_1750m.toml)


def at_depth(depth, rpm=((0.0, 0.0), (5.0, 60.0))):
    """The paper's torsional case with its bit at `depth` m MD (the drill pipe
    lengthened by as much), turning off bottom (the hole 100 m deeper) at the
    given set point schedule, no ROP, no WOB."""
    c = dc.Case.load(str(ROOT / "cases" / "paper_1750m.toml"))
    c.sections[0].length_m += depth - 1750.0
    c.drilling.bit_depth_m, c.drilling.hole_depth_m = depth, depth + 100.0
    c.drilling.rop_m_h, c.drilling.wob_kN = [[0.0, 0.0]], [[0.0, 0.0]]
    c.top_drive.setpoint_rpm = [list(p) for p in rpm]
    return c


def base():
    return dc.Case.load(str(ROOT / "cases" / "paper_1750m.toml"))


def channels(out):
    return {k: np.asarray(out[k], dtype=float) for k in KEYS}


@pytest.fixture(scope="module")
def longer():
    """200 s of the string 50 m longer than the case's, turning off bottom at 60 RPM."""
    return channels(dc.simulate(at_depth(1800.0), 200.0))


@pytest.fixture(scope="module")
def connection():
    """A stand added at a connection: 120 s turning off bottom at 60 RPM on
    the case's string, stopped (in slips) to 160 s; then the string 27.5 m
    longer, at rest for 10 s, turning again at 60 RPM for 190 s. Returns the
    joined log and the row of the first sample after the connection."""
    a = channels(dc.simulate(at_depth(1750.0, ((0, 0), (5, 60), (120, 60), (125, 0))), 160.0))
    b = channels(dc.simulate(at_depth(1777.5, ((0, 0), (10, 0), (15, 60))), 200.0))
    dt = a["t_s"][1] - a["t_s"][0]
    b["t_s"] = b["t_s"] + a["t_s"][-1] + dt
    return {k: np.concatenate([a[k], b[k]]) for k in KEYS}, len(a["t_s"])


def test_a_moved_observer_is_the_one_built_there(longer):
    """The case's observer moved to 1800 m before its first sample and an
    observer built from the case with its bit at 1800 m give the same rows to
    the bit, and report the same bit depth and string length."""
    there = base()
    there.sections[0].length_m += 50.0
    there.drilling.bit_depth_m, there.drilling.hole_depth_m = 1800.0, 1800.0  # as the move sets them
    meas, oc = measurement_matrix(base(), longer)
    meas2, oc2 = measurement_matrix(there, longer)
    with dc.Observer(oc) as moved, dc.Observer(oc2) as built:
        assert moved.bit_depth == 1750.0 and moved.string_length == 1750.0
        moved.set_bit_depth(1800.0)
        assert moved.bit_depth == built.bit_depth == 1800.0 and moved.string_length == built.string_length == 1800.0
        np.testing.assert_array_equal(np.asarray(moved.run(meas)), np.asarray(built.run(meas2)))


def test_a_moved_observer_tracks_its_bit_there_without_depth_channels(longer):
    """A log with no depth or on-bottom channel: the observer's own tracking
    (the bit from the block's velocity) moves with the string, so the moved
    observer decides on and off bottom as the one built there (the rows to
    the bit). Before, it kept the old string's bit and hole."""
    there = base()
    there.sections[0].length_m += 50.0
    there.drilling.bit_depth_m, there.drilling.hole_depth_m = 1800.0, 1800.0
    rop_only = {k: longer[k] for k in ("t_s", "omega_td_rad_s", "tau_top_Nm")}
    rop_only["rop_m_s"] = np.zeros_like(rop_only["t_s"])
    meas, oc = measurement_matrix(base(), rop_only)
    meas2, oc2 = measurement_matrix(there, rop_only)
    with dc.Observer(oc) as moved, dc.Observer(oc2) as built:
        moved.set_bit_depth(1800.0)
        a, b = moved.run(meas), built.run(meas2)
        assert b["on_bottom"][-1] == 1  # the hole at the bit: on bottom from the start
        np.testing.assert_array_equal(np.asarray(a), np.asarray(b))


def test_mu_k_on_a_longer_string(longer):
    """On the string 50 m longer: the case's fixed string reads mu_k 2.9 %
    high (the ratio of the two strings' torque per unit mu); moved to the
    log's depth it reads the truth within 0.01 %. drillcpp.estimate moves it
    before the first row by itself (the log's bit depth is 50 m from the
    case's)."""
    meas, oc = measurement_matrix(base(), longer)
    with dc.Observer(oc) as fixed:
        c_case = fixed.string_torque(0.0)
        mu_fixed = fixed.run(meas)["mu_kinetic"][-1]
        fixed.set_bit_depth(1800.0)
        ratio = fixed.string_torque(0.0) / c_case
    assert ratio == pytest.approx(1.029, abs=0.002)
    assert mu_fixed == pytest.approx(MU_K * ratio, rel=0.002)
    est = dc.estimate(base(), longer)
    assert est["mu_kinetic"][-1] == pytest.approx(MU_K, rel=1e-4)


def test_a_connection_carries_the_estimates(connection):
    """Across the connection drillcpp.estimate moves the string by 27.5 m
    while the top drive is at rest: mu_k is carried over unchanged (the same
    value before and after the move) and ends at the truth within 0.01 %;
    the fixed string ends 1.6 % high."""
    log, n = connection
    est = dc.estimate(base(), log)
    assert est["mu_kinetic"][n] == est["mu_kinetic"][n - 1]
    assert est["mu_kinetic"][n - 1] == pytest.approx(MU_K, rel=1e-4)
    assert est["mu_kinetic"][-1] == pytest.approx(MU_K, rel=1e-4)
    assert int(est["health"][-1]) == 0
    meas, oc = measurement_matrix(base(), log)
    with dc.Observer(oc) as fixed:
        mu_fixed = fixed.run(meas)["mu_kinetic"][-1]
    assert mu_fixed / MU_K - 1 == pytest.approx(0.016, abs=0.003)


def test_the_string_is_moved_only_at_rest_and_beyond_the_threshold(connection):
    """The rule of drillcpp.estimate (drillcpp.depth_follow): a bit depth that changes
    while the string turns (a misread block, a depth reset) moves nothing
    until the top drive is at rest; a change smaller than FOLLOW_DEPTH_M at
    rest moves nothing (the rows equal the fixed string's to the bit)."""
    from drillcpp._table import MEAS_COLUMNS
    from drillcpp.depth_follow import DepthFollower
    meas = np.full((8, len(MEAS_COLUMNS)), np.nan)
    meas[:, 0] = np.arange(8) * 0.01
    meas[:, MEAS_COLUMNS.index("omega_td_rad_s")] = [6, 6, 6, 6, 0, 0, 6, 0]
    meas[:, MEAS_COLUMNS.index("bit_depth_m")] = [1750, 1750, 1778, 1778, 1778, 1778.5, 1778.5, 1778.9]
    with dc.Observer(base()) as obs:
        run = DepthFollower(obs, print)
        assert run.cuts(meas) == [4] and obs.bit_depth == 1750.0  # at rest, not at row 2 (turning)
        meas[:, MEAS_COLUMNS.index("bit_depth_m")] = 1751.0 - 0.01  # at the first row, a move under 1 m
        assert run.cuts(meas) is None
        meas[:, MEAS_COLUMNS.index("bit_depth_m")] = 1790.0  # before the first sample: moved first, turning or not
        meas[:, MEAS_COLUMNS.index("omega_td_rad_s")] = 6.0
        assert run.cuts(meas) is None and obs.bit_depth == 1790.0 and run.moves == 1
        # within one block: down a stand at rest, then back up (each against the depth after the move before)
        meas[:, MEAS_COLUMNS.index("omega_td_rad_s")] = 0.0
        meas[:, MEAS_COLUMNS.index("bit_depth_m")] = [1790, 1790, 1817.5, 1817.5, 1790.5, 1790.5, 1790.5, 1790.5]
        assert run.cuts(meas) == [2, 4]
    warned = []
    with dc.Observer(base()) as obs:  # a depth the string cannot reach: warned once, never followed after
        run = DepthFollower(obs, warned.append)
        meas[:, MEAS_COLUMNS.index("bit_depth_m")] = [1750, 1750, 1e5, 1e5, 1800, 1800, 1800, 1800]
        obs.run(meas[:1])
        for r in run.cuts(meas[1:]) or []:
            run.move(float(meas[1 + r, MEAS_COLUMNS.index("bit_depth_m")]), f"row {1 + r}")
        assert len(warned) == 1 and "beyond the survey" in warned[0] and obs.bit_depth == 1750.0
    log, n = connection
    small = {k: v.copy() for k, v in log.items()}
    small["bit_depth_m"] = np.where(np.arange(len(small["t_s"])) >= n, 1750.0 + 0.9 * FOLLOW_DEPTH_M, 1750.0)
    meas, oc = measurement_matrix(base(), small)
    with dc.Observer(oc) as fixed:
        np.testing.assert_array_equal(np.asarray(dc.estimate(base(), small)), np.asarray(fixed.run(meas)))


@pytest.mark.parametrize("depth, needle", [
    (float("nan"), r"bit_depth = nan m leaves no room"),
    (100.0, r"bit_depth = 100 m leaves no room for the top section"),
    (1e5, r"bit_depth = 100000 m is beyond the survey's last station \(2500 m MD\)"),
])
def test_a_bad_depth_is_refused_and_changes_nothing(longer, depth, needle):
    """Refused with the field and the value; the observer runs on as if the
    call had not been made (rows equal to the bit)."""
    meas, oc = measurement_matrix(base(), longer)
    with dc.Observer(oc) as o, dc.Observer(oc) as ref:
        o.run(meas[:2000])
        ref.run(meas[:2000])
        with pytest.raises(dc.InvalidInputError, match=needle) as e:
            o.set_bit_depth(depth)
        assert e.value.field == "bit_depth" and o.bit_depth == 1750.0
        np.testing.assert_array_equal(np.asarray(o.run(meas[2000:])), np.asarray(ref.run(meas[2000:])))


def test_a_checkpoint_after_a_move(connection):
    """A checkpoint saved after a move is refused by an observer of the case
    at its own depth (another string), and loads into one moved to the same
    depth, which then continues to the bit as the uninterrupted run."""
    log, n = connection
    meas, oc = measurement_matrix(base(), log)
    with dc.Observer(oc) as a, dc.Observer(oc) as b, dc.Observer(oc) as c:
        a.run(meas[:n])
        a.set_bit_depth(1777.5)
        a.run(meas[n:n + 3000])
        saved = a.save()
        with pytest.raises(dc.InvalidInputError, match="another case or other observer settings"):
            b.load(saved)
        c.set_bit_depth(1777.5)
        c.load(saved)
        np.testing.assert_array_equal(np.asarray(c.run(meas[n + 3000:])), np.asarray(a.run(meas[n + 3000:])))


def test_the_state_file_keeps_the_depth(connection, tmp_path):
    """`drillcpp estimate --state`: the time record keeps the string's bit
    depth, and the next log's run moves the fresh observer there before
    loading the checkpoint (without it the checkpoint would be refused)."""
    log, n = connection
    case_path = ROOT / "cases" / "paper_1750m.toml"
    cut = n + 5000
    files = []
    for i, rows in enumerate((slice(0, cut), slice(cut, None))):
        f = tmp_path / f"part{i}.csv"
        np.savetxt(f, np.column_stack([log[k][rows] for k in KEYS]), delimiter=",", header=",".join(KEYS),
                   comments="")
        files.append(f)
    state = tmp_path / "obs.state"
    outs = [tmp_path / "e0.csv", tmp_path / "e1.csv"]
    estimate_file(str(case_path), str(files[0]), str(outs[0]), state_path=str(state))
    assert json.loads((tmp_path / "obs.state.json").read_text())["bit_depth_m"] == 1777.5
    estimate_file(str(case_path), str(files[1]), str(outs[1]), state_path=str(state))
    whole = dc.estimate(base(), log)
    second = np.genfromtxt(outs[1], delimiter=",", names=True)
    assert second["mu_kinetic"][-1] == pytest.approx(float(whole["mu_kinetic"][-1]), rel=1e-9)
