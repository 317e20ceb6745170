# The two commands that do everything on a fresh machine:
#   make demo   installs what is missing, builds, runs the whole pipeline on the shipped data
#   make test   the same, then the test suite
BUILD ?= build
JOBS ?= 2

.PHONY: all deps configure build demo test bench sanitize clean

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

bench: build
	./$(BUILD)/bench/wmrid_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

clean:
	rm -rf $(BUILD)
