"""The window's posed view of a moving object (:class:`viewer.app.editor.posed.PosedView`)
through the renderer: each new time repacks the moving curve's keys and nothing else, a
paused timeline repacks nothing, and every frame is what a fresh renderer draws of
``scene_at`` at that time (the ``splineview animate`` frame); the editor's scene, document
and history never change."""

from __future__ import annotations

import copy

import numpy as np

from viewer.app.editor import Editor
from viewer.app.editor.posed import PosedView
from viewer.export.animate import object_origin, poses, scene_at, scene_motion
from viewer.gl.batch import KEY_BYTES
from viewer.gl.renderer import Renderer
from viewer.scene import Animation, Camera, CurveSpec, Overlays, Scene

SIZE = (200, 140)
RING_KEYS = 8


def _scene() -> Scene:
    x = np.linspace(-2.5, 2.5, 200)
    path = CurveSpec("catmull-rom", np.stack([x, np.sin(2 * x), 0.3 * np.cos(x)], 1),
                     color="#808080", width=1.5)
    s = np.linspace(0, 2 * np.pi, RING_KEYS, endpoint=False)
    ring = np.stack([0.2 * np.cos(s), 0.2 * np.sin(s), np.zeros(RING_KEYS)], 1) + (1, 1, 1)
    thing = CurveSpec("b-spline", ring, closed=True, color="#ff0000", width=4.0)
    return Scene(size=SIZE, camera=Camera(mode="3d", eye=(0.0, 0.5, 6.0), target=(0, 0, 0)),
                 overlays=Overlays(control_points=False, control_graph=False),
                 curves=[path, thing], animation=Animation(curve=0, object={"curve": 1}))


def test_each_time_repacks_only_the_object_and_draws_the_animate_frame(gl_ctx):
    scene = _scene()
    before = copy.deepcopy(scene)
    editor = Editor(scene)
    revisions = editor.document.revisions().copy()
    view = PosedView()
    renderer, fresh = Renderer(gl_ctx), Renderer(gl_ctx)
    color = gl_ctx.renderbuffer(SIZE, components=4)
    depth = gl_ctx.depth_renderbuffer(SIZE)
    target = gl_ctx.framebuffer([color], depth)
    motion = scene_motion(scene)
    held = path_curve = last_revisions = None
    try:
        for step, seconds in enumerate([0.5, 1.7, 1.7, 3.1]):
            editor.scrub(seconds)
            shown, document = view.shown(editor)
            if held is None:
                held, path_curve = document, document.curve(0)
            else:
                # One document throughout; the path's object is never rebuilt, only the
                # moving curve's revision moves (with all its keys said to have moved).
                assert document is held and document.curve(0) is path_curve
                changes = document.changes_since(last_revisions)
                assert changes == ({} if step == 2 else {1: tuple(range(RING_KEYS))})
            last_revisions = document.revisions().copy()
            uploaded = renderer.batch.bytes_uploaded if step else 0
            target.use()
            renderer.draw(shown, SIZE, document=document)
            written = renderer.batch.bytes_uploaded - uploaded
            if step == 2:
                assert written == 0                            # paused: nothing repacked
            elif step:
                assert 0 < written <= (RING_KEYS + 3) * KEY_BYTES, written
            ours = target.read(components=3)
            expected = scene_at(scene, 0, poses(scene, [seconds], motion),
                                object_origin(scene))
            target.use()
            fresh.draw(expected, SIZE)
            assert ours == target.read(components=3), seconds
        # The view is never an edit: scene, document revisions and history as they were.
        np.testing.assert_array_equal(scene.curves[1].points, before.curves[1].points)
        np.testing.assert_array_equal(editor.document.revisions(), revisions)
        assert not editor.modified and not editor.undo()
    finally:
        gl_ctx.detect_framebuffer(0).use()
        for obj in (target, color, depth, renderer, fresh):
            obj.release()
