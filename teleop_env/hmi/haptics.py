"""The haptic channel: the mapping's force law times K_fb, saturated at F_max, delayed by the
latency (model.md §2). One sample per 1 ms; the delay line is a fixed ring buffer."""

from __future__ import annotations

from teleop_env.params import HMIParams


class HapticChannel:
    """F_HMI(t) = sat(K_fb F_fb(t - latency), F_max)."""

    def __init__(self, params: HMIParams, dt: float) -> None:
        self.K_fb, self.F_max = params.K_fb, params.F_max
        self.n = max(1, round(params.latency / dt) + 1)
        self.reset()

    def reset(self, F_fb: float = 0.0) -> float:
        """Fill the delay line with a steady force law ``F_fb``; returns the force felt (N)."""
        F = min(max(self.K_fb * F_fb, -self.F_max), self.F_max)
        self.buffer = [F] * self.n
        self.i = 0
        self.saturated = abs(self.K_fb * F_fb) >= self.F_max
        return F

    def push(self, F_fb: float) -> float:
        """Send the force law's value now; returns the force the pilot feels now (N)."""
        F = self.K_fb * F_fb
        lim = self.F_max
        self.saturated = abs(F) >= lim
        F = min(max(F, -lim), lim)
        self.buffer[self.i] = F
        self.i = (self.i + 1) % self.n
        return self.buffer[self.i]  # the oldest sample: latency ago
