# ambopt: `make demo` and `make test` each set up .venv on a fresh machine.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.ambopt-installed

.PHONY: demo test test-all lint docs venv clean reproduce reproduce-studies

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -e '.[test]'
	touch $(STAMP)

venv: $(STAMP)

# the reference's ch. 8 homopolar study at 3600 rpm, 60 a generation until its front has converged
# (seed 1: 160 generations, about 6 min on 2 cores, install included);
# an interrupted demo continues where it stopped (--resume)
demo: $(STAMP)
	$(BIN)/ambopt optimize examples/homb_opt_3600.toml --out out/demo --workers 2 \
	    $$(test -f out/demo/evaluations.sqlite && echo --resume)
	@echo "Demo report: $(CURDIR)/out/demo/report.html (pareto.csv, plots, evaluations.sqlite)"

# docs/reproduction.md's design-point tables, recomputed from the shipped configs with every
# stage run (about 20 s); `make reproduce-studies` also runs the seven design studies until
# converged and NSGA-II against NCGA on the ch. 9 study (3 seeds each, 40 x 120) into
# out/studies (about 2.5 h on 2 cores; a finished run is kept, an interrupted one resumes)
# and regenerates their tables
reproduce: $(STAMP)
	$(BIN)/python scripts/reproduce.py --write

reproduce-studies: $(STAMP)
	$(BIN)/python scripts/reproduce.py --run-studies --studies out/studies --write

lint: $(STAMP)
	$(BIN)/ruff check src tests benchmarks scripts docs/conf.py docs/_ext docs/gallery_src
	$(BIN)/ruff format --check src tests benchmarks scripts docs/conf.py docs/_ext docs/gallery_src

# the HTML documentation (guides, gallery run at each build, API reference) in build/docs;
# every warning is an error
docs: $(STAMP)
	cd docs && ../$(BIN)/sphinx-build -W --keep-going -q -b html . ../build/docs
	@echo "Documentation: $(CURDIR)/build/docs/index.html"

test: $(STAMP) lint
	sh scripts/ensure_chromium.sh
	$(BIN)/python -m pytest -q -m "not slow"

test-all: $(STAMP) lint
	$(BIN)/python -m pytest -q

clean:
	rm -rf $(VENV) out build *.egg-info src/*.egg-info .pytest_cache .ruff_cache
