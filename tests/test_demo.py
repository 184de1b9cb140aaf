"""The main job (`drillcpp demo`): the paper's self-tuning run end to end, on
the coupled axial-torsional truth (cases/paper_1750m_coupled.toml) with the
torsional observer, as in the paper (docs/DEMO.md)."""
import json
import subprocess
import sys

import numpy as np
import pytest


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo")
    r = subprocess.run([sys.executable, "-m", "drillcpp", "demo", "--out", str(out)], capture_output=True, text=True,
                       timeout=600)
    assert r.returncode == 0, r.stderr
    return out, r.stdout


def test_outputs_written(demo):
    out, stdout = demo
    assert (out / "demo.png").read_bytes()[:4] == b"\x89PNG"
    header = (out / "demo_timeseries.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "t_s" and "mu_static" in header and "a2_Nm" in header and "v_bit_true_m_s" in header
    assert "mu_static" in stdout and "realtime factor" in stdout and "level_Nm" in stdout
    assert "coupled axial-torsional" in stdout and "the split is biased" in stdout  # the notes are printed


def test_estimates_against_truth(demo):
    out, _ = demo
    s = json.loads((out / "summary.json").read_text())
    for key in ("mu_static", "mu_kinetic", "a1_N", "a2_Nm", "level_Nm"):
        assert set(s[key]) == {"truth", "estimate"}
    rel = lambda k: abs(s[k]["estimate"] / s[k]["truth"] - 1)
    # Side friction is tuned off bottom, where the coupled truth rotates as the
    # torsional one (the block at rest): the tolerances of the torsional demo,
    # mu_k within 5 %, mu_s within 10 % (only the one start-up excites it).
    assert rel("mu_kinetic") < 0.05
    assert rel("mu_static") < 0.10
    # The bit law: its level a2 + a1 v/omega at the operating point is what the
    # data determine, within 3 % (-0.5 % at seed 1).
    assert rel("level_Nm") < 0.03
    # The split of a1 and a2 is not determined by these data (docs/DEMO.md: on the coupled
    # truth the torque hardly follows V/omega within a stick-slip cycle). What a user needs
    # is that each of a1, a2 is either right (within 25 %: looser than the level's 3 %, as a1
    # is a slope that the spread of V/omega over a cycle fixes less well than the mean) or
    # flagged by the demo's own output, which judges from the observer's flags and the
    # estimates' spread over the window, without the truth.
    verdict = s["bit_split"]
    assert set(verdict) >= {"trusted", "reason", "at_bound_fraction", "spread"}
    wrong = [k for k in ("a1_N", "a2_Nm") if rel(k) > 0.25]
    assert not wrong or not verdict["trusted"], (wrong, verdict)
    assert verdict["trusted"] == (verdict["at_bound_fraction"] == 0 and max(verdict["spread"].values()) < 0.1)
    # the table printed by the CLI says it too
    _, stdout = demo
    assert ("a1/a2 split" in stdout) and (("NOT trustworthy" in stdout) != verdict["trusted"])
    # the explanation the notes print rests on the truth's own torque-on-V/omega slope
    # being far below pi a^2 eps (7 % at seed 1): checked, so the printed reason is true
    assert s["mismatch"]["apparent_a1_fraction"] < 0.25
    # With that law the bit speed is tracked (4.5 % of the mean at seed 1).
    assert s["omega_bit_rms_error_rad_s"] < 0.1 * s["omega_bit_mean_rad_s"]
    assert s["realtime_factor"] > 10
    assert [p["phase"] for p in s["phases"]][:5] == ["idle", "off-bottom tuning", "axial motion",
                                                      "on-bottom settling", "on-bottom tuning"]


def test_split_verdict_can_say_either():
    """split_verdict (the demo's judgement of the a1/a2 split from the observer's output
    alone): settled estimates without a bound hit are trusted; a bound hit or a drifting
    a1 is not."""
    from drillcpp import EST_COLUMNS, Table
    from drillcpp.demo import split_verdict
    from drillcpp.observer import FLAGS
    est = Table(np.zeros((100, len(EST_COLUMNS))), EST_COLUMNS)
    est["a1_N"], est["a2_Nm"] = 2.2e6, 4600.0
    assert split_verdict(est)["trusted"]
    est["a1_N"] = np.linspace(2.0e6, 2.3e6, 100)  # 14 % drift over the window
    assert not split_verdict(est)["trusted"]
    est["a1_N"] = 2.2e6
    est["flags"][10] = FLAGS["at_bound"]
    v = split_verdict(est)
    assert not v["trusted"] and v["at_bound_fraction"] == 0.01 and "at_bound" in v["reason"]


def test_truth_is_the_coupled_model(demo):
    """The summary records the coupled truth and the torsional observer; the
    truth's bit moves axially on its own (not with the block), and the WOB the
    observer gets is the surface WOB from the hook load, not the bit's."""
    out, _ = demo
    s = json.loads((out / "summary.json").read_text())
    assert s["truth_model"]["axial"] is True and s["truth_model"]["bit_model"] == "depth-of-cut"
    assert s["truth_model"]["blades"] in (4, 5) and s["truth_model"]["cutting_ratio_zeta"] == 0.6
    assert s["observer_model"] == {"axial": False, "bit_model": "rate"}
    assert {"wob_N", "rop_m_s", "bit_depth_m", "hole_depth_m"} <= set(s["measured"])
    lines = (out / "demo_timeseries.csv").read_text().splitlines()
    header = lines[0].split(",")
    data = np.array([[float(x) for x in ln.split(",")] for ln in lines[1:]])
    t, v_bit, rop = (data[:, header.index(k)] for k in ("t_s", "v_bit_true_m_s", "rop_m_s"))
    late = t > t[-1] - 30.0
    assert np.mean(rop[late]) > 0.008  # drilling at 30 m/h
    assert np.max(np.abs(v_bit[late] - rop[late])) > 0.5 * np.mean(rop[late])
    assert abs(np.mean(v_bit[late]) / np.mean(rop[late]) - 1) < 0.1  # on average the bit keeps up with the block
    m = s["mismatch"]
    # surface WOB = bit WOB + the axial damping's drag on the moving string (k_a m V = 1.2 kN)
    assert 0.3e3 < m["wob_surface_mean_N"] - m["wob_bit_mean_N"] < 3e3


def test_demo_without_matplotlib(tmp_path):
    """`pip install drillcpp` without the plot extra: `drillcpp demo` prints the
    results and writes the CSV and JSON files, skips only the figures, and says so
    in one warning line (matplotlib made unimportable: sys.modules entry None)."""
    out = tmp_path / "demo"
    code = ("import sys; sys.modules['matplotlib'] = None; from drillcpp.cli import main; "
            f"sys.exit(main(['demo', '--out', {str(out)!r}, '--duration', '60']))")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    warnings = [ln for ln in r.stderr.splitlines() if ln.startswith("drillcpp: warning:")]
    assert len(warnings) == 1 and "matplotlib" in warnings[0] and "drillcpp[plot]" in warnings[0], r.stderr
    assert r.stderr.splitlines() == warnings  # nothing else on stderr (no traceback, no error line)
    assert "mu_static" in r.stdout and "level_Nm" in r.stdout  # the results are printed
    for name in ("demo_timeseries.csv", "map_pi.csv", "map_impedance.csv", "summary.json", "formation_log.csv"):
        assert (out / name).stat().st_size > 0, name
    header = (out / "demo_timeseries.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "t_s" and "a2_Nm" in header
    s = json.loads((out / "summary.json").read_text())
    assert set(s["mu_kinetic"]) == {"truth", "estimate"}
    assert not list(out.glob("*.png"))  # only the figures are skipped
