"""The compensation trigger of the HMI (the left trigger): payload compensation on while pulled.

With ``auto`` (the environment's ``auto_trigger``) it is pulled for the pilot: latched on at a
grasp and off when the grip opens, as a pilot who presses it with every lift would; the pilot's
own trigger still switches it on.
"""

from __future__ import annotations


class CompensationTrigger:
    """``update`` once per pilot step; ``on`` says whether compensation is requested."""

    def __init__(self, auto: bool) -> None:
        self.auto = bool(auto)
        self.reset(False)

    def reset(self, on: bool) -> None:
        self.on = self._latched = bool(on)

    def update(self, grasped: bool, grip: float, pulled: bool) -> bool:
        """The request after a step in which the object was (not) ``grasped``, the pilot's grip
        command was ``grip`` (0..1) and their trigger ``pulled``."""
        if self.auto:
            if grasped:
                self._latched = True
            if grip < 0.5:
                self._latched = False
            self.on = self._latched or pulled
        else:
            self.on = pulled
        return self.on
