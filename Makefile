# Quick start: `make demo` and `make test`. Both create .venv and install into it.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
DEFAULT_CASE ?= configs/cases/paper_case_a.yaml
DEMO_SWEEP ?= configs/demo.yaml

.PHONY: demo test paper paper-exact clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

$(VENV)/.installed: pyproject.toml | $(BIN)/python
	$(BIN)/pip install --quiet -e .
	touch $@

$(VENV)/.installed-test: pyproject.toml | $(BIN)/python
	$(BIN)/pip install --quiet -e '.[test]'
	touch $@ $(VENV)/.installed

demo: $(VENV)/.installed
	$(BIN)/squeal validate $(DEFAULT_CASE)
	$(BIN)/squeal plan $(DEFAULT_CASE)
	$(BIN)/squeal cea $(DEFAULT_CASE) --point 16
	$(BIN)/squeal sweep $(DEMO_SWEEP) -o results/demo.h5
	$(BIN)/squeal report results/demo.h5 -o results/demo_report

test: $(VENV)/.installed-test
	$(BIN)/python -m pytest

# The paper's study (Section 4, Table 1 cases a, b, c) on the default wheel and track, the
# same cases with constant friction, and sensitivity sweeps of cases a and c with the wheel
# materials' loss factors times 3 (rubber 0.3, the upper end of the literature range);
# results in study/paper/results (not committed), reports and findings in study/paper
# (committed). The eight sweeps and six reports are independent jobs run PAPER_JOBS at a
# time, the longest first, each in one process (a sweep with -j 1: no worker processes to
# start): one job's start-up and a sweep's last points overlap another's work, and the
# single-process reports run beside the sweeps (docs/paper-comparison.md, "Speed").
# Every sweep runs each time (it resumes: stored points are kept).
PAPER := study/paper
PAPER_JOBS ?= 3
PAPER_SWEEP = $(BIN)/squeal sweep --quiet -j 1
# started in this order: the longest sweep, then each report's sweep and the report
PAPER_RUNS := c_loss3 b c c_constant b_constant a a_constant a_loss3
PAPER_REPORTS := b c c_constant b_constant a a_constant
SETS_constant := --set friction.law=constant
SETS_loss3 := --set wheel.loss_factor_scale=3
REPORT_OPTIONS_ := --csv
REPORT_OPTIONS_constant := --loudest 1
case_of = $(word 1,$(subst _, ,$(1)))
variant_of = $(word 2,$(subst _, ,$(1)))

paper: $(VENV)/.installed
	$(MAKE) --no-print-directory -j$(PAPER_JOBS) --output-sync=line paper-study
	@echo "findings: $(PAPER)/findings.md; reports: $(PAPER)/case_*/index.html"

.PHONY: paper-study paper-force
paper-study: $(PAPER)/results/case_c_loss3.h5 $(PAPER_REPORTS:%=$(PAPER)/case_%/index.html) \
  $(PAPER)/findings.md

$(PAPER)/results:
	mkdir -p $@

$(PAPER)/results/case_%.h5: paper-force | $(PAPER)/results
	$(strip $(PAPER_SWEEP) configs/cases/paper_case_$(call case_of,$*).yaml \
	  $(SETS_$(call variant_of,$*)) -o $@)

$(PAPER)/case_%/index.html: $(PAPER)/results/case_%.h5
	$(strip $(BIN)/squeal report $< -o $(PAPER)/case_$* $(REPORT_OPTIONS_$(call variant_of,$*)))

$(PAPER)/findings.md: $(PAPER_RUNS:%=$(PAPER)/results/case_%.h5)
	$(BIN)/python scripts/paper_findings.py $(PAPER)/results > $@.tmp && mv $@.tmp $@

# The same grid with Kalker's exact transient theory in the time domain (issue 16,
# docs/paper-comparison.md "The contact model's part"): about an hour on 2 cores, so not
# part of `make paper`, whose results it compares against (run that first). Case c's
# lifting flange needs room for 4.3 times the steady load: capacity 1.7 on 16^2.
PAPER_EXACT := study/paper-exact
EXACT_SETS = --set creep_force.law=exact-transient
paper-exact: $(VENV)/.installed
	@for c in a b c; do test -f $(PAPER)/results/case_$$c.h5 || \
	  { echo "$(PAPER)/results/case_$$c.h5 missing: run make paper first"; exit 1; }; done
	mkdir -p $(PAPER_EXACT)/results
	for c in a b; do \
	  $(PAPER_SWEEP) configs/cases/paper_case_$$c.yaml $(EXACT_SETS) --set creep_force.exact_grid=12 \
	    -o $(PAPER_EXACT)/results/case_$$c.h5 || exit 1; \
	done
	$(PAPER_SWEEP) configs/cases/paper_case_c.yaml $(EXACT_SETS) --set creep_force.exact_grid=16 \
	  --set creep_force.exact_capacity=1.7 -o $(PAPER_EXACT)/results/case_c.h5
	for c in a b c; do \
	  $(BIN)/squeal compare $(PAPER)/results/case_$$c.h5 $(PAPER_EXACT)/results/case_$$c.h5 \
	    -o $(PAPER_EXACT)/case_$$c || exit 1; \
	done
	@echo "comparisons: $(PAPER_EXACT)/case_*"

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache
