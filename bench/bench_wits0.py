#!/usr/bin/env python3
"""WITS0 under load (`make bench`; docs/WITS0.md "Load"): a 100 Hz log of the
paper case (drillcpp simulate, 600 s) played by `drillcpp replay LOG
--wits0-serve 0 --speed 10` (1000 frames/s, 60 s of wall time) into
`drillcpp estimate --wits0 tcp://... --wits0-out tcp://:0`, with two clients
reading the estimates. A tap (a second client of the replay) stamps each
input frame's arrival; each output client stamps each estimate frame's
arrival; the latency of a frame is the one minus the other (same t_s).
Reports the frames lost on input (must be 0), the estimator's RSS at the
start and the end, and the latency p50/p99. --quick: 60 s of log (6 s).

    .venv/bin/python bench/bench_wits0.py [--quick]"""
import os
import re
import socket
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CASE = str(ROOT / "cases" / "paper_1750m.toml")
CLI = [sys.executable, "-m", "drillcpp"]
SPEED = 10.0


class Reader(threading.Thread):
    """A client that reads frames and stamps each one's arrival by its time item."""

    def __init__(self, url, key):
        super().__init__(daemon=True)
        host, port = url[6:].split(":")
        self.sock = socket.create_connection((host, int(port)))
        self.key, self.arrivals, self.frames = key, {}, 0
        self.pattern = re.compile(rb"(?:^|\n)" + key.encode() + rb"([^\r\n]*)")

    def run(self):
        buf, first = b"", None
        while True:
            try:
                data = self.sock.recv(1 << 16)
            except OSError:
                return
            if not data:
                return
            now = time.perf_counter()
            buf += data
            *done, buf = buf.split(b"!!\r\n")
            for f in done:
                self.frames += 1
                m = self.pattern.search(f)
                if m is None:
                    continue
                if self.key == "0106":
                    hms = m.group(1).decode()
                    t = int(hms[:2]) * 3600 + int(hms[2:4]) * 60 + float(hms[4:])
                    first = t if first is None else first
                    t = round(t - first, 4)
                else:
                    t = round(float(m.group(1)), 4)
                self.arrivals.setdefault(t, now)


def rss_kb(pid):
    try:
        return int(re.search(r"VmRSS:\s+(\d+)", Path(f"/proc/{pid}/status").read_text()).group(1))
    except (OSError, AttributeError):
        return None


def url_from(stream, pattern):
    for _ in range(50):
        m = re.search(pattern + r" (tcp://[\d.]+:\d+)", stream.readline())
        if m:
            return m.group(1)
    raise SystemExit(f"bench_wits0: no '{pattern}' line")


def main(quick=False):
    duration = 60.0 if quick else 600.0
    with tempfile.TemporaryDirectory() as d:
        log = Path(d) / "log100hz.csv"
        subprocess.run(CLI + ["simulate", CASE, "-o", str(log), "--duration", str(duration)], check=True,
                       capture_output=True)
        rep = subprocess.Popen(CLI + ["replay", str(log), "--wits0-serve", "0", "--speed", str(SPEED),
                                      "--clients", "2"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        feed = url_from(rep.stderr, "as WITS0 on")
        est = subprocess.Popen(CLI + ["estimate", CASE, "--wits0", feed, "-o", str(Path(d) / "est.csv"),
                                      "--idle-exit", "3", "--wits0-out", "tcp://:0"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        out = url_from(est.stderr, "serving the estimates on")
        clients = [Reader(out, "0150"), Reader(out, "0150")]
        for c in clients:
            c.start()
        time.sleep(0.5)
        tap = Reader(feed, "0106")                     # the replay starts when the estimator and the tap are in
        tap.start()
        rss = []
        while est.poll() is None:
            rss.append(rss_kb(est.pid))
            time.sleep(1.0)
        err = est.stderr.read()
        summary = est.stdout.read()
        rep.wait(60)
        replayed = int(re.search(r"replayed (\d+) frames", rep.stdout.read()).group(1))
        for c in clients:
            c.join(5)
    m = re.search(r"wits0: (\d+) frames, (\d+) rows", summary)
    got = int(m.group(1)) if m else -1
    drop = re.search(r"wits0-out: (\d+) frames, (\d+) dropped", summary)
    lat = []
    for c in clients:
        lat += [c.arrivals[t] - tap.arrivals[t] for t in c.arrivals if t in tap.arrivals]
    lat = np.array(lat) * 1e3
    rss = [r for r in rss if r]
    start = rss[min(2, len(rss) - 1)] if rss else 0   # after start-up (the library loaded, the observer made)
    lost = replayed - got
    print(f"wits0 bench: {duration:.0f} s of a 100 Hz log at {SPEED:g}x ({replayed} frames in, "
          f"{1e-3 * len(tap.arrivals) / max(1e-9, duration / SPEED):.2f} k frames/s); load average "
          f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print(f"  frames lost on input: {lost} (estimator read {got} of {replayed})")
    print(f"  output clients: {[c.frames for c in clients]} frames; server dropped "
          f"{drop.group(2) if drop else '?'}")
    print(f"  estimator RSS: start {start / 1024:.1f} MiB, end {rss[-1] / 1024 if rss else 0:.1f} MiB, "
          f"max {max(rss) / 1024 if rss else 0:.1f} MiB; by quarter of the run: "
          f"{', '.join(f'{rss[int(q * (len(rss) - 1))] / 1024:.1f}' for q in (0.25, 0.5, 0.75)) if rss else '-'} MiB")
    if len(lat):
        print(f"  latency per frame (input frame in -> estimate frame out): p50 {np.percentile(lat, 50):.2f} ms, "
              f"p99 {np.percentile(lat, 99):.2f} ms, max {lat.max():.1f} ms ({len(lat)} frames)")
    if lost != 0 or est.returncode != 0:
        print(err[-2000:], file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main("--quick" in sys.argv[1:]))
