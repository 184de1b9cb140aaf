"""Truth and observer on the same grid (cases/paper_1750m.toml, 2.5 m cells,
13 internal steps per 0.01 s sample): the easy case must hold.

It used to collapse (a1 2.2e6 -> 0, a2 +30 %, bit RPM error larger than the bit
speed): the characteristic grid splits into two interleaved lattices that the
transport never mixes; in stick-slip drilling they drift into two different
strings, and a log sampled every odd number of steps alternates between them
(cpp/wave_solver.cpp, couple_sublattices; docs/NUMERICS.md "Sub-lattice coupling"). Noise-free data, default initial
estimates (side friction unknown), as `drillcpp simulate` | `drillcpp estimate`."""
from pathlib import Path

import numpy as np
import pytest

import drillcpp as dc

CASE = Path(__file__).parents[1] / "cases" / "paper_1750m.toml"


@pytest.fixture(scope="module")
def same_grid():
    case = dc.Case.load(str(CASE))
    truth = dc.simulate(case, 600.0)
    return case, truth


def log_of(truth, drop=()):
    data = {c: truth[:, i].copy() for i, c in enumerate(dc.COLUMNS)}
    for k in drop:
        data.pop(k)
    return data


def test_log_is_one_string(same_grid):
    # sample-to-sample chatter of the logged bit speed and surface torque
    # (two interleaved strings: 22 rad/s and 9.9 kN m before the fix)
    _, truth = same_grid
    late = truth[:, 0] > 60
    assert np.sqrt(np.mean(np.diff(truth[late, 4], 2) ** 2)) < 1.0
    assert np.sqrt(np.mean(np.diff(truth[late, 3], 2) ** 2)) < 1e3


@pytest.mark.parametrize("drop,rms_limit", [(("tau_motor_Nm",), 0.10),  # surface-torque mode
                                            ((), None)])                 # motor-torque mode (the CLI's pick)
def test_same_grid_bit_rock_parameters_hold(same_grid, drop, rms_limit):
    case, truth = same_grid
    a1, a2 = case.bit.coefficients()
    est = dc.estimate(case, log_of(truth, drop))
    t = est[:, 0]
    for T in (300.0, 600.0):
        row = est[int(round(T / 0.01)) - 1]
        assert row[7] == pytest.approx(a1, rel=0.10), f"a1 at {T} s"
        assert row[8] == pytest.approx(a2, rel=0.10), f"a2 at {T} s"
    if rms_limit is not None:
        late = t > 300
        rms = np.sqrt(np.mean((est[late, 2] - truth[late, 4]) ** 2))
        assert rms < rms_limit * np.mean(truth[late, 4])
