"""Every known bad input to the CLI: exactly one line on stderr starting
`drillcpp: error:`, exit code 2, no traceback, no output file left behind."""
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from drillcpp import cli
from conftest import well_b_case

CASES = Path(__file__).parents[1] / "cases"
HEADER = "t_s,omega_td_rad_s,tau_motor_Nm\n"


@pytest.fixture
def case(tmp_path):
    path = tmp_path / "c.toml"
    well_b_case(cells=50).save(str(path))
    return str(path)


def log_text(t, omega=None):
    omega = np.ones_like(t) if omega is None else omega
    return HEADER + "".join(f"{a:.9g},{w:.9g},1000\n" for a, w in zip(t, omega))


def consistent_log(tmp_path, seconds=30.0):
    """A case and a log it explains: the simulator's own output, the observer
    started from the case's friction, so its estimates stay healthy."""
    import drillcpp as dc
    c = well_b_case(cells=50)
    c.top_drive.setpoint_rpm = [[0.0, 0.0], [3.0, 60.0]]
    c.observer = dc.ObserverSettings(mu_static=c.friction.mu_static, mu_kinetic=c.friction.mu_kinetic)
    path, log = tmp_path / "consistent.toml", tmp_path / "consistent_log.csv"
    c.save(str(path))
    assert cli.main(["simulate", str(path), "-o", str(log), "--duration", str(seconds)]) == 0
    return str(path), log


def one_error(capsys, rc, needle):
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert rc == 2, err
    assert len(lines) == 1 and lines[0].startswith("drillcpp: error:"), err
    assert needle in lines[0], lines[0]
    return lines[0]


@pytest.mark.parametrize("value,needle", [("nan", "got nan"), ("inf", "got inf"), ("-1", "got -1"), ("0", "got 0"),
                                          ("abc", "invalid float value: 'abc'"), ("1e-5", "shorter than one sample")])
def test_bad_duration(case, tmp_path, capsys, value, needle):
    out = tmp_path / "o.csv"
    try:
        rc = cli.main(["simulate", case, "-o", str(out), f"--duration={value}"])
    except SystemExit as e:  # argparse: a usage mistake
        rc = e.code
    one_error(capsys, rc, needle)
    assert not out.exists()


def test_bad_duration_in_the_case_names_the_key(tmp_path, capsys):
    c = well_b_case(cells=50)
    c.numerics.duration_s = -3.0
    c.save(str(tmp_path / "c.toml"))
    one_error(capsys, cli.main(["simulate", str(tmp_path / "c.toml"), "-o", str(tmp_path / "o.csv")]),
              "[numerics] duration_s")


def test_missing_arguments_are_one_line(capsys):
    with pytest.raises(SystemExit) as e:
        cli.main(["simulate"])
    one_error(capsys, e.value.code, "required")


@pytest.mark.parametrize("what", ["missing", "directory", "not toml"])
def test_bad_case_file(tmp_path, capsys, what):
    path = {"missing": tmp_path / "nope.toml", "directory": tmp_path, "not toml": tmp_path / "x.toml"}[what]
    if what == "not toml":
        path.write_text("[[section]\nlength_m = \n")
    for argv in (["simulate", str(path), "-o", str(tmp_path / "o.csv")],
                 ["estimate", str(path), "--data", str(tmp_path / "l.csv"), "-o", str(tmp_path / "e.csv")]):
        one_error(capsys, cli.main(argv), "case file")


def test_output_is_a_directory(case, tmp_path, capsys):
    one_error(capsys, cli.main(["simulate", case, "-o", str(tmp_path), "--duration", "1"]), "is a directory")


def test_bad_plot_type_fails_before_the_run(case, tmp_path, capsys):
    out = tmp_path / "o.csv"
    one_error(capsys, cli.main(["simulate", case, "-o", str(out), "--duration", "1", "--plot", str(tmp_path / "p.xyz")]),
              "unknown image type 'xyz'")
    assert not out.exists()


LOGS = [
    ("missing", None, "No such file"),
    ("empty", "", "is empty"),
    ("header only", HEADER, "header but no data rows"),
    ("no header", "0.01,1,1000\n", "header naming the columns"),
    ("non-numeric", HEADER + "0.01,1,1000\n0.02,abc,1000\n", "line 3: omega_td_rad_s = 'abc' is not a number"),
    ("short row", HEADER + "0.01,1,1000\n0.02,1\n", "line 3: 2 values but the header names 3 columns"),
    ("NaN time", HEADER + "0.01,1,1000\nnan,1,1000\n", "line 3: t_s = nan is not a finite time"),
    ("no torque", "t_s,omega_td_rad_s\n0.01,1\n", "torque column"),
    ("backwards", log_text(np.r_[np.arange(1, 3000) * 0.01, 5.0, 30.0]), "line 3001: t_s = 5 goes backwards"),
    ("gap", log_text(np.r_[np.arange(1, 100) * 0.01, 1e4 + np.arange(1, 100) * 0.01]), "line 101: t_s jumps from 0.99 to 10000.01"),
]


@pytest.mark.parametrize("name,text,needle", LOGS, ids=[x[0] for x in LOGS])
def test_bad_log(case, tmp_path, capsys, name, text, needle):
    log, out = tmp_path / "log.csv", tmp_path / "e.csv"
    if text is not None:
        log.write_text(text)
    one_error(capsys, cli.main(["estimate", case, "--data", str(log), "-o", str(out)]), needle)
    assert not out.exists() and not (tmp_path / "e.csv.part").exists()


def test_log_is_a_directory(case, tmp_path, capsys):
    one_error(capsys, cli.main(["estimate", case, "--data", str(tmp_path), "-o", str(tmp_path / "e.csv")]),
              "is a directory")


def test_clock_starting_below_zero_runs(case, tmp_path, capsys):
    log, out = tmp_path / "log.csv", tmp_path / "e.csv"
    log.write_text(log_text(np.arange(-500, 500) * 0.01))
    assert cli.main(["estimate", case, "--data", str(log), "-o", str(out)]) == 0, capsys.readouterr().err
    e = np.loadtxt(out, delimiter=",", skiprows=1)
    assert e.shape[0] == 1000 and e[0, 0] == -5.0 and np.all(np.isfinite(e[:, 2]))


def test_lone_far_future_row_is_skipped_with_a_warning(tmp_path, capsys):
    case, src = consistent_log(tmp_path)
    lines = src.read_text().splitlines(keepends=True)
    fields = lines[2501].split(",")
    fields[0] = repr(float(fields[0]) + 1e4)  # line 2502 of the file: one bad timestamp
    lines[2501] = ",".join(fields)
    log, out = tmp_path / "log.csv", tmp_path / "e.csv"
    log.write_text("".join(lines))
    capsys.readouterr()
    assert cli.main(["estimate", case, "--data", str(log), "-o", str(out)]) == 0
    io = capsys.readouterr()
    warn = io.err.strip().splitlines()
    assert len(warn) == 1 and warn[0].startswith("drillcpp: warning:") and "line 2502" in warn[0], io.err
    assert "1 row(s) skipped" in io.out
    e = np.loadtxt(out, delimiter=",", skiprows=1)
    assert e.shape[0] == 2999 and np.all(np.diff(e[:, 0]) > 0)


def test_health_share_is_printed_and_warned(case, tmp_path, capsys):
    t = np.arange(1, 2001) * 0.01
    omega = np.ones_like(t)
    omega[500:1000] = np.nan  # a 5 s dropout: 25 % of the rows open loop
    log, out = tmp_path / "log.csv", tmp_path / "e.csv"
    log.write_text(log_text(t, omega))
    assert cli.main(["estimate", case, "--data", str(log), "-o", str(out)]) == 0
    io = capsys.readouterr()
    e = np.loadtxt(out, delimiter=",", skiprows=1)
    degraded, lost = np.mean(e[:, 15] == 1) * 100, np.mean(e[:, 15] == 2) * 100
    assert degraded + lost >= 25
    assert f"health: {degraded:.1f} % degraded, {lost:.1f} % lost" in io.out
    warn = io.err.strip().splitlines()
    assert len(warn) == 1 and warn[0].startswith("drillcpp: warning:") and "degraded or lost" in warn[0]


def test_clean_log_has_no_health_warning(tmp_path, capsys):
    case, log = consistent_log(tmp_path)
    capsys.readouterr()
    assert cli.main(["estimate", case, "--data", str(log), "-o", str(tmp_path / "e.csv")]) == 0
    io = capsys.readouterr()
    assert "% lost" in io.out and io.err == ""


def test_survey_file_not_a_string_through_the_cli(tmp_path, capsys):
    d = well_b_case(cells=50).to_dict()
    import tomli_w
    d["survey"] = {"file": 5}
    (tmp_path / "c.toml").write_bytes(tomli_w.dumps(d).encode())
    one_error(capsys, cli.main(["simulate", str(tmp_path / "c.toml"), "-o", str(tmp_path / "o.csv")]),
              "[survey] file must be the path")


def test_survey_in_unknown_units_through_the_cli(tmp_path, capsys):
    d = well_b_case(cells=50).to_dict()
    import tomli_w
    d["survey"] = {"file": "s.csv"}
    (tmp_path / "s.csv").write_text("md_yd,inclination_deg,azimuth_deg\n0,0,0\n3000,0,0\n")
    (tmp_path / "c.toml").write_bytes(tomli_w.dumps(d).encode())
    one_error(capsys, cli.main(["simulate", str(tmp_path / "c.toml"), "-o", str(tmp_path / "o.csv")]), "md_yd")


def test_unexpected_exception_is_an_internal_error(case, tmp_path, capsys, monkeypatch):
    def boom(*a, **k):
        raise KeyError("surprise")
    monkeypatch.setattr(cli, "check_disk", boom)
    rc = cli.main(["simulate", case, "-o", str(tmp_path / "o.csv"), "--duration", "1"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 1 and len(err) == 1 and err[0].startswith("drillcpp: internal error: KeyError")
    assert err[0].endswith("(please report)")


@pytest.mark.parametrize("argv", [
    ["simulate", str(CASES / "well_b.toml"), "-o", "{tmp}/o.csv", "--duration", "nan"],
    ["simulate", "{tmp}", "-o", "{tmp}/o.csv"],
    ["estimate", str(CASES / "well_b.toml"), "--data", "{tmp}/log.csv", "-o", "{tmp}/e.csv"],
    ["simulate", "--duration"],
])
def test_real_process_prints_one_line_and_exits_2(tmp_path, argv):
    (tmp_path / "log.csv").write_text(HEADER)
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    r = subprocess.run([sys.executable, "-m", "drillcpp", *argv], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("drillcpp: error:"), r.stderr
