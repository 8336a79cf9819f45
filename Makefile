# dsfem: `make run` and `make test` work on a fresh machine (they create .venv first).
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
DURATION ?= 60

.PHONY: all venv derive check-derive audit test test-slow run bench clean clean-cache

all: test

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[test]"
	touch $(STAMP)

venv: $(STAMP)

# Regenerate generated/ from derive/. The numba cache of runtime modules that inline the kernels
# does not see changes in generated/, so it is cleared too.
derive: $(STAMP)
	$(PY) derive/generate.py
	$(MAKE) clean-cache

check-derive: $(STAMP)
	$(PY) derive/generate.py --check

audit: $(STAMP)
	$(PY) derive/audit.py

test: $(STAMP) check-derive
	$(PY) -m pytest -m "not slow" -q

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
	# lying on the low side, rocked by the imbalance (lateral numbers converged, README)
	$(VENV)/bin/dsfem simulate examples/bha_whirl.toml --duration $(DURATION) --out results/bha_whirl
	$(VENV)/bin/dsfem report results

bench: $(STAMP)
	$(PY) bench/run.py

clean-cache:
	find src generated -name '*.nbi' -delete -o -name '*.nbc' -delete

clean: clean-cache
	rm -rf $(VENV) results build *.egg-info src/*.egg-info
