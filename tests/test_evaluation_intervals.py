"""Confidence intervals stay inside what each metric can be: Wilson intervals for proportions at
every n (all successes, none, mixed), intervals of non-negative metrics never below 0, and the
table shows n and ``mean [low, high]``."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from teleop_env.evaluation import Episode, markdown_table, row, summarize, t_interval, wilson
from teleop_env.metrics import DOMAINS, METRIC_NAMES, PROPORTIONS


def episodes(successes: list[int], **metrics: list[float]) -> list[Episode]:
    out = []
    for i, ok in enumerate(successes):
        m = {name: 0.0 for name in METRIC_NAMES}
        m.update(success=float(ok), fell=float(not ok), completion_time=10.0 + i if ok else math.nan)
        m.update({k: v[i] for k, v in metrics.items()})
        out.append(Episode("teleop/Carry-DCM-v0", "scripted:expert", i, m))
    return out


def test_wilson_against_a_hand_computed_interval():
    # 7 of 10, z = 1.959964: centre (0.7 + z^2/20) / (1 + z^2/10) = 0.64737, half-width
    # z / (1 + z^2/10) * sqrt(0.21/10 + z^2/400) = 0.24772.
    low, high = wilson(7, 10)
    assert low == pytest.approx(0.39678, abs=1e-5) and high == pytest.approx(0.89221, abs=1e-5)
    assert wilson(4, 4) == pytest.approx((0.51011, 1.0), abs=1e-5)  # not 1.00 +/- 0.00
    assert wilson(0, 3) == pytest.approx((0.0, 0.56150), abs=1e-5)  # centre = half-width = 0.28075


def test_wilson_contains_the_proportion_exactly_at_every_k_and_n():
    for n in range(1, 61):
        for k in range(n + 1):
            low, high = wilson(k, n)
            assert 0.0 <= low <= k / n <= high <= 1.0, (k, n)  # 10/10 once gave high = 1 - 1e-16


def test_bars_of_all_and_no_successes_draw(tmp_path):
    from teleop_env.apps.compare import plot_bars

    table = [row(f"teleop/Carry-{m}-v0", "scripted:expert", episodes([ok] * 10))
             for m, ok in (("DCM", 1), ("Manual", 0))]  # fmt: skip
    assert plot_bars(table, tmp_path).stat().st_size > 0


@pytest.mark.parametrize("n", [1, 2, 3, 4])
def test_proportions_stay_in_0_1_at_small_n(n):
    for outcome in itertools.product([0, 1], repeat=n):  # all successes, none, and every mix
        s = summarize(episodes(list(outcome)))
        for name in PROPORTIONS:
            st = s[name]
            assert st["method"] == "wilson" and st["n"] == n
            assert 0.0 <= st["ci_low"] <= st["mean"] <= st["ci_high"] <= 1.0, (outcome, name, st)
            assert st["ci_high"] - st["ci_low"] > 0.1  # never the degenerate "1.00 +/- 0.00"


def test_non_negative_metrics_keep_ci_low_at_or_above_zero():
    # The t interval of these lean_limit_time values reaches -2.4 s unclipped.
    eps = episodes([1, 1, 1], lean_limit_time=[0.0, 0.0, 3.0], F_hmi_rms=[1.0, 2.0, 40.0])
    s = summarize(eps)
    for name in METRIC_NAMES:
        lo, hi = DOMAINS[name]
        if s[name]["n"] > 1:
            assert lo <= s[name]["ci_low"] <= s[name]["mean"] <= s[name]["ci_high"] <= hi, name
    assert s["lean_limit_time"]["ci_low"] == 0.0 and s["lean_limit_time"]["ci_high"] > 3.0
    assert t_interval(np.array([0.0, 0.0, 3.0]))[0] < -2.0  # what the clipping removes
    assert math.isnan(summarize(eps[:1])["F_hmi_rms"]["ci_low"])  # one episode: no interval


def test_rows_and_table_show_n_and_the_interval():
    eps = episodes([1, 1, 0, 1])
    r = row("teleop/Carry-DCM-v0", "scripted:expert", eps)
    assert r["episodes"] == 4 and r["success_n"] == 4 and r["completion_time_n"] == 3
    assert "success_ci95" not in r and r["success_ci_high"] <= 1.0
    table = markdown_table([r])
    assert "±" not in table
    line = table.splitlines()[-1]
    low, high = wilson(3, 4)
    assert f"| 4 | 0.75 [{low:.2f}, {high:.2f}] |" in line
    assert "11.3 [" in line and "] (3) |" in line  # the completion time over its 3 successes
