"""The heads-up display of the live view, drawn with pygame from one dict of values (:class:`Hud`):
what the person feels and does, what the robot does, and how the task and the session go; and
its two main gauges on a video frame (:class:`FrameGauges`, drawn with Pillow)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

BG = (22, 24, 30)  # the panel's background; the live-view test looks for it
PANEL_LINE = (60, 64, 76)
TEXT = (230, 232, 236)
DIM = (150, 154, 164)
BAR_BG = (44, 47, 56)
FORCE = (236, 120, 60)
LEAN = (90, 170, 240)
ENVELOPE = (54, 84, 112)
ROBOT = (120, 210, 120)
MARK = (250, 230, 90)
WARN = (240, 70, 60)
OK = (90, 220, 120)
OUTCOME_COLOURS = {"SUCCESS": OK, "FELL": WARN, "DROPPED": WARN, "EMERGENCY STOP": WARN, "TIME UP": MARK}


@dataclass
class Hud:
    """Everything the display shows, SI units (angles rad, forces N)."""

    env_id: str
    episode: int  # 1-based
    episodes: int
    seed: int
    time: float = 0.0
    duration: float = math.inf
    F_hmi: float = 0.0
    F_cmd: float = 0.0  # what the device was sent, after the jump check
    F_max: float = 250.0
    haptic_refused: int = 0
    rumble: bool = False  # whether the device rumbles
    theta_H: float = 0.0
    lean_target: float = 0.0
    envelope: tuple[float, float] = (0.0, 0.0)
    lean_limit: float = math.radians(20.0)
    theta_R: float = 0.0
    theta_star: float = 0.0
    x_R_dot: float = 0.0
    h_R: float = 0.0
    h_R_des: float = 0.0
    h_R_range: tuple[float, float] = (0.28, 0.43)
    grasped: bool = False
    grip: float = 0.0
    compensation: float = 0.0
    dcm_weight: float = 0.0
    hybrid: bool = False
    dx: float = 0.0
    dz: float = 0.0
    dist0: float = 0.0
    person: bool = True  # whether the person is in control
    assist: str | None = None
    takeover_label: str = ""
    stopped: bool = False
    outcome: str | None = None
    prompt: str | None = None  # what to press next
    view_fps: float = math.nan
    scene_fps: float = math.nan
    scene_ms: float = math.nan
    render_every: int = 1
    rtf: float = math.nan
    realtime: bool = True
    keeping_up: bool = True
    squat_note: str = ""  # what the squat control does now (picks up the body's squat)
    hint: str = ""
    extra: dict[str, Any] = field(default_factory=dict)


class HudPainter:
    """Draws a :class:`Hud` on a pygame surface: a panel on the right and overlays on the scene."""

    def __init__(self, pygame: Any) -> None:
        self.pg = pygame
        self.small = pygame.font.Font(None, 18)
        self.font = pygame.font.Font(None, 22)
        self.big = pygame.font.Font(None, 52)

    # --- the panel ----------------------------------------------------------------------------
    def panel(self, surface: Any, rect: Any, h: Hud) -> None:
        pg, deg = self.pg, math.degrees
        pg.draw.rect(surface, BG, rect)
        pg.draw.line(surface, PANEL_LINE, rect.topleft, rect.bottomleft, 2)
        x, y, w = rect.x + 12, rect.y + 8, rect.width - 24
        half = (w - 10) // 2

        y = self._title(surface, x, y, f"HAPTIC FORCE ON YOU (F_max {h.F_max:.0f} N)")
        self._bar(surface, x, y, w, -h.F_max, h.F_max, h.F_hmi, FORCE, centre=0.0)
        refused = f", {h.haptic_refused} jumps > 100 N refused" if h.haptic_refused else ""
        y = self._row(
            surface,
            x,
            y + 16,
            f"F_HMI {h.F_hmi:+5.0f} N  ({abs(h.F_hmi) / h.F_max:.0%})",
            f"rumble {'on' if h.rumble else 'n/a'}: {h.F_cmd:+.0f} N{refused}",
            WARN if h.haptic_refused else DIM,
        )

        lim = h.lean_limit
        y = self._title(surface, x, y, f"YOUR LEAN (workspace +/-{deg(lim):.0f} deg, blue: feet hold)")
        self._band(surface, x, y, w, -lim, lim, *h.envelope, ENVELOPE)
        self._bar(surface, x, y, w, -lim, lim, h.theta_H, LEAN, centre=0.0, marker=h.lean_target)
        y = self._row(
            surface,
            x,
            y + 16,
            f"lean {deg(h.theta_H):+5.1f} deg  (target {deg(h.lean_target):+.1f})",
            f"the feet hold {deg(h.envelope[0]):+.1f} .. {deg(h.envelope[1]):+.1f} deg",
        )

        span = math.radians(30.0)
        y = self._title(surface, x, y, "ROBOT PITCH (marker: theta*)")
        self._bar(surface, x, y, w, -span, span, h.theta_R, ROBOT, centre=0.0, marker=h.theta_star)
        y = self._row(
            surface, x, y + 16, f"pitch {deg(h.theta_R):+5.1f} deg  (theta* {deg(h.theta_star):+.1f})"
        )

        self._title(surface, x + half + 10, y, "HEIGHT (marker: cmd)")
        y = self._title(surface, x, y, "SPEED")
        self._bar(surface, x, y, half, -1.5, 1.5, h.x_R_dot, ROBOT, centre=0.0)
        lo, hi = h.h_R_range
        self._bar(surface, x + half + 10, y, half, lo, hi, h.h_R, ROBOT, centre=lo, marker=h.h_R_des)
        self._text(surface, x + half + 10, y + 16, f"h_R {h.h_R:.3f} m")
        y = self._row(surface, x, y + 16, f"{h.x_R_dot:+5.2f} m/s", h.squat_note, MARK)

        y = self._title(surface, x, y, "HANDS, COMPENSATION")
        hands = f"object {'HELD' if h.grasped else 'not held'}, hands {'closed' if h.grip > 0.5 else 'open'}"
        mode = f", DCM {h.dcm_weight:.0%}" if h.hybrid else ""
        y = self._row(
            surface,
            x,
            y,
            hands,
            f"payload compensation {h.compensation:.0%}{mode}",
            colour=OK if h.grasped else TEXT,
        )

        dist = math.hypot(h.dx, h.dz)
        progress = 1.0 - dist / h.dist0 if h.dist0 > 1e-6 else 1.0
        y = self._title(surface, x, y, "TASK: OBJECT TO TARGET")
        self._bar(surface, x, y, w, 0.0, 1.0, max(0.0, progress), MARK, centre=0.0)
        total = "" if math.isinf(h.duration) else f" of {h.duration:.0f} s"
        y = self._row(
            surface,
            x,
            y + 16,
            f"{dist:.2f} m to go  (dx {h.dx:+.2f}, dz {h.dz:+.2f})",
            f"time {h.time:.1f} s{total}, episode {h.episode}/{h.episodes}, seed {h.seed}",
        )

        y = rect.bottom - 56
        pg.draw.line(surface, PANEL_LINE, (x, y - 4), (x + w, y - 4), 1)
        speed = f"{h.rtf:4.2f}x" if math.isfinite(h.rtf) else "-"
        if not h.realtime:
            clock, colour = f"not paced, {speed} real time", DIM
        elif h.keeping_up:
            clock, colour = f"real time ({speed})", OK
        else:
            clock, colour = f"SLOWER THAN REAL TIME: {speed}", WARN
        scene = f"{h.scene_fps:.1f} fps ({h.scene_ms:.0f} ms)" if math.isfinite(h.scene_ms) else "-"
        fps = f"{h.view_fps:.0f}" if math.isfinite(h.view_fps) else "-"
        y = self._row(
            surface,
            x,
            y,
            f"sim {clock}",
            f"display {fps} fps; scene {scene}",
            colour=colour,
        )
        self._text(surface, x, y, h.hint, DIM, self.small)

    def _row(
        self, surface: Any, x: int, y: int, main: str, detail: str = "", detail_colour=DIM, colour=TEXT
    ) -> int:
        """A value line and, below it, a smaller line of detail; returns the next free y."""
        y = self._text(surface, x, y, main, colour)
        if detail:
            y = self._text(surface, x, y, detail, detail_colour, self.small)
        return y + 6

    # --- overlays on the scene ----------------------------------------------------------------
    def overlay(self, surface: Any, rect: Any, h: Hud) -> None:
        pg = self.pg
        label = f"{h.env_id}   t = {h.time:5.1f} s"
        self._shadowed(surface, label, (rect.x + 10, rect.y + 8), self.font, TEXT)
        if h.stopped:
            who, colour = "EMERGENCY STOP: zero command", WARN
        elif h.assist is None:
            who, colour = "you fly", OK
        elif h.person:
            who, colour = f"YOU FLY (taken over from {h.assist})", MARK
        else:
            who, colour = f"{h.assist} flies: hold {h.takeover_label} to take over", TEXT
        self._shadowed(surface, who, (rect.x + 10, rect.bottom - 28), self.font, colour)
        if h.outcome:
            colour = OUTCOME_COLOURS.get(h.outcome, TEXT)
            text = self.big.render(h.outcome, True, colour)
            box = text.get_rect(center=(rect.centerx, rect.y + rect.height // 4))
            pg.draw.rect(surface, BG, box.inflate(30, 16))
            surface.blit(text, box)
            if h.prompt:
                p = self.font.render(h.prompt, True, TEXT)
                pbox = p.get_rect(center=(rect.centerx, box.bottom + 24))
                pg.draw.rect(surface, BG, pbox.inflate(16, 8))
                surface.blit(p, pbox)

    # --- pieces -------------------------------------------------------------------------------
    def _title(self, surface: Any, x: int, y: int, text: str) -> int:
        surface.blit(self.small.render(text, True, DIM), (x, y))
        return y + 17

    def _text(self, surface: Any, x: int, y: int, text: str, colour=TEXT, font=None) -> int:
        font = font or self.font
        surface.blit(font.render(text, True, colour), (x, y))
        return y + font.get_linesize()

    def _shadowed(self, surface: Any, text: str, at: tuple[int, int], font: Any, colour) -> None:
        surface.blit(font.render(text, True, (0, 0, 0)), (at[0] + 1, at[1] + 1))
        surface.blit(font.render(text, True, colour), at)

    def _x(self, x: int, w: int, lo: float, hi: float, v: float) -> int:
        return x + round((min(max(v, lo), hi) - lo) / (hi - lo) * w)

    def _bar(
        self,
        surface: Any,
        x: int,
        y: int,
        w: int,
        lo: float,
        hi: float,
        value: float,
        colour,
        centre: float,
        marker: float | None = None,
    ) -> None:
        pg = self.pg
        pg.draw.rect(surface, BAR_BG, (x, y, w, 12))
        a, b = sorted((self._x(x, w, lo, hi, centre), self._x(x, w, lo, hi, value)))
        pg.draw.rect(surface, colour, (a, y, max(b - a, 2), 12))
        c = self._x(x, w, lo, hi, centre)
        pg.draw.line(surface, TEXT, (c, y - 2), (c, y + 13), 1)
        if marker is not None:
            m = self._x(x, w, lo, hi, marker)
            pg.draw.polygon(surface, MARK, [(m - 5, y - 4), (m + 5, y - 4), (m, y + 3)])

    def _band(
        self, surface: Any, x: int, y: int, w: int, lo: float, hi: float, a: float, b: float, colour
    ) -> None:
        xa, xb = self._x(x, w, lo, hi, a), self._x(x, w, lo, hi, b)
        self.pg.draw.rect(surface, colour, (xa, y - 3, max(xb - xa, 1), 18))


# --- the same gauges drawn on a video frame (teleop-eval --video) -----------------------------
class FrameGauges:
    """Draws the haptic force on the pilot (against ±F_max) and their lean (against the ±lean
    limit) as two bars with their values at the top left of a video frame, in the live view's
    colours: the overlay of :class:`teleop_env.video.EpisodeVideo`."""

    def __init__(self, F_max: float, lean_limit: float) -> None:
        self.F_max, self.lean_limit = F_max, lean_limit
        self._font: Any = None

    def __call__(self, image: np.ndarray, info: dict[str, Any]) -> np.ndarray:
        from PIL import Image, ImageDraw, ImageFont

        h, w = image.shape[:2]
        unit = max(6, h // 24)  # the text height, px; scales with the frame
        if self._font is None:
            self._font = ImageFont.load_default(unit)
        picture = Image.fromarray(image)
        draw = ImageDraw.Draw(picture, "RGBA")
        pad, bar_w = unit // 2, max(20, w // 4)
        label_w = round(6.5 * unit)
        rows = (
            (f"F {info['F_hmi']:+4.0f} N", info["F_hmi"] / self.F_max, FORCE),
            (f"lean {math.degrees(info['theta_H']):+4.1f}°", info["theta_H"] / self.lean_limit, LEAN),
        )
        draw.rectangle((0, 0, 3 * pad + label_w + bar_w, pad + len(rows) * (unit + pad)), fill=(*BG, 190))
        for i, (text, fraction, colour) in enumerate(rows):
            y = pad + i * (unit + pad)
            draw.text((pad, y), text, fill=TEXT, font=self._font)
            x0, x1 = 2 * pad + label_w, 2 * pad + label_w + bar_w
            centre = (x0 + x1) // 2
            end = centre + round(max(-1.0, min(1.0, fraction)) * bar_w / 2)
            draw.rectangle((x0, y + 1, x1, y + unit - 1), fill=BAR_BG)
            draw.rectangle((min(centre, end), y + 1, max(centre, end), y + unit - 1), fill=colour)
            draw.line((centre, y, centre, y + unit), fill=TEXT)
        return np.asarray(picture)
