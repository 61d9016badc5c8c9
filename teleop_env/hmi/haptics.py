"""The haptic channel: the mapping's force law times K_fb, saturated at F_max, delayed by the
latency (docs/model.md §2). One sample per 1 ms; the delay line is a fixed ring buffer."""

from __future__ import annotations

import numpy as np

from teleop_env.params import HMIParams
from teleop_env.records import Record, jit


class HapticChannel(Record):
    """F_HMI(t) = sat(K_fb F_fb(t - latency), F_max). ``buffer`` is the delay line (N)."""

    K_fb: float  # -, haptic gain
    F_max: float  # N, saturation
    i: int = 0  # the delay line's newest sample
    saturated: bool = False  # K_fb F_fb reached F_max in the last step

    def __init__(self, params: HMIParams, dt: float) -> None:
        super().__init__(K_fb=params.K_fb, F_max=params.F_max)
        self.buffer = np.zeros(max(1, round(params.latency / dt) + 1))
        self.reset()

    def reset(self, F_fb: float = 0.0) -> float:
        """Fill the delay line with a steady force law ``F_fb``; returns the force felt (N)."""
        F = min(max(self.K_fb * F_fb, -self.F_max), self.F_max)
        self.buffer[:] = F
        self.i = 0
        self.saturated = abs(self.K_fb * F_fb) >= self.F_max
        return F

    def push(self, F_fb: float) -> float:
        """Send the force law's value now; returns the force the pilot feels now (N)."""
        return push_force(self.array, self.buffer, F_fb)


@jit
def push_force(channel, buffer, F_fb: float) -> float:
    """:meth:`HapticChannel.push` on its ``array`` and ``buffer``."""
    ch = channel[0]
    F = ch.K_fb * F_fb
    lim = ch.F_max
    ch.saturated = abs(F) >= lim
    buffer[ch.i] = min(max(F, -lim), lim)
    ch.i = (ch.i + 1) % buffer.size
    return buffer[ch.i]  # the oldest sample: latency ago
