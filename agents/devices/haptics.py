"""The haptic command to a person's device: the force they are pushed with, as a rumble."""

from __future__ import annotations

MAX_JUMP = 100.0  # N per pilot step: the real lab's teleoperation code refuses a larger jump


class HapticGuard:
    """Refuses a haptic command that jumps by more than ``max_jump`` (N) in one tick: the command
    sent is clipped to the last one +/- ``max_jump`` and the refusal counted. The person's
    simulated body is still pushed by the env's force; only the device is spared the jolt."""

    def __init__(self, F_max: float, max_jump: float = MAX_JUMP) -> None:
        if not F_max > 0 or not max_jump > 0:
            raise ValueError(f"F_max and max_jump must be > 0 N, got {F_max} and {max_jump}")
        self.F_max, self.max_jump = float(F_max), float(max_jump)
        self.reset()

    def reset(self) -> None:
        self.F_cmd: float | None = None  # N, the last command sent (None: none yet)
        self.refused = 0  # commands clipped since the reset
        self.refused_now = False

    def command(self, F: float) -> float:
        """The force (N) to render for a requested force F (N)."""
        last = self.F_cmd if self.F_cmd is not None else F
        self.refused_now = abs(F - last) > self.max_jump
        if self.refused_now:
            self.refused += 1
            F = last + (self.max_jump if last < F else -self.max_jump)
        self.F_cmd = float(F)
        return self.F_cmd

    def strength(self) -> float:
        """The rumble strength in [0, 1]: |F_cmd| / F_max."""
        return 0.0 if self.F_cmd is None else min(1.0, abs(self.F_cmd) / self.F_max)
