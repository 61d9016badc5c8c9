"""Durable teleop datasets: one writer at a time, and every completed episode committed to disk.

LeRobot writes a dataset's files while it records but closes them only in ``finalize()``: a
recorder that dies before then leaves files nothing can read. The recorder therefore *commits*
every episode (:func:`commit`): it finalizes the dataset after the episode (LeRobot's ``resume``
then writes the next episode to new files and never reopens a closed one), flushes the files to
disk, and writes a commit record, ``meta/teleop_commit.json``, by temporary file and rename. The
record lists the dataset's files with their sizes and holds the contents of the few that LeRobot
rewrites in place (``REWRITTEN``). :func:`recover` brings a dataset back to its last commit:
files written since are removed and the rewritten ones restored, so that after SIGKILL or a power
loss the dataset holds exactly the episodes completed before it.

:class:`DatasetLock` is an advisory ``flock`` on a hidden file beside the dataset (``.NAME.lock``):
the kernel releases it when its holder exits, however it exits, so a crashed recorder never keeps a
dataset locked. It is beside the folder, not in it, because LeRobot creates the folder itself.
"""

from __future__ import annotations

import base64
import contextlib
import datetime
import fcntl
import json
import os
import socket
import sys
from pathlib import Path
from typing import Any

COMMIT = "meta/teleop_commit.json"
SIDECAR = "meta/teleop_episodes.jsonl"
ROBOT_TYPE = "satyrr"
REWRITTEN = ("meta/info.json", "meta/stats.json", "meta/tasks.parquet")
"""Files LeRobot rewrites whole as it records (the others it only ever creates)."""


class DatasetBusyError(RuntimeError):
    """Another process is writing the dataset."""


def atomic_write(path: Path, data: bytes) -> None:
    """Replace ``path`` by ``data`` at once: a reader (or a crash) sees the old file or the new one."""
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    with open(tmp, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
    _fsync_dir(path.parent)


def _fsync_dir(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


class DatasetLock:
    """An exclusive lock on the dataset at ``root``, naming its holder; a context manager."""

    def __init__(self, root: str | Path) -> None:
        root = Path(root)
        root = root.resolve()  # one lock whatever path (or symbolic link) names the folder
        self.path = root.parent / f".{root.name}.lock"
        self.root = root
        self._file = None

    def acquire(self) -> DatasetLock:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        f = open(self.path, "a+")  # noqa: SIM115  (held open as the lock until release())
        try:
            fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            f.seek(0)
            holder = f.read().strip() or "another process"
            f.close()
            raise DatasetBusyError(f"{self.root} is being written by {holder}") from None
        f.seek(0)
        f.truncate()
        since = datetime.datetime.now().isoformat(timespec="seconds")
        f.write(f"pid {os.getpid()} on {socket.gethostname()} ({Path(sys.argv[0]).name}, since {since})\n")
        f.flush()
        self._file = f
        return self

    def release(self) -> None:
        # The file stays: removing it would let a waiting writer lock a file nobody else sees.
        if self._file is not None:
            self._file.truncate(0)
            fcntl.flock(self._file, fcntl.LOCK_UN)
            self._file.close()
            self._file = None

    def __enter__(self) -> DatasetLock:
        return self.acquire()

    def __exit__(self, *exc: object) -> None:
        self.release()


def holder(root: str | Path) -> str | None:
    """Who is writing the dataset at ``root`` (None: nobody)."""
    try:
        DatasetLock(root).acquire().release()
    except DatasetBusyError as busy:
        return str(busy)
    return None


def is_project_dataset(root: str | Path) -> bool:
    """Whether ``root`` is a dataset this project recorded (a LeRobot dataset of the SATYRR robot,
    or a folder with teleop episode metadata), as opposed to any other folder."""
    root = Path(root)
    if (root / SIDECAR).is_file() or (root / COMMIT).is_file():
        return True
    try:
        return json.loads((root / "meta" / "info.json").read_text()).get("robot_type") == ROBOT_TYPE
    except (OSError, ValueError, AttributeError):
        return False


LEROBOT_FOLDERS = ("data", "videos", "images", "meta")
"""Where LeRobot writes (and so where a commit's files are): a user's own files beside them, a
README or a download cache, are neither committed nor ever removed."""


def _files(root: Path) -> list[Path]:
    own = {COMMIT, SIDECAR}
    files = (p for d in LEROBOT_FOLDERS for p in (root / d).rglob("*"))
    return sorted(p for p in files if p.is_file() and p.relative_to(root).as_posix() not in own)


def read_commit(root: str | Path) -> dict[str, Any] | None:
    """The dataset's commit record (None if nothing was ever committed)."""
    path = Path(root) / COMMIT
    if not path.exists():
        return None
    try:
        return json.loads(path.read_text())
    except ValueError as err:  # cannot happen through atomic_write; say so if it does
        raise ValueError(f"{path} is not a commit record ({err}): the dataset was changed by hand") from None


def commit(root: str | Path, episodes: int, line: dict[str, Any] | None) -> None:
    """Commit the dataset at ``root`` as it is on disk (LeRobot finalized): ``episodes`` in all,
    the last with its metadata ``line`` (appended to the sidecar; None: no new episode)."""
    root = Path(root)
    rel = {p.relative_to(root).as_posix(): p for p in _files(root)}
    sizes = {r: p.stat().st_size for r, p in rel.items() if r not in REWRITTEN}
    before = (read_commit(root) or {}).get("files", {})
    # The files new since the last commit must be on disk, their names in new folders too, before
    # the record that points at them (the committed ones already are; the rewritten ones the record
    # itself holds).
    new = [rel[r] for r, size in sizes.items() if before.get(r) != size]
    for path in new:
        with open(path, "rb") as f:
            os.fsync(f.fileno())
    for folder in {p.parent for p in new}:
        _fsync_dir(folder)
    record = {
        "episodes": episodes,
        "files": sizes,
        "rewritten": {r: base64.b64encode(p.read_bytes()).decode() for r, p in rel.items() if r in REWRITTEN},
        "line": line,
    }
    atomic_write(root / COMMIT, json.dumps(record).encode())
    if line is not None:
        with open(root / SIDECAR, "a") as f:
            f.write(json.dumps(line) + "\n")
            f.flush()
            os.fsync(f.fileno())


def sidecar_lines(root: Path) -> list[str]:
    """The complete lines of the sidecar (a line cut short by a crash is not one)."""
    path = root / SIDECAR
    if not path.exists():
        return []
    lines = []
    for text in path.read_text().splitlines():
        with contextlib.suppress(ValueError):
            json.loads(text)
            lines.append(text)
    return lines


def uncommitted(root: str | Path) -> list[str]:
    """Files in the dataset that its last commit does not hold (an episode being written, or
    left by a recorder that was killed); empty for a dataset without commit records."""
    root = Path(root)
    record = read_commit(root)
    if record is None:
        return []
    rel = (p.relative_to(root).as_posix() for p in _files(root))
    return [r for r in rel if r not in record["files"] and r not in REWRITTEN]


def recover(root: str | Path) -> list[str]:
    """Bring the dataset at ``root`` back to its last commit; returns what was undone (files
    removed or restored, sidecar lines dropped or restored), empty if it was intact. Call it
    holding the :class:`DatasetLock`."""
    root = Path(root)
    record = read_commit(root)
    if record is None:
        raise ValueError(f"{root} has no commit record ({COMMIT})")
    undone = []
    for r, size in record["files"].items():  # every check before anything is removed
        if not (root / r).exists():
            raise ValueError(f"cannot recover {root}: the committed file {r} is missing")
        if (root / r).stat().st_size != size:
            raise ValueError(f"cannot recover {root}: {r} changed after it was committed")
    for path in _files(root):
        r = path.relative_to(root).as_posix()
        if r not in REWRITTEN and r not in record["files"]:
            path.unlink()
            undone.append(f"removed {r}")
    for r, data in record["rewritten"].items():
        data = base64.b64decode(data)
        if not (root / r).exists() or (root / r).read_bytes() != data:
            atomic_write(root / r, data)
            undone.append(f"restored {r}")
    for d in sorted((p for f in LEROBOT_FOLDERS for p in (root / f).rglob("*") if p.is_dir()), reverse=True):
        with contextlib.suppress(OSError):
            d.rmdir()  # empty folders left by the removed files (LeRobot's image folders)
    kept = [t for t in sidecar_lines(root) if json.loads(t).get("episode_index", -1) < record["episodes"]]
    if record["line"] is not None and len(kept) == record["episodes"] - 1:
        kept.append(json.dumps(record["line"]))
    text, path = "".join(t + "\n" for t in kept), root / SIDECAR
    if (path.read_text() if path.exists() else "") != text:
        atomic_write(path, text.encode())
        undone.append(f"rewrote {SIDECAR} ({len(kept)} episode line(s))")
    return undone
