"""``viewer.render`` through the document: a scene mutated between calls in every way a
user can is drawn exactly as a fresh renderer draws it; a moved key is repacked alone and
what it writes is what a whole repack writes; the editor's drag tells the batch its keys."""

from __future__ import annotations

import copy

import numpy as np
import pytest

import viewer
from splines.registry import KIND_NAMES
from viewer.app.editor import LEFT, Editor
from viewer.document import Document
from viewer.gl.batch import KEY_BYTES, CurveBatch, CurveStyle, pack_keys
from viewer.gl.renderer import Renderer
from viewer.scene import Camera, CurveSpec, Overlays, Scene

SIZE = (160, 120)


def _scene() -> Scene:
    rng = np.random.default_rng(11)
    return Scene(size=SIZE, camera=Camera(bounds=(0, 0, 160, 120)),
                 overlays=Overlays(control_points=True, control_graph=True), curves=[
        CurveSpec("catmull-rom", rng.uniform(10, 110, (6, 2)), alpha=0.5, width=2.0),
        CurveSpec("kochanek-bartels", rng.uniform(10, 110, (5, 2)),
                  tension=np.array([0.0, 0.2, -0.3, 0.1, 0.0]), color="#d62728"),
        CurveSpec("natural", rng.uniform(10, 110, (5, 2)), color="#2ca02c", width=3.0),
        CurveSpec("bezier", rng.uniform(10, 110, (7, 2)), color="#9467bd"),
        CurveSpec("b-spline", rng.uniform(10, 110, (6, 2)), closed=True),
    ])


def _mutations(scene: Scene) -> list[tuple[str, object]]:
    """(what, edit) pairs: every way of changing the plain data a user has."""
    extra = CurveSpec("cardinal", [[20, 20], [60, 100], [100, 30], [140, 90]], tension=0.3,
                      color="#ff7f0e")

    def write_key() -> None:
        scene.curves[0].points[3] = (80.0, 15.0)

    def write_two_curves() -> None:
        scene.curves[2].points[0, 1] += 9.0
        scene.curves[3].points[6] -= (5.0, 3.0)

    def write_end_key() -> None:
        scene.curves[1].points[-1] = (150.0, 110.0)

    def set_field(index: int, name: str, value: object):
        return lambda: setattr(scene.curves[index], name, value)

    def reorder() -> None:
        scene.curves.reverse()

    def replace_spec() -> None:
        spec = copy.deepcopy(scene.curves[1])
        spec.points = spec.points + 7.0
        scene.curves[1] = spec

    def new_list() -> None:
        scene.curves = scene.curves[:3]

    def per_key_tension() -> None:
        for spec in scene.curves:
            if spec.kind == "kochanek-bartels":
                spec.tension[2] = 0.8

    return [
        ("key written in place", write_key),
        ("keys of two curves", write_two_curves),
        ("an end key", write_end_key),
        ("colour", set_field(0, "color", "#17becf")),
        ("width", set_field(2, "width", 6.0)),
        ("alpha", set_field(0, "alpha", 1.0)),
        ("kind", set_field(3, "kind", "catmull-rom")),
        ("closed", set_field(2, "closed", True)),
        ("keys replaced", set_field(4, "points", np.array(
            [[20, 60], [60, 20], [100, 60], [60, 100], [40, 40.0]]))),
        ("per-key tension written in place", per_key_tension),
        ("append", lambda: scene.curves.append(extra)),
        ("insert", lambda: scene.curves.insert(0, copy.deepcopy(extra))),
        ("delete", lambda: scene.curves.pop(2)),
        ("reorder", reorder),
        ("replace a spec", replace_spec),
        ("overlay", lambda: setattr(scene.overlays, "control_points", False)),
        ("background", lambda: setattr(scene, "background", "#202020")),
        ("camera", lambda: setattr(scene, "camera", Camera(bounds=(-20, -10, 140, 110)))),
        ("a new list", new_list),
        ("nothing", lambda: None),
    ]


def test_every_mutation_between_renders_draws_what_a_fresh_renderer_draws(gl_ctx):
    scene = _scene()
    viewer.render(scene)
    for what, edit in _mutations(scene):
        edit()
        ours = np.asarray(viewer.render(scene))
        # NB: render() puts the caller's context (the session's) back current.
        fresh = Renderer(gl_ctx)
        try:
            expected = np.asarray(fresh.render_image(scene))
        finally:
            fresh.release()
        # NB: exact but for float32 rounding: a batch keeps a curve's upload origin
        # while its keys stay near it, where a fresh one takes the centre of its keys.
        differ = np.abs(ours.astype(int) - expected).max(axis=2)
        assert np.count_nonzero(differ) <= 4 and differ.max(initial=0) <= 2, \
            f"{what}: {np.count_nonzero(differ)} px, up to {differ.max()}"


def test_an_unchanged_scene_is_drawn_from_what_the_last_render_left(gl_ctx):
    scene = _scene()
    first = np.asarray(viewer.render(scene))
    from viewer.gl.renderer import _Offscreen

    renderer = _Offscreen.get().renderer
    uploaded = renderer.batch.bytes_uploaded
    layers = renderer._layers
    again = np.asarray(viewer.render(scene))
    assert (again == first).all()
    assert renderer.batch.bytes_uploaded == uploaded and renderer._layers is layers
    scene.curves[0].points[2] += (4.0, -3.0)
    viewer.render(scene)
    # The moved key and the end keys' records (phantom keys), nothing compared.
    assert 0 < renderer.batch.bytes_uploaded - uploaded <= 7 * KEY_BYTES


@pytest.mark.parametrize("kind", KIND_NAMES)
@pytest.mark.parametrize("closed", [False, True])
def test_repacking_the_moved_keys_writes_what_a_whole_repack_writes(gl_ctx, kind, closed):
    rng = np.random.default_rng(5)
    count = 13 if kind == "bezier" and not closed else 12
    fields = {"tangents": rng.normal(0, 5, (count, 2))} if kind == "hermite" else {}
    if kind == "kochanek-bartels":
        fields = {"tension": rng.uniform(-0.5, 0.5, count), "bias": 0.2}
    if kind == "catmull-rom":
        fields = {"alpha": 0.5}
    if kind == "natural" and closed:
        closed = False
    scene = Scene(curves=[
        CurveSpec("catmull-rom", rng.uniform(0, 100, (5, 2))),
        CurveSpec(kind, rng.uniform(0, 100, (count, 2)), closed=closed, **fields),
        CurveSpec("bezier", rng.uniform(0, 100, (4, 2)))])
    document = Document(scene)
    batch = CurveBatch(gl_ctx)
    styles = [CurveStyle((0, 0, 0, 1), 1.0)] * 3
    try:
        batch.sync(document.curves(), styles)
        for keys in ([0], [5], [count - 1], [1, count - 2], [3, 4, 6]):
            for key in keys:
                scene.curves[1].points[key] += rng.normal(0, 2, 2)
            changes = document.update()
            assert changes == {1: tuple(keys)}
            batch.sync(document.curves(), styles, changed=changes)
            whole = np.concatenate([pack_keys(c, i, o) for i, (c, o) in enumerate(
                zip(document.curves(), batch.origins, strict=True))])
            assert batch._keys.tobytes() == whole.tobytes(), keys
            assert batch.keys.read() == whole.tobytes()
    finally:
        batch.release()


def test_a_drag_in_the_editor_repacks_its_key_and_draws_what_a_fresh_renderer_draws(gl_ctx):
    x = np.linspace(10, 150, 200)
    scene = Scene(size=SIZE, camera=Camera(bounds=(0, 0, 160, 120)),
                  curves=[CurveSpec("catmull-rom", np.stack([x, 60 + 40 * np.sin(x / 9)], 1))])
    editor = Editor(scene)
    renderer = Renderer(gl_ctx)
    fresh = Renderer(gl_ctx)
    color = gl_ctx.renderbuffer(SIZE, components=4)
    depth = gl_ctx.depth_renderbuffer(SIZE)
    target = gl_ctx.framebuffer([color], depth)
    try:
        target.use()
        renderer.draw(scene, SIZE, document=editor.document, overlays=[editor.overlay_layer()])
        key = scene.curves[0].points[100]
        editor.mouse_down(float(key[0]), SIZE[1] - float(key[1]), LEFT, time=0.0)
        for step in range(1, 5):
            uploaded = renderer.batch.bytes_uploaded
            editor.mouse_move(float(key[0]) + step, SIZE[1] - float(key[1]) - 2 * step)
            target.use()
            renderer.draw(scene, SIZE, document=editor.document)
            written = renderer.batch.bytes_uploaded - uploaded
            # The first motion replaces the spec (undo keeps the old one): the whole curve.
            assert written <= (200 + 2) * KEY_BYTES if step == 1 else written <= 7 * KEY_BYTES
        ours = target.read(components=3)
        target.use()
        fresh.draw(scene, SIZE)
        assert ours == target.read(components=3)
    finally:
        # NB: rebound first: a framebuffer deleted while bound breaks the next one made.
        gl_ctx.detect_framebuffer(0).use()
        for obj in (target, color, depth, renderer, fresh):
            obj.release()


def test_a_surface_written_in_place_between_renders_is_drawn_anew(gl_ctx):
    from viewer.scene.model import SurfaceSpec

    x, y = np.mgrid[0:4, 0:4].astype(float)
    scene = Scene(size=SIZE, camera=Camera(mode="3d", eye=(6, -6, 6), target=(1.5, 1.5, 0),
                                           up=(0, 0, 1)),
                  surfaces=[SurfaceSpec(net=np.dstack([x, y, 0.3 * x * y]))])
    before = np.asarray(viewer.render(scene))
    scene.surfaces[0].net[1, 2, 2] += 2.0
    ours = np.asarray(viewer.render(scene))
    fresh = Renderer(gl_ctx)
    try:
        expected = np.asarray(fresh.render_image(scene))
    finally:
        fresh.release()
    assert (ours != before).any()
    differ = np.abs(ours.astype(int) - expected).max(axis=2)
    assert np.count_nonzero(differ > 2) == 0
