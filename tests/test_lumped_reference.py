"""drillcpp against an independent lumped-parameter model (tests/reference_lumped.py) on the
off-bottom start-up of cases/paper_1750m.toml (65 RPM, mu_s/mu_k 0.42/0.29, bit kept off bottom).

The start-up breaks the string free at about 6 s and leaves a slowly decaying torsional
oscillation of the bit between about 10 and 120 RPM with period 3.44 s (lumped model: 3.441 s
for N = 50 ... 400 elements and dt down to 1/5 of the spring limit). The off-bottom "period"
of 2.58 s in the old regression file counted upward crossings of 65 RPM, and the grid-scale
friction chatter adds a spurious crossing at the down-going zero half a cycle later in some
cycles: it was never a different oscillation.

Tolerances (stated): period 1 % (the reference spread is 0.1 %); start-up peak surface torque
(0.25 s average) 5 % and bit RPM range over 10-30 s (0.25 s average) 15 %: the amplitude is only
loosely pinned. Coulomb chatter makes it vary between reference resolutions (N 50-400, dt: peak
13.04-13.36 kN m, range 100-113 RPM) and the smooth-regularised Radau integration of the same model
(`simulate`, N = 50) gives 13.4-13.7 kN m and 117-124 RPM.
"""
from pathlib import Path

import numpy as np
import pytest

import drillcpp as dc

rl = pytest.importorskip("reference_lumped")

CASE = Path(__file__).parents[1] / "cases" / "paper_1750m.toml"
T_END = 60.0


def smooth(x, n=25):  # 0.25 s at 0.01 s samples
    return np.convolve(x, np.ones(n) / n, mode="same")


def metrics(t, w_bit, tau_top):
    w = smooth(w_bit / dc.RPM)
    tq = smooth(tau_top)
    m = (t > 10) & (t < T_END - 1)
    period, _ = rl.cycle_period(t[m], w[m], 0.0, 5.0)
    early = (t > 10) & (t < 30)
    return {"period_s": period, "peak_torque_Nm": tq[t < 12].max(), "rpm_range": np.ptp(w[early])}


@pytest.fixture(scope="module")
def case():
    c = rl.off_bottom_case(dc.Case.load(str(CASE)))
    c.numerics.cell_size_m = 0.5  # fine profile for the reference's F_N
    return c


@pytest.fixture(scope="module")
def reference(case):
    s = rl.build(case, 200)
    r = rl.simulate_stepper(s, T_END, courant=0.5)
    return metrics(r["t"], r["omega_bit"], r["tau_elem0"])


def test_reference_is_the_model(case, reference):
    s = rl.build(case, 200)
    with dc.Simulator(case) as sim:  # same side-friction capacity as drillcpp's static analysis
        assert s.mu_s * s.fc.sum() == pytest.approx(sim.info("breakoff_torque"), rel=2e-3)
    assert reference["period_s"] == pytest.approx(3.441, rel=0.005)


@pytest.mark.parametrize("cell", [2.5, 1.0])
def test_off_bottom_oscillation_matches_lumped_reference(case, reference, cell):
    c = case.copy()
    c.numerics.cell_size_m = cell
    out = dc.simulate(c, T_END)
    got = metrics(out[:, 0], out[:, 4], out[:, 3])
    assert got["period_s"] == pytest.approx(reference["period_s"], rel=0.01)
    assert got["peak_torque_Nm"] == pytest.approx(reference["peak_torque_Nm"], rel=0.05)
    assert got["rpm_range"] == pytest.approx(reference["rpm_range"], rel=0.15)
