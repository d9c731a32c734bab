"""The net overlay's 3D strokes record no depth where nothing drawn after them reads it.

- A shown control net (a B-spline surface, its dashed rows and columns and its points,
  perspective) draws the same picture through ``Renderer.draw`` (nothing after the layers
  reads the depth buffer: the nets' depth pass is skipped) as with a depth-tested layer
  drawn after it (the depth pass kept): tolerance 1/255 per channel on every pixel, a
  diff image on failure.
- `points_box` (the box the line stage takes its float64 origin from, fast) is numpy's
  min and max of the points.
- Where something drawn later does read it, the depth is still recorded: a nearer stroke
  hides a farther one drawn after it, in a later layer and in the same layer.
"""

from __future__ import annotations

import numpy as np
from PIL import Image

from viewer.camera import look_at, perspective
from viewer.gl.lines import points_box
from viewer.gl.renderer import Renderer
from viewer.layers import Layer, Polylines, Style
from viewer.scene import Camera, Overlays, Scene, SurfaceSpec

SIZE = (240, 180)
WHITE = (1.0, 1.0, 1.0)
BLACK = (0.0, 0.0, 0.0, 1.0)
RED = (0.9, 0.1, 0.1, 1.0)


def _picture(ctx, draw, size=SIZE) -> np.ndarray:
    """(height, width, 3) uint8 of what ``draw()`` puts in a fresh target (cleared white,
    alpha 0, depth 1), one sample a pixel as the window."""
    previous = ctx.detect_framebuffer()
    color = ctx.renderbuffer(size, 4)
    depth = ctx.depth_renderbuffer(size)
    target = ctx.framebuffer([color], depth)
    try:
        target.use()
        ctx.viewport = (0, 0, *size)
        target.clear(*WHITE, 0.0, depth=1.0)
        draw()
        data = np.frombuffer(target.read(components=3, alignment=1), dtype=np.uint8)
    finally:
        previous.use()
        for obj in (target, depth, color):
            obj.release()
    return data.reshape(size[1], size[0], 3)[::-1]


def _net_scene() -> Scene:
    t = np.linspace(0.0, 7.0, 8)
    x, y = np.meshgrid(t, t, indexing="ij")
    net = np.stack([x, y, 0.6 * np.sin(x) * np.cos(0.8 * y)], axis=-1)
    camera = Camera(mode="3d", eye=(3.5, -6.0, 8.0), target=(3.5, 3.5, 0.0), up=(0, 0, 1),
                    fov=45.0)
    return Scene(size=SIZE, camera=camera, overlays=Overlays(grid=False, axes=False),
                 surfaces=[SurfaceSpec("b-spline", net, show_net=True, color="#c9a66b")])


def test_the_net_without_its_depth_pass_draws_the_same_picture(gl_ctx, tmp_path):
    scene = _net_scene()
    renderer = Renderer(gl_ctx)
    try:
        skipped = _picture(gl_ctx, lambda: renderer.draw(scene, SIZE))
        # A depth-tested layer after the nets reads their depth: the depth pass is kept.
        reader = Layer("reads the depth", [], depth_test=True)
        kept = _picture(gl_ctx, lambda: renderer.draw(scene, SIZE, overlays=[reader]))
    finally:
        renderer.release()
    dark = (kept < 100).all(axis=2)
    assert dark.sum() > 300, "the net's lines and points are drawn"
    difference = np.abs(skipped.astype(int) - kept.astype(int)).max(axis=2)
    if (difference > 1).any():
        Image.fromarray(np.where(difference > 1, 255, 0).astype(np.uint8)).save(
            tmp_path / "net-depth-pass-diff.png")
        raise AssertionError(f"{(difference > 1).sum()} pixels differ by more than 1/255 "
                             f"(diff image: {tmp_path / 'net-depth-pass-diff.png'})")


def _crossing() -> tuple[np.ndarray, Polylines, Polylines, tuple[int, int]]:
    """A red stroke near the eye across a black one farther away, and the pixel (row,
    column) where they cross."""
    mvp = perspective(40.0, SIZE[0] / SIZE[1], 0.1, 100.0) @ look_at((0, 0, 10), (0, 0, 0),
                                                                      (0, 1, 0))
    near = Polylines([np.array([[-3.0, 0.0, 1.0], [3.0, 0.0, 1.0]])], [False], Style(RED, 6.0))
    far = Polylines([np.array([[0.0, -3.0, -1.0], [0.0, 3.0, -1.0]])], [False],
                    Style(BLACK, 6.0))
    return mvp, near, far, (SIZE[1] // 2, SIZE[0] // 2)


def test_a_stroke_drawn_after_in_a_later_layer_is_hidden_by_a_nearer_one(gl_ctx):
    mvp, near, far, (row, column) = _crossing()
    renderer = Renderer(gl_ctx)
    layers = [Layer("near", [near], depth_test=True), Layer("far", [far], depth_test=True)]
    try:
        image = _picture(gl_ctx, lambda: renderer.draw_layers(layers, mvp, SIZE,
                                                              keep_depth=False))
    finally:
        renderer.release()
    assert image[row, column, 0] > 200 and image[row, column, 1] < 60, \
        f"the nearer red stroke stays on top at the crossing, got {image[row, column]}"
    assert (image[row + 30, column] < 60).all(), "the farther black stroke shows elsewhere"


def test_a_stroke_drawn_after_in_the_same_layer_is_hidden_by_a_nearer_one(gl_ctx):
    mvp, near, far, (row, column) = _crossing()
    renderer = Renderer(gl_ctx)
    layers = [Layer("both", [near, far], depth_test=True)]
    try:
        image = _picture(gl_ctx, lambda: renderer.draw_layers(layers, mvp, SIZE,
                                                              keep_depth=False))
    finally:
        renderer.release()
    assert image[row, column, 0] > 200 and image[row, column, 1] < 60, \
        f"the nearer red stroke stays on top at the crossing, got {image[row, column]}"
    assert (image[row + 30, column] < 60).all(), "the farther black stroke shows elsewhere"


def test_points_box_is_the_points_lowest_and_highest_coordinates():
    """Against numpy's own reductions, for 2D and 3D points, one point and many."""
    rng = np.random.default_rng(7)
    for points in (rng.normal(size=(1, 3)), rng.normal(size=(5000, 3)) * 1e6,
                   rng.normal(size=(17, 2)), np.array([[1e9, -2.0], [1e9 + 2, 3.0]])):
        low, high = points_box(points)
        np.testing.assert_array_equal(low, points.min(axis=0))
        np.testing.assert_array_equal(high, points.max(axis=0))
