"""teleop-pilot: a person's session, tested without hardware. A recorded stream of device events
drives the same code as a pad (SDL's dummy video driver for the window), one test opens the real
window under a virtual X server and reads its screen; with no pad or no display the command says
so in one line."""

from __future__ import annotations

import json
import os
import shutil
import struct
import subprocess
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import teleop_env  # noqa: F401
from agents.devices.controls import CONTROL_NAMES
from agents.devices.pygame_io import import_pygame
from teleop_env.apps import pilot as app

REPO = Path(__file__).resolve().parents[2]
ENV = "teleop/Carry-DCM-v0"
NO_DISPLAY = ("DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER")


def write_events(path: Path, lines: list[dict]) -> Path:
    path.write_text("\n".join(json.dumps(x) for x in [{"teleop_events": 1, "map": "xbox"}, *lines]) + "\n")
    return path


# An xbox pad: the assisting pilot flies until the left trigger (axis 2) is held; the person then
# leans forward (left stick, axis 1), raises the arms (right stick, axis 4) and lets go; in the
# second episode they take over, press RB (Hybrid's switch), hand back, and stop it after 1 s.
SESSION = [
    {"episode": 0, "t": 0.3, "type": "axis", "axis": 2, "value": 1.0},
    {"episode": 0, "t": 0.3, "type": "axis", "axis": 1, "value": -0.6},
    {"episode": 0, "t": 0.5, "type": "axis", "axis": 4, "value": -0.8},
    {"episode": 0, "t": 0.6, "type": "axis", "axis": 4, "value": 0.0},
    {"episode": 0, "t": 0.7, "type": "axis", "axis": 2, "value": -1.0},
    {"episode": 1, "step": 10, "type": "axis", "axis": 2, "value": 1.0},
    {"episode": 1, "step": 10, "type": "button_down", "button": 5},
    {"episode": 1, "step": 11, "type": "button_up", "button": 5},
    {"episode": 1, "step": 30, "type": "axis", "axis": 2, "value": -1.0},
    {"episode": 1, "step": 50, "type": "button_down", "button": 1},  # B: emergency stop
    {"episode": 1, "step": 51, "type": "button_up", "button": 1},
]


@pytest.fixture
def dummy_video(monkeypatch):
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    monkeypatch.setenv("SDL_AUDIODRIVER", "dummy")


def test_no_gamepad_one_line_and_non_zero_exit():
    env = {k: v for k, v in os.environ.items() if k not in NO_DISPLAY}
    proc = subprocess.run(
        [sys.executable, "-m", "teleop_env.apps.pilot", "--env", ENV, "--device", "gamepad"],
        cwd=REPO,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 2
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("teleop-pilot: no gamepad found"), proc.stderr
    assert "Traceback" not in proc.stdout + proc.stderr


def test_no_display_one_line_and_a_catchable_error(monkeypatch, capsys, tmp_path):
    for k in NO_DISPLAY:
        monkeypatch.delenv(k, raising=False)
    events = write_events(tmp_path / "e.jsonl", [])
    for device, says in (
        ("keyboard", "the keyboard is read through a window"),
        (f"events:{events}", "the live view needs a window"),
    ):
        assert app.main(["--env", ENV, "--device", device]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and says in err[0] and "DISPLAY is not set" in err[0], err
    env = gym.make(ENV, render_mode="human")
    env.reset(seed=0)
    with pytest.raises(RuntimeError, match="needs a display"):
        env.render()  # GLFW would end the process; this is an exception
    env.close()


@pytest.mark.parametrize(
    ("args", "says"),
    [
        ([], "--env is required"),
        (["--env", "teleop/Juggle-DCM-v0"], "--env must be one of"),
        (["--env", ENV, "--device", "joystick"], "device must be gamepad[:MAP], keyboard or events:FILE"),
        (["--env", ENV, "--device", "events:{bad}"], "bad.jsonl:2: an axis event needs 'value'"),
        (["--env", ENV, "--device", "gamepad:nope"], "unknown device map 'nope'"),
        (
            ["--env", ENV, "--assist", "human:keyboard", "--device", "events:{bad}"],
            "--assist must be a pilot",
        ),
    ],
)
def test_bad_input_one_line(capsys, tmp_path, dummy_video, args, says):
    bad = write_events(tmp_path / "bad.jsonl", [{"step": 0, "type": "axis", "axis": 1}])
    assert app.main([a.replace("{bad}", str(bad)) for a in args]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and says in err[0], err


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    """Two episodes of Carry-DCM (1.5 s each) flown from an events file with the scripted expert
    assisting, recorded by teleop-pilot."""
    tmp = tmp_path_factory.mktemp("pilot")
    events = write_events(tmp / "session.jsonl", SESSION)
    out, saved = tmp / "ds", tmp / "saved.jsonl"
    mp = pytest.MonkeyPatch()
    mp.setenv("SDL_VIDEODRIVER", "dummy")
    try:
        args = [
            "--env",
            ENV,
            "--device",
            f"events:{events}",
            "--assist",
            "scripted:expert",
            "--episodes",
            "2",
            "--kwargs",
            json.dumps({"duration": 1.5}),
            "--fast",
            "--record",
            str(out),
            "--save-events",
            str(saved),
        ]
        assert app.main(args) == 0
    finally:
        mp.undo()
    return out, saved


def test_a_session_is_a_lerobot_dataset_that_replays_exactly(session):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    from agents.replay import ReplayPilot
    from teleop_env.evaluation import rollout
    from teleop_env.recording import read_sidecar

    root, _ = session
    ds = LeRobotDataset(f"local/{root.name}", root=root, video_backend="pyav")
    assert ds.num_episodes == 2 and len(ds) == 75 + 50
    assert ds.features["human.device_input"]["names"] == list(CONTROL_NAMES)
    assert ds.features["human.intervention"]["dtype"] == "bool"
    meta = read_sidecar(root)
    assert [m["pilot"]["kind"] for m in meta] == ["human", "human"]
    assert meta[0]["pilot"]["assist"] == "scripted:expert" and meta[0]["env_kwargs"] == {"duration": 1.5}
    assert [m["ended"] for m in meta] == ["truncated", "estop"] and [m["frames"] for m in meta] == [75, 50]
    hf = ds.hf_dataset.with_format("numpy")
    episode = np.asarray(hf["episode_index"])
    for e in (0, 1):
        rows = np.flatnonzero(episode == e)
        states = np.stack(hf["observation.state"])[rows]
        rewards = np.ravel(np.stack(hf["next.reward"])[rows])
        pilot = ReplayPilot(root, e)  # what replay:DIR flies
        env, seed, options = pilot.make_env()
        obs, _ = env.reset(seed=seed, options=options)
        for i in range(len(pilot.actions)):
            assert np.array_equal(obs, states[i]), (e, i)
            obs, reward, _, truncated, _ = env.step(pilot.act(obs))
            assert np.float32(reward) == rewards[i], (e, i)
        assert truncated == (e == 0) and pilot.episode_over  # episode 1 ended at the e-stop
        assert rollout(env, ReplayPilot(root, e), seed).metrics["duration"] == pytest.approx(len(rows) * 0.02)
        env.close()
        flown = np.ravel(np.stack(hf["human.intervention"])[rows])
        expected = np.zeros(len(rows), bool)
        if e == 0:
            expected[15:35] = True  # t = 0.3 to 0.7 s: the left trigger held
        else:
            expected[10:30] = True
        assert np.array_equal(flown, expected), np.flatnonzero(flown)


def test_the_recorded_device_inputs_and_saved_events(session):
    from agents.devices.events import read_events
    from agents.replay import load_episode

    root, saved = session
    ep = load_episode(root, 1, columns=("human.device_input", "action"))
    inputs = ep["human.device_input"]
    takeover, dcm = CONTROL_NAMES.index("takeover"), CONTROL_NAMES.index("dcm")
    assert inputs[9, takeover] == 0.0 and inputs[10, takeover] == 1.0 and inputs[30, takeover] == 0.0
    assert inputs[10, dcm] == 1.0 and inputs[11, dcm] == 0.0  # RB pressed for one step
    header, events = read_events(saved)  # the events as the session consumed them: the same stream
    consumed = SESSION[:-1]  # but the last release: the session ended at the stop before it
    assert header["map"] == "xbox" and len(events) == len(consumed)
    assert [e.event for e in events] == [
        {k: v for k, v in s.items() if k not in ("t", "step", "episode")} for s in consumed
    ]
    assert [e.episode for e in events] == [s["episode"] for s in consumed]


def test_bc_trains_on_a_human_dataset(session, tmp_path):
    from agents.learned import BCPilot, train_bc

    root, _ = session
    out = train_bc(root, tmp_path / "bc", env_id=ENV, epochs=1, successful=False, progress=False, chunk=1)
    env = gym.make(ENV)
    obs, _ = env.reset(seed=0)
    action = BCPilot(out, env).act(obs)
    assert action.shape == (7,) and np.all(np.abs(action) <= 1.0)
    env.close()


def test_eval_and_record_take_a_person(tmp_path, capsys):
    from teleop_env.apps import eval as eval_app
    from teleop_env.apps import record as record_app

    events = write_events(tmp_path / "e.jsonl", [{"step": 2, "type": "key_down", "key": "w"}])
    spec, kwargs = f"human:events:{events}", json.dumps({"duration": 0.4})
    assert (
        eval_app.main(
            [
                "--env",
                ENV,
                "--pilot",
                spec,
                "--seeds",
                "2",
                "--first-seed",
                "0",
                "--kwargs",
                kwargs,
                "--out",
                str(tmp_path / "eval"),
                "--no-progress",
            ]
        )
        == 0
    )
    report = json.loads((tmp_path / "eval" / "eval.json").read_text())
    assert [e["seed"] for e in report[f"{ENV} {spec}"]["episodes"]] == [0, 1]
    out = tmp_path / "rec"
    assert (
        record_app.main(
            ["--env", ENV, "--pilot", spec, "--kwargs", kwargs, "--out", str(out), "--no-progress"]
        )
        == 0
    )
    assert "1 in all" in capsys.readouterr().out


class LivePad:
    """A pad a person holds (the session waits for them between episodes), scripted: events by
    (episode, step), and by episode for the pause before it."""

    live = True
    name = "livepad"
    description = "a scripted live pad"

    def __init__(self, steps: dict[tuple[int, int], list[dict]], pauses: dict[int, list[dict]]) -> None:
        from agents.devices.controls import DeviceMap

        self.maps = (DeviceMap.load("xbox"),)
        self.steps, self.pauses = steps, pauses
        self.rumbles: list[float] = []

    def poll(self, clock) -> list[dict]:
        if clock.idle:
            return self.pauses.pop(clock.episode, [])
        return self.steps.pop((clock.episode, clock.episode_step), [])

    def rumble(self, strength: float) -> bool:
        self.rumbles.append(strength)
        return True

    def close(self) -> None:
        pass


def test_an_estop_ends_the_episode_and_the_person_starts_the_next():
    from agents.human import HumanPilot
    from teleop_env.recording import EpisodeLogger

    press = [{"type": "button_down", "button": 1}, {"type": "button_up", "button": 1}]  # B: e-stop
    start = [{"type": "button_down", "button": 7}, {"type": "button_up", "button": 7}]  # START
    pad = LivePad({(0, 5): [{"type": "axis", "axis": 1, "value": -1.0}, *press]}, {1: start})
    episodes, rumbles = [], []

    class Logger(EpisodeLogger):
        def on_episode(self, episode) -> None:
            episodes.append(episode)
            rumbles.append(pad.rumbles[-1])

    env = Logger(gym.make(ENV, duration=0.2))
    pilot = HumanPilot(env, pad)
    lines: list[str] = []
    result = app.Session(env, pilot, ENV, [0, 1], realtime=True, say=lines.append).run()
    assert result.outcomes == ["EMERGENCY STOP", "TIME UP"] and len(result.episodes) == 2
    assert [e.ended for e in episodes] == ["estop", "truncated"]
    assert [len(e.frames) for e in episodes] == [5, 10]  # stopped before its sixth step was taken
    assert bool(episodes[0].frames[-1]["next.done"][0])
    assert rumbles[0] == 0.0 and not pad.pauses  # the rumble stopped; START was read in the pause
    assert any("press START / Menu for episode 2/2" in line for line in lines)
    assert result.rtf == pytest.approx(1.0, abs=0.1)  # real time, the pause left out
    env.close()


# --- the real window, under a virtual X server ----------------------------------------------------


def read_xwd(path: Path) -> np.ndarray:
    """The screen an Xvfb started with -fbdir keeps in XWD form, as (H, W, 3) RGB."""
    data = path.read_bytes()
    h = struct.unpack(">25I", data[:100])
    header_size, width, height, bits, bytes_per_line, ncolors = h[0], h[4], h[5], h[11], h[12], h[19]
    assert bits == 32, f"expected a 24-bit screen stored in 32 bits, got {bits}"
    offset = header_size + 12 * ncolors
    px = np.frombuffer(data, np.uint8, count=bytes_per_line * height, offset=offset)
    px = px.reshape(height, bytes_per_line)[:, : 4 * width].reshape(height, width, 4)
    return px[:, :, 2::-1] if h[7] == 0 else px[:, :, 1:]  # LSBFirst: B G R x


@pytest.fixture
def xvfb(tmp_path):
    exe = shutil.which("Xvfb")
    if exe is None:
        pytest.skip("Xvfb not found: `make test` installs Debian's xvfb (apt-get install xvfb, as root)")
    fbdir = tmp_path / "fb"
    fbdir.mkdir()
    r, w = os.pipe()
    proc = subprocess.Popen(
        [exe, "-displayfd", str(w), "-screen", "0", "1024x768x24", "-fbdir", str(fbdir), "-nolisten", "tcp"],
        pass_fds=(w,),
        stderr=subprocess.DEVNULL,
    )
    os.close(w)
    with os.fdopen(r) as f:
        number = f.readline().strip()  # Xvfb writes the display it chose once it is ready
    assert number, "Xvfb did not start"
    yield f":{number}", fbdir / "Xvfb_screen0"
    proc.terminate()
    proc.wait(timeout=10)


def test_the_live_window_shows_the_scene_and_the_display(xvfb, tmp_path):
    from teleop_env.apps.hud import BG

    display, screen = xvfb
    events = write_events(tmp_path / "e.jsonl", [{"t": 0.2, "type": "axis", "axis": 1, "value": -0.5}])
    shot = tmp_path / "shot.png"
    env = {**{k: v for k, v in os.environ.items() if k not in NO_DISPLAY}, "DISPLAY": display,
           "PYTHONUNBUFFERED": "1"}  # fmt: skip
    cmd = [
        sys.executable,
        "-m",
        "teleop_env.apps.pilot",
        "--env",
        ENV,
        "--device",
        f"events:{events}",
        "--kwargs",
        json.dumps({"duration": 2.0}),
        "--screenshot",
        str(shot),
        "--hold",
        "20",
    ]
    with subprocess.Popen(
        cmd, cwd=REPO, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True
    ) as proc:
        try:
            out = []
            for line in proc.stdout:  # real time: 2 s of flight, then the window holds its last frame
                out.append(line)
                if line.startswith("teleop-pilot: screenshot"):
                    break
            assert shot.exists(), "".join(out) + proc.stderr.read()
            time.sleep(0.5)
            screen_px = read_xwd(screen)
        finally:
            proc.terminate()  # SDL makes it a quit event: the window closes, the app ends
            assert proc.wait(timeout=30) == 0
    pygame = import_pygame()

    saved = pygame.surfarray.array3d(pygame.image.load(str(shot))).transpose(1, 0, 2)
    panel = np.all(screen_px == BG, axis=2)  # the HUD panel's background, on the X server's screen
    columns, rows = np.flatnonzero(panel.mean(axis=0) > 0.5), np.flatnonzero(panel.mean(axis=1) > 0.3)
    guess = (rows.min(), columns.min() - 640)  # the window's corner: the panel starts 640 px in

    def window_at(top: int, left: int) -> np.ndarray:
        return screen_px[top : top + saved.shape[0], left : left + saved.shape[1]].astype(int)

    corners = [(guess[0] + dy, guess[1] + dx) for dy in range(-4, 5) for dx in range(-4, 5)]
    corners = [c for c in corners if min(c) >= 0 and window_at(*c).shape == saved.shape]
    window = min((window_at(*c) for c in corners), key=lambda w: np.abs(w - saved).mean())
    assert np.abs(window - saved).mean() < 1.0  # the screen shows what the app drew
    scene, hud = window[:, :640], window[:, 640:]
    assert scene.std() > 20 and not np.all(scene == 0)  # a rendered scene: sky, floor, robot
    assert scene[40:120].mean(axis=(0, 1))[2] > scene[40:120].mean(axis=(0, 1))[0]  # a blue-grey sky
    assert np.mean(np.all(hud == BG, axis=2)) > 0.5 and (hud.min(axis=2) > 200).sum() > 500  # panel, text
