# The two set-up commands of the README: `make run` and `make test`. Both install what is
# missing (scripts/install-deps.sh), build, and then run.
BUILD      ?= build
BUILD_ASAN ?= build-asan
BUILD_FUZZ ?= build-fuzz
FUZZ_RUNS  ?= 1000000
SCENARIO   ?= scenarios/forest_9.yaml
OUT        ?= results/$(basename $(notdir $(SCENARIO)))

.PHONY: all deps build run test test-slurm bench test-asan fuzz fuzz-build clean figures

all: build

deps:
	@bash scripts/install-deps.sh

# The replay viewer's npm packages (three.js; playwright-core for its browser test), from
# viewer/package-lock.json; again only when the lock file changes.
viewer/node_modules/.package-lock.json: viewer/package-lock.json | deps
	npm ci --prefix viewer --no-audit --no-fund

build: deps viewer/node_modules/.package-lock.json
	@[ -f $(BUILD)/CMakeCache.txt ] || cmake -S . -B $(BUILD) $(shell command -v ninja >/dev/null 2>&1 && echo "-G Ninja") -DCMAKE_BUILD_TYPE=Release
	@cmake --build $(BUILD) -j $$(nproc)

run: build
	$(BUILD)/bin/uvswarm run $(SCENARIO) --out $(OUT)

# The unit and acceptance tests, then a short run of every fuzz target (10^4 executions each, a fixed
# libFuzzer seed: the same inputs every time; a 10 s hang limit, as a slower machine may take over 1 s
# where this one does not; docs/fuzzing.md).
test: build fuzz-build
	ctest --test-dir $(BUILD) --output-on-failure -j $$(nproc)
	FUZZ_TIMEOUT=10 tests/fuzz/run.sh $(BUILD_FUZZ) 10000 1

# The libFuzzer targets (tests/fuzz, docs/fuzzing.md): clang, -fsanitize=fuzzer,address,undefined, in
# a build of their own that compiles only the libraries they link. `make fuzz` runs each for
# FUZZ_RUNS executions, one after the other.
fuzz-build: deps
	@[ -f $(BUILD_FUZZ)/CMakeCache.txt ] || CC=clang CXX=clang++ cmake -S . -B $(BUILD_FUZZ) $(shell command -v ninja >/dev/null 2>&1 && echo "-G Ninja") -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -gline-tables-only" -DUVSWARM_FUZZ=ON -DUVSWARM_BUILD_TESTS=OFF -DUVSWARM_BUILD_BENCH=OFF
	@cmake --build $(BUILD_FUZZ) -j $$(nproc) --target fuzz_targets

fuzz: fuzz-build
	tests/fuzz/run.sh $(BUILD_FUZZ) $(FUZZ_RUNS)

# Only the Slurm test (tests/tools/slurm_test.sh; also part of `make test`).
test-slurm: build
	ctest --test-dir $(BUILD) --output-on-failure -L slurm

# The paper's figures and docs/RESULTS.md, from runs made now (tools/report/report.py; docs/RESULTS.md
# says how long it took). Builds only the uvswarm binary. Debian's matplotlib: /usr/bin/python3, not
# the first python3 on PATH.
figures: deps
	@[ -f $(BUILD)/CMakeCache.txt ] || cmake -S . -B $(BUILD) $(shell command -v ninja >/dev/null 2>&1 && echo "-G Ninja") -DCMAKE_BUILD_TYPE=Release
	@cmake --build $(BUILD) -j $$(nproc) --target uvswarm
	/usr/bin/python3 tools/report/report.py --bin $(BUILD)/bin/uvswarm --jobs $$(nproc)

bench: build
	$(BUILD)/bin/bench_uvswarm
	$(BUILD)/bin/uvswarm run scenarios/scale_1000.yaml --out results/scale_1000

test-asan: deps viewer/node_modules/.package-lock.json
	@[ -f $(BUILD_ASAN)/CMakeCache.txt ] || cmake -S . -B $(BUILD_ASAN) $(shell command -v ninja >/dev/null 2>&1 && echo "-G Ninja") -DCMAKE_BUILD_TYPE=RelWithDebInfo -DUVSWARM_SANITIZE=ON -DUVSWARM_BUILD_BENCH=OFF
	@cmake --build $(BUILD_ASAN) -j $$(nproc)
	UVSWARM_QUICK=1 ctest --test-dir $(BUILD_ASAN) --output-on-failure -j $$(nproc)

clean:
	rm -rf $(BUILD) $(BUILD_ASAN) $(BUILD_FUZZ)
