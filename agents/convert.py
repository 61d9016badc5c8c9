"""``python -m agents.convert PATH [PATH ...]``: converts pilot folders of the old, pickled format
(``model.zip`` and ``vecnormalize.pkl`` of stable-baselines3, a ``bc.pt`` holding numpy arrays) to
the data-only files of :mod:`agents.pilot_files`, in place, and removes the pickles.

Converting unpickles the old files, which runs whatever code they hold: convert only folders you
trust (ones you trained yourself, or this repository's zoo at a commit you trust). Conversion checks
that the converted pilot computes the same actions, to the bit, as the old files, and writes to
``meta.json`` what it did ("converted").
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from agents.pilot_files import ALGOS, BC_WEIGHTS, META, PILOT_FORMAT, read_json, read_meta

OLD_MODEL, OLD_NORMALIZATION = "model.zip", "vecnormalize.pkl"


def convert_trusted(path: str | Path) -> list[str]:
    """Convert the old-format pilot folder ``path``, which you trust, in place; returns the pickled
    files it removed. ValueError naming the file if it is not an old-format pilot folder, or if the
    converted pilot does not act as the old one does (then nothing is removed)."""
    from teleop_env.recording import git_commit

    path = Path(path)
    file = path / META
    meta = read_json(file)
    if not isinstance(meta, dict) or meta.get("algo") not in ALGOS:
        raise ValueError(f"{file}: not a pilot's meta.json (its algo must be one of {', '.join(ALGOS)})")
    if meta.get("format") == PILOT_FORMAT:
        raise ValueError(f"{file}: already data-only (format {PILOT_FORMAT}); nothing to convert")
    kind = ALGOS[meta["algo"]]
    pickles = [OLD_MODEL, OLD_NORMALIZATION] if kind == "sb3" else [BC_WEIGHTS]
    for name in pickles:
        if not (path / name).exists():
            raise ValueError(f"{path / name} is missing: nothing to convert from")
    (_convert_sb3 if kind == "sb3" else _convert_bc)(path, meta)
    removed = [name for name in pickles if name != BC_WEIGHTS]  # bc.pt was rewritten in place
    record = {"from_format": 1, "removed": removed, "git_commit": git_commit()}
    file.write_text(json.dumps({**meta, "format": PILOT_FORMAT, "converted": record}, indent=2))
    read_meta(path, kind)  # the folder is a pilot of the new format now
    for name in removed:
        (path / name).unlink()
    return removed


def _convert_sb3(path: Path, meta: dict) -> None:
    import pickle

    import stable_baselines3 as sb3

    from agents.learned import _save_sb3_weights, _sb3_policy
    from agents.pilot_files import NORMALIZATION, POLICY, load_state_dict, normalize_obs, read_normalization

    model = getattr(sb3, meta["algo"]).load(path / OLD_MODEL, device="cpu")  # unpickles: trusted
    with open(path / OLD_NORMALIZATION, "rb") as f:
        norm = pickle.load(f)  # trusted too
    _save_sb3_weights(path, model, norm)
    # The converted policy, rebuilt as SB3Pilot rebuilds it, acts as the old one on observations
    # spread over 3 standard deviations of the training statistics.
    policy = _sb3_policy(path, meta, model.observation_space, model.action_space)
    load_state_dict(policy, path / POLICY)
    stats = read_normalization(path / NORMALIZATION, model.observation_space.shape)
    spread = np.random.default_rng(0).standard_normal((256, len(norm.obs_rms.mean)))
    obs = (norm.obs_rms.mean + 3 * np.sqrt(norm.obs_rms.var) * spread).astype(np.float32)
    new = policy.predict(normalize_obs(stats, obs), deterministic=True)[0]
    if not np.array_equal(new, model.predict(norm.normalize_obs(obs), deterministic=True)[0]):
        raise ValueError(f"{path}: the converted policy does not act as its {OLD_MODEL}; not converted")


def _convert_bc(path: Path, meta: dict) -> None:
    import torch

    from agents.learned import _write_bc_weights

    old = torch.load(path / BC_WEIGHTS, map_location="cpu", weights_only=False)  # unpickles: trusted
    # The same values as tensors (numpy arrays are not plain weights); the defaults are BCPilot's
    # for checkpoints from before history and chunks.
    _write_bc_weights(path, {
        "state_dict": old["state_dict"], "hidden": int(old["hidden"]),
        "mean": torch.from_numpy(np.asarray(old["mean"])), "std": torch.from_numpy(np.asarray(old["std"])),
        "history": [int(v) for v in old.get("history", (1, 1))], "chunk": int(old.get("chunk", 1)),
    })  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(
        prog="python -m agents.convert", description=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter, allow_abbrev=False,
    )  # fmt: skip
    p.add_argument("paths", nargs="+", metavar="PATH", help="old-format pilot folders that you trust")
    args = p.parse_args(argv)
    for path in args.paths:
        try:
            removed = convert_trusted(path)
        except ValueError as err:
            print(f"agents.convert: {err}", file=sys.stderr)
            return 2
        gone = f"; removed {', '.join(removed)}" if removed else ""
        print(f"agents.convert: {path} is data-only now{gone}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
