"""`drillcpp dashboard`: a local web page a driller watches while the observer
runs (docs/DASHBOARD.md).

run() serves the page and runs estimate_file over the source with a
DashboardFeed as its sink: the data path is estimate_file's (a followed CSV
file; a replay is a log played into a growing file and followed the same
way), so any source estimate_file reads is one more option here. The
estimate runs in the calling (main) thread, so Ctrl-C stops it as it stops
`drillcpp estimate`; the HTTP server (the standard library's
ThreadingHTTPServer) answers in its own threads, each poll a copy of the
feed's bounded store taken under its lock and written to the socket
outside it, with a socket timeout: a slow or stalled browser holds only its
own thread, never the estimate.

The page (dashboard_static/: index.html, dashboard.js, dashboard.css) polls
GET /data?since=SEQ&f=REV every 250 ms; its plots are plotly.js, served from the
plotly package's own copy (plotly/package_data/plotly.min.js), so the page
needs no network. Bound to 127.0.0.1 unless --host names another address
and --allow-remote says so."""
from __future__ import annotations

import dataclasses
import errno
import importlib.util
import ipaddress
import os
import socket
import tempfile
import threading
import time
from collections.abc import Callable
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any
from urllib.parse import parse_qs, urlsplit

from . import io
from ._ffi import DrillcppError, InvalidInputError, MissingDependencyError
from .case import Case
from .dashboard_feed import DashboardFeed
from .dashboard_replay import Replay
from .estimate import estimate_file
from .formation import parse_bin

STATIC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "dashboard_static")
TYPES = {".html": "text/html; charset=utf-8", ".js": "text/javascript; charset=utf-8",
         ".css": "text/css; charset=utf-8", ".txt": "text/plain; charset=utf-8"}
#: Seconds a client's socket may block a read or write before its thread gives up on it.
CLIENT_TIMEOUT_S = 5.0
#: Requests answered at once; more are refused at once (503), never queued on the estimate.
MAX_CLIENTS = 32
DEFAULT_PORT = 8050


def plotly_js() -> str:
    """The path of plotly.js as the plotly package ships it (not imported: only its file is served)."""
    spec = importlib.util.find_spec("plotly")
    path = os.path.join(os.path.dirname(spec.origin), "package_data", "plotly.min.js") if spec and spec.origin \
        else None
    if not path or not os.path.isfile(path):
        raise MissingDependencyError("the dashboard's plots need plotly's plotly.min.js: pip install plotly "
                                     "(or pip install 'drillcpp[dashboard]')")
    return path


def is_loopback(host: str, infos: list | None = None) -> bool:
    """Whether every address host names is this machine's loopback (127.0.0.0/8, ::1)."""
    infos = socket.getaddrinfo(host, None, type=socket.SOCK_STREAM) if infos is None else infos
    return all(ipaddress.ip_address(i[4][0].split("%")[0]).is_loopback for i in infos)


def check_host(host: str, allow_remote: bool) -> str:
    """The address to bind: refuses one that is not this machine's loopback unless allow_remote."""
    try:
        infos = socket.getaddrinfo(host, None, type=socket.SOCK_STREAM)
    except (socket.gaierror, UnicodeError) as e:
        raise InvalidInputError(f"--host {host!r}: not an address or a name this machine resolves ({e}): a typo? "
                                f"127.0.0.1 is this machine only", field="host") from None
    if not is_loopback(host, infos) and not allow_remote:
        raise InvalidInputError(f"--host {host}: serves the dashboard beyond this machine (the page has no login "
                                f"and no encryption): add --allow-remote to mean it, or leave --host out for "
                                f"127.0.0.1", field="host")
    return host


class _Handler(BaseHTTPRequestHandler):
    server: "DashboardServer"
    timeout = CLIENT_TIMEOUT_S
    server_version = "drillcpp-dashboard"

    def log_message(self, fmt: str, *args: Any) -> None:  # no line per request on stderr
        pass

    def _send(self, code: int, body: bytes, ctype: str, cache: bool = False) -> None:
        self.send_response(code)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "max-age=3600" if cache else "no-store")
        self.send_header("X-Content-Type-Options", "nosniff")
        self.end_headers()
        if self.command != "HEAD":
            self.wfile.write(body)

    def do_GET(self) -> None:
        url = urlsplit(self.path)
        try:
            if url.path == "/data":
                q = parse_qs(url.query)
                try:
                    since, frev = int(q.get("since", ["0"])[0]), int(q.get("f", ["-1"])[0])
                except ValueError:
                    return self._send(400, b'{"error": "since and f must be whole numbers"}', "application/json")
                body = self.server.feed.snapshot(since, frev).encode()
                return self._send(200, body, "application/json")
            name = "index.html" if url.path in ("/", "/index.html") else url.path[len("/static/"):] \
                if url.path.startswith("/static/") else None
            body_path = self.server.files.get(name) if name else None
            if body_path is None:
                return self._send(404, b"not found\n", TYPES[".txt"])
            with open(body_path, "rb") as f:
                body = f.read()
            self._send(200, body, TYPES.get(os.path.splitext(name)[1], "application/octet-stream"),
                       cache=name != "index.html")
        except (BrokenPipeError, ConnectionResetError, socket.timeout):
            pass  # the client went away or stalled: its thread ends, nothing else waits on it

    do_HEAD = do_GET


class DashboardServer(ThreadingHTTPServer):
    """The page, its files and /data (the feed's snapshot) on host:port (port 0: a free one)."""

    daemon_threads = True

    def __init__(self, feed: DashboardFeed, host: str = "127.0.0.1", port: int = DEFAULT_PORT,
                 plotly_path: str | None = None):
        self.feed = feed
        self.files = {n: os.path.join(STATIC, n) for n in os.listdir(STATIC)
                      if os.path.isfile(os.path.join(STATIC, n))}
        self.files["plotly.min.js"] = plotly_path or plotly_js()
        self._slots = threading.BoundedSemaphore(MAX_CLIENTS)
        if not (isinstance(port, int) and 0 <= port <= 65535):
            raise InvalidInputError(f"--port {port}: a TCP port is a number in 0..65535 (0: any free port)",
                                    field="port")
        self.address_family = socket.AF_INET6 if ":" in host else socket.AF_INET
        try:
            super().__init__((host, port), _Handler)
        except OSError as e:
            raise InvalidInputError(_bind_error(e, host, port), field="port") from None

    @property
    def url(self) -> str:
        host, port = self.server_address[:2]
        return f"http://{'[' + host + ']' if ':' in host else host}:{port}/"

    def process_request(self, request: Any, client_address: Any) -> None:
        if not self._slots.acquire(blocking=False):
            try:
                request.sendall(b"HTTP/1.0 503 Service Unavailable\r\nContent-Length: 0\r\n\r\n")
            except OSError:
                pass
            self.shutdown_request(request)
            return
        super().process_request(request, client_address)

    def process_request_thread(self, request: Any, client_address: Any) -> None:
        try:
            request.settimeout(CLIENT_TIMEOUT_S)
            super().process_request_thread(request, client_address)
        finally:
            self._slots.release()

    def handle_error(self, request: Any, client_address: Any) -> None:
        pass  # a client's failure is the client's: no traceback on the driller's terminal

    def start(self) -> threading.Thread:
        t = threading.Thread(target=self.serve_forever, kwargs={"poll_interval": 0.2}, name="drillcpp-dashboard",
                             daemon=True)
        t.start()
        return t

    def stop(self) -> None:
        self.shutdown()
        self.server_close()


def _bind_error(e: OSError, host: str, port: int) -> str:
    if e.errno == errno.EADDRINUSE:
        return (f"--port {port}: the port is in use on {host} (another dashboard or server?): give another "
                f"--port, or --port 0 for any free one")
    if e.errno == errno.EACCES:
        return f"--port {port}: a port below 1024 needs root: give a port from 1024 up (default {DEFAULT_PORT})"
    if e.errno == errno.EADDRNOTAVAIL:
        return (f"--host {host}: no interface of this machine has that address (a typo? 127.0.0.1 is this "
                f"machine only)")
    return f"--host {host} --port {port}: cannot listen there: {e.strerror or e}"


def _log_map(case: Case, case_path: str, channel_map: str | None) -> io.ChannelMap:
    """The channel map estimate_file reads the log with (the case's [log], then --map): a replay takes the
    log's times through it."""
    cmap = io.case_log_map(case, f"case {case_path}") or io.ChannelMap()
    cmap = cmap.merged(io.load_map(channel_map, io.RIG_CHANNELS) if isinstance(channel_map, str) else channel_map)
    return dataclasses.replace(cmap, entries={k: v for k, v in cmap.entries.items() if k in io.LOG_CHANNELS})


def run(case_path: str, *, follow: str | None = None, replay: str | None = None, wits0: Any = None,
        speed: float = 1.0,
        channel_map: str | None = None, host: str = "127.0.0.1", port: int = DEFAULT_PORT,
        allow_remote: bool = False, lost_after_s: float = 10.0, idle_exit_s: float | None = None,
        out_path: str | None = None, formation_bin: str | None = None,
        ready: Callable[[str], Any] = print, warn: Callable[[str], Any] | None = None,
        done: Callable[[dict], Any] | None = None) -> None:
    """Serves the dashboard of the observer over the source (follow: a CSV file being appended to; replay: a
    CSV log played at speed x real time; wits0: a live WITS0 feed, an io.Wits0Source) until interrupted
    (KeyboardInterrupt). ready(url) once the page is up; done(summary) when the feed ends (estimate_file's
    summary; the page stays up)."""
    if sum(x is not None for x in (follow, replay, wits0)) != 1:
        raise InvalidInputError("dashboard: give one source, --follow FILE, --replay LOG or --wits0 SOURCE")
    src = follow if follow is not None else replay if replay is not None else wits0.url
    flag = "--follow" if follow is not None else "--replay" if replay is not None else "--wits0"
    if wits0 is None and not os.path.isfile(src):
        what = "is a directory: give a log file" if os.path.isdir(src) else "does not exist (a typo, or the " \
            "rig's export not started yet?)"
        raise InvalidInputError(f"{flag} {src}: the file {what}", field=flag[2:])
    if not (isinstance(lost_after_s, (int, float)) and 0 < lost_after_s <= 86400):
        raise InvalidInputError(f"--lost-after {lost_after_s}: the feed is marked lost after this many seconds "
                                f"without a row; give a number in (0, 86400]", field="lost-after")
    check_host(host, allow_remote)
    case = Case.load(case_path)
    radius = case.bit.radius_m if case.bit.is_set("radius_m") else None
    bin_m = parse_bin(formation_bin) if formation_bin is not None else 0.5
    feed = DashboardFeed(radius, bin_m, lost_after_s,
                         meta={"case": os.path.basename(case_path), "source": f"{flag[2:]} {os.path.basename(src)}"})
    plotly_path = plotly_js()
    tmp = player = None
    try:
        if replay is not None:
            tmp = tempfile.TemporaryDirectory(prefix="drillcpp-replay-")
            player = Replay(replay, os.path.join(tmp.name, os.path.basename(replay)),
                            _log_map(case, case_path, channel_map), speed, warn)
        server = DashboardServer(feed, host, port, plotly_path)
        try:
            if not is_loopback(host) and warn:
                warn(f"--allow-remote: the dashboard is served on {host} to the network, with no login and no "
                     f"encryption: anyone who reaches the port sees the well's data")
            server.start()
            ready(server.url)
            if player is not None:
                player.start()
                data, idle = player.out_path, player.idle_exit_s
            else:
                data, idle = (follow, idle_exit_s) if wits0 is None else (wits0.url, wits0.idle_exit_s)
            try:
                if wits0 is not None:  # the feed's own reader: frames to rows (drillcpp.io.wits0)
                    summary = estimate_file(case_path, data, out_path or os.devnull, sinks=[feed.sink], warn=warn,
                                            wits0=wits0)
                else:
                    summary = estimate_file(case_path, data, out_path or os.devnull, channel_map=channel_map,
                                            follow=io.Follow(poll_s=0.05, idle_exit_s=idle), sinks=[feed.sink],
                                            warn=warn)
            except DrillcppError as e:
                feed.end(str(e), error=True)
                raise
            why = ("the replay ended" if player is not None else "the WITS0 feed ended" if wits0 is not None
                   else f"no new line for {idle:g} s")
            if player is not None and player.error:
                why = f"the replay stopped: {player.error}"
            feed.end(why)
            if done:
                done(summary if out_path else {**summary, "out_path": "the page only (-o EST.csv keeps them)"})
            while True:  # the page stays up until Ctrl-C
                time.sleep(0.5)
        finally:
            server.stop()
    finally:
        if player is not None:
            player.stop()
        if tmp is not None:
            tmp.cleanup()
