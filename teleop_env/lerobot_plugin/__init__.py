"""The teleop environments in LeRobot's own tools (``lerobot-eval``, ``lerobot-train``).

Load this module with ``--env.discover_packages_path=teleop_env.lerobot_plugin`` and pick an ID with
``--env.type=teleop --env.task=<Task>-<Mapping>-v0``. It registers ``teleop_lerobot/<ID>``: the
same environments with the dict observation LeRobot expects (``agent_pos`` -> observation.state,
``environment_state`` -> observation.environment_state, the features of our datasets),
``is_success`` in ``info``, and ``render()`` frames of the tracking camera, from which
``lerobot-eval`` writes its videos (``--env.width``, ``--env.height``, ``--env.camera``;
``--env.render_mode=null`` renders nothing, and then ``lerobot-eval`` must be given
``--eval.recording=true`` or it fails writing its videos).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import gymnasium as gym
import numpy as np
from lerobot.configs import FeatureType, PolicyFeature
from lerobot.envs.configs import EnvConfig
from lerobot.utils.constants import ACTION, OBS_ENV_STATE, OBS_STATE

import teleop_env
from teleop_env.params import HMIParams
from teleop_env.recording import task_text
from teleop_env.spaces import ACTION_SIZE, ENVIRONMENT_STATE_FIELDS, OBSERVATION_SIZE

NAMESPACE = "teleop_lerobot"


class LeRobotObservation(gym.ObservationWrapper):
    """Dict observation: ``agent_pos`` (the pilot's observation), ``environment_state`` (object
    pose and target vector, as in our datasets)."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        # What LeRobot hands a language-conditioned policy: the ``task`` of our datasets.
        self.task_description = task_text(env)
        n = env.observation_space.shape[0]
        self.observation_space = gym.spaces.Dict(
            {
                "agent_pos": gym.spaces.Box(-np.inf, np.inf, (n,), np.float32),
                "environment_state": gym.spaces.Box(
                    -np.inf, np.inf, (len(ENVIRONMENT_STATE_FIELDS),), np.float32
                ),
            }
        )

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        # LeRobot's rollout passes its own bookkeeping options; the task takes only its own.
        ours = {k: v for k, v in (options or {}).items() if not k.startswith("lerobot_")}
        return super().reset(seed=seed, options=ours or None)

    def observation(self, observation: np.ndarray) -> dict[str, np.ndarray]:
        return {
            "agent_pos": np.asarray(observation, dtype=np.float32),
            "environment_state": self.env.unwrapped.environment_state(),
        }


def make(env_id: str, **kwargs) -> gym.Env:
    """The environment with a dict observation, and a TimeLimit of its duration in pilot steps
    (LeRobot's rollout reads ``_max_episode_steps``)."""
    env = gym.make(env_id, **kwargs).unwrapped
    wrapped = LeRobotObservation(env)
    return gym.wrappers.TimeLimit(wrapped, env.max_episode_steps) if env.max_episode_steps else wrapped


for _id in teleop_env.ENV_IDS:
    _name = _id.split("/", 1)[1]
    if f"{NAMESPACE}/{_name}" not in gym.registry:
        gym.register(
            id=f"{NAMESPACE}/{_name}",
            entry_point="teleop_env.lerobot_plugin:make",
            kwargs={"env_id": _id},
        )


@EnvConfig.register_subclass("teleop")
@dataclass
class TeleopEnvConfig(EnvConfig):
    """``--env.type=teleop --env.task=Carry-DCM-v0``."""

    task: str | None = "Carry-DCM-v0"
    fps: int = round(HMIParams().pilot_rate)
    episode_length: int | None = None  # pilot steps; None: the registration's limit
    # lerobot-eval renders every step of up to 10 episodes for its videos; software rendering
    # (MUJOCO_GL=egl without a GPU) costs 60-120 ms a frame, barely less at smaller sizes.
    render_mode: str | None = "rgb_array"
    width: int = 320
    height: int = 240
    camera: str = "tracking"
    features: dict[str, PolicyFeature] = field(
        default_factory=lambda: {
            ACTION: PolicyFeature(type=FeatureType.ACTION, shape=(ACTION_SIZE,)),
            "agent_pos": PolicyFeature(type=FeatureType.STATE, shape=(OBSERVATION_SIZE,)),
            "environment_state": PolicyFeature(type=FeatureType.ENV, shape=(len(ENVIRONMENT_STATE_FIELDS),)),
        }
    )
    features_map: dict[str, str] = field(
        default_factory=lambda: {
            ACTION: ACTION,
            "agent_pos": OBS_STATE,
            "environment_state": OBS_ENV_STATE,
        }
    )

    @property
    def package_name(self) -> str:
        return "teleop_env.lerobot_plugin"

    @property
    def gym_id(self) -> str:
        return f"{NAMESPACE}/{self.task}"

    @property
    def gym_kwargs(self) -> dict:
        view = {"render_mode": self.render_mode, "camera": self.camera, "width": self.width,
                "height": self.height}  # fmt: skip
        return view if self.episode_length is None else {**view, "max_episode_steps": self.episode_length}
