# Two entry points: `make demo` (the main job) and `make test`. Both create .venv with python3.12
# and install the project into it when it is missing or pyproject.toml changed.
VENV := .venv
STAMP := $(VENV)/.installed

.PHONY: demo test lint xvfb ffmpeg-libs

$(STAMP): pyproject.toml
	@py=python3.12; $$py -c '' 2>/dev/null || py="env PYENV_VERSION=3.12 python3.12"; \
	  $$py -m venv $(VENV)
	$(VENV)/bin/python -m pip install --quiet --upgrade pip
	$(VENV)/bin/python -m pip install --quiet -e '.[dev,ray]'
	touch $@

# The main job, short: every mapping of Carry with the scripted expert and novice; it prints the
# table and where it wrote it and the plots (out/compare).
demo: $(STAMP) ffmpeg-libs
	MUJOCO_GL=egl HF_HUB_OFFLINE=1 $(VENV)/bin/teleop-compare --task Carry \
	  --pilots scripted:expert,scripted:novice --seeds 3 --workers 2 --out out/compare

# The live-view test opens a real window under a virtual X server (Debian's xvfb): installed here
# when missing (as root, or with passwordless sudo); without it that one test skips, saying why.
xvfb:
	@command -v Xvfb >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ]; then sudo=; elif sudo -n true 2>/dev/null; then sudo=sudo; else sudo=none; fi; \
	  if [ "$$sudo" = none ] || ! command -v apt-get >/dev/null 2>&1; then \
	    echo "make: Xvfb is missing and cannot be installed here: the live-view test will skip"; \
	  else $$sudo apt-get update -qq && $$sudo apt-get install -y -qq xvfb >/dev/null \
	    || echo "make: installing xvfb failed: the live-view test will skip"; fi; }

# torchcodec (installed with LeRobot, and LeRobot's default video decoder) loads only beside the
# shared libraries of an FFmpeg 4 to 8; without them every LeRobot command prints a ~100-line
# traceback before it falls back to PyAV, whose own FFmpeg it cannot use (renamed libraries).
# Debian 12's FFmpeg 5.1 libraries are installed here when torchcodec does not load (as root, or
# with passwordless sudo; about 165 MB); without them the teleop-* commands still hide the traceback.
ffmpeg-libs: | $(STAMP)
	@$(VENV)/bin/python -c 'import torchcodec' 2>/dev/null || { \
	  if [ "$$(id -u)" = 0 ]; then sudo=; elif sudo -n true 2>/dev/null; then sudo=sudo; else sudo=none; fi; \
	  if [ "$$sudo" = none ] || ! command -v apt-get >/dev/null 2>&1; then \
	    echo "make: torchcodec cannot load and FFmpeg's libraries cannot be installed here: LeRobot's tools will print its traceback"; \
	  else $$sudo apt-get update -qq && $$sudo env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq \
	    --no-install-recommends libavutil57 libavcodec59 libavformat59 libavdevice59 libavfilter8 \
	    libswscale6 libswresample4 >/dev/null && $(VENV)/bin/python -c 'import torchcodec' 2>/dev/null \
	    || echo "make: installing FFmpeg's libraries for torchcodec failed: LeRobot's tools will print its traceback"; fi; }

# The suite over two processes (pytest-xdist), a file per process so that module fixtures run once;
# one BLAS thread each, as the processes and their workers already fill the cores.
test: $(STAMP) xvfb ffmpeg-libs
	$(VENV)/bin/ruff check .
	MUJOCO_GL=egl HF_HUB_OFFLINE=1 OPENBLAS_NUM_THREADS=1 $(VENV)/bin/python -m pytest -q -n 2 --dist loadfile

lint: $(STAMP)
	$(VENV)/bin/ruff check . && $(VENV)/bin/ruff format --check .
