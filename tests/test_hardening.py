"""Hardening: every reproduction of the hardening issue ends in a clear error
or a correct run, through the real library (cffi) and Python.

Physics checks where a run must be correct: estimates are invariant under a
shift of the measured clock (the model's clock is anchored at the first
sample), a held-speed open loop stays bounded by the speed it holds, a refused
sample leaves the observer exactly as if it had never been sent."""
import importlib.metadata
import math
import re
from pathlib import Path

import numpy as np
import pytest

import drillcpp as dc
from conftest import well_b_case

lib, ffi = dc.lib, dc.ffi
ROOT = Path(__file__).parents[1]
RPM = 2 * math.pi / 60


@pytest.fixture(scope="module")
def truth():
    """Well B start-up to 60 RPM off bottom (stick-slip), 20 s at 100 Hz."""
    case = well_b_case(cells=400, mu_static=0.42, mu_kinetic=0.29)
    case.top_drive.setpoint_rpm = [[0.0, 0.0], [3.0, 60.0]]
    return case, dc.simulate(case, 20.0)


def meas_of(sim, torque="tau_top_Nm"):
    m = np.full((len(sim), 8), np.nan)
    m[:, 0] = sim[:, dc.COLUMNS.index("t_s")]
    m[:, 1] = sim[:, dc.COLUMNS.index("omega_td_rad_s")]
    m[:, 2] = sim[:, dc.COLUMNS.index(torque)]
    return m


def observer(case, mu=(0.3, 0.2), **kw):
    o = case.copy()
    o.numerics.cells = 300
    o.observer = dc.ObserverSettings(input="surface-torque", mu_static=mu[0], mu_kinetic=mu[1], **kw)
    return dc.Observer(o)


def est_col(name):
    return dc.EST_COLUMNS.index(name)


# ---- the observer's clock ----

@pytest.mark.parametrize("shift", [-0.5, -1e5, 1.7e9])
def test_estimates_do_not_depend_on_where_the_clock_starts(truth, shift):
    """A log whose clock starts below zero used to corrupt the heap (negative
    ring index); epoch-like clocks used to be refused. The estimates must be
    those of the unshifted log (exactly for exactly representable shifts)."""
    case, sim = truth
    m = meas_of(sim)
    with observer(case) as o:
        ref = o.run(m)
    m2 = m.copy()
    m2[:, 0] += shift
    with observer(case) as o:
        est = o.run(m2)
    assert np.array_equal(est[:, 0], m2[:, 0])
    cols = [est_col(c) for c in ("omega_bit_rad_s", "tau_bit_Nm", "mu_static", "mu_kinetic")]
    # rounding of t + shift perturbs the sample intervals by < 1e-7 s at 1.7e9
    tol = 0.0 if shift in (-0.5,) else 1e-3
    scale = np.abs(ref[:, cols]).max(axis=0)
    assert np.all(np.abs(est[:, cols] - ref[:, cols]) <= tol * scale + 1e-12)


def test_far_future_sample_is_refused_and_leaves_the_observer_untouched(truth):
    """One timestamp 1e4 s ahead used to cost seconds of work and then refuse
    every good sample as 'goes backwards'."""
    case, sim = truth
    m = meas_of(sim)[:600]
    with observer(case) as o:
        ref = o.run(m)
    with observer(case) as o:
        a = o.run(m[:300])
        bad = m[300].copy()
        bad[0] += 1e4
        with pytest.raises(dc.DrillcppError, match=r"t_s = .* jumps .* observer.max_gap_s"):
            o.run(bad[None, :])
        b = o.run(m[300:])
    assert np.array_equal(np.vstack([a, b]), ref, equal_nan=True)


def test_batch_with_a_bad_time_changes_nothing(truth):
    """drillcpp_obs_run checks every row's time before processing any."""
    case, sim = truth
    m = meas_of(sim)[:400]
    with observer(case) as o:
        ref = o.run(m)
    for k, bad_t in [(250, np.nan), (250, m[249, 0] - 1.0), (250, m[249, 0] + 5000.0)]:
        with observer(case) as o:
            batch = m.copy()
            batch[k, 0] = bad_t
            with pytest.raises(dc.DrillcppError, match=rf"measurements\[{k}\]\.t_s"):
                o.run(batch)
            assert np.array_equal(o.run(m), ref, equal_nan=True)  # as if the bad batch had never been sent


def test_long_gap_is_a_dropout_with_bounded_work_and_reported_health(truth):
    """A 600 s hole in the clock: the model is not integrated over the whole
    hole (bounded work), the row says it was re-initialised (lost), then the
    estimate is degraded during the recovery hold and ok afterwards (with the
    true friction, so that the model error after the hold is small)."""
    case, sim = truth
    m = meas_of(sim)
    m[1000:, 0] += 600.0
    with observer(case, mu=(0.42, 0.29)) as o:
        est = o.run(m)
    h = est[:, est_col("health")]
    assert np.all(h[:999] <= 1)
    assert h[1000] == 2  # lost: the clock jumped
    assert np.all(h[1001:1050] == 1)  # degraded while the state re-converges
    assert h[-1] == 0
    assert np.all(np.isfinite(est[:, :15]))


def test_nan_dropout_open_loop_stays_bounded(truth):
    """A 60 s NaN dropout used to spin the open-loop model up to 650 rad/s. The
    open loop holds the last measured top-drive speed: the model's top speed
    equals it and the bit cannot run away."""
    case, sim = truth
    m = meas_of(sim)
    held = m[899, 1]
    drop = np.full((6000, 8), np.nan)
    drop[:, 0] = m[899, 0] + 0.01 * np.arange(1, 6001)
    with observer(case) as o:
        o.run(m[:900])
        est = o.run(drop)
    top = est[:, est_col("omega_td_est_rad_s")]
    assert np.max(np.abs(top - held)) < 0.02 * held + 1e-3
    # torsional stick-slip under a held top speed peaks at a few times it (650 rad/s before the fix)
    assert np.max(np.abs(est[:, est_col("omega_bit_rad_s")])) < 4 * held
    assert np.all(est[:, est_col("valid")] == 0) and np.all(est[:, est_col("health")] == 1)


# ---- caller-sized rows, through the C ABI ----

def _c_case(case):
    return case.build_handle()


def test_rows_are_written_only_up_to_the_callers_column_count(truth):
    case, sim = truth
    h = _c_case(observer(case).case)
    p = ffi.new("drillcpp_obs **")
    assert lib.drillcpp_obs_create(h, p) == lib.DRILLCPP_OK
    o = ffi.gc(p[0], lib.drillcpp_obs_destroy)
    n = 50
    m = np.ascontiguousarray(meas_of(sim)[:n, :3])  # t, speed, torque only: the rest "not provided"
    for cols in (5, lib.DRILLCPP_EST_COLUMNS, 20):
        buf = np.full(n * cols + 1, -7.0)
        st = lib.drillcpp_obs_run(o, n, ffi.cast("double *", ffi.from_buffer(m)), 3,
                                  ffi.cast("double *", ffi.from_buffer(buf)), cols)
        assert st == lib.DRILLCPP_OK, ffi.string(lib.drillcpp_obs_errmsg(o)).decode()
        assert buf[-1] == -7.0  # nothing written past n * cols
        rows = buf[:-1].reshape(n, cols)
        assert np.all(np.isfinite(rows[:, :min(cols, 9)]))
        if cols > lib.DRILLCPP_EST_COLUMNS:
            assert np.all(np.isnan(rows[:, lib.DRILLCPP_EST_COLUMNS:]))
        lib.drillcpp_obs_reset(o)
    st = lib.drillcpp_obs_run(o, n, ffi.cast("double *", ffi.from_buffer(m)), 2,
                              ffi.cast("double *", ffi.from_buffer(buf)), 5)
    assert st == lib.DRILLCPP_ERR_INVALID and "meas_cols" in ffi.string(lib.drillcpp_obs_errmsg(o)).decode()


def test_sim_inputs_fewer_columns_take_the_schedules(truth):
    """in_cols = 1 (the command only): ROP and WOB come from the schedules; the
    run equals the schedule run when the command equals the schedule's."""
    case, _ = truth
    c2 = case.copy()  # a constant set point: a held per-sample command equals the schedule exactly
    c2.top_drive.setpoint_rpm = [[0.0, 30.0]]
    c2.drilling.rop_m_h = [[0.0, 0.0], [1.0, 20.0]]
    with dc.Simulator(c2) as s:
        ref = s.run(300)
    with dc.Simulator(c2) as s:
        got = s.run(300, inputs=np.full((300, 1), 30 * RPM))
    assert np.array_equal(got, ref, equal_nan=True)
    assert ref[-1, dc.COLUMNS.index("rop_m_s")] == pytest.approx(20 / 3600)  # from the schedule


def test_python_out_arrays_are_checked_before_c_sees_them(truth):
    case, sim = truth
    m = meas_of(sim)[:10]
    with observer(case) as o:
        for bad in (np.empty((10, 1)), np.empty((10, 16), dtype=np.float32), np.empty((16, 10)).T,
                    np.empty((9, 16)), [[0.0] * 16] * 10):
            with pytest.raises(dc.DrillcppError, match="out must be"):
                o.run(m, out=bad)
    with dc.Simulator(case) as s:
        with pytest.raises(dc.DrillcppError, match="out must be"):
            s.run(10, out=np.empty((10, 1)))


# ---- numeric failure, status messages, version ----

def test_non_finite_state_is_err_numeric_then_refused_until_reset(truth):
    case, sim = truth
    m = meas_of(sim)[:20]
    with observer(case) as o:
        huge = np.full(o.nodes, 1e308)
        o.set_state(huge, huge)
        with pytest.raises(dc.DrillcppError, match="non-finite") as e:
            out = np.zeros((20, len(dc.EST_COLUMNS)))
            o.run(m, out=out)
        assert e.value.status == lib.DRILLCPP_ERR_NUMERIC
        assert np.all(np.isnan(out[0]))  # the failing row and later rows are NaN
        with pytest.raises(dc.DrillcppError, match="reset") as e:
            o.run(m)
        assert e.value.status == lib.DRILLCPP_ERR_STATE
        o.reset()
        assert np.all(np.isfinite(o.run(m)[:, :9]))


def test_every_failing_status_has_a_message():
    p = ffi.new("drillcpp_case **")
    assert lib.drillcpp_case_create(p) == lib.DRILLCPP_OK
    h = ffi.gc(p[0], lib.drillcpp_case_destroy)
    v = ffi.new("double *")

    def msg():
        return ffi.string(lib.drillcpp_case_errmsg(h)).decode()

    assert lib.drillcpp_case_get(h, 999, v) == lib.DRILLCPP_ERR_INVALID and "999" in msg()
    assert lib.drillcpp_case_get(h, lib.DRILLCPP_P_MU_STATIC, ffi.NULL) == lib.DRILLCPP_ERR_NULL and msg()
    assert lib.drillcpp_case_set_section(h, 0, lib.DRILLCPP_SEC_LENGTH, 10.0) == lib.DRILLCPP_ERR_INVALID
    assert "section index 0" in msg()
    idx = ffi.new("size_t *")
    assert lib.drillcpp_case_add_section(h, b"dp", idx) == lib.DRILLCPP_OK and idx[0] == 0
    assert lib.drillcpp_case_set_section(h, 0, 77, 1.0) == lib.DRILLCPP_ERR_INVALID and "77" in msg()
    assert lib.drillcpp_case_set_section(h, 0, lib.DRILLCPP_SEC_LENGTH, -3.0) == lib.DRILLCPP_ERR_INVALID
    assert "section[0] (dp).length_m" in msg()
    assert lib.drillcpp_case_set_section(h, 0, lib.DRILLCPP_SEC_OD, math.inf) == lib.DRILLCPP_ERR_INVALID
    assert "od_m" in msg()
    assert lib.drillcpp_case_set_schedule(h, 9, 0, ffi.NULL, ffi.NULL) == lib.DRILLCPP_ERR_INVALID
    assert "schedule id 9" in msg()
    s = ffi.new("drillcpp_sim **")
    assert lib.drillcpp_sim_create(h, s) == lib.DRILLCPP_ERR_INVALID and "section[0]" in msg()
    for st in range(7):
        assert ffi.string(lib.drillcpp_status_string(st)).decode() not in ("", "unknown status")
    assert ffi.string(lib.drillcpp_sim_errmsg(ffi.NULL)).decode() == "simulator handle is NULL"


def test_sim_info_and_profile_unknown_ids_have_messages(truth):
    case, _ = truth
    with dc.Simulator(case) as s:
        v = ffi.new("double *")
        assert lib.drillcpp_sim_info(s._h, 99, v) == lib.DRILLCPP_ERR_INVALID
        assert "info id" in ffi.string(lib.drillcpp_sim_errmsg(s._h)).decode()
        with pytest.raises(dc.DrillcppError, match="n must equal"):
            s._call("profile", lib.DRILLCPP_PROF_X, ffi.new("double[3]"), 3)


def test_huge_steps_per_sample_is_refused_not_overflowed():
    """sample_s = 3600 with 1e6 cells used to overflow the int steps per sample
    (UB; t = 0 forever). sample_s is now at most 60 s; 60 s at 1e6 cells is
    still 6.6e7 steps per sample, beyond the 1e7 cap."""
    case = well_b_case(cells=1_000_000)
    case.numerics.sample_s = 60.0
    with pytest.raises(dc.DrillcppError, match="internal steps per output sample"):
        dc.Simulator(case)


def test_abi_compatibility_rule():
    major, minor = lib.DRILLCPP_ABI_MAJOR, lib.DRILLCPP_ABI_MINOR
    assert lib.drillcpp_abi_compatible(major, minor) == 1
    assert lib.drillcpp_abi_compatible(major, 0) == 1
    assert lib.drillcpp_abi_compatible(major, minor + 1) == 0
    assert lib.drillcpp_abi_compatible(major + 1, 0) == 0
    assert lib.drillcpp_abi_compatible(major - 1, minor) == 0


def test_one_version_source():
    """meson.build's version feeds the header macros, the library, the wheel metadata."""
    m = re.search(r"version: '(\d+)\.(\d+)\.(\d+)'", (ROOT / "meson.build").read_text())
    want = ".".join(m.groups())
    assert dc.__version__ == want
    assert importlib.metadata.version("drillcpp") == want
    major, minor, patch = map(int, m.groups())
    assert (lib.DRILLCPP_VERSION_MAJOR, lib.DRILLCPP_VERSION_MINOR, lib.DRILLCPP_VERSION_PATCH) == (major, minor, patch)
    assert lib.drillcpp_version_number() == major * 10000 + minor * 100 + patch
    assert "version" not in re.sub(r"dynamic.*", "", (ROOT / "pyproject.toml").read_text().split("[project]")[1]
                                   .split("\n[")[0]).replace("requires-python", "")


def test_grid_warnings_reach_python_and_the_cli(tmp_path):
    """A sample interval much shorter than the requested step makes the grid
    finer than asked: the C warning reaches Python as a DrillcppWarning and the
    CLI as one stderr line."""
    case = well_b_case(cells=100)
    case.numerics.sample_s = 1e-4
    with pytest.warns(dc.DrillcppWarning, match="finer"):
        dc.Simulator(case).close()
    import subprocess
    import sys
    path = tmp_path / "c.toml"
    case.numerics.duration_s = 0.01
    case.save(str(path))
    r = subprocess.run([sys.executable, "-m", "drillcpp", "simulate", str(path), "-o", str(tmp_path / "o.csv")],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert r.stderr.startswith("drillcpp: warning: simulator:") and "finer" in r.stderr


def test_dropout_gap_is_bounded_so_one_update_stays_bounded(truth):
    case, _ = truth
    o = case.copy()
    o.observer = dc.ObserverSettings(dropout_gap_s=3000.0)
    with pytest.raises(dc.DrillcppError, match=r"\[observer\] dropout_gap_s = 3000 s is beyond 60 s: .* a gap, not a sample interval"):
        dc.Observer(o)


def test_survey_file_that_is_a_device_is_refused(tmp_path):
    d = well_b_case(cells=50).to_dict()
    d["survey"] = {"file": "/dev/zero"}
    with pytest.raises(dc.CaseError, match="not a regular file"):
        dc.Case.from_dict(d)


def test_default_input_mode_is_the_robust_one():
    """Motor-torque mode differentiates a noisy speed (1 % noise put mu_s 26 %
    high in the issue's run): the default, in C and in Python, is surface torque."""
    p = ffi.new("drillcpp_case **")
    assert lib.drillcpp_case_create(p) == lib.DRILLCPP_OK
    h = ffi.gc(p[0], lib.drillcpp_case_destroy)
    v = ffi.new("double *")
    assert lib.drillcpp_case_get(h, lib.DRILLCPP_P_OBS_INPUT, v) == lib.DRILLCPP_OK and v[0] == 1.0
    assert dc.ObserverSettings().input == "surface-torque"
