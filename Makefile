# One-line targets. Every target uses the project venv in .venv/ (made by `make venv`).
PY      := .venv/bin/python
PIP     := $(PY) -m pip -q --disable-pip-version-check
SOURCES := $(shell find src codegen generated -type f -not -path '*/__pycache__/*') CMakeLists.txt pyproject.toml
# make keeps an incremental CMake cache in build/ (pip install . and python -m build use a temporary one)
INSTALL := $(PIP) install --no-build-isolation -Cbuild-dir=build/{wheel_tag}
# WHEEL=path/to.whl (or in the environment): install that built wheel instead of building the source
# tree; .ci/run builds one wheel from the sdist and tests that same wheel
WHEEL   ?=
PKG     := $(if $(WHEEL),$(WHEEL),.)

.PHONY: venv build-tools generate check build test demo bench lint typecheck clean sanitize tsan fuzz docs wheel-check

venv: .venv/.deps
# the interpreter and the build-system requirements alone: enough for the sanitizer builds (.ci/run
# starts them on this, while the rest is installed)
build-tools: .venv/.build-tools
.venv/.build-tools: pyproject.toml
	python3 -m venv .venv && $(PIP) install --upgrade pip && $(PY) -c "import tomllib; print('\n'.join(tomllib.load(open('pyproject.toml', 'rb'))['build-system']['requires']))" | $(PIP) install -r /dev/stdin && touch $@
.venv/.deps: pyproject.toml .venv/.build-tools
	$(INSTALL) "$(PKG)[test,codegen,docs]" && touch $@

generate: .venv/.deps
	$(PY) -m codegen

check: .venv/.deps
	$(PY) -m codegen --check

build: .venv/.installed
.venv/.installed: .venv/.deps $(SOURCES) $(WHEEL)
	$(INSTALL) --no-deps $(if $(WHEEL),--force-reinstall) $(PKG) && touch $@

test: build check
	$(PY) -m pytest

demo: build
	.venv/bin/scarapid report --out results

bench: build
	$(PIP) install $$($(PY) -c "import tomllib; print(*tomllib.load(open('pyproject.toml', 'rb'))['project']['optional-dependencies']['bench'])") && $(PY) bench/run.py --out bench/results.json

fuzz: build
	HYPOTHESIS_PROFILE=fuzz $(PY) -m pytest -q -p no:cacheprovider tests/test_fuzz.py

sanitize: .venv/.deps
	.ci/sanitize.sh address

tsan: .venv/.deps
	.ci/sanitize.sh thread

docs: build
	$(PY) -m sphinx -W --keep-going -q -b html docs docs/_build/html

wheel-check: .venv/.deps
	.ci/wheel.sh

# one formatting rule: the code is formatted by hand within ruff's checks, with no formatter markers
lint: .venv/.deps
	$(PY) -m ruff check codegen src tests bench examples docs/conf.py
	@! grep -rnE "# fmt: (skip|off|on)" codegen src tests bench examples docs/conf.py || { echo "lint: formatter markers (# fmt: ...) are not used here"; exit 1; }

typecheck: build
	$(PY) -m mypy

clean:
	rm -rf build results bench/results.json bench/_build .pytest_cache .hypothesis .venv/.installed docs/_build docs/gallery
