# sweep — self-documenting Makefile: `make help`.
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed
RUNS    ?= runs
FIGS    ?= figures
NAME    ?=

.DEFAULT_GOAL := help
.PHONY: help install test test-full test-slurm lint typecheck format demo figures bench clean

help: ## list the targets and the variables each one reads
	@grep -E '^[a-zA-Z_-]+:.*?## ' $(MAKEFILE_LIST) | awk 'BEGIN{FS=":.*?## "}{printf "  %-10s %s\n", $$1, $$2}'
	@echo
	@echo "Variables (make TARGET VAR=value; [..] above: the ones a target reads; every target"
	@echo "but help and clean installs .venv first, so it reads PY too):"
	@echo "  PY    python that creates .venv (install and every target needing it; now: $(PY))"
	@echo "  RUNS  runs folder: demo writes RUNS/demo, figures reads RUNS (now: $(RUNS))"
	@echo "  FIGS  figures folder: demo writes FIGS/demo, figures writes FIGS (now: $(FIGS))"
	@echo "  TORCH_INDEX  install: index for torch==2.13.0 (e.g. https://download.pytorch.org/whl/cpu for the CPU build; now: $(or $(TORCH_INDEX),pip's default))"
	@echo "  NAME  figures: only the runs launched with name=NAME (comma-separated; now: $(or $(NAME),all))"
	@echo "  e.g.  make figures RUNS=/scratch/runs FIGS=/tmp/figs NAME=gallery"
	@echo "Launcher help: .venv/bin/python -m sweep.launch --help"

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install -q --upgrade pip
	$(BIN)/pip install -q torch==2.13.0 $(if $(TORCH_INDEX),--index-url $(TORCH_INDEX))
	$(BIN)/pip install -q -e ".[dev]"
	@touch $(STAMP)

install: $(STAMP) ## create .venv: torch==2.13.0 (CPU) first, then the project with [dev]  [PY]

test: lint typecheck ## lint, type check, then the fast test tier (CI runs exactly this)
	$(BIN)/pytest -n 2 -q

test-full: $(STAMP) ## every test, slow validation runs included (the SLURM tier is test-slurm)
	$(BIN)/pytest -n 2 -q -m "not slurm"

test-slurm: $(STAMP) ## the SLURM tier: a one-node test cluster up (as root; apt-get installs slurm-wlm, munge, slurmdbd, mariadb if missing), its tests, the cluster down (docs/cluster.md)
	@tests/slurm/cluster.sh up
	@$(BIN)/pytest -q -m slurm --durations=0 tests/slurm; rc=$$?; tests/slurm/cluster.sh down; exit $$rc

lint: $(STAMP) ## ruff lint (incl. complexity and RUF rules) and format check
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

typecheck: $(STAMP) ## mypy on src/sweep, the Hydra launcher plugins (src/hydra_plugins) and analysis
	$(BIN)/mypy

format: $(STAMP) ## ruff format and autofix
	$(BIN)/ruff format .
	$(BIN)/ruff check --fix .

demo: $(STAMP) ## TD3 learns a Wagner cell (2 seeds x 12k steps) + baselines + final evaluations + figures (≈ 5 min on 2 cores after install)  [RUNS FIGS]
	$(BIN)/python -m sweep.demo --runs $(RUNS) --figures $(FIGS)/demo

figures: $(STAMP) ## every figure and table of the paper whose runs exist  [RUNS FIGS NAME]
	$(BIN)/python -m analysis --runs $(RUNS) --out $(FIGS) $(if $(NAME),--name $(NAME))

bench: $(STAMP) ## benchmarks (print steps/s and ms per step; ≈ 10 minutes)
	$(BIN)/python bench/bench_wagner.py
	$(BIN)/python bench/bench_solver.py
	$(BIN)/python bench/bench_viscous_env.py
	$(BIN)/python bench/bench_train.py

clean: ## remove caches (keeps .venv and runs)
	rm -rf .pytest_cache .ruff_cache $$(find . -name __pycache__ -not -path './.venv/*')
