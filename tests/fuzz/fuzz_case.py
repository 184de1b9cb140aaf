"""atheris harness: case files through drillcpp.Case.load (tomllib, from_dict),
then briefly through the simulator and the observer (bounded cells and steps).

    .venv/bin/python tests/fuzz/fuzz_case.py -max_total_time=200 CORPUS_DIR tests/fuzz/corpus/case

Any exception other than drillcpp.DrillcppError is a finding (atheris saves
the input as crash-*)."""
import os
import sys

import atheris

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
with atheris.instrument_imports(include=["drillcpp", "tomllib", "pyfuzz_common"]):
    import pyfuzz_common


def main():
    atheris.Setup(sys.argv, lambda data: pyfuzz_common.check_case_bytes(data))
    atheris.Fuzz()


if __name__ == "__main__":
    main()
