"""The pilot's side of the loop: their body in the HMI, the haptic channel that pushes it and the
compensation trigger."""

from teleop_env.hmi.body import HMICommand, PilotBody
from teleop_env.hmi.haptics import HapticChannel
from teleop_env.hmi.triggers import CompensationTrigger

__all__ = ["CompensationTrigger", "HMICommand", "HapticChannel", "PilotBody"]
