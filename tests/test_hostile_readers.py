"""The log readers and units under hostile input (issue 22): each input ends in
a correct reading or in one clear line naming the field, the value and the
likely mistake. Real files through drillcpp.io and the CLI, the real library."""
from __future__ import annotations

import math
import subprocess
import sys
import time
import re
from pathlib import Path

import pytest

from drillcpp import cli, io
from drillcpp.io import witsml as witsml_reader
from drillcpp._ffi import InvalidInputError
from test_cli_errors import one_error

ROOT = Path(__file__).resolve().parents[1]
FT, LBF, G0 = 0.3048, 4.4482216152605, 9.80665   # exact definitions: m, N, m/s^2
USFT = 1200 / 3937                                 # the US survey foot, m
RPM = 2 * math.pi / 60


# ---- 3. rig spellings win over pint's prefix parsing ----

# Every spelling of README "Units" (its list of rig spellings): (quantity, SI factor).
README_SPELLINGS = {
    "rpm": ("speed", RPM), "RPM": ("speed", RPM), "1/min": ("speed", RPM), "rad/s": ("speed", 1.0),
    "N.m": ("torque", 1.0), "Nm": ("torque", 1.0), "kN.m": ("torque", 1e3), "kNm": ("torque", 1e3),
    "kN-m": ("torque", 1e3), "ft.lbf": ("torque", FT * LBF), "ft-lbf": ("torque", FT * LBF),
    "lbf.ft": ("torque", FT * LBF), "kft.lbf": ("torque", 1e3 * FT * LBF), "kft-lbf": ("torque", 1e3 * FT * LBF),
    "N": ("force", 1.0), "kN": ("force", 1e3), "daN": ("force", 10.0), "lbf": ("force", LBF), "lb": ("force", LBF),
    "klbf": ("force", 1e3 * LBF), "klb": ("force", 1e3 * LBF), "kips": ("force", 1e3 * LBF), "kgf": ("force", G0),
    "kg": ("force", G0), "t": ("force", 1e3 * G0), "tonne-force": ("force", 1e3 * G0),
    "m/h": ("velocity", 1 / 3600), "m/hr": ("velocity", 1 / 3600), "ft/h": ("velocity", FT / 3600),
    "ft/hr": ("velocity", FT / 3600), "fph": ("velocity", FT / 3600), "m/s": ("velocity", 1.0),
    "m": ("length", 1.0), "ft": ("length", FT), "F": ("length", FT), "M": ("length", 1.0), "usft": ("length", USFT),
    "s": ("time", 1.0), "ms": ("time", 1e-3), "min": ("time", 60.0), "h": ("time", 3600.0),
}


def readme_spellings():
    text = (ROOT / "README.md").read_text()
    part = text.split("Rig spellings are normalised first:", 1)[1].split("Case does not matter", 1)[0]
    return set(re.findall(r"`([^`]+)`", part))


def test_the_readme_lists_exactly_the_spellings_tested():
    assert readme_spellings() == set(README_SPELLINGS)


@pytest.mark.parametrize("spelling", sorted(README_SPELLINGS))
@pytest.mark.parametrize("case", ["upper", "lower"])
def test_every_readme_spelling_in_both_cases(spelling, case):
    quantity, want = README_SPELLINGS[spelling]
    unit = spelling.upper() if case == "upper" else spelling.lower()
    assert io.unit_factor(unit, quantity) == pytest.approx(want, rel=1e-12), unit


def test_milli_and_mega_newton_metre_are_read_as_written():
    assert io.unit_factor("mN.m", "torque") == pytest.approx(1e-3)
    assert io.unit_factor("MN.m", "torque") == pytest.approx(1e6)
    assert io.unit_factor("MN.M", "torque") == pytest.approx(1e6)


@pytest.mark.parametrize("unit", ["uft", "Mft", "mlbf"])
def test_a_prefix_pint_would_read_off_a_non_si_unit_is_refused(unit):
    with pytest.raises(InvalidInputError, match=f"{unit!r} would be read as"):
        io.unit_factor(unit, "length" if "ft" in unit else "force")


def test_survey_in_us_survey_feet_through_the_cli(tmp_path, capsys):
    src, out = tmp_path / "survey.csv", tmp_path / "out.csv"
    src.write_text("MD (usft),Inc,Azi\n0,0,0\n1000,1,10\n2500,3,20\n")
    assert cli.main(["survey", str(src), "-o", str(out)]) == 0
    assert f"MD 0 to {2500 * USFT:.6g} m" in capsys.readouterr().out


def test_log_depth_units_row_in_usft(tmp_path):
    src = tmp_path / "log.csv"
    src.write_text("TIME,RPM,TQ,BDEP\ns,rpm,kN.m,usft\n0,60,5,8202\n0.1,60,5,8202.5\n")
    d = io.read_log(str(src), needs=io.ESTIMATE_NEEDS)
    assert d["bit_depth_m"][0] == pytest.approx(8202 * USFT)


# ---- 6. two sources give a column different units: an error naming both ----

def witsml(unit_list, info_rop):
    return f"""<?xml version='1.0' encoding='utf-8'?>
<logs xmlns="http://www.witsml.org/schemas/1series" version="1.4.1.1">
  <log uid="L">
    <logCurveInfo uid="TIME"><mnemonic>TIME</mnemonic></logCurveInfo>
    <logCurveInfo uid="SRPM"><mnemonic>SRPM</mnemonic><unit>rpm</unit></logCurveInfo>
    <logCurveInfo uid="STOR"><mnemonic>STOR</mnemonic><unit>kN.m</unit></logCurveInfo>
    <logCurveInfo uid="ROPA"><mnemonic>ROPA</mnemonic><unit>{info_rop}</unit></logCurveInfo>
    <logData>
      <mnemonicList>TIME,SRPM,STOR,ROPA</mnemonicList>
      <unitList>{unit_list}</unitList>
      <data>2025-03-14T08:00:00.100Z,60,5,10</data>
      <data>2025-03-14T08:00:00.200Z,60,5,10</data>
    </logData>
  </log>
</logs>
"""


@pytest.mark.parametrize("name,text,needles", [
    ("header_vs_row.csv", "TIME,RPM,TQ,ROP (ft/h)\ns,rpm,kN.m,m/h\n0,60,5,10\n",
     ["'ROP (ft/h)' (rop)", "'m/h' in the units row", "'ft/h' in the header 'ROP (ft/h)'"]),
    ("si_name_vs_row.csv", "t_s,omega_td_rad_s,tau_top_Nm\ns,rpm,N.m\n0,6,5000\n",
     ["'omega_td_rad_s' (omega_td)", "'rpm' in the units row", "'rad/s' in the name 'omega_td_rad_s'"]),
    ("witsml.xml", witsml(",rpm,kN.m,ft/h", "m/h"),
     ["'ROPA' (rop)", "'ft/h' in <unitList>", "'m/h' in <logCurveInfo> of ROPA"]),
])
def test_two_units_for_one_column_are_an_error_naming_both(tmp_path, name, text, needles):
    src = tmp_path / name
    src.write_text(text)
    with pytest.raises(InvalidInputError) as e:
        io.read_log(str(src), needs=io.ESTIMATE_NEEDS)
    for needle in needles:
        assert needle in str(e.value)


def test_a_map_unit_against_the_file_unit_is_an_error(tmp_path):
    src, m = tmp_path / "log.csv", tmp_path / "map.toml"
    src.write_text("TIME,RPM,TQ\ns,rpm,kN.m\n0,60,5\n")
    m.write_text('torque = {column = "TQ", unit = "kft.lbf"}\n')
    with pytest.raises(InvalidInputError, match=r"'kft.lbf' in --map .* torque.unit and 'kN.m' in the units row"):
        io.read_log(str(src), str(m), needs=io.ESTIMATE_NEEDS)


@pytest.mark.parametrize("name,text", [
    ("spellings.csv", "TIME,RPM,TQ,ROP (ft/h)\ns,rpm,kN.m,fph\n0,60,5,10\n"),
    ("si_name.csv", "t_s,omega_td_rad_s,tau_top_Nm\ns,rad/s,N.m\n0,6,5000\n"),
    ("rpm_alias.csv", "TIME,RPM,TQ\ns,rad/s,kN.m\n0,6,5\n"),   # RPM alone suggests rpm: the units row says
    ("not_a_unit.csv", "TIME,RPM,Torque (avg)\ns,rpm,kN.m\n0,60,5\n"),
    ("witsml.xml", witsml(",rpm,kN.m,ft/h", "ft/hr")),
])
def test_equal_units_spelled_differently_agree(tmp_path, name, text):
    src = tmp_path / name
    src.write_text(text)
    d = io.read_log(str(src), needs=io.ESTIMATE_NEEDS)
    assert d["omega_td_rad_s"][0] == pytest.approx(6.0 if "rad" in text.split("\n")[1] else 60 * RPM)


# ---- 7. --follow detects the delimiter and comma decimals from what it has read ----

CASE = str(ROOT / "cases" / "paper_1750m.toml")
SEMI = ROOT / "examples" / "data" / "paper_1750m_semicolon.csv"
SEMI_MAP = str(ROOT / "examples" / "data" / "paper_1750m_semicolon.map.toml")


def run_cli(*args, stdin=None, timeout=300):
    return subprocess.run([sys.executable, "-m", "drillcpp", *args], input=stdin, capture_output=True, text=True,
                          timeout=timeout)


def test_follow_reads_the_shipped_semicolon_comma_decimal_file_as_the_batch_run(tmp_path):
    log = tmp_path / "semi.csv"
    log.write_text("".join(SEMI.read_text(encoding="utf-8-sig").splitlines(True)[:32]), encoding="utf-8-sig")
    batch, live, piped = tmp_path / "batch.csv", tmp_path / "live.csv", tmp_path / "piped.csv"
    r = run_cli("estimate", CASE, "--data", str(log), "--map", SEMI_MAP, "-o", str(batch))
    assert r.returncode == 0, r.stderr
    r = run_cli("estimate", CASE, "--data", str(log), "--map", SEMI_MAP, "--follow", "--idle-exit", "0.5",
                "-o", str(live))
    assert r.returncode == 0, r.stderr
    r = run_cli("estimate", CASE, "--data", "-", "--map", SEMI_MAP, "--follow", "-o", str(piped),
                stdin=log.read_text(encoding="utf-8-sig"))
    assert r.returncode == 0, r.stderr
    assert live.read_text() == batch.read_text() == piped.read_text()
    assert len(batch.read_text().splitlines()) == 31


# ---- 14. one clear line instead of a confusing one ----

@pytest.mark.parametrize("preamble", ["Rig 7 export of Time, RPM, Torque\n", "Channels;Time;RPM\n",
                                      "Time, RPM\nfrom the rig 7 logger\n"])
def test_a_preamble_line_naming_time_and_rpm_is_not_the_header(tmp_path, preamble):
    src = tmp_path / "log.csv"
    src.write_text(preamble + "Time,RPM,TQ\ns,rpm,kN.m\n0,60,5\n0.1,61,5\n")
    d = io.read_log(str(src), needs=io.ESTIMATE_NEEDS)
    assert d["omega_td_rad_s"].tolist() == pytest.approx([60 * RPM, 61 * RPM])
    assert d["tau_top_Nm"].tolist() == [5000.0, 5000.0]


LAS = (ROOT / "tests" / "fuzz" / "corpus" / "log" / "time_log.las").read_text()


def test_follow_on_a_las_file_says_follow_reads_csv(tmp_path):
    src = tmp_path / "log.las"
    src.write_text(LAS)
    for r in (run_cli("estimate", CASE, "--data", str(src), "--follow", "--idle-exit", "0.5", "-o",
                      str(tmp_path / "o.csv"), timeout=60),
              run_cli("estimate", CASE, "--data", "-", "--follow", "-o", "-", stdin=LAS, timeout=60)):
        assert r.returncode == 2
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and "--follow reads CSV rows only, and this looks like LAS" in lines[0], r.stderr


# ---- 8. only a line ended by a newline is a sample in a live feed ----

LIVE = "t_s,omega_td_rad_s,tau_top_Nm\n" + "".join(f"{0.01 * k:.2f},6,9007.37\n" for k in range(5))


def partial_dropped(r):
    assert r.returncode == 0, r.stderr
    warned = [x for x in r.stderr.splitlines() if "the feed ended in the middle of a line" in x]
    assert len(warned) == 1 and "'0.05,6,90'" in warned[0] and "line 7" in warned[0], r.stderr


def test_a_partial_last_line_on_stdin_is_dropped_with_one_warning(tmp_path):
    r = run_cli("estimate", CASE, "--data", "-", "--follow", "-o", "-", stdin=LIVE + "0.05,6,90")
    partial_dropped(r)
    rows = r.stdout.splitlines()[1:]
    assert [x.split(",")[0] for x in rows] == ["0", "0.01", "0.02", "0.03", "0.04"]


def test_a_partial_last_line_of_a_file_idle_past_idle_exit_is_dropped(tmp_path):
    src, out = tmp_path / "live.csv", tmp_path / "est.csv"
    src.write_text(LIVE + "0.05,6,90")
    r = run_cli("estimate", CASE, "--data", str(src), "--follow", "--idle-exit", "0.5", "-o", str(out))
    partial_dropped(r)
    assert len(out.read_text().splitlines()) == 6


CSV = "TIME,RPM,TQ\ns,rpm,kN.m\n0,60,5\n0.1,60,5\n"


@pytest.mark.parametrize("encoding", ["utf-16", "utf-16-be", "utf-32"])
def test_a_utf16_csv_with_a_byte_order_mark_is_decoded(tmp_path, encoding):
    src = tmp_path / "log.csv"
    src.write_bytes(("\ufeff" + CSV).encode(encoding) if encoding.endswith("be") else CSV.encode(encoding))
    d = io.read_log(str(src), needs=io.ESTIMATE_NEEDS)
    assert d["tau_top_Nm"].tolist() == [5000.0, 5000.0]


def test_a_utf16_las_with_a_byte_order_mark_is_decoded(tmp_path):
    src = tmp_path / "log.las"
    src.write_bytes(LAS.encode("utf-16"))
    assert len(io.read_log(str(src), needs=io.ESTIMATE_NEEDS)["t_s"]) == 8


def test_a_utf16_csv_without_a_byte_order_mark_is_refused_in_one_line(tmp_path, capsys):
    src = tmp_path / "log.csv"
    src.write_bytes(CSV.encode("utf-16-le"))
    line = one_error(capsys, cli.main(["estimate", CASE, "--data", str(src), "-o", str(tmp_path / "o.csv")]),
                     "line 1 has NUL characters: a UTF-16 file without a byte-order mark")
    assert "\\x00" not in line and "\x00" not in line


@pytest.mark.parametrize("vers,shown", [("7.0", "VERS = 7.0 is not"), ("abc", "VERS = abc is not")])
def test_a_las_version_lasio_does_not_read_is_named_with_the_versions_read(tmp_path, capsys, vers, shown):
    src = tmp_path / "log.las"
    src.write_text(LAS.replace("VERS.   2.0", f"VERS.   {vers}"))
    line = one_error(capsys, cli.main(["estimate", CASE, "--data", str(src), "-o", str(tmp_path / "o.csv")]),
                     shown)
    assert "line 2:" in line and "LAS 1.2, 2.0, 3.0" in line and "np.float64" not in line


def test_ansi_escapes_and_newlines_in_names_stay_escaped_on_one_line(tmp_path, capsys):
    src = tmp_path / "log.csv"
    src.write_text("TIME,RPM,\x1b[2J\x1b[31mEvil\u202e\n0,60,5\n")
    line = one_error(capsys, cli.main(["estimate", CASE, "--data", str(src), "-o", str(tmp_path / "o.csv")]),
                     "no torque column")
    assert "\x1b" not in line and "\u202e" not in line and "\\x1b[2J\\x1b[31mEvil\\u202e" in line
    xml = tmp_path / "log.xml"  # a newline in a WITSML mnemonic (a character reference): the message goes on
    xml.write_text(witsml(",rpm,kN.m,ft/h", "ft/h").replace("TIME,SRPM,STOR", "TIME,SP&#10;EED&#13;X,STOR"))
    line = one_error(capsys, cli.main(["estimate", CASE, "--data", str(xml), "-o", str(tmp_path / "o.csv")]),
                     "no surface (top-drive) speed column")
    assert "SP\\nEED\\rX" in line and line.rstrip().endswith('unit = "..."})')
    src.write_text("TIME,RPM,TQ,\x1b[31mEvil\ns,rpm,kN.m,-\n0,60,5,1\n")  # a warning naming the column: escaped too
    assert cli.main(["estimate", CASE, "--data", str(src), "-o", str(tmp_path / "o.csv")]) == 0
    err = capsys.readouterr().err
    assert "\x1b" not in err and "\\x1b[31mEvil" in err


# ---- 10. bounded work: a LAS header lasio would take minutes over is refused first ----

@pytest.mark.parametrize("what,text,needle", [
    ("2 MB value", LAS.replace("COMP.   ", "COMP.   " + "x" * (2 << 20), 1),
     "line 10: a LAS header line (~W section) of more than 1024 characters"),
    ("13,000 parameters", LAS.replace("~Other", "".join(f"P{i}. {'x' * 70} : d\n" for i in range(13000))
                                      + "~Other", 1), "more than 1000 LAS header items"),
])
def test_a_las_header_lasio_would_take_minutes_over_is_refused_at_once(tmp_path, capsys, what, text, needle):
    src = tmp_path / "log.las"
    src.write_text(text)
    t0 = time.perf_counter()
    one_error(capsys, cli.main(["estimate", CASE, "--data", str(src), "-o", str(tmp_path / "o.csv")]), needle)
    assert time.perf_counter() - t0 < 5.0, what   # was 53-71 s at 1 MB, over 120 s at 2 MB; 200 s


def test_long_free_text_in_other_and_a_header_at_the_bounds_are_read(tmp_path):
    src = tmp_path / "log.las"
    src.write_text(LAS.replace("~ASCII", "y" * 300_000 + "\n~ASCII", 1)
                   .replace("COMP.   ", "COMP.   " + "x" * 900, 1))
    assert len(io.read_log(str(src), needs=io.ESTIMATE_NEEDS)["t_s"]) == 8


def big_witsml(rows, stamps=False):
    data = "".join(f"      <data>{'2025-03-14T08:00:%06.3fZ' % (k * 0.01 % 60) if stamps else f'{k * 0.01:.2f}'},"
                   f"{60 + k % 7},{5 + k % 3}.25,10</data>\n" for k in range(rows))
    return witsml(",rpm,kN.m,m/h", "m/h").replace(
        "      <data>2025-03-14T08:00:00.100Z,60,5,10</data>\n      <data>2025-03-14T08:00:00.200Z,60,5,10</data>\n",
        data).replace("<logCurveInfo uid=\"TIME\"><mnemonic>TIME</mnemonic>",
                      "<logCurveInfo uid=\"TIME\"><mnemonic>TIME</mnemonic>" + ("" if stamps else "<unit>s</unit>"))


def test_a_witsml_log_is_read_in_memory_about_its_size(tmp_path):
    import tracemalloc
    src = tmp_path / "big.xml"
    src.write_text(big_witsml(40_000))
    size = src.stat().st_size
    io.read_log(str(ROOT / "tests" / "fuzz" / "corpus" / "log" / "time_log_witsml.xml"))  # imports, pint: not counted
    tracemalloc.start()
    try:
        d = io.read_log(str(src), needs=io.ESTIMATE_NEEDS)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert len(d["t_s"]) == 40_000 and d["t_s"][-1] == pytest.approx(399.99)
    # 2.6x (the floats of short numbers take more than their text, and read_log holds them twice); was 15x
    assert peak < 4.0 * size, f"peak {peak / 2**20:.1f} MiB for a {size / 2**20:.1f} MiB file"


def test_witsml_rows_across_chunks_and_text_columns_read_as_one(tmp_path, monkeypatch):
    monkeypatch.setattr(witsml_reader, "_WITSML_CHUNK", 3)
    src = tmp_path / "log.xml"
    src.write_text(big_witsml(10, stamps=True).replace(",62,", ",NULL,"))  # a null word in the 2nd chunk
    d = io.read_log(str(src), needs=io.ESTIMATE_NEEDS)
    want = [60 + k % 7 for k in range(10)]
    want[2] = want[9] = math.nan
    assert d["omega_td_rad_s"] / RPM == pytest.approx(want, nan_ok=True)
    assert d["t_s"] == pytest.approx([0.01 * k for k in range(10)])
    src.write_text(big_witsml(10).replace("<data>0.07,", "<data>0.07,1,"))
    with pytest.raises(InvalidInputError, match=r"line 18: 5 values but the log names 4 curves"):
        io.read_log(str(src), needs=io.ESTIMATE_NEEDS)
    src.write_text(big_witsml(10).replace("<logData>\n      <mnemonicList>TIME,SRPM,STOR,ROPA</mnemonicList>",
                                          "<logData>").replace("</logData>", "<mnemonicList>TIME,STOR,SRPM,ROPA"
                                                               "</mnemonicList></logData>"))
    with pytest.raises(InvalidInputError, match=r"come after its first <data> rows"):
        io.read_log(str(src), needs=io.ESTIMATE_NEEDS)
