# The two set-up commands of the README: `make run` and `make test`. Both install what is
# missing (scripts/install-deps.sh), build, and then run.
BUILD      ?= build
BUILD_ASAN ?= build-asan
SCENARIO   ?= scenarios/forest_9.yaml
OUT        ?= results/$(basename $(notdir $(SCENARIO)))

.PHONY: all deps build run test bench test-asan clean

all: build

deps:
	@bash scripts/install-deps.sh

build: deps
	@[ -f $(BUILD)/CMakeCache.txt ] || cmake -S . -B $(BUILD) $(shell command -v ninja >/dev/null 2>&1 && echo "-G Ninja") -DCMAKE_BUILD_TYPE=Release
	@cmake --build $(BUILD) -j $$(nproc)

run: build
	$(BUILD)/bin/uvswarm run $(SCENARIO) --out $(OUT)

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j $$(nproc)

bench: build
	$(BUILD)/bin/bench_uvswarm
	$(BUILD)/bin/uvswarm run scenarios/scale_1000.yaml --out results/scale_1000

test-asan: deps
	@[ -f $(BUILD_ASAN)/CMakeCache.txt ] || cmake -S . -B $(BUILD_ASAN) $(shell command -v ninja >/dev/null 2>&1 && echo "-G Ninja") -DCMAKE_BUILD_TYPE=RelWithDebInfo -DUVSWARM_SANITIZE=ON -DUVSWARM_BUILD_BENCH=OFF
	@cmake --build $(BUILD_ASAN) -j $$(nproc)
	UVSWARM_QUICK=1 ctest --test-dir $(BUILD_ASAN) --output-on-failure -j $$(nproc)

clean:
	rm -rf $(BUILD) $(BUILD_ASAN)
