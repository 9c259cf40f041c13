# The two set-up commands of the README: `make run` and `make test`. Both install what is
# missing (scripts/install-deps.sh), build, and then run.
BUILD      ?= build
BUILD_ASAN ?= build-asan
SCENARIO   ?= scenarios/forest_9.yaml
OUT        ?= results/$(basename $(notdir $(SCENARIO)))

.PHONY: all deps build run test test-slurm bench test-asan clean figures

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

test: build
	ctest --test-dir $(BUILD) --output-on-failure -j $$(nproc)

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
	rm -rf $(BUILD) $(BUILD_ASAN)
