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
    return period, tau[t > 15].max()


def test_stick_slip_period_and_peak_torque_converge():
    cells = (250, 500, 1000, 2000, 4000)
    res = np.array([metrics(n) for n in cells])
    periods, peaks = res[:, 0], res[:, 1]
    # stick-slip is present with a period near the 2018 paper's Well B (about 10 s)
    assert 8.0 < periods[-1] < 12.0
    # every resolution from 250 cells up is within 1% of the finest grid: the
    # solution has settled (measured spread: 0.5% in period, 0.6% in peak torque)
    assert np.max(np.abs(periods / periods[-1] - 1)) < 0.01
    assert np.max(np.abs(peaks / peaks[-1] - 1)) < 0.01
