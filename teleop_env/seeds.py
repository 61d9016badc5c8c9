"""Seeds with roles: which episodes may be looked at while building, which are reported.

A pilot or a parameter tuned on the seeds it is then scored on reports its fit, not its skill. The
seeds are therefore split into three disjoint ranges, by role:

- **development** (``DEVELOPMENT``, 0-9999): tests, tuning, debugging, the examples in docstrings
  and ``teleop-demo``. Look at these as much as you like.
- **checks** (``CHECKS``, 10000-99999): one-off held-out checks while developing (e.g. "does the
  tuned pilot still succeed on seeds it never saw?"), outside both the tests and the reports.
- **benchmark** (``BENCHMARK``, from 100000): what the README and any reported table measure;
  ``teleop-eval`` and ``teleop-compare`` use them by default (``benchmark_seeds(n)``: 100000,
  100001, ...). Do not tune on them: a change motivated by a benchmark episode makes it a
  development seed.

A seed is a seed: the ranges differ only in how they may be used. ``role(seed)`` names the range.
"""

from __future__ import annotations

import argparse

DEVELOPMENT = range(0, 10_000)
CHECKS = range(10_000, 100_000)
BENCHMARK = range(100_000, 2**31)
ROLES = {"development": DEVELOPMENT, "checks": CHECKS, "benchmark": BENCHMARK}


def _take(seeds: range, n: int, first: int | None) -> list[int]:
    start = seeds.start if first is None else first
    if n < 1:
        raise ValueError(f"the number of seeds must be at least 1, got {n}")
    if start not in seeds or start + n - 1 not in seeds:
        raise ValueError(f"seeds {start}-{start + n - 1} leave the range {seeds.start}-{seeds.stop - 1}")
    return list(range(start, start + n))


def benchmark_seeds(n: int, first: int | None = None) -> list[int]:
    """``n`` consecutive benchmark seeds, from ``first`` (default: the first benchmark seed)."""
    return _take(BENCHMARK, n, first)


def development_seeds(n: int, first: int | None = None) -> list[int]:
    """``n`` consecutive development seeds, from ``first`` (default 0)."""
    return _take(DEVELOPMENT, n, first)


def select(n: int, first: int | None = None) -> list[int]:
    """``n`` consecutive seeds from ``first``, of any role; from the first benchmark seed by default.
    What ``--seeds N --first-seed FIRST`` of the apps mean."""
    if first is None:
        return benchmark_seeds(n)
    if first < 0:
        raise ValueError(f"the first seed must be at least 0, got {first}")
    return _take(range(0, BENCHMARK.stop), n, first)


def add_arguments(parser: argparse.ArgumentParser, n: int) -> None:
    """The ``--seeds N`` and ``--first-seed FIRST`` (alias ``--seed``) options of the console apps."""
    parser.add_argument("--seeds", type=int, default=n, help=f"episodes per environment and pilot ({n})")
    parser.add_argument(
        "--first-seed", "--seed", dest="first_seed", type=int, default=None, metavar="FIRST",
        help=f"first seed (default: the first benchmark seed, {BENCHMARK.start}; development seeds are "
        f"{DEVELOPMENT.start}-{DEVELOPMENT.stop - 1}: see teleop_env/seeds.py)",
    )  # fmt: skip


def role(seed: int) -> str:
    """``"development"``, ``"checks"`` or ``"benchmark"``; ``ValueError`` for a negative or huge seed."""
    for name, seeds in ROLES.items():
        if seed in seeds:
            return name
    raise ValueError(f"seed {seed} is outside every role's range (0 to {BENCHMARK.stop - 1})")


def describe(seeds: list[int]) -> str:
    """``"benchmark seeds 100000-100019"``: the range and role of consecutive seeds, for reports."""
    roles = sorted({role(s) for s in seeds})
    span = f"{seeds[0]}-{seeds[-1]}" if len(seeds) > 1 else f"{seeds[0]}"
    return f"{'/'.join(roles)} seed{'s' if len(seeds) > 1 else ''} {span}"
