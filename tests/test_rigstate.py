"""Rig state on every row and depth tracking (docs/RIGSTATE.md): simulated
logs whose true states and depths are known (tests/rig_scenario.py), the
shipped cut of a real Volve log, the full Volve log when ../shared is there,
bad input."""
from __future__ import annotations

import csv
import math
import os
import subprocess
import sys
import time
import warnings

import numpy as np
import pytest

import drillcpp as dc
from drillcpp import rigstate

sys.path.insert(0, os.path.dirname(__file__))
import rig_scenario  # noqa: E402

HERE = os.path.dirname(__file__)
CUT = os.path.join(HERE, "data", "volve_f9a_cut.csv")
CUT_MAP = os.path.join(HERE, "data", "volve_f9a_map.toml")
VOLVE = os.path.join(HERE, "..", "..", "shared", "data", "real", "volve_TSPP3_F-9A_2009-07-03_4s.csv")


def _accuracy(log, labels, drop_depths=True, **settings):
    table = {k: v for k, v in log.items() if not k.startswith("true_")}
    if not drop_depths:
        table["bit_depth_m"] = log["true_bit_depth_m"]
        table["hole_depth_m"] = log["true_hole_depth_m"]
    out = dc.rig_states(table, **settings)
    got = np.array(dc.RigState.names(out["rig_state"]))
    return float(np.mean(got == labels)), got, out


@pytest.mark.parametrize("dt", [1.0, 4.0])
@pytest.mark.parametrize("depths", ["tracked", "logged"])
def test_simulated_day_95_percent(dt, depths):
    """A scripted day (drilling stands with connections, sliding, reaming,
    circulating, rotating off bottom, a trip out and in with connections) with
    sensor noise: at least 95 % of rows get the true state, every state is
    seen, and each state's own rows are mostly right (>= 80 %)."""
    log, labels = rig_scenario.day(dt)
    acc, got, out = _accuracy(log, labels, drop_depths=depths == "tracked")
    assert acc >= 0.95, f"{100 * acc:.1f} % right at {dt} s ({depths} depths)"
    for s in set(labels):
        m = labels == s
        share = float(np.mean(got[m] == s))
        assert share >= 0.8, f"{s}: {100 * share:.0f} % of its {m.sum()} rows right at {dt} s"
    # the WITS code follows the state
    wits = np.array([rigstate.WITS[s] for s in got])
    assert np.array_equal(out["rig_state_code"], wits)


def test_detector_is_not_a_constant():
    """The accuracy above is earned: the labels are varied (no state holds 80 %
    of the rows) and a shuffled truth scores far below 95 %."""
    log, labels = rig_scenario.day(4.0)
    _, counts = np.unique(labels, return_counts=True)
    assert counts.max() / counts.sum() < 0.8
    acc, got, _ = _accuracy(log, labels)
    rng = np.random.default_rng(0)
    assert np.mean(got == rng.permutation(labels)) < 0.7


@pytest.mark.parametrize("dt", [1.0, 4.0])
def test_depth_tracking_on_a_trip(dt):
    """A trip of 10 stands out and in, a connection per stand, no bit or hole
    depth in the log: the bit depth tracked from the block position (frozen
    while the string is in the slips) stays within 0.5 m of the truth on every
    row, and the hole depth stays the start's."""
    log, labels = rig_scenario.trip(dt)
    table = {k: v for k, v in log.items() if not k.startswith("true_")}
    out = dc.rig_states(table, initial_bit_depth_m=2400.0)
    err = np.abs(out["bit_depth_m"] - log["true_bit_depth_m"])
    assert err.max() < 0.5, f"max error {err.max():.3f} m"
    assert np.abs(out["hole_depth_m"] - 2400.0).max() < 0.1
    # the bit went up 280 m and back: tracking that ignored the slips would not
    assert log["true_bit_depth_m"].min() < 2400 - 279
    ignoring = 2400.0 - (log["block_position_m"] - log["block_position_m"][0])
    assert np.abs(ignoring - log["true_bit_depth_m"]).max() > 100
    # and the trip reads as such
    acc = np.mean(np.array(dc.RigState.names(out["rig_state"])) == labels)
    assert acc >= 0.9, f"{100 * acc:.1f} %"


def test_depth_tracking_while_drilling():
    """Drilling with connections and no depth channels: the hole depth tracked
    as the deepest bit depth on bottom ends within 0.5 m of the truth."""
    log, _ = rig_scenario.day(1.0)
    table = {k: v for k, v in log.items() if not k.startswith("true_")}
    out = dc.rig_states(table, initial_bit_depth_m=1500.0)
    assert abs(out["hole_depth_m"][-1] - log["true_hole_depth_m"][-1]) < 0.5
    assert np.abs(out["bit_depth_m"] - log["true_bit_depth_m"]).max() < 0.5


def test_single_noisy_sample_does_not_flip():
    """One sample of zero RPM inside steady drilling does not change the state
    (debounce_rows = 2); two do."""
    det = dc.RigState(block_weight_N=350e3)
    rows = []
    for i in range(40):
        rpm = 0.0 if i in (20, 30, 31) else 12.0
        rows.append([i, 30.0 - 0.01 * i, 800e3, rpm, 5e3, 0.04, 15e6, np.nan, np.nan])
    out = det.run(np.array(rows))
    names = dc.RigState.names(out["rig_state"])
    assert names[20] == "rotating_on_bottom"
    assert names[31] != "rotating_on_bottom"


def test_nan_rows_are_unknown_never_a_crash():
    """Rows of NaN, a NaN time, NaN channels in a live feed: unknown rows, and
    the state before them comes back."""
    det = dc.RigState(block_weight_N=350e3)
    for i in range(10):
        row = det.update(float(i), block_position=20.0 - 0.01 * i, hook_load=800e3, rpm=12.0, flow_in=0.04)
    assert dc.RigState.names([row["rig_state"]]) == ["rotating_on_bottom"]
    assert row["rig_state_code"] == 2
    nan_row = det.update(10.0)
    assert dc.RigState.names([nan_row["rig_state"]]) == ["unknown"] and nan_row["rig_state_code"] == 0
    t_nan = det.update(math.nan, block_position=20.0, hook_load=800e3, rpm=12.0, flow_in=0.04)
    assert t_nan["rig_state"] == 0
    back = det.update(12.0, block_position=19.88, hook_load=800e3, rpm=12.0, flow_in=0.04)
    assert dc.RigState.names([back["rig_state"]]) == ["rotating_on_bottom"]
    # a whole batch of NaN
    out = det.run(np.full((50, 10), np.nan))
    assert (out["rig_state"] == 0).all() and (out["rig_state_code"] == 0).all()


def test_time_backwards_is_refused_and_changes_nothing():
    det = dc.RigState()
    det.update(5.0, block_position=10.0, hook_load=800e3, rpm=10.0)
    rows = np.array([[6.0, 10.0, 800e3, 10.0], [4.0, 10.0, 800e3, 10.0]])
    with pytest.raises(dc.InvalidInputError, match=r"row 1 time 4 s is before the previous row's 6 s"):
        det.run(rows)
    with pytest.raises(dc.InvalidInputError, match=r"before the previous row's 5 s"):
        det.update(4.0)


@pytest.mark.parametrize("key,value,match", [
    ("rpm_on_rad_s", 60.0, r"rig.rpm_on_rad_s = 60 rad/s is beyond 10 rad/s: .*rpm"),
    ("flow_on_m3_s", 100.0, r"flow_on_m3_s = 100 m\^3/s is beyond .*L/min"),
    ("slips_margin_N", -1.0, r"slips_margin_N = -1 N is below"),
    ("debounce_rows", 1.5, r"whole number"),
    ("block_speed_m_s", math.inf, r"finite"),
])
def test_bad_settings_name_the_setting_and_the_mistake(key, value, match):
    with pytest.raises(dc.InvalidInputError, match=match):
        dc.RigState(**{key: value})


def test_unknown_setting():
    with pytest.raises(dc.InvalidInputError, match=r"rig setting 'rpm' is unknown \(settings: block_weight_N"):
        dc.RigState(rpm=5)


def test_settings_defaults_and_roundtrip():
    det = dc.RigState()
    assert math.isnan(det.get("block_weight_N"))
    assert det.get("slips_margin_N") == 80e3
    assert det.get("rpm_on_rad_s") == pytest.approx(5 * 2 * math.pi / 60)
    det.set("block_weight_N", 400e3)
    assert det.get("block_weight_N") == 400e3
    det.set("block_weight_N", math.nan)  # back to learned
    assert math.isnan(det.get("block_weight_N"))


def test_no_hook_load_and_no_block_position_says_what_is_needed():
    log, _ = rig_scenario.day(4.0)
    table = {"t_s": log["t_s"], "omega_td_rad_s": log["omega_td_rad_s"], "flow_in_m3_s": log["flow_in_m3_s"]}
    with pytest.raises(dc.InvalidInputError) as e:
        dc.rig_states(table)
    msg = str(e.value)
    assert "no hook load and no block position" in msg
    assert "in_slips" in msg and "tripping in/out" in msg and "--map" in msg


def test_no_hook_load_with_bit_depth_warns_about_connections():
    log, _ = rig_scenario.day(4.0)
    table = {"t_s": log["t_s"], "omega_td_rad_s": log["omega_td_rad_s"], "flow_in_m3_s": log["flow_in_m3_s"],
             "bit_depth_m": log["true_bit_depth_m"], "hole_depth_m": log["true_hole_depth_m"]}
    with pytest.warns(dc.DrillcppWarning, match="no hook load: connections"):
        out = dc.rig_states(table)
    assert not (out["rig_state"] == lib_state("IN_SLIPS")).any()


def test_block_position_without_hook_load_or_bit_depth_is_refused():
    log, _ = rig_scenario.day(4.0)
    table = {"t_s": log["t_s"], "omega_td_rad_s": log["omega_td_rad_s"], "block_position_m": log["block_position_m"]}
    with pytest.raises(dc.InvalidInputError, match="depth tracking from the block position needs the hook load"):
        dc.rig_states(table)


def lib_state(name: str) -> int:
    return getattr(dc.lib, f"DRILLCPP_RIG_STATE_{name}")


def test_learned_block_weight_matches_the_rig():
    """Without block_weight_N the empty block's hook load is learned from the
    first connection (the lowest hook load without rotation), within the noise."""
    log, labels = rig_scenario.day(1.0)
    table = {k: v for k, v in log.items() if not k.startswith("true_")}
    assert abs(rigstate.learn_block_weight(table) - rig_scenario.BLOCK_WEIGHT) < 20e3  # the whole log's
    out = dc.rig_states(table, learn=False)  # the core's own, live
    learned = out["block_weight_N"][np.isfinite(out["block_weight_N"])]
    assert abs(learned[-1] - rig_scenario.BLOCK_WEIGHT) < 20e3
    first_slips = np.argmax(labels == "in_slips")
    assert np.isnan(out["block_weight_N"][: first_slips]).all()


# ------------------------------------------------------------------ Volve ----

def _volve_table(path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", dc.DrillcppWarning)
        return rigstate.read_rig_log(path, CUT_MAP)


def test_volve_cut():
    """The shipped cut of the real Volve F-9 A log (two connections): every row
    classified, the rig's own bit and hole depths give on-bottom drilling
    where it logs on-bottom rotation, each connection is seen in the slips
    (hook load within a few tonnes of the empty block's 64 t), and depth
    tracking from the block position alone follows the logged bit depth
    within 0.5 m."""
    table = _volve_table(CUT)
    n = len(table["t_s"])
    assert 200 <= n <= 1000
    out = dc.rig_states(table)
    names = np.array(dc.RigState.names(out["rig_state"]))
    # each window starts off bottom with no bit speed yet (the first row, the row after the 1 h 10 min gap)
    gap = int(np.argmax(np.diff(table["t_s"]) > 60)) + 1
    assert gap == 220
    unknown = np.flatnonzero(names == "unknown")
    assert set(unknown) <= {0, gap}, unknown
    hl = table["hook_load_N"] / 9806.65
    rpm = table["omega_td_rad_s"] * 60 / (2 * math.pi)
    on = (table["hole_depth_m"] - table["bit_depth_m"] < 0.1) & (rpm > 50)
    agree = np.mean(names[on] == "rotating_on_bottom")
    assert agree > 0.95, f"{100 * agree:.1f} %"
    # connections: hook load at the empty block
    slips = names == "in_slips"
    # below the exit threshold (64 t + 1.5 x 8.2 t) but for the debounce row
    assert slips.any() and (hl[slips] < 80).all() and np.mean(hl[slips] < 72) > 0.9
    starts = np.flatnonzero(np.diff(slips.astype(int)) == 1)
    assert len(starts) == 2, f"{len(starts)} connections"
    assert np.mean(slips[hl < 68]) > 0.95
    # depth tracking from the block alone, starting from the logged bit depth, in each window
    # (the gap hides a connection: no tracking crosses it)
    for part in (slice(0, gap), slice(gap, n)):
        window = {k: v[part] for k, v in table.items() if k not in ("bit_depth_m", "hole_depth_m")}
        tracked = dc.rig_states(window, initial_bit_depth_m=float(table["bit_depth_m"][part][0]))
        err = np.abs(tracked["bit_depth_m"] - table["bit_depth_m"][part])
        assert err.max() < 0.5, f"max {err.max():.2f} m"
        assert np.ptp(table["bit_depth_m"][part]) > 1.5  # the bit moved: tracking had work to do


def test_volve_cut_cli(tmp_path):
    """drillcpp rigstate on the cut: no case needed; the output has the log's
    time, the state's name and WITS code and the depths."""
    out = tmp_path / "states.csv"
    r = subprocess.run([sys.executable, "-m", "drillcpp", "rigstate", CUT, "--map", CUT_MAP, "-o", str(out)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert "rotating_on_bottom" in r.stdout and "us per row" in r.stdout
    rows = list(csv.DictReader(open(out)))
    assert list(rows[0]) == ["t_s", "time", "rig_state", "rig_state_code", "bit_depth_m", "hole_depth_m",
                             "in_slips", "on_bottom"]
    assert rows[0]["time"].startswith("2009-07-0")
    assert {r["rig_state"] for r in rows} >= {"rotating_on_bottom", "in_slips"}
    assert all(r["rig_state_code"] == str(rigstate.WITS[r["rig_state"]]) for r in rows)


def test_cli_bad_log_one_line(tmp_path):
    """A log without hook load and block position: one line on stderr, exit 2."""
    p = tmp_path / "bad.csv"
    p.write_text("t_s,omega_td_rad_s,flow_in_m3_s\n0,10,0.04\n1,10,0.04\n")
    r = subprocess.run([sys.executable, "-m", "drillcpp", "rigstate", str(p), "-o", str(tmp_path / "o.csv")],
                       capture_output=True, text=True)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "no hook load and no block position" in lines[0], r.stderr
    r = subprocess.run([sys.executable, "-m", "drillcpp", "rigstate", CUT, "--map", CUT_MAP, "--set", "rpm_on=5",
                        "-o", str(tmp_path / "o.csv")], capture_output=True, text=True)
    assert r.returncode == 2 and "expected KEY=VALUE" in r.stderr


@pytest.mark.skipif(not os.path.exists(VOLVE), reason="the full Volve log lives in ../shared/data/real (absent)")
def test_volve_full_log():
    """The whole 14 h Volve F-9 A log (12,533 rows at 4 s): every row
    classified; rotating on bottom 72 +- 3 % of rows and rotating off bottom
    (still or reaming) 21 +- 3 %, the README's shares; well under 20 us a row."""
    table = _volve_table(VOLVE)
    n = len(table["t_s"])
    assert n == 12533
    det = dc.RigState()
    rows = np.full((n, len(rigstate.RIG_IN_COLUMNS)), np.nan)
    for j, name in enumerate(rigstate.RIG_IN_COLUMNS):
        if name in table:
            rows[:, j] = table[name]
    t0 = time.perf_counter()
    out = det.run(rows)
    per_row = (time.perf_counter() - t0) / n
    names = np.array(dc.RigState.names(out["rig_state"]))
    assert (names != "unknown").all()
    on = np.mean(names == "rotating_on_bottom")
    off = np.mean((names == "rotating_off_bottom") | (names == "reaming"))
    print(f"\nVolve F-9A: rotating on bottom {100 * on:.1f} %, rotating off bottom {100 * off:.1f} %, "
          f"in slips {100 * np.mean(names == 'in_slips'):.1f} %, {1e6 * per_row:.2f} us per row")
    assert abs(on - 0.72) < 0.03 and abs(off - 0.21) < 0.03
    assert per_row < 20e-6


def test_rig_channels_by_mnemonic_and_unit(tmp_path):
    """The rig-state channels by their WITS mnemonics with a units row, in SI;
    `drillcpp estimate`'s reader leaves them alone (a unitless SPP there is an
    unused column, not an error)."""
    p = tmp_path / "rig.csv"
    p.write_text("TIME,BPOS,HKLA,RPM,MFIA,MFOP,SPPA,SPM1,MFOA\n"
                 "s,ft,klbf,rpm,gpm,%,psi,spm,L/min\n"
                 "0,10,200,60,500,40,2000,90,1800\n"
                 "1,9.9,201,60,500,41,2001,90,1800\n")
    d = rigstate.read_rig_log(str(p))
    assert d["block_position_m"][0] == pytest.approx(3.048)
    assert d["hook_load_N"][0] == pytest.approx(200 * 4448.2216, rel=1e-6)
    assert d["flow_in_m3_s"][0] == pytest.approx(500 * 3.785411784e-3 / 60)
    assert d["flow_out_pct"][1] == 41
    assert d["standpipe_pressure_Pa"][0] == pytest.approx(2000 * 6894.757, rel=1e-6)
    assert d["pump_spm_1_s"][0] == pytest.approx(1.5)  # strokes, not revolutions: no 2 pi
    assert d["flow_out_m3_s"][0] == pytest.approx(0.03)
    from drillcpp import io
    q = tmp_path / "est.csv"
    q.write_text("t_s,omega_td_rad_s,tau_top_Nm,SPP\n0,1,1000,200\n0.01,1,1000,200\n")
    with pytest.warns(dc.DrillcppWarning, match="columns not used: SPP"):
        e = io.read_log(str(q), needs=io.ESTIMATE_NEEDS)
    assert "standpipe_pressure_Pa" not in e


def test_block_position_jump_on_bottom_is_not_drilling():
    """A 1 m jump of the block-position sensor while drilling (the Volve log has
    eleven in 14 h) is not a metre drilled: the tracked hole deepens no faster
    than max_rop_m_s (0.05 m/s), so it ends within 0.3 m of the truth; with the
    guard off (1 m/s) the jump goes into the depth."""
    rig = rig_scenario.Rig(4.0, seed=3)
    rig.block = rig_scenario.BLOCK_HIGH
    rig.drill(5.0, 60.0)
    rig.block -= 1.0  # the sensor jumps; the string does not move
    rig.drill(5.0, 60.0)
    log = rig.log()
    table = {k: v for k, v in log.items() if not k.startswith("true_")}
    guarded = dc.rig_states(table, initial_bit_depth_m=1500.0)
    assert abs(guarded["hole_depth_m"][-1] - log["true_hole_depth_m"][-1]) < 0.3
    loose = dc.rig_states(table, initial_bit_depth_m=1500.0, max_rop_m_s=1.0)
    assert loose["hole_depth_m"][-1] - log["true_hole_depth_m"][-1] > 0.8
    assert dc.RigState().get("max_rop_m_s") == 0.05


@pytest.mark.skipif(not os.path.exists(VOLVE), reason="the full Volve log lives in ../shared/data/real (absent)")
def test_volve_full_log_depth_tracking():
    """Depth tracked from the block position alone over the whole Volve log
    (14 h, 276 m drilled, six connections) against the rig's own bit depth:
    within 5 m at the end (measured 4.0 m: sensor jumps where the block and
    the rig's depth disagree), and the states agree with those from the
    logged depths on 99 % of rows."""
    table = _volve_table(VOLVE)
    logged = dc.rig_states(table)
    tracked = dc.rig_states({k: v for k, v in table.items() if k not in ("bit_depth_m", "hole_depth_m")},
                            initial_bit_depth_m=float(table["bit_depth_m"][0]))
    err = np.abs(tracked["bit_depth_m"] - table["bit_depth_m"])
    print(f"\nVolve F-9A tracked bit depth: max error {err.max():.2f} m, at the end {err[-1]:.2f} m")
    assert err.max() < 5.0
    assert np.mean(tracked["rig_state"] == logged["rig_state"]) > 0.99
