# Two entry points: `make demo` (the main job) and `make test`. Both create .venv with python3.12
# and install the project into it when it is missing or pyproject.toml changed.
VENV := .venv
STAMP := $(VENV)/.installed

.PHONY: demo test lint

$(STAMP): pyproject.toml
	@py=python3.12; $$py -c '' 2>/dev/null || py="env PYENV_VERSION=3.12 python3.12"; \
	  $$py -m venv $(VENV)
	$(VENV)/bin/python -m pip install --quiet --upgrade pip
	$(VENV)/bin/python -m pip install --quiet -e '.[dev,ray]'
	touch $@

# The main job, short: every mapping of Carry with the scripted expert and novice; it prints the
# table and where it wrote it and the plots (out/compare).
demo: $(STAMP)
	MUJOCO_GL=egl HF_HUB_OFFLINE=1 $(VENV)/bin/teleop-compare --task Carry \
	  --pilots scripted:expert,scripted:novice --seeds 3 --workers 2 --out out/compare

test: $(STAMP)
	$(VENV)/bin/ruff check .
	MUJOCO_GL=egl HF_HUB_OFFLINE=1 $(VENV)/bin/python -m pytest -q

lint: $(STAMP)
	$(VENV)/bin/ruff check . && $(VENV)/bin/ruff format --check .
