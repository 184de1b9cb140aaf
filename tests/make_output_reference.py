#!/usr/bin/env python3
"""Writes tests/data/shipped_outputs.npz: the simulator's and the observer's
rows on every shipped case (30 s, every 25th row), the reference that
tests/test_outputs_unchanged.py compares to 1e-12. Written before the
refactor of issue 20 ("outputs unchanged"); regenerate only for a change
meant to alter outputs, and say which in the commit."""
from pathlib import Path

import numpy as np

import drillcpp as dc

ROOT = Path(__file__).resolve().parents[1]
DURATION, EVERY = 30.0, 25


def rows(case_path: Path) -> tuple[np.ndarray, np.ndarray]:
    case = dc.Case.load(str(case_path))
    out = np.asarray(dc.simulate(case, DURATION))
    c = dc.COLUMNS.index
    meas = np.column_stack([out[:, c("t_s")], out[:, c("omega_td_rad_s")], out[:, c("tau_top_Nm")],
                            out[:, c("rop_m_s")], out[:, c("bit_depth_m")], out[:, c("hole_depth_m")],
                            out[:, c("wob_N")]])
    with dc.Observer(case) as obs:
        est = np.asarray(obs.run(np.ascontiguousarray(meas)))
    return out[::EVERY].copy(), est[::EVERY].copy()


#: Shipped cases a simulator refuses by design (a log's case: the bit size
#: alone, no bit law), so they have no simulator output to keep.
LOG_CASES = {"volve_f9a"}


def simulated_cases() -> list[Path]:
    """The shipped cases with a simulator output (all but LOG_CASES)."""
    return [f for f in sorted((ROOT / "cases").glob("*.toml")) if f.stem not in LOG_CASES]


def main() -> None:
    arrays = {}
    for f in simulated_cases():
        sim, est = rows(f)
        arrays[f"{f.stem}__sim"], arrays[f"{f.stem}__est"] = sim, est
    np.savez_compressed(ROOT / "tests" / "data" / "shipped_outputs.npz", **arrays)


if __name__ == "__main__":
    main()
