# pneudrive: the two commands an engineer needs, plus a few for developers.
#   make run    set up, build, run the reference cycle (examples/paper.json), write out/
#   make test   set up, build, run every test
BUILD ?= build
JOBS  ?= 2
CMAKE_FLAGS ?=

.PHONY: all setup build run test bench clean

all: build

setup:
	@sh scripts/setup.sh

build: setup
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) >/dev/null
	@cmake --build $(BUILD) -j $(JOBS)

run: build
	@mkdir -p out
	$(BUILD)/pneudrive run examples/paper.json -o out/paper.csv --report

test: build
	@cd $(BUILD) && ctest --output-on-failure --no-tests=error -j $(JOBS)

clean:
	rm -rf $(BUILD) out
