"""LeRobot policies as pilots: ``lerobot:PATH``, where PATH is a ``pretrained_model`` folder that
``lerobot-train`` writes (``OUT/checkpoints/last/pretrained_model``), trained on a dataset that
``teleop-record`` recorded.

The policy is loaded with LeRobot's own API, on the CPU: its config through
``PreTrainedConfig.from_pretrained`` (JSON, parsed by draccus into the registered config class),
its weights through ``PreTrainedPolicy.from_pretrained`` (``model.safetensors``, by
``safetensors``), and the pre- and post-processor pipelines saved beside it through
``make_pre_post_processors`` (JSON, with their normalisation statistics in ``.safetensors``
files). None of that unpickles anything. One thing in it could run code: a processor step given by
``"class": "module.Name"`` rather than a ``"registry_name"`` is imported and called with the
step's JSON config as arguments (``DataProcessorPipeline._resolve_step_class``), so any installed
callable could be named. :func:`check_folder` therefore admits only the registered data-only steps
of state-only policies (:data:`DATA_STEPS`), with state files inside the folder, before LeRobot
reads a pipeline.

Flying, the policy gets, each pilot step, the ``observation.*`` features it was trained on,
built from the environment by the recorder's own function
(:func:`teleop_env.recording.observation_features`): ``observation.state`` is the pilot's
observation, the others what a recorded frame holds beside it. Policies that read camera images
are refused: these pilots fly on state.
"""

from __future__ import annotations

import contextlib
import functools
import io
import json
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

CONFIG, WEIGHTS = "config.json", "model.safetensors"
PREPROCESSOR, POSTPROCESSOR = "policy_preprocessor.json", "policy_postprocessor.json"
DATA_STEPS = frozenset({
    "rename_observations_processor", "to_batch_processor", "device_processor", "normalizer_processor",
    "unnormalizer_processor", "relative_actions_processor", "absolute_actions_processor",
})  # fmt: skip
"""The processor steps (LeRobot registry names) a pilot's pipelines may hold: the steps of the
state-only policies' pipelines (``make_default_pre_post_processors``), which rename, batch, move
and (un)normalise tensors, and nothing else (no tokenizer, no model loaded from elsewhere)."""


def observation_shapes() -> dict[str, tuple[str, tuple[int, ...]]]:
    """The (LeRobot feature type, shape) of each ``observation.*`` feature a teleop environment
    gives a policy, as ``teleop-record`` declares them; and of the ``action`` it takes."""
    from teleop_env.recording import ROBOT_BODY
    from teleop_env.robot.controller import JOINTS
    from teleop_env.spaces import ACTION_SIZE, ENVIRONMENT_STATE_FIELDS, OBSERVATION_SIZE

    return {
        "observation.state": ("STATE", (OBSERVATION_SIZE,)),
        "observation.environment_state": ("ENV", (len(ENVIRONMENT_STATE_FIELDS),)),
        "observation.robot_joints": ("STATE", (2 * len(JOINTS),)),
        "observation.robot_body": ("STATE", (len(ROBOT_BODY),)),
        "observation.F_hmi": ("STATE", (1,)),
        "action": ("ACTION", (ACTION_SIZE,)),
    }


def _read_json(file: Path) -> dict[str, Any]:
    try:
        data = json.loads(file.read_text())
    except FileNotFoundError:
        raise ValueError(f"{file} is missing") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as err:
        raise ValueError(f"{file} is not valid JSON ({err})") from None
    if not isinstance(data, dict):
        raise ValueError(f"{file} must hold a JSON object, not {type(data).__name__}")
    return data


def _check_safetensors(file: Path) -> None:
    """ValueError unless ``file`` is a safetensors file (its header parses; nothing is executed)."""
    from safetensors import SafetensorError, safe_open

    if not file.is_file():
        raise ValueError(f"{file} is missing")
    try:
        with safe_open(str(file), "pt", device="cpu"):
            pass
    except (SafetensorError, OSError, ValueError) as err:
        raise ValueError(f"{file} is not a safetensors file ({' '.join(str(err).split())})") from None


def _check_features(file: Path, config: dict[str, Any]) -> None:
    """The policy reads only features the environment gives, of their shapes, and acts with its action."""
    expected = observation_shapes()
    for group, want_action in (("input_features", False), ("output_features", True)):
        feats = config.get(group)
        if not isinstance(feats, dict) or not feats:
            raise ValueError(f"{file}: no {group}; lerobot-train writes them from the dataset's features")
        for key, ft in feats.items():
            if key.startswith("observation.images") or (isinstance(ft, dict) and ft.get("type") == "VISUAL"):
                raise ValueError(f"{file}: the policy reads camera images ({key}); lerobot: pilots fly on "
                                 "state only (train without --video datasets)")  # fmt: skip
            if key not in expected or (key == "action") != want_action:
                known = [k for k in expected if (k == "action") == want_action]
                raise ValueError(f"{file}: {group} {key!r} is not one the teleop environments give; "
                                 f"they give {', '.join(known)}")  # fmt: skip
            kind, shape = expected[key]
            got = (ft.get("type"), tuple(ft.get("shape") or ())) if isinstance(ft, dict) else (None, ())
            if got != (kind, shape):
                raise ValueError(f"{file}: {group} {key!r} is {got[0]} of shape {list(got[1])}; the "
                                 f"environments' is {kind} of shape {list(shape)}")  # fmt: skip
        if want_action and "action" not in feats:
            raise ValueError(f"{file}: output_features lack 'action'")


def _check_pipeline(folder: Path, name: str) -> bool:
    """Check a saved processor pipeline before LeRobot builds it; whether it has a device step
    (LeRobot refuses an override of a step the pipeline lacks)."""
    file = folder / name
    if not file.exists():
        raise ValueError(f"{file} is missing: lerobot-train saves the policy's normalisation with it")
    steps = _read_json(file).get("steps")
    if not isinstance(steps, list):
        raise ValueError(f"{file} has no list of 'steps': not a LeRobot processor pipeline")
    for i, step in enumerate(steps):
        if not isinstance(step, dict):
            raise ValueError(f"{file}: step {i} is not a JSON object")
        registry = step.get("registry_name")
        if registry is None:
            named = step.get("class")
            raise ValueError(f"{file}: step {i} names the class {named!r}, which LeRobot would import and "
                             "call with the step's config; only registered steps load")  # fmt: skip
        if registry not in DATA_STEPS:
            raise ValueError(f"{file}: step {i} is {registry!r}, not one of the data-only steps a pilot "
                             f"loads ({', '.join(sorted(DATA_STEPS))})")  # fmt: skip
        if "state_file" in step:
            state = step["state_file"]
            if not (isinstance(state, str) and state.endswith(".safetensors") and Path(state).name == state):
                raise ValueError(f"{file}: step {i}'s state_file {state!r} must be a .safetensors file "
                                 "in the folder")  # fmt: skip
            _check_safetensors(folder / state)
    return any(isinstance(s, dict) and s.get("registry_name") == "device_processor" for s in steps)


def check_folder(path: str | Path) -> dict[str, Any]:
    """The ``config.json`` of the LeRobot policy folder at ``path``, checked before anything in
    the folder is loaded: the files are there (``config.json``, ``model.safetensors``, the
    processor pipelines and their statistics, all data), the policy type is one LeRobot knows,
    it reads only features the teleop environments give, with their shapes, and acts with their
    action, and its pipelines hold only :data:`DATA_STEPS`. ValueError in one line otherwise."""
    path = Path(path)
    if not path.is_dir():
        raise ValueError(f"{path} is not a folder: lerobot: pilots are a pretrained_model folder")
    file = path / CONFIG
    if not file.exists():
        places = (path / "checkpoints" / "last" / "pretrained_model", path / "pretrained_model")
        hint = next((p for p in places if (p / CONFIG).exists()), None)
        also = f" (did you mean lerobot:{hint}?)" if hint else ""
        raise ValueError(f"{file} is missing: {path} is not a LeRobot pretrained_model folder{also}")
    config = _read_json(file)
    import lerobot.policies  # noqa: F401  (registers the policy types)
    from lerobot import __version__
    from lerobot.configs.policies import PreTrainedConfig

    known = sorted(PreTrainedConfig.get_known_choices())
    if config.get("type") not in known:
        raise ValueError(f"{file}: policy type {config.get('type')!r} is not one LeRobot {__version__} "
                         f"knows ({', '.join(known)})")  # fmt: skip
    if config.get("use_peft"):
        raise ValueError(f"{file}: a PEFT adapter (use_peft), whose base policy lies elsewhere; not loaded")
    _check_safetensors(path / WEIGHTS)
    _check_features(file, config)
    for name in (PREPROCESSOR, POSTPROCESSOR):
        _check_pipeline(path, name)
    return config


def _stamp(path: Path) -> tuple[tuple[str, int, int], ...]:
    """What identifies the folder's contents (names, sizes, modification times)."""
    files = (p for p in path.iterdir() if p.is_file())
    return tuple(sorted((p.name, p.stat().st_size, p.stat().st_mtime_ns) for p in files))


@functools.lru_cache(maxsize=4)
def _load(path: str, stamp: tuple) -> tuple[Any, Any, Any]:
    """The policy and its two pipelines, loaded once per process and folder contents (an
    evaluation makes a pilot per episode, and ``PreTrainedConfig.from_pretrained`` leaves a
    temporary file behind at each call)."""
    from lerobot.configs.policies import PreTrainedConfig
    from lerobot.policies.factory import get_policy_class, make_pre_post_processors

    folder = Path(path)
    check_folder(folder)
    device_steps = [_check_pipeline(folder, name) for name in (PREPROCESSOR, POSTPROCESSOR)]
    try:
        config = PreTrainedConfig.from_pretrained(folder)
        config.device = "cpu"
        with contextlib.redirect_stdout(io.StringIO()):  # LeRobot prints a line per load, in every worker
            policy = get_policy_class(config.type).from_pretrained(folder, config=config, strict=True)
        cpu = {"device_processor": {"device": "cpu"}}
        pre, post = make_pre_post_processors(
            config, pretrained_path=str(folder), preprocessor_overrides=cpu if device_steps[0] else {},
            postprocessor_overrides=cpu if device_steps[1] else {},
        )  # fmt: skip
    except Exception as err:  # draccus, safetensors, torch and LeRobot raise many types: all mean no load
        first = (str(err).strip().splitlines() or [type(err).__name__])[0]
        why = f"{type(err).__name__}: {first}"
        raise ValueError(f"{folder}: LeRobot does not load this policy ({why})") from None
    policy.eval()
    return policy, pre, post


class LeRobotPilot:
    """A LeRobot policy flying a teleop environment: each step the batch of the ``observation.*``
    features it was trained on, through its preprocessor, ``select_action`` and its
    postprocessor, as ``lerobot-eval`` runs it. Actions are the policy's, unclipped: the
    environment clips them and counts what it clipped (``info["actions_clipped_total"]``)."""

    kind = "lerobot"

    def __init__(self, path: str | Path, env: gym.Env) -> None:
        import torch

        from teleop_env.recording import features, task_text

        self.path, self.env = Path(path), env
        # A small policy gains nothing from more threads, and idle torch threads spin on the
        # cores the other episodes' workers need (as in agents.learned.train_sb3).
        torch.set_num_threads(1)
        self.policy, self.pre, self.post = _load(str(self.path.resolve()), _stamp(self.path))
        config, ours = self.policy.config, features(env)
        self.inputs = list(config.input_features)
        for key, ft in (*config.input_features.items(), ("action", config.output_features["action"])):
            have = tuple(ours[key]["shape"]) if key in ours else None
            if have != tuple(ft.shape):
                where = env.spec.id if env.spec is not None else "the environment"
                raise ValueError(f"{self.path}: the policy's {key} has shape {list(ft.shape)}, "
                                 f"{where}'s {have}")  # fmt: skip
        self.task = task_text(env)
        self.reset()

    def reset(self, seed: int | None = None) -> None:
        """Clear the policy's queues (observation history, action chunks); with ``seed``, seed
        torch too, so that a sampling policy (diffusion) flies the same actions at that seed."""
        import torch

        self.policy.reset()
        if seed is not None:
            torch.manual_seed(seed)

    def act(self, observation: np.ndarray) -> np.ndarray:
        import torch

        from teleop_env.recording import observation_features

        values = observation_features(self.env, observation)
        batch: dict[str, Any] = {k: torch.from_numpy(values[k])[None] for k in self.inputs}
        batch["task"] = [self.task]
        with torch.inference_mode():
            action = self.post(self.policy.select_action(self.pre(batch)))
        action = action.detach().cpu().numpy().reshape(-1).astype(np.float32)
        if not np.isfinite(action).all():  # the environment would refuse it with less to go on
            raise ValueError(f"{self.path}: the policy gave a non-finite action {action.tolist()}")
        return action


def describe(path: str | Path) -> dict[str, Any]:
    """The pilot's description for metadata (a recording's sidecar): its folder and policy type."""
    config = json.loads((Path(path) / CONFIG).read_text())
    return {"kind": "lerobot", "path": str(path), "policy_type": config.get("type")}
