"""Tests of fsmc_gym.rendering.ArmRenderer (headless; skipped without pygame)."""

from __future__ import annotations

import os
import sys
import time

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import numpy as np
import pytest

pytest.importorskip("pygame")

from gymnasium.error import DependencyNotInstalled

from fsmc_gym.rendering import ArmRenderer

L1, L2 = 1.0, 0.8
SIZE = 500
WHITE = np.array([255, 255, 255], dtype=np.uint8)


def _circle_path(n: int = 200, c=(0.9, 0.3), r: float = 0.4) -> np.ndarray:
    t = np.linspace(0.0, 2.0 * np.pi, n)
    return np.stack([c[0] + r * np.cos(t), c[1] + r * np.sin(t)], axis=1)


def _expected_pixel(r: ArmRenderer, xy) -> tuple[int, int]:
    """(row, col) of world point xy, computed independently of the renderer's helpers."""
    bound = max(L1 + L2, float(np.max(np.abs(r.path_xy)))) * (1.0 + ArmRenderer.MARGIN)
    scale = SIZE / (2.0 * bound)
    col = SIZE / 2.0 + scale * xy[0]
    row = SIZE / 2.0 - scale * xy[1]  # y up
    return int(round(row)), int(round(col))


def _fk(q):
    q1, q2 = q
    elbow = np.array([L1 * np.cos(q1), L1 * np.sin(q1)])
    ee = elbow + L2 * np.array([np.cos(q1 + q2), np.sin(q1 + q2)])
    return elbow, ee


@pytest.fixture
def renderer():
    r = ArmRenderer("rgb_array", L1, L2, _circle_path(), screen_size=SIZE)
    yield r
    r.close()


def test_rgb_array_shape_dtype_and_not_constant(renderer):
    q = np.array([0.4, 0.7])
    _, ee = _fk(q)
    trace = ee + 0.05 * np.stack([np.linspace(-1, 0, 20), np.linspace(-1, 0, 20)], axis=1)
    img = renderer.draw(q, trace, np.array([0.9, 0.7]))
    assert isinstance(img, np.ndarray)
    assert img.shape == (SIZE, SIZE, 3)
    assert img.dtype == np.uint8
    assert img.min() != img.max()
    # mostly white background
    assert np.mean(np.all(img == WHITE, axis=-1)) > 0.8


@pytest.mark.parametrize("q", [(0.4, 0.7), (-1.2, 1.9), (2.5, -0.6), (np.pi, 0.0)])
def test_geometry_end_effector_and_link_midpoints(renderer, q):
    q = np.array(q)
    elbow, ee = _fk(q)
    # reference point far from the arm so it cannot hide the end effector
    x_ref = -ee
    img = renderer.draw(q, np.zeros((0, 2)), x_ref)

    row, col = _expected_pixel(renderer, ee)
    assert tuple(img[row, col]) == ArmRenderer.LINK2_COLOR

    row, col = _expected_pixel(renderer, 0.5 * (elbow + ee))
    assert tuple(img[row, col]) == ArmRenderer.LINK2_COLOR

    row, col = _expected_pixel(renderer, 0.5 * elbow)
    assert tuple(img[row, col]) == ArmRenderer.LINK1_COLOR

    row, col = _expected_pixel(renderer, elbow)
    assert tuple(img[row, col]) == ArmRenderer.JOINT_COLOR

    row, col = _expected_pixel(renderer, np.zeros(2))
    assert tuple(img[row, col]) == ArmRenderer.BASE_COLOR

    row, col = _expected_pixel(renderer, x_ref)
    assert tuple(img[row, col]) == ArmRenderer.REF_COLOR


def test_y_axis_points_up(renderer):
    # arm straight up: the end effector is in the upper half of the image (small row index)
    img = renderer.draw(np.array([np.pi / 2, 0.0]), np.zeros((0, 2)), np.array([0.0, -1.0]))
    row, col = _expected_pixel(renderer, (0.0, L1 + L2))
    assert row < SIZE // 2
    assert tuple(img[row, col]) == ArmRenderer.LINK2_COLOR
    assert tuple(img[SIZE - row, col]) != ArmRenderer.LINK2_COLOR


def test_reachable_disc_fits(renderer):
    for q1 in np.linspace(-np.pi, np.pi, 16, endpoint=False):
        _, ee = _fk((q1, 0.0))
        row, col = _expected_pixel(renderer, ee)
        assert 0 <= row < SIZE and 0 <= col < SIZE
        px = renderer.world_to_screen(ee)
        assert 0 <= px[0] < SIZE and 0 <= px[1] < SIZE


def test_reference_path_and_trace_drawn(renderer):
    q = np.array([-2.0, 0.3])  # arm away from the path
    path_pt = renderer.path_xy[len(renderer.path_xy) // 4]
    img = renderer.draw(q, np.zeros((0, 2)), np.array([np.nan, np.nan]))
    row, col = _expected_pixel(renderer, path_pt)
    patch = img[row - 1 : row + 2, col - 1 : col + 2].reshape(-1, 3)
    assert np.any(np.any(patch != WHITE, axis=-1)), "reference path not drawn"
    assert not np.any(np.all(img == ArmRenderer.REF_COLOR, axis=-1)), "NaN ref must be skipped"

    trace = np.stack([np.linspace(-0.5, 0.5, 30), np.full(30, -1.2)], axis=1)
    img2 = renderer.draw(q, trace, np.array([0.0, 1.5]))
    row, col = _expected_pixel(renderer, (0.1, -1.2))
    assert tuple(img2[row, col]) == ArmRenderer.TRACE_COLOR


def test_changing_q_changes_image(renderer):
    trace = np.zeros((0, 2))
    ref = np.array([0.9, 0.3])
    a = renderer.draw(np.array([0.1, 0.2]), trace, ref)
    b = renderer.draw(np.array([0.8, -0.5]), trace, ref)
    c = renderer.draw(np.array([0.1, 0.2]), trace, ref)
    assert not np.array_equal(a, b)
    np.testing.assert_array_equal(a, c)  # deterministic, and the returned array is a copy


def test_robust_to_degenerate_inputs(renderer):
    img = renderer.draw(np.array([np.nan, np.inf]), np.full((5, 2), np.nan), np.array([1e9, -1e9]))
    assert img.shape == (SIZE, SIZE, 3)
    img = renderer.draw(np.array([0.0, 0.0]), np.array([[0.1, 0.1]]), np.array([0.0, 0.0]))
    assert img.shape == (SIZE, SIZE, 3)


def test_path_outside_reach_is_fitted():
    far = np.array([[3.0, 0.0], [0.0, -3.0]])
    r = ArmRenderer("rgb_array", L1, L2, far, screen_size=200)
    try:
        for p in far:
            px = r.world_to_screen(p)
            assert 0 <= px[0] < 200 and 0 <= px[1] < 200
        assert r.draw(np.zeros(2), np.zeros((0, 2)), far[0]).shape == (200, 200, 3)
    finally:
        r.close()


def test_empty_path_ok():
    r = ArmRenderer("rgb_array", L1, L2, np.zeros((0, 2)))
    assert r.draw(np.zeros(2), np.zeros((0, 2)), np.zeros(2)).shape == (500, 500, 3)
    r.close()


def test_human_mode_dummy_driver_returns_none():
    r = ArmRenderer("human", L1, L2, _circle_path())
    try:
        for k in range(3):
            out = r.draw(np.array([0.1 * k, 0.5]), _circle_path(10), np.array([0.9, 0.3]))
            assert out is None
    finally:
        r.close()
    r.close()
    # reopening after close works
    assert r.draw(np.zeros(2), np.zeros((0, 2)), np.zeros(2)) is None
    r.close()


def test_close_is_idempotent(renderer):
    renderer.close()  # before any draw
    renderer.draw(np.zeros(2), np.zeros((0, 2)), np.zeros(2))
    renderer.close()
    renderer.close()
    assert renderer.screen is None


def test_invalid_render_mode():
    with pytest.raises(ValueError):
        ArmRenderer("ansi", L1, L2, _circle_path())


def test_missing_pygame_raises_dependency_not_installed(monkeypatch):
    for name in [m for m in sys.modules if m == "pygame" or m.startswith("pygame.")]:
        monkeypatch.delitem(sys.modules, name)
    monkeypatch.setitem(sys.modules, "pygame", None)
    with pytest.raises(DependencyNotInstalled, match="fsmc-gym\\[render\\]"):
        ArmRenderer("rgb_array", L1, L2, _circle_path())


def test_draw_is_fast(renderer):
    q = np.array([0.3, 0.4])
    trace = _circle_path(100)
    ref = np.array([0.9, 0.3])
    renderer.draw(q, trace, ref)
    n = 20
    t0 = time.perf_counter()
    for _ in range(n):
        renderer.draw(q, trace, ref)
    per_frame = (time.perf_counter() - t0) / n
    assert per_frame < 0.05  # generous; typically ~1 ms
