"""A WITS0 frame server (FrameServer): one thread accepts up to MAX_CLIENTS
clients (more are refused: closed at once, counted) and writes to them; publish(frame) queues a frame for every client
and never blocks on one (a client's queue is bounded: when it is full the
frame is dropped for that client and counted), unless the server was made
with block=True (replay: the player waits for the slowest client)."""
from __future__ import annotations

import collections
import re
import selectors
import socket
import threading
import time
from typing import Any

from .._ffi import InvalidInputError

#: Frames queued per client before its new frames are dropped (about 10 s at 100 Hz).
QUEUE_FRAMES = 1000
#: Clients served at once; a connection beyond them is closed at once and counted (refused).
MAX_CLIENTS = 64
ACCEPT_PAUSE_S = 0.05    # after accept() fails (EMFILE: out of file descriptors): not a busy loop


def parse_tcp(url: str, flag: str, listen: bool = False) -> tuple[str, int]:
    """(host, port) of tcp://HOST:PORT, the one parser of --wits0 (a client: port 1..65535, the host as
    given) and of the servers' flags (listen: also tcp://:PORT or a bare PORT, port 0 a free one, the host
    loopback unless given). InvalidInputError naming flag otherwise."""
    s = str(url).strip()
    scheme, sep, rest = s.partition("://")
    if sep and scheme.lower() != "tcp":
        raise InvalidInputError(f"{flag} {url!r}: only tcp:// is served (tcp://:PORT or tcp://HOST:PORT)" if listen
                                else f"{flag} {url!r}: scheme {scheme!r} is not served: tcp://HOST:PORT, '-' "
                                f"(standard input) or a serial device path", field=flag)
    host, colon, port = (rest if sep else s).rstrip("/").rpartition(":")   # no colon: all of it the port
    low = 0 if listen else 1
    if not (colon or listen) or not re.fullmatch(r"[0-9]+", port) or not low <= int(port) <= 65535:
        raise InvalidInputError(f"{flag} {url!r}: the port must be a number in 0..65535 (tcp://:5001 serves on "
                                f"127.0.0.1 port 5001; tcp://0.0.0.0:5001 on every interface)" if listen
                                else f"{flag} {url!r}: no port, or not one in 1..65535 (tcp://HOST:PORT, e.g. "
                                f"tcp://127.0.0.1:5000)", field=flag)
    host = host.strip("[]")
    return (host or "127.0.0.1") if listen else host, int(port)


def parse_listen(url: str, flag: str) -> tuple[str, int]:
    """(host, port) to serve on: parse_tcp(url, flag, listen=True)."""
    return parse_tcp(url, flag, listen=True)


class _Client:
    def __init__(self, sock: socket.socket, addr: Any):
        self.sock, self.addr = sock, addr
        self.queue: collections.deque[bytes] = collections.deque()
        self.out = b""
        self.dropped = 0
        self.sent = 0
        self.last_progress = time.monotonic()


class FrameServer:
    """Serves frames on host:port (bind errors: InvalidInputError naming flag).
    publish() from any thread; close() stops the thread and the clients.
    Counts: published, clients (served in all), dropped (frames not sent to a
    slow client, summed over clients), disconnected, refused (connections
    beyond max_clients)."""

    def __init__(self, host: str, port: int, flag: str = "--wits0-out", queue_frames: int = QUEUE_FRAMES,
                 block: bool = False, stall_s: float = 10.0, max_clients: int = MAX_CLIENTS):
        self.flag, self.queue_frames, self.block, self.stall_s = flag, queue_frames, block, stall_s
        self.max_clients = max_clients
        self.lsock = socket.socket(socket.AF_INET6 if ":" in host else socket.AF_INET, socket.SOCK_STREAM)
        self.lsock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            self.lsock.bind((host, port))
            self.lsock.listen(64)
        except OSError as e:
            self.lsock.close()
            why = " (another drillcpp or server on it? pick another port)" if e.errno == 98 else ""
            raise InvalidInputError(f"{flag} tcp://{host}:{port}: cannot listen: {e.strerror}{why}",
                                    field=flag) from None
        self.lsock.setblocking(False)
        self.host, self.port = host, self.lsock.getsockname()[1]
        self.clients: list[_Client] = []
        self.lock = threading.Condition()
        self.published = self.served = self.dropped = self.disconnected = self.refused = 0
        self._stop = False
        self._wake_r, self._wake_w = socket.socketpair()
        self._wake_r.setblocking(False)
        self._wake_w.setblocking(False)
        self.thread = threading.Thread(target=self._loop, name=f"wits0 server :{self.port}", daemon=True)
        self.thread.start()

    # ------------------------------------------------------------ public ----
    def publish(self, frame: bytes) -> None:
        """Queues frame for every client connected (dropped for a client whose queue is full)."""
        with self.lock:
            self.published += 1
            for c in list(self.clients):  # lock.wait() below lets _drop change the list
                if self.block:
                    while len(c.queue) >= self.queue_frames and c in self.clients and not self._stop:
                        self.lock.wait(0.1)
                if len(c.queue) >= self.queue_frames:
                    c.dropped += 1
                    self.dropped += 1
                else:
                    if not c.queue and not c.out:  # data pending from now: the stall clock starts here
                        c.last_progress = time.monotonic()
                    c.queue.append(frame)
        self._wake()

    def wait_clients(self, n: int, timeout: float | None = None) -> bool:
        """Waits until n clients are connected (False after timeout)."""
        end = None if timeout is None else time.monotonic() + timeout
        with self.lock:
            while len(self.clients) < n:
                left = None if end is None else end - time.monotonic()
                if left is not None and left <= 0:
                    return False
                self.lock.wait(0.1 if left is None else min(0.1, left))
        return True

    def drain(self, timeout: float = 10.0) -> None:
        """Waits until every client's queue is sent (or timeout)."""
        end = time.monotonic() + timeout
        with self.lock:
            while any(c.queue or c.out for c in self.clients) and time.monotonic() < end:
                self.lock.wait(0.05)

    def stats(self) -> dict[str, int]:
        with self.lock:
            return {"published": self.published, "clients": self.served, "connected": len(self.clients),
                    "dropped": self.dropped, "disconnected": self.disconnected, "refused": self.refused}

    def close(self) -> None:
        with self.lock:
            self._stop = True
            self.lock.notify_all()
        self._wake()
        self.thread.join(5.0)
        for c in self.clients:
            c.sock.close()
        self.lsock.close()
        self._wake_r.close()
        self._wake_w.close()

    # ------------------------------------------------------------ thread ----
    def _wake(self) -> None:
        try:
            self._wake_w.send(b"x")
        except OSError:
            pass  # already awake (its buffer full) or closed

    def _loop(self) -> None:
        sel = selectors.DefaultSelector()
        sel.register(self.lsock, selectors.EVENT_READ, "accept")
        sel.register(self._wake_r, selectors.EVENT_READ, "wake")
        registered: dict[_Client, int] = {}
        while True:
            with self.lock:
                if self._stop:
                    break
                clients = list(self.clients)
            for c in clients:  # write interest only while there is something to send
                want = selectors.EVENT_READ | (selectors.EVENT_WRITE if c.queue or c.out else 0)
                if registered.get(c) != want:
                    sel.modify(c.sock, want, c) if c in registered else sel.register(c.sock, want, c)
                    registered[c] = want
            for key, ev in sel.select(0.5):
                if key.data == "accept":
                    self._accept()
                elif key.data == "wake":
                    try:
                        while self._wake_r.recv(4096):
                            pass
                    except OSError:
                        pass
                else:
                    c = key.data
                    if ev & selectors.EVENT_READ and not self._readable(c):
                        self._drop(c, sel, registered)
                        continue
                    if ev & selectors.EVENT_WRITE and not self._send(c):
                        self._drop(c, sel, registered)
            if self.block:  # replay: a client that takes nothing for stall_s is let go
                now = time.monotonic()
                for c in list(registered):
                    if (c.queue or c.out) and now - c.last_progress > self.stall_s:
                        self._drop(c, sel, registered)
        sel.close()

    def _accept(self) -> None:
        while True:
            try:
                sock, addr = self.lsock.accept()
            except (BlockingIOError, InterruptedError):
                return
            except OSError:      # out of file descriptors, say: the listener stays readable
                time.sleep(ACCEPT_PAUSE_S)
                return
            with self.lock:
                if len(self.clients) >= self.max_clients:
                    self.refused += 1
                    sock.close()
                    continue
            sock.setblocking(False)
            with self.lock:
                self.clients.append(_Client(sock, addr))
                self.served += 1
                self.lock.notify_all()

    def _readable(self, c: _Client) -> bool:
        """Reads (and ignores) what a client sends; False when it has closed."""
        try:
            return bool(c.sock.recv(4096))
        except (BlockingIOError, InterruptedError):
            return True
        except OSError:
            return False

    def _send(self, c: _Client) -> bool:
        while True:
            if not c.out:
                with self.lock:
                    if not c.queue:
                        self.lock.notify_all()
                        return True
                    c.out = b"".join(c.queue.popleft() for _ in range(min(len(c.queue), 64)))
                    self.lock.notify_all()
            try:
                n = c.sock.send(c.out)
            except (BlockingIOError, InterruptedError):
                return True
            except OSError:
                return False
            c.out = c.out[n:]
            c.sent += n
            c.last_progress = time.monotonic()

    def _drop(self, c: _Client, sel: selectors.BaseSelector, registered: dict) -> None:
        if c in registered:
            sel.unregister(c.sock)
            del registered[c]
        c.sock.close()
        with self.lock:
            if c in self.clients:
                self.clients.remove(c)
                self.disconnected += 1
                self.dropped += len(c.queue)  # queued for it, never sent
            self.lock.notify_all()
