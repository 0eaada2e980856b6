# cosim: two commands do everything on a fresh machine.
#   make reproduce   venv + install + build FMUs + run every shipped pipeline into reports/
#   make test        venv + install + build FMUs + the whole test suite
# The venv is installed by uv (from PyPI, about 4x faster than pip here, with the
# same versions); where uv cannot be had or fails, by pip. `reproduce` needs the package
# alone, `test` its test extras too (installed on top, the first time `make test` runs).
PYTHON ?= python3.11
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
TESTS  := $(VENV)/.installed-test

# $(call install,SPEC): uv pip install SPEC into the venv, or pip where uv fails
install = UV_LINK_MODE=copy $(VENV)/bin/uv pip install --quiet --compile-bytecode --python $(PY) -e '$(1)' || { \
	echo "venv: installing $(1) with uv failed, installing it with pip instead" >&2; \
	$(PY) -m pip install --quiet --upgrade pip && $(PY) -m pip install --quiet -e '$(1)'; }

.PHONY: venv fmus test reproduce bench clean

$(STAMP): pyproject.toml
	@command -v $(PYTHON) >/dev/null 2>&1 || { echo "error: $(PYTHON) not found" >&2; exit 2; }
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet 'uv>=0.4' || echo "venv: uv not installed, pip will install" >&2
	$(call install,.)
	rm -f $(TESTS)
	touch $(STAMP)

$(TESTS): $(STAMP)
	$(call install,.[test])
	touch $(TESTS)

venv: $(STAMP)

fmus: venv
	$(VENV)/bin/cosim fmus build

test: $(TESTS) fmus
	$(VENV)/bin/lint-imports
	$(PY) -m pytest -q

# exit code 3 = finished, some runs failed: the shipped pipelines include readings of the
# papers that diverge by design (reports/README.md lists them), so that is not a make error
reproduce: fmus
	$(VENV)/bin/cosim reproduce --out reports || { rc=$$?; [ $$rc -eq 3 ] && echo "reproduce: some runs failed (see reports/README.md)"; [ $$rc -eq 3 ]; }

bench: fmus
	$(PY) benchmarks/step_overhead.py
	$(PY) benchmarks/pipeline_overhead.py

clean:
	rm -rf $(VENV) build .fmu-cache
