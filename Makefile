# Thin wrapper over scripts/setup, CMake and CTest: the two commands of the README.
BUILD ?= build
CMAKE_FLAGS ?= -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo $(if $(CI),-DSLABFARM_WERROR=ON)

.PHONY: all setup configure build test demo bench clean
all: build

setup:
	scripts/setup

configure: setup
	cmake -S . -B $(BUILD) $(CMAKE_FLAGS)

build: configure
	cmake --build $(BUILD) -j2

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j2 --timeout 900

demo: build
	$(BUILD)/bin/slabfarm render --demo -o demo.psd
	$(BUILD)/bin/slabfarm inspect demo.psd

bench: build
	$(BUILD)/bin/bench_psd_write
	$(BUILD)/bin/bench_render
	python3 bench/farm/farm_bench.py --slabfarm $(BUILD)/bin/slabfarm

clean:
	rm -rf $(BUILD)
