# dsfem: `make run` and `make test` work on a fresh machine (they create .venv first).
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
DURATION ?= 60

.PHONY: all venv derive check-derive audit test test-slow run bench docs clean clean-cache

all: test

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[test,docs]"
	touch $(STAMP)

venv: $(STAMP)

# Regenerate generated/ from derive/ (a changed kernel gets a new numba cache folder by itself,
# docs/guide/developing.md; the old one is cleared too).
derive: $(STAMP)
	$(PY) derive/generate.py
	$(MAKE) clean-cache

check-derive: $(STAMP)
	$(PY) derive/generate.py --check

audit: $(STAMP)
	$(PY) derive/audit.py

test: $(STAMP) check-derive
	$(PY) -m pytest -m "not slow" -q

# The documentation site, offline: warnings are errors (-W), every reference checked (-n).
# tests/test_docs.py runs the same build (and every docs/tutorials/*.py) in `make test`.
docs: $(STAMP)
	$(PY) -m sphinx -E -W -n --keep-going -q -b html docs build/docs
	@echo "open build/docs/index.html"

test-slow: $(STAMP)
	$(PY) -m pytest -m slow -q

CONTROL_EXAMPLES := stiff_pi soft_speed torque_feedback

run: $(STAMP)
	$(VENV)/bin/dsfem run examples/khulief2007.toml --duration $(DURATION) --out results
	$(VENV)/bin/dsfem converge examples/khulief2007_damped.toml --duration $(DURATION) --out results/converge_damped
	# the undamped paper case: DOPRI5 at its tolerance (the implicit path with the tolerance
	# tightened tenfold per level costs hours on the undamped 8x mesh), axial-torsional (exact)
	# --all-levels: the table shows how far it moves at every level (by default converge stops
	# once a metric moved 10x the tolerance, here after level 2)
	$(VENV)/bin/dsfem converge examples/khulief2007.toml --duration $(DURATION) --integrator dopri5 \
	  --tighten 1 --no-lateral --all-levels --out results/converge_paper
	for c in $(CONTROL_EXAMPLES); do \
	  $(VENV)/bin/dsfem simulate examples/$$c.toml --duration $(DURATION) --out results/control/$$c || exit 1; \
	  $(VENV)/bin/dsfem stability examples/$$c.toml --wob 0:250e3:50 --rpm 20:220:50 --out results/control/$$c || exit 1; \
	done
	$(VENV)/bin/dsfem static examples/inclined_well.toml --out results/inclined_well
	# the BHA in a near-vertical (2 deg) 0.311 m hole with a stabilizer and a collar imbalance:
	# lying on the low side, rocked by the imbalance (lateral numbers converged:
	# docs/validation/mesh_convergence.md)
	$(VENV)/bin/dsfem simulate examples/bha_whirl.toml --duration $(DURATION) --out results/bha_whirl
	# the regenerative PDC bit on the damped string: linear stability of steady drilling with the
	# delay (docs/theory/regenerative_bit.md), its time simulation at 110 rpm and 20 m/h, and the
	# same string at 60 m/h and 70 rpm, where the law winds it into stick-slip
	$(VENV)/bin/dsfem stability examples/rgd_pdc.toml --rop 2:60:50 --rpm 30:250:50 --out results/rgd/rgd_pdc
	$(VENV)/bin/dsfem simulate examples/rgd_pdc.toml --duration $(DURATION) --out results/rgd/rgd_pdc_simulate
	$(VENV)/bin/dsfem simulate examples/rgd_pdc_stickslip.toml --duration $(DURATION) --out results/rgd/rgd_pdc_stickslip
	# its severity over ROP x rpm (few points, 20 s each) beside the paper's velocity-weakening law
	# at the same points (same speed and WOB): ssi_map.png and law_comparison.png on the report page
	$(VENV)/bin/dsfem sweep examples/rgd_pdc.toml --rop 20:60:3 --rpm 70:150:3 --duration 20 --window 10 \
	  --compare-law paper --out results/rgd_sweep
	# a real well (J-shaped, 3000 m MD): its path, the soft-string torque and drag of the four
	# operations and the broomstick chart, on the report page
	$(VENV)/bin/dsfem well examples/j_well.toml --out results/j_well
	$(VENV)/bin/dsfem torque-drag examples/j_well.toml --out results/j_well
	# the same well with the stiff string at rest in the curved hole, and where it buckles
	$(VENV)/bin/dsfem torque-drag examples/j_well.toml --model stiff --out results/j_well_stiff
	# off bottom along a real well, the held-lateral model (docs/guide/well_dynamics.md): from
	# standstill at the example's 10 rpm (stick-slip on the wall friction alone) and at 120 rpm (sliding)
	$(VENV)/bin/dsfem simulate examples/offbottom_well.toml --start standstill --duration 90 --window 60 \
	  --out results/offbottom/stick_slip_10rpm
	sed 's/^rpm = 10 /rpm = 120 /' examples/offbottom_well.toml > results/offbottom/offbottom_120rpm.toml
	$(VENV)/bin/dsfem simulate results/offbottom/offbottom_120rpm.toml --start standstill --duration 60 \
	  --window 20 --out results/offbottom/sliding_120rpm
	$(VENV)/bin/dsfem report results

bench: $(STAMP)
	$(PY) bench/run.py

# numba's cache: .numba_cache/<hash of the compiled sources> in a checkout (docs/guide/developing.md),
# and the files an older checkout left beside the sources
clean-cache:
	rm -rf .numba_cache
	find src generated -name '*.nbi' -delete -o -name '*.nbc' -delete

clean: clean-cache
	rm -rf $(VENV) results build docs/_api *.egg-info src/*.egg-info
