"""Pygame rendering of the two-link planar arm, in the style of Gymnasium's classic_control envs.

:class:`ArmRenderer` draws, on a white square canvas with the arm's base at the centre and y up:

* the reference path as a thin grey polyline (pre-rendered once into a cached background),
* the recent end-effector trace as a blue polyline,
* link 1 and link 2 as thick bars of different colours, with dark joint circles,
* the base as a small dark square, the end effector as a small disc in link 2's colour,
* the current reference point as a small red disc (drawn last, so it is never hidden).

The world-to-screen map is ``(x, y) -> (cx + s x, cy - s y)`` with ``s`` chosen so that the
arm's reachable disc (radius ``L1 + L2``) and the whole reference path fit with a margin.

pygame is an optional dependency (``pip install "fsmc-gym[render]"``); it is imported only when
an :class:`ArmRenderer` is constructed, and its absence raises
:class:`gymnasium.error.DependencyNotInstalled`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.error import DependencyNotInstalled

__all__ = ["ArmRenderer"]

Color = tuple[int, int, int]


class ArmRenderer:
    """Renders the arm either to an RGB array (``"rgb_array"``) or to a window (``"human"``).

    Args:
        render_mode: ``"rgb_array"`` or ``"human"``.
        L1, L2: link lengths [m].
        path_xy: ``(N, 2)`` reference path in metres, base frame, y up (may be empty).
        screen_size: side of the square canvas in pixels.
    """

    metadata_fps: int = 50
    render_modes: tuple[str, ...] = ("rgb_array", "human")

    MARGIN: float = 0.1  # fraction of the fitted radius added around it

    BACKGROUND: Color = (255, 255, 255)
    PATH_COLOR: Color = (175, 175, 175)
    TRACE_COLOR: Color = (30, 90, 230)
    LINK1_COLOR: Color = (0, 150, 136)
    LINK2_COLOR: Color = (245, 130, 0)
    JOINT_COLOR: Color = (70, 70, 70)
    BASE_COLOR: Color = (30, 30, 30)
    REF_COLOR: Color = (220, 20, 20)

    def __init__(
        self,
        render_mode: str,
        L1: float,
        L2: float,
        path_xy: np.ndarray,
        screen_size: int = 500,
    ) -> None:
        if render_mode not in self.render_modes:
            raise ValueError(
                f"render_mode must be one of {self.render_modes}, got {render_mode!r}"
            )
        try:
            import pygame
            from pygame import gfxdraw
        except ImportError as e:
            raise DependencyNotInstalled(
                'pygame is not installed, run `pip install "fsmc-gym[render]"` '
                "(or `pip install pygame`)"
            ) from e
        self._pygame: Any = pygame
        self._gfxdraw: Any = gfxdraw

        self.render_mode = render_mode
        self.L1 = float(L1)
        self.L2 = float(L2)
        self.screen_size = int(screen_size)
        if self.screen_size < 16:
            raise ValueError(f"screen_size must be >= 16, got {screen_size}")

        path = np.asarray(path_xy, dtype=np.float64).reshape(-1, 2)
        self.path_xy = path[np.all(np.isfinite(path), axis=1)]

        reach = abs(self.L1) + abs(self.L2)
        path_extent = float(np.max(np.abs(self.path_xy))) if len(self.path_xy) else 0.0
        bound = max(reach, path_extent, 1e-9) * (1.0 + self.MARGIN)
        #: pixels per metre
        self.scale: float = self.screen_size / (2.0 * bound)
        #: screen position of the base (x right, y down, in pixels)
        self.origin: tuple[float, float] = (self.screen_size / 2.0, self.screen_size / 2.0)

        n = self.screen_size
        self._link_half_width = max(2.0, 0.012 * n)
        self._joint_radius = max(3, round(0.016 * n))
        self._ee_radius = max(2, round(0.011 * n))
        self._ref_radius = max(2, round(0.011 * n))
        self._base_half = max(3, round(0.02 * n))
        self._trace_width = max(1, round(0.004 * n))

        self.screen: Any = None
        self.clock: Any = None
        self._background: Any = None
        self._display_open = False

    # ------------------------------------------------------------------ geometry

    def world_to_screen(self, xy: np.ndarray) -> np.ndarray:
        """Map world points ``(..., 2)`` [m, y up] to float screen pixels ``(..., 2)`` [y down].

        Non-finite inputs map to the base and far-away points are clipped, so drawing never fails.
        """
        p = np.nan_to_num(np.asarray(xy, dtype=np.float64), nan=0.0, posinf=0.0, neginf=0.0)
        cx, cy = self.origin
        out = np.empty_like(p)
        out[..., 0] = cx + self.scale * p[..., 0]
        out[..., 1] = cy - self.scale * p[..., 1]
        lim = 4.0 * self.screen_size  # well inside pygame.gfxdraw's int16 range
        return np.clip(out, -lim, lim)

    def joint_positions(self, q: np.ndarray) -> np.ndarray:
        """World positions ``(3, 2)`` of base, elbow and end effector for joint angles ``q``."""
        q1, q2 = (float(v) for v in np.asarray(q, dtype=np.float64).reshape(-1)[:2])
        elbow = (self.L1 * np.cos(q1), self.L1 * np.sin(q1))
        ee = (elbow[0] + self.L2 * np.cos(q1 + q2), elbow[1] + self.L2 * np.sin(q1 + q2))
        return np.array([(0.0, 0.0), elbow, ee])

    # ------------------------------------------------------------------ drawing

    def _ensure_surfaces(self) -> None:
        pygame = self._pygame
        size = (self.screen_size, self.screen_size)
        if self.screen is None:
            if self.render_mode == "human":
                pygame.display.init()
                self._display_open = True
                self.screen = pygame.display.set_mode(size)
                pygame.display.set_caption("fsmc-gym: two-link arm")
            else:
                self.screen = pygame.Surface(size)
        if self.clock is None:
            self.clock = pygame.time.Clock()
        if self._background is None:
            bg = pygame.Surface(size)
            bg.fill(self.BACKGROUND)
            if len(self.path_xy) >= 2:
                pts = [tuple(p) for p in self.world_to_screen(self.path_xy).tolist()]
                pygame.draw.aalines(bg, self.PATH_COLOR, False, pts)
            self._background = bg

    def _draw_link(self, surf: Any, p0: np.ndarray, p1: np.ndarray, color: Color) -> None:
        d = p1 - p0
        length = float(np.hypot(d[0], d[1]))
        if length < 1e-9:
            return
        n = np.array([-d[1], d[0]]) * (self._link_half_width / length)
        corners = [tuple(c) for c in np.array([p0 + n, p1 + n, p1 - n, p0 - n]).tolist()]
        self._gfxdraw.aapolygon(surf, corners, color)
        self._gfxdraw.filled_polygon(surf, corners, color)

    def _disc(self, surf: Any, p: np.ndarray, r: int, color: Color) -> None:
        x, y = int(round(p[0])), int(round(p[1]))
        self._gfxdraw.aacircle(surf, x, y, r, color)
        self._gfxdraw.filled_circle(surf, x, y, r, color)

    def draw(self, q: np.ndarray, trace_xy: np.ndarray, x_ref: np.ndarray) -> np.ndarray | None:
        """Draw one frame.

        Args:
            q: joint angles ``(2,)`` [rad]; ``q1`` from the base x axis, ``q2`` relative to link 1.
            trace_xy: ``(K, 2)`` recent end-effector positions [m] (may be empty).
            x_ref: ``(2,)`` current reference point [m].

        Returns:
            An ``(H, W, 3)`` uint8 array for ``"rgb_array"``; ``None`` for ``"human"``.
        """
        pygame = self._pygame
        self._ensure_surfaces()
        surf = self.screen
        surf.blit(self._background, (0, 0))

        trace = np.asarray(trace_xy, dtype=np.float64).reshape(-1, 2)
        trace = trace[np.all(np.isfinite(trace), axis=1)]
        if len(trace) >= 2:
            pts = [tuple(p) for p in self.world_to_screen(trace).tolist()]
            pygame.draw.lines(surf, self.TRACE_COLOR, False, pts, self._trace_width)

        base, elbow, ee = self.world_to_screen(self.joint_positions(q))
        self._draw_link(surf, base, elbow, self.LINK1_COLOR)
        self._draw_link(surf, elbow, ee, self.LINK2_COLOR)
        self._disc(surf, elbow, self._joint_radius, self.JOINT_COLOR)
        self._disc(surf, ee, self._ee_radius, self.LINK2_COLOR)

        h = self._base_half
        bx, by = int(round(base[0])), int(round(base[1]))
        pygame.draw.rect(surf, self.BASE_COLOR, pygame.Rect(bx - h, by - h, 2 * h + 1, 2 * h + 1))

        ref = np.asarray(x_ref, dtype=np.float64).reshape(-1)[:2]
        if ref.shape == (2,) and np.all(np.isfinite(ref)):
            self._disc(surf, self.world_to_screen(ref), self._ref_radius, self.REF_COLOR)

        if self.render_mode == "human":
            pygame.event.pump()
            self.clock.tick(self.metadata_fps)
            pygame.display.flip()
            return None
        # row-major RGB bytes -> (H, W, 3); ~10x faster than surfarray.array3d + transpose
        buf = pygame.image.tobytes(surf, "RGB")
        n = self.screen_size
        return np.frombuffer(buf, dtype=np.uint8).reshape(n, n, 3).copy()

    def close(self) -> None:
        """Release the window (if any). Safe to call repeatedly; a later draw reopens it."""
        if self._display_open:
            self._pygame.display.quit()
            self._display_open = False
        self.screen = None
        self.clock = None
        self._background = None

    def __del__(self) -> None:  # pragma: no cover - best effort
        try:
            self.close()
        except Exception:
            pass
