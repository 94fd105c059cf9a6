# Evaluating State Estimators: every target works on a fresh machine (it creates .venv when missing).
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
PYTHON  := $(BIN)/python
STAMP   := $(VENV)/.installed
HOST    ?= 127.0.0.1
PORT    ?= 8000
LABPORT ?= 8888

.PHONY: setup test test-py test-js book serve lab bench grade release clean

setup: $(STAMP)

$(STAMP): pyproject.toml autograder/pyproject.toml constraints.txt
	test -x $(PYTHON) || $(PY) -m venv $(VENV)
	$(PYTHON) -m pip install --quiet --upgrade pip
	$(PYTHON) -m pip install --quiet -c constraints.txt -e '.[course,check,cluster,book,grader,dev]' -e ./autograder
	touch $(STAMP)

test: setup
	$(MAKE) test-js
	$(MAKE) test-py

test-py: setup
	$(PYTHON) -m pytest -q

test-js:
	node --test tests/js/

book: setup
	$(PYTHON) book/build.py

serve: book
	@echo "serving book/_build/html on http://$(HOST):$(PORT)/ (Ctrl-C stops it)"
	$(PYTHON) -m http.server --bind $(HOST) $(PORT) --directory book/_build/html

lab: setup
	$(BIN)/jupyter lab --ip=127.0.0.1 --port=$(LABPORT) --no-browser --ServerApp.root_dir=. $(if $(filter 0,$(shell id -u)),--allow-root)

bench: setup
	$(PYTHON) benchmarks/campaign.py
	@for b in benchmarks/harness.py benchmarks/widgets.py benchmarks/autograde.py; do \
	  if [ -f $$b ]; then $(PYTHON) $$b || exit 1; fi; done

release: setup
	$(PYTHON) -m autograder release

grade: setup
	@echo "usage: $(PYTHON) -m autograder grade SUBMISSIONS --assignment NAME --out grades.csv"

clean:
	rm -rf book/_build .pytest_cache
