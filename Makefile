# Thin wrapper around CMake + Ninja. `make demo` and `make test` are the quick start.
BUILD   ?= build
JOBS    ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: all setup configure build test demo bench clean test-sanitize test-tsan fuzz fuzz-build fuzz-smoke stress

all: build

setup:
	@bash scripts/setup.sh

$(BUILD)/build.ninja: | setup
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

configure: setup $(BUILD)/build.ninja

build: configure
	cmake --build $(BUILD) -j $(JOBS)

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 600 -LE stress-full

# the numerical stress tests, all of them (make test runs the fast ones; docs/robustness.md)
stress: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 1800 -L stress

demo: build
	$(BUILD)/isfc check examples/sphere.isf --timings
	$(BUILD)/isfc render examples/sphere.isf -o $(BUILD)/sphere.png --stats $(BUILD)/sphere.json
	@echo "make demo: the image is $(BUILD)/sphere.png (statistics: $(BUILD)/sphere.json)"

bench: build
	$(BUILD)/bench/jit_bench examples/*.isf
	$(BUILD)/bench/tightness examples/*.isf
	BUILD=$(BUILD) bench/run --quick --out $(BUILD)/bench-out

# Robustness (docs/fuzzing.md): the suite under AddressSanitizer + UndefinedBehaviorSanitizer, and the
# libFuzzer targets (clang-19).  Each has its own build directory.
SAN_BUILD   ?= build-sanitize
FUZZ_BUILD  ?= build-fuzz
FUZZ_SECONDS ?= 300
FUZZ_SMOKE_SECONDS ?= 60
SAN_JOBS    ?= $(JOBS)
# clang, not gcc 12: gcc's ASan calls __asan_handle_no_return before every _Unwind_Resume, and once an
# exception unwinds more than 64 MiB of stack (the parser's depth limit does, ~100 MB under gcc's ASan)
# it reports false stack-buffer-overflows (docs/fuzzing.md).  SAN_CC=gcc SAN_CXX=g++ to try gcc.
SAN_CC      ?= clang-19
SAN_CXX     ?= clang++-19
# the tests that make test runs (SAN_CTEST_ARGS= for every label, the full stress set included)
SAN_CTEST_ARGS ?= -LE stress-full

$(SAN_BUILD)/build.ninja: | setup
	CC=$(SAN_CC) CXX=$(SAN_CXX) cmake -S . -B $(SAN_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DISF_SANITIZE=ON $(CMAKE_FLAGS)

test-sanitize: setup $(SAN_BUILD)/build.ninja
	cmake --build $(SAN_BUILD) -j $(SAN_JOBS)
	bash scripts/test-sanitize.sh $(SAN_BUILD) $(SAN_JOBS) $(SAN_CTEST_ARGS)   # every report fatal; leaks checked

# The threaded renderer under ThreadSanitizer (docs/renderer.md, "Threads"): the tests that render with
# several threads, the refiner and display threads, the C API's threads, pruning.  Every report is fatal
# (an exit, not an abort: Catch's handler of SIGABRT would allocate inside TSan's report and hang).
TSAN_BUILD  ?= build-tsan
TSAN_CTEST_ARGS ?= -R "threads|[Rr]efiner|[Dd]isplay|[Ss]napshot|[Cc]ancel|[Pp]run"

$(TSAN_BUILD)/build.ninja: | setup
	CC=$(SAN_CC) CXX=$(SAN_CXX) cmake -S . -B $(TSAN_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DISF_TSAN=ON $(CMAKE_FLAGS)

test-tsan: setup $(TSAN_BUILD)/build.ninja
	cmake --build $(TSAN_BUILD) -j $(SAN_JOBS) --target test_golden test_unit isfc
	cd $(TSAN_BUILD) && TSAN_OPTIONS="halt_on_error=1:abort_on_error=0:exitcode=66:second_deadlock_stack=1" \
	  ctest --output-on-failure -j $(SAN_JOBS) --timeout 1800 -L "golden|unit" $(TSAN_CTEST_ARGS)

$(FUZZ_BUILD)/build.ninja: | setup
	CC=clang-19 CXX=clang++-19 cmake -S . -B $(FUZZ_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DISF_FUZZ=ON $(CMAKE_FLAGS)

fuzz-build: setup $(FUZZ_BUILD)/build.ninja
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target fuzz_frontend fuzz_diff fuzz_vm

fuzz: fuzz-build
	bash scripts/fuzz.sh $(FUZZ_BUILD) $(FUZZ_SECONDS)

fuzz-smoke: fuzz-build
	bash scripts/fuzz.sh $(FUZZ_BUILD) $(FUZZ_SMOKE_SECONDS)

clean:
	rm -rf $(BUILD)
