# lfc build: .venv -> notebooks -> build/<stem>/ -> paper/generated -> paper/paper.pdf
# GNU make 4.3. `make` (= `make paper`) is incremental: only notebooks whose inputs changed
# are re-executed. `make NBFLAGS="--fast"` passes flags to `python -m lfc._build run`.

SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
.DEFAULT_GOAL := paper
.DELETE_ON_ERROR:
MAKEFLAGS += --no-builtin-rules

PYTHON3 ?= python3
VENV := .venv
PY := $(VENV)/bin/python
ENV_STAMP := $(VENV)/.stamp
BUILD := build
NBFLAGS ?=

NOTEBOOKS := $(wildcard notebooks/*.ipynb)
STEMS := $(patsubst notebooks/%.ipynb,%,$(NOTEBOOKS))
NB_STAMPS := $(patsubst %,$(BUILD)/%.stamp,$(STEMS))
LFC_SOURCES := $(shell find lfc -name '*.py' 2>/dev/null)
DATA_FILES := $(shell find data -type f 2>/dev/null)
PAPER_SOURCES := $(wildcard paper/*.typ)
PUBLISHED := $(wildcard data/published/*)

# One BLAS thread (unless the caller sets it): every matrix here is small (at most ~30x30),
# where OpenBLAS threads only cost (up to 100x on 2 shared cores), and a fixed thread count
# keeps floating-point sums, hence tables, identical across machines.
export OPENBLAS_NUM_THREADS ?= 1
export OMP_NUM_THREADS ?= 1

# Reproducible PDF/figure metadata: the last commit time, unless set by the caller.
ifeq ($(origin SOURCE_DATE_EPOCH),undefined)
SOURCE_DATE_EPOCH := $(shell git log -1 --format=%ct 2>/dev/null)
endif
ifneq ($(strip $(SOURCE_DATE_EPOCH)),)
export SOURCE_DATE_EPOCH
endif

.PHONY: paper notebooks test bench view lab clean distclean venv

paper: paper/paper.pdf

venv: $(ENV_STAMP)

$(ENV_STAMP): environment.txt pyproject.toml
	@echo "== venv: $(VENV) from environment.txt"
	$(PYTHON3) -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -r environment.txt
	$(PY) -m pip install --quiet --disable-pip-version-check --no-deps -e .
	$(PY) -m ipykernel install --sys-prefix --name lfc --display-name "Python (lfc)"
	touch $@

notebooks: $(NB_STAMPS)

# The chapter-4 sweep's Parquet cache, shared by `make paper` and `make sweep`.
SWEEP_CACHE := $(abspath $(BUILD))/sweep
$(BUILD)/%.stamp: export LFC_SWEEP_CACHE = $(SWEEP_CACHE)
$(BUILD)/%.stamp: notebooks/%.ipynb $(LFC_SOURCES) $(DATA_FILES) $(ENV_STAMP)
	@$(PY) -m lfc._build run $< --build-dir $(BUILD) $(NBFLAGS)

paper/paper.pdf: $(NB_STAMPS) $(PAPER_SOURCES) $(PUBLISHED) $(ENV_STAMP)
	@echo "== paper: collect $(BUILD)/*/{figures,tables} -> paper/generated"
	@$(PY) -m lfc._build collect --build-dir $(BUILD) --paper-dir paper --stems $(STEMS)
	@echo "== paper: typst paper/paper.typ -> $@"
	@$(PY) -m lfc._build pdf --paper paper/paper.typ --out $@

# The chapter-4 interpretation sweep (lfc.study.sweep) on Dask, forced: every run of the mode
# is recomputed into the Parquet cache build/sweep/ that `make paper` then reuses.
# SWEEP_MODE=default|full|factorial (default: one axis at a time plus the sweep file's
# combinations; full: the same, the primary's seeds for every value whatever the file says;
# factorial: every combination, for a cluster); LFC_DASK_SCHEDULER=tcp://host:8786 sends it
# to that scheduler.
SWEEP_MODE ?= default
.PHONY: sweep
sweep: $(ENV_STAMP)
	@echo "== sweep: mode $(SWEEP_MODE) -> $(BUILD)/sweep"
	$(PY) -m lfc.study.sweep --force --mode $(SWEEP_MODE) --cache $(SWEEP_CACHE)

test: $(ENV_STAMP)
	@echo "== test: pytest"
	$(PY) -m pytest -q

bench: $(ENV_STAMP)
	@shopt -s nullglob; files=(benchmarks/bench_*.py); \
	if (( $${#files[@]} == 0 )); then echo "== bench: no benchmarks/bench_*.py"; fi; \
	for f in "$${files[@]}"; do echo "== bench: $$f"; $(PY) "$$f"; done

view: $(ENV_STAMP)
	@shopt -s nullglob; files=($(BUILD)/*/traces/*.rrd); \
	if (( $${#files[@]} == 0 )); then \
	  echo "== view: no traces in $(BUILD)/*/traces/*.rrd; run 'make paper' first"; exit 0; fi; \
	echo "== view: $${#files[@]} trace(s) in rerun"; \
	$(VENV)/bin/rerun "$${files[@]}"

lab: $(ENV_STAMP)
	@echo "== lab: jupyter lab notebooks/"
	$(VENV)/bin/jupyter lab notebooks/

clean:
	@echo "== clean: $(BUILD)/ paper/generated paper/paper.pdf"
	rm -rf $(BUILD) paper/generated paper/paper.pdf

distclean: clean
	@echo "== distclean: $(VENV)"
	rm -rf $(VENV)
