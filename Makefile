# Thin wrapper around CMake + Ninja. `make demo` and `make test` are the quick start.
BUILD   ?= build
JOBS    ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: all setup configure build test demo bench clean test-sanitize fuzz fuzz-build fuzz-smoke stress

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
FUZZ_SMOKE_SECONDS ?= 75
SAN_JOBS    ?= $(JOBS)
# Every report is fatal and printed with its stack; leaks are checked (LeakSanitizer) at exit.
SAN_ENV = ASAN_OPTIONS=detect_leaks=1:halt_on_error=1:abort_on_error=1:print_stacktrace=1:strict_string_checks=1:detect_stack_use_after_return=1 \
          UBSAN_OPTIONS=halt_on_error=1:abort_on_error=1:print_stacktrace=1 \
          LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp:print_suppressions=0

$(SAN_BUILD)/build.ninja: | setup
	cmake -S . -B $(SAN_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DISF_SANITIZE=ON $(CMAKE_FLAGS)

test-sanitize: setup $(SAN_BUILD)/build.ninja
	cmake --build $(SAN_BUILD) -j $(SAN_JOBS)
	cd $(SAN_BUILD) && $(SAN_ENV) ctest --output-on-failure -j $(SAN_JOBS) --timeout 1800

$(FUZZ_BUILD)/build.ninja: | setup
	CC=clang-19 CXX=clang++-19 cmake -S . -B $(FUZZ_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DISF_FUZZ=ON $(CMAKE_FLAGS)

fuzz-build: setup $(FUZZ_BUILD)/build.ninja
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target fuzz_frontend fuzz_diff

fuzz: fuzz-build
	bash scripts/fuzz.sh $(FUZZ_BUILD) $(FUZZ_SECONDS)

fuzz-smoke: fuzz-build
	bash scripts/fuzz.sh $(FUZZ_BUILD) $(FUZZ_SMOKE_SECONDS)

clean:
	rm -rf $(BUILD)
