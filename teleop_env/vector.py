"""Many environments at once: N copies of :class:`~teleop_env.env.TeleopEnv` whose 1 kHz loops run
together in compiled code, spread over the cores with the GIL released (``loop.pilot_steps``).

``gymnasium.make_vec(ID, num_envs=N)`` builds a :class:`TeleopVectorEnv` (every ID registers it as
its vector entry point). A pilot step of the batch is: every sub-environment's action checked and
made its HMI command (Python, per environment); the N physics loops in one compiled call, across
threads; then every sub-environment's sensing, task and reward (Python), with observations,
rewards and ``info`` gathered into arrays with numpy. A sub-environment is exactly the single
environment: the same code, on its own model and data, so with the same seed it gives the same
numbers bit for bit. ``vectorization_mode="sync"`` or ``"async"`` still builds Gymnasium's own
vector environments of the same IDs.
"""

from __future__ import annotations

import functools
import operator
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space
from numba.typed import List

from teleop_env.env import TeleopEnv
from teleop_env.loop import MJ_STEP, pilot_step, pilot_steps

_SCALAR_TYPES = (float, int, bool, np.float64, np.int64, np.bool_)  # the array takes the type


class TeleopVectorEnv(gym.vector.VectorEnv):
    """``num_envs`` environments of one task and mapping, stepped as a batch.

    ``autoreset_mode`` is Gymnasium's (``NEXT_STEP`` by default, ``SAME_STEP`` or ``DISABLED``), with
    its meaning and its ``info`` layout: each key an array over the environments, with its mask
    ``_key``. ``reset(seed=s)`` seeds environment i with s + i. Every other keyword goes to each
    :class:`TeleopEnv` (parameters, ``payload_mass``, ``render_mode``, ...). ``envs`` are the
    sub-environments, readable like single ones (``envs[i].episode_metrics()``).
    """

    metadata: dict[str, Any] = {**TeleopEnv.metadata, "autoreset_mode": AutoresetMode.NEXT_STEP}  # noqa: RUF012

    def __init__(
        self,
        task: str = "Carry",
        mapping: str = "DCM",
        num_envs: int = 1,
        *,
        autoreset_mode: str | AutoresetMode = AutoresetMode.NEXT_STEP,
        **kwargs: Any,
    ) -> None:
        if isinstance(num_envs, bool) or not isinstance(num_envs, int) or num_envs < 1:
            raise ValueError(f"num_envs must be a positive integer, got {num_envs!r}")
        try:
            self.autoreset_mode = AutoresetMode(autoreset_mode)
        except ValueError:
            modes = [m.value for m in AutoresetMode]
            raise ValueError(f"autoreset_mode must be one of {modes}, got {autoreset_mode!r}") from None
        self.envs = [TeleopEnv(task, mapping, **kwargs) for _ in range(num_envs)]
        first = self.envs[0]
        self.num_envs = num_envs
        self.metadata = {**first.metadata, "autoreset_mode": self.autoreset_mode}
        self.render_mode = first.render_mode
        self.single_observation_space = first.observation_space
        self.single_action_space = first.action_space
        self.observation_space = batch_space(first.observation_space, num_envs)
        self.action_space = batch_space(first.action_space, num_envs)
        self.n_substeps = first.n_substeps
        self._models = np.array([e.model._address for e in self.envs], dtype=np.int64)
        self._datas = np.array([e.data._address for e in self.envs], dtype=np.int64)
        self._warnings = List([e.data.warning.number for e in self.envs])
        self._parts: List | None = None  # the loops' arrays, one entry per environment
        # The batch's latest values, one row per environment, written by every step and reset (read
        # them; step() and reset() return copies): what the SB3 adapter and fly_batch step on.
        space = first.observation_space
        self.observations = np.zeros((num_envs, *space.shape), dtype=space.dtype)
        self.rewards = np.zeros(num_envs)
        self.terminated = np.zeros(num_envs, dtype=np.bool_)
        self.truncated = np.zeros(num_envs, dtype=np.bool_)
        self._needs_reset = np.zeros(num_envs, dtype=np.bool_)
        self._started = False  # reset() called
        self._everyone = np.arange(num_envs)

    # --- Gymnasium's vector API --------------------------------------------------------------
    def reset(self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed if isinstance(seed, int) else None)
        seeds = self._seeds(seed)
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if mask is None:
            mask = np.ones(self.num_envs, dtype=np.bool_)
        elif not (isinstance(mask, np.ndarray) and mask.dtype == np.bool_ and mask.shape == (self.num_envs,)):
            raise ValueError(
                f"options['reset_mask'] must be a bool array of shape ({self.num_envs},), got {mask!r}"
            )
        elif not mask.any():
            raise ValueError("options['reset_mask'] resets no environment: give at least one True")
        infos = [
            (i, self._reset_one(i, seed=seeds[i], options=options or None)[1]) for i in np.flatnonzero(mask)
        ]
        self.terminated[mask] = self.truncated[mask] = False
        self._started = self._started or bool(mask.all())
        return self.observations.copy(), self._gather(infos)

    def step(self, actions):
        actions = self.check_actions(actions)
        mode = self.autoreset_mode
        resets = np.flatnonzero(self._needs_reset) if mode == AutoresetMode.NEXT_STEP else []
        if not self._started:
            raise gym.error.ResetNeeded("step() before reset(): call reset() first")
        if mode == AutoresetMode.DISABLED and self._needs_reset.any():
            which = np.flatnonzero(self._needs_reset).tolist()
            raise gym.error.ResetNeeded(
                f"environments {which} have finished their episodes: reset them "
                "(options={'reset_mask': ...}) before stepping (autoreset_mode DISABLED)"
            )
        stepping = self._everyone if len(resets) == 0 else np.flatnonzero(~self._needs_reset)
        infos = {}
        for i in resets:  # NEXT_STEP: this step resets the finished ones instead of stepping them
            _, infos[i] = self._reset_one(i)
            self.rewards[i], self.terminated[i], self.truncated[i] = 0.0, False, False
        infos.update(self.step_envs(actions, stepping))
        done = self.terminated | self.truncated
        finals: dict[str, Any] = {}
        if mode == AutoresetMode.SAME_STEP and done.any():  # reset now; the ends go in final_*
            final_obs, final_infos = np.full(self.num_envs, None, dtype=object), []
            for i in np.flatnonzero(done):
                final_obs[i] = self.observations[i].copy()
                final_infos.append((i, infos[i]))
                _, infos[i] = self._reset_one(i)
            finals = {"final_obs": final_obs, "_final_obs": done.copy(),
                      "final_info": self._gather(final_infos), "_final_info": done.copy()}  # fmt: skip
        else:
            self._needs_reset = done.copy()
        info = {**finals, **self._gather(sorted(infos.items()))}
        ends = self.terminated.copy(), self.truncated.copy()
        return self.observations.copy(), self.rewards.copy(), *ends, info

    def render(self) -> tuple | None:
        """Each sub-environment's frame (``render_mode="rgb_array"``), as a tuple."""
        return tuple(e.render() for e in self.envs) if self.render_mode else None

    def close_extras(self, **kwargs: Any) -> None:
        for e in self.envs:
            e.close()

    # --- the batch ---------------------------------------------------------------------------
    def step_envs(self, actions: np.ndarray, which: np.ndarray) -> list[tuple[int, dict[str, Any]]]:
        """Step the environments ``which`` (indices) with their rows of ``actions``, their physics
        in one compiled call: writes their observations, rewards and end flags into the batch's
        arrays and returns their ``(index, info)``. No autoreset: the layer that the Gymnasium
        and stable-baselines3 vector APIs each put on it."""
        envs = self.envs
        if len(which) == 0:
            return []
        clipped = [envs[i]._begin_step(actions[i]) for i in which]
        parts = self._loop_parts()
        if len(which) == 1:  # no threads to start for one
            i = which[0]
            pilot_step(MJ_STEP, self._models[i], self._datas[i], self._warnings[i], self.n_substeps, parts[i])
        else:
            stepping = np.zeros(self.num_envs, dtype=np.bool_)
            stepping[which] = True
            pilot_steps(MJ_STEP, self._models, self._datas, self._warnings, self.n_substeps, parts, stepping)
        infos = []
        for i, c in zip(which, clipped, strict=True):
            obs, reward, terminated, truncated, info = envs[i]._end_step(c)
            self.observations[i], self.rewards[i] = obs, reward
            self.terminated[i], self.truncated[i] = terminated, truncated
            infos.append((i, info))
        return infos

    def reset_env(self, i: int, seed: int | None = None, options: dict[str, Any] | None = None):
        """Reset sub-environment ``i`` alone; returns its observation and info."""
        obs, info = self._reset_one(i, seed, options)
        self.terminated[i] = self.truncated[i] = False
        return obs, info

    # --- helpers -------------------------------------------------------------------------------
    def _reset_one(self, i: int, seed: int | None = None, options: dict[str, Any] | None = None):
        env = self.envs[i]
        obs, info = env.reset(seed=seed, options=options)
        self.observations[i] = obs
        self._needs_reset[i] = False
        if self._parts is not None:  # the reset built new records: the loop must step those
            self._parts[i] = env.loop_parts()
        return obs, info

    def _loop_parts(self) -> List:
        if self._parts is None:
            self._parts = List([e.loop_parts() for e in self.envs])
        return self._parts

    def _seeds(self, seed: int | list[int | None] | None) -> list[int | None]:
        if seed is None:
            return [None] * self.num_envs
        if isinstance(seed, int) and not isinstance(seed, bool):
            return [seed + i for i in range(self.num_envs)]
        seeds = list(seed)
        if len(seeds) != self.num_envs:
            raise ValueError(f"a list of seeds needs one per environment ({self.num_envs}), got {len(seeds)}")
        return seeds

    def check_actions(self, actions) -> np.ndarray:
        """The batch of actions as float64, ValueError naming its shape if it is not the batch's."""
        a = np.asarray(actions, dtype=np.float64)
        if a.shape != self.action_space.shape:
            raise ValueError(f"actions must have shape {self.action_space.shape}, got {np.shape(actions)}")
        return a

    def _gather(self, infos: list[tuple[int, dict[str, Any]]]) -> dict[str, Any]:
        """The infos of some environments in Gymnasium's vector layout: what ``_add_info`` makes of
        them one by one, but with the scalar keys that every environment has gathered per type
        into one array (each key a row of it), and one read-only mask shared by those keys."""
        out: dict[str, Any] = {}
        if not infos:
            return out
        n, index = self.num_envs, [i for i, _ in infos]
        every = len(index) == n  # then in order: no fancy indexing (it costs more than the rest)
        mask = np.ones(n, dtype=np.bool_) if every else np.isin(np.arange(n), index)
        mask.flags.writeable = False
        scalars, dicts = _layout(infos[0][1])
        for kind, keys, masks, get in scalars:
            try:
                rows = [get(info) for _, info in infos]
            except KeyError:
                continue  # a key not in every environment's info: the general case below
            if any(set(map(type, row)) != {kind} for row in rows):
                continue
            given = np.array(rows, dtype=kind).T
            if every:
                table = np.ascontiguousarray(given)
            else:
                table = np.zeros((len(keys), n), dtype=kind)
                table[:, index] = given
            out.update(zip(keys, table, strict=True))
            out.update(dict.fromkeys(masks, mask))
        for key in dicts:
            values = [info.get(key) for _, info in infos]
            if all(type(v) is dict for v in values):
                out[key], out[f"_{key}"] = self._gather(list(zip(index, values, strict=True))), mask
        rest: dict[str, Any] = {}
        for i, info in infos:
            left = info.keys() - out.keys()
            if left:
                self._add_info(rest, {k: info[k] for k in left}, i)
        out.update(rest)
        return out


@functools.lru_cache(maxsize=64)
def _layout_of(keys: tuple[str, ...], kinds: tuple[type, ...]):
    by_kind: dict[type, list[str]] = {}
    for key, kind in zip(keys, kinds, strict=True):
        if kind in _SCALAR_TYPES:
            by_kind.setdefault(kind, []).append(key)
    scalars = tuple(
        (kind, tuple(ks), tuple(f"_{k}" for k in ks), _getter(ks)) for kind, ks in by_kind.items()
    )
    return scalars, tuple(k for k, kind in zip(keys, kinds, strict=True) if kind is dict)


def _getter(keys: list[str]):
    get = operator.itemgetter(*keys)
    return get if len(keys) > 1 else lambda info: (get(info),)


def _layout(info: dict[str, Any]):
    """An info's scalar keys grouped by type, each group with a fast getter, and its dict keys."""
    return _layout_of(tuple(info), tuple(map(type, info.values())))
