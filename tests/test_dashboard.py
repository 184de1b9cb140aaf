"""The dashboard's server side (drillcpp.dashboard_feed, dashboard_replay,
dashboard): the ring and its bounds, the JSON the page polls, the feed's
health by age, the intervals picked up by name, the real observer through
estimate_file's sink, the server on real 127.0.0.1 sockets (files, errors,
a stalled client that must not hold up the estimate), the replay's pacing,
and the command's errors and Ctrl-C as a real process."""
import json
import signal
import socket
import subprocess
import sys
import threading
import time
import urllib.error
import urllib.request
from importlib import resources

import numpy as np
import pytest

from dashboard_run import CASE, LOG, ROOT, Dashboard
from drillcpp import EST_COLUMNS, InvalidInputError, cli, io
from drillcpp.dashboard import CLIENT_TIMEOUT_S, DashboardServer, check_host
from drillcpp.dashboard_feed import KEYS, DashboardFeed, Ring
from drillcpp.dashboard_replay import Replay
from drillcpp.estimate import estimate_file


def strict_json(text):
    """json.loads refusing NaN and Infinity (the page's JSON.parse does)."""
    def bad(c):
        raise ValueError(f"not JSON: {c}")
    return json.loads(text, parse_constant=bad)


def est_block(n, t0=0.0, columns=EST_COLUMNS, **values):
    """n estimate rows (every column 0.5 unless given) at 0.1 s steps from t0."""
    a = np.full((n, len(columns)), 0.5)
    a[:, columns.index("t_s")] = t0 + 0.1 * np.arange(n)
    for k, v in values.items():
        a[:, columns.index(k)] = v
    return a


def rows_of(est, columns=EST_COLUMNS, depth=1000.0):
    n = len(est)
    return {"t_s": est[:, columns.index("t_s")], "omega_td_rad_s": np.full(n, 6.8), "tau_top_Nm": np.full(n, 9e3),
            "bit_depth_m": np.linspace(depth, depth + 0.01 * n, n)}


class Clock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


# ---- the ring ----
def test_ring_keeps_the_last_rows_in_order_across_wraps():
    r = Ring(4, 1)
    for block in ([1, 2, 3], [4, 5], [6, 7, 8, 9, 10, 11]):   # the last block is longer than the ring
        r.add(np.array(block, dtype=float)[:, None])
    assert r.seq == 11 and r.first == 8
    assert r.since(0)[:, 0].tolist() == [8, 9, 10, 11]
    assert r.since(9)[:, 0].tolist() == [10, 11]
    assert r.since(11).shape == (0, 1)
    r.add(np.array([[12.0]]))
    assert r.since(10)[:, 0].tolist() == [11, 12]


def test_memory_is_bounded_over_a_long_run_and_the_history_reaches_back():
    feed = DashboardFeed(0.108, ring=500, history=300)
    held = feed.nbytes()
    n, block = 200_000, 1000   # 5.6 h at 10 Hz
    for i in range(0, n, block):
        e = est_block(block, t0=0.1 * i)
        feed.sink(e, rows_of(e))
    assert feed.nbytes() == held, "the store grew"
    assert held < 2e6
    msg = strict_json(feed.snapshot(0))
    assert msg["seq"] == n and msg["reset"]
    assert len(msg["points"]["t"]) == 500
    hist = msg["history"]["t"]
    assert 150 <= len(hist) <= 300 and hist[0] == 0.0, "the decimated history starts at the run's start"
    assert hist[-1] < msg["points"]["t"][0], "the history is what came before the ring"
    assert np.all(np.diff(hist) > 0)


# ---- the JSON the page polls ----
def test_snapshot_is_strict_json_with_new_points_only_after_since():
    feed = DashboardFeed(0.108, ring=100)
    e = est_block(30)
    e[5, EST_COLUMNS.index("mu_static")] = np.nan
    feed.sink(e, rows_of(e))
    first = strict_json(feed.snapshot(0))
    assert first["reset"] and first["seq"] == 30
    assert set(first["points"]) == set(KEYS)
    assert first["points"]["mu_s"][5] is None and first["points"]["mu_s"][4] == 0.5
    assert first["points"]["rpm_meas"][0] == 6.8 and first["points"]["tq_meas"][0] == 9000
    a1 = 0.5  # eps = a1 / (pi a^2)
    assert first["points"]["eps"][0] == pytest.approx(a1 / (np.pi * 0.108 ** 2), rel=1e-6)
    e2 = est_block(3, t0=3.0)
    feed.sink(e2, rows_of(e2))
    nxt = strict_json(feed.snapshot(30))
    assert not nxt["reset"] and nxt["seq"] == 33 and nxt["points"]["t"] == [3.0, 3.1, 3.2]
    assert nxt["history"]["t"] == []
    last = strict_json(feed.snapshot(33, nxt["formation_rev"]))
    assert last["points"]["t"] == [] and "formation" not in last, "the formation log only when it changed"
    assert "formation" in strict_json(feed.snapshot(33, nxt["formation_rev"] - 1))


def test_a_client_behind_the_ring_or_ahead_of_the_feed_gets_a_reset():
    feed = DashboardFeed(None, ring=10)
    e = est_block(50)
    feed.sink(e, rows_of(e))
    behind = strict_json(feed.snapshot(5))     # rows 6..40 are gone from the ring
    assert behind["reset"] and len(behind["points"]["t"]) == 10
    ahead = strict_json(feed.snapshot(99))     # a restarted dashboard, an old page
    assert ahead["reset"]
    assert strict_json(feed.snapshot(45))["reset"] is False


def test_health_badge_by_the_feeds_age_and_the_observers_health():
    clock = Clock()
    feed = DashboardFeed(0.108, lost_after_s=4.0, clock=clock)
    assert feed.status()["feed"] == "waiting"
    clock.t += 5
    assert feed.status()["badge"] == "lost", "no row ever came"
    e = est_block(5, health=0, phase=4)
    feed.sink(e, rows_of(e))
    s = feed.status()
    assert (s["badge"], s["feed"], s["observer_health"], s["phase"]) == ("ok", "live", "ok", "on-bottom tuning")
    clock.t += 2.5
    assert (feed.status()["badge"], feed.status()["feed"]) == ("degraded", "stale")
    clock.t += 2.0
    assert (feed.status()["badge"], feed.status()["feed"]) == ("lost", "lost")
    e = est_block(1, t0=1.0, health=1, flags=0)
    feed.sink(e, rows_of(e))
    assert (feed.status()["badge"], feed.status()["observer_health"]) == ("degraded", "degraded")
    feed.end("the replay ended")
    s = feed.status()
    assert (s["badge"], s["feed"], s["ended"]) == ("lost", "ended", "the replay ended")


def test_rig_state_is_na_without_its_column_and_shown_with_it():
    feed = DashboardFeed(None)
    e = est_block(2)
    feed.sink(e, rows_of(e))
    assert feed.status()["rig_state"] == "n/a"
    feed = DashboardFeed(None)
    feed.sink(e, {**rows_of(e), "rig_state_code": np.array([2.0, 7.0])})
    assert feed.status()["rig_state"] == "7"
    feed = DashboardFeed(None)  # a WITS0 feed's activity code (item 0107), the rig's own
    feed.sink(e, {**rows_of(e), "activity_code": np.array([3.0, 2.0])})
    assert feed.status()["rig_state"] == "2"


#: The estimate columns without any interval column (the observer may have some: a1_N_lo, ...).
PLAIN = [c for c in EST_COLUMNS if not c.endswith(("_lo", "_hi"))]


def test_interval_columns_are_picked_up_by_name_when_present():
    cols = PLAIN + ["mu_kinetic_lo", "mu_kinetic_hi", "a1_N_lo", "a1_N_hi"]
    feed = DashboardFeed(0.1, est_columns=cols)
    e = est_block(4, columns=cols, mu_kinetic=0.3, mu_kinetic_lo=0.25, mu_kinetic_hi=0.34, a1_N_lo=0.4,
                  a1_N_hi=0.6)
    feed.sink(e, rows_of(e, cols))
    s = feed.status()
    assert s["intervals"] == ["eps", "mu_k"]
    assert (s["values"]["mu_k_lo"], s["values"]["mu_k"], s["values"]["mu_k_hi"]) == (0.25, 0.3, 0.34)
    assert s["values"]["eps_lo"] == pytest.approx(0.4 / (np.pi * 0.01))
    pts = strict_json(feed.snapshot(0))["points"]
    assert pts["mu_k_hi"] == [0.34] * 4 and pts["mu_s_lo"] == [None] * 4   # no interval: an empty band
    plain = DashboardFeed(0.1, est_columns=PLAIN)
    e = est_block(2, columns=PLAIN)
    plain.sink(e, rows_of(e, PLAIN))
    assert plain.status()["intervals"] == []


def test_the_real_observer_through_estimate_files_sink(tmp_path):
    feed = DashboardFeed(0.108, bin_m=0.05, ring=10_000)
    s = estimate_file(str(CASE), str(LOG), str(tmp_path / "est.csv"), sinks=[feed.sink], warn=lambda m: None)
    assert feed.rows == s["rows"] == 900
    msg = strict_json(feed.snapshot(0))
    est = np.genfromtxt(tmp_path / "est.csv", delimiter=",", names=True)
    pts = {k: np.array(v, dtype=float) for k, v in msg["points"].items()}  # null: NaN
    np.testing.assert_allclose(pts["tob"], est["tau_bit_Nm"], rtol=1e-6)
    np.testing.assert_allclose(pts["rpm_model"], est["omega_td_est_rad_s"], rtol=1e-6)
    np.testing.assert_allclose(pts["t"], est["t_s"], rtol=1e-9)
    log = np.genfromtxt(LOG, delimiter=",", names=True)
    np.testing.assert_allclose(pts["tq_meas"], log["tau_top_Nm"], rtol=1e-6)
    st = msg["status"]
    assert st["values"]["mu_s"] == pytest.approx(s["last"]["mu_static"], rel=1e-6)
    assert st["phase"] == "on-bottom tuning" and st["rows"] == 900
    f = msg["formation"]
    assert f["bin_m"] == 0.05 and len(f["depth_m"]) >= 3, "the formation log grows with depth"
    assert all(1.75e3 < d < 1.7504e3 for d in f["depth_m"]) and any(m is not None for m in f["mse_Pa"])


def test_formation_log_is_the_same_row_by_row_as_in_blocks(tmp_path):
    whole = DashboardFeed(0.108, bin_m=0.05)
    s = estimate_file(str(CASE), str(LOG), str(tmp_path / "a.csv"), sinks=[whole.sink], warn=lambda m: None)
    by_row = DashboardFeed(0.108, bin_m=0.05)
    sizes = []
    estimate_file(str(CASE), str(LOG), str(tmp_path / "b.csv"), follow=io.Follow(idle_exit_s=0.0),
                  sinks=[by_row.sink, lambda est, rows: sizes.append(len(est))], warn=lambda m: None)
    assert set(sizes) == {1} and len(sizes) == s["rows"], "--follow gives one row a block"
    assert by_row.formation()[1] == whole.formation()[1] != "null"


def test_the_page_is_installed_with_the_package():
    src = ROOT / "python" / "drillcpp" / "dashboard_static"
    names = sorted(p.name for p in src.iterdir() if p.is_file())
    assert {"index.html", "dashboard.js", "dashboard.css"} <= set(names)
    for n in names:
        installed = resources.files("drillcpp").joinpath("dashboard_static", n)
        assert installed.is_file() and installed.read_bytes() == (src / n).read_bytes(), n


# ---- the server on real sockets ----
def _serve(ring):
    """A feed of `ring` rows behind a server on a free loopback port, stopped after."""
    feed = DashboardFeed(0.108, ring=ring, history=2000)
    server = DashboardServer(feed, "127.0.0.1", 0)
    server.start()
    yield feed, server
    server.stop()


@pytest.fixture
def served():
    yield from _serve(6000)


def get(url, timeout=5):
    with urllib.request.urlopen(url, timeout=timeout) as r:
        return r.status, r.headers.get("Content-Type"), r.read()


def test_server_serves_the_page_its_scripts_and_the_data(served):
    feed, server = served
    assert server.server_address[0] == "127.0.0.1"
    code, ctype, body = get(server.url)
    assert code == 200 and ctype.startswith("text/html") and b'src="/static/plotly.min.js"' in body
    code, ctype, body = get(server.url + "static/plotly.min.js")
    assert code == 200 and ctype.startswith("text/javascript") and len(body) > 1_000_000 and b"plotly.js" in body[:400]
    code, _, body = get(server.url + "static/dashboard.js")
    assert b"/data?since=" in body
    e = est_block(7)
    feed.sink(e, rows_of(e))
    code, ctype, body = get(server.url + "data?since=0")
    assert ctype == "application/json" and strict_json(body)["seq"] == 7
    for bad, want in (("static/../dashboard.py", 404), ("static/nothing.js", 404), ("data?since=x", 400)):
        with pytest.raises(urllib.error.HTTPError) as err:
            get(server.url + bad)
        assert err.value.code == want, bad


@pytest.fixture
def big():
    yield from _serve(30_000)


def test_a_stalled_client_holds_up_neither_the_estimate_nor_other_clients(big):
    feed, server = big
    e = est_block(30_000)
    e[:, 1:] = np.random.default_rng(1).uniform(1, 2, size=(30_000, len(EST_COLUMNS) - 1))
    feed.sink(e, rows_of(e))     # a reset is ~9 MB: more than the socket buffers hold (4 MiB at most)
    whole = len(feed.snapshot(0))
    host, port = server.server_address[:2]
    stalled = socket.socket()
    stalled.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)   # before connecting: a small window
    stalled.connect((host, port))
    stalled.sendall(b"GET /data?since=0 HTTP/1.0\r\n\r\n")   # and never reads
    time.sleep(0.3)
    t0 = time.perf_counter()
    for i in range(2000):         # the estimate's sink, row by row as --follow gives them
        r = est_block(1, t0=800.0 + 0.1 * i)
        feed.sink(r, rows_of(r))
    spent = time.perf_counter() - t0
    assert spent < 2.0, f"2000 sink calls took {spent:.2f} s beside a stalled client"
    _, _, body = get(server.url + "data?since=31990")
    msg = strict_json(body)
    assert msg["seq"] == 32_000 and msg["points"]["t"][-1] == pytest.approx(999.9)
    time.sleep(CLIENT_TIMEOUT_S + 1.0)   # the stalled client's thread gave up on it
    stalled.settimeout(2)
    got = b""
    try:
        while chunk := stalled.recv(1 << 16):
            got += chunk
    except (socket.timeout, ConnectionResetError):
        pass
    stalled.close()
    print(f"stalled client: {len(got)} of {whole} bytes")
    assert 0 < len(got) < whole, "the stalled client was cut off, not served for ever"
    assert get(server.url + "data?since=32000")[0] == 200


def test_loopback_by_default_and_remote_only_when_asked():
    args = cli.parser().parse_args(["dashboard", str(CASE), "--replay", str(LOG)])
    assert args.host == "127.0.0.1" and not args.allow_remote
    assert check_host("127.0.0.1", False) == "127.0.0.1"
    assert check_host("localhost", False) == "localhost"
    with pytest.raises(InvalidInputError, match=r"--host 0\.0\.0\.0: serves the dashboard beyond this machine.*"
                                                r"--allow-remote"):
        check_host("0.0.0.0", False)
    assert check_host("0.0.0.0", True) == "0.0.0.0"
    with pytest.raises(InvalidInputError, match="--host 'no-such-host.invalid': not an address"):
        check_host("no-such-host.invalid", False)


# ---- the replay ----
def test_replay_copies_the_log_line_by_line_at_its_speed(tmp_path):
    src = tmp_path / "log.csv"
    lines = ["# a vendor comment", "t_s,omega_td_rad_s,tau_top_Nm"] + [f"{0.1 * i:.1f},6.8,9000" for i in range(21)]
    src.write_text("\r\n".join(lines) + "\r\n")
    out = tmp_path / "copy.csv"
    rp = Replay(str(src), str(out), io.ChannelMap(), speed=4.0)
    assert (rp.rows, round(rp.max_gap_s, 6)) == (21, 0.1)
    t0 = time.monotonic()
    rp.start()
    time.sleep(0.2)
    part = out.read_text().splitlines()
    assert 2 < len(part) < len(lines), "the copy grows while it plays"
    assert rp.done.wait(5)
    took = time.monotonic() - t0
    assert 0.4 < took < 1.5, f"2 s of log at 4x took {took:.2f} s"
    assert out.read_text() == "\n".join(lines) + "\n" and rp.error is None and rp.written == 21


@pytest.mark.parametrize("speed", [0, -1, float("nan"), float("inf")])
def test_replay_refuses_a_bad_speed(tmp_path, speed):
    with pytest.raises(InvalidInputError, match="--speed"):
        Replay(str(LOG), str(tmp_path / "x.csv"), io.ChannelMap(), speed=speed)


# ---- the command as a real process ----
def run_cli(*args, timeout=60):
    return subprocess.run([sys.executable, "-m", "drillcpp", "dashboard", *args], capture_output=True, text=True,
                          timeout=timeout, cwd=ROOT)


def one_error_line(r, *needles):
    assert r.returncode == 2, (r.returncode, r.stderr)
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("drillcpp: error: ") and "Traceback" not in r.stderr, r.stderr
    for n in needles:
        assert n in lines[0], (n, lines[0])


def test_port_in_use_is_one_line():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        port = s.getsockname()[1]
        r = run_cli(str(CASE), "--replay", str(LOG), "--port", str(port))
    one_error_line(r, f"--port {port}", "in use", "--port 0")


@pytest.mark.parametrize("args, needles", [
    (["--replay", "no/such/log.csv"], ["--replay no/such/log.csv", "does not exist"]),
    (["--follow", "tests"], ["--follow tests", "is a directory"]),
    (["--replay", str(LOG), "--host", "0.0.0.0"], ["--host 0.0.0.0", "--allow-remote"]),
    (["--replay", str(LOG), "--host", "no-such-host.invalid"], ["--host 'no-such-host.invalid'", "not an address"]),
    (["--replay", str(LOG), "--host", "192.0.2.1", "--allow-remote"], ["--host 192.0.2.1", "no interface"]),
    (["--replay", str(LOG), "--port", "70000"], ["--port 70000", "0..65535"]),
    (["--replay", str(LOG), "--speed", "fast"], ["--speed 'fast'", "factor of real time"]),
    (["--replay", str(LOG), "--speed", "0"], ["--speed 0.0", "(0, 1e6]"]),
    (["--replay", str(LOG), "--lost-after", "-1"], ["--lost-after -1", "(0, 86400]"]),
    (["--follow", str(LOG), "--speed", "5"], ["--speed is for --replay"]),
    (["--replay", str(ROOT / "examples/data/paper_1750m.las")], ["a replay plays a CSV log", "LAS"]),
    (["--replay", str(ROOT / "tests/data/bad_case.toml")], ["log"]),
])
def test_bad_input_is_one_line_exit_2(args, needles):
    one_error_line(run_cli(str(CASE), *args), *needles)


def test_missing_case_is_one_line():
    one_error_line(run_cli("no/such/case.toml", "--replay", str(LOG)), "no/such/case.toml")


def test_ctrl_c_is_interrupted_130_and_the_estimate_goes_on_meanwhile(tmp_path):
    out = tmp_path / "est.csv"
    dash = Dashboard(str(CASE), "--replay", str(LOG), "--speed", "30", "-o", str(out))
    try:
        assert dash.url.startswith("http://127.0.0.1:")
        deadline = time.monotonic() + 20
        while time.monotonic() < deadline and strict_json(get(dash.url + "data?since=0")[2])["seq"] < 900:
            time.sleep(0.2)
        assert strict_json(get(dash.url + "data?since=0")[2])["status"]["rows"] == 900
        rc, err = dash.interrupt()
    finally:
        dash.stop()
    assert rc == 130 and err.strip().splitlines()[-1] == "drillcpp: interrupted" and "Traceback" not in err, err
    assert len(out.read_text().splitlines()) == 901, "-o keeps every estimate row"


def test_sigterm_is_terminated_143():
    dash = Dashboard(str(CASE), "--replay", str(LOG), "--speed", "2")
    try:
        dash.p.send_signal(signal.SIGTERM)
        _, err = dash.p.communicate(timeout=20)
    finally:
        dash.stop()
    assert dash.p.returncode == 143 and err.strip().splitlines()[-1] == "drillcpp: terminated", err
    assert "Traceback" not in err


def test_a_wits0_feed_reaches_the_page(tmp_path):
    """dashboard --wits0: a log played by `replay --wits0-serve` (a real rig's
    source, over 127.0.0.1) reaches the page's data as it reached `estimate
    --wits0`: every row, then the feed ends and the badge says lost."""
    import re
    import time as _time
    from dashboard_run import Dashboard
    log = tmp_path / "log.csv"
    log.write_text("".join(LOG.read_text().splitlines(True)[:201]))
    rep = subprocess.Popen([sys.executable, "-m", "drillcpp", "replay", str(log), "--wits0-serve", "0", "--speed",
                            "max"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        url = None
        for _ in range(20):
            m = re.search(r"as WITS0 on (tcp://[\d.]+:\d+)", rep.stderr.readline())
            if m:
                url = m.group(1)
                break
        assert url
        d = Dashboard(str(CASE), "--wits0", url, "--idle-exit", "10", "--lost-after", "1")
        try:
            deadline, status = _time.monotonic() + 60, {}
            while _time.monotonic() < deadline:
                status = strict_json(get(d.url + "data?since=0")[2])["status"]
                if status.get("ended"):
                    break
                _time.sleep(0.5)
            assert status.get("ended") and status["rows"] == 200, {k: status.get(k) for k in ("rows", "ended")}
            assert status["badge"] == "lost" and status["feed"] == "ended"
        finally:
            d.stop()
    finally:
        rep.kill()
        rep.wait()
