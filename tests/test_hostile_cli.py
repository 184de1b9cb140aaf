"""The CLI, checkpoints on disk, sweeps and the formation log under hostile
input (issue 22): each refused with one line and exit code 2, or flagged,
never a silently wrong answer, a hang or a traceback. Real processes, real
signals, a real Dask cluster on loopback; the real library throughout."""
import datetime as dt
import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import drillcpp as dc
from drillcpp import cli

ROOT = Path(__file__).resolve().parents[1]
CASE = str(ROOT / "cases" / "paper_1750m.toml")
SI_LOG = ROOT / "examples" / "data" / "paper_1750m_si.csv"


def one_error(capsys, rc, needle):
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert rc == 2, err
    assert len(lines) == 1 and lines[0].startswith("drillcpp: error:"), err
    assert needle in lines[0], lines[0]
    return lines[0]


def si_rows():
    """The paper log's rows (t_s first, 10 Hz, 900 rows) and its header."""
    lines = SI_LOG.read_text().splitlines()
    return lines[0].split(","), np.loadtxt(lines[1:], delimiter=",", ndmin=2)


def iso_log(path, rows, start, stamp=None):
    """rows (t_s first) written with ISO 8601 stamps from start (a datetime) instead of t_s."""
    names, _ = si_rows()
    with open(path, "w") as f:
        f.write(",".join(["TIME"] + names[1:]) + "\n")
        t0 = rows[0, 0]
        for r in rows:
            s = stamp if stamp is not None else \
                (start + dt.timedelta(microseconds=round((r[0] - t0) * 1e6))).isoformat(timespec="milliseconds")
            f.write(s + "," + ",".join(f"{v:.17g}" for v in r[1:]) + "\n")


def est_rows(path):
    return np.genfromtxt(path, delimiter=",", names=True)


# ---- item 2: --state resumed on the next log file keeps the absolute time origin ----
def test_state_resumed_on_the_next_iso_file_continues_the_clock(tmp_path, capsys):
    _, rows = si_rows()
    t0 = dt.datetime(2025, 3, 14, 8, 0, 0, 100000)
    iso_log(tmp_path / "all.csv", rows, t0)
    iso_log(tmp_path / "a.csv", rows[:300], t0)                                   # 08:00:00.1 .. 08:00:30.0
    iso_log(tmp_path / "b.csv", rows[300:], t0 + dt.timedelta(seconds=30.0))      # 08:00:30.1 .. 08:01:30.0
    state = str(tmp_path / "obs.state")
    assert cli.main(["estimate", CASE, "--data", str(tmp_path / "all.csv"), "-o", str(tmp_path / "all_est.csv")]) == 0
    assert cli.main(["estimate", CASE, "--data", str(tmp_path / "a.csv"), "-o", str(tmp_path / "a_est.csv"),
                     "--state", state]) == 0
    assert cli.main(["estimate", CASE, "--data", str(tmp_path / "b.csv"), "-o", str(tmp_path / "b_est.csv"),
                     "--state", state]) == 0
    out = capsys.readouterr().out
    assert "wrote 600 estimates" in out and "t_s = 0 at 2025-03-14T08:00:00.100Z" in out.splitlines()[-1]
    whole, b = est_rows(tmp_path / "all_est.csv"), est_rows(tmp_path / "b_est.csv")
    assert len(b) == 600                                    # no row skipped
    assert np.array_equal(b, whole[300:])                   # each fed at its time: the uninterrupted run's rows


def test_state_refuses_a_log_whose_clock_it_cannot_relate(tmp_path, capsys):
    _, rows = si_rows()
    iso_log(tmp_path / "a.csv", rows[:300], dt.datetime(2025, 3, 14, 8, 0, 0))
    state = str(tmp_path / "obs.state")
    assert cli.main(["estimate", CASE, "--data", str(tmp_path / "a.csv"), "-o", str(tmp_path / "a.csv.out"),
                     "--state", state]) == 0
    capsys.readouterr()
    # the next file in elapsed seconds: its t_s = 0 is no known time
    one_error(capsys, cli.main(["estimate", CASE, "--data", str(SI_LOG), "-o", str(tmp_path / "b.csv"),
                                "--state", state]), "absolute")
    assert not (tmp_path / "b.csv").exists()
    # a state without its time record (an older drillcpp, or copied alone) and an ISO log
    os.remove(state + ".json")
    one_error(capsys, cli.main(["estimate", CASE, "--data", str(tmp_path / "a.csv"), "-o", str(tmp_path / "c.csv"),
                                "--state", state]), state + ".json")
