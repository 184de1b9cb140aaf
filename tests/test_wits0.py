"""WITS0 in and out, in process (issue 21 part A): the frame parser's faults,
the item map, units, a live feed over real sockets on 127.0.0.1 (a dropped
connection, a burst, silence) read by the real library's observer through
estimate_file, and the frame server's slow and flapping clients."""
import datetime as dt
import socket
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import drillcpp as dc
from drillcpp import io
from drillcpp.estimate import estimate_file
from drillcpp.io.wits0 import FrameParser, ItemMap, format_frame, frame_time
from drillcpp.io.wits0_server import FrameServer, parse_listen

ROOT = Path(__file__).resolve().parents[1]
CASE = str(ROOT / "cases" / "paper_1750m.toml")
T0 = dt.datetime(2025, 3, 14, 8, 0, 0, tzinfo=dt.timezone.utc)


def frame(i, rpm=60.0, tq=5.0, dt_s=0.1, **more):
    items = {"0120": rpm, "0118": tq, "0108": 1750.0, "0110": 1750.01, **more}
    return format_frame(items, T0 + dt.timedelta(seconds=dt_s * i))


def rows(data: bytes, tmp_path, **src):
    p = tmp_path / "feed.wits0"
    p.write_bytes(data)
    s = io.Wits0Source(str(p), **src)
    notes = []
    with io.open_log(str(p), needs=io.ESTIMATE_NEEDS, wits0=s, warn=notes.append) as log:
        got = [d[0] for _, d in log.blocks()]
        names = log.names
    return (np.array(got) if got else np.empty((0, len(names)))), names, s.stats, notes


# ---- the parser ----
def test_a_frame_cut_short_is_dropped_and_counted_never_half_used(tmp_path):
    cut = b"&&\r\n0105250314\r\n0106080000.05\r\n0120 999\r\n"       # no !!: the next && starts a frame
    data, names, stats, notes = rows(frame(0) + cut + frame(1) + frame(2), tmp_path)
    assert stats["cut_short"] == 1 and stats["rows"] == 3
    rpm = data[:, names.index("omega_td_rad_s")] / dc.RPM
    np.testing.assert_allclose(rpm, [60.0, 60.0, 60.0])               # the cut frame's 999 rpm never used
    np.testing.assert_allclose(data[:, 0], [0.0, 0.1, 0.2])
    assert any("cut short" in n for n in notes)


def test_a_garbled_line_is_ignored_and_the_rest_of_its_frame_kept(tmp_path):
    bad = frame(1).replace(b"0118", b"x#\x01garbage\r\n0118")
    data, names, stats, _ = rows(frame(0) + bad, tmp_path)
    assert stats["garbled"] == 1 and stats["rows"] == 2
    assert data[1, names.index("tau_top_Nm")] == pytest.approx(5000.0)


def test_unknown_items_ignored_and_counted_not_a_number_null_repeats_keep_the_first(tmp_path):
    f = frame(0, **{"0199": 1.0, "0140": 3.0}).replace(b"!!", b"0120 77\r\n!!")       # 0120 again
    g = frame(1).replace(b"01185.0", b"0118 1O.5")                                    # letter O
    h = frame(2).replace(b"01185.0", b"0118-999.25").replace(b"01081750.0", b"0108")  # nulls
    data, names, stats, _ = rows(f + g + h, tmp_path)
    assert stats["unknown"] == 2 and stats["repeated"] == 1 and stats["not_number"] == 1
    assert data[0, names.index("omega_td_rad_s")] == pytest.approx(60.0 * dc.RPM)    # the first 0120 kept
    assert np.isnan(data[1, names.index("tau_top_Nm")]) and not np.isnan(data[1, names.index("omega_td_rad_s")])
    assert np.isnan(data[2, names.index("tau_top_Nm")]) and np.isnan(data[2, names.index("bit_depth_m")])


def test_items_with_and_without_a_space_and_a_stray_end(tmp_path):
    f = b"!!\r\n&&\r\n0105 250314\r\n0106 080000\r\n01201.5\r\n0118 2.5\r\n!!\r\n"
    data, names, stats, _ = rows(f, tmp_path)
    assert stats["stray"] == 1 and stats["rows"] == 1
    assert data[0, names.index("omega_td_rad_s")] == pytest.approx(1.5 * dc.RPM)


def test_frame_time_reads_date_time_and_decimals():
    assert frame_time({"0105": "250314", "0106": "080000.25"}) == T0 + dt.timedelta(seconds=0.25)
    assert frame_time({"0105": "250314", "0106": "80000"}) == T0          # a leading zero lost
    assert frame_time({"0105": "251399", "0106": "080000"}) is None       # no such date
    assert frame_time({"0106": "080000"}) is None


def test_imperial_units_through_pint(tmp_path):
    f = format_frame({"0120": 60.0, "0118": 10.0, "0108": 5000.0, "0116": 20.0, "0113": 100.0}, T0)
    data, names, _, _ = rows(f, tmp_path, units="imperial")
    r = dict(zip(names, data[0]))
    assert r["tau_top_Nm"] == pytest.approx(10 * 1355.8179483314)
    assert r["bit_depth_m"] == pytest.approx(5000 * 0.3048)
    assert r["wob_N"] == pytest.approx(20 * 4448.2216152605)
    assert r["rop_m_s"] == pytest.approx(100 * 0.3048 / 3600)
    data, names, _, _ = rows(f, tmp_path)                                   # metric: WOB in kdaN
    assert dict(zip(names, data[0]))["wob_N"] == pytest.approx(20e4)


def test_the_arrival_clock_when_no_time_is_sent(tmp_path):
    f = b"&&\r\n0120 60\r\n0118 5\r\n!!\r\n" * 3
    data, _, stats, notes = rows(f, tmp_path)
    assert stats["time_source"] == "arrival clock" and stats["rows"] == 3
    assert np.all(np.diff(data[:, 0]) >= 0) and data[0, 0] == 0.0
    assert any("arrival clock" in n for n in notes)


# ---- the map ----
def test_a_map_puts_a_channel_on_a_spare_item_and_refuses_an_unknown_one(tmp_path):
    m = tmp_path / "m.toml"
    m.write_text('[wits0]\nomega_td = {column = "0141", unit = "rad/s"}\ntime = {column = "0150", unit = "s"}\n')
    f = b"&&\r\n01412.5\r\n0118 5\r\n01500.5\r\n!!\r\n&&\r\n01412.5\r\n0118 5\r\n01500.75\r\n!!\r\n"
    data, names, stats, _ = rows(f, tmp_path, map_path=str(m))
    assert data[0, names.index("omega_td_rad_s")] == 2.5 and list(data[:, 0]) == [0.5, 0.75]
    assert stats["time_source"] == "item 0150 (s)"
    for bad, word in (('torque = {column = "0199", unit = "kN.m"}', "0199"),
                      ('torque = {column = "TQA", unit = "kN.m"}', "4 digits"),
                      ('spin = {column = "0120"}', "unknown channel")):
        m.write_text(bad + "\n")
        with pytest.raises(dc.InvalidInputError, match=word):
            ItemMap.load(str(m))


# ---- live over TCP ----
class Feed:
    """A rig on 127.0.0.1: each accepted connection runs the next script (a list of bytes or pauses)."""

    def __init__(self, *scripts):
        self.sock = socket.create_server(("127.0.0.1", 0))
        self.port = self.sock.getsockname()[1]
        self.scripts = list(scripts)
        self.accepted = 0
        threading.Thread(target=self._run, daemon=True).start()

    def _run(self):
        while self.scripts:
            c, _ = self.sock.accept()
            self.accepted += 1
            for step in self.scripts.pop(0):
                if isinstance(step, float):
                    time.sleep(step)
                else:
                    c.sendall(step)
            c.close()
        self.sock.close()

    def source(self, **kw):
        return io.Wits0Source(f"tcp://127.0.0.1:{self.port}", idle_exit_s=kw.pop("idle_exit_s", 1.0),
                              backoff_s=(0.05, 0.2), **kw)


def test_the_connection_drops_mid_frame_reconnects_and_drops_the_partial_frame():
    half = frame(3)[:30]
    feed = Feed([frame(0) + frame(1) + frame(2) + half], [frame(4) + frame(5)])
    src = feed.source()
    notes = []
    with io.open_source(src, io.ESTIMATE_NEEDS, notes.append) as log:
        t = [d[0, 0] for _, d in log.blocks()]
    assert t == pytest.approx([0.0, 0.1, 0.2, 0.4, 0.5]) and feed.accepted == 2
    assert src.stats["partial"] == 1 and src.stats["cut_short"] == 0
    assert any("reconnecting" in n for n in notes)


def test_one_observer_across_reconnects_equals_an_unbroken_feed(tmp_path):
    frames = [frame(i, rpm=60.0 * min(1.0, i / 20), tq=2.0 + 0.01 * i) for i in range(60)]
    whole = tmp_path / "whole.wits0"
    whole.write_bytes(b"".join(frames))
    want = estimate_file(CASE, str(whole), str(tmp_path / "a.csv"), wits0=io.Wits0Source(str(whole)))
    feed = Feed([b"".join(frames[:25])], [b"".join(frames[25:])])
    got = estimate_file(CASE, "tcp", str(tmp_path / "b.csv"), wits0=feed.source())
    assert got["rows"] == want["rows"] == 60 and got["wits0"]["reconnects"] >= 1 and feed.accepted == 2
    assert (tmp_path / "a.csv").read_text() == (tmp_path / "b.csv").read_text()


def test_a_burst_of_1000_frames_at_once():
    feed = Feed([b"".join(frame(i, dt_s=0.01) for i in range(1000))])
    src = feed.source()
    with io.open_source(src, io.ESTIMATE_NEEDS) as log:
        t = np.array([d[0, 0] for _, d in log.blocks()])
    assert len(t) == 1000 and src.stats["cut_short"] == src.stats["garbled"] == 0
    np.testing.assert_allclose(t, np.arange(1000) * 0.01, atol=1e-9)


def test_a_silent_source_reads_lost_after_the_gap_and_the_estimate_resumes(tmp_path):
    before = b"".join(frame(i, rpm=60.0, tq=3.0) for i in range(50))
    after = b"".join(frame(1250 + i, rpm=60.0, tq=3.0) for i in range(50))  # 120 s later by the rig's clock
    feed = Feed([before, 1.5, after])                                         # 1.5 s of real silence between
    notes = []
    src = feed.source(idle_exit_s=3.0, silence_warn_s=0.5)
    s = estimate_file(CASE, "tcp", str(tmp_path / "e.csv"), wits0=src, warn=notes.append)
    est = np.genfromtxt(tmp_path / "e.csv", delimiter=",", names=True)
    assert s["rows"] == 100
    assert est["health"][50] == 2 and np.all(est["health"][:50] < 2)          # the first row after reads lost
    assert np.all(est["health"][51:] < 2) and np.all(np.isfinite(est["omega_bit_rad_s"][51:]))
    assert est["t_s"][50] == pytest.approx(125.0)
    assert any("no frame for" in n for n in notes)


# ---- out: the frame server ----
def test_parse_listen_binds_loopback_unless_a_host_is_given():
    assert parse_listen("tcp://:5001", "f") == ("127.0.0.1", 5001)
    assert parse_listen("5001", "f") == ("127.0.0.1", 5001)
    assert parse_listen("tcp://0.0.0.0:5001", "f") == ("0.0.0.0", 5001)
    with pytest.raises(dc.InvalidInputError, match="port"):
        parse_listen("tcp://:http", "--wits0-out")


def test_a_stuck_client_never_blocks_publish_its_frames_are_dropped_and_counted():
    srv = FrameServer("127.0.0.1", 0, queue_frames=50)
    stuck = socket.create_connection(("127.0.0.1", srv.port))               # connects, never reads
    stuck.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    assert srv.wait_clients(1, 10.0)
    big = frame(0) * 60                                                        # ~9 kB a frame: 45 MB in all
    done = threading.Event()

    def publish():
        for _ in range(5000):
            srv.publish(big)
        done.set()
    threading.Thread(target=publish, daemon=True).start()
    assert done.wait(60.0), "publish blocked on a client that does not read"
    s = srv.stats()
    assert s["published"] == 5000 and s["dropped"] > 2500          # the kernel's buffers hold a few MB at most
    stuck.close()
    srv.close()


def test_clients_that_connect_and_disconnect_in_a_loop():
    srv = FrameServer("127.0.0.1", 0)
    stop = threading.Event()

    def publish():
        while not stop.is_set():
            srv.publish(frame(0))
            time.sleep(0.001)
    threading.Thread(target=publish, daemon=True).start()
    for i in range(200):
        c = socket.create_connection(("127.0.0.1", srv.port))
        if i % 2:
            c.recv(10)
        c.close()
    good = socket.create_connection(("127.0.0.1", srv.port))
    got = b""
    while got.count(b"!!") < 20:
        got += good.recv(65536)
    stop.set()
    assert got.count(b"&&") >= 20
    deadline = time.monotonic() + 10
    while srv.stats()["connected"] > 1 and time.monotonic() < deadline:
        time.sleep(0.05)
    s = srv.stats()
    assert s["clients"] == 201 and s["connected"] == 1 and s["disconnected"] == 200
    good.close()
    srv.close()


def test_the_parser_keeps_no_unbounded_buffer():
    p = FrameParser({"0120"})
    assert p.feed(b"x" * 100_000) == [] and p.counts["garbled"] == 1 and len(p._buf) == 0


def test_a_state_file_carries_a_wits0_feed_across_a_restart(tmp_path):
    frames = [frame(i, rpm=60.0 * min(1.0, i / 20), tq=2.0 + 0.01 * i) for i in range(60)]
    parts = []
    for k, chunk in enumerate((frames, frames[:30], frames[30:])):
        p = tmp_path / f"f{k}.wits0"
        p.write_bytes(b"".join(chunk))
        parts.append(p)
    estimate_file(CASE, str(parts[0]), str(tmp_path / "whole.csv"), wits0=io.Wits0Source(str(parts[0])))
    state = str(tmp_path / "obs.state")
    for k in (1, 2):
        s = estimate_file(CASE, str(parts[k]), str(tmp_path / f"part{k}.csv"), state_path=state,
                          wits0=io.Wits0Source(str(parts[k])))
        assert s["rows"] == 30
    whole = (tmp_path / "whole.csv").read_text().splitlines()
    a, b = ((tmp_path / f"part{k}.csv").read_text().splitlines() for k in (1, 2))
    assert a + b[1:] == whole


def test_a_frame_back_in_time_and_a_frame_of_no_known_item_are_dropped_and_counted(tmp_path):
    other = b"&&\r\n0105250314\r\n0106080000.3\r\n0201 12\r\n0208 1750\r\n!!\r\n"   # record 02 only
    data, _, stats, notes = rows(frame(0) + frame(2) + frame(1) + other + frame(3), tmp_path)
    assert list(data[:, 0]) == pytest.approx([0.0, 0.2, 0.3]) and stats["backwards"] == 1
    assert stats["empty"] == 1 and stats["unknown"] == 2
    assert any("before the frame before" in n for n in notes)


@pytest.mark.parametrize("units", ["metric", "imperial"])
def test_frames_of_a_log_in_either_unit_system_give_the_batch_rows(tmp_path, units):
    from drillcpp.wits0_out import log_frames
    log = tmp_path / "log.csv"
    log.write_text("".join((ROOT / "examples" / "data" / "paper_1750m_si.csv").read_text().splitlines(True)[:301]))
    estimate_file(CASE, str(log), str(tmp_path / "batch.csv"))
    with io.open_log(str(log), needs=("time",), channels=io.RIG_CHANNELS) as lg:
        (tmp_path / "f.wits0").write_bytes(b"".join(f for _, f in log_frames(lg, units, T0)))
    text = (tmp_path / "f.wits0").read_text()
    assert ("0118" in text) and (units == "metric") == ("01081750.0000559999999" in text)  # ft when imperial
    estimate_file(CASE, str(tmp_path / "f.wits0"), str(tmp_path / "live.csv"),
                  wits0=io.Wits0Source(str(tmp_path / "f.wits0"), units=units))
    assert (tmp_path / "live.csv").read_text() == (tmp_path / "batch.csv").read_text()


def test_a_serial_device_is_read_as_a_file(tmp_path):
    import os
    import pty
    import tty
    master, slave = pty.openpty()                     # a character device, as a serial line is
    tty.setraw(slave)                                 # as `stty raw` sets a rig's line
    path = f"/proc/self/fd/{slave}"                  # its /dev/pts name may not be mounted here
    data = b"".join(frame(i) for i in range(20))

    def rig():
        for k in range(0, len(data), 100):            # bytes trickle in, frames cut across reads
            os.write(master, data[k:k + 100])
            time.sleep(0.002)
        time.sleep(0.3)
        os.close(master)                              # the line hangs up: the end of the feed
    src = io.Wits0Source(path, idle_exit_s=5.0)
    assert src.kind == "file"
    with io.open_source(src, io.ESTIMATE_NEEDS) as log:
        threading.Thread(target=rig, daemon=True).start()
        t = [d[0, 0] for _, d in log.blocks()]
    os.close(slave)
    assert t == pytest.approx([0.1 * i for i in range(20)]) and src.stats["cut_short"] == 0


def test_one_frame_far_ahead_is_skipped_and_does_not_move_the_clock(tmp_path):
    ahead = frame(10, dt_s=720.0)                                     # 2 h ahead: a flipped digit in 0106
    data = b"".join(frame(i) for i in range(10)) + ahead + b"".join(frame(i) for i in range(11, 61))
    (tmp_path / "f.wits0").write_bytes(data)
    r = estimate_file(CASE, str(tmp_path / "f.wits0"), str(tmp_path / "e.csv"),
                      wits0=io.Wits0Source(str(tmp_path / "f.wits0")))
    assert r["rows"] == 60 and r["wits0"]["jumped"] == 1 and r["wits0"]["backwards"] == 0
    got, _, stats, notes = rows(data[:len(data) - len(frame(60))] + ahead, tmp_path)  # ends on it
    assert stats["rows"] == 59 and any("did not follow it: skipped" in n for n in notes)
    # a real jump (the rig was off 2 h): the next frame confirms it, and both are kept
    later = b"".join(frame(i).replace(b"0106080", b"0106100") for i in range(20, 25))
    got, _, stats, _ = rows(b"".join(frame(i) for i in range(5)) + later, tmp_path)
    assert stats["rows"] == 10 and stats["jumped"] == 0 and got[5, 0] == pytest.approx(7202.0)


def _serve(handle):
    """A server on 127.0.0.1 that runs handle(conn) for every connection, in a thread."""
    srv = socket.create_server(("127.0.0.1", 0))
    srv.settimeout(0.2)

    def run():
        while srv.fileno() >= 0:
            try:
                c, _ = srv.accept()
            except OSError:
                continue
            try:
                handle(c)
            except OSError:
                pass
            c.close()
    threading.Thread(target=run, daemon=True).start()
    return srv


def _read_all(src, warn, timeout):
    """The rows of src, read in a thread: a run that never ends fails the test instead of hanging it."""
    got, done = [], threading.Event()

    def run():
        with io.open_source(src, io.ESTIMATE_NEEDS, warn) as log:
            got.extend(d for _, d in log.blocks())
        done.set()
    threading.Thread(target=run, daemon=True).start()
    assert done.wait(timeout), "the run did not end at idle_exit"
    return got


def test_a_server_that_closes_at_once_backs_off_and_idle_exit_still_ends_the_run():
    srv = _serve(lambda c: None)
    notes = []
    src = io.Wits0Source(f"tcp://127.0.0.1:{srv.getsockname()[1]}", idle_exit_s=1.5, backoff_s=(0.05, 0.4))
    t0 = time.monotonic()
    try:
        assert _read_all(src, notes.append, 10.0) == []
    finally:
        srv.close()
    assert time.monotonic() - t0 < 4.0
    assert 2 <= src.stats["reconnects"] <= 15                          # backed off: 0.05, 0.1, 0.2, 0.4 ...
    assert sum("closed the connection" in n for n in notes) == 1        # the warning rate-limited


def test_a_stream_of_garbage_ends_at_idle_exit():
    def garbage(c):
        end = time.monotonic() + 6.0
        while time.monotonic() < end:
            c.sendall(b"\x00\xff garbage " * 100 + b"\n")
            time.sleep(0.01)
    srv = _serve(garbage)
    src = io.Wits0Source(f"tcp://127.0.0.1:{srv.getsockname()[1]}", idle_exit_s=1.0)
    t0 = time.monotonic()
    try:
        assert _read_all(src, lambda m: None, 10.0) == []
    finally:
        srv.close()
    assert time.monotonic() - t0 < 3.0 and src.stats["stray"] > 0


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan")])
def test_idle_exit_must_be_seconds_above_0(bad):
    with pytest.raises(dc.InvalidInputError, match="--idle-exit"):
        io.Wits0Source("-", idle_exit_s=bad)


def _reader(sock, got):
    def run():
        while True:
            try:
                b = sock.recv(65536)
            except OSError:
                return
            if not b:
                return
            got.append(b)
    t = threading.Thread(target=run, daemon=True)
    t.start()
    return t


def test_block_mode_keeps_a_client_whose_queue_was_empty_for_longer_than_the_stall_time():
    srv = FrameServer("127.0.0.1", 0, block=True, stall_s=0.5)
    c = socket.create_connection(("127.0.0.1", srv.port))
    got = []
    _reader(c, got)
    assert srv.wait_clients(1, 10.0)
    srv.publish(frame(0))
    srv.drain()
    time.sleep(1.2)                                      # a gap in the log, or --speed 0.1: nothing to send
    srv.publish(frame(1))
    srv.drain()
    time.sleep(0.7)
    s = srv.stats()
    srv.close()
    c.close()
    assert s["disconnected"] == 0 and s["connected"] == 1
    assert b"".join(got).count(b"!!") == 2


def test_block_mode_a_stalled_client_dropped_mid_publish_costs_the_others_no_frame():
    srv = FrameServer("127.0.0.1", 0, block=True, stall_s=0.5, queue_frames=1)
    stuck = socket.socket()
    stuck.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    stuck.connect(("127.0.0.1", srv.port))                               # first in the list, never reads
    assert srv.wait_clients(1, 10.0)
    readers, got = [], [[], []]
    for g in got:
        readers.append(socket.create_connection(("127.0.0.1", srv.port)))
        _reader(readers[-1], g)
    assert srv.wait_clients(3, 10.0)
    big = frame(0) * 400                                                  # ~60 kB a frame
    for _ in range(200):
        srv.publish(big)
    srv.drain()
    time.sleep(0.5)
    s = srv.stats()
    srv.close()
    for r in readers + [stuck]:
        r.close()
    assert s["disconnected"] == 1                                         # the stuck one, let go
    assert [len(b"".join(g)) for g in got] == [200 * len(big)] * 2


def test_connections_beyond_max_clients_are_refused_and_counted():
    srv = FrameServer("127.0.0.1", 0, max_clients=3)
    socks = [socket.create_connection(("127.0.0.1", srv.port)) for _ in range(5)]
    assert srv.wait_clients(3, 10.0)
    end = time.monotonic() + 10.0
    while srv.stats()["refused"] < 2 and time.monotonic() < end:
        time.sleep(0.02)
    s = srv.stats()
    closed = []
    for k in socks[3:]:
        k.settimeout(5.0)
        closed.append(k.recv(10) == b"")                          # refused: closed at once
    srv.close()
    for k in socks:
        k.close()
    assert s["refused"] == 2 and s["connected"] == 3 and closed == [True, True]


def test_out_of_file_descriptors_the_server_thread_does_not_spin():
    code = """if 1:
        import os, resource, socket, time
        from drillcpp.io.wits0_server import FrameServer
        resource.setrlimit(resource.RLIMIT_NOFILE, (128, resource.getrlimit(resource.RLIMIT_NOFILE)[1]))
        srv = FrameServer("127.0.0.1", 0)
        first = socket.create_connection(("127.0.0.1", srv.port))
        assert srv.wait_clients(1, 10.0)                       # its thread is up, its selector made
        c = socket.socket()
        held = []
        try:
            while True:
                held.append(os.open("/dev/null", os.O_RDONLY))
        except OSError:
            pass
        c.connect(("127.0.0.1", srv.port))                      # accept() now fails: EMFILE
        time.sleep(0.3)
        cpu = time.process_time()
        time.sleep(1.0)
        print(time.process_time() - cpu)
    """
    import subprocess
    import sys
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert float(r.stdout) < 0.3, r.stdout                        # a spinning thread takes a whole core


@pytest.mark.parametrize("cut", [None, 20, 300, 310])
def test_the_rest_of_a_line_too_long_is_never_read_as_a_line_of_its_own(cut):
    data = b"&&\n0105250314\n0106080000\n" + b"x" * 300 + b"0120 999\n0118 5\n!!\n"
    head = len(b"&&\n0105250314\n0106080000\n")
    parts = [data] if cut is None else [data[:head + cut], data[head + cut:]]
    p = FrameParser({"0120", "0118"})
    got = [f for part in parts for f in p.feed(part)]
    assert got == [{"0105": "250314", "0106": "080000", "0118": "5"}]   # never 0120 = 999
    assert p.counts["garbled"] == 1


def test_nan_inf_1e400_and_digit_separators_are_not_numbers_and_a_null_time_drops_the_frame(tmp_path):
    m = tmp_path / "m.toml"
    m.write_text('time = {column = "0150", unit = "s"}\n')
    f = b"".join(b"&&\r\n0120 %s\r\n0118 5\r\n0150 %s\r\n!!\r\n" % (rpm, t) for rpm, t in
                 ((b"60", b"0.5"), (b"nan", b"0.6"), (b"1_5", b"0.7"), (b"1e400", b"0.8"), (b"60", b"nan"),
                  (b"60", b"inf"), (b"-inf", b"0.9"), (b"60", b"1.0")))
    data, names, stats, _ = rows(f, tmp_path, map_path=str(m))
    assert list(data[:, 0]) == pytest.approx([0.5, 0.6, 0.7, 0.8, 0.9, 1.0])
    rpm = data[:, names.index("omega_td_rad_s")] / dc.RPM
    assert rpm[0] == pytest.approx(60.0) and np.isnan(rpm[1:5]).all() and rpm[5] == pytest.approx(60.0)
    assert stats["not_number"] == 6 and stats["no_time"] == 2


def test_one_url_parser_refuses_unicode_digits_and_ports_out_of_range_naming_the_flag():
    from drillcpp.io.wits0_server import parse_tcp
    assert parse_tcp("tcp://rig:5000", "--wits0") == ("rig", 5000)
    assert parse_tcp("tcp://[::1]:5000/", "--wits0") == ("::1", 5000)
    assert io.Wits0Source("tcp://:5000").host == ""                             # loopback at connect
    for url in ("tcp://h:\u00b2", "tcp://h:\u0665", "tcp://h:0", "tcp://h:65536", "tcp://h", "tcp://h:-1"):
        with pytest.raises(dc.InvalidInputError, match="--wits0 .*port") as e:
            io.Wits0Source(url)
        assert e.value.field == "--wits0"
    for url in ("tcp://:\u00b2", "\u00b2", "65536", "tcp://:5_0"):
        with pytest.raises(dc.InvalidInputError, match="--wits0-out .*port"):
            parse_listen(url, "--wits0-out")
    with pytest.raises(dc.InvalidInputError, match="only tcp://"):
        parse_listen("udp://:5000", "--wits0-out")
