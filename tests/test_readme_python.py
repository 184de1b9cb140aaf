"""README.md's "Build a case in Python" block, run as written.

The fenced ``python`` block after the marker comment is executed from the
source root (it loads cases/well_b.toml by a relative path); what it prints
must be what its comments say."""
from __future__ import annotations

import contextlib
import io
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
MARKER = "<!-- tested by tests/test_readme_python.py"


def readme_block() -> str:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    assert text.count(MARKER) == 1, "README.md needs exactly one marker comment for this test"
    m = re.match(r"<!--.*?-->\n```python\n(.*?)\n```\n", text[text.index(MARKER):], re.S)
    assert m, "the marker comment must be followed directly by a fenced python block"
    return m.group(1) + "\n"


def test_readme_python_block_runs_as_written(monkeypatch):
    block = readme_block()
    for needle in ("dc.Case(", "sections=[dc.Section(", "survey=dc.Survey(", "length_ft", "od_in", "wob_klbf",
                   'case.value("numerics.duration_s")', "dc.Case.load(", "to_toml()", "dc.CaseError"):
        assert needle in block, needle
    monkeypatch.chdir(ROOT)
    out = io.StringIO()
    ns: dict = {}
    with contextlib.redirect_stdout(out):
        exec(compile(block, "README.md", "exec"), ns)  # noqa: S102 (the README's own code)
    lines = out.getvalue().splitlines()
    assert float(lines[0]) == 5085 * 0.3048          # length_ft read in m
    assert lines[1:4] == ["20.0", "0.01", "0.2"]     # given, then the core's defaults
    assert lines[4] == "(2000, 17)"
    assert lines[5] == "2 0.195"
    assert lines[6].startswith("[section] has no key 'od_mm' (known: length_m, length_ft, od_m, od_in")
    # a case built in Python goes to the core key by key: the message names the key, no TOML line
    assert re.fullmatch(r"section\[0\] \(drill pipe\)\.od_m = 5 m is beyond 1 m: .*write od_in",
                        lines[7]), lines[7]
    assert len(lines) == 8
    # the printed values are the ones the comments promise
    for comment in ("# 1549.908", "# 20.0", "# 0.01", "# 0.2", "# (2000, 17)", "# 2 0.195"):
        assert comment in block, comment


def _backticked_after(text: str, lead: str) -> list[str]:
    """The comma- or space-separated names of the first `...` span after `lead`."""
    assert text.count(lead) == 1, f"README.md: {lead!r} must appear once"
    m = re.search(r"`([^`]*)`", text[text.index(lead):], re.S)
    assert m, lead
    return m.group(1).replace(",", " ").split()


def test_readme_column_lists_are_what_a_run_gives(tmp_path):
    """The README's simulator columns (the `drillcpp simulate` CSV list, the Python
    block's `(1000, N)` comment and the table of dc.* lists) against a real run: a user
    reads them to index the CSV and the Table, so a column the core adds must show
    there (they once said 13 columns when a run gave 17)."""
    import subprocess
    import sys

    import drillcpp as dc
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    with dc.Simulator(dc.Case.load(str(ROOT / "cases" / "well_b.toml"))) as sim:
        block = sim.run(1000)
    assert list(block.columns) == list(dc.COLUMNS)
    m = re.search(r"block = sim\.run\(1000\) +# \((\d+), (\d+)\) Table, columns dc\.COLUMNS", text)
    assert m, "README.md: the Python block's sim.run(1000) comment"
    assert (int(m.group(1)), int(m.group(2))) == block.shape
    # the CSV `drillcpp simulate` writes
    csv = tmp_path / "out.csv"
    r = subprocess.run([sys.executable, "-m", "drillcpp", "simulate", str(ROOT / "cases" / "well_b.toml"),
                        "-o", str(csv), "--duration", "0.05"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    header = csv.read_text().splitlines()[0].split(",")
    assert _backticked_after(text, "The CSV has a header row and these SI columns, in this order:") == header
    assert header == list(block.columns)
    # the table of column lists
    for name in ("COLUMNS", "EST_COLUMNS", "MEAS_COLUMNS", "INPUTS", "PROFILE_COLUMNS"):
        row = re.search(rf"^\| `dc\.{name}` [^|]*\| `([^`]*)`", text, re.M)
        assert row, f"README.md: no table row for dc.{name}"
        assert row.group(1).split() == list(getattr(dc, name)), name
    # the observer's output columns `drillcpp estimate` writes
    lead = "Output columns: `"
    i = text.index(lead) + len(lead)
    listed = re.sub(r"`,?\s*then\s*`", ", ", text[i:text.index("`. Phase codes", i)]).replace(",", " ").split()
    assert listed == list(dc.EST_COLUMNS)
