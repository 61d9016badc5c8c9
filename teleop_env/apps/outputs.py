"""Where the apps write: folders and files made (parents included) before any work starts, or
refused with a one-line ``ValueError`` that names the path."""

from __future__ import annotations

import re
from pathlib import Path


def folder(path: str | Path, option: str) -> Path:
    """The folder ``path`` for ``option``, made if missing."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ValueError(f"{option} {path}: exists and is not a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise ValueError(f"{option} {path}: cannot make the folder ({err.strerror})") from None
    return path


def video_file(path: str | Path, option: str = "--video") -> Path:
    """An .mp4 path for ``option``, its folder made if missing."""
    path = Path(path)
    if path.suffix.lower() != ".mp4":
        raise ValueError(f"{option} {path}: the video file must end in .mp4")
    if path.is_dir():
        raise ValueError(f"{option} {path}: is a folder, give a file name ending in .mp4")
    folder(path.parent, option)
    return path


def episode_video(videos: Path, env_id: str, pilot: str, seed: int) -> Path:
    """The file of one episode's video in ``videos``: ``<Task>-<Mapping>_<pilot>_seed<N>.mp4``."""
    name = env_id.split("/", 1)[-1].removesuffix("-v0")
    slug = re.sub(r"[^A-Za-z0-9.]+", "-", pilot).strip("-")
    return videos / f"{name}_{slug}_seed{seed}.mp4"
