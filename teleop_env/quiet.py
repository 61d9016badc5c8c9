"""Noise that LeRobot's dependencies print and that says nothing here, kept out of our output.

- torchcodec is installed with LeRobot but cannot load without the shared libraries of a system
  FFmpeg (``make`` installs Debian's; see the Makefile's ``ffmpeg-libs``). Where they are missing,
  LeRobot logs a ~100-line traceback of the failed load and falls back to PyAV, which is what this
  project decodes with anyway (``video_backend="pyav"``). :func:`silence_torchcodec` drops exactly
  that warning in our processes; any other warning of LeRobot's passes.
- Writing a video dataset prints the ``datasets`` library's ``Map:`` progress bars and the
  SVT-AV1 encoder's banner (``Svt[info]: ...``) among our own progress bars.
  :func:`quiet_encoders` turns both off (the encoder's errors still print).
"""

from __future__ import annotations

import logging
import os
import sys
import warnings

TORCHCODEC_LOGGER = "lerobot.utils.import_utils"
TORCHCODEC_FALLBACK = "'torchcodec' is installed but cannot be loaded"


class _DropTorchcodecFallback(logging.Filter):
    def filter(self, record: logging.LogRecord) -> bool:
        return TORCHCODEC_FALLBACK not in record.getMessage()


def silence_torchcodec() -> None:
    """Drop LeRobot's warning that torchcodec failed to load (idempotent; imports nothing)."""
    logger = logging.getLogger(TORCHCODEC_LOGGER)
    if not any(isinstance(f, _DropTorchcodecFallback) for f in logger.filters):
        logger.addFilter(_DropTorchcodecFallback())


def quiet_encoders() -> None:
    """No ``Map:`` progress bars from ``datasets``, only errors from SVT-AV1 (what the user set wins)."""
    os.environ.setdefault("SVT_LOG", "1")  # SVT-AV1 reads it when an encoder opens: 1 = errors
    os.environ.setdefault("HF_DATASETS_DISABLE_PROGRESS_BARS", "1")  # read when datasets is imported
    if "datasets" in sys.modules and os.environ["HF_DATASETS_DISABLE_PROGRESS_BARS"] == "1":
        sys.modules["datasets"].disable_progress_bars()
    # LeRobot turns the bars back on after reading parquet files, which, with the variable set,
    # datasets answers with this warning.
    warnings.filterwarnings("ignore", "Cannot enable progress bars", UserWarning)
