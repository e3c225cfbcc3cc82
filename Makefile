# it2rrr: `make test` and `make report` set themselves up in .venv.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: test bench venv clean lint

venv: $(STAMP)

# Rebuilt when pyproject.toml changes; the project is installed editable with its test extra.
$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test,report,optimizers,study,crosscheck]'
	touch $@

test: $(STAMP)
	$(PY) -m pytest -q

# The benchmarks' comparators (scipy, pyit2fls) are installed only for them.
$(VENV)/.bench-installed: $(STAMP)
	$(PY) -m pip install --quiet -e '.[test,report,optimizers,study,crosscheck,bench]'
	touch $@

bench: $(VENV)/.bench-installed
	$(PY) -m benchmarks

lint: $(STAMP)
	$(PY) -m pip install --quiet -e '.[test,report,optimizers,study,crosscheck,dev]'
	$(PY) -m ruff check model fuzzy sso reports tests benchmarks
	$(PY) -m ruff format --check model fuzzy sso reports tests benchmarks

clean:
	rm -rf build reports/build

# The report pipeline (make report, make export) lives beside the report code.
-include reports/report.mk

# The statistical study (reports/study/specs/$(STUDY).toml) into reports/build/study/$(STUDY):
#   make study [STUDY=default] [SCHEDULER=tcp://host:8786] [WORKERS=N]
STUDY ?= default
.PHONY: study
study: $(STAMP)
	$(IT2RRR) study --spec reports/study/specs/$(STUDY).toml \
		$(if $(SCHEDULER),--scheduler $(SCHEDULER)) $(if $(WORKERS),--workers $(WORKERS))
