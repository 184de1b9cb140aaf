"""The command line's WITS0 parts (docs/WITS0.md), for cli.py: estimate
--wits0 SOURCE / --wits0-out URL (estimate), replay LOG --wits0-serve PORT
(replay) and their options. It prints nothing itself: its lines (the counts
of the feed and of the served frames) go through cli.py's say(text, err);
nothing else imports it."""
from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import Any

from . import io, wits0_out
from ._ffi import InvalidInputError
from .estimate import estimate_file
from .plotting import check_plot_path


def estimate(args: argparse.Namespace, progress: Any, estimate_line: Callable[[dict], str],
             say: Callable[[str, bool], Any]) -> int:
    """estimate --wits0 SOURCE (a live WITS0 feed) and/or --wits0-out URL (the estimates served as frames)."""
    for flag, value in (("--windows", args.windows), ("--broomstick", args.broomstick),
                        ("--scheduler", args.scheduler), ("--workers", args.workers)):
        if value:
            raise InvalidInputError(f"{flag} is not for a live feed: --wits0 and --wits0-out run the observer on one "
                                    f"feed, row by row")
    if args.path == "operating-points":
        raise InvalidInputError("--path operating-points needs a whole log (--data): --wits0 and --wits0-out run "
                                "the observer row by row")
    check_plot_path(args.plot)
    check_plot_path(args.formation_plot)
    src = io.Wits0Source(args.wits0, units=args.wits0_units, map_path=args.map, time=args.wits0_time,
                         idle_exit_s=args.idle_exit) if args.wits0 else None
    follow = io.Follow(idle_exit_s=args.idle_exit) if args.follow else None
    out = wits0_out.Wits0Out(args.wits0_out, args.case, args.wits0_units,
                             origin=lambda: src.origin if src else None) if args.wits0_out else None
    if out is not None:
        say(f"drillcpp: wits0-out: serving the estimates on {out.url}", True)
    stats = None
    try:
        s = estimate_file(args.case, args.wits0 or args.data, args.output, args.plot,
                          progress=progress, channel_map=None if src else args.map, units=args.units,
                          state_path=args.state, follow=follow, formation_path=args.formation_log,
                          formation_bin=args.formation_bin, formation_plot=args.formation_plot,
                          state_every=args.state_every, sinks=[out] if out else (), wits0=src)
    except InvalidInputError:
        if src is not None and src.stats and not src.stats["frames"]:
            src.stats = {}  # refused before its first frame (a host that does not resolve): the error line alone
        raise
    finally:
        if src is not None and src.stats:
            say(f"drillcpp: {src.stats['summary']}", True)
        if out is not None:
            stats = out.close()
            say(f"drillcpp: wits0-out {out.url}: {stats['published']} frame(s) to {stats['clients']} client(s), "
                f"{stats['dropped']} dropped (slow or gone clients)", True)
    line = estimate_line(s)
    if src is not None:
        w = src.stats
        line += (f"; wits0: {w['frames']} frames, {w['rows']} rows, {w['cut_short'] + w['partial']} cut short, "
                 f"{w['garbled']} garbled lines, {w['unknown']} unknown items, time {w['time_source']}")
    if stats is not None:
        line += f"; wits0-out: {stats['published']} frames, {stats['dropped']} dropped"
    say(line, args.output == "-")
    return 0


def replay(args: argparse.Namespace, say: Callable[[str, bool], Any]) -> int:
    """replay LOG --wits0-serve PORT: the log played as a rig's WITS0 source."""
    for flag, value in (("FOLDER", args.folder), ("-o", args.output), ("--scheduler", args.scheduler),
                        ("--workers", args.workers)):
        if value is not None:
            raise InvalidInputError(f"replay LOG --wits0-serve PORT takes one log and no case: {flag} "
                                    f"({value!r}) is for replay CASE FOLDER -o OUTDIR")
    speed_text = (args.speed or "1").strip().lower()
    try:
        speed = 0.0 if speed_text == "max" else float(speed_text)
    except ValueError:
        raise InvalidInputError(f"--speed {args.speed!r} is not a number: a factor of real time (10: ten times "
                                f"as fast), or 0 or max (as fast as the client reads)", field="--speed") from None
    s = wits0_out.replay_serve(args.case, args.wits0_serve, speed, args.map, args.wits0_units, args.clients or 1,
                               warn=lambda m: say(f"drillcpp: warning: {m}", True),
                               ready=lambda url: say(f"drillcpp: replay: serving {args.case} as WITS0 on {url} "
                                                     f"(waiting for {args.clients or 1} client(s))", True))
    say(f"replayed {s['frames']} frames of {args.case} to {s['clients']} client(s) on {s['url']} in "
        f"{s['seconds']:.1f} s; {s['dropped']} dropped")
    return 0


def add_estimate_options(e: Any) -> None:
    """estimate's WITS0 options (docs/WITS0.md)."""
    e.add_argument("--wits0", metavar="SOURCE",
                   help="live WITS level 0 feed instead of --data [tcp://HOST:PORT (a client, reconnects), - "
                        "(standard input) or a serial device path]: one estimate row per frame, flushed, as "
                        "--follow; --map names item codes (omega_td = {column = \"0120\", unit = \"rpm\"}); "
                        "--idle-exit S stops after S s without a frame")
    e.add_argument("--wits0-units", choices=io.wits0.UNIT_SYSTEMS, default="metric",
                   help="units of the WITS0 items, in and out [metric: m, m/h, kN.m, kdaN, rpm; imperial: ft, ft/h, "
                        "kft.lbf, klbf; default metric]")
    e.add_argument("--wits0-time", choices=io.WITS0_TIME_MODES, default="auto",
                   help="time of a WITS0 row [auto: 0105/0106 when the first frame has them, else the arrival "
                        "clock; sent; arrival]")
    e.add_argument("--wits0-out", metavar="URL",
                   help="serve the estimates as WITS0 frames [tcp://:PORT (127.0.0.1) or tcp://HOST:PORT]: bit RPM "
                        "0141, torque on bit 0142, mu_k 0143, a1 0144, a2 0145, eps 0146, health 0147, rig state "
                        "0148, mu_s 0149, t_s 0150; a slow client's frames are dropped and counted")


def add_replay_options(r: Any) -> None:
    """replay's --wits0-serve and its options."""
    r.add_argument("--wits0-serve", metavar="PORT",
                   help="play LOG as a WITS0 source on this port [PORT or tcp://HOST:PORT; loopback unless a host "
                        "is given; 0: any free port]")
    r.add_argument("--speed", metavar="X", help="with --wits0-serve: times real time [factor; 0 or max: as fast "
                                                "as the client reads; default 1]")
    r.add_argument("--clients", type=int, metavar="N", help="with --wits0-serve: start when N clients are "
                                                            "connected [count; default 1]")
    r.add_argument("--wits0-units", choices=io.wits0.UNIT_SYSTEMS, default="metric",
                   help="with --wits0-serve: the units of the items [metric or imperial, docs/WITS0.md]")
