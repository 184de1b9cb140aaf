"""Replays the fuzz corpus and every saved crash of the Python loaders
(tests/fuzz/corpus/{case,log}, tests/fuzz/crashes/{case,log}): each input must
load or raise DrillcppError; loaded cases run briefly (tests/fuzz/pyfuzz_common.py)."""
import os
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
FUZZ = os.path.join(HERE, "fuzz")
sys.path.insert(0, FUZZ)
import pyfuzz_common  # noqa: E402


def inputs(kind):
    out = []
    for d in ("corpus", "crashes"):
        root = os.path.join(FUZZ, d, kind)
        if os.path.isdir(root):
            out += [os.path.join(d, kind, f) for f in sorted(os.listdir(root)) if not f.startswith(".")]
    return out


@pytest.mark.parametrize("name", inputs("case"))
def test_case_input(name):
    with open(os.path.join(FUZZ, name), "rb") as f:
        pyfuzz_common.check_case_bytes(f.read())


@pytest.mark.parametrize("name", inputs("log"))
def test_log_input(name):
    with open(os.path.join(FUZZ, name), "rb") as f:
        pyfuzz_common.check_log_bytes(f.read())


def test_corpus_present():
    assert len(inputs("case")) >= 2 and len(inputs("log")) >= 2
