"""Record teleop sessions as LeRobot v3 datasets, through LeRobot's own ``LeRobotDataset``.

:class:`TeleopRecorder` wraps any ``teleop/*`` environment. Every step becomes one frame at the
pilot rate: what the pilot saw (``observation.state``) and did (``action``), where the object and
target are, the robot's state, the haptic force, the robot command the mapping produced, the
reward, and the full MuJoCo state for exact replay. A pilot may add features of its own (a
person's device inputs): pass it as ``frame_source``. Each saved episode also gets a line in
``meta/teleop_episodes.jsonl`` (env ID and keyword arguments, seed, pilot, how it ended, metrics,
versions). Each episode is committed to disk as it ends (:mod:`teleop_env.durability`), so a
recorder that dies loses at most the episode it was in; ``close()`` (or leaving the ``with`` block)
releases the dataset's lock: call it in a ``finally``.
"""

from __future__ import annotations

import contextlib
import json
import shutil
import signal
import subprocess
import threading
from collections.abc import Iterator
from dataclasses import dataclass
from importlib.metadata import version
from pathlib import Path
from typing import Any, Protocol

import gymnasium as gym
import mujoco
import numpy as np

from teleop_env import durability
from teleop_env.durability import SIDECAR
from teleop_env.rendering import CAMERAS, QUALITIES, make_renderer
from teleop_env.robot.controller import JOINTS, RobotCommand
from teleop_env.spaces import ENVIRONMENT_STATE_FIELDS, names

LEROBOT_FEATURES = ("timestamp", "frame_index", "episode_index", "index", "task_index")
"""Features LeRobot adds to every dataset itself."""
ROBOT_BODY = ("theta_R", "theta_R_dot", "x_R", "x_R_dot", "h_R")
COMMAND = RobotCommand.dtype.names
"""The retargeted reference the mapping sends to the controller (``RobotCommand``), in order."""
VIDEO_SIZE = (96, 128)
"""The cameras' frame size (height, width) unless told otherwise: small, as rendering is slow."""


def _feature(names: tuple[str, ...] | list[str], dtype: str = "float32") -> dict[str, Any]:
    return {"dtype": dtype, "shape": (len(names),), "names": list(names)}


class FrameSource(Protocol):
    """Something that adds its own values to every frame (a pilot recording its device inputs)."""

    def frame_features(self) -> dict[str, dict[str, Any]]:
        """LeRobot feature declarations (dtype, shape, names) of the values it adds."""
        ...

    def frame_values(self) -> dict[str, np.ndarray]:
        """Its values for the frame being logged (the step whose action it just gave)."""
        ...


def features(env: gym.Env, video: tuple[str, ...] = (), video_size: tuple[int, int] = VIDEO_SIZE,
             extra: dict[str, dict[str, Any]] | None = None) -> dict:  # fmt: skip
    """The dataset's features for an environment, declared once from its field names, with the
    ``extra`` features of a frame source."""
    u = env.unwrapped
    n_state = mujoco.mj_stateSize(u.model, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    feats = {
        "observation.state": _feature(u.observation_names),
        "action": _feature(u.action_names),
        "observation.environment_state": _feature(names(ENVIRONMENT_STATE_FIELDS)),
        "observation.robot_joints": _feature([f"{j}_pos" for j in JOINTS] + [f"{j}_vel" for j in JOINTS]),
        "observation.robot_body": _feature(ROBOT_BODY),
        "observation.F_hmi": _feature(("F_hmi",)),
        "robot_command": _feature(COMMAND),
        "mujoco_state": {"dtype": "float64", "shape": (n_state,), "names": None},
        "next.reward": {"dtype": "float32", "shape": (1,), "names": None},
        "next.done": {"dtype": "bool", "shape": (1,), "names": None},
        "next.success": {"dtype": "bool", "shape": (1,), "names": None},
    }
    if video:
        check_video_size(video_size, u.model)
    for cam in video:
        if cam not in CAMERAS:
            raise ValueError(f"video camera must be one of {CAMERAS}, got {cam!r}")
        feats[f"observation.images.{cam}"] = {
            "dtype": "video",
            "shape": (*video_size, 3),
            "names": ["height", "width", "channels"],
        }
    for name, feature in (extra or {}).items():
        if name in feats or name == "task":
            raise ValueError(f"extra frame feature {name!r} clashes with a recorded feature")
        feats[name] = feature
    return feats


OBSERVATION_FEATURES = ("observation.state", "observation.environment_state", "observation.robot_joints",
                        "observation.robot_body", "observation.F_hmi")  # fmt: skip
"""The ``observation.*`` features of a state-only dataset: what a policy trained on it may read."""


def observation_features(env: gym.Env, obs: np.ndarray) -> dict[str, np.ndarray]:
    """The :data:`OBSERVATION_FEATURES` of the frame whose observation is ``obs``, by their
    dataset names, from the environment as it is now: what a frame records, and what a LeRobot
    policy trained on the recording is given when it flies (:mod:`agents.lerobot_pilot`)."""
    u = env.unwrapped
    d, ctl = u.sim.data, u.sim.controller
    s = ctl.state
    joints = [*d.sensordata[ctl.adr_pos], *d.sensordata[ctl.adr_vel]]
    return {
        "observation.state": np.asarray(obs, dtype=np.float32),
        "observation.environment_state": u.environment_state(),
        "observation.robot_joints": np.array(joints, dtype=np.float32),
        "observation.robot_body": np.array([getattr(s, k) for k in ROBOT_BODY], dtype=np.float32),
        "observation.F_hmi": np.array([u.F_hmi], dtype=np.float32),
    }


def parse_video_size(text: str) -> tuple[int, int]:
    """``"HxW"`` (e.g. ``"96x128"``) as (height, width) pixels."""
    try:
        h, w = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise ValueError(f"video size must be HEIGHTxWIDTH in pixels, e.g. 96x128, got {text!r}") from None
    return h, w


def check_video_size(size: tuple[int, int], model: mujoco.MjModel) -> None:
    """A frame size the recorder can render and encode: even sides (the encoder's yuv420p halves
    them) within the model's offscreen buffer."""
    h, w = size
    top_h, top_w = model.vis.global_.offheight, model.vis.global_.offwidth
    if not (2 <= h <= top_h and 2 <= w <= top_w and h % 2 == 0 and w % 2 == 0):
        raise ValueError(f"video size must be even, from 2x2 to {top_h}x{top_w} pixels, got {h}x{w}")


def task_text(env: gym.Env) -> str:
    """The dataset's ``task`` string of an environment (LeRobot's language instruction)."""
    u = env.unwrapped
    return f"{u.task_name} with the {u.mapping_name} mapping"


def git_commit() -> str | None:
    try:
        out = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            capture_output=True,
            text=True,
            check=True,
            cwd=Path(__file__).parent,
        )
        return out.stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return None


def versions() -> dict[str, str]:
    import teleop_env

    return {
        "teleop_env": teleop_env.__version__,
        **{pkg: version(pkg) for pkg in ("mujoco", "gymnasium", "lerobot")},
    }


def dataset_is_finalized(root: Path) -> bool:
    """A LeRobot v3 dataset is complete once its episode index has been written by finalize()."""
    return any((root / "meta" / "episodes").glob("chunk-*/file-*.parquet"))


@dataclass
class RecordedEpisode:
    """One finished episode as dataset frames, with what its metadata line needs."""

    frames: list[dict[str, Any]]
    metrics: dict[str, float]
    seed: int | None
    options: dict | None
    pilot: dict[str, Any]
    ended: str = "terminated"  # or "truncated", or the reason given to EpisodeLogger.end_episode


class EpisodeLogger(gym.Wrapper):
    """Turns every step of a teleop environment into a dataset frame and, when an episode ends,
    passes it as a :class:`RecordedEpisode` to :meth:`on_episode` (and keeps it in ``last``).

    ``video`` names cameras to render (``"fpv"``, ``"tracking"``) at ``video_size`` (height,
    width) and ``video_quality`` (``"full"``, or ``"fast"``: no shadows, reflections or
    multisampling, several times cheaper without a GPU); ``pilot`` describes the pilot for the
    metadata (settable per episode);
    ``frame_source`` adds its :meth:`~FrameSource.frame_values` to every frame."""

    def __init__(self, env: gym.Env, *, video: tuple[str, ...] = (), video_size: tuple[int, int] = VIDEO_SIZE,
                 video_quality: str = "full", pilot: dict[str, Any] | None = None,
                 frame_source: FrameSource | None = None) -> None:  # fmt: skip
        super().__init__(env)
        u = env.unwrapped
        self.video = tuple(video)
        self.pilot_info = pilot or {}
        self.frame_source = frame_source
        self.task_text = task_text(env)
        extra = frame_source.frame_features() if frame_source is not None else None
        self._features = features(env, self.video, video_size, extra)
        self._video_size = video_size
        if video_quality not in QUALITIES:
            raise ValueError(f"video quality must be one of {QUALITIES}, got {video_quality!r}")
        self._video_quality = video_quality
        self._renderers: dict[str, mujoco.Renderer] = {}  # made at the first frame: a recorder that
        # only writes episodes collected elsewhere never renders
        self._state = np.empty(mujoco.mj_stateSize(u.model, mujoco.mjtState.mjSTATE_FULLPHYSICS))
        self._obs: np.ndarray | None = None
        self._frames: list[dict[str, Any]] = []
        self.last: RecordedEpisode | None = None

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        self._frames = []  # an episode left unfinished is dropped rather than saved in part
        obs, info = self.env.reset(seed=seed, options=options)
        self._obs, self._seed, self._options = obs, seed, options
        return obs, info

    def step(self, action):
        if self._obs is None:
            raise gym.error.ResetNeeded("call reset() before step()")
        frame = self._frame(self._obs, np.asarray(action, dtype=np.float32))
        obs, reward, terminated, truncated, info = self.env.step(action)
        done = bool(terminated or truncated)
        frame["next.reward"] = np.array([reward], dtype=np.float32)
        frame["next.done"] = np.array([done])
        frame["next.success"] = np.array([bool(info["is_success"])])
        self._frames.append(frame)
        self._obs = obs
        if done:
            metrics = info.get("episode_metrics") or self.env.unwrapped.episode_metrics()
            self._finish(metrics, "terminated" if terminated else "truncated")
        return obs, reward, terminated, truncated, info

    def end_episode(self, reason: str) -> RecordedEpisode | None:
        """End the episode at the last step taken, at the caller's word (``reason``, e.g. an
        emergency stop): its last frame is marked done and it is passed on like any other (None
        if no step was taken). Reset before stepping again."""
        if self._obs is None or not self._frames:
            return None
        self._frames[-1]["next.done"] = np.array([True])
        self._obs = None
        return self._finish(self.env.unwrapped.episode_metrics(), reason)

    def _finish(self, metrics: dict[str, float], ended: str) -> RecordedEpisode:
        self.last = RecordedEpisode(self._frames, metrics, self._seed, self._options, self.pilot_info, ended)
        self._frames = []
        self.on_episode(self.last)
        return self.last

    def on_episode(self, episode: RecordedEpisode) -> None:
        """Called with every finished episode."""

    def close(self) -> None:
        for r in self._renderers.values():
            r.close()
        self._renderers = {}
        self.env.close()

    def _frame(self, obs: np.ndarray, action: np.ndarray) -> dict[str, Any]:
        u = self.env.unwrapped
        sim = u.sim
        d, m = sim.data, sim.model
        mujoco.mj_getState(m, d, self._state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
        frame = {
            **observation_features(self.env, obs),
            "action": action,
            "robot_command": np.array(sim.command.array[0].tolist(), dtype=np.float32),
            "mujoco_state": self._state.copy(),
            "task": self.task_text,
        }
        if self.frame_source is not None:
            frame.update(self.frame_source.frame_values())
        for cam in self.video:
            if cam not in self._renderers:
                self._renderers[cam] = make_renderer(m, self._video_size, self._video_quality)
            renderer = self._renderers[cam]
            renderer.update_scene(d, camera=cam)
            frame[f"observation.images.{cam}"] = renderer.render()
        return frame


STOP_SIGNALS = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP)


def _raise_interrupt(signum: int, frame: object) -> None:
    raise KeyboardInterrupt


def stop_signals_interrupt() -> None:
    """Make SIGTERM and SIGHUP (what ``timeout``, ``docker stop``, systemd and Slurm send) stop the
    process as Ctrl-C does: by KeyboardInterrupt, so that the recorder's ``finally`` closes it."""
    for s in STOP_SIGNALS[1:]:
        if signal.getsignal(s) is not signal.SIG_IGN:  # nohup's ignored SIGHUP stays ignored
            signal.signal(s, _raise_interrupt)


@contextlib.contextmanager
def _interrupts_deferred() -> Iterator[None]:
    """Hold back the stop signals that raise KeyboardInterrupt (Ctrl-C, and SIGTERM and SIGHUP
    after :func:`stop_signals_interrupt`) until the block is done, then raise it."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    raising = {s: signal.getsignal(s) for s in STOP_SIGNALS}
    raising = {s: h for s, h in raising.items() if h in (signal.default_int_handler, _raise_interrupt)}
    caught: list[int] = []
    for s in raising:
        signal.signal(s, lambda signum, frame: caught.append(signum))
    try:
        yield
    finally:
        for s, h in raising.items():
            signal.signal(s, h)
    if caught:
        raise KeyboardInterrupt


class TeleopRecorder(EpisodeLogger):
    """Logs every step of every episode of a teleop environment to a LeRobot dataset.

    Every saved episode is committed to disk before the next one starts (:mod:`teleop_env.durability`):
    whatever ends the recorder, SIGKILL or a power loss included, the dataset keeps the episodes
    completed before it. The recorder holds the dataset's lock from construction to :meth:`close`;
    a second writer gets :class:`~teleop_env.durability.DatasetBusyError`, naming the holder.

    ``resume=True`` appends to the dataset at ``root`` (after bringing it back to its last commit,
    if a recorder died while writing it); ``force=True`` replaces it, if it is a dataset this
    project recorded; else ``root`` must not exist. ``only_success`` drops episodes that did not
    succeed. A seed already recorded in the dataset is refused. ``video``, ``video_size``,
    ``video_quality``, ``pilot`` and ``frame_source`` as for :class:`EpisodeLogger`;
    ``env_kwargs`` go to the per-episode metadata.
    :meth:`write` also saves episodes collected elsewhere (in workers, by
    ``teleop_env.apps.jobs.collect_episode``).
    """

    def __init__(
        self,
        env: gym.Env,
        root: str | Path,
        *,
        repo_id: str | None = None,
        resume: bool = False,
        force: bool = False,
        only_success: bool = False,
        video: tuple[str, ...] = (),
        video_size: tuple[int, int] = VIDEO_SIZE,
        video_quality: str = "full",
        pilot: dict[str, Any] | None = None,
        env_kwargs: dict[str, Any] | None = None,
        frame_source: FrameSource | None = None,
    ) -> None:
        super().__init__(env, video=video, video_size=video_size, video_quality=video_quality, pilot=pilot,
                         frame_source=frame_source)  # fmt: skip
        u = env.unwrapped
        self.root = Path(root)
        self.repo_id = repo_id or f"local/{self.root.name}"
        self.only_success = only_success
        self.env_kwargs = env_kwargs if env_kwargs is not None else jsonable(env_kwargs_of(env))
        self.env_id = env.spec.id if env.spec is not None else f"teleop/{u.task_name}-{u.mapping_name}-v0"
        self._fps = round(1.0 / u.dt)
        self._closed = False
        self.dataset = None  # LeRobot's writer, open from the first frame of an episode to its commit
        self._lock = durability.DatasetLock(self.root).acquire()
        try:
            self.recovered = self._open(resume, force)
        except BaseException:
            self._lock.release()
            raise
        self._episodes = durability.read_commit(self.root)["episodes"]
        self.seeds = recorded_seeds(self.root)

    def _open(self, resume: bool, force: bool) -> list[str]:
        """Make or check the dataset folder (holding the lock); returns what recovery undid."""
        if self.root.exists() and force:
            if not durability.is_project_dataset(self.root):
                raise ValueError(
                    f"--force replaces only a dataset this project recorded, and {self.root} is not "
                    f"one (no {SIDECAR}, no SATYRR meta/info.json): remove it yourself if you mean it"
                )
            shutil.rmtree(self.root)
        if not self.root.exists():
            self._create()
            return []
        if not resume:
            raise ValueError(f"dataset folder {self.root} already exists")
        if not durability.is_project_dataset(self.root):
            raise ValueError(f"cannot resume {self.root}: it is not a dataset this project recorded")
        record = durability.read_commit(self.root)
        if record is None and dataset_is_finalized(self.root):  # recorded before commits existed
            info = json.loads((self.root / "meta" / "info.json").read_text())
            durability.commit(self.root, info["total_episodes"], None)
        elif record is None or record["episodes"] == 0:  # died before its first episode was committed
            shutil.rmtree(self.root)
            self._create()
            return ["no episode had been committed: the dataset was made anew"]
        undone = durability.recover(self.root)  # first: info.json may be the half-written one
        self._check_features()
        return undone

    def _check_features(self) -> None:
        """A resumed dataset must hold the features this recorder writes (the same cameras and
        sizes, a person's device inputs or none): refused before any episode runs, not after."""
        stored = json.loads((self.root / "meta" / "info.json").read_text())["features"]
        stored = {k: (v["dtype"], list(v["shape"])) for k, v in stored.items() if k not in LEROBOT_FEATURES}
        ours = {k: (v["dtype"], list(v["shape"])) for k, v in self._features.items()}
        if stored != ours:
            differ = sorted(k for k in stored.keys() | ours.keys() if stored.get(k) != ours.get(k))
            raise ValueError(
                f"cannot resume {self.root}: its features differ from this recording's in {differ} "
                "(another camera, video size, pilot kind or environment)"
            )

    def _create(self) -> None:
        from lerobot.datasets.lerobot_dataset import LeRobotDataset

        self.dataset = LeRobotDataset.create(
            self.repo_id, fps=self._fps, features=self._features, root=self.root,
            robot_type=durability.ROBOT_TYPE, use_videos=bool(self.video), video_backend="pyav",
        )  # fmt: skip
        durability.commit(self.root, 0, None)

    @property
    def num_episodes(self) -> int:
        """Episodes in the dataset (all committed)."""
        return self._episodes

    def on_episode(self, episode: RecordedEpisode) -> None:
        self.write(episode)

    def write(self, episode: RecordedEpisode) -> bool:
        """Save and commit an episode (unless ``only_success`` and it failed); returns whether it
        was saved."""
        if self.only_success and not episode.metrics["success"]:
            return False
        if episode.seed is not None and episode.seed in self.seeds:
            raise ValueError(f"seed {episode.seed} is already recorded in {self.root}")
        # A stop signal from here on would cost a completed episode: it waits for the commit.
        with _interrupts_deferred():
            line = {
                "episode_index": self.num_episodes,
                "env_id": self.env_id,
                "env_kwargs": self.env_kwargs,
                "seed": episode.seed,
                "reset_options": episode.options,
                "pilot": episode.pilot,
                "ended": episode.ended,
                "frames": len(episode.frames),
                "episode_metrics": {k: (v if np.isfinite(v) else None) for k, v in episode.metrics.items()},
                "versions": versions(),
                "git_commit": git_commit(),
            }
            json.dumps(line)  # a value JSON cannot hold fails here, before any file is written
            if self.dataset is None:
                from lerobot.datasets.lerobot_dataset import LeRobotDataset

                self.dataset = LeRobotDataset.resume(self.repo_id, root=self.root)
            for frame in episode.frames:
                self.dataset.add_frame(frame)
            self.dataset.save_episode()
            self.dataset.finalize()  # closes the episode's files; the next one gets new ones
            self.dataset = None
            self._episodes += 1
            durability.commit(self.root, self._episodes, line)
            self.seeds.add(episode.seed)
        return True

    def close(self) -> None:
        if self._closed:
            return
        self._closed = True
        try:
            if self.dataset is not None:  # made, no episode yet: an empty dataset
                self.dataset.finalize()
        finally:
            self._lock.release()
            super().close()

    def __enter__(self) -> TeleopRecorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def env_kwargs_of(env: gym.Env) -> dict[str, Any]:
    """The keyword arguments ``env`` was made with (``gym.make``'s, beyond its ID's registered ones)."""
    if env.spec is None:
        return {}
    return beyond_registered(env.spec.id, env.spec.kwargs)


def beyond_registered(env_id: str, kwargs: dict[str, Any]) -> dict[str, Any]:
    """``kwargs`` without those that only repeat what ``env_id`` is registered with."""
    try:
        registered = gym.spec(env_id).kwargs
    except gym.error.Error:
        return dict(kwargs)
    return {k: v for k, v in kwargs.items() if k not in registered or registered[k] != v}


def jsonable(value: Any) -> Any:
    """``value`` as it reads back from JSON (tuples become lists; what JSON cannot hold, its repr)."""
    return json.loads(json.dumps(value, default=repr))


def recorded_seeds(root: str | Path) -> set[int]:
    """The seeds of the episodes recorded in the dataset at ``root`` (committed ones included
    whose sidecar line a crash cut off)."""
    try:
        lines = read_sidecar(root)
    except ValueError:  # no dataset (yet)
        return set()
    return {line["seed"] for line in lines if line.get("seed") is not None}


def next_seed(root: str | Path, first: int) -> int:
    """The first seed of a resumed recording asked to start at ``first``: after every seed the
    dataset holds, so that none is recorded twice."""
    return max([first, *(s + 1 for s in recorded_seeds(root))])


def open_dataset(root: str | Path, episodes: list[int] | None = None):
    """A recorded dataset for reading (LeRobot's ``LeRobotDataset``, offline), or one
    ``ValueError`` saying what is wrong with the folder: missing, not a LeRobot dataset, or holding
    an episode its recorder was killed while writing. (Given an incomplete folder, LeRobot would
    look for the dataset on the Hub and report that it cannot reach it.)"""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    root = Path(root)
    if not root.is_dir():
        raise ValueError(f"no dataset at {root}: the folder does not exist")
    if not (root / "meta" / "info.json").is_file() or not dataset_is_finalized(root):
        raise ValueError(f"{root} is not a complete LeRobot dataset (no meta/info.json or meta/episodes)")
    if durability.uncommitted(root):
        raise ValueError(
            f"{root} holds the files of an episode its recorder was stopped while writing: "
            f"'teleop-record --env ID --out {root} --resume --episodes 0' brings it back to its "
            "completed episodes"
        )
    try:
        return LeRobotDataset(f"local/{root.name}", root=root, episodes=episodes, video_backend="pyav")
    except OSError as err:  # huggingface_hub's offline and HTTP errors are OSErrors
        raise ValueError(f"cannot read the dataset at {root}: {err}") from None


def read_sidecar(root: str | Path) -> list[dict[str, Any]]:
    """The per-episode metadata lines of a recorded dataset: the complete lines of its sidecar, and
    the committed episode's if a crash cut it off there."""
    root = Path(root)
    record = durability.read_commit(root)
    if not (root / SIDECAR).exists() and not (record and record["line"]):
        raise ValueError(f"{root} has no {SIDECAR}: not a teleop dataset")
    lines = [json.loads(t) for t in durability.sidecar_lines(root)]
    if record and record["line"] and len(lines) == record["episodes"] - 1:
        lines.append(record["line"])
    return lines
