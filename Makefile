# Thin wrapper around CMake + Ninja. `make demo` and `make test` are the quick start.
BUILD   ?= build
JOBS    ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: all setup configure build test demo bench clean

all: build

setup:
	@bash scripts/setup.sh

$(BUILD)/build.ninja: | setup
	cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

configure: setup $(BUILD)/build.ninja

build: configure
	cmake --build $(BUILD) -j $(JOBS)

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 600

demo: build
	$(BUILD)/isfc check examples/sphere.isf --timings
	$(BUILD)/isfc render examples/sphere.isf -o $(BUILD)/sphere.png --stats $(BUILD)/sphere.json
	@echo "make demo: the image is $(BUILD)/sphere.png (statistics: $(BUILD)/sphere.json)"

bench: build
	$(BUILD)/bench/jit_bench examples/*.isf
	$(BUILD)/bench/tightness examples/*.isf
	BUILD=$(BUILD) bench/run --quick --out $(BUILD)/bench-out

clean:
	rm -rf $(BUILD)
