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


from test_cli_errors import one_error  # noqa: E402  (one line on stderr, exit 2, naming the needle)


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


def same_rows(a, b):
    """Two est_rows equal column by column, NaN equal to NaN (the interval columns are NaN until a fit holds)."""
    return a.dtype.names == b.dtype.names and len(a) == len(b) and all(
        np.array_equal(a[k], b[k], equal_nan=True) for k in a.dtype.names)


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
    assert same_rows(b, whole[300:])                        # each fed at its time: the uninterrupted run's rows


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


# ---- item 4: --follow --state writes the checkpoint when stopped, and every N rows ----
def _wait_lines(path, n, p, timeout=180.0):
    end = time.time() + timeout
    while time.time() < end:
        if path.exists() and len(path.read_text().splitlines()) >= n:
            return
        if p.poll() is not None:
            raise AssertionError(f"exited {p.returncode}: {p.stderr.read()}")
        time.sleep(0.1)
    raise AssertionError(f"fewer than {n} lines in {path} after {timeout} s")


@pytest.mark.parametrize("sig,rc,word", [(signal.SIGINT, 130, "interrupted"), (signal.SIGTERM, 143, "terminated")])
def test_follow_state_is_saved_when_stopped_and_every_n_rows(tmp_path, sig, rc, word):
    lines = SI_LOG.read_text().splitlines(True)
    log, out, state = tmp_path / "live.csv", tmp_path / "live_est.csv", tmp_path / "obs.state"
    log.write_text("".join(lines[:101]))                     # the header and 10 s
    p = subprocess.Popen([sys.executable, "-m", "drillcpp", "estimate", CASE, "--data", str(log), "--follow",
                          "-o", str(out), "--state", str(state), "--state-every", "40"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        _wait_lines(out, 101, p)
        assert state.exists()                               # written at rows 40 and 80, while running
        with open(log, "a") as f:
            f.write("".join(lines[101:131]))
        _wait_lines(out, 131, p)
        time.sleep(0.3)
        p.send_signal(sig)
        assert p.wait(timeout=60) == rc
    finally:
        if p.poll() is None:
            p.kill()
    assert p.stderr.read().strip().splitlines() == [f"drillcpp: {word}"]
    assert not list(tmp_path.glob("*.part"))
    live = est_rows(out)
    assert len(live) == 130
    # A restart continues from the state saved at the stop: its rows are the uninterrupted run's.
    log.write_text("".join(lines[:301]))
    again = tmp_path / "again.csv"
    r = subprocess.run([sys.executable, "-m", "drillcpp", "estimate", CASE, "--data", str(log), "-o", str(again),
                        "--state", str(state)], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    whole = tmp_path / "whole.csv"
    r = subprocess.run([sys.executable, "-m", "drillcpp", "estimate", CASE, "--data", str(log), "-o", str(whole)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert same_rows(est_rows(again), est_rows(whole)[130:])
    assert same_rows(live, est_rows(whole)[:130])


def test_state_every_needs_follow_and_state(tmp_path, capsys):
    one_error(capsys, cli.main(["estimate", CASE, "--data", str(SI_LOG), "-o", str(tmp_path / "e.csv"),
                                "--state", str(tmp_path / "s"), "--state-every", "10"]), "--state-every needs --follow")


# ---- item 5: a clock that stops advancing ----
def test_clock_that_never_advances_is_refused(tmp_path, capsys):
    _, rows = si_rows()
    iso_log(tmp_path / "date.csv", rows, None, stamp="2025-03-14")   # a date without its time of day
    line = one_error(capsys, cli.main(["estimate", CASE, "--data", str(tmp_path / "date.csv"),
                                       "-o", str(tmp_path / "e.csv")]), "never advances")
    assert "900 rows" in line and "2025-03-14T00:00:00.000Z" in line
    assert not (tmp_path / "e.csv").exists()
    with pytest.raises(dc.InvalidInputError, match="never advances"):
        dc.estimate(dc.Case.load(CASE), {"t_s": np.zeros(50), "omega_td_rad_s": np.ones(50),
                                         "tau_top_Nm": np.full(50, 1000.0)})


def test_clock_that_freezes_mid_log_is_flagged_and_warned(tmp_path, capsys):
    _, rows = si_rows()
    rows = rows.copy()
    rows[300:600, 0] = rows[299, 0]                   # lines 302..601 repeat line 301's time
    iso_log(tmp_path / "frozen.csv", rows, dt.datetime(2025, 3, 14, 8, 0, 0))
    assert cli.main(["estimate", CASE, "--data", str(tmp_path / "frozen.csv"), "-o", str(tmp_path / "e.csv")]) == 0
    warned = [w for w in capsys.readouterr().err.splitlines() if "stops advancing" in w]
    assert len(warned) == 1, warned
    assert "line 302" in warned[0] and "300 row(s)" in warned[0] and "line 601" in warned[0]
    assert "2025-03-14T08:00:29.900Z" in warned[0]
    est = est_rows(tmp_path / "e.csv")
    stalled = (est["flags"].astype(np.int64) & dc.FLAGS["clock_stalled"]) != 0
    assert np.flatnonzero(stalled).tolist() == list(range(300, 600))
    assert np.all(est["health"][300:600] >= 1)
    assert "clock_stalled" in dc.flag_names(est["flags"][300])


# ---- item 9: replay of well.csv and well.las in one folder ----
def test_replay_logs_that_differ_only_in_extension_write_two_files(tmp_path, capsys):
    logs = tmp_path / "logs"
    logs.mkdir()
    (logs / "well.csv").write_text(SI_LOG.read_text())
    (logs / "well.las").write_text((ROOT / "examples" / "data" / "paper_1750m.las").read_text())
    assert cli.main(["replay", CASE, str(logs), "-o", str(tmp_path / "est"), "--workers", "2"]) == 0
    out = capsys.readouterr().out
    assert "well_csv_est.csv" in out and "well_las_est.csv" in out
    assert sorted(p.name for p in (tmp_path / "est").iterdir()) == ["well_csv_est.csv", "well_las_est.csv"]
    from drillcpp import sweeps
    assert sweeps.replay_names(["a/x.csv", "a/y.csv"]) == ["x_est.csv", "y_est.csv"]
    with pytest.raises(dc.InvalidInputError, match="rename one"):
        sweeps.replay_names(["a/w.csv", "a/w.CSV"])


def test_part_files_of_one_output_path_are_unique(tmp_path):
    from drillcpp._stream import CsvWriter
    a, b = CsvWriter(str(tmp_path / "o.csv"), ["x"]), CsvWriter(str(tmp_path / "o.csv"), ["x"])
    assert a.tmp != b.tmp
    a.abort()
    b.abort()


# ---- item 10: hangs and runaway memory ----
def test_state_that_is_a_fifo_is_refused_not_waited_on(tmp_path):
    fifo = tmp_path / "obs.state"
    os.mkfifo(fifo)
    r = subprocess.run([sys.executable, "-m", "drillcpp", "estimate", CASE, "--data", str(SI_LOG), "-o",
                        str(tmp_path / "e.csv"), "--state", str(fifo)], capture_output=True, text=True, timeout=120)
    assert r.returncode == 2 and r.stderr.strip().splitlines() == [r.stderr.strip()]
    assert "a FIFO, not a regular file" in r.stderr and str(fifo) in r.stderr


@pytest.fixture
def silent_server():
    """A TCP server on loopback that accepts connections and never answers."""
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    s.listen(8)
    held, stop = [], threading.Event()

    def accept():
        s.settimeout(0.2)
        while not stop.is_set():
            try:
                held.append(s.accept()[0])
            except OSError:
                pass
    t = threading.Thread(target=accept, daemon=True)
    t.start()
    yield f"tcp://127.0.0.1:{s.getsockname()[1]}"
    stop.set()
    t.join()
    for c in held:
        c.close()
    s.close()


def test_scheduler_that_never_answers_is_refused_in_bounded_time(tmp_path, silent_server):
    pytest.importorskip("distributed")
    t0 = time.time()
    r = subprocess.run([sys.executable, "-m", "drillcpp", "map", CASE, "--rpm", "60", "--rop", "5", "--no-plot",
                        "-o", str(tmp_path / "m"), "--scheduler", silent_server],
                       capture_output=True, text=True, timeout=120)
    assert time.time() - t0 < 60
    assert r.returncode == 2, r.stderr
    assert r.stderr.strip().splitlines() == [r.stderr.strip()] and "did not answer in 10 s" in r.stderr


def test_scheduler_without_workers_times_out_with_a_message(tmp_path, capsys):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=0, processes=True, host="127.0.0.1", dashboard_address=None) as cl:
        rc = cli.main(["map", CASE, "--rpm", "60", "--rop", "5", "--no-plot", "-o", str(tmp_path / "m"),
                       "--scheduler", cl.scheduler_address, "--task-timeout", "3"])
    one_error(capsys, rc, "no task finished in 3 s")


@pytest.mark.parametrize("rpm,needle", [("0:1000:0.001", "--rpm '0:1000:0.001' has 1e+06 values"),
                                        ("0:1e12:1", "--rpm '0:1e12:1' has 1e+12 values"),
                                        ("0:inf:10", "finite numbers"), ("nan", "finite numbers"),
                                        ("0:1e308:1e-308", "values, more than")])
def test_map_ranges_are_bounded_and_finite(tmp_path, capsys, rpm, needle):
    t0 = time.time()
    rc = cli.main(["map", CASE, "--rpm", rpm, "--rop", "5", "--no-plot", "-o", str(tmp_path / "m")])
    one_error(capsys, rc, needle)
    assert time.time() - t0 < 10
    one_error(capsys, cli.main(["map", CASE, "--rpm", "0:9999:1", "--rop", "0:50:1", "--no-plot",
                                "-o", str(tmp_path / "m")]), "points, more than the 100000")


# ---- item 11: the formation log ----
def test_formation_log_on_the_estimates_path_is_refused(tmp_path, capsys):
    est = tmp_path / "est.csv"
    one_error(capsys, cli.main(["estimate", CASE, "--data", str(SI_LOG), "-o", str(est), "--formation-log",
                                str(est)]), "--formation-log")
    one_error(capsys, cli.main(["estimate", CASE, "--data", str(SI_LOG), "-o", str(SI_LOG)]), "same file as --data")
    assert not est.exists()


def test_formation_log_drops_non_physical_depths_with_one_warning(tmp_path, capsys):
    names, rows = si_rows()
    rows = rows.copy()
    rows[[400, 700], names.index("bit_depth_m")] = 1e30
    log = tmp_path / "log.csv"
    np.savetxt(log, rows, delimiter=",", header=",".join(names), comments="", fmt="%.17g")
    flog = tmp_path / "flog.csv"
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # numpy's "invalid value encountered in cast"
        rc = cli.main(["estimate", CASE, "--data", str(log), "-o", str(tmp_path / "e.csv"),
                       "--formation-log", str(flog)])
    err = capsys.readouterr().err
    assert rc == 0, err
    assert "RuntimeWarning" not in err and "invalid value" not in err
    assert sum("2 row(s) with a bit depth outside [0, 100000] m" in w and "1e+30" in w for w in err.splitlines()) == 1
    depth = np.atleast_1d(est_rows(flog)["depth_m"])
    assert len(depth) and np.all((depth > 1700) & (depth < 1800))


def test_formation_log_with_no_bin_says_so(tmp_path, capsys):
    lines = SI_LOG.read_text().splitlines(True)
    log = tmp_path / "off.csv"
    log.write_text("".join(lines[:201]))       # the first 20 s: off bottom
    assert cli.main(["estimate", CASE, "--data", str(log), "-o", str(tmp_path / "e.csv"),
                     "--formation-log", str(tmp_path / "f.csv")]) == 0
    err = capsys.readouterr().err
    assert sum("no bin" in w and "only its header" in w for w in err.splitlines()) == 1


# ---- item 12: Ctrl-C during drillcpp map ----
def test_ctrl_c_during_map_is_one_line_without_worker_tracebacks(tmp_path):
    p = subprocess.Popen([sys.executable, "-m", "drillcpp", "map", CASE, "--rpm", "40:200:1", "--rop", "5", "--duration", "600",
                          "--workers", "2", "--no-plot", "-o", str(tmp_path / "m")],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        time.sleep(4.0)                         # the workers are simulating (161 points of 600 s: a minute of work or more)
        assert p.poll() is None
        os.killpg(p.pid, signal.SIGINT)          # Ctrl-C at a terminal: the whole process group
        assert p.wait(timeout=60) == 130
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
    err = p.stderr.read()
    assert err.strip().splitlines() == ["drillcpp: interrupted"], err


def test_stopped_pool_leaves_no_manager_thread_for_the_exit_hook():
    """CI caught it once: after Ctrl-C, Python 3.11's exit hook wrote to the process
    pool's wake-up pipe while the pool's manager thread was closing it, and printed a
    "Bad file descriptor" traceback after "interrupted". _stop now waits for that thread,
    so the exit hook finds the pipe closed. Deterministic: checked right after _stop."""
    import concurrent.futures
    from drillcpp import _tasks
    pool = concurrent.futures.ProcessPoolExecutor(max_workers=2, mp_context=_tasks._mp_context(),
                                                  initializer=_tasks._quiet_worker)
    futures = [pool.submit(time.sleep, 30.0) for _ in range(4)]
    futures[0].running() or time.sleep(0.5)
    manager, wakeup = pool._executor_manager_thread, pool._executor_manager_thread_wakeup
    _tasks._stop(pool)
    assert not manager.is_alive()
    assert wakeup._closed                   # what the exit hook checks before it writes


# ---- item 13: input mistakes that were internal errors ----
def test_deeply_nested_map_is_an_input_error(tmp_path, capsys):
    m = tmp_path / "deep.toml"
    m.write_text("omega_td = " + "[" * 100_000 + "]" * 100_000 + "\n")
    one_error(capsys, cli.main(["estimate", CASE, "--data", str(SI_LOG), "-o", str(tmp_path / "e.csv"),
                                "--map", str(m)]), "nests tables or arrays too deeply")


def test_dask_workers_that_keep_dying_are_named(tmp_path):
    distributed = pytest.importorskip("distributed")
    from drillcpp import sweeps
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cl:
        with pytest.raises(sweeps.ClusterError, match="the Dask workers died"):
            sweeps.run_tasks(os._exit, [3], scheduler=cl.scheduler_address, wait_s=120)


# ---- item 14: one clear line each ----
def test_scheduler_that_is_not_a_tcp_address(tmp_path, capsys):
    one_error(capsys, cli.main(["map", CASE, "--rpm", "60", "--rop", "5", "--no-plot", "-o", str(tmp_path / "m"),
                                "--scheduler", "inproc://x"]), "give tcp://HOST:PORT")


def test_unknown_controller_after_a_known_one(tmp_path, capsys):
    one_error(capsys, cli.main(["map", CASE, "--rpm", "60", "--rop", "5", "--no-plot", "-o", str(tmp_path / "m"),
                                "--top-drive", "pi,bogus"]), "bogus")


@pytest.mark.parametrize("rows,needle", [
    ("0,0,30\n1000,190,30\n", "station 2 (MD 1000 m): inclination 190 deg is outside [0, 180] deg"),
    ("0,0,30\n1000,10,-900\n", "station 2 (MD 1000 m): azimuth -900 deg is outside [-360, 360] deg"),
    ("0,0,30\n", "1 station(s): a survey needs at least two")])
def test_survey_command_refuses_what_the_core_would(tmp_path, capsys, rows, needle):
    src, out = tmp_path / "s.csv", tmp_path / "out.csv"
    src.write_text("MD (m),Inc (deg),Azi (deg)\n" + rows)
    one_error(capsys, cli.main(["survey", str(src), "-o", str(out)]), needle)
    assert not out.exists()


def test_ctrl_c_leaves_idle_local_workers_quiet_and_stops_busy_ones():
    """Ctrl-C at a terminal reaches every process of the group: a worker waiting for
    its next task printed a traceback; now the workers leave it to the parent,
    which stops them at once (the busy one too, without waiting for its task)."""
    code = ("import time\nfrom drillcpp import sweeps\ntry:\n"
            "    sweeps.run_tasks(time.sleep, [60, 0.01, 0.01], workers=3)\n"
            "except KeyboardInterrupt:\n    print('interrupted')\n")
    p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         start_new_session=True)
    try:
        time.sleep(5.0)                           # two workers idle, one in its 60 s task
        t0 = time.time()
        os.killpg(p.pid, signal.SIGINT)
        out, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            os.killpg(p.pid, signal.SIGKILL)
    assert out.strip() == "interrupted" and "Traceback" not in err, err
    assert time.time() - t0 < 20
