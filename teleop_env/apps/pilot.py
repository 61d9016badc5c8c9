"""``teleop-pilot``: fly a teleop environment yourself, with a gamepad or the keyboard, in a live
view of the robot with a heads-up display; optionally recorded as a LeRobot dataset.

    teleop-pilot --env teleop/Carry-DCM-v0 [--device gamepad|gamepad:MAP|keyboard|events:FILE]
        [--record DIR] [--assist PILOT] [--seed N] [--episodes N] [--kwargs JSON]

The simulation keeps real time at the pilot rate (50 Hz) and says so on screen, and at the end, when
this machine cannot; the scene is rendered every few steps (software rendering is slow) while the
display and the haptics follow every step. ``--assist scripted:expert`` lets that pilot fly until
you hold the take-over control; every frame records who was in control. ``--device events:FILE``
plays a recorded stream of device events through the same code (agents/devices/events.py), for
tests and exact re-runs; ``--fast`` then runs it as fast as it goes. The control map is printed at
the start (README, "Fly it yourself").
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from agents.devices import DeviceError
from agents.devices.controls import MapError
from agents.devices.events import EventsError, write_events
from agents.factory import is_human, make_pilot, parse_spec
from teleop_env.apps import outputs
from teleop_env.apps.hud import Hud
from teleop_env.apps.pacing import Pacer, RenderSchedule

IDLE_HZ = 30  # how often the device is read while the session waits for the next episode
THREADED_EVERY = 3  # pilot steps, at least, between scene frames asked of a threaded renderer
DRAW_SHARE = 0.4  # of the pilot step's time the display may take, on average
HINT = "e-stop: {estop}   restart: {reset}   quit: {quit}"


@dataclass
class SessionResult:
    """What a session flew: its episodes (metrics), how many were saved, and how fast it ran."""

    episodes: list = field(default_factory=list)  # of teleop_env.evaluation.Episode
    saved: int = 0
    rtf: float = math.nan  # simulated over wall time, pauses between episodes left out
    slips: int = 0  # times the loop fell more than MAX_LAG behind real time
    realtime: bool = True
    view_fps: float = math.nan  # display updates per second
    scene_fps: float = math.nan  # new scene frames per second
    scene_ms: float = math.nan  # time to render one
    render_every: float = math.nan  # mean pilot steps per scene frame asked for
    steps: int = 0
    quit: bool = False
    outcomes: list[str] = field(default_factory=list)


class Session:
    """A person's pilot (:class:`~agents.human.HumanPilot`) flying episodes of ``env`` (a
    :class:`~teleop_env.recording.TeleopRecorder` to record them), one per seed, with the live
    view if given, in real time if ``realtime``."""

    def __init__(
        self,
        env: Any,
        pilot: Any,
        env_id: str,
        seeds: list[int],
        *,
        view: Any = None,
        realtime: bool = True,
        assist_factory: Callable[[int], Any] | None = None,
        say: Callable[[str], None] = print,
        screenshot: tuple[Path, float] | None = None,
    ) -> None:
        self.env, self.pilot, self.env_id, self.seeds = env, pilot, env_id, seeds
        self.screenshot, self.screenshot_taken = screenshot, False  # (path, s into the first episode)
        self.view, self.realtime, self.assist_factory, self.say = view, realtime, assist_factory, say
        u = env.unwrapped
        self.u = u
        self.pacer = Pacer(u.dt, realtime)
        self.schedule = RenderSchedule(u.dt, realtime, k_min=2 if realtime else 10)
        self.result = SessionResult(realtime=realtime)
        self._renders = 0
        labels = {}
        for m in pilot.device.maps:
            labels = {**m.labels, **labels}
        self.labels = labels
        self.hint = HINT.format(**{k: labels.get(k, "-") for k in ("estop", "reset", "quit")})

    def run(self) -> SessionResult:
        k = 0
        while k < len(self.seeds):
            seed = self.seeds[k]
            if self.assist_factory is not None:
                self.pilot.assist = self.assist_factory(seed)
            outcome = self._episode(k, seed)
            if outcome == "restart":
                self.say(f"teleop-pilot: episode {k + 1} restarted")
                continue
            if outcome == "quit":
                self.result.quit = True
                break
            k += 1
            if k < len(self.seeds) and self.pilot.device.live and not self._wait(k, outcome):
                self.result.quit = True
                break
        r = self.result
        r.rtf, r.slips = self.pacer.rtf, self.pacer.slips
        if self.view is not None:
            wall = max(self.pacer.wall_time, 1e-9)  # flying time: pauses between episodes left out
            r.view_fps, r.scene_fps = self.view.frames_drawn / wall, self.view.scenes_rendered / wall
            r.scene_ms = self.view.scene_ms
            r.render_every = r.steps / max(self._renders, 1)
        return r

    # --- one episode --------------------------------------------------------------------------
    def _episode(self, k: int, seed: int) -> str:
        env, pilot = self.env, self.pilot
        obs, info = env.reset(seed=seed)
        pilot.reset(seed)
        hud = self._hud(k, seed, info)
        self.dist0 = math.hypot(info["obj_target_dx"], info["obj_target_dz"])
        self.pacer.start()
        steps = 0
        while True:
            t0 = time.perf_counter()
            action = pilot.act(obs)
            request = pilot.take_request()
            if request == "quit":
                self.say(
                    f"teleop-pilot: quit; episode {k + 1} not finished"
                    + (", not saved" if self._records else "")
                )
                return "quit"
            if request == "reset":
                return "restart"
            if request == "estop":
                return self._end(k, seed, info, "EMERGENCY STOP", steps, hud)
            obs, _, terminated, truncated, info = env.step(action)
            steps += 1
            self.result.steps += 1
            pilot.send_feedback({name: info[name] for name in pilot.feedback_features})
            rendered = False
            if self.view is not None:
                rendered = self._scene_frame(steps)
                if rendered or steps % self._draw_every() == 0:
                    self._fill(hud, info)
                    self.view.draw(hud)
                self._maybe_screenshot(k, info)
            self.schedule.measured(time.perf_counter() - t0, rendered)
            if terminated or truncated:
                outcome = (
                    "SUCCESS"
                    if info["is_success"]
                    else "FELL"
                    if info["fell"]
                    else "DROPPED"
                    if info["dropped"]
                    else "TIME UP"
                )
                return self._end(k, seed, info, outcome, steps, hud)
            self.pacer.wait()

    def _scene_frame(self, steps: int) -> bool:
        """Ask for a new scene frame when it is due: a threaded renderer whenever it is idle (at most
        every THREADED_EVERY steps, none while behind real time: it competes for the CPU), one in
        the loop every k-th step, k from the measured costs (RenderSchedule)."""
        view, u = self.view, self.u
        if view.threaded:
            due = steps % THREADED_EVERY == 0 and not view.scene.busy and self.pacer.lag < u.dt
        else:
            due = self.schedule.due()
        asked = due and view.render_scene(u.data)
        self._renders += asked
        return asked

    def _draw_every(self) -> int:
        """Pilot steps between display updates: 2 (25 Hz) unless an update takes more than
        DRAW_SHARE of a step's time (up to 10, 5 Hz)."""
        cost = self.view.draw_ms / 1e3
        if self.realtime and cost == cost:
            return min(max(math.ceil(cost / (DRAW_SHARE * self.u.dt)), 2), 10)
        return 2

    def _maybe_screenshot(self, k: int, info: dict) -> None:
        if self.screenshot is None or self.screenshot_taken or k > 0 or info["time"] < self.screenshot[1]:
            return
        self.view.render_scene(self.u.data, wait=True)  # the scene as it is now, not a few steps ago
        self._fill(self._last_hud, info)
        self.view.draw(self._last_hud)
        self.say(f"teleop-pilot: screenshot {self.view.save(self.screenshot[0])} at t = {info['time']:.2f} s")
        self.screenshot_taken = True
        self.pacer.start()  # the wait for that frame is not the simulation's lateness

    @property
    def _records(self) -> bool:
        return hasattr(self.env, "end_episode")

    def _end(self, k: int, seed: int, info: dict, outcome: str, steps: int, hud: Hud) -> str:
        r = self.result
        if steps == 0:
            self.say(f"teleop-pilot: episode {k + 1} stopped before its first step: nothing to keep")
            r.outcomes.append(outcome)
            return outcome
        if outcome == "EMERGENCY STOP" and self._records:
            self.env.end_episode("estop")
        from teleop_env.evaluation import Episode  # here: it imports scipy.stats, seconds at start-up

        metrics = self.u.episode_metrics()
        r.episodes.append(Episode(self.env_id, self.pilot.spec, seed, metrics))
        r.outcomes.append(outcome)
        rtf = self.pacer.recent_rtf
        speed = f"{rtf:.2f}x real time" if self.realtime else "not in real time"
        self.say(
            f"teleop-pilot: episode {k + 1}/{len(self.seeds)} (seed {seed}): {outcome.lower()} at "
            f"t = {info['time']:.1f} s; F_HMI rms {metrics['F_hmi_rms']:.1f} N, peak "
            f"{metrics['F_hmi_peak']:.0f} N; lean max {math.degrees(metrics['theta_H_max']):.1f} deg; "
            f"sim {speed}"
        )
        if self.view is not None:
            self._fill(hud, info)
            hud.outcome = outcome
            self.view.render_scene(self.u.data, wait=True)
            self.view.draw(hud)
        return outcome

    def _wait(self, k: int, outcome: str) -> bool:
        """Between episodes: wait for the person to ask for the next (False: they quit)."""
        reset, quit_ = self.labels.get("reset", "reset"), self.labels.get("quit", "quit")
        self.say(f"teleop-pilot: press {reset} for episode {k + 1}/{len(self.seeds)}, {quit_} to quit")
        hud = self._last_hud
        hud.outcome = hud.outcome or outcome
        hud.prompt = f"{reset}: next episode   {quit_}: quit"
        while True:
            presses = self.pilot.poll_idle()
            if "quit" in presses:
                return False
            if "reset" in presses:
                return True
            if self.view is not None:
                self.view.draw(hud)
            time.sleep(1.0 / IDLE_HZ)

    # --- the display --------------------------------------------------------------------------
    def _hud(self, k: int, seed: int, info: dict) -> Hud:
        u, p = self.u, self.pilot
        r = u.robot_params
        hud = Hud(
            env_id=self.env_id,
            episode=k + 1,
            episodes=len(self.seeds),
            seed=seed,
            duration=u.duration,
            F_max=u.hmi_params.F_max,
            lean_limit=u.pilot_params.lean_limit,
            h_R_range=(r.h_R_min, r.h_R_max),
            hybrid=u.mapping_name == "Hybrid",
            assist=p.assist_spec if p.assist is not None else None,
            takeover_label=self.labels.get("takeover", "take-over"),
            realtime=self.realtime,
            hint=self.hint,
        )
        self._fill(hud, info)
        self._last_hud = hud
        return hud

    def _fill(self, hud: Hud, info: dict) -> None:
        p, g = self.pilot, self.pilot.guard
        hud.time, hud.F_hmi = info["time"], info["F_hmi"]
        hud.F_cmd, hud.haptic_refused = g.F_cmd or 0.0, g.refused
        hud.rumble = bool(getattr(p.device, "can_rumble", False))
        hud.theta_H, hud.lean_target, hud.envelope = info["theta_H"], getattr(p, "lean", 0.0), p.lean_envelope
        hud.theta_R, hud.theta_star, hud.x_R_dot = info["theta_R"], info["theta_star"], info["x_R_dot"]
        hud.h_R, hud.h_R_des = info["h_R"], info["h_R_des"]
        hud.grasped, hud.grip, hud.compensation = bool(info["grasped"]), info["grip_H"], info["compensation"]
        hud.dcm_weight = info["dcm_weight"]
        hud.dx, hud.dz, hud.dist0 = info["obj_target_dx"], info["obj_target_dz"], getattr(self, "dist0", 0.0)
        hud.person, hud.stopped = p.in_control, p.stopped
        hud.rtf, hud.keeping_up = self.pacer.recent_rtf, self.pacer.keeping_up()
        hud.render_every = self.schedule.k
        hud.squat_note = ""
        if p.in_control and not p.stopped and not getattr(p, "squat_engaged", True):
            pp = p.pilot_params
            share = min(max((pp.h_H_nom - p.h_cmd) / (pp.h_H_nom - pp.h_H_min), 0.0), 1.0)
            hud.squat_note = f"squat held: {self.labels.get('squat', 'squat')} at {share:.0%} takes it"


def fly(
    env_id: str,
    pilot_spec: str,
    seeds: list[int],
    *,
    env_kwargs: dict | None = None,
    record: Path | None = None,
    recorder_options: dict | None = None,
    assist: str | None = None,
    view: bool | None = None,
    realtime: bool | None = None,
    render_size: tuple[int, int] = (240, 320),
    quality: str = "fast",
    screenshot: Path | None = None,
    screenshot_at: float | None = None,
    save_events: Path | None = None,
    hold: float = 0.0,
    say: Callable[[str], None] = print,
) -> SessionResult:
    """A person (``pilot_spec``, ``human:...``) flies one episode of ``env_id`` per seed, in this
    process: with the live view (default: if the device is live), in real time (default: likewise),
    recorded to ``record`` (a new LeRobot dataset; ``recorder_options`` for
    :class:`~teleop_env.recording.TeleopRecorder`), with ``assist`` flying until the person takes
    over. Raises DeviceError / ViewError (one line) if the device or the display is missing."""
    import gymnasium as gym

    import teleop_env
    from agents.devices.pygame_io import no_display_reason
    from teleop_env.apps.view import LiveView, ViewError

    if env_id not in teleop_env.ENV_IDS:
        raise ValueError(f"--env must be one of {teleop_env.ENV_IDS}, got {env_id!r}")
    if parse_spec(pilot_spec)[0] != "human":
        raise ValueError(f"a session is flown by a person: human:DEVICE, got {pilot_spec!r}")
    if assist is not None and is_human(assist):
        raise ValueError(f"--assist must be a pilot that is not a person, got {assist!r}")
    if assist is not None:
        parse_spec(assist)
    kwargs = env_kwargs or {}
    env = gym.make(env_id, **kwargs)
    try:
        pilot, _ = make_pilot(pilot_spec, env, seeds[0] if seeds else 0)  # the device opens here
    except BaseException:
        env.close()
        raise
    closers: list[Callable[[], None]] = [pilot.close, env.close]
    try:
        live = pilot.device.live
        if view is None:
            view = live
        if view and no_display_reason() is not None:
            raise ViewError(f"the live view needs a window, and there is {no_display_reason()}")
        _warm_up(env_id, kwargs)
        import teleop_env.evaluation  # now, not seconds into the end of the first episode

        if realtime is None:
            realtime = live
        if realtime is False and live:
            raise ValueError("a person at a live device flies in real time: --fast is for events files")
        pilot.events = [] if save_events is not None else None
        pilot.assist_spec = assist
        for line in pilot.help_lines():
            say(line)
        live_view = None
        if view:
            # Software GL (llvmpipe) would take every core for the scene: leave one to the simulation.
            os.environ.setdefault("LP_NUM_THREADS", str(max(1, (os.cpu_count() or 2) - 1)))
            live_view = LiveView(
                env.unwrapped.model, render_size=render_size, caption=f"teleop-pilot: {env_id} ({pilot_spec})"
            )
            closers.insert(0, live_view.close)
        target: Any = env
        if record is not None:
            from teleop_env.recording import TeleopRecorder

            target = TeleopRecorder(
                env,
                record,
                pilot=pilot.describe(),
                env_kwargs=kwargs,
                frame_source=pilot,
                **(recorder_options or {}),
            )
            closers.insert(0, target.close)
        assist_factory = None
        if assist is not None:

            def assist_factory(seed: int) -> Any:
                return make_pilot(assist, env, seed)[0]

        session = Session(
            target,
            pilot,
            env_id,
            seeds,
            view=live_view,
            realtime=realtime,
            assist_factory=assist_factory,
            say=say,
            screenshot=(screenshot, screenshot_at) if screenshot and screenshot_at is not None else None,
        )
        try:
            result = session.run()
        finally:
            if save_events is not None and pilot.events is not None:
                write_events(save_events, pilot.events, pilot.device.maps[0].name)
                say(f"teleop-pilot: wrote {len(pilot.events)} device events to {save_events}")
        if live_view is not None:
            if screenshot is not None and not session.screenshot_taken:
                say(f"teleop-pilot: screenshot {live_view.save(screenshot)}")
            end, pg = time.perf_counter() + hold, live_view.pg
            # until the window is closed (SDL also turns SIGINT and SIGTERM into that event)
            while time.perf_counter() < end and not any(e.type == pg.QUIT for e in pg.event.get()):
                time.sleep(0.05)
        if record is not None:
            result.saved = target.num_episodes
        return result
    finally:
        for close in closers:
            close()


def _warm_up(env_id: str, kwargs: dict) -> None:
    """Load the compiled loop before the clock starts (a process's first step takes seconds), on
    an environment of its own so that the session's starts untouched."""
    import gymnasium as gym
    import numpy as np

    warm = gym.make(env_id, **kwargs)
    try:
        warm.reset(seed=0)
        warm.step(np.zeros(warm.action_space.shape, dtype=np.float32))
    finally:
        warm.close()


def report(result: SessionResult, say: Callable[[str], None] = print) -> None:
    """The session's closing lines: how fast it ran, and whether it kept real time."""
    r = result
    if r.realtime:
        kept = r.rtf >= 0.97 and r.slips == 0
        speed = f"sim {r.rtf:.2f}x real time" + (
            "" if kept else f": THIS MACHINE COULD NOT KEEP REAL TIME ({r.slips} slips of > 0.25 s)"
        )
    else:
        speed = f"sim {r.rtf:.1f}x real time (not paced: as fast as it goes)"
    view = ""
    if math.isfinite(r.view_fps):
        view = (f"; display {r.view_fps:.1f} fps, scene {r.scene_fps:.1f} fps ({r.scene_ms:.0f} ms a frame, "
                f"one asked for every {r.render_every:.1f} steps)")  # fmt: skip
    say(f"teleop-pilot: {len(r.episodes)} episode(s), {r.steps} steps; {speed}{view}")


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="teleop-pilot", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter,
        allow_abbrev=False,
    )  # fmt: skip
    p.add_argument("--env", help="environment ID, e.g. teleop/Carry-DCM-v0 (required)")
    p.add_argument(
        "--device", default="gamepad", help="gamepad[:MAP], keyboard or events:FILE (default gamepad)"
    )
    p.add_argument("--record", type=Path, help="record the episodes to this new LeRobot dataset folder")
    p.add_argument("--assist", help="a pilot that flies until you take over, e.g. scripted:expert")
    p.add_argument("--seed", type=int, default=0, help="episode k is reset with seed SEED + k (default 0)")
    p.add_argument("--episodes", type=int, default=1, help="episodes to fly, one after another (default: 1)")
    p.add_argument("--kwargs", help="JSON of environment keyword arguments, e.g. '{\"K_fb\": 0.5}'")
    p.add_argument("--fast", action="store_true", help="events files only: do not keep real time")
    p.add_argument("--view-size", default="240x320", help="scene render size HxW, px (default 240x320)")
    p.add_argument(
        "--view-quality",
        default="fast",
        choices=("fast", "full"),
        help="fast (default): no shadows, reflections or multisampling, several times faster in software",
    )
    p.add_argument("--screenshot", type=Path, help="save the window at the end (PNG; the folder is made)")
    p.add_argument("--screenshot-at", type=float, help="save it at this time of the first episode instead, s")
    p.add_argument("--save-events", type=Path, help="write the device events to this file (--device events:)")
    p.add_argument("--hold", type=float, default=0.0, help="keep the window open this long at the end, s")
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        if not args.env:
            raise ValueError("--env is required, e.g. --env teleop/Carry-DCM-v0")
        if args.episodes < 1:
            raise ValueError(f"--episodes must be at least 1, got {args.episodes}")
        try:
            h, w = (int(v) for v in args.view_size.lower().split("x"))
        except ValueError:
            raise ValueError(
                f"--view-size must be HxW in pixels, e.g. 240x320, got {args.view_size!r}"
            ) from None
        if not (16 <= h <= 2048 and 16 <= w <= 2048):
            raise ValueError(f"--view-size must lie within 16..2048 px, got {args.view_size!r}")
        if args.record is not None and args.record.exists():
            raise ValueError(f"{args.record} exists: record to a new folder")
        if args.screenshot_at is not None and args.screenshot is None:
            raise ValueError("--screenshot-at says when to take the --screenshot: give --screenshot too")
        for option, path in (("--record", args.record), ("--screenshot", args.screenshot),
                             ("--save-events", args.save_events)):  # fmt: skip
            if path is not None:
                outputs.folder(path.parent, option)
        kwargs = json.loads(args.kwargs) if args.kwargs else {}
        seeds = [args.seed + k for k in range(args.episodes)]
        result = fly(
            args.env,
            f"human:{args.device}",
            seeds,
            env_kwargs=kwargs,
            record=args.record,
            assist=args.assist,
            view=True,
            realtime=not args.fast,
            render_size=(h, w),
            quality=args.view_quality,
            screenshot=args.screenshot,
            screenshot_at=args.screenshot_at,
            save_events=args.save_events,
            hold=args.hold,
        )
    except (DeviceError, EventsError, MapError, ValueError, TypeError, json.JSONDecodeError) as err:
        print(f"teleop-pilot: {err}", file=sys.stderr)
        return 2
    except RuntimeError as err:  # the view's (ViewError) and the renderer's
        print(f"teleop-pilot: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("teleop-pilot: interrupted", file=sys.stderr)
        return 130
    report(result)
    if args.record is not None:
        print(f"teleop-pilot: {args.record}: {result.saved} episode(s) recorded")
    return 0


if __name__ == "__main__":
    sys.exit(main())
