# The two set-up commands of the README: `make demo` and `make test`.
# Each creates .venv if missing, installs the project and what it needs, and installs Debian's
# graphviz when the `dot` program is missing and Debian's openmpi-bin when `mpirun` is missing
# (for `des-robot live`), and Debian's chromium and chromium-driver when /usr/bin/chromedriver is
# missing (for the replay page's browser tests), when we are root.

PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
OUT    ?= out
STAMP  := $(VENV)/.installed

.PHONY: demo test test-slow test-heavy setup graphviz openmpi chromium lint bench clean docs docs-inventories

setup: $(STAMP) graphviz openmpi chromium

$(STAMP): pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	@$(BIN)/python -m pip install --quiet --upgrade pip
	@$(BIN)/python -m pip install --quiet -e '.[test,dask,dev,live]'
	@touch $(STAMP)

graphviz:
	@if ! command -v dot >/dev/null 2>&1; then \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    echo "installing Debian's graphviz (for SVG/PNG/PDF diagrams)"; \
	    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq graphviz >/dev/null) \
	      || echo "warning: could not install graphviz; DOT and Mermaid are still written"; \
	  else \
	    echo "note: Graphviz's 'dot' is missing; install it with 'sudo apt-get install graphviz' for SVG/PNG/PDF (DOT and Mermaid still work)"; \
	  fi; \
	fi

openmpi:
	@if ! command -v mpirun >/dev/null 2>&1; then \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    echo "installing Debian's openmpi-bin (for des-robot live over MPI)"; \
	    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq openmpi-bin >/dev/null) \
	      || echo "warning: could not install openmpi-bin; des-robot live --transport local still works"; \
	  else \
	    echo "note: Open MPI's 'mpirun' is missing; install it with 'sudo apt-get install openmpi-bin' for des-robot live over MPI (--transport local works without)"; \
	  fi; \
	fi

chromium:
	@if [ ! -x /usr/bin/chromedriver ] || [ ! -x /usr/bin/chromium ]; then \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    echo "installing Debian's chromium and chromium-driver (for the replay page's browser tests)"; \
	    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium chromium-driver >/dev/null) \
	      || echo "warning: could not install chromium; the browser tests will skip"; \
	  else \
	    echo "note: Chromium is missing; install it with 'sudo apt-get install chromium chromium-driver' for the replay page's browser tests (they skip without)"; \
	  fi; \
	fi

demo: setup
	@$(BIN)/des-robot check models/labmate.py
	@$(BIN)/des-robot render models/labmate.py --out $(OUT) >/dev/null
	@$(BIN)/des-robot paper --out $(OUT)/paper
	@$(BIN)/python examples/server_timeline.py >/dev/null
	@echo
	@echo "The paper, regenerated: $(OUT)/paper/index.html (Markdown twin: $(OUT)/paper/index.md)"
	@echo "State diagram, Table 1: $(OUT)/labmate.svg $(OUT)/labmate.dot $(OUT)/labmate.mmd $(OUT)/table1.md"
	@echo "The robot, its scheme:  $(OUT)/robot.svg $(OUT)/architecture.dot"
	@echo "Trajectories:           $(OUT)/paper/experiment{1,2}-{lab,hallway}/trajectory.png"
	@echo "Replays (open in a browser): $(OUT)/paper/experiment{1,2}-{lab,hallway}/view.html"
	@echo "Server timeline:        $(OUT)/server-timeline.png"

# the default suite over every core (pytest-xdist); the slow tests are a separate target
test: setup
	@$(BIN)/python -m pytest -q -n auto

test-slow: setup
	@$(BIN)/python -m pytest -q -n auto -m "slow and not heavy"

# the slow tests past ten minutes each (state spaces the timed checkers take long over)
test-heavy: setup
	@$(BIN)/python -m pytest -q -n auto -m heavy

# the site: docs/_build/html/index.html, warnings as errors. Intersphinx reads local
# inventories only (docs/conf.py says why): Debian's Python and SimPy documentation, installed
# here when we are root
DOCS_STAMP := $(VENV)/.docs-installed

$(DOCS_STAMP): $(STAMP) pyproject.toml
	@$(BIN)/python -m pip install --quiet -e '.[test,dask,dev,live,docs]'
	@touch $(DOCS_STAMP)

docs-inventories:
	@if [ ! -f /usr/share/doc/python3.11/html/objects.inv ] || [ ! -f /usr/share/doc/python-simpy3-doc/html/objects.inv ]; then \
	  if [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then \
	    echo "installing Debian's python3.11-doc and python-simpy3-doc (their objects.inv, for intersphinx)"; \
	    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3.11-doc python-simpy3-doc >/dev/null) \
	      || echo "warning: could not install them; Python's and SimPy's names are not linked"; \
	  else \
	    echo "note: install Debian's python3.11-doc and python-simpy3-doc to link Python's and SimPy's names"; \
	  fi; \
	fi

docs: setup $(DOCS_STAMP) docs-inventories
	@$(BIN)/python -m sphinx -b html -W --keep-going -q docs docs/_build/html
	@echo "The site: docs/_build/html/index.html"

lint: setup
	@$(BIN)/ruff check .
	@$(BIN)/mypy
	@$(BIN)/lint-imports

bench: setup
	@for b in benchmarks/bench_*.py; do echo "== $$b"; $(BIN)/python $$b || exit 1; done

clean:
	rm -rf $(OUT) .pytest_cache .mypy_cache .ruff_cache docs/_build
