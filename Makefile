# Evaluating State Estimators: every target works on a fresh machine (it creates .venv when missing).
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
PYTHON  := $(BIN)/python
STAMP   := $(VENV)/.installed
HOST    ?= 127.0.0.1
PORT    ?= 8000
LABPORT ?= 8888
# Python may cache compiled modules (git-ignored __pycache__/): with PYTHONDONTWRITEBYTECODE set, as some
# images do, each of the test run's hundred-odd processes (pytest workers, grading workers, kernels, the
# book's pages) compiled the repository's modules again, and pytest re-rewrote its 220 test modules.
unexport PYTHONDONTWRITEBYTECODE

.PHONY: setup test test-py test-js test-fast measure-tiers lint lint-py lint-js book serve lab instructor-lab bench grade release clean

setup: $(STAMP)

$(STAMP): pyproject.toml autograder/pyproject.toml constraints.txt
	test -x $(PYTHON) || $(PY) -m venv $(VENV)
	$(PYTHON) -m pip install --quiet --upgrade pip
	$(PYTHON) -m pip install --quiet -c constraints.txt -e '.[course,check,cluster,book,grader,dev]' -e ./autograder
	touch $(STAMP)

# The whole suite (what CI runs); the three slowest tests are printed at the end. Two pytest-xdist workers
# share the 2 cores: the tests of one grading module (or of the classroom batches) run on one worker,
# the rest spread freely, and the book build runs in the background from the start (tests/conftest.py).
test: setup
	$(MAKE) test-js
	$(MAKE) test-py

test-py: setup
	$(PYTHON) -m pytest -q -n 2 --dist loadgroup --no-loadscope-reorder --durations=3

test-js:
	node --test tests/js/

# The fast tier: the unit tests (no browser, no sandboxed grading, no notebook kernels, no book build;
# the tiers are assigned in tests/conftest.py) and the Node tests of the widgets' maths.
# The unit tests measured over 0.3 s each are in the slow tier (tests/slow_tests.txt): `make test` runs
# them; `make measure-tiers` re-measures the list. Two pytest workers (pytest-xdist) share the 2 cores.
test-fast: setup
	node --test tests/js/
	$(PYTHON) -m pytest -q -m unit -n 2 --durations=3

measure-tiers: setup
	$(PYTHON) -m pytest -q -p no:cacheprovider -n 2 --durations=0 \
	  -m "(unit or slow) and not (browser or book or grading or calibration)" > .pytest-durations.log || true
	$(PYTHON) tests/measure_tiers.py .pytest-durations.log

# Linters: ruff over the Python (configured in pyproject.toml), and every noqa must give its reason
# after its codes (`# noqa: E402 - why`); lint-js lints the widgets' JavaScript.
lint: lint-py lint-js

lint-py: setup
	$(BIN)/ruff check .
	@if git grep -nE '#[[:space:]]*noqa(:[[:space:]]*[A-Z]+[0-9]+([[:space:]]*,[[:space:]]*[A-Z]+[0-9]+)*)?[[:space:]]*$$' -- '*.py'; then \
	  echo "lint-py: the noqa comments above give no reason (write: # noqa: CODE - why)"; exit 1; fi

# Biome (pinned in package.json + package-lock.json, installed by npm ci from the npm registry) lints and
# checks the formatting of the widgets' JS and its Node tests (biome.json); `biome format --write` fixes
# the formatting. The generated lessonkit/widgets/static/_constants.js is left out (test_contract.py).
lint-js: node_modules/.bin/biome
	node_modules/.bin/biome check

node_modules/.bin/biome: package.json package-lock.json
	npm ci --no-audit --no-fund
	touch $@

book: setup
	$(PYTHON) book/build.py

serve: book
	@echo "serving book/_build/html on http://$(HOST):$(PORT)/ (Ctrl-C stops it)"
	$(PYTHON) -m http.server --bind $(HOST) $(PORT) --directory book/_build/html

# The student lab: JupyterLab on 127.0.0.1 at the exercises, opening on exercises/START.ipynb. Only exercises/
# and book/ are reachable (lab/student/ refuses solutions/, autograder/, tests/, build/, ...), the chapters
# open as Jupytext notebooks, nbgrader's instructor tools and JupyterLab's news prompt are off (Validate
# stays); its workspace and settings live in build/lab. lab/start.py says how.
lab: setup
	$(PYTHON) lab/start.py --port $(LABPORT)

# The instructor's lab: plain JupyterLab at the repository's top with every nbgrader tool (Formgrader,
# Create Assignment, the Assignment and Course lists).
instructor-lab: setup
	$(PYTHON) lab/start.py --instructor --port $(LABPORT)

bench: setup
	$(PYTHON) benchmarks/campaign.py
	@for b in benchmarks/harness.py benchmarks/widgets.py benchmarks/autograde.py benchmarks/worker_start.py benchmarks/calibration.py; do \
	  if [ -f $$b ]; then $(PYTHON) $$b || exit 1; fi; done

release: setup
	$(PYTHON) -m autograder release

grade: setup
	@echo "usage: $(PYTHON) -m autograder grade SUBMISSIONS --assignment NAME --out grades.csv"

clean:
	rm -rf book/_build .pytest_cache
