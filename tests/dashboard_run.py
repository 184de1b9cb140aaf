"""Helpers of the dashboard tests and of bench/dashboard_screenshot.py: `drillcpp
dashboard` as a real subprocess on a free loopback port (--port 0: the URL is
read from its first line), and headless Chromium through selenium."""
from __future__ import annotations

import os
import queue
import shutil
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CASE = ROOT / "cases" / "paper_1750m.toml"
LOG = ROOT / "examples" / "data" / "paper_1750m_si.csv"


class Dashboard:
    """`python -m drillcpp dashboard ARGS --port 0` in a subprocess; url once it serves."""

    def __init__(self, *args: str, timeout: float = 30.0):
        self.p = subprocess.Popen([sys.executable, "-m", "drillcpp", "dashboard", *args, "--port", "0"],
                                  stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT)
        self.lines: queue.Queue = queue.Queue()
        threading.Thread(target=self._read, daemon=True).start()
        self.url = None
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            try:
                line = self.lines.get(timeout=0.2)
            except queue.Empty:
                if self.p.poll() is not None:
                    break
                continue
            if line.startswith("dashboard: http://"):
                self.url = line.split()[1]
                return
        self.stop()
        raise RuntimeError(f"the dashboard did not start: rc {self.p.returncode}, stderr {self.p.stderr.read()!r}")

    def _read(self) -> None:
        for line in self.p.stdout:
            self.lines.put(line)

    def interrupt(self, timeout: float = 15.0) -> tuple[int, str]:
        """Ctrl-C (SIGINT): the exit code and stderr."""
        self.p.send_signal(signal.SIGINT)
        try:
            _, err = self.p.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            self.p.kill()
            _, err = self.p.communicate()
        return self.p.returncode, err

    def stop(self) -> None:
        if self.p.poll() is None:
            self.p.kill()
        self.p.communicate()


def chromium_paths() -> tuple[str | None, str | None]:
    return (shutil.which("chromium") or shutil.which("chromium-browser"), shutil.which("chromedriver"))


def browser(width: int = 1400, height: int = 1100):
    """Headless Chromium (Debian's chromium and chromium-driver) through selenium."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    binary, driver = chromium_paths()
    opts = webdriver.ChromeOptions()
    opts.binary_location = binary
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
              f"--window-size={width},{height}", "--no-first-run", "--disable-extensions"):
        opts.add_argument(a)
    os.environ.setdefault("SE_AVOID_STATS", "true")
    return webdriver.Chrome(service=Service(driver), options=opts)


def page_state(drv) -> dict:
    """What the page shows: the badge, the feed, the point counter, the points in the speed plot."""
    return drv.execute_script("""
        const gd = document.getElementById('plot-rpm');
        return {badge: document.getElementById('badge').dataset.badge,
                feed: document.getElementById('feed').textContent,
                counter: Number(document.getElementById('points').dataset.count),
                plotted: gd && gd.data ? Math.max(...gd.data.map(d => d.x ? d.x.length : 0)) : -1,
                frames: window.drillcppDashboard ? window.drillcppDashboard.frames : -1,
                at: performance.now() / 1000};""")


def wait_for(drv, test, timeout: float, step: float = 0.2) -> dict:
    """The page's state once test(state) holds; AssertionError with the last state after timeout."""
    deadline = time.monotonic() + timeout
    s = page_state(drv)
    while time.monotonic() < deadline:
        s = page_state(drv)
        if test(s):
            return s
        time.sleep(step)
    raise AssertionError(f"the page did not get there in {timeout} s: {s}")
