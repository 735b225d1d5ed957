# Every target installs what it needs first: a virtual environment in .venv with the exact
# versions (and hashes) of requirements.lock, and where a target needs them the dask extra
# (requirements-dask.lock: the optimisation's sweeps) and the dev extra (requirements-dev.lock:
# pytest, xdist, ruff). `make test` works on a fresh clone.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
PIP    := $(BIN)/python -m pip install --quiet --disable-pip-version-check --require-hashes
lockstamp = $(VENV)/.$(1)-$(shell cksum < $(2) | cut -d' ' -f1)
STAMP  := $(call lockstamp,installed,requirements.lock)
DASK   := $(call lockstamp,dask,requirements-dask.lock)
DEV    := $(call lockstamp,dev,requirements-dev.lock)

.PHONY: setup browser screenshot rerun-screenshots test bench coverage fuzz lint clean recordings identify validate view optimise paper paper-plant second-plant dist lock

RIG_RECORDINGS := data/recordings  # where the virtual rig records
SEED ?= 1

setup: $(STAMP)

$(STAMP): requirements.lock
	$(PYTHON) -m venv $(VENV)
	$(PIP) -r requirements.lock
	rm -f $(VENV)/.installed-* $(VENV)/.dask-* $(VENV)/.dev-*
	touch $@

$(DASK): $(STAMP) requirements-dask.lock
	$(PIP) -r requirements-dask.lock
	rm -f $(VENV)/.dask-*
	touch $@

$(DEV): $(STAMP) requirements-dev.lock
	$(PIP) -r requirements-dev.lock
	rm -f $(VENV)/.dev-*
	touch $@

# the suite on TEST_WORKERS processes (pytest-xdist), one test file to a worker at a time
TEST_WORKERS ?= 2
test: $(DEV) $(DASK)
	$(BIN)/python -m pytest -q -n $(TEST_WORKERS) --dist loadfile

# Debian's chromium, for the test that opens out/report.html in a real browser (the test skips
# without it outside CI; .ci/run installs it first). Needs root or sudo.
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
browser:
	@command -v chromium >/dev/null 2>&1 || { $(SUDO) apt-get update -q && \
	  DEBIAN_FRONTEND=noninteractive $(SUDO) apt-get install -y -q --no-install-recommends chromium; }

# that browser test, keeping its screenshot of the report's first screen as docs/report.png
screenshot: $(DEV) $(DASK) browser
	SCREENSHOT=$(CURDIR)/docs/report.png $(BIN)/python -m pytest -q tests/test_validation.py -k real_browser

bench: $(DASK)
	$(BIN)/python -m bench

# identification's accuracy and the coverage of its standard errors over 40 noise seeds (about
# 25 minutes), then the friction stage at a lab's transducer over 20 seeds (about 2 minutes), then
# six seats unlike Appendix A at both friction grades over 20 seeds (240 cases, 94 min on two
# cores measured beside the test suite); exit 1 naming each miss of tests/bands.py, of the 2 % limit on k_ff/(beta+gamma),
# of the 90-99 % coverage per parameter and of the 98 % share of sums of squared scores
coverage: $(STAMP)
	$(BIN)/python -m bench.identification_coverage 40
	$(BIN)/python -m bench.friction_coverage 20 0 --lab
	$(BIN)/python -m bench.seat_coverage 20

# 6,000 mutations of recordings of every test kind against the reader, then 1,000 of the documented
# CSV export through the import; prints the tables of outcomes and exits 1 on a change accepted
# in a file the project wrote, a crash or a hang
fuzz: $(STAMP)
	$(BIN)/python -m bench.fuzz 6000 0 1000

# every test of the paper on the virtual rig (kept when already made with the same seed and truth)
recordings: $(STAMP)
	$(BIN)/python -m pipeline recordings --out $(RIG_RECORDINGS) --seed $(SEED) $(if $(TRUTH),--truth $(TRUTH)) $(if $(CAMPAIGN),--campaign $(CAMPAIGN))

# RECORDINGS=dir identifies a laboratory's own recordings; by default the virtual rig's (made first)
identify: $(STAMP) $(if $(RECORDINGS),,recordings)
	$(BIN)/python -m pipeline identify --recordings $(or $(RECORDINGS),$(RIG_RECORDINGS)) --out out/identification

# the main job: the identified seat refined on the training split (run 1 of each excitation at the
# reference condition), then every shaker run against it, Table 1 and its checks on the held-out
# runs (identifies first when out/identification is missing or was made from other recordings);
# exit 1 when a check fails. CAMPAIGN=file.toml names a laboratory's campaign (reference
# condition, comparison, figures); LIMITS=file.toml the laboratory's acceptance limits for the test
# sheet (validation/limits.py); NO_REFINE=1 validates the component-identified set as it is.
# Writes out/report.html (one self-contained page) and out/summary.json beside out/validation
validate: $(STAMP) $(if $(RECORDINGS),,recordings)
	$(BIN)/python -m pipeline validate --recordings $(or $(RECORDINGS),$(RIG_RECORDINGS)) --out out/validation $(if $(CAMPAIGN),--campaign $(CAMPAIGN)) $(if $(LIMITS),--limits $(LIMITS)) $(if $(NO_REFINE),--no-refine)

# the second plant (docs/validation.md): no shear inertia, 150 N s/m of pivot damping beside the
# damper (the model's d_p, which the refinement fits); recorded, identified and validated under
# data/second_plant and out/second_plant (about 80 s); exit 1 when a check fails there
SECOND_PLANT := data/second_plant
second-plant: $(STAMP)
	$(BIN)/python -m pipeline recordings --out $(SECOND_PLANT) --seed $(SEED) --no-shear-inertia --extra-damping 150
	$(BIN)/python -m pipeline identify --recordings $(SECOND_PLANT) --out out/second_plant/identification
	$(BIN)/python -m pipeline validate --recordings $(SECOND_PLANT) --identification out/second_plant/identification --out out/second_plant/validation

# the paper-like plant (docs/paper.md section 6): pivot damping and compliant guide mounts, whose
# departure from the model is the paper's seat's; recorded, identified and validated under
# data/paper_plant and out/paper_plant (about 4 minutes)
PAPER_PLANT := data/paper_plant
paper-plant: $(STAMP)
	$(BIN)/python -m pipeline recordings --out $(PAPER_PLANT) --seed $(SEED) --plant paper-like
	$(BIN)/python -m pipeline identify --recordings $(PAPER_PLANT) --out out/paper_plant/identification
	$(BIN)/python -m pipeline validate --recordings $(PAPER_PLANT) --identification out/paper_plant/identification --out out/paper_plant/validation

# the campaign in Rerun: out/rerun/shaker_<load>kg.rrd (the shaker and damping runs of each load, the
# identified seat's simulation decimated) and out/rerun/characterisation.rrd, opened in the viewer when there is a
# display; FILES="a.mcap b.mcap" picks recordings, FULL_RATE="a.mcap" adds out/rerun/runs/a.rrd
# with the simulation at full rate (docs/rerun.md)
view: $(STAMP) $(if $(RECORDINGS)$(FILES),,recordings)
	$(BIN)/python -m pipeline view $(FILES) --recordings $(or $(RECORDINGS),$(RIG_RECORDINGS)) --out out/rerun $(foreach f,$(FULL_RATE),--full-rate $(f))

# the Rerun files in Rerun's web viewer (headless Chromium, software WebGL), as a user sees them:
# docs/rerun_shaker.png, docs/rerun_friction.png, docs/rerun_buffers.png (about 6 minutes)
rerun-screenshots: $(DEV) browser recordings
	$(BIN)/python -m tools.rerun_screenshots

# the paper's section 5: a 20x20x20 sweep through the batched kernel on every core (SCHEDULER=address
# for a dask cluster),
# response surfaces, eq. 21 over w, the Pareto front, Table 2 -> out/optimisation
# the validated seat (out/validation/parameters_refined.toml, else out/identification, else Appendix
# A; said on stderr; PARAMETERS=appendix-a for the paper's), on the WNP reconstructed from the
# paper's Table 1, travel <= 120 mm (docs/paper.md)
optimise: $(DASK)
	$(BIN)/python -m pipeline optimise --out out/optimisation $(if $(SCHEDULER),--scheduler $(SCHEDULER)) $(if $(PARAMETERS),--parameters $(PARAMETERS))

# the paper's own numbers from stated assumptions: sensitivity, reconstruction, predictions,
# targets (docs/paper.md; about 15 minutes) into out/paper
paper: $(DASK)
	$(BIN)/python -m pipeline paper --out out/paper

lint: $(DEV)
	$(BIN)/ruff check .

# the wheel (dist/seat_rig-VERSION-py3-none-any.whl): `pip install dist/seat_rig-*.whl` gives the
# seat-rig command; extras: seat-rig[dask], seat-rig[dev]
dist: $(STAMP)
	rm -rf dist build
	$(BIN)/python -m pip wheel --quiet --disable-pip-version-check --no-deps -w dist .
	rm -rf build *.egg-info
	@ls dist/*.whl

# the three locks again from pyproject.toml's ranges, in fresh environments (tools/lock.py)
lock:
	$(PYTHON) tools/lock.py

clean:
	rm -rf $(VENV) out .pytest_cache .ruff_cache
	find . -name __pycache__ -prune -exec rm -rf {} +
