"""The pilot's side of the loop: their body in the HMI and the haptic channel that pushes it."""

from teleop_env.hmi.body import HMICommand, PilotBody
from teleop_env.hmi.haptics import HapticChannel

__all__ = ["HMICommand", "HapticChannel", "PilotBody"]
