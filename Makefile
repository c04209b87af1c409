# The two commands of the README, and a few for developers.
#   make demo   installs what is missing, builds, runs the main job
#   make test   installs what is missing, builds, runs every test
# CI=true (set by CI) turns warnings into errors.

PRESET   ?= release
# ccache keys on paths relative to the checkout, so every clone (CI's
# included) shares one cache.
export CCACHE_BASEDIR  ?= $(CURDIR)
export CCACHE_NOHASHDIR ?= true
WERROR   := $(if $(filter true 1 yes,$(CI)),ON,OFF)
BUILD    := build/$(PRESET)

.PHONY: demo test test-asan bench deps configure build clean

# What sblimp-launch starts, and only that: the demo builds no test.
DEMO_TARGETS := sblimp-launch sblimp-sim sblimp-agent sblimp-record sblimp-report sblimp-bridge sblimp-mocap

# The swarm: six blimps in the room, lockstep, headless, with its summary.
demo: configure
	cmake --build --preset $(PRESET) --target $(DEMO_TARGETS)
	$(BUILD)/tools/launch/sblimp-launch deploy/swarms/demo.yaml --headless --duration 90 --out runs/demo

test: build
	ctest --preset $(PRESET)

# Unit tests under AddressSanitizer and UndefinedBehaviorSanitizer.
test-asan:
	$(MAKE) PRESET=asan build
	ctest --preset asan

bench: build
	$(BUILD)/tests/bench/sblimp-bench
	$(BUILD)/tests/bench/sblimp-sweep-bench
	$(BUILD)/tests/bench/sblimp-physics-bench
	bash tests/bench/lockstep_bench.sh $(BUILD) .
	bash tests/bench/agent_bench.sh $(BUILD) .
	bash tests/bench/loss_bench.sh $(BUILD) .
	$(BUILD)/tests/bridge/crtp/sblimp-crtp-bench
	$(BUILD)/tests/bench/sblimp-bridge-bench

deps:
	./deploy/install-deps.sh

configure: deps
	cmake --preset $(PRESET) -DSBLIMP_WERROR=$(WERROR)

build: configure
	cmake --build --preset $(PRESET)

clean:
	rm -rf build
