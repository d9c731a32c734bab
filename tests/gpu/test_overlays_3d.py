"""3D that reads as 3D (issue 10 item 2), by property: the ground grid lies in the ground
plane, the axis gizmo shows the world axes as the camera sees them, a nearer stroke cuts a
gap into a farther one (halos) but never into itself, strokes fade with depth, and tubes
are lit (shading varies across them) and solid (they hide what is behind them).

Reference images of the same helpers are in test_render_reference.py (``overlays-3d``,
``tubes-3d``); the scenes are in overlay_scenes.py.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from overlay_scenes import NOTHING, SIZE, knot_camera, trefoil, trefoil_scene, tubes_scene

from viewer.camera import project_to_pixels, view_projection
from viewer.export.svg import scene_to_svg
from viewer.gl.renderer import Renderer
from viewer.layers import (
    CurvePrimitive,
    OverlayStyle,
    Segments,
    Text,
    build_layers,
    depth_fade_factor,
    halo_width,
    window_depth,
)
from viewer.scene import Camera, CurveSpec, Overlays, Scene, parse_color

WHITE = np.array([255, 255, 255])


@pytest.fixture(scope="module")
def renderer(gl_ctx):
    renderer = Renderer(gl_ctx)
    yield renderer
    renderer.release()


def pixels_of(image) -> np.ndarray:
    """(height, width, 3) int array, row 0 at the top."""
    return np.asarray(image, dtype=np.int32)


def at(image: np.ndarray, pixel: np.ndarray) -> np.ndarray:
    """The colour at window pixel (x right, y up)."""
    x, y = (int(np.floor(v)) for v in pixel)
    return image[SIZE[1] - 1 - y, x]


def layer(scene: Scene, name: str):
    return next((x for x in build_layers(scene, scene.size) if x.name == name), None)


# ------------------------------------------------------------------------- grid


def test_grid_lies_in_the_ground_plane_under_the_keys():
    scene = trefoil_scene()
    grid = layer(scene, "grid")
    assert grid is not None and grid.depth_test
    (lines,) = grid.primitives
    curve = scene.curves[0].to_curve().sample(64)
    ends = np.concatenate([lines.starts, lines.ends])
    # up = +z: the ground is one plane z = const under the whole curve (not only its keys:
    # Catmull-Rom overshoots them), spanning the curve's x and y.
    assert len(np.unique(ends[:, 2])) == 1
    floor = ends[0, 2]
    assert floor <= curve[:, 2].min() <= floor + 0.1 * np.ptp(curve[:, 2])
    assert (ends[:, :2].min(axis=0) <= curve[:, :2].min(axis=0)).all()
    assert (ends[:, :2].max(axis=0) >= curve[:, :2].max(axis=0)).all()
    # Lines along x and along y, a nice step apart.
    steps = np.unique(np.round(np.diff(np.unique(lines.starts[:, 0])), 9))
    assert len(steps) == 1 and steps[0] in (0.5, 1.0, 2.0, 2.5, 5.0)


def test_grid_follows_the_camera_up_axis():
    points = trefoil()[:, [0, 2, 1]]  # the knot lying in x-z, y up
    scene = Scene(size=SIZE, camera=Camera(mode="3d", eye=(4.5, 6.0, 7.5), up=(0.0, 1.0, 0.0)),
                  overlays=Overlays(**NOTHING),
                  curves=[CurveSpec("catmull-rom", points, closed=True)])
    (lines,) = layer(scene, "grid").primitives
    heights = np.concatenate([lines.starts, lines.ends])[:, 1]
    assert len(np.unique(heights)) == 1
    assert heights[0] <= scene.curves[0].to_curve().sample(64)[:, 1].min()


def test_grid_pixels_lie_inside_the_projected_ground_rectangle(renderer):
    scene = trefoil_scene(halo=False, axes=False, legend=False)
    with_grid = pixels_of(renderer.render_image(scene))
    without = pixels_of(renderer.render_image(replace(scene, overlays=replace(
        scene.overlays, grid=False))))
    changed = np.argwhere(np.abs(with_grid - without).max(axis=-1) > 8)
    assert len(changed) > 500, "no grid drawn"
    (lines,) = layer(scene, "grid").primitives
    corners = np.concatenate([lines.starts, lines.ends])
    pixels, _ = project_to_pixels(corners, view_projection(scene.camera, SIZE), SIZE)
    rows = SIZE[1] - 1 - changed[:, 0]
    # Every changed pixel is within 2 px of the projected rectangle's bounding box; and
    # the grid only darkens (it is under the curve, in a light grey).
    low, high = pixels.min(axis=0) - 2, pixels.max(axis=0) + 2
    assert (changed[:, 1] >= low[0]).all() and (changed[:, 1] <= high[0]).all()
    assert (rows >= low[1]).all() and (rows <= high[1]).all()
    assert (with_grid.sum(axis=-1) <= without.sum(axis=-1) + 3).all()


def test_no_grid_or_gizmo_in_2d_unless_asked():
    scene = Scene.demo()
    assert layer(scene, "grid") is None and layer(scene, "axes") is None
    assert layer(replace(scene, overlays=replace(scene.overlays, grid=True)), "grid") is None


# ------------------------------------------------------------------------- gizmo


def test_gizmo_arms_point_where_the_world_axes_project(renderer):
    scene = trefoil_scene()
    gizmo = layer(scene, "axes")
    assert gizmo.space == "pixels"
    arms = {tuple(p.style.color): p for p in gizmo.primitives if isinstance(p, Segments)}
    labels = {p.text: p for p in gizmo.primitives if isinstance(p, Text)}
    assert sorted(labels) == ["x", "y", "z"]
    mvp = view_projection(scene.camera, SIZE)
    origin = project_to_pixels(np.zeros((1, 3)), mvp, SIZE)[0][0]
    image = pixels_of(renderer.render_image(scene))
    for axis, color in enumerate(OverlayStyle.gizmo_colors):
        arm = arms[color]
        direction = (arm.ends - arm.starts)[0]
        tip = project_to_pixels(np.eye(3)[axis][None] * 0.5, mvp, SIZE)[0][0]
        seen = tip - origin
        # The arm points the way the axis goes on screen (within a few degrees).
        cosine = direction @ seen / (np.linalg.norm(direction) * np.linalg.norm(seen))
        assert cosine > 0.99, (axis, cosine)
        middle = (arm.starts + 0.6 * (arm.ends - arm.starts))[0]
        drawn = at(image, middle)
        assert np.abs(drawn - np.array(color[:3]) * 255).max() < 40, (axis, drawn)


# ------------------------------------------------------------------------- halos


def crossing_scene(halo: bool, near_recedes: bool = False) -> Scene:
    """A far vertical stroke behind a near horizontal one, crossing at the origin."""
    near_z = (np.array([-1.0, 1.0]) if near_recedes else np.zeros(2)) + 1.0
    near = np.c_[np.linspace(-1.5, 1.5, 4), np.zeros(4), np.linspace(*near_z, 4)]
    far = np.c_[np.zeros(4), np.linspace(-1.5, 1.5, 4), np.full(4, -1.0)]
    camera = Camera(mode="3d", eye=(0.0, 0.0, 8.0), target=(0.0, 0.0, 0.0), up=(0.0, 1.0, 0.0),
                    fov=30.0)
    return Scene(size=SIZE, background="#ffffff", camera=camera,
                 overlays=Overlays(**NOTHING, grid=False, axes=False, depth_fade=False,
                                   halo=halo),
                 curves=[CurveSpec("bezier", far, width=4.0, color="#000000"),
                         CurveSpec("bezier", near, width=4.0, color="#d62728")])


def test_a_near_stroke_cuts_a_gap_into_a_far_one(renderer):
    centre = np.array(SIZE) / 2
    gap = halo_width(4.0, OverlayStyle()) / 2   # 4 px of halo from the near stroke's axis
    # Along the far (vertical, black) stroke, just above and below the near one.
    beside = [centre + [0.0, d] for d in (-gap + 0.8, -2.9, 2.9, gap - 0.8)]
    away = [centre + [0.0, d] for d in (-20.0, 20.0)]
    with_halo = pixels_of(renderer.render_image(crossing_scene(True), samples=0))
    without = pixels_of(renderer.render_image(crossing_scene(False), samples=0))
    for pixel in beside:
        assert at(without, pixel).max() < 100, "the far stroke is there without halos"
        assert at(with_halo, pixel).min() > 200, f"no gap at {pixel - centre}"
    for pixel in away:
        assert at(with_halo, pixel).max() < 100, "the far stroke is whole away from the crossing"
    # The near stroke itself is whole, and drawn over the crossing.
    red = np.array([214, 39, 40])
    for x in np.linspace(-60, 60, 25):
        assert np.abs(at(with_halo, centre + [x, 0.0]) - red).max() < 30


def test_a_halo_never_cuts_its_own_stroke_where_it_recedes_steeply(renderer):
    """The near stroke runs 2 units deep across the picture; its own halo, offset back by
    its depth slope, must not hide a pixel of it."""
    scene = crossing_scene(True, near_recedes=True)
    image = pixels_of(renderer.render_image(scene, samples=0))
    reference = pixels_of(renderer.render_image(replace(scene, curves=scene.curves[1:]),
                                                samples=0))
    spec = scene.curves[1]
    samples = spec.to_curve().sample(64)
    pixels, _ = project_to_pixels(samples, view_projection(scene.camera, SIZE), SIZE)
    red = np.array([214, 39, 40])
    for pixel in pixels[2:-2]:
        assert np.abs(at(image, pixel) - red).max() < 30, pixel
        assert np.abs(at(reference, pixel) - red).max() < 30, pixel


def test_the_knot_crossings_show_over_and_under(renderer):
    plain = {"grid": False, "axes": False, "legend": False, "depth_fade": False}
    with_halo = pixels_of(renderer.render_image(trefoil_scene(**plain)))
    without = pixels_of(renderer.render_image(trefoil_scene(**plain, halo=False)))
    # Halos only ever paint background: pixels get lighter, and some do by a lot (the gaps
    # at the three crossings).
    lighter = with_halo.sum(axis=-1) - without.sum(axis=-1)
    assert lighter.min() >= -6
    gaps = np.argwhere(lighter > 200)
    assert len(gaps) > 30
    # In three places: the gaps are not one smudge.
    assert np.ptp(gaps, axis=0).max() > 40


def test_svg_keeps_the_halos_under_the_curves():
    svg = scene_to_svg(trefoil_scene())
    assert svg.index('id="halos"') < svg.index('id="curves"')


# ------------------------------------------------------------------------- depth fade


def receding_scene(fade: bool | None) -> Scene:
    points = np.c_[np.zeros(4), np.linspace(-1.0, 6.0, 4), np.zeros(4)]
    camera = Camera(mode="3d", eye=(0.0, -4.0, 1.5), target=(0.0, 2.0, 0.0), up=(0.0, 0.0, 1.0),
                    fov=50.0)
    return Scene(size=SIZE, background="#ffffff", camera=camera,
                 overlays=Overlays(**NOTHING, grid=False, axes=False, halo=False,
                                   depth_fade=fade),
                 curves=[CurveSpec("bezier", points, width=8.0, color="#000000")])


def test_strokes_fade_with_depth_as_the_layer_says(renderer):
    scene = receding_scene(None)
    curves = layer(scene, "curves")
    strength, near, far = curves.depth_fade
    assert strength == OverlayStyle.depth_fade and 0 < near < far < 1
    faded = pixels_of(renderer.render_image(scene, samples=0))
    plain = pixels_of(renderer.render_image(receding_scene(False), samples=0))
    mvp = view_projection(scene.camera, SIZE)
    for y in (-0.6, 1.5, 3.5, 5.5):
        point = np.array([[0.0, y, 0.0]])
        pixel = project_to_pixels(point, mvp, SIZE)[0][0]
        expected = 255 * (1 - depth_fade_factor(window_depth(point, mvp), curves.depth_fade))
        assert at(plain, pixel).max() < 10
        # NB: within 4 % of full scale: the quad's depth is the line piece's, not the point's.
        np.testing.assert_allclose(at(faded, pixel), expected[0], atol=10)


def test_depth_fade_is_off_in_2d_and_when_asked():
    assert layer(receding_scene(False), "curves").depth_fade is None
    assert all(x.depth_fade is None for x in build_layers(Scene.demo(), (300, 200)))


def test_svg_fades_the_far_pieces_toward_the_background():
    import xml.etree.ElementTree as ET

    root = ET.fromstring(scene_to_svg(receding_scene(None)))
    group = next(g for g in root.iter("{http://www.w3.org/2000/svg}g")
                 if g.get("id") == "curves")
    greys = [int(p.get("stroke")[1:3], 16) for p in group]
    assert len(greys) > 4 and greys == sorted(greys)       # lighter with distance
    assert greys[0] <= 10 and greys[-1] >= 255 * OverlayStyle.depth_fade - 12


# ------------------------------------------------------------------------- tubes


def test_tubes_are_shaded_across(renderer):
    scene = tubes_scene(grid=False, axes=False, legend=False)
    (curve,) = [p for p in layer(scene, "curves").primitives if isinstance(p, CurvePrimitive)]
    assert curve.tube > 0
    image = pixels_of(renderer.render_image(scene))
    flat = pixels_of(renderer.render_image(replace(scene, overlays=replace(
        scene.overlays, tubes=False, halo=False))))
    mvp = view_projection(scene.camera, SIZE)
    spline = scene.curves[0].to_curve()
    t = np.linspace(0.2, spline.segments - 0.2, 40)
    centres, _ = project_to_pixels(spline.evaluate(t), mvp, SIZE)
    tangents, _ = project_to_pixels(spline.evaluate(t + 1e-3), mvp, SIZE)
    blue = np.array(parse_color("#1f77b4")[:3])
    spreads, flat_spreads = [], []
    for centre, ahead in zip(centres, tangents, strict=True):
        direction = (ahead - centre) / np.linalg.norm(ahead - centre)
        normal = np.array([-direction[1], direction[0]])
        offsets = np.linspace(-4, 4, 9)
        across = np.array([at(image, centre + s * normal) for s in offsets])
        brightness = across.sum(axis=-1)
        spreads.append(brightness.max() - brightness.min())
        stroke = np.array([at(flat, centre + s * normal) for s in offsets]).sum(axis=-1)
        flat_spreads.append(stroke.max() - stroke.min())
        # Shades of the curve's colour: blue dominates wherever the tube is lit.
        lit = across[across.sum(axis=-1) < 700]
        if len(lit):
            assert (lit[:, 2] >= lit[:, 0]).all()
    assert blue[2] > blue[0]
    # The stroke is one flat colour across (where nothing crosses it); the tube is shaded.
    assert np.median(flat_spreads) < 10
    assert np.median(spreads) > 40, "a flat band, not a lit tube"


def test_tubes_are_solid_and_hide_what_is_behind(renderer):
    behind = CurveSpec("bezier", np.c_[np.zeros(4), np.linspace(-1.5, 1.5, 4), np.full(4, -1.0)],
                       width=3.0, color="#000000")
    front = CurveSpec("bezier", np.c_[np.linspace(-1.5, 1.5, 4), np.zeros(4), np.full(4, 1.0)],
                      width=20.0, color="#2ca02c")
    camera = Camera(mode="3d", eye=(0.0, 0.0, 8.0), up=(0.0, 1.0, 0.0), fov=30.0)
    scene = Scene(size=SIZE, camera=camera, curves=[behind, front],
                  overlays=Overlays(**NOTHING, grid=False, axes=False, depth_fade=False,
                                    tubes=True))
    image = pixels_of(renderer.render_image(scene))
    centre = np.array(SIZE) / 2
    for dy in (-3.0, 0.0, 3.0):      # inside the tube's silhouette: green, never black
        colour = at(image, centre + [0.0, dy])
        assert colour[1] > colour[0] + 40 and colour.max() > 60
    assert at(image, centre + [0.0, 40.0]).max() < 60  # the far stroke away from the tube


def test_tubes_and_strokes_share_one_batch_and_gl_objects_stay_steady(gl_ctx):
    """Switching a window between 2D, 3D, tubes and legends makes no GL objects."""
    renderer = Renderer(gl_ctx)
    try:
        pictures = [Scene.demo(), trefoil_scene(), tubes_scene(), Scene.demo()]
        fbo = gl_ctx.simple_framebuffer((160, 120), components=4)
        depth = gl_ctx.depth_renderbuffer((160, 120))
        target = gl_ctx.framebuffer(fbo.color_attachments, depth)
        counts = []
        try:
            target.use()
            for scene in pictures * 2:
                renderer.draw(scene, (160, 120))
                counts.append((len(renderer.batch._vaos), renderer.batch.records is not None))
        finally:
            gl_ctx.detect_framebuffer(0).use()
            for obj in (target, depth, fbo):
                obj.release()
        assert len(set(counts[1:])) == 1, counts
    finally:
        renderer.release()


def test_tubes_need_3d():
    scene = replace(Scene.demo(), overlays=replace(Scene.demo().overlays, tubes=True))
    assert all(p.tube == 0 for p in layer(scene, "curves").primitives)
    assert layer(trefoil_scene(tubes=True), "halos") is None   # tubes hide by themselves
    assert camera_distance_radius() > 0


def camera_distance_radius() -> float:
    scene = tubes_scene()
    (curve,) = layer(scene, "curves").primitives
    camera = knot_camera()
    distance = np.linalg.norm(np.subtract(camera.target, camera.eye))
    pixel = 2 * distance * np.tan(np.radians(camera.fov) / 2) / SIZE[1]
    np.testing.assert_allclose(curve.tube, 0.5 * 12.0 * pixel)
    return curve.tube


# ------------------------------------------------------------------ issue 17: cracks, fade


def _gallery_trefoil(**overlays) -> Scene:
    """docs/gallery/trefoil_knot.json's knot: 24 Catmull-Rom keys, 640 x 480, perspective."""
    return Scene(size=(640, 480), background="#ffffff",
                 camera=Camera(mode="3d", eye=(4.6, -7.8, 6.2), target=(0.0, 0.0, -0.4),
                               up=(0.0, 0.0, 1.0), fov=40.0),
                 overlays=Overlays(**{**NOTHING, "grid": False, "axes": False,
                                      "depth_fade": False, **overlays}),
                 curves=[CurveSpec("catmull-rom", trefoil(24), closed=True, color="#1f77b4",
                                   width=4.0)])


def _uncrossed_core(scene: Scene) -> tuple[np.ndarray, np.ndarray]:
    """(rows, cols) of the pixels within 1 px of the curve's axis that no nearer part of
    the curve passes within a halo's reach of: the stroke must be whole there."""
    from scipy.spatial import cKDTree

    spec = scene.curves[0]
    curve = spec.to_curve()
    t = np.linspace(0, curve.segments, 8000, endpoint=False)
    points = curve(t)
    mvp = view_projection(scene.camera, scene.size)
    pixels, _ = project_to_pixels(points, mvp, scene.size)
    depth = window_depth(points, mvp)
    tree = cKDTree(pixels)
    # A sample is crossed where a nearer piece of the curve, not its own neighbourhood,
    # passes within the halo's reach (plus a pixel).
    reach = halo_width(spec.width, OverlayStyle()) / 2 + 2.0
    pairs = tree.query_pairs(reach, output_type="ndarray")
    lap = np.abs(t[pairs[:, 0]] - t[pairs[:, 1]])
    pairs = pairs[np.minimum(lap, curve.segments - lap) > 0.5]
    crossed = np.zeros(len(t), dtype=bool)
    farther = np.where(depth[pairs[:, 0]] > depth[pairs[:, 1]], pairs[:, 0], pairs[:, 1])
    crossed[farther] = True
    width, height = scene.size
    rows, cols = np.mgrid[0:height, 0:width]
    centres = np.c_[cols.ravel() + 0.5, height - rows.ravel() - 0.5]
    distance, nearest = tree.query(centres, distance_upper_bound=2.0)
    chosen = np.flatnonzero((distance <= 1.0) & ~crossed[np.minimum(nearest, len(t) - 1)])
    return rows.ravel()[chosen], cols.ravel()[chosen]


def test_halos_leave_the_knots_strokes_whole_where_nothing_crosses(renderer):
    # Issue 17: the halo, tessellated coarser than its stroke, came in front of it where
    # the curve bends in depth: a 1 px crack across the nearest stroke at a segment join.
    scene = _gallery_trefoil()
    image = pixels_of(renderer.render_image(scene))
    rows, cols = _uncrossed_core(scene)
    assert len(rows) > 2000
    blue = np.array(parse_color("#1f77b4")[:3]) * 255
    off = np.abs(image[rows, cols] - blue).max(axis=1)
    assert (off > 60).sum() == 0, list(zip(cols[off > 60], rows[off > 60], strict=True))
    # The halos did cut the crossings (the check is not vacuous).
    plain = pixels_of(renderer.render_image(_gallery_trefoil(halo=False)))
    assert ((image.sum(axis=-1) - plain.sum(axis=-1)) > 200).sum() > 30


def inside_scene(fade: bool | None = None) -> Scene:
    """A closed loop around the eye, seen from inside: keys all around, some behind."""
    angle = np.linspace(0, 2 * np.pi, 16, endpoint=False)
    keys = np.c_[6 * np.cos(angle) + 2.0, 4 * np.sin(angle), 0.4 * np.sin(3 * angle)]
    camera = Camera(mode="3d", eye=(0.0, 0.0, 0.6), target=(5.0, 0.0, 0.0),
                    up=(0.0, 0.0, 1.0), fov=60.0)
    return Scene(size=SIZE, background="#ffffff", camera=camera,
                 overlays=Overlays(**NOTHING, grid=False, axes=False, halo=False,
                                   depth_fade=fade),
                 curves=[CurveSpec("catmull-rom", keys, closed=True, width=6.0,
                                   color="#000000")])


def test_depth_fade_spans_what_is_visible_from_inside_a_closed_curve(renderer):
    # Issue 17: with the eye inside the loop the fade ran over every key in front of the
    # eye, most of them outside the picture: the whole visible curve came out grey.
    scene = inside_scene()
    strength, near, far = layer(scene, "curves").depth_fade
    curve = scene.curves[0].to_curve()
    points = curve.sample(64)
    mvp = view_projection(scene.camera, SIZE)
    pixels, w = project_to_pixels(points, mvp, SIZE)
    depth = window_depth(points, mvp)
    seen = (w > 0) & (pixels > 4).all(axis=1) & (pixels < np.array(SIZE) - 4).all(axis=1)
    assert seen.sum() > 20
    nearest, farthest = np.argmin(np.where(seen, depth, np.inf)), \
        np.argmax(np.where(seen, depth, -np.inf))
    assert near == pytest.approx(depth[nearest], abs=2e-3)
    assert far == pytest.approx(depth[farthest], abs=2e-3)
    image = pixels_of(renderer.render_image(scene, samples=0))
    assert at(image, pixels[nearest]).max() < 40                       # full colour
    assert at(image, pixels[farthest]).min() > 255 * strength - 50     # faded
