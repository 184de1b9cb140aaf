"""The checks shared by the atheris harnesses (fuzz_case.py, fuzz_log.py) and
the corpus replay test (tests/test_fuzz_corpus.py).

The contract: any input either loads or raises drillcpp.DrillcppError
(CaseError is a subclass). Any other exception escapes and is a finding."""
from __future__ import annotations

import math
import os
import tempfile
import warnings

import numpy as np

import drillcpp as dc
from drillcpp.estimate import read_log

_DIR = tempfile.mkdtemp(prefix="drillcpp-fuzz-")
MAX_CELLS = 200        # cells of the simulator a loaded case is fed to
MAX_NODE_STEPS = 2e5   # nodes x internal steps of the brief run


def _write(name: str, data: bytes) -> str:
    path = os.path.join(_DIR, name)
    with open(path, "wb") as f:
        f.write(data)
    return path


def _grid_ok(case: dc.Case) -> bool:
    """Skips cases whose grid would be slow (tiny sections force fine cells)."""
    travel = []
    for s in case.sections:
        try:
            t = s.length_m / math.sqrt(s.shear_modulus_Pa / s.density_kg_m3)
        except (ZeroDivisionError, ValueError, TypeError, OverflowError):
            return True  # invalid: the library refuses it cheaply
        if not (t > 0 and math.isfinite(t)):
            return True
        travel.append(t)
    return not travel or sum(travel) / min(travel) <= MAX_CELLS


def run_case_briefly(case: dc.Case) -> None:
    """A loaded case through the simulator and the observer, bounded."""
    case.numerics.cells = min(case.numerics.cells or MAX_CELLS, MAX_CELLS)
    case.numerics.cell_size_m = None
    case.observer.cells = min(case.observer.cells or 0, MAX_CELLS)
    if not _grid_ok(case):
        return
    try:
        with dc.Simulator(case) as sim:
            cost = sim.info("steps_per_sample") * sim.nodes
            n = int(min(20, MAX_NODE_STEPS // max(cost, 1)))
            out = sim.run(n)
            finite = [0, 1, 2, 3, 4, 5, 6, 7, 9, 12]
            assert np.isfinite(out[:, finite]).all(), "OK simulator rows with non-finite values"
            for name in ("x", "omega", "tau", "md"):
                sim.profile(name)
    except dc.DrillcppError as e:
        assert str(e), "DrillcppError without a message"
    try:
        with dc.Observer(case) as obs:
            meas = np.zeros((5, 8))
            meas[:, 0] = np.arange(5) * 0.01
            meas[:, 3:] = np.nan
            obs.run(meas)
    except dc.DrillcppError as e:
        assert str(e), "DrillcppError without a message"


def check_case_bytes(data: bytes, run: bool = True) -> None:
    path = _write("case.toml", data)
    try:
        case = dc.Case.load(path)
    except dc.DrillcppError as e:
        assert str(e), "CaseError without a message"
        return
    if run:
        run_case_briefly(case)


def check_log_bytes(data: bytes) -> None:
    path = _write("log.csv", data)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # numpy warns about empty files; not a failure
        try:
            log = read_log(path)
        except dc.DrillcppError as e:
            assert str(e), "DrillcppError without a message"
            return
    assert "t_s" in log
    n = {len(v) for v in log.values()}
    assert len(n) == 1, "columns of different lengths"
