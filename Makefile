# drillcpp: `make demo` and `make test` set up everything they need on a fresh
# Debian machine with Python 3.11 (apt packages, a virtual environment, the
# package), then run.
PY ?= python3
VENV := .venv
VPY := $(VENV)/bin/python
BUILD := build
APT_PKGS := libeigen3-dev libtomlplusplus-dev pkg-config g++ gcc make chromium chromium-driver
PIP_PKGS := meson-python meson ninja numpy cffi tomli-w pint lasio defusedxml matplotlib pytest wellpathpy scipy distributed plotly selenium
export PATH := $(abspath $(VENV))/bin:$(PATH)

.PHONY: dashboard-png demo test test-v3 bench robustness setup sysdeps clean fuzz fuzz-build fuzz-case-load test-sanitize

sysdeps:
	@missing=""; \
	for p in $(APT_PKGS); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	$(PY) -c "import venv, ensurepip" >/dev/null 2>&1 || missing="$$missing python3-venv"; \
	if [ -n "$$missing" ]; then \
	  echo "apt-get install:$$missing"; \
	  SUDO=""; [ "$$(id -u)" -eq 0 ] || SUDO=sudo; \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$missing; \
	fi

$(VENV)/.stamp: pyproject.toml Makefile
	$(PY) -m venv $(VENV)
	$(VPY) -m pip install -q --upgrade pip
	$(VPY) -m pip install -q $(PIP_PKGS)
	touch $@

# The Python package with the shared library inside it (meson-python); the
# build directory is kept so rebuilds are incremental.
setup: sysdeps $(VENV)/.stamp
	$(VPY) -m pip install -q --no-build-isolation --no-deps -Cbuild-dir=$(BUILD)/py .

$(BUILD)/c/build.ninja: | sysdeps $(VENV)/.stamp
	meson setup $(BUILD)/c --buildtype=release

demo: setup
	$(VENV)/bin/drillcpp demo --out out

test: setup $(BUILD)/c/build.ninja
	meson test -C $(BUILD)/c --print-errorlogs
	$(VPY) -m pytest -q tests
	$(MAKE) --no-print-directory test-v3

# The whole core built for x86-64-v3 (AVX2, FMA) without clones, so the AVX2
# code runs on every test machine that can run it, AVX-512 ones included: the
# C++ tests and the physics tests of pytest against that library. Skipped,
# with a line saying so, on a CPU without x86-64-v3 (asked of the baseline
# build's kernel test, which checks the CPU before running any AVX2 code).
V3_BUILD := $(BUILD)/v3
$(V3_BUILD)/build.ninja: | sysdeps $(VENV)/.stamp
	meson setup $(V3_BUILD) --buildtype=release -Dclones=false -Dcpu_level=x86-64-v3

test-v3: setup $(BUILD)/c/build.ninja $(V3_BUILD)/build.ninja
	meson compile -C $(BUILD)/c test_kernels_x86-64-v3
	@$(BUILD)/c/test_kernels_x86-64-v3 >/dev/null; rc=$$?; \
	if [ $$rc -eq 77 ]; then echo "test-v3: this CPU cannot run x86-64-v3; skipped"; exit 0; fi; \
	set -e; meson compile -C $(V3_BUILD); \
	meson test -C $(V3_BUILD) --suite cpp --print-errorlogs; \
	DRILLCPP_LIBRARY=$(abspath $(V3_BUILD))/libdrillcpp.so DRILLCPP_HEADER=$(abspath include/drillcpp.h) \
	DRILLCPP_VERSION_HEADER=$(abspath $(V3_BUILD))/include/drillcpp_version.h \
	  $(VPY) -m pytest -q -m physics tests

bench: setup $(BUILD)/c/build.ninja
	meson compile -C $(BUILD)/c drillcpp_bench drillcpp_bench_observer
	$(VPY) bench/run_bench.py $(BUILD)/c/drillcpp_bench
	$(BUILD)/c/drillcpp_bench_observer cases/paper_1750m.toml
	$(VPY) bench/bench_rig_log.py
	$(VPY) bench/bench_wits0.py $(WITS0_BENCH)  # WITS0_BENCH=--quick: 60 s of log instead of 600 s

# The observer against one truth/model mismatch per row: writes docs/ROBUSTNESS.md
# (and docs/robustness_hour.png); ~1 min on 2 cores. ARGS="--only NAME" or "--quick".
robustness: setup
	$(VPY) bench/robustness.py $(ARGS)

# docs/dashboard.png: the dashboard of the paper's log replayed, in headless chromium.
dashboard-png: setup
	$(VPY) bench/dashboard_screenshot.py docs/dashboard.png

clean:
	rm -rf $(BUILD) $(VENV) out

# ---- Fuzzing (docs/TESTING.md) ----
# libFuzzer + ASan + UBSan with clang; each harness runs FUZZ_SECONDS. New
# crashes land in tests/fuzz/crashes/<harness>/ (keep them once fixed: `make
# test` replays them). The corpus grows in $(BUILD)/fuzz/corpus-*, seeded from
# tests/fuzz/corpus/.
FUZZ_SECONDS ?= 200
FUZZ_CXX ?= clang++
FUZZ_DIR := $(BUILD)/fuzz
FUZZ_FLAGS := -std=c++17 -g -O1 -fno-trapping-math -ffp-contract=off -fsanitize=fuzzer,address,undefined \
  -fno-sanitize-recover=undefined -DDRILLCPP_BUILDING -Iinclude -I$(BUILD)/c/include
CORE_SRC := $(wildcard cpp/*.cpp)

fuzz-sysdeps:
	@command -v $(FUZZ_CXX) >/dev/null 2>&1 && dpkg -s libclang-rt-dev >/dev/null 2>&1 || { \
	  SUDO=""; [ "$$(id -u)" -eq 0 ] || SUDO=sudo; \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq clang libclang-rt-dev; }
	@$(VPY) -c "import atheris" 2>/dev/null || $(VPY) -m pip install -q atheris

$(FUZZ_DIR)/fuzz_abi: tests/fuzz/fuzz_abi.cpp tests/fuzz/fuzz_contract.hpp $(CORE_SRC) $(wildcard cpp/*.hpp) include/drillcpp.h | $(BUILD)/c/build.ninja
	meson compile -C $(BUILD)/c  # generates drillcpp_version.h
	mkdir -p $(FUZZ_DIR)
	$(FUZZ_CXX) $(FUZZ_FLAGS) $$(pkg-config --cflags eigen3) tests/fuzz/fuzz_abi.cpp $(CORE_SRC) -o $@

# The case loader (drillcpp_case_load_string on the input text, then a brief
# simulator and observer run), with a dictionary of the parameter table's
# tables, keys and choices. The two toml++ 3.3.0 bugs it found (kept crashes
# in tests/fuzz/crashes/case_load/) are handled by the loader itself (its
# assertions off, non-ASCII refused before parsing: cpp/case_loader.cpp);
# FUZZ_CASE_LOAD_DEFS=-DFUZZ_SKIP_TOMLPP_UNREACHABLE restores the harness's
# old filter.
FUZZ_CASE_LOAD_DEFS ?=
$(FUZZ_DIR)/fuzz_case_load: tests/fuzz/fuzz_case_load.cpp tests/fuzz/fuzz_contract.hpp $(CORE_SRC) $(wildcard cpp/*.hpp) cpp/params.def \
  include/drillcpp.h | $(BUILD)/c/build.ninja
	meson compile -C $(BUILD)/c  # generates drillcpp_version.h
	mkdir -p $(FUZZ_DIR)
	$(FUZZ_CXX) $(FUZZ_FLAGS) $(FUZZ_CASE_LOAD_DEFS) $$(pkg-config --cflags eigen3) tests/fuzz/fuzz_case_load.cpp \
	  $(CORE_SRC) -o $@

# Checkpoints (drillcpp_obs_load): raw, mutated and resealed checkpoints.
$(FUZZ_DIR)/fuzz_checkpoint: tests/fuzz/fuzz_checkpoint.cpp tests/fuzz/fuzz_contract.hpp $(CORE_SRC) $(wildcard cpp/*.hpp) \
  include/drillcpp.h | $(BUILD)/c/build.ninja
	meson compile -C $(BUILD)/c  # generates drillcpp_version.h
	mkdir -p $(FUZZ_DIR)
	$(FUZZ_CXX) $(FUZZ_FLAGS) -Icpp $$(pkg-config --cflags eigen3) tests/fuzz/fuzz_checkpoint.cpp $(CORE_SRC) -o $@

$(FUZZ_DIR)/case_load.dict: tests/fuzz/case_load_dict.py cpp/params.def | setup
	mkdir -p $(FUZZ_DIR)
	$(VPY) tests/fuzz/case_load_dict.py > $@

fuzz-build: setup fuzz-sysdeps $(FUZZ_DIR)/fuzz_abi $(FUZZ_DIR)/fuzz_case_load $(FUZZ_DIR)/fuzz_checkpoint $(FUZZ_DIR)/case_load.dict

# One harness alone: `make fuzz-case-load FUZZ_SECONDS=300`. Run from the
# source root (a seed reads tests/data/stations.csv); soft findings (messages
# without a location, loaded cases the simulator refuses) are counted in the
# log, crashes land in tests/fuzz/crashes/case_load/.
FUZZ_CASE_LOAD = $(FUZZ_DIR)/fuzz_case_load -max_total_time=$(FUZZ_SECONDS) -timeout=10 -rss_limit_mb=2048 \
  -max_len=8192 -print_final_stats=1 -dict=$(FUZZ_DIR)/case_load.dict -artifact_prefix=tests/fuzz/crashes/case_load/ \
  $(FUZZ_DIR)/corpus-case_load tests/fuzz/corpus/case_load tests/fuzz/corpus/case tests/fuzz/crashes/case
fuzz-case-load: setup fuzz-sysdeps $(FUZZ_DIR)/fuzz_case_load $(FUZZ_DIR)/case_load.dict
	@mkdir -p $(FUZZ_DIR)/corpus-case_load tests/fuzz/crashes/case_load; \
	echo "== fuzz_case_load ($(FUZZ_SECONDS) s)"; \
	rc=0; $(FUZZ_CASE_LOAD) > $(FUZZ_DIR)/fuzz_case_load.log 2>&1 || rc=1; \
	grep -E '^(Done|stat::number_of_executed_units|stat::average_exec_per_sec)|soft finding|SUMMARY|ERROR|violation' \
	  $(FUZZ_DIR)/fuzz_case_load.log; \
	[ $$rc -eq 0 ] || { echo "fuzz: findings saved in tests/fuzz/crashes/case_load/ (log $(FUZZ_DIR)/fuzz_case_load.log)"; exit 1; }

# One fuzzer at a time (the machine is shared); a crash stops that harness
# and fails the target after all four have run.
fuzz: fuzz-build
	@mkdir -p $(FUZZ_DIR)/corpus-abi $(FUZZ_DIR)/corpus-case $(FUZZ_DIR)/corpus-log $(FUZZ_DIR)/corpus-case_load \
	  $(FUZZ_DIR)/corpus-checkpoint tests/fuzz/crashes/checkpoint tests/fuzz/crashes/abi tests/fuzz/crashes/case tests/fuzz/crashes/log tests/fuzz/crashes/case_load; \
	rc=0; \
	echo "== fuzz_abi ($(FUZZ_SECONDS) s)"; \
	$(FUZZ_DIR)/fuzz_abi -max_total_time=$(FUZZ_SECONDS) -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
	  -artifact_prefix=tests/fuzz/crashes/abi/ $(FUZZ_DIR)/corpus-abi tests/fuzz/corpus/abi \
	  > $(FUZZ_DIR)/fuzz_abi.log 2>&1 || rc=1; \
	grep -E '^(Done|stat::number_of_executed_units|stat::average_exec_per_sec)|SUMMARY|ERROR' $(FUZZ_DIR)/fuzz_abi.log; \
	echo "== fuzz_checkpoint ($(FUZZ_SECONDS) s)"; \
	$(FUZZ_DIR)/fuzz_checkpoint -max_total_time=$(FUZZ_SECONDS) -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
	  -artifact_prefix=tests/fuzz/crashes/checkpoint/ $(FUZZ_DIR)/corpus-checkpoint tests/fuzz/corpus/checkpoint \
	  > $(FUZZ_DIR)/fuzz_checkpoint.log 2>&1 || rc=1; \
	grep -E '^(Done|stat::number_of_executed_units|stat::average_exec_per_sec)|SUMMARY|ERROR|violation' $(FUZZ_DIR)/fuzz_checkpoint.log; \
	echo "== fuzz_case_load ($(FUZZ_SECONDS) s)"; \
	$(FUZZ_CASE_LOAD) > $(FUZZ_DIR)/fuzz_case_load.log 2>&1 || rc=1; \
	grep -E '^(Done|stat::number_of_executed_units|stat::average_exec_per_sec)|soft finding|SUMMARY|ERROR|violation' \
	  $(FUZZ_DIR)/fuzz_case_load.log; \
	for h in case log; do \
	  echo "== fuzz_$$h ($(FUZZ_SECONDS) s)"; \
	  $(VPY) tests/fuzz/fuzz_$$h.py -max_total_time=$(FUZZ_SECONDS) -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
	    -artifact_prefix=tests/fuzz/crashes/$$h/ $(FUZZ_DIR)/corpus-$$h tests/fuzz/corpus/$$h \
	    > $(FUZZ_DIR)/fuzz_$$h.log 2>&1 || rc=1; \
	  grep -E '^(Done|stat::number_of_executed_units|stat::average_exec_per_sec)|Uncaught|SUMMARY|ERROR' $(FUZZ_DIR)/fuzz_$$h.log; \
	done; \
	[ $$rc -eq 0 ] || { echo "fuzz: findings saved in tests/fuzz/crashes/ (logs in $(FUZZ_DIR)/)"; exit 1; }

# ---- Sanitizers: a separate build with ASan + UBSan (gcc), the meson tests
# and the whole pytest suite against that library.
SAN_BUILD := $(BUILD)/san
$(SAN_BUILD)/build.ninja: | sysdeps $(VENV)/.stamp
	meson setup $(SAN_BUILD) --buildtype=debugoptimized -Db_sanitize=address,undefined -Db_lundef=false

test-sanitize: setup $(SAN_BUILD)/build.ninja
	meson compile -C $(SAN_BUILD)
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
	  meson test -C $(SAN_BUILD) --print-errorlogs
	DRILLCPP_LIBRARY=$(abspath $(SAN_BUILD))/libdrillcpp.so DRILLCPP_HEADER=$(abspath include/drillcpp.h) \
	DRILLCPP_VERSION_HEADER=$(abspath $(SAN_BUILD))/include/drillcpp_version.h \
	LD_PRELOAD="$$(gcc -print-file-name=libasan.so) $$(gcc -print-file-name=libubsan.so)" \
	ASAN_OPTIONS=detect_leaks=0 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
	  $(VPY) -m pytest -q tests
