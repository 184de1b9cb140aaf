"""WITS0 on the command line, as real subprocesses over 127.0.0.1 (issue 21
part A): replay LOG --wits0-serve read back by estimate --wits0 equals the
batch run on the file; --wits0 - (standard input); --wits0-out clients that
come and go; the C example on the shipped frame file; bad input as one
line and exit 2; Ctrl-C as exit 130."""
import re
import select
import shutil
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

import drillcpp as dc

ROOT = Path(__file__).resolve().parents[1]
CASE = str(ROOT / "cases" / "paper_1750m.toml")
LOG = ROOT / "examples" / "data" / "paper_1750m_si.csv"
FRAMES = ROOT / "examples" / "wits0" / "paper_1750m.wits0"
CLI = [sys.executable, "-m", "drillcpp"]


def cut_log(tmp_path, rows=300):
    p = tmp_path / "log.csv"
    p.write_text("".join(LOG.read_text().splitlines(True)[:rows + 1]))
    return p


def batch(tmp_path, log):
    out = tmp_path / "batch.csv"
    r = subprocess.run(CLI + ["estimate", CASE, "--data", str(log), "-o", str(out)], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    return out.read_text()


def url_from(p, pattern):
    """The tcp://HOST:PORT a child prints on stderr (its first lines)."""
    seen = []
    for _ in range(20):
        line = p.stderr.readline()
        seen.append(line)
        m = re.search(pattern + r" (tcp://[\d.]+:\d+)", line)
        if m:
            return m.group(1)
    raise AssertionError("no url printed: " + "".join(seen))


def test_replay_over_wits0_gives_the_batch_rows(tmp_path):
    log = cut_log(tmp_path)
    want = batch(tmp_path, log)
    rep = subprocess.Popen(CLI + ["replay", str(log), "--wits0-serve", "0", "--speed", "max"],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    url = url_from(rep, "as WITS0 on")
    out = tmp_path / "live.csv"
    # --idle-exit 10, not 2: on a loaded machine (a clean-clone make test beside it) a 2 s pause between
    # frames ended the feed early once, with fewer rows than the batch
    r = subprocess.run(CLI + ["estimate", CASE, "--wits0", url, "-o", str(out), "--idle-exit", "10"],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert rep.wait(timeout=60) == 0 and "replayed 300 frames" in rep.stdout.read()
    assert "300 frames, 300 rows, 0 cut short" in r.stdout and "time sent (0105/0106)" in r.stdout
    assert out.read_text() == want       # every digit: the values go out with repr, the estimates as %.9g


def test_standard_input_and_the_shipped_frame_file(tmp_path):
    want = batch(tmp_path, cut_log(tmp_path))
    with open(FRAMES, "rb") as f:
        r = subprocess.run(CLI + ["estimate", CASE, "--wits0", "-", "-o", "-"], stdin=f, capture_output=True,
                           timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stdout.decode() == want
    assert b"t_s = 0 at 2025-03-14T08:00:00.000Z" in r.stderr


def c_example(tmp_path):
    """examples/wits0_stdin.c built against the installed library (warnings are errors)."""
    cc = shutil.which("cc") or shutil.which("gcc")
    pkg = Path(dc.__file__).parent
    exe = tmp_path / "wits0_stdin"
    lib = next(pkg.glob("libdrillcpp*.so*"))
    subprocess.run([cc, "-std=c99", "-Wall", "-Wextra", "-pedantic", "-Werror", f"-I{pkg}",
                    str(ROOT / "examples" / "wits0_stdin.c"), str(lib), f"-Wl,-rpath,{pkg}", "-lm", "-o", str(exe)],
                   check=True)
    return exe


def test_the_c_example_on_the_shipped_frames_equals_python(tmp_path):
    exe = c_example(tmp_path)
    with open(FRAMES, "rb") as f:
        r = subprocess.run([str(exe), CASE], stdin=f, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0 and "300 frames; 0 cut short" in r.stderr, r.stderr
    got = r.stdout.splitlines()
    est = np.genfromtxt(batch(tmp_path, cut_log(tmp_path)).splitlines(), delimiter=",", names=True)
    cols = ("t_s", "omega_bit_rad_s", "tau_bit_Nm", "mu_static", "mu_kinetic", "a1_N", "a2_Nm")
    want = [",".join("%.9g" % row[c] for c in cols) + ",%d,%d" % (row["health"], row["flags"]) for row in est]
    assert len(got) == 301 and got[1:] == want


def test_the_c_example_refuses_a_directory_bad_dates_and_the_rest_of_a_long_line(tmp_path):
    exe = c_example(tmp_path)
    r = subprocess.run([str(exe), CASE, str(tmp_path)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 1 and "cannot read" in r.stderr, r.stderr        # a directory is no feed of 0 frames
    good = FRAMES.read_bytes().split(b"!!\r\n")[:3]
    bad = [good[1].replace(b"0105250314", b"0105251314"),                    # month 13
           good[1].replace(b"0106080000", b"0106990000"),                    # hour 99
           good[1].replace(b"0105250314", b"01051e20"),                      # a date beyond a long
           good[1].replace(b"0105250314", b"0105inf"),
           good[1].replace(b"0106080000", b"x" * 511 + b"0106080000")]   # the time only at the end of a long line
    feed = b"!!\r\n".join(good + bad) + b"!!\r\n"
    assert feed.count(b"0106") == 8, "the shipped frames changed: fix the replacements"
    r = subprocess.run([str(exe), CASE], input=feed, capture_output=True, timeout=60)
    err = r.stderr.decode()
    assert r.returncode == 0 and "8 frames; 0 cut short, 1 garbled lines, 5 without a time" in err, err
    assert len(r.stdout.splitlines()) == 4                                   # the header and the 3 good frames


def test_estimates_out_to_clients_that_come_and_go(tmp_path):
    log = cut_log(tmp_path)
    rep = subprocess.Popen(CLI + ["replay", str(log), "--wits0-serve", "0", "--speed", "20"],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    feed = url_from(rep, "as WITS0 on")
    est = subprocess.Popen(CLI + ["estimate", CASE, "--wits0", feed, "-o", str(tmp_path / "e.csv"),
                                  "--idle-exit", "10", "--wits0-out", "tcp://:0"],
                           stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    host, port = url_from(est, "serving the estimates on")[6:].split(":")
    for i in range(100):                                    # connect and disconnect in a loop
        c = socket.create_connection((host, int(port)))
        if i % 3 == 0:
            c.recv(100)
        c.close()
    c = socket.create_connection((host, int(port)))
    got = b""
    while got.count(b"!!") < 10:
        got += c.recv(65536)
    frame = got[got.index(b"&&"):got.index(b"!!") + 2].decode()
    for code in ("0141", "0142", "0143", "0144", "0145", "0146", "0147", "0149", "0150", "0105", "0106"):
        assert "\n" + code in frame, (code, frame)
    err = est.communicate(timeout=120)[1]
    c.close()
    assert est.returncode == 0, err
    m = re.search(r"wits0-out tcp://[\d.]+:\d+: (\d+) frame\(s\) to (\d+) client\(s\), (\d+) dropped", err)
    assert m and int(m.group(1)) == 300 and int(m.group(2)) == 101, err
    assert rep.wait(timeout=60) == 0


def one_error(args, *words, stdin=None):
    r = subprocess.run(CLI + args, capture_output=True, text=True, timeout=120, stdin=stdin)
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2, r.stderr
    assert len(lines) == 1 and lines[0].startswith("drillcpp: error:") and "Traceback" not in r.stderr, r.stderr
    for w in words:
        assert w in lines[0], (w, lines[0])


def test_bad_input_is_one_line_naming_the_field_the_value_and_the_mistake(tmp_path):
    one_error(["estimate", CASE, "--wits0", "udp://127.0.0.1:5000", "-o", "-"], "--wits0", "udp", "tcp://HOST:PORT")
    one_error(["estimate", CASE, "--wits0", "tcp://127.0.0.1", "-o", "-"], "--wits0", "no port")
    one_error(["estimate", CASE, "--wits0", str(tmp_path / "no_such_tty"), "-o", "-"], "--wits0", "no_such_tty")
    m = tmp_path / "m.toml"
    m.write_text('torque = {column = "0175", unit = "kN.m"}\n')
    one_error(["estimate", CASE, "--wits0", "-", "--map", str(m), "-o", "-"], "torque.column", "0175", "0150")
    held = socket.create_server(("127.0.0.1", 0))
    port = held.getsockname()[1]
    try:
        one_error(["estimate", CASE, "--wits0", "-", "--wits0-out", f"tcp://:{port}", "-o", "-"],
                  "--wits0-out", str(port), "pick another port", stdin=subprocess.DEVNULL)
        one_error(["replay", str(LOG), "--wits0-serve", str(port)], "--wits0-serve", "pick another port")
    finally:
        held.close()
    one_error(["replay", str(LOG), "--wits0-serve", "0", "--speed", "fast"], "--speed", "fast", "max")
    one_error(["replay", CASE, str(tmp_path), "--wits0-serve", "0"], "FOLDER", "CASE FOLDER -o OUTDIR")
    one_error(["replay", CASE, str(tmp_path)], "CASE FOLDER -o OUTDIR")
    one_error(["estimate", CASE, "-o", "-"], "--data LOG or --wits0 SOURCE")
    one_error(["estimate", CASE, "--wits0", "tcp://no-such-rig.invalid:5000", "-o", "-"], "--wits0",
              "'no-such-rig.invalid' does not resolve")
    one_error(["estimate", CASE, "--wits0", "tcp://127.0.0.1:\u00b2", "-o", "-"], "--wits0", "no port")
    for bad in ("nan", "0", "-5"):
        one_error(["estimate", CASE, "--wits0", "-", "--idle-exit", bad, "-o", "-"], "--idle-exit", "above 0",
                  stdin=subprocess.DEVNULL)


def test_ctrl_c_on_a_feed_that_never_answers_is_interrupted_exit_130(tmp_path):
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()                                             # nothing listens there: it keeps reconnecting
    p = subprocess.Popen(CLI + ["estimate", CASE, "--wits0", f"tcp://127.0.0.1:{port}", "-o", str(tmp_path / "e.csv")],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    ready = select.select([p.stderr], [], [], 60)[0]       # no readline that can hang
    line = p.stderr.readline() if ready else ""            # it is up: its first retry warning
    if not ready:
        p.kill()
    assert "cannot connect" in line, line
    time.sleep(0.3)
    p.send_signal(signal.SIGINT)
    err = p.communicate(timeout=60)[1]
    assert p.returncode == 130 and err.strip().endswith("drillcpp: interrupted") and "Traceback" not in err, err


def test_sigterm_on_a_live_wits0_feed_saves_the_state_exit_143(tmp_path):
    srv = socket.create_server(("127.0.0.1", 0))
    port = srv.getsockname()[1]
    frames = FRAMES.read_bytes().split(b"!!\r\n")[:50]
    state = tmp_path / "obs.state"
    p = subprocess.Popen(CLI + ["estimate", CASE, "--wits0", f"tcp://127.0.0.1:{port}", "-o", "-",
                                "--state", str(state)], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    conn, _ = srv.accept()
    conn.sendall(b"!!\r\n".join(frames) + b"!!\r\n")
    lines = [p.stdout.readline() for _ in range(51)]       # the header and a row per frame, flushed
    assert lines[0].startswith("t_s,") and all(ln.strip() for ln in lines)
    p.send_signal(signal.SIGTERM)
    err = p.communicate(timeout=60)[1]
    conn.close()
    srv.close()
    assert p.returncode == 143 and "drillcpp: terminated" in err, err
    assert state.is_file() and state.stat().st_size > 0
    with dc.Observer(dc.Case.load(CASE)) as obs:
        obs.load(state.read_bytes())
        assert obs.last_time == pytest.approx(4.9)          # the 50th frame's time: saved after its row
