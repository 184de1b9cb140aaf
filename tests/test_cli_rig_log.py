"""`drillcpp estimate` on rig logs: the operating-point path (--path, auto by
the log's rate), its outputs and its refusals, through the real CLI and
library."""
import csv
from pathlib import Path

import numpy as np
import pytest

from drillcpp import cli
from drillcpp.rig_log import FORMATION_COLUMNS, ROW_COLUMNS
from drillcpp.friction import WINDOW_COLUMNS
from drillcpp.rigstate import STATES, WITS
from test_cli_errors import one_error

ROOT = Path(__file__).resolve().parents[1]
REAL = ROOT / "examples" / "real"
CASE = str(ROOT / "cases" / "volve_f9a.toml")
LOG, MAP = str(REAL / "volve_f9a_4s.csv"), str(REAL / "volve_f9a_4s.map.toml")


def test_a_4_s_rig_log_takes_the_operating_point_path(tmp_path, capsys):
    out, flog, win, png = (tmp_path / n for n in ("rows.csv", "flog.csv", "windows.csv", "broom.png"))
    rc = cli.main(["estimate", CASE, "--data", LOG, "--map", MAP, "-o", str(out), "--formation-log", str(flog),
                   "--windows", str(win), "--broomstick", str(png)])
    assert rc == 0
    line = capsys.readouterr().out.strip().splitlines()[-1]
    assert line.startswith("wrote 4000 rows (operating-point path)") and "mu_k 0." in line and "bit-rock law" in line
    with open(out, newline="") as f:
        rows = list(csv.reader(f))
    assert rows[0] == ROW_COLUMNS and len(rows) == 4001
    j, k = ROW_COLUMNS.index("rig_state"), ROW_COLUMNS.index("rig_state_code")
    assert all(r[j] in STATES and int(r[k]) == WITS[r[j]] for r in rows[1:])  # every row classified, by name and code
    for path, cols in ((flog, FORMATION_COLUMNS), (win, WINDOW_COLUMNS)):
        with open(path, newline="") as f:
            assert next(csv.reader(f)) == cols
    assert png.stat().st_size > 10_000


def test_a_100_hz_log_keeps_the_observer(tmp_path, capsys):
    out = tmp_path / "est.csv"
    rc = cli.main(["estimate", str(ROOT / "cases" / "paper_1750m.toml"), "--data",
                   str(ROOT / "examples" / "data" / "paper_1750m_si.csv"), "-o", str(out)])
    assert rc == 0 and "estimates to" in capsys.readouterr().out
    with open(out, newline="") as f:
        assert "mu_static" in next(csv.reader(f))


@pytest.mark.parametrize("extra, needle", [
    (["--path", "operating-points", "--follow"], "--follow is for the observer's path"),
    (["--path", "operating-points", "--plot", "x.png"], "--plot is for the observer's path"),
    (["--path", "observer", "--broomstick", "b.png"], "--broomstick is for the operating-point path"),
    (["--path", "observer", "--windows", "w.csv"], "--windows is for the operating-point path"),
])
def test_options_of_the_other_path_are_refused(tmp_path, capsys, extra, needle):
    rc = cli.main(["estimate", CASE, "--data", LOG, "--map", MAP, "-o", str(tmp_path / "o.csv"), *extra])
    one_error(capsys, rc, needle)


def test_a_map_naming_a_missing_column_is_one_line(tmp_path, capsys):
    bad = tmp_path / "map.toml"
    bad.write_text(Path(MAP).read_text().replace('"Average Surface Torque kN.m"', '"Surface Torque"'))
    rc = cli.main(["estimate", CASE, "--data", LOG, "--map", str(bad), "-o", str(tmp_path / "o.csv")])
    one_error(capsys, rc, "no column 'Surface Torque'")
