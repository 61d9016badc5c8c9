"""Run independent episodes in this process, in local worker processes, or as Ray tasks.

Every job is a call ``fn(*args)`` of a module-level function; results come back in the order of the
jobs whatever the backend, so that a parallel run equals a serial one for the same seeds. At most
two jobs per worker are in flight, which bounds the memory taken by results waiting their turn.
"""

from __future__ import annotations

import contextlib
import ctypes
import multiprocessing
import os
import signal
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from tqdm import tqdm

PR_SET_PDEATHSIG = 1  # prctl(2)
LOCAL_RAY = "local"
"""``--ray`` without an address: start a Ray instance on this machine."""


def add_arguments(parser) -> None:
    """The ``--workers`` and ``--ray`` options of the command-line tools."""
    parser.add_argument("--workers", type=int, default=1, help="local worker processes (default: 1)")
    parser.add_argument(
        "--ray", nargs="?", const=LOCAL_RAY, default=None, metavar="ADDRESS",
        help="run episodes as Ray tasks on the cluster at ADDRESS (a local Ray without one); "
        "needs the 'ray' extra, and teleop-env installed on every node",
    )  # fmt: skip


def check_backend(workers: int = 1, ray: str | None = None) -> None:
    """Refuse a worker count or a Ray request that cannot run, before any work (or a dataset
    replaced by --force) depends on it."""
    if workers < 1:
        raise ValueError(f"workers must be at least 1, got {workers}")
    if ray is not None:
        try:
            import ray as _  # noqa: F401
        except ImportError as err:
            raise ValueError("--ray needs Ray: pip install 'teleop-env[ray]'") from err


def imap(fn: Callable[..., Any], jobs: Iterable[tuple], *, workers: int = 1, ray: str | None = None,
         desc: str = "", progress: bool = True, unit: str = "episode") -> Iterator[Any]:  # fmt: skip
    """``fn(*job)`` for each job, in order, with a progress bar over the jobs (counted in ``unit``)."""
    jobs = list(jobs)
    check_backend(workers, ray)
    bar = tqdm(total=len(jobs), desc=desc, unit=unit, disable=not progress)
    if ray is not None:
        results = _ray_imap(fn, jobs, ray, workers)
    elif workers == 1:
        results = (fn(*job) for job in jobs)
    else:
        results = _pool_imap(fn, jobs, workers)
    try:
        for result in results:
            bar.update()
            yield result
    finally:
        bar.close()
        results.close()


def _bounded(submit: Callable[[tuple], Any], wait: Callable[[Any], Any], jobs: list[tuple],
             in_flight: int) -> Iterator[Any]:  # fmt: skip
    pending: deque = deque()
    todo = iter(jobs)
    for job in todo:
        pending.append(submit(job))
        if len(pending) >= in_flight:
            break
    while pending:
        result = wait(pending.popleft())
        for job in todo:
            pending.append(submit(job))
            break
        yield result


def _pool_imap(fn: Callable[..., Any], jobs: list[tuple], workers: int) -> Iterator[Any]:
    # spawn, not fork: the parent may hold torch threads and OpenGL contexts a fork would copy.
    # ProcessPoolExecutor, not multiprocessing.Pool: a worker that dies (a crash, the OOM killer)
    # fails the run with BrokenProcessPool, where a Pool would replace it and wait forever.
    ctx = multiprocessing.get_context("spawn")
    # One BLAS thread per worker (read when a worker loads OpenBLAS): the workers already fill the
    # cores, and the small gain solves gain nothing from more, while busy-waiting BLAS threads of
    # many processes on few cores were seen to stall episode starts for minutes.
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    pool = ProcessPoolExecutor(workers, mp_context=ctx, initializer=_worker_started)
    done = False
    try:
        yield from _bounded(lambda job: pool.submit(fn, *job), lambda f: f.result(), jobs, 2 * workers)
        done = True
    finally:
        if not done:  # interrupted (Ctrl-C, SIGTERM) or failed: the episodes in flight are not wanted
            for process in list(getattr(pool, "_processes", {}).values()):  # no public terminate
                process.terminate()  # before Python 3.14
        pool.shutdown(wait=done, cancel_futures=True)


def _worker_started() -> None:
    """Workers leave interrupts to the parent, and die with it (Linux's parent-death signal):
    a parent killed by SIGKILL leaves no worker running."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    with contextlib.suppress(OSError, AttributeError):
        ctypes.CDLL(None).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)


def _ray_imap(fn: Callable[..., Any], jobs: list[tuple], address: str, workers: int) -> Iterator[Any]:
    try:
        import ray
    except ImportError as err:
        raise ValueError("--ray needs Ray: pip install 'teleop-env[ray]'") from err
    started = not ray.is_initialized()
    if started:
        ray.init(address=None if address == LOCAL_RAY else address, include_dashboard=False,
                 log_to_driver=False)  # fmt: skip
    remote = ray.remote(fn)
    in_flight = 2 * max(workers, int(ray.cluster_resources().get("CPU", 1)))
    try:
        yield from _bounded(lambda job: remote.remote(*job), ray.get, jobs, in_flight)
    finally:
        if started:
            ray.shutdown()
