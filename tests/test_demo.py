"""The main job (`drillcpp demo`): the paper's self-tuning run end to end."""
import json
import subprocess
import sys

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
    assert header[0] == "t_s" and "mu_static" in header and "a2_Nm" in header
    assert "mu_static" in stdout and "realtime factor" in stdout


def test_estimates_against_truth(demo):
    out, _ = demo
    s = json.loads((out / "summary.json").read_text())
    for key in ("mu_static", "mu_kinetic", "a1_N", "a2_Nm"):
        assert set(s[key]) == {"truth", "estimate"}
    rel = lambda k: abs(s[k]["estimate"] / s[k]["truth"] - 1)
    # Tolerances: mu_k and the bit-rock parameters within 5%; mu_s within 10%,
    # because only the one start-up excites it (the string does not stick off
    # bottom at 65 RPM; over noise seeds it lands 0.5-5.5% from the truth).
    assert rel("mu_kinetic") < 0.05
    assert rel("a1_N") < 0.05 and rel("a2_Nm") < 0.05
    assert rel("mu_static") < 0.10
    assert s["omega_bit_rms_error_rad_s"] < 0.1 * s["omega_bit_mean_rad_s"]
    assert s["realtime_factor"] > 10
    assert [p["phase"] for p in s["phases"]][:5] == ["idle", "off-bottom tuning", "axial motion",
                                                      "on-bottom settling", "on-bottom tuning"]
