"""The console scripts. Importing any of them keeps the encoders' chatter out of their progress output."""

from teleop_env import quiet

quiet.quiet_encoders()
