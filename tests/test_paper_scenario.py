"""The paper-like scenario: off bottom 30 s at 65 RPM, then the block moves,
the bit tags bottom and ROP ramps up. Physics checks plus a regression guard
(tests/data/paper_1750m_regression.json, written by tests/paper_scenario.py)."""
import json
from pathlib import Path

import pytest

from paper_scenario import run

REF = json.loads((Path(__file__).parent / "data" / "paper_1750m_regression.json").read_text())
# Stated tolerances: event times to one sample, periods 3%, means 2%, extremes 5%.
TOL = {"tag_time_s": ("abs", 0.011), "off_bottom_period_s": ("rel", 0.03), "on_bottom_period_s": ("rel", 0.03),
       "off_bottom_bit_rpm_range": ("rel", 0.05), "on_bottom_bit_rpm_max": ("rel", 0.05),
       "on_bottom_mean_tob_Nm": ("rel", 0.02), "on_bottom_mean_surface_torque_Nm": ("rel", 0.02),
       "off_bottom_mean_surface_torque_Nm": ("rel", 0.02), "final_ssi": ("rel", 0.05)}


@pytest.fixture(scope="module")
def metrics():
    return run()


def test_behaviour_changes_after_tagging(metrics):
    # tags when the block has moved 1 cm after starting at 30 s (ramp to 10 m/h in 1 s)
    assert 33.0 < metrics["tag_time_s"] < 35.0
    # the paper's Fig. 3: amplitude and period of bit RPM and torque change on bottom
    # (on bottom 4.33 s against 3.44 s off bottom; the old "1.5 x" rested on the
    # crossing-count artefact of 2.58 s off bottom, see paper_scenario.period)
    assert metrics["on_bottom_period_s"] > 1.2 * metrics["off_bottom_period_s"]
    assert metrics["on_bottom_bit_rpm_max"] > 1.5 * metrics["off_bottom_bit_rpm_range"]
    assert metrics["on_bottom_mean_surface_torque_Nm"] > metrics["off_bottom_mean_surface_torque_Nm"] + 0.5 * \
        metrics["on_bottom_mean_tob_Nm"]


@pytest.mark.parametrize("key", sorted(TOL))
def test_regression(metrics, key):
    kind, tol = TOL[key]
    if kind == "abs":
        assert metrics[key] == pytest.approx(REF[key], abs=tol)
    else:
        assert metrics[key] == pytest.approx(REF[key], rel=tol)
