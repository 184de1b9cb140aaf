"""Random cases through the whole stack: each either raises DrillcppError with a
message or runs with finite outputs. A crash would take pytest down; a hang
would hit the timeout of the run below (short runs only)."""
import math

import numpy as np
import pytest

import drillcpp as dc
from conftest import well_b_case

SPECIAL = [math.nan, math.inf, -math.inf, -1.0, 0.0, 1e-12, 1e12, 1e300]


def fields(case):
    out = []
    for i, s in enumerate(case.sections):
        for f in ("length_m", "od_m", "id_m", "shear_modulus_Pa", "density_kg_m3", "contact_radius_m",
                  "polar_moment_m4", "area_m2"):
            out.append((s, f))
    for table in (case.friction, case.top_drive, case.numerics, case.bit, case.drilling, case.observer):
        for f, v in vars(table).items():
            if isinstance(v, float) or (v is None and f.endswith(("_m", "_s", "_N", "_Nm", "_Pa"))):
                out.append((table, f))
    return out


@pytest.mark.parametrize("seed", range(int(__import__("os").environ.get("FUZZ_CASES", 120))))
def test_random_case_errors_or_runs(seed):
    rng = np.random.default_rng(seed)
    case = well_b_case(cells=int(rng.integers(20, 400)))
    case.drilling = dc.Drilling(rop_m_h=[[0.0, 0.0], [0.2, 20.0]], wob_kN=50.0, bit_depth_m=2500.0,
                                hole_depth_m=2500.01)
    case.bit = dc.Bit(a1_N=2e6, a2_Nm=4e3)
    targets = fields(case)
    for _ in range(int(rng.integers(1, 4))):
        obj, f = targets[int(rng.integers(len(targets)))]
        old = getattr(obj, f)
        choice = rng.random()
        if choice < 0.5:
            new = SPECIAL[int(rng.integers(len(SPECIAL)))]
        else:
            new = (old if isinstance(old, float) else 1.0) * float(10 ** rng.uniform(-3, 3))
        if f == "cells":
            new = int(min(max(new, -5), 3000)) if math.isfinite(new) else 0
        setattr(obj, f, new)
    if case.numerics.cells is not None and case.numerics.cell_size_m is not None:
        case.numerics.cell_size_m = None if rng.random() < 0.5 else case.numerics.cell_size_m
    try:
        with dc.Simulator(case) as sim:
            if sim.info("nodes") > 200000:
                return  # a valid but large grid: not what this test is about
            out = sim.run(20)
        with dc.Observer(case) as obs:
            meas = np.full((20, 8), np.nan)
            meas[:, 0], meas[:, 1], meas[:, 2], meas[:, 3] = out[:, 0], out[:, 1], out[:, 2], out[:, 6]
            est = obs.run(meas)
    except dc.DrillcppError as e:
        assert str(e), "an error must carry a message"
        return
    assert np.all(np.isfinite(out[:, :11][:, [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]]))
    assert np.all(np.isfinite(est[:, :9]))
