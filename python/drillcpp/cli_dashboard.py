"""The command line's dashboard (docs/DASHBOARD.md), for cli.py: drillcpp
dashboard CASE (--follow FILE | --replay LOG | --wits0 SOURCE) and its
options. It prints nothing itself: its lines go through cli.py's say(text,
err); nothing else imports it."""
from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import Any

from . import dashboard as _dashboard
from . import io
from ._ffi import InvalidInputError


def dashboard(args: argparse.Namespace, estimate_line: Callable[[dict], str], say: Callable[..., Any]) -> int:
    """drillcpp dashboard: the page over --follow FILE, --replay LOG or --wits0 SOURCE."""
    def warn(m: str) -> None:
        say(f"drillcpp: warning: {m}", True)
    if args.follow and args.speed != "1":
        raise InvalidInputError("--speed is for --replay: a followed file plays as it grows")
    if args.replay and args.idle_exit is not None:
        raise InvalidInputError("--idle-exit is for --follow or --wits0: a replay ends after its log's last line")
    if args.wits0 and args.speed != "1":
        raise InvalidInputError("--speed is for --replay: a WITS0 feed plays as it arrives")
    wits0 = io.Wits0Source(args.wits0, units=args.wits0_units, map_path=args.map, time=args.wits0_time,
                           idle_exit_s=args.idle_exit) if args.wits0 else None
    try:
        speed = float(args.speed)
    except ValueError:
        raise InvalidInputError(f"--speed {args.speed!r}: the replay's speed is a factor of real time, such as 1 "
                                f"(real time) or 10") from None
    _dashboard.run(args.case, follow=args.follow, replay=args.replay, wits0=wits0, speed=speed,
                  channel_map=None if wits0 else args.map,
                  host=args.host, port=args.port, allow_remote=args.allow_remote, lost_after_s=args.lost_after,
                  idle_exit_s=args.idle_exit, out_path=args.output, formation_bin=args.formation_bin, warn=warn,
                  ready=lambda url: say(f"dashboard: {url} (Ctrl-C to stop)"),
                  done=lambda s: say(estimate_line(s) + "; the page stays up (Ctrl-C to stop)"))
    return 0


def add_command(sub: Any, case_help: str, map_help: str, func: Callable[[argparse.Namespace], int]) -> None:
    """The dashboard subcommand's parser (cli.py's sub-parsers; func runs it)."""
    g = sub.add_parser("dashboard", help="a live web page of the observer over a followed or replayed log",
                       description="Serves a local web page (http://127.0.0.1:PORT/) of the observer running over "
                                   "a live CSV feed or a replayed log: measured and model surface speed and torque, "
                                   "bit speed, torque on bit, mu and eps with their intervals, the health badge, "
                                   "the rig state and the formation log (docs/DASHBOARD.md).")
    g.add_argument("case", help=case_help)
    src = g.add_mutually_exclusive_group(required=True)
    src.add_argument("--follow", metavar="FILE", help="live feed [CSV file being appended to, as estimate --follow]")
    src.add_argument("--replay", metavar="LOG", help="play a recorded log [CSV file] at --speed x real time")
    src.add_argument("--wits0", metavar="SOURCE",
                     help="live WITS level 0 feed [tcp://HOST:PORT (a client, reconnects), - or a serial device; "
                          "--map names item codes; docs/WITS0.md]")
    g.add_argument("--wits0-units", choices=io.wits0.UNIT_SYSTEMS, default="metric",
                   help="with --wits0: units of the items [default metric]")
    g.add_argument("--wits0-time", choices=io.WITS0_TIME_MODES, default="auto",
                   help="with --wits0: time of a row [auto: 0105/0106 when sent, else the arrival clock]")
    g.add_argument("--speed", default="1", help="with --replay: times real time [factor: 10 plays a minute in 6 s] "
                                                "(default: 1)")
    g.add_argument("--map", help=map_help)
    g.add_argument("--port", type=int, default=_dashboard.DEFAULT_PORT,
                   help=f"TCP port [number; 0: any free one] (default: {_dashboard.DEFAULT_PORT})")
    g.add_argument("--host", default="127.0.0.1", help="address to listen on [IP or name] (default: 127.0.0.1, "
                                                       "this machine only; another needs --allow-remote)")
    g.add_argument("--allow-remote", action="store_true",
                   help="allow a --host beyond this machine [flag]: the page has no login and no encryption")
    g.add_argument("--lost-after", type=float, default=10.0, metavar="S",
                   help="the feed is marked lost after S seconds [s] without a new row (degraded after S/2; "
                        "default: 10)")
    g.add_argument("--idle-exit", type=float, metavar="S",
                   help="with --follow or --wits0: the feed ends after S seconds [s] without a new row (default: "
                        "never)")
    g.add_argument("-o", "--output", help="also keep the estimates [CSV file, written live]")
    g.add_argument("--formation-bin", metavar="LEN", help="formation log bin [length: 0.5m, 1ft; default 0.5m]")
    g.set_defaults(func=func)
