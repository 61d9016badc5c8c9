"""The jobs the console apps run in worker processes or as Ray tasks: an episode of a pilot given
by its spec (``agents.factory``). They live here, not in ``teleop_env``, which never imports the
pilots: evaluation and recording take pilot objects."""

from __future__ import annotations

import gymnasium as gym

from agents.factory import make_pilot
from teleop_env.evaluation import Episode, rollout
from teleop_env.recording import VIDEO_SIZE, EpisodeLogger, RecordedEpisode


def run_episode(env_id: str, pilot_spec: str, seed: int, env_kwargs: dict | None = None,
                trace: bool = False, video: str | None = None) -> Episode:  # fmt: skip
    """One episode of the pilot ``pilot_spec`` on ``env_id``, reset with ``seed``; with ``video``
    (an .mp4 path), its tracking-camera video with the haptic force and lean drawn on it."""
    import teleop_env  # noqa: F401  (registers the IDs in a fresh worker process)

    env = gym.make(env_id, **(env_kwargs or {}))
    try:
        if video is not None:
            from teleop_env.apps.hud import FrameGauges
            from teleop_env.video import EpisodeVideo

            u = env.unwrapped
            env = EpisodeVideo(env, video, overlay=FrameGauges(u.hmi_params.F_max, u.pilot_params.lean_limit))
        pilot, _ = make_pilot(pilot_spec, env, seed)
        return rollout(env, pilot, seed, label=pilot_spec, trace=trace)
    finally:
        env.close()


def collect_episode(env_id: str, env_kwargs: dict, pilot_spec: str, seed: int, video: tuple[str, ...] = (),
                    video_size: tuple[int, int] = VIDEO_SIZE,
                    video_quality: str = "full") -> RecordedEpisode:  # fmt: skip
    """One episode of a pilot, as dataset frames: the job ``teleop-record`` runs in its workers."""
    import teleop_env  # noqa: F401

    env = gym.make(env_id, **env_kwargs)
    logger = EpisodeLogger(env, video=video, video_size=video_size, video_quality=video_quality)
    try:
        pilot, logger.pilot_info = make_pilot(pilot_spec, logger, seed)
        obs, _ = logger.reset(seed=seed)
        while logger.last is None:
            obs = logger.step(pilot.act(obs))[0]
            if logger.last is None and getattr(pilot, "episode_over", False):  # a replay played out
                logger.end_episode(getattr(pilot, "meta", {}).get("ended", "pilot"))
        return logger.last
    finally:
        logger.close()
