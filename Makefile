# Thin wrapper over scripts/setup, CMake and CTest: the two commands of the README.
BUILD ?= build
CMAKE_FLAGS ?= -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo $(if $(CI),-DSLABFARM_WERROR=ON)

.PHONY: all setup setup-test configure build test demo bench tsan fuzz clean
all: build

setup:
	scripts/setup

# The test-only tools (GIMP, Krita, Xvfb: docs/editors.md; clang for `make fuzz`; Blender for
# bench/peer) on top of setup; only `make test` and `make fuzz` want them (`make bench` skips
# the Cycles peer without Blender).
setup-test:
	scripts/setup --test

configure: setup
	cmake -S . -B $(BUILD) $(CMAKE_FLAGS)

build: configure
	cmake --build $(BUILD) -j2

# After ctest, a short fuzz run of every target (docs/fuzzing.md): TEST_FUZZ_SECONDS each, from
# a fixed seed so that the tests repeat the same inputs (make fuzz alone starts from random ones).
TEST_FUZZ_SECONDS ?= 10
test: build setup-test
	ctest --test-dir $(BUILD) --output-on-failure -j2 --timeout 900
	FUZZ_SEED=1 $(MAKE) fuzz FUZZ_SECONDS=$(TEST_FUZZ_SECONDS)

demo: build
	$(BUILD)/bin/slabfarm render --demo -o demo.psd
	$(BUILD)/bin/slabfarm inspect demo.psd

bench: build
	$(BUILD)/bin/bench_psd_write
	$(BUILD)/bin/bench_render
	python3 bench/farm/farm_bench.py --slabfarm $(BUILD)/bin/slabfarm
	/usr/bin/python3 bench/peer/cycles_peer.py --bench-render $(BUILD)/bin/bench_render

# ThreadSanitizer (docs/testing.md): every target built with SLABFARM_SANITIZE=thread into its own
# folder, then the gtest binaries, the render determinism and golden tests and the farm end to
# end run under it. Each process logs its reports to $(TSAN_BUILD)/tsan-logs (halting at the
# first); any report there fails the target, even one from a daemon a test did not wait for.
# Not in .ci/run: from an empty folder it takes over 20 minutes here (docs/testing.md).
TSAN_BUILD ?= build-tsan
TSAN_LOGS = $(abspath $(TSAN_BUILD))/tsan-logs
TSAN_ENV = TSAN_OPTIONS="halt_on_error=1 exitcode=66 second_deadlock_stack=1 suppressions=$(abspath tests/tsan.supp) log_path=$(TSAN_LOGS)/report" \
           SLABFARM_BIN=$(abspath $(TSAN_BUILD))/bin/slabfarm SLABFARM_DEPLOY_DIR=$(abspath deploy)
TSAN_GTESTS = slabfarm_unit_tests slabfarm_proto_tests slabfarm_master_tests slabfarm_worker_tests slabfarm_client_tests
TSAN_PYTEST = timeout 1800 .venv/bin/python -m pytest -q -p no:cacheprovider
# Its 7 s render runs 60 s and more under TSAN, past the test's own 60 s budgets (with budgets
# five times as long it still timed out, 31 of 68 slabs done in 300 s, with no report).
# The chaos test (tests/farm/test_chaos.py) renders a 24-frame job with kills in between: under
# TSAN it would run for minutes, and its daemons are the same ones the other farm tests run.
TSAN_FARM_SKIP = --deselect tests/farm/test_daemons.py::test_a_worker_killed_mid_frame_is_replaced_and_the_frame_is_identical \
                 --deselect tests/farm/test_chaos.py::test_workers_and_the_master_killed_during_a_job_change_no_byte

tsan: setup
	cmake -S . -B $(TSAN_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSLABFARM_SANITIZE=thread $(if $(CI),-DSLABFARM_WERROR=ON)
	cmake --build $(TSAN_BUILD) -j2 --target slabfarm slabfarm_shaders $(TSAN_GTESTS)
	rm -rf $(TSAN_LOGS) && mkdir -p $(TSAN_LOGS)
	@failed=""; \
	for t in $(TSAN_GTESTS); do \
	  echo "tsan: $$t"; \
	  $(TSAN_ENV) timeout 1800 $(TSAN_BUILD)/bin/$$t --gtest_brief=1 || failed="$$failed $$t"; \
	done; \
	echo "tsan: tests/render (determinism, golden outputs)"; \
	$(TSAN_ENV) $(TSAN_PYTEST) tests/render/test_determinism.py tests/render/test_golden_outputs.py || failed="$$failed render"; \
	echo "tsan: tests/farm"; \
	$(TSAN_ENV) $(TSAN_PYTEST) tests/farm $(TSAN_FARM_SKIP) || failed="$$failed farm"; \
	if [ -n "$$(ls -A $(TSAN_LOGS))" ]; then cat $(TSAN_LOGS)/*; failed="$$failed (ThreadSanitizer reports above)"; fi; \
	if [ -n "$$failed" ]; then echo "make tsan: failed:$$failed"; exit 1; fi; \
	echo "make tsan: clean"

# libFuzzer targets (docs/fuzzing.md): a clang build of their own in $(FUZZ_BUILD) (every library
# with ASan + UBSan + coverage), then each target for FUZZ_SECONDS on its seeds in
# tests/fuzz/corpus/<target>/ (FUZZ_TARGETS: some of them; default all). What a fuzzer finds is
# kept under $(FUZZ_BUILD)/fuzz/<target>/crashes/ and fails the target.
FUZZ_BUILD ?= build-fuzz
FUZZ_SECONDS ?= 60
FUZZ_TARGETS ?=
fuzz: setup-test
	cmake -S . -B $(FUZZ_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
	  -DCMAKE_CXX_COMPILER=clang++ -DSLABFARM_FUZZ=ON $(if $(CI),-DSLABFARM_WERROR=ON)
	cmake --build $(FUZZ_BUILD) -j2 --target fuzz_targets
	tests/fuzz/run_fuzz.sh $(FUZZ_BUILD) $(FUZZ_SECONDS) $(FUZZ_TARGETS)

clean:
	rm -rf $(BUILD)
