"""stable-baselines3 on the batched environment: its ``VecEnv`` API over a
:class:`~teleop_env.vector.TeleopVectorEnv`, in the training process, the physics of every
environment in one compiled call across the cores (no worker processes to pass steps to).

It does what SB3's ``DummyVecEnv``/``SubprocVecEnv`` do with single environments (an episode that
ends is reset at once, its last observation in ``info["terminal_observation"]`` and
``info["TimeLimit.truncated"]`` set; seeds and options reach the next reset) and applies the
pilot's action transform (:class:`~agents.pilot_actions.PilotActions`) per environment, as
``PilotActionWrapper`` does for a single one: the same numbers as those, faster.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np
from stable_baselines3.common.vec_env import VecEnv

from agents.pilot_actions import PilotActions
from teleop_env.vector import TeleopVectorEnv


class TeleopSB3VecEnv(VecEnv):
    """``n_envs`` environments of ``env_id`` (with ``env_kwargs``) for stable-baselines3, acting
    through the pilot actions of ``actions_config`` (a training config's ``"pilot_actions"``)."""

    def __init__(self, env_id: str, n_envs: int, env_kwargs: dict[str, Any] | None = None,
                 actions_config: dict[str, Any] | None = None) -> None:  # fmt: skip
        import teleop_env  # noqa: F401  (registers the IDs)

        spec = gym.spec(env_id)
        if spec.vector_entry_point != "teleop_env.vector:TeleopVectorEnv":
            raise ValueError(f"{env_id} is not an environment of teleop_env")
        kwargs = {**spec.kwargs, **(env_kwargs or {})}
        self.batch = TeleopVectorEnv(num_envs=n_envs, autoreset_mode="Disabled", **kwargs)
        self.pilot_actions = [PilotActions.from_config(e, actions_config) for e in self.batch.envs]
        first = self.pilot_actions[0]
        action_space = first.space if first else self.batch.single_action_space
        super().__init__(n_envs, self.batch.single_observation_space, action_space)
        self._actions: np.ndarray | None = None

    @property
    def envs(self) -> list[gym.Env]:
        return self.batch.envs

    def reset(self) -> np.ndarray:
        for i in range(self.num_envs):
            self._reset(i, self._seeds[i], self._options[i] or None)
        self._reset_seeds()
        self._reset_options()
        return self.batch.observations.copy()

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self):
        if self._actions is None:
            raise RuntimeError("step_wait() without step_async()")
        batch, actions, self._actions = self.batch, self._actions, None
        if self.pilot_actions[0] is not None:
            obs = batch.observations
            actions = np.stack([pa(a, obs[i]) for i, (pa, a) in enumerate(zip(self.pilot_actions, actions,
                                                                                 strict=True))])  # fmt: skip
        infos = [info for _, info in batch.step_envs(batch.check_actions(actions), np.arange(self.num_envs))]
        rewards = batch.rewards.copy()
        dones = batch.terminated | batch.truncated
        for i in np.flatnonzero(dones):
            infos[i]["TimeLimit.truncated"] = bool(batch.truncated[i] and not batch.terminated[i])
            infos[i]["terminal_observation"] = batch.observations[i].copy()
            self._reset(i)
        for i in np.flatnonzero(~dones):
            infos[i]["TimeLimit.truncated"] = False
        return batch.observations.copy(), rewards, dones, infos

    def _reset(self, i: int, seed: int | None = None, options: dict[str, Any] | None = None) -> None:
        _, self.reset_infos[i] = self.batch.reset_env(i, seed, options)
        if self.pilot_actions[i] is not None:
            self.pilot_actions[i].reset()

    def close(self) -> None:
        self.batch.close()

    def get_images(self) -> Sequence[np.ndarray | None]:
        return [e.render() for e in self.envs]

    def get_attr(self, attr_name: str, indices=None) -> list[Any]:
        return [getattr(self.envs[i], attr_name) for i in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices=None) -> None:
        for i in self._get_indices(indices):
            setattr(self.envs[i], attr_name, value)

    def env_method(self, method_name: str, *method_args, indices=None, **method_kwargs) -> list[Any]:
        methods = [getattr(self.envs[i], method_name) for i in self._get_indices(indices)]
        return [method(*method_args, **method_kwargs) for method in methods]

    def env_is_wrapped(self, wrapper_class: type[gym.Wrapper], indices=None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]  # the environments are bare
