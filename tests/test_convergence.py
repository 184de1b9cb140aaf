"""Grid convergence of the Well B stick-slip start-up: period and peak torque
settle as the cells are refined."""
import numpy as np

import drillcpp as dc

CASE = dc.Case.load(str(__import__("pathlib").Path(__file__).parents[1] / "cases" / "well_b.toml"))


def metrics(cells):
    case = CASE.copy()
    case.numerics.cells = cells
    out = dc.simulate(case, 60.0)
    t, w_bit, tau = out[:, 0], out[:, 4], out[:, 3]
    # bit speed averaged over 1 s (the Coulomb switching chatters at the grid scale)
    smooth = np.convolve(w_bit, np.ones(100) / 100, mode="same")
    moving = smooth > 6.0  # main slip phases (the bit peaks near 120 RPM = 12.6 rad/s)
    starts = t[1:][moving[1:] & ~moving[:-1]]  # slip onsets
    starts = starts[starts > 15]
    starts = starts[np.concatenate([[True], np.diff(starts) > 3.0])]  # one per cycle
    period = np.mean(np.diff(starts))
    late = t > 15
    chatter = np.sqrt(np.mean(np.diff(tau[late], 2) ** 2))  # sample-to-sample, N m
    return period, tau[late].max(), chatter


def test_stick_slip_period_and_peak_torque_converge():
    cells = (250, 500, 1000, 2000, 4000)
    res = np.array([metrics(n) for n in cells])
    periods, peaks, chatter = res[:, 0], res[:, 1], res[:, 2]
    # stick-slip is present with a period near the 2018 paper's Well B (about 10 s)
    assert 8.0 < periods[-1] < 12.0
    # every resolution from 500 cells up is within 1% of the finest grid, 250
    # cells (10 m) within 1.5%: the solution has settled (measured spread: 0.4%
    # in period, 0.5% in peak torque from 500 cells, -1.1% peak torque at 250).
    # Before the sub-lattice coupling (docs/NUMERICS.md) 250 cells came within
    # 1% only because its surface torque chattered between the two sub-lattices
    # (4.5 kN m sample to sample; its 0.25 s mean peak was 8% low).
    assert np.max(np.abs(periods / periods[-1] - 1)) < 0.01
    assert np.max(np.abs(peaks[1:] / peaks[-1] - 1)) < 0.01
    assert abs(peaks[0] / peaks[-1] - 1) < 0.015
    # one string, not two: the Coulomb chatter of the surface torque is the
    # same at every resolution (0.51-0.53 kN m; 4.5 and 1.1 kN m at 250 and
    # 2000 cells without the coupling)
    assert np.all(chatter < 1.2 * chatter[-1])
