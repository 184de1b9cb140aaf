"""Command line: drillcpp simulate | estimate | survey | demo | map | replay | rigstate (and
--version); the WITS0 options in cli_wits0.

The only module that prints (cli_wits0's lines too, through say): the library modules return data and emit
warnings (DrillcppWarning), which this module prints as one
``drillcpp: warning:`` line each. Nothing imports this module."""
from __future__ import annotations

import argparse
import importlib.metadata
import math
import os
import re
import sys
import threading
from typing import Any, NoReturn, TextIO

from . import cli_dashboard, cli_wits0, io, rig_log, rigstate, sweeps
from ._ffi import DrillcppError, InvalidInputError, ffi, lib
from ._stream import Decimator, check_disk
from ._table import COLUMNS, Table
from ._tasks import CONNECT_TIMEOUT_S, TASK_WAIT_S
from .case import Case
from .demo import figures_available, run_demo, run_formation_demo, run_step_test_demo, step_test_lines, table
from .estimate import estimate_file, settled_estimates, with_estimates
from .formation import parse_bin
from .observer import PHASES
from .plotting import check_plot_path, plot_map, plot_simulation
from .simulator import Simulator


class Progress:
    """A one-line progress bar on a terminal; silent otherwise."""

    def __init__(self, label: str, stream: TextIO = sys.stderr):
        self.label, self.stream = label, stream
        self.enabled = stream.isatty()

    def __call__(self, done: int, total: int) -> None:
        if not self.enabled or total <= 0:
            return
        frac = done / total
        bar = "#" * int(30 * frac)
        self.stream.write(f"\r{self.label} [{bar:<30}] {100 * frac:5.1f}%")
        if done >= total:
            self.stream.write("\n")
        self.stream.flush()


def cmd_simulate(args: argparse.Namespace) -> int:
    case = Case.load(args.case)
    src = "[numerics] duration_s" if args.duration is None else "--duration"
    duration = case.numerics.duration_s if args.duration is None else args.duration
    if not (math.isfinite(duration) and 0 < duration <= 1e6):
        raise InvalidInputError(f"{src} must be a number of seconds in (0, 1e6], got {duration}")
    check_plot_path(args.plot)
    with Simulator(case) as sim:  # its model warnings reach stderr through warnings.showwarning
        n = sim.samples_for(duration)
        if n == 0:
            raise InvalidInputError(f"{src} = {duration} s is shorter than one sample ({sim.sample_s:g} s)")
        check_disk(args.output, n, len(COLUMNS))
        dec = Decimator(len(COLUMNS)) if args.plot else None
        with io.open_output(args.output, COLUMNS, args.units, {"case": os.path.basename(args.case)}) as w:
            for block in sim.blocks(duration, progress=Progress("simulating")):
                w.write(block)
                if dec is not None:
                    dec.add(block)
    if dec is not None:
        plot_simulation(data=Table(dec.rows, COLUMNS), path=args.plot, title=os.path.basename(args.case))
    print(f"wrote {n} samples to {args.output}" + (f" and {args.plot}" if args.plot else ""))
    return 0


def estimate_line(s: dict[str, Any]) -> str:
    """The one-line report of estimate_file's summary."""
    last = s["last"]
    if last is None:  # resumed from a state that had seen every row
        return f"no new rows after t = {s['resumed_after']:g} s (the state's last sample); {s['out_path']} is empty"
    skipped = f"; {s['skipped']} row(s) skipped (bad times)" if s["skipped"] else ""
    origin = f"; t_s = 0 at {s['time_origin']}" if s.get("time_origin") else ""
    return (f"wrote {s['rows']} estimates to {s['out_path']}{origin}; final mu_s {last['mu_static']:.3f}, "
            f"mu_k {last['mu_kinetic']:.3f}, a1 {last['a1_N']:.4g} N, a2 {last['a2_Nm']:.4g} N m, "
            f"phase {PHASES[int(last['phase'])]}; health: {100 * s['degraded']:.1f} % degraded, "
            f"{100 * s['lost']:.1f} % lost{skipped}")


def sense_line(s: dict[str, Any]) -> str:
    """The one-line report of rig_log.sense_file's summary."""
    mu = (f"mu_k {s['mu_kinetic']:.3f} (trusted windows span {s['mu_kinetic_lo']:.3f} to {s['mu_kinetic_hi']:.3f}, "
          f"{s['windows']} of them)" if s["windows"] else "mu_k not measured (no trusted off-bottom window)")
    fit = (f"a1 {s['a1_N']:.4g} N, a2 {s['a2_Nm']:.4g} N m" if s["identifiable"] else s["reason"])
    tops = ", ".join(f"{t:.2f}" for t in s.get("tops_m", []))
    rocks = f"; {s['formations']} formations (tops at {tops} m)" if s.get("formations", 1) > 1 else ""
    return (f"wrote {s['rows']} rows (operating-point path) to {', '.join(s['files'])}; {mu}; "
            f"{s['tare_periods']} tare period(s); bit-rock law: {fit}{rocks}")


def _print_replay(summaries: list[dict[str, Any]]) -> int:
    """One line per log of a replay (its warnings and errors on stderr); 2 when any log failed."""
    failed = 0
    for s in summaries:
        for w in s["warnings"]:
            print(printable(f"drillcpp: warning: {s['log']}: {w}"), file=sys.stderr)
        if s["error"]:
            failed += 1
            print(printable(f"drillcpp: error: {s['log']}: {s['error']}"), file=sys.stderr)
        else:
            line = sense_line(s) if s["path"] == "operating-points" else estimate_line(s)
            print(f"{os.path.basename(s['log'])}: {line}")
    return 2 if failed else 0


def cmd_estimate(args: argparse.Namespace) -> int:
    if (args.data is None) == (args.wits0 is None):
        raise InvalidInputError("estimate reads --data LOG or --wits0 SOURCE: give one of them" +
                                (" (not both)" if args.data else ""))
    if args.wits0 is not None or args.wits0_out is not None:
        return cli_wits0.estimate(args, Progress("estimating"), estimate_line, say)
    check_plot_path(args.plot)
    check_plot_path(args.formation_plot)
    many = os.path.isdir(args.data) or any(c in args.data for c in "*?[") or args.scheduler or args.workers
    if many:  # a folder or a glob of logs: one run per log, locally or on Dask (drillcpp.sweeps.replay)
        for flag, value in (("--follow", args.follow), ("--state", args.state), ("--plot", args.plot),
                            ("--formation-log", args.formation_log), ("--formation-plot", args.formation_plot),
                            ("--windows", args.windows), ("--broomstick", args.broomstick),
                            ("--formations", args.formations)):
            if value:
                raise InvalidInputError(f"{flag} takes one log; with a folder or glob of logs (--data "
                                        f"{args.data!r}) -o is a directory of NAME_est.csv")
        return _print_replay(sweeps.replay(Case.load(args.case), args.data, args.output, scheduler=args.scheduler,
                                           workers=args.workers, progress=Progress("estimating"),
                                           wait_s=args.task_timeout, channel_map=args.map, path=args.path))
    path = args.path
    if path == "auto" and not args.follow:
        dt = rig_log.sample_interval(args.case, args.data, args.map)
        path = "operating-points" if dt > rig_log.SLOW_LOG_S else "observer"
    if path == "operating-points":
        for flag, value in (("--follow", args.follow), ("--state", args.state), ("--plot", args.plot),
                            ("--formation-plot", args.formation_plot)):
            if value:
                raise InvalidInputError(f"{flag} is for the observer's path; the operating-point path (a log slower "
                                        f"than {1 / rig_log.SLOW_LOG_S:g} Hz, or --path operating-points) takes "
                                        f"--formation-log, --windows and --broomstick")
        s = rig_log.sense_file(args.case, args.data, args.output, args.map, args.units, args.formation_log,
                               args.windows, args.broomstick,
                               bin_m=parse_bin(args.formation_bin) if args.formation_bin else 5.0,
                               warn=lambda m: print(printable(f"drillcpp: warning: {m}"), file=sys.stderr),
                               formations_path=args.formations)
        print(sense_line(s), file=sys.stderr if args.output == "-" else sys.stdout)
        return 0
    for flag, value in (("--windows", args.windows), ("--broomstick", args.broomstick),
                        ("--formations", args.formations)):
        if value:
            raise InvalidInputError(f"{flag} is for the operating-point path (--path operating-points, or auto on a "
                                    f"log slower than {1 / rig_log.SLOW_LOG_S:g} Hz)")
    follow = io.Follow(idle_exit_s=args.idle_exit) if args.follow else None
    line = estimate_line(estimate_file(args.case, args.data, args.output, args.plot,
                                       progress=Progress("estimating"), channel_map=args.map, units=args.units,
                                       state_path=args.state, follow=follow, formation_path=args.formation_log,
                                       formation_bin=args.formation_bin, formation_plot=args.formation_plot,
                                       state_every=args.state_every))
    print(line, file=sys.stderr if args.output == "-" else sys.stdout)
    return 0


def check_survey(survey: Any, path: str) -> None:
    """Refuses a survey the core would refuse, naming the station: fewer than two
    stations, an inclination outside [0, 180] deg, an azimuth outside [-360, 360] deg."""
    md, inc, azi = survey.md_m, survey.inclination_deg, survey.azimuth_deg
    if len(md) < 2:
        raise InvalidInputError(f"survey {path} has {len(md)} station(s): a survey needs at least two (MD, "
                                f"inclination and azimuth at the top and deeper)")
    for i, (m, a, z) in enumerate(zip(md, inc, azi), start=1):
        if not 0.0 <= a <= 180.0:
            raise InvalidInputError(f"survey {path}: station {i} (MD {m:.6g} m): inclination {a:.6g} deg is outside "
                                    f"[0, 180] deg (radians or gradians? a unit in the header or the map says so)")
        if not -360.0 <= z <= 360.0:
            raise InvalidInputError(f"survey {path}: station {i} (MD {m:.6g} m): azimuth {z:.6g} deg is outside "
                                    f"[-360, 360] deg (another unit, or a column that is not the azimuth?)")


def cmd_survey(args: argparse.Namespace) -> int:
    survey = io.read_survey(args.survey, args.map)
    check_survey(survey, args.survey)
    n = io.write_survey(survey, args.output)
    md = survey.md_m
    print(f"wrote {n} stations (MD {md[0]:.6g} to {md[-1]:.6g} m) to {args.output}")
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    plots = figures_available()  # without matplotlib: one warning, the figures skipped
    summary = run_demo(out_dir=args.out, duration_s=args.duration, plots=plots)
    print(table(summary))
    print("phases: " + ", ".join(f"{p['phase']} at {p['t_s']:.1f} s" for p in summary["phases"]))
    print(f"wrote {', '.join(summary['files'])}")
    f = run_formation_demo(out_dir=args.out, plots=plots)
    print(f"formation log: {f['rows']} bins of 0.5 m; wrote {', '.join(f['files'])}")
    st = run_step_test_demo(out_dir=args.out)
    print("\n".join(step_test_lines(st)))
    print(f"wrote {', '.join(st['files'])}")
    return 0


# ---- sweeps: drillcpp map, drillcpp replay (drillcpp.sweeps) ----
def cmd_map(args: argparse.Namespace) -> int:
    case = Case.load(args.case)
    if args.from_:
        est = settled_estimates(args.from_)
        case = with_estimates(case, est)
        print(f"from {args.from_}: " + ", ".join(f"{k} {v:.4g}" for k, v in est.items()))
    modes = [m.strip() for m in args.top_drive.split(",")] if args.top_drive else None
    axis = {"wob_kN": sweeps.parse_range(args.wob, "--wob")} if args.wob else \
        {"rop_m_h": sweeps.parse_range(args.rop, "--rop")}
    if not args.no_plot:
        check_plot_path(os.path.join(args.out, "map.png"))
    maps = sweeps.stick_slip_map(case, sweeps.parse_range(args.rpm, "--rpm"), top_drive=modes,
                                 duration_s=args.duration, transient_s=args.transient, engage_s=args.engage,
                                 scheduler=args.scheduler, workers=args.workers, wait_s=args.task_timeout,
                                 progress=Progress("map"), **axis)
    os.makedirs(args.out, exist_ok=True)
    unit = "WOB kN" if args.wob else "ROP m/h"
    for mode, res in maps.items():
        if "ssi" not in res.columns:  # every point failed: no metric to map
            raise DrillcppError(f"map {mode}: every one of its {res.rows} points failed; the first: {res['error'][0]}")
    for mode, res in maps.items():
        csv = os.path.join(args.out, f"map_{mode}.csv")
        res.to_csv(csv)
        files = [csv]
        if not args.no_plot:
            png = os.path.join(args.out, f"map_{mode}.png")
            plot_map(res, png, title=f"{os.path.basename(args.case)}: {mode}")
            files.append(png)
        ok = int((res["ssi"] < sweeps.SSI_BOUNDARY).sum())
        print(f"{mode}: {ok} of {res.rows} points stick-slip free (ssi < {sweeps.SSI_BOUNDARY:g}); free set points "
              f"[RPM] by {unit}: {sweeps.format_ranges(sweeps.free_ranges(res))}; wrote {', '.join(files)}")
    return 0


def cmd_replay(args: argparse.Namespace) -> int:
    if args.wits0_serve is not None:
        return cli_wits0.replay(args, say)
    if args.folder is None or args.output is None:
        raise InvalidInputError("replay takes CASE FOLDER -o OUTDIR (the observer over a folder of logs), or LOG "
                                "--wits0-serve PORT (a log played as a WITS0 source)")
    for flag, value in (("--speed", args.speed), ("--clients", args.clients)):
        if value is not None:
            raise InvalidInputError(f"{flag} is for replay LOG --wits0-serve PORT")
    return _print_replay(sweeps.replay(Case.load(args.case), args.folder, args.output, scheduler=args.scheduler,
                                       workers=args.workers, progress=Progress("replay"), wait_s=args.task_timeout,
                                       channel_map=args.map, path=args.path))


def sweeps_timeouts() -> tuple[float, float]:
    """(the Dask scheduler's answer, the wait per task) [s] (drillcpp.sweeps runs its tasks on drillcpp._tasks)."""
    return CONNECT_TIMEOUT_S, TASK_WAIT_S
def cmd_rigstate(args: argparse.Namespace) -> int:
    settings = dict(rigstate.parse_setting(x) for x in args.set or [])
    s = rigstate.rigstate_file(args.log, args.output, args.map, settings,
                               warn=lambda m: print(f"drillcpp: warning: {m}", file=sys.stderr))
    top = sorted(((v, k) for k, v in s["share"].items() if v > 0), reverse=True)
    print(f"wrote {s['rows']} rows to {s['out_path']}: " + ", ".join(f"{k} {100 * v:.1f} %" for v, k in top) +
          f"; {1e6 * s['seconds_per_row']:.2f} us per row")
    return 0


def cmd_dashboard(args: argparse.Namespace) -> int:
    return cli_dashboard.dashboard(args, estimate_line, say)


def _add_rigstate_command(sub: Any) -> None:
    g = sub.add_parser("rigstate", help="the rig state (drilling, connection, trip, ...) of every row of a log",
                       description="Classifies every row of a rig log (CSV, LAS 2.0, WITSML) into a rig state and "
                                   "its WITS activity code, tracking bit and hole depth from the block position "
                                   "where the log has none (docs/RIGSTATE.md). Needs no case.")
    g.add_argument("log", help="rig log [CSV, LAS 2.0 or WITSML file: time, block position, hook load, RPM, flow "
                               "in (or pump strokes, standpipe pressure); optional bit and hole depth]")
    g.add_argument("--map", help="channel map [TOML: block_position = {column = \"Block Position\", unit = \"m\"}, "
                                 "hook_load, omega_td, flow_in, ...]")
    g.add_argument("-o", "--output", required=True,
                   help="states [CSV file: t_s, time, rig_state (by name), rig_state_code (WITS), bit_depth_m, "
                        "hole_depth_m, in_slips, on_bottom; LAS 2.0 if it ends .las: rig_state as its index, the "
                        "legend in the ~Parameter item STATES]")
    g.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="a detector setting [SI: block_weight_N=650e3, slips_margin_N, rpm_on_rad_s, ...; "
                        "docs/RIGSTATE.md]; repeatable")
    g.set_defaults(func=cmd_rigstate)


def _cluster_options() -> tuple[dict[str, Any], dict[str, Any]]:
    """argparse keywords of --scheduler and --task-timeout (sweeps, replay, estimate over many logs)."""
    where = dict(help="Dask scheduler [address tcp://HOST:PORT; default: local processes]; it must answer "
                      f"within {sweeps_timeouts()[0]:g} s")
    waits = dict(type=float, metavar="S", help="on a Dask cluster: the longest wait for the next task to finish [s] "
                                               f"(default: {sweeps_timeouts()[1]:g})")
    return where, waits


def _add_sweep_commands(sub: Any) -> None:
    where, waits = _cluster_options()
    m = sub.add_parser("map", help="the stick-slip map: stick-slip index over set point and WOB (or ROP)",
                       description="Drills each point on bottom from rest at a constant set point and WOB (or "
                                   "ROP), leaves out the transient and reports the stick-slip index, mean and "
                                   "peak bit RPM, mean torque on bit and ROP: a CSV and a heat map per "
                                   "controller in the output directory.")
    m.add_argument("case", help=CASE_HELP)
    m.add_argument("--rpm", required=True, help="set points [RPM: start:stop:step, a,b,c or a number]")
    g = m.add_mutually_exclusive_group(required=True)
    g.add_argument("--wob", help="weights on bit [kN: start:stop:step, ...]; ROP from the bit's steady response "
                                 "(needs the physical [bit])")
    g.add_argument("--rop", help="rates of penetration [m/h: start:stop:step, ...]")
    m.add_argument("--top-drive", help="controllers to compare [comma list of pi, impedance, softtorque; "
                                       "default: the case's mode]")
    m.add_argument("--from", dest="from_", help="take mu_s, mu_k, a1, a2 from an estimate run's output "
                                                "[CSV file of `drillcpp estimate`: last healthy settled values]")
    m.add_argument("-o", "--out", default="map", help="output [directory] for map_MODE.csv and map_MODE.png "
                                                      "(default: map)")
    m.add_argument("--duration", type=float, default=120.0, help="simulated time per point [s] (default: 120)")
    m.add_argument("--transient", type=float, default=80.0, help="start of each run left out [s] (default: 80)")
    m.add_argument("--engage", type=float, default=10.0,
                   help="a mitigation controller engages at [s] (plain PI before; default: 10; a case's "
                        "[top_drive] engage_s wins)")
    m.add_argument("--scheduler", **where)
    m.add_argument("--workers", type=int, help="local processes [count; default: one per core]")
    m.add_argument("--task-timeout", **waits)
    m.add_argument("--no-plot", action="store_true", help="only the CSV files [flag]")
    m.set_defaults(func=cmd_map)
    r = sub.add_parser("replay", help="run the observer over every log of a folder, in parallel; or play a log "
                                      "as a WITS0 source",
                       usage="drillcpp replay CASE FOLDER -o OUTDIR [--scheduler ...] [--workers N] [--map M]\n"
                             "       drillcpp replay LOG --wits0-serve PORT [--speed X] [--map M] "
                             "[--wits0-units U] [--clients N]",
                       description="Two forms. CASE FOLDER -o OUTDIR: drillcpp estimate over each FOLDER/*.csv, "
                                   "*.las, *.xml, writing OUTDIR/NAME_est.csv. LOG --wits0-serve PORT: plays one "
                                   "log as a rig's WITS0 source (record 01 frames, docs/WITS0.md) on "
                                   "127.0.0.1:PORT, no case needed, for tests and demos.")
    r.add_argument("case", metavar="CASE|LOG", help=CASE_HELP + "; with --wits0-serve: the log to play [CSV, LAS "
                                                               "or WITSML file]")
    r.add_argument("folder", nargs="?", help="logs [directory of CSV, LAS or WITSML files, as `drillcpp estimate "
                                             "--data`; not with --wits0-serve]")
    r.add_argument("-o", "--output", help="estimates [directory: NAME_est.csv per log; not with --wits0-serve]")
    cli_wits0.add_replay_options(r)
    r.add_argument("--scheduler", **where)
    r.add_argument("--workers", type=int, help="local processes [count; default: one per core]")
    r.add_argument("--task-timeout", **waits)
    r.add_argument("--map", help=MAP_HELP)
    r.add_argument("--path", choices=("auto", "observer", "operating-points"), default="observer",
                   help="per log: the observer, the operating-point path, or auto by the log's rate [default "
                        "observer]")
    r.set_defaults(func=cmd_replay)


class _Parser(argparse.ArgumentParser):
    """Usage mistakes as one line, like every other error."""

    def error(self, message: str) -> NoReturn:
        print(f"drillcpp: error: {message} (see {self.prog} --help)", file=sys.stderr)
        sys.exit(2)


# Characters that must not reach a terminal raw: control characters (ANSI escapes, newlines: a name
# in a file can hold them), line and paragraph separators, bidirectional overrides.
_UNPRINTABLE = re.compile("[\x00-\x1f\x7f-\x9f\u2028\u2029\u202a-\u202e\u2066-\u2069]")


def printable(text: str) -> str:
    """`text` with every control character escaped as Python writes it ("\\x1b",
    "\\n"): one line that cannot move the cursor, recolour or clear a terminal."""
    return _UNPRINTABLE.sub(lambda m: repr(m.group())[1:-1], text)


def say(text: str, err: bool = False) -> None:
    """One printable line on stdout, or stderr (flushed): cli_wits0's and cli_dashboard's lines."""
    print(printable(text), file=sys.stderr if err else sys.stdout, flush=True)


def _one_line(e: BaseException) -> str:
    if isinstance(e, OSError) and e.strerror:
        return printable(f"{e.strerror}: {e.filename}" if e.filename else e.strerror)
    text = str(e).strip()
    return printable(text) if text else type(e).__name__


def version() -> str:
    """The package's and the loaded C library's versions, and the ABI the package was built for."""
    try:
        package = importlib.metadata.version("drillcpp")
    except importlib.metadata.PackageNotFoundError:
        package = "unknown (not installed)"
    return (f"drillcpp {package} (library {ffi.string(lib.drillcpp_version_string()).decode()}, "
            f"ABI {lib.DRILLCPP_ABI_MAJOR}.{lib.DRILLCPP_ABI_MINOR})")


EPILOG_ESTIMATE = """A row whose time is more than the observer's max gap (3600 s) ahead of
the row before is skipped with a warning (a bad timestamp); more than three
such rows in a row are a gap in the log (split it there): an error. A time that
is not finite or goes backwards is an error naming the line. At the end the
share of degraded/lost rows (health column) is printed; over 10 % is warned."""
EPILOG_DATA = """Logs: CSV (delimiter , ; or tab, optional units row under the header),
LAS 2.0 or WITSML 1.4.1, by content. Columns are found by the case's [log]
table, --map, then the usual mnemonics (TIME, RPM/SRPM, TQ/STOR/TORQ, ROP,
WOB/SWOB, BDEP, DEPT/DMEA, HKLD); units come from the file or the map (rpm,
ft.lbf, kN.m, ft/h, klbf, ft, ...). Times: seconds, epoch seconds or ISO 8601
(naive = UTC). See README "Your rig's data"."""
CASE_HELP = "case file [TOML, SI unless a key names its unit: _rpm, _deg, _m_h, _kN]"
MAP_HELP = ("channel map [TOML: omega_td = {column = \"RPM\", unit = \"rpm\"}, ...; on top of the case's [log] "
            "table]")
UNITS_HELP = ("output units [si: names with SI units, the default; field: rpm, kft.lbf, klbf, ft/h, ft, names with "
              "those units]")
PLOT_HELP = "also draw a figure [image file: png, pdf, svg, ...; needs pip install 'drillcpp[plot]']"


def parser() -> argparse.ArgumentParser:
    """The command line's parser (every option's help names its unit in brackets)."""
    p = _Parser(prog="drillcpp", description="Real-time torsional drill-string model",
                epilog="Errors: one line on stderr starting 'drillcpp: error:', exit code 2.")
    p.add_argument("--version", action="version", version=version(),
                   help="print the package, library and ABI versions [text] and exit")
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("simulate", help="simulate a case file, write CSV (and a plot)",
                       description="Simulates a case, streaming the CSV block by block (bounded memory); "
                                   "a run the disk cannot hold is refused before it starts.")
    s.add_argument("case", help=CASE_HELP)
    s.add_argument("-o", "--output", required=True,
                   help="output [CSV file: one row per sample_s, columns named with their SI unit, "
                        "t_s, omega_bit_rad_s, tau_bit_Nm, ...; LAS 2.0 if it ends .las]")
    s.add_argument("--duration", type=float, help="simulated time [s] (default: the case's [numerics] duration_s)")
    s.add_argument("--units", choices=io.UNIT_SYSTEMS, default="si", help=UNITS_HELP)
    s.add_argument("--plot", help=PLOT_HELP)
    s.set_defaults(func=cmd_simulate)
    e = sub.add_parser("estimate", help="run the self-tuning observer over a measured log",
                       description="Runs the observer over a rig log block by block (bounded memory for CSV).",
                       epilog=EPILOG_ESTIMATE + "\n\n" + EPILOG_DATA,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    e.add_argument("case", help=CASE_HELP)
    e.add_argument("--data",
                   help="measured log (or --wits0) [CSV, LAS 2.0 or WITSML 1.4.1 file: a time, the surface speed and a torque; "
                        "optional ROP, bit and hole depth, WOB, on bottom; rig names and units or drillcpp's SI "
                        "columns t_s, omega_td_rad_s, tau_top_Nm or tau_motor_Nm, ...]")
    e.add_argument("--map", help=MAP_HELP)
    e.add_argument("-o", "--output", required=True,
                   help="estimates [CSV file, columns named with their unit: t_s, omega_bit_rad_s, "
                        "tau_bit_Nm, mu_static, a1_N, a2_Nm, ...; LAS 2.0 if it ends .las]")
    e.add_argument("--units", choices=io.UNIT_SYSTEMS, default="si", help=UNITS_HELP)
    e.add_argument("--plot", help=PLOT_HELP)
    e.add_argument("--follow", action="store_true",
                   help="[CSV rows] live feed: read the CSV log as it arrives (--data - for standard input, or a file being "
                        "appended to), write and flush one estimate row per sample (-o - for standard output)")
    e.add_argument("--idle-exit", type=float, metavar="S",
                   help="with --follow on a file: stop after S seconds [s] without a new line; with --wits0: without a "
                        "frame, reconnecting included (default: never)")
    e.add_argument("--state", metavar="FILE",
                   help="checkpoint file [binary]: continue from it when it exists (rows up to its last sample "
                        "are skipped), write it after the run, so a restarted process carries on")
    e.add_argument("--state-every", type=int, metavar="N",
                   help="with --follow and --state: also write the checkpoint every N rows [count] (it is always "
                        "written at the end and when stopped by Ctrl-C or SIGTERM)")
    e.add_argument("--formation-log", metavar="FLOG",
                   help="also write a formation log [CSV file, LAS 2.0 if it ends .las: per bit-depth bin depth_m, "
                        "eps_Pa (a1/(pi a^2)), its std, contact_N_m (a2/a^2), samples, Teale mse_Pa; "
                        "docs/MODEL.md §8 \"Formations\"]")
    e.add_argument("--formation-bin", metavar="LEN",
                   help="bin of the formation log along bit depth [length: 0.5m, 1ft; default 0.5m, 1ft with "
                        "--units field]")
    e.add_argument("--formation-plot", metavar="PNG", help="depth tracks of the formation log [image file: png, pdf, svg, ...; needs pip install "
                        "'drillcpp[plot]']")
    e.add_argument("--path", choices=("auto", "observer", "operating-points"), default="auto",
                   help="the high-rate observer, or the operating-point path for rig logs at any rate (rig states, "
                        "tare, mu per off-bottom window, torque on bit, the bit-rock law with 90 %% intervals; "
                        "docs/OPERATING_POINTS.md) [default auto: operating points for a log slower than 5 Hz]")
    e.add_argument("--windows", metavar="OUT",
                   help="operating-point path: also write mu_k of every off-bottom window with its interval [CSV "
                        "or LAS file]")
    e.add_argument("--formations", metavar="OUT",
                   help="operating-point path: also write one row per formation found (its top, eps, a1, a2 with "
                        "90 %% intervals; docs/OPERATING_POINTS.md) [CSV or LAS file]")
    where, waits = _cluster_options()
    e.add_argument("--scheduler", **where)
    e.add_argument("--workers", type=int, help="with a folder or glob of logs: local processes [count; default: one "
                                                "per core]")
    e.add_argument("--task-timeout", **waits)
    e.add_argument("--broomstick", metavar="PNG",
                   help="operating-point path: a broomstick plot, off-bottom torque and hook load against depth "
                        "with the model's curves for mu = 0.1 ... 0.5 [image file; needs 'drillcpp[plot]']")
    cli_wits0.add_estimate_options(e)
    e.set_defaults(func=cmd_estimate)
    v = sub.add_parser("survey", help="convert a vendor survey (CSV or LAS) to the core's survey CSV",
                       description="Reads a survey export (columns such as 'MD (ft)', 'Inc', 'Azi'; CSV or LAS) "
                                   "and writes md_m,inclination_deg,azimuth_deg for [survey] file = \"...\".")
    v.add_argument("survey", help="vendor survey [CSV or LAS 2.0 file: MD with a unit, inclination and azimuth "
                                  "in degrees unless their unit says otherwise]")
    v.add_argument("-o", "--output", required=True, help="survey [CSV file: md_m, inclination_deg, azimuth_deg]")
    v.add_argument("--map", help="channel map [TOML: md = {column = \"Depth\", unit = \"ft\"}, inclination, "
                                 "azimuth]")
    v.set_defaults(func=cmd_survey)
    d = sub.add_parser("demo", help="the paper's self-tuning run end to end")
    d.add_argument("--out", default="out",
                   help="output [directory] for demo.png, demo_timeseries.csv, summary.json (default: out)")
    d.add_argument("--duration", type=float, default=300.0, help="simulated time [s] (default: 300)")
    d.set_defaults(func=cmd_demo)
    _add_sweep_commands(sub)
    _add_rigstate_command(sub)
    cli_dashboard.add_command(sub, CASE_HELP, MAP_HELP, cmd_dashboard)
    return p


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised in the main thread: a stop like Ctrl-C (a live feed saves its --state)."""


def _terminate(signum: int, frame: Any) -> NoReturn:
    raise Terminated()


def main(argv: list[str] | None = None) -> int:
    """Runs the command line on argv (default sys.argv[1:]); returns the exit code
    (0 success, 2 an error, printed as one line, 1 an internal error, 130 interrupted,
    143 terminated by SIGTERM)."""
    try:
        args = parser().parse_args(argv)
    except KeyboardInterrupt:  # Ctrl-C while starting up
        print("drillcpp: interrupted", file=sys.stderr)
        return 130
    import signal
    import warnings
    warnings.showwarning = lambda message, *a, **k: print(printable(f"drillcpp: warning: {message}"),
                                                          file=sys.stderr)
    old_term = None
    if threading.current_thread() is threading.main_thread():
        old_term = signal.signal(signal.SIGTERM, _terminate)
    try:
        return args.func(args)
    except (DrillcppError, OSError, ValueError) as e:
        print(f"drillcpp: error: {_one_line(e)}", file=sys.stderr)
        return 2
    except Terminated:
        print("drillcpp: terminated", file=sys.stderr)
        return 143
    except KeyboardInterrupt:
        print("drillcpp: interrupted", file=sys.stderr)
        return 130
    except Exception as e:  # a bug: one line, not a traceback
        print(f"drillcpp: internal error: {type(e).__name__}: {_one_line(e)} (please report)", file=sys.stderr)
        return 1
    finally:
        if old_term is not None:
            signal.signal(signal.SIGTERM, old_term)


if __name__ == "__main__":
    sys.exit(main())
