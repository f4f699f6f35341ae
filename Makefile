# sylva: the entry points. Each target installs what is missing, configures and builds.
BUILD_DIR ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=
DATA ?= ../shared/data
export CCACHE_DIR ?= $(HOME)/.ccache
# The Python package's interpreter (issue 25): Debian's, with its numpy and pytest (a pyenv shim
# earlier on PATH has neither); PYTHON=.venv/bin/python builds and installs for a venv instead.
PYTHON ?= $(shell test -x /usr/bin/python3 && echo /usr/bin/python3 || command -v python3)

.PHONY: deps configure build test python python-test demo bench asan fuzz fuzz-configure sanitize-test clean

deps:
	@bash scripts/install-deps.sh

configure: deps
	@if [ ! -f $(BUILD_DIR)/build.ninja ]; then \
	  cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=Release -DPython_EXECUTABLE=$(PYTHON) $(CMAKE_FLAGS); fi

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS) -E '^python_tests$$'
	@$(MAKE) --no-print-directory python-test
	@$(MAKE) --no-print-directory sanitize-test

# The Python package (issue 25): `make python` builds the module and installs the package into
# $(PYTHON)'s site-packages (Debian's /usr/bin/python3: /usr/local/lib/python3.11/dist-packages;
# a venv's python: the venv). python-test runs the pytest suite against the build tree (the module
# in $(BUILD_DIR)/python, the CLI beside it); ctest runs the same suite as python_tests.
python: configure
	@cmake -S . -B $(BUILD_DIR) -DPython_EXECUTABLE=$(PYTHON) >/dev/null
	@cmake --build $(BUILD_DIR) -j $(JOBS) --target _sylva sylva
	@cmake --install $(BUILD_DIR) --component python
	@cd / && $(PYTHON) -c "import sylva; print('sylva', sylva.__version__, 'for $(PYTHON):', sylva.__path__[0])"

python-test: build
	@PYTHONPATH=$(abspath $(BUILD_DIR))/python SYLVA_CLI=$(abspath $(BUILD_DIR))/sylva SYLVA_SHARED_DATA=$(DATA) \
	  PYTHONDONTWRITEBYTECODE=1 $(PYTHON) -m pytest -p no:cacheprovider python/tests

# Issue 12: one clang build (CMakePresets.json: fuzz) with ASan + UBSan builds the libFuzzer targets
# and SANITIZE_TESTS (tests that run the CLI would pull the libtorch-heavy binary into it); ctest runs
# those tests and a FUZZ_SMOKE_SECONDS smoke run of every fuzzer from its seed corpus.
FUZZ_DIR ?= build-fuzz
FUZZ_SECONDS ?= 60
FUZZ_SMOKE_SECONDS ?= 3
# Core and readers: what the fuzzers' libraries already build. The simulator, metrics and odometry
# tests (`make asan`) would add ~20 min of sanitized compiling on 2 cores to every make test.
SANITIZE_TESTS ?= test_lie test_point_cloud test_config test_file_util test_kitti test_ply test_las test_pcd \
  test_trajectory
empty :=
space := $(empty) $(empty)
fuzz-configure: deps
	@if [ ! -f $(FUZZ_DIR)/build.ninja ]; then cmake --preset fuzz -G Ninja -B $(FUZZ_DIR) >/dev/null; fi

sanitize-test: fuzz-configure
	@cmake --build $(FUZZ_DIR) -j $(JOBS) --target fuzzers $(SANITIZE_TESTS)
	@cd $(FUZZ_DIR) && UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 FUZZ_SMOKE_SECONDS=$(FUZZ_SMOKE_SECONDS) \
	  ctest --output-on-failure -j $(JOBS) -R '^($(subst $(space),|,$(SANITIZE_TESTS))|fuzz_smoke_.*)$$'

# Every fuzzer (or FUZZ_TARGETS="ply las ...") FUZZ_SECONDS each; corpora grow in $(FUZZ_DIR)/fuzz/corpus.
fuzz: fuzz-configure
	@cmake --build $(FUZZ_DIR) -j $(JOBS) --target fuzzers
	@fuzz/run_fuzz.sh $(FUZZ_DIR) $(FUZZ_SECONDS) $(FUZZ_TARGETS)

# Simulates a backpack-forest sequence and runs the full system on it (sylva run), then shows what
# sylva reads on real recordings (scripts/demo.sh; DEMO_FRAMES=N for another length).
demo: build
	@bash scripts/demo.sh $(BUILD_DIR)/sylva $(DATA)

# Ends with the map's OctoMap comparison line (issue 6): vdb_vs_octomap speedup=... agreement=...,
# issue 24's corridor (scripts/bench_corridor.sh: degenerate frames, drift with and without the IMU),
# then the full system (issue 22): pipeline hz=... cpu_ms_per_frame=... busy_hz=... (one core kept busy)
bench: build
	@$(BUILD_DIR)/bench/sylva_bench --benchmark_min_time=0.2
	@$(BUILD_DIR)/bench/sylva_bench_map --frames 10 --skip 20
	@bash scripts/bench_corridor.sh $(BUILD_DIR)
	@$(BUILD_DIR)/bench/sylva_bench_pipeline --frames 300

# Unit tests under AddressSanitizer + UndefinedBehaviorSanitizer (CMakePresets.json: asan).
asan: deps
	@cmake --preset asan -G Ninja >/dev/null
	@cmake --build build-asan -j $(JOBS)
	@cd build-asan && ctest --output-on-failure -j $(JOBS)

clean:
	rm -rf $(BUILD_DIR) build-asan $(FUZZ_DIR)
