"""Metrics of the paper-like drilling scenario (cases/paper_1750m.toml), shared
by the regression test and the script that writes its reference file:
    python tests/paper_scenario.py > tests/data/paper_1750m_regression.json"""
import json
from pathlib import Path

import numpy as np

import drillcpp as dc

CASE_FILE = Path(__file__).parents[1] / "cases" / "paper_1750m.toml"


def period(t, w, level, hysteresis):
    """Mean spacing of upward crossings of `level` with a Schmitt trigger: a crossing counts only
    once w has fallen below level - hysteresis since the last one and rises above level +
    hysteresis (tests/reference_lumped.py cycle_period). A bare crossing count with a minimum gap
    (the old measurement) also counted the grid-scale Coulomb chatter at the down-going side of
    some cycles and reported 2.58 s for the 3.44 s off-bottom oscillation."""
    from reference_lumped import schmitt_ups
    ups = schmitt_ups(t, w, level, hysteresis)
    return float(np.mean(np.diff(ups))) if len(ups) > 2 else float("nan")


def scenario_metrics(out):
    t, w_b, tau_top, tau_b, on = out[:, 0], out[:, 4], out[:, 3], out[:, 5], out[:, 8]
    off = (t > 10) & (t < 30)
    late = t > 90
    rpm = w_b / dc.RPM
    return {
        "tag_time_s": float(t[np.argmax(on == 1)]),
        "off_bottom_period_s": period(t[off], rpm[off], 65.0, 10.0),
        "on_bottom_period_s": period(t[late], rpm[late], 150.0, 10.0),
        "off_bottom_bit_rpm_range": float(np.ptp(rpm[off])),
        "on_bottom_bit_rpm_max": float(rpm[late].max()),
        "on_bottom_mean_tob_Nm": float(tau_b[late].mean()),
        "on_bottom_mean_surface_torque_Nm": float(tau_top[late].mean()),
        "off_bottom_mean_surface_torque_Nm": float(tau_top[off].mean()),
        "final_ssi": float(out[-1, 10]),
    }


def run():
    return scenario_metrics(dc.simulate(dc.Case.load(str(CASE_FILE))))


if __name__ == "__main__":
    print(json.dumps(run(), indent=2))
