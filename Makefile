# drillcpp: `make demo` and `make test` set up everything they need on a fresh
# Debian machine with Python 3.11 (apt packages, a virtual environment, the
# package), then run.
PY ?= python3
VENV := .venv
VPY := $(VENV)/bin/python
BUILD := build
APT_PKGS := libeigen3-dev pkg-config g++ gcc make
PIP_PKGS := meson-python meson ninja numpy cffi tomli-w matplotlib pytest wellpathpy
export PATH := $(abspath $(VENV))/bin:$(PATH)

.PHONY: demo test bench robustness setup sysdeps clean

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

bench: setup $(BUILD)/c/build.ninja
	meson compile -C $(BUILD)/c drillcpp_bench
	$(VPY) bench/run_bench.py $(BUILD)/c/drillcpp_bench

# The observer against one truth/model mismatch per row: writes docs/ROBUSTNESS.md
# (and docs/robustness_hour.png); ~1 min on 2 cores. ARGS="--only NAME" or "--quick".
robustness: setup
	$(VPY) bench/robustness.py $(ARGS)

clean:
	rm -rf $(BUILD) $(VENV) out
