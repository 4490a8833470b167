# The two commands of the README: `make demo` and `make test`. Both create .venv when it is
# missing and install everything into it; nothing outside the repository is touched.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
# The lock: the exact version of every package the venv holds (setup.py's extras, what they
# pull in, and tools/lock_tools.in), resolved by `make lock` with uv for CPython 3.11 on
# x86_64 Linux. Every install takes its versions from it (PIP_CONSTRAINT reaches pip's build
# environments too); tools/check_lock.py then fails when the venv, the lock and setup.py
# disagree. setup.py keeps its ranges for installs into an environment of one's own.
LOCK := constraints.txt
EXTRAS := ros,logs,px4,fleet,report,dev
PIP := PIP_CONSTRAINT=$(CURDIR)/$(LOCK) $(BIN)/python -m pip install --quiet

.PHONY: demo test test-fast test-repeat lint bench lock clean

# A changed lock, setup.py or setup.cfg builds the venv afresh, so that nothing the lock no
# longer names stays installed.
$(STAMP): setup.py setup.cfg $(LOCK) tools/lock_tools.in tools/check_lock.py
	rm -rf $(VENV)
	$(PYTHON) -m venv $(VENV)
	$(PIP) pip
	$(PIP) -e '.[$(EXTRAS)]' -r tools/lock_tools.in
	$(BIN)/python tools/check_lock.py --lock $(LOCK)
	touch $(STAMP)

# The per-message modules compiled with mypyc (uav_power_estimator/core/compiled.py, the
# same floats at a fraction of the cost), built again when a source of the core changes;
# until then the core runs from its sources. On a machine with a C compiler a compilation
# that fails stops here; without one the package stays pure Python, with a warning.
COMPILED := $(VENV)/.compiled
REQUIRE_COMPILED := $(if $(shell command -v cc),1,0)
$(COMPILED): $(STAMP) $(shell find uav_power_estimator/core -name '*.py')
	UAV_POWER_REQUIRE_COMPILED=$(REQUIRE_COMPILED) $(BIN)/python setup.py --quiet build_ext \
		--inplace
	touch $(COMPILED)

# Moves the lock on purpose: the newest versions that setup.py's ranges allow, the list of
# what moved (for the commit message), then the whole suite in a venv built from the new lock.
lock: $(STAMP)
	cp $(LOCK) $(VENV)/lock.before
	$(BIN)/uv pip compile setup.py tools/lock_tools.in --all-extras --upgrade --quiet \
		--python-version 3.11 --python-platform x86_64-unknown-linux-gnu \
		--custom-compile-command 'make lock' --output-file $(LOCK)
	$(BIN)/python tools/check_lock.py --lock $(LOCK) --moved-from $(VENV)/lock.before
	$(MAKE) test

# The main job on the bundled sample (data/sample, CMU Matrice 100 flights, CC BY 4.0): the
# live node fed a recorded flight over DDS (shared memory, localhost only), the offline
# replay of the same flight, a refit on the sample, the plan of that flight beside the
# energy it measured, its report page (docs/report.md), a real PX4 ULog (data/logs, MIT) imported as a bag, fitted and replayed,
# and the paper's simulation study.
SAMPLE := data/sample
DDS_LOCAL := FASTDDS_BUILTIN_TRANSPORTS=SHM ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST

demo: $(COMPILED)
	mkdir -p out
	$(DDS_LOCAL) $(BIN)/uav-power demo --bag $(SAMPLE)/flight_110 \
		--params config/dji_matrice100.yaml --rate 10 --seconds 12
	rm -rf out/replay_flight_110
	$(BIN)/uav-power replay $(SAMPLE)/flight_110 --params config/dji_matrice100.yaml \
		--csv out/replay_flight_110.csv --bag-out out/replay_flight_110
	$(BIN)/uav-power fit $(SAMPLE)/flight_*/ --params config/dji_matrice100_base.yaml \
		--min-height 7 --write generic --out out/fitted_sample.yaml \
		--report out/fit_report.json --plots out/plots
	$(BIN)/uav-power plan $(SAMPLE)/flight_110.plan --params config/dji_matrice100.yaml \
		--flown $(SAMPLE)/flight_110 --json out/plan_flight_110.json --plot out/plan_flight_110.png
	$(BIN)/uav-power report $(SAMPLE)/flight_110 --params config/dji_matrice100.yaml \
		--mission $(SAMPLE)/flight_110.plan --html out/report_flight_110.html
	rm -rf out/px4_6s_bag
	$(BIN)/uav-power import data/logs/px4_6s_quad_esc_status.ulg --out out/px4_6s_bag
	$(BIN)/uav-power fit data/logs/px4_6s_quad_esc_status.ulg \
		--params config/dji_matrice100_base.yaml --param airframe.mass_kg=4.5 \
		--write generic --min-height 2 --out out/fitted_px4_6s.yaml
	$(BIN)/uav-power replay data/logs/px4_6s_quad_esc_status.ulg \
		--params out/fitted_px4_6s.yaml --csv out/replay_px4_6s.csv
	$(BIN)/uav-power study --params config/paper_table1.yaml --out out/study
	$(BIN)/uav-power curve --params config/paper_table1.yaml --regime forward \
		--speeds 0:15:0.5 --rotors 4,6,8,10,12 --csv out/forward.csv --plot out/forward.png

# -rfE: a failed test shows its name and reason in the summary (and in CI's log).
test: $(COMPILED)
	$(BIN)/python -m pytest -q -rfE

# The inner loop: everything but the DDS, subprocess and other slow tests, and the linters
# (make lint).
test-fast: $(STAMP)
	$(BIN)/python -m pytest -q -rfE -m 'not slow and not linter'

# The whole suite N times in a row, the last LOADED of them with every core busy:
# make test-repeat N=30 LOADED=10
N ?= 10
LOADED ?= 0
test-repeat: $(COMPILED)
	$(BIN)/python tools/repeat_suite.py --runs $(N) --loaded-runs $(LOADED)

lint: $(STAMP)
	$(BIN)/python -m pytest -q -m linter

bench: $(COMPILED)
	$(BIN)/python benchmarks/model_throughput.py
	$(BIN)/python benchmarks/bag_throughput.py

clean:
	rm -rf out build install log .pytest_cache $(COMPILED) uav_power_estimator/core/compiled.json
	find uav_power_estimator -name '*.so' -delete
