# sylva: the entry points. Each target installs what is missing, configures and builds.
BUILD_DIR ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=
DATA ?= ../shared/data
export CCACHE_DIR ?= $(HOME)/.ccache

.PHONY: deps configure build test demo bench asan clean

deps:
	@bash scripts/install-deps.sh

configure: deps
	@if [ ! -f $(BUILD_DIR)/build.ninja ]; then \
	  cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS); fi

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

# Simulates a backpack-forest sequence and runs the full system on it (sylva run), then shows what
# sylva reads on real recordings (scripts/demo.sh; DEMO_FRAMES=N for another length).
demo: build
	@bash scripts/demo.sh $(BUILD_DIR)/sylva $(DATA)

# Ends with the map's OctoMap comparison line (issue 6): vdb_vs_octomap speedup=... agreement=...
bench: build
	@$(BUILD_DIR)/bench/sylva_bench --benchmark_min_time=0.2
	@$(BUILD_DIR)/bench/sylva_bench_map --frames 10 --skip 20

# Unit tests under AddressSanitizer + UndefinedBehaviorSanitizer (CMakePresets.json: asan).
asan: deps
	@cmake --preset asan -G Ninja >/dev/null
	@cmake --build build-asan -j $(JOBS)
	@cd build-asan && ctest --output-on-failure -j $(JOBS)

clean:
	rm -rf $(BUILD_DIR) build-asan
