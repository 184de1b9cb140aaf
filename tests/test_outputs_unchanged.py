"""Outputs unchanged (the guard issue 20's refactor asks for, written before
it): every shipped case's simulator rows and the observer's estimates on
them equal tests/data/shipped_outputs.npz (tests/make_output_reference.py,
30 s, every 25th row) to 1e-12 of each column's scale. The kernels give the
same bits on every instruction set (tests/cpp/test_kernels.cpp), so this
holds on any x86-64 machine with the default build."""
from pathlib import Path

import numpy as np
import pytest

import drillcpp as dc

from make_output_reference import LOG_CASES, ROOT, rows, simulated_cases

REF = np.load(ROOT / "tests" / "data" / "shipped_outputs.npz")
CASES = simulated_cases()


def test_every_shipped_case_has_a_reference():
    """Every shipped case has one, but the log cases a simulator refuses (and they do refuse)."""
    assert {k.split("__")[0] for k in REF.files} == {f.stem for f in CASES}
    for stem in LOG_CASES:
        with pytest.raises(dc.InvalidInputError, match="bit"):
            dc.Simulator(dc.Case.load(str(ROOT / "cases" / f"{stem}.toml")))


#: Estimate columns added since the reference was written, the one named difference
#: (ABI 1.9, docs/OBSERVER.md "The split from operating points"): the reference's
#: 18 columns must be unchanged, and in a 30 s run no fit holds (no two levels
#: of V/omega), so the intervals are NaN and `split` is a status other than 0.
ADDED_EST = ["a1_N_lo", "a1_N_hi", "a2_Nm_lo", "a2_Nm_hi", "split"]


@pytest.mark.parametrize("case", CASES, ids=[f.stem for f in CASES])
def test_outputs_equal_the_reference(case):
    sim, est = rows(case)
    assert list(dc.EST_COLUMNS[-len(ADDED_EST):]) == ADDED_EST
    added, est = est[:, -len(ADDED_EST):], est[:, :-len(ADDED_EST)]
    assert np.all(np.isnan(added[:, :4])) and np.all(np.isin(added[:, 4], [1, 2, 3, 5])), case.stem
    for name, got in (("sim", sim), ("est", est)):
        want = REF[f"{case.stem}__{name}"]
        assert got.shape == want.shape
        assert np.array_equal(np.isnan(got), np.isnan(want)), (case.stem, name)  # NaN where NaN (not given)
        g, w = np.nan_to_num(got, nan=0.0), np.nan_to_num(want, nan=0.0)
        scale = np.abs(w).max(axis=0) + 1e-300
        err = (np.abs(g - w) / scale).max(axis=0)
        assert np.all(err <= 1e-12), (case.stem, name, float(err.max()))
