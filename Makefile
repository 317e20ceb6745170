# The two commands that do everything on a fresh machine:
#   make demo   installs what is missing, builds, runs the whole pipeline on the shipped data
#   make test   the same, then the test suite, then a short run of every fuzz target (fuzz-smoke)
BUILD ?= build
FUZZ_BUILD ?= build-fuzz
JOBS ?= 2

.PHONY: all deps configure build demo test fuzz-smoke bench sanitize clean

all: build

deps:
	bash scripts/install-deps.sh

configure: deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release

build: configure
	cmake --build $(BUILD) -j$(JOBS)

demo: build
	./$(BUILD)/apps/wmrid demo

test: build
	cd $(BUILD) && ctest --output-on-failure -j$(JOBS) --timeout 900
	$(MAKE) fuzz-smoke

# The libFuzzer targets (clang 14, ASan + UBSan): every seed and saved crash once, then 5 s of
# fuzzing each (fuzz/run_regressions.cmake). Builds only the fuzzers and the libraries they link:
# no tests, apps or benchmarks.
fuzz-smoke: deps
	cmake -S . -B $(FUZZ_BUILD) -DCMAKE_CXX_COMPILER=clang++-14 -DWMRID_FUZZ=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	      -DWMRID_BUILD_BENCH=OFF -DBUILD_TESTING=OFF -DWMRID_PYTHON=OFF
	cmake --build $(FUZZ_BUILD) -j$(JOBS) --target wmrid_fuzz_all
	cd $(FUZZ_BUILD) && ctest -L fuzz --output-on-failure -j$(JOBS)

bench: build
	./$(BUILD)/bench/wmrid_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

clean:
	rm -rf $(BUILD) $(FUZZ_BUILD)
