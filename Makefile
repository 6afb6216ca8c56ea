# The two commands of the README, `make demo` and `make test`, each set everything up first:
# a local virtual environment (.venv) with every distribution of the repository installed
# editable. Re-running is cheap: the environment is rebuilt only when a pyproject changes.

PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
DISTS  := framework $(sort $(dir $(wildcard arenas/pyproject.toml plugins/*/pyproject.toml)))
STAMP  := $(VENV)/.installed
RL     := $(VENV)/.installed-rl

.PHONY: setup setup-rl test demo bench docs clean

$(STAMP): pyproject.toml $(wildcard framework/pyproject.toml arenas/pyproject.toml plugins/*/pyproject.toml)
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade "pip>=25.1"
	@# pygame and pygame-ce both write site-packages/pygame/; world2d and mpe2 use pygame-ce, so
	@# an older environment's pygame goes, and pygame-ce is reinstalled over what it overwrote
	@if $(PY) -m pip show --quiet pygame >/dev/null 2>&1; then \
		$(PY) -m pip uninstall --quiet -y pygame pygame-ce; fi
	$(PY) -m pip install --quiet --group dev $(foreach d,$(DISTS),-e ./$(d))
	touch $(STAMP)

setup: $(STAMP)

# The RL libraries (torch, Stable-Baselines3, SuperSuit, Ray RLlib): `make test` and `make
# bench` run the examples of docs/rl.md and the learning benchmark; `make demo` needs none.
# torch: PyTorch's CPU wheels where that index is reachable, else a wheel pip already has
# locally (its find-links), else the default wheel (which brings CUDA libraries).
TORCH_CPU := https://download.pytorch.org/whl/cpu

$(RL): $(STAMP)
	$(PY) -m pip install --quiet --retries 0 --timeout 15 --index-url $(TORCH_CPU) "torch>=2.2" 2>/dev/null \
	  || $(PY) -m pip install --quiet --no-index "torch>=2.2" 2>/dev/null \
	  || $(PY) -m pip install --quiet "torch>=2.2"
	$(PY) -m pip install --quiet --group rl
	touch $(RL)

setup-rl: $(RL)

# the suite on every core (pytest-xdist); `$(PY) -m pytest -q path::test` runs part of it serially
test: setup-rl
	$(PY) -m pytest -q -n auto

DEMO := runs/demo

demo: setup
	rm -rf $(DEMO)
	@# the three seeds side by side (the run directory is the same for any --jobs)
	$(VENV)/bin/ethogram run docs/examples/demo.toml --out $(DEMO) --jobs 3
	@# plot, replay and view only read the run: they run side by side (one per core), and
	@# the demo fails if any of them does
	@echo "plot, replay of trial 19 and view of $(DEMO), side by side"
	@$(VENV)/bin/ethogram plot $(DEMO) > /dev/null & plot=$$!; \
	$(VENV)/bin/ethogram replay $(DEMO) --trial 19 --out $(DEMO)/trial-19.gif > /dev/null & \
	replay=$$!; $(VENV)/bin/ethogram view $(DEMO) > /dev/null; view=$$?; \
	wait $$plot && wait $$replay && test $$view -eq 0
	@echo
	@echo "plots:  $(DEMO)/figures/ (learning curves, behavior-history trees and E(eval))"
	@echo "video:  $(DEMO)/trial-19.gif (a delivery; each robot labelled with its name and behavior)"
	@echo "learned trees and choice trace: $(DEMO)/figures/behavior-history-report.txt"
	@echo "page:   $(DEMO)/view.html (open it in a browser: playback, ethogram, curves, trees)"

# RL_MINUTES: wall-clock minutes of PPO training per run of the learning benchmark; its four
# runs go two at a time (one process each: two cores), into RL_OUT, the figure of docs/rl.md
RL_MINUTES ?= 30
RL_OUT     ?= docs/images/rl
RL_RUNS    := foraging-behavior navigation-wheels foraging-wheels navigation-behavior

bench: setup-rl
	$(PY) -m ethogram.bench
	@# the figure is drawn whatever the runs say; make's status is whether every target was met
	printf '%s\n' $(RL_RUNS) | xargs -P 2 -I RUN $(PY) docs/examples/rl_benchmark.py \
	  --run RUN --minutes $(RL_MINUTES) --out $(RL_OUT) --no-plot; status=$$?; \
	  $(PY) docs/examples/rl_benchmark.py --plot --out $(RL_OUT); exit $$status

docs: setup
	$(VENV)/bin/mkdocs build --strict

clean:
	rm -rf $(VENV) site
