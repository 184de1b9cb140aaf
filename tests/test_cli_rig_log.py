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


def test_many_logs_give_the_rows_of_one_by_one(tmp_path, capsys):
    """`drillcpp estimate` over a glob of logs, in local processes and on a
    Dask cluster (a LocalCluster on 127.0.0.1): the same files, byte for
    byte, as one run per log; a slow log takes the operating-point path, a
    100 Hz one the observer (auto, per log)."""
    distributed = pytest.importorskip("distributed")
    logs = tmp_path / "logs"
    logs.mkdir()
    lines = Path(LOG).read_text().splitlines(True)
    (logs / "a.csv").write_text("".join(lines))
    (logs / "b.csv").write_text("".join(lines[:1501]))
    single = tmp_path / "single"
    single.mkdir()
    for name in ("a", "b"):
        assert cli.main(["estimate", CASE, "--data", str(logs / f"{name}.csv"), "--map", MAP, "-o",
                         str(single / f"{name}_est.csv")]) == 0
    capsys.readouterr()
    rc = cli.main(["estimate", CASE, "--data", str(logs / "*.csv"), "--map", MAP, "-o", str(tmp_path / "local"),
                   "--workers", "2"])
    out = capsys.readouterr().out
    assert rc == 0 and out.count("(operating-point path)") == 2
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        rc = cli.main(["estimate", CASE, "--data", str(logs / "*.csv"), "--map", MAP, "-o",
                       str(tmp_path / "dask"), "--scheduler", cluster.scheduler_address])
    assert rc == 0
    for where in ("local", "dask"):
        for name in ("a", "b"):
            assert (tmp_path / where / f"{name}_est.csv").read_bytes() == (single / f"{name}_est.csv").read_bytes()
    # auto is per log: a 100 Hz export beside them keeps the observer
    fast = tmp_path / "mixed"
    fast.mkdir()
    paper = (ROOT / "examples" / "data" / "paper_1750m_si.csv").read_text().splitlines(True)
    (fast / "fast.csv").write_text("".join(paper))
    (fast / "slow.csv").write_text("".join(paper[:1] + paper[1::100]))  # the same log at 1 s
    from drillcpp import sweeps
    import drillcpp as dc
    res = sweeps.replay(dc.Case.load(str(ROOT / "cases" / "paper_1750m.toml")), str(fast), str(tmp_path / "mixed_out"),
                        workers=1, path="auto")
    assert [(Path(r["log"]).name, r["path"], r["error"]) for r in res] == [
        ("fast.csv", "observer", ""), ("slow.csv", "operating-points", "")]


def test_many_logs_refusals(tmp_path, capsys):
    rc = cli.main(["estimate", CASE, "--data", str(tmp_path / "nothing*.csv"), "-o", str(tmp_path / "o")])
    one_error(capsys, rc, "no file matches")
    rc = cli.main(["estimate", CASE, "--data", str(REAL / "*.csv"), "-o", str(tmp_path / "o"), "--broomstick", "b.png"])
    one_error(capsys, rc, "--broomstick takes one log")


def test_las_and_field_outputs_say_what_the_rig_state_numbers_mean(tmp_path, capsys):
    """LAS holds numbers only, so rig_state is the state index there, and its
    legend goes beside it (the ~Parameter section); a field-units CSV keeps the
    state by name with its depths in ft. `drillcpp rigstate -o X.las` wrote CSV
    into a file named .las before; now it writes LAS."""
    import lasio
    from drillcpp.rigstate import STATE_LEGEND
    csv_out, las_out, field_out = tmp_path / "r.csv", tmp_path / "r.las", tmp_path / "f.csv"
    for out, extra in ((csv_out, []), (las_out, []), (field_out, ["--units", "field"])):
        assert cli.main(["estimate", CASE, "--data", LOG, "--map", MAP, "-o", str(out)] + extra) == 0
    with open(csv_out, newline="") as f:
        names = [r[ROW_COLUMNS.index("rig_state")] for r in list(csv.reader(f))[1:]]
    las = lasio.read(str(las_out))
    assert las.params["STATES"].value == STATE_LEGEND and STATE_LEGEND.startswith("0 " + STATES[0])
    assert [STATES[int(v)] for v in las["RIG_STATE"]] == names
    with open(field_out, newline="") as f:
        rows = list(csv.reader(f))
    assert "bit_depth_ft" in rows[0] and [r[rows[0].index("rig_state")] for r in rows[1:]] == names
    d_m = np.array([float(r[ROW_COLUMNS.index("bit_depth_m")]) for r in list(csv.reader(open(csv_out)))[1:]])
    d_ft = np.array([float(r[rows[0].index("bit_depth_ft")]) for r in rows[1:]])
    np.testing.assert_allclose(d_ft * 0.3048, d_m, rtol=1e-9)
    # drillcpp rigstate: CSV by name, LAS by index and legend, the same states
    rs_csv, rs_las = tmp_path / "s.csv", tmp_path / "s.las"
    for out in (rs_csv, rs_las):
        assert cli.main(["rigstate", LOG, "--map", MAP, "-o", str(out)]) == 0
    assert rs_las.read_text().startswith("~V")
    with open(rs_csv, newline="") as f:
        rows = list(csv.reader(f))
    las = lasio.read(str(rs_las))
    assert las.params["STATES"].value == STATE_LEGEND
    assert [STATES[int(v)] for v in las["RIG_STATE"]] == [r[rows[0].index("rig_state")] for r in rows[1:]]
    np.testing.assert_array_equal(las["RIG_STATE_CODE"], [float(r[rows[0].index("rig_state_code")]) for r in rows[1:]])
