# SCOMP / DE2 / AmigoBot co-simulation. Every target sets itself up first: once (stamps in
# .venv), again only when pyproject.toml or a tools/ensure-*.sh changed, or GHDL went away.
SHELL := /bin/bash
VENV  := .venv
PY    := $(VENV)/bin/python
SCOMP := $(VENV)/bin/scomp
STAMP := $(VENV)/.installed
# the system tools (GHDL, Chromium, Verilator, GTKWave) were checked or installed
TOOLS := $(VENV)/.tools-checked

COURSE   ?= demo
FIRMWARE ?=
SWITCHES ?=
SEED     ?=
CLK_HZ   ?=
WAVES    ?=
# WAVES=1 (or fst): dump the run (FST) with waves.gtkw; WAVES=vcd: a VCD instead (docs/waves.md)
OUT      ?=
ENGINE   ?=
KEYS     ?=
RUN      ?=
SONAR    ?=
BOARD    ?=
# STRICT=1: make sim exits 1 unless every run finished (scomp sim --strict)
STRICT   ?=
# number of random instructions in the RTL-vs-ISS differential test
DIFF_INSTRUCTIONS ?=
# fuzz budget of tests/system/test_robustness.py: a multiplier of its cases (docs/promises.md)
ROBUSTNESS_EXAMPLES ?=
# make test: pytest-xdist workers; make sim: the course's runs at once (scomp sim --jobs, on the
# rtl and verilator engines; JOBS=1 one after the other); auto = one per core
JOBS ?= auto

.PHONY: setup test test-fast lint sim waves live bench compare clean FORCE

setup: $(STAMP) $(TOOLS)

$(STAMP): pyproject.toml setup.py
	@test -x $(PY) || python3 -m venv $(VENV)
	@$(PY) -m pip install -q --upgrade pip >/dev/null
	@$(PY) -m pip install -q -e '.[test]'
	@touch $@

# a cheap check each time: without ghdl on the PATH the set-up runs again
ifeq ($(shell command -v ghdl),)
$(TOOLS): FORCE
endif
$(TOOLS): $(STAMP) tools/ensure-ghdl.sh tools/ensure-browser.sh tools/ensure-verilator.sh tools/ensure-gtkwave.sh
	@bash tools/ensure-ghdl.sh
	@bash tools/ensure-browser.sh
	@bash tools/ensure-verilator.sh $(PY)
	@bash tools/ensure-gtkwave.sh
	@touch $@

FORCE:

# ruff (pyflakes, pycodestyle, bugbear) and mypy, both configured in pyproject.toml
lint: setup
	@$(VENV)/bin/ruff check .
	@$(VENV)/bin/mypy

test: setup
	@DIFF_INSTRUCTIONS=$(DIFF_INSTRUCTIONS) ROBUSTNESS_EXAMPLES=$(ROBUSTNESS_EXAMPLES) $(PY) -m pytest -n $(JOBS) tests

# the pure-Python tests only (seconds)
test-fast: setup
	@$(PY) -m pytest -n $(JOBS) -m "not simulator_required" tests

# make sim's defaults follow the measurements (docs/verilator.md, "third round"): with neither
# ENGINE nor WAVES given, the Verilator engine at the DE2's own 12.5 MHz (CLK_HZ= another clock)
# where Verilator can run, else GHDL at 100 kHz, said in one line
sim: setup
	@engine='$(ENGINE)'; clk='$(CLK_HZ)'; \
	if [ -z "$$engine" ] && [ -z '$(WAVES)' ]; then \
	  why=$$($(PY) -c 'from tb.simulators.verilator import unavailable; print(unavailable() or "")'); \
	  if [ -z "$$why" ]; then engine=verilator; clk=$${clk:-12500000}; \
	  else echo "make sim: GHDL at $${clk:-100000} Hz, not Verilator at 12.5 MHz: $$why"; fi; \
	fi; \
	$(SCOMP) sim --course $(COURSE) \
	  $(if $(FIRMWARE),--firmware $(FIRMWARE)) $(if $(SWITCHES),--switches $(SWITCHES)) \
	  $(if $(SEED),--seed $(SEED)) $${clk:+--clk-hz $$clk} \
	  $(if $(filter 1 yes true,$(WAVES)),--waves)$(if $(filter fst vcd,$(WAVES)),--waves $(WAVES)) $(if $(OUT),--out $(OUT)) \
	  $${engine:+--engine $$engine} $(if $(KEYS),--keys '$(KEYS)') \
	  $(if $(RUN),--run '$(RUN)') $(if $(SONAR),--sonar $(SONAR)) \
	  $(if $(BOARD),--board $(BOARD)) $(if $(filter 1 yes true,$(STRICT)),--strict) \
	  $(if $(filter-out auto,$(JOBS)),--jobs $(JOBS))

# open the last run's waves (make sim WAVES=1 first) in GTKWave with its save file; RUN_DIR= another run
RUN_DIR ?=
waves: setup
	@$(SCOMP) waves $(if $(RUN_DIR),'$(RUN_DIR)') $(if $(OUT),--out $(OUT))

# the course run live in the browser (docs/live.md): PORT, HOST, SPEED, NO_BROWSER=1 as well
live: setup
	@$(SCOMP) live --course $(COURSE) \
	  $(if $(FIRMWARE),--firmware $(FIRMWARE)) $(if $(SWITCHES),--switches $(SWITCHES)) \
	  $(if $(SEED),--seed $(SEED)) $(if $(CLK_HZ),--clk-hz $(CLK_HZ)) $(if $(OUT),--out $(OUT)) \
	  $(if $(ENGINE),--engine $(ENGINE)) $(if $(RUN),--run '$(RUN)') $(if $(SONAR),--sonar $(SONAR)) \
	  $(if $(BOARD),--board $(BOARD)) $(if $(PORT),--port $(PORT)) $(if $(HOST),--host $(HOST)) \
	  $(if $(SPEED),--speed $(SPEED)) $(if $(filter 1 yes true,$(NO_BROWSER)),--no-browser)

bench: setup
	@$(SCOMP) bench --out build/bench.json

compare: setup
	@$(SCOMP) compare --out build/compare $(if $(BOARD),--board $(BOARD))

clean:
	rm -rf build sim_build results.xml
