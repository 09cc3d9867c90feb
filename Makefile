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
# (committed).
PAPER := study/paper
PAPER_SWEEP = $(BIN)/squeal sweep --quiet
paper: $(VENV)/.installed
	mkdir -p $(PAPER)/results
	for c in a b c; do \
	  $(PAPER_SWEEP) configs/cases/paper_case_$$c.yaml -o $(PAPER)/results/case_$$c.h5 || exit 1; \
	  $(BIN)/squeal report $(PAPER)/results/case_$$c.h5 -o $(PAPER)/case_$$c --csv || exit 1; \
	done
	for c in a b c; do \
	  $(PAPER_SWEEP) configs/cases/paper_case_$$c.yaml --set friction.law=constant \
	    -o $(PAPER)/results/case_$${c}_constant.h5 || exit 1; \
	  $(BIN)/squeal report $(PAPER)/results/case_$${c}_constant.h5 -o $(PAPER)/case_$${c}_constant \
	    --loudest 1 || exit 1; \
	done
	for c in a c; do \
	  $(PAPER_SWEEP) configs/cases/paper_case_$$c.yaml --set wheel.loss_factor_scale=3 \
	    -o $(PAPER)/results/case_$${c}_loss3.h5 || exit 1; \
	done
	$(BIN)/python scripts/paper_findings.py $(PAPER)/results > $(PAPER)/findings.md
	@echo "findings: $(PAPER)/findings.md; reports: $(PAPER)/case_*/index.html"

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
