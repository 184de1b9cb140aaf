"""Checkpoint and restore of the observer (issue 12 item 3): continuing from a
checkpoint gives outputs bit-identical to the uninterrupted run; a checkpoint
of another case, version or a damaged buffer is refused and changes nothing."""
import struct
from pathlib import Path

import numpy as np
import pytest

import drillcpp as dc
from drillcpp import ffi, lib

CASES = Path(__file__).resolve().parents[1] / "cases"


@pytest.fixture(scope="module")
def scenario():
    """The paper case (coarse grid): off bottom, tagging, drilling; the log has
    dropouts, a spike and a gap, so the restored state covers every branch."""
    case = dc.Case.load(str(CASES / "paper_1750m.toml"))
    case.numerics.cell_size_m = 10.0
    case.numerics.sample_s = 0.02
    truth = dc.simulate(case, 70.0)
    c = dc.COLUMNS.index
    meas = np.column_stack([truth[:, c("t_s")], truth[:, c("omega_td_rad_s")], truth[:, c("tau_top_Nm")],
                            truth[:, c("rop_m_s")], truth[:, c("bit_depth_m")], truth[:, c("hole_depth_m")],
                            truth[:, c("wob_N")]])
    meas[500:520, 1:3] = np.nan            # a dropout
    meas[900:902, 2] *= 40                 # spikes (two in a row)
    meas[2600, 1] *= 30
    meas = np.delete(meas, range(1500, 1600), axis=0)  # a 2 s gap
    return case, np.ascontiguousarray(meas)


@pytest.mark.parametrize("join", [False, True], ids=["from rest", "joined while drilling"])
def test_restart_from_a_checkpoint_is_bit_identical(scenario, join):
    case, meas = scenario
    if join:  # the warm start's pending bit level and the spike statistics are live early on
        meas = np.ascontiguousarray(meas[2200:])
        meas[150, 2] *= 40
    with dc.Observer(case) as obs:
        whole = np.asarray(obs.run(meas)).copy()
        events, phases, final = obs.events(), obs.phase_log(), obs.save()
    assert (whole[:, dc.EST_COLUMNS.index("on_bottom")] == 1).any()  # it reached on-bottom tuning
    # restarts all along the run (every 0.5 s of log early on, every 2.3 s
    # later, in the dropout, after the spikes and the gap), so state that
    # matters only now and then is hit
    ks = {1, 510, 905, 1550, 2400, *range(7, len(meas), 113), *range(3, 600, 25),
          *((148, 149, 151) if join else (897, 899, 901, 2497, 2499))}  # just before, between, after spikes
    for k in sorted(k for k in ks if k < len(meas)):
        with dc.Observer(case) as first:
            head = np.asarray(first.run(meas[:k])).copy()
            state = first.save()
        with dc.Observer(case) as second:   # a new process would build it the same way
            second.load(state)
            tail = np.asarray(second.run(meas[k:])).copy()
            assert second.events() == events and second.phase_log() == phases
            assert second.save() == final  # the whole state, not only what the outputs show
        assert np.array_equal(np.vstack([head, tail]), whole, equal_nan=True), k


def test_checkpoint_of_another_case_is_refused_and_changes_nothing(scenario):
    case, meas = scenario
    with dc.Observer(case) as a:
        a.run(meas[:300])
        state = a.save()
    other = case.copy()
    other.observer.adapt_time_mu_s = 4.0
    with dc.Observer(other) as b:
        before = b.save()
        with pytest.raises(dc.DrillcppError, match="another case or other observer settings"):
            b.load(state)
        assert b.save() == before


@pytest.mark.parametrize("damage,needle", [
    (lambda s: s[:-8], "truncated or padded"),
    (lambda s: s + b"\0" * 8, "truncated or padded"),
    (lambda s: b"NOTACKPT" + s[8:], "not a drillcpp checkpoint"),
    (lambda s: s[:3], "not a drillcpp checkpoint"),
    (lambda s: s[:12] + struct.pack("<I", 9) + s[16:], r"written by drillcpp ABI 9\."),  # abi_major
    (lambda s: s[:8] + struct.pack("<I", 7) + s[12:], "format 7 from another build"),
    (lambda s: s[:8] + struct.pack("<I", 3) + s[12:], r"format 3 \(drillcpp 1\.7\.1 to 1\.9\.0.*reads format 4.*afresh"),
    (lambda s: s[:8] + struct.pack("<I", 2) + s[12:], r"format 2 \(drillcpp 1\.6\.0 to 1\.7\.0.*reads format 4.*afresh"),
    (lambda s: s[:8] + struct.pack("<I", 1) + s[12:], r"format 1 \(drillcpp 1\.5 or older.*reads format 4"),
])
def test_damaged_or_foreign_checkpoints_are_refused(scenario, damage, needle):
    case, meas = scenario
    with dc.Observer(case) as a:
        a.run(meas[:200])
        state = a.save()
        after = np.asarray(a.run(meas[200:210])).copy()
    with dc.Observer(case) as b:
        b.run(meas[:200])
        with pytest.raises(dc.DrillcppError, match=needle):
            b.load(damage(state))
        assert np.array_equal(np.asarray(b.run(meas[200:210])), after, equal_nan=True)  # unchanged


def test_save_size_query_and_short_buffer_from_c(scenario):
    case, meas = scenario
    with dc.Observer(case) as a:
        a.run(meas[:50])
        n = ffi.new("size_t *")
        assert lib.drillcpp_obs_save(a._h, ffi.NULL, 0, n) == lib.DRILLCPP_OK and n[0] > 1000
        buf = ffi.new("unsigned char[]", n[0])
        assert lib.drillcpp_obs_save(a._h, buf, n[0] - 1, n) == lib.DRILLCPP_ERR_INVALID
        assert "query the size" in ffi.string(lib.drillcpp_obs_errmsg(a._h)).decode()
        assert lib.drillcpp_obs_save(a._h, buf, n[0], n) == lib.DRILLCPP_OK
        assert lib.drillcpp_obs_load(a._h, ffi.NULL, 0) == lib.DRILLCPP_ERR_NULL


def test_cli_state_file_continues_a_restarted_estimate_bit_identically(tmp_path):
    """drillcpp estimate --state: a first process sees the first half of the log,
    a second (restarted) one the whole grown log; its rows equal the tail of
    one uninterrupted run, at the CSV's precision, byte for byte."""
    import subprocess
    import sys
    root = Path(__file__).resolve().parents[1]
    log = (root / "examples" / "data" / "paper_1750m_si.csv").read_text().splitlines(True)
    case = str(root / "cases" / "paper_1750m.toml")
    half, full = tmp_path / "half.csv", tmp_path / "full.csv"
    half.write_text("".join(log[:451]))
    full.write_text("".join(log))
    state = tmp_path / "obs.state"

    def est(data, out, *extra):
        r = subprocess.run([sys.executable, "-m", "drillcpp", "estimate", case, "--data", str(data), "-o", str(out),
                            *extra], capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, r.stderr
        return (tmp_path / out).read_text().splitlines()

    whole = est(full, tmp_path / "whole.csv")
    first = est(half, tmp_path / "a.csv", "--state", str(state))
    second = est(full, tmp_path / "b.csv", "--state", str(state))
    assert state.exists() and not (tmp_path / "obs.state.part").exists()
    assert first[1:] + second[1:] == whole[1:] and len(first) == 451
    again = subprocess.run([sys.executable, "-m", "drillcpp", "estimate", case, "--data", str(full), "-o",
                            str(tmp_path / "c.csv"), "--state", str(state)], capture_output=True, text=True)
    assert again.returncode == 0 and "no new rows" in again.stdout
    state.write_bytes(b"garbage")
    bad = subprocess.run([sys.executable, "-m", "drillcpp", "estimate", case, "--data", str(full), "-o",
                          str(tmp_path / "d.csv"), "--state", str(state)], capture_output=True, text=True)
    assert bad.returncode == 2 and bad.stderr.count("\n") == 1 and "not a drillcpp checkpoint" in bad.stderr


def test_one_bit_flip_at_each_of_1000_spread_offsets_is_refused(scenario):
    """Issue 22 item 1: a checkpoint resumes exactly or is refused. Format 2
    carries a checksum over all of it (FNV-1a: a changed byte always changes
    the sum), so each of 1000 single-bit flips spread over header and payload
    is refused, and the refusals leave the observer as it was (its next rows
    equal those of an observer that never saw them, bit for bit)."""
    case, meas = scenario
    with dc.Observer(case) as a:
        a.run(meas[:1000])
        state = a.save()
        after = np.asarray(a.run(meas[1000:1100])).copy()
    n = len(state)
    offsets = np.unique(np.linspace(0, n - 1, 1000).astype(int))
    refused = 0
    with dc.Observer(case) as b:
        b.load(state)
        for k, at in enumerate(offsets):
            bad = bytearray(state)
            bad[at] ^= 1 << (k % 8)
            with pytest.raises(dc.DrillcppError):
                b.load(bytes(bad))
            refused += 1
        assert np.array_equal(np.asarray(b.run(meas[1000:1100])), after, equal_nan=True)
    assert refused == len(offsets) >= 990


def test_cli_refuses_a_corrupted_state_file_in_one_line(tmp_path):
    """A state file with one flipped bit in its payload (before format 2, a flip
    in ring_pos_ made `drillcpp estimate --state` die with SIGSEGV): exit 2 and
    one line naming the state file and the checksum."""
    import subprocess
    import sys
    root = Path(__file__).resolve().parents[1]
    case = str(root / "cases" / "paper_1750m.toml")
    log = root / "examples" / "data" / "paper_1750m_si.csv"
    state = tmp_path / "obs.state"
    first = subprocess.run([sys.executable, "-m", "drillcpp", "estimate", case, "--data", str(log), "-o",
                            str(tmp_path / "a.csv"), "--state", str(state)], capture_output=True, text=True, timeout=300)
    assert first.returncode == 0, first.stderr
    data = bytearray(state.read_bytes())
    for at in (len(data) // 3, len(data) - 200):  # inside the string's state, and among the counters at the end
        bad = bytearray(data)
        bad[at] ^= 0x10
        state.write_bytes(bytes(bad))
        r = subprocess.run([sys.executable, "-m", "drillcpp", "estimate", case, "--data", str(log), "-o",
                            str(tmp_path / "b.csv"), "--state", str(state)], capture_output=True, text=True,
                           timeout=300)
        assert r.returncode == 2, (r.returncode, r.stderr)
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and "checksum" in lines[0] and str(state) in lines[0], r.stderr
