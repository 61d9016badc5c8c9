"""Keeping a loop at the pilot rate in wall time, and deciding how often to render within it."""

from __future__ import annotations

import math
import time
from collections import deque

MAX_LAG = 0.25  # s: further behind than this, the loop stops catching up (counted as a slip)


class Pacer:
    """Ticks a loop every ``dt`` seconds of wall time (``realtime``) or as fast as it goes, and
    measures its real-time factor: simulated time over wall time."""

    def __init__(self, dt: float, realtime: bool = True, window: float = 2.0) -> None:
        self.dt, self.realtime = dt, realtime
        self._recent: deque[tuple[float, float]] = deque(maxlen=max(2, round(window / dt)))
        self.slips = 0
        self.sim_time = self.wall_time = 0.0  # over the whole session, s
        self._due: float | None = None
        self._last = 0.0

    def start(self) -> None:
        """Start (or restart after a pause) the clock: the pause does not count as lateness."""
        now = time.perf_counter()
        self._due = self._last = now
        self._recent.clear()
        self._recent.append((0.0, now))
        self._sim = 0.0

    def wait(self) -> None:
        """End a tick: sleep until the next is due (real time), or note that it is late."""
        self._sim += self.dt
        self._due += self.dt
        now = time.perf_counter()
        if self.realtime:
            if now < self._due:
                time.sleep(self._due - now)
                now = time.perf_counter()
            elif now - self._due > MAX_LAG:  # the machine cannot keep up: do not rush to catch up
                self.slips += 1
                self._due = now
        self._recent.append((self._sim, now))
        self.sim_time += self.dt
        self.wall_time += now - self._last
        self._last = now

    @property
    def lag(self) -> float:
        """How far behind its schedule the loop is now, s (<= 0: on time)."""
        return time.perf_counter() - self._due if self._due is not None else 0.0

    @property
    def recent_rtf(self) -> float:
        """The real-time factor over the last ``window`` seconds of simulated time."""
        if len(self._recent) < 2:
            return math.nan
        (s0, t0), (s1, t1) = self._recent[0], self._recent[-1]
        return (s1 - s0) / (t1 - t0) if t1 > t0 else math.nan

    @property
    def rtf(self) -> float:
        """The real-time factor of the session so far (pauses between episodes left out)."""
        return self.sim_time / self.wall_time if self.wall_time > 0 else math.nan

    def keeping_up(self) -> bool:
        return not self.realtime or not self.recent_rtf < 0.97


class RenderSchedule:
    """Which pilot steps render the scene: every ``k``-th, with k chosen from the measured cost of
    a render and of a step without one, so that both fit in real time (``budget`` of each step's
    wall time); between ``k_min`` and ``k_max``. Without real time, every ``k_min``-th."""

    def __init__(
        self, dt: float, realtime: bool = True, k_min: int = 2, k_max: int = 50, budget: float = 0.85
    ) -> None:
        self.dt, self.realtime = dt, realtime
        self.k_min, self.k_max, self.budget = k_min, k_max, budget
        self.k = k_min
        self.render_s: float | None = None  # EMA of a render's cost, s
        self.step_s: float | None = None  # EMA of a step's cost without rendering, s
        self._since = 0

    def due(self) -> bool:
        self._since += 1
        if self._since >= self.k:
            self._since = 0
            return True
        return False

    def measured(self, seconds: float, rendered: bool) -> None:
        """A step's cost in wall time (without its sleep), s."""
        if rendered:
            self.render_s = seconds if self.render_s is None else 0.8 * self.render_s + 0.2 * seconds
        else:
            self.step_s = seconds if self.step_s is None else 0.95 * self.step_s + 0.05 * seconds
        if self.realtime and self.render_s is not None and self.step_s is not None:
            spare = self.budget * self.dt - self.step_s  # per step, for rendering
            extra = self.render_s - self.step_s
            k = self.k_max if spare <= 0 else math.ceil(extra / spare)
            self.k = min(max(k, self.k_min), self.k_max)
