"""Dragging surface net points in the editor (issue 20): where a dragged point goes against
the camera's closed form (view plane, Alt along the view direction, Ctrl snapped), the
copies of a patch set's shared point, undo/redo, the recovery copy, and a surface built
from curves following its dragged key. The real window with X events:
tests/window/test_window_surface_edit.py."""

from __future__ import annotations

import math

import numpy as np
import pytest

import splines as sp
from viewer.app.editor import ALT, CTRL, LEFT
from viewer.app.editor.constants import SNAP_PIXELS
from viewer.app.editor.facade import Editor
from viewer.scene import Camera, CurveSpec, Scene, SurfaceSpec

SIZE = (400, 300)
EYE, TARGET, FOV = (1.5, 1.5, 10.0), (1.5, 1.5, 0.0), 40.0
#: Scene units per window unit in the plane z = 0, seen straight down from EYE.
PER_PIXEL = 2 * EYE[2] * math.tan(math.radians(FOV / 2)) / SIZE[1]


def _window_of(point) -> tuple[float, float]:
    """Window coordinates (y down) of a point of the plane z = 0: the camera's closed form."""
    return (SIZE[0] / 2 + (point[0] - TARGET[0]) / PER_PIXEL,
            SIZE[1] / 2 - (point[1] - TARGET[1]) / PER_PIXEL)


def _scene(**surface) -> Scene:
    x, y = np.mgrid[0:4, 0:4].astype(float)
    fields = {"net": np.dstack([x, y, 0 * x]), "show_net": True, **surface}
    return Scene(size=SIZE, camera=Camera(mode="3d", eye=EYE, target=TARGET, up=(0, 1, 0),
                                          fov=FOV),
                 surfaces=[SurfaceSpec("bezier", **fields)])


def _drag(editor: Editor, start, moves, mods: int = 0) -> None:
    editor.mouse_down(*start, LEFT, mods)
    for x, y in moves:
        editor.mouse_move(x, y, mods)
    editor.mouse_up(*moves[-1], LEFT, mods)


def test_a_net_point_follows_the_cursor_in_the_view_plane_and_undoes(tmp_path):
    editor = Editor(_scene(), tmp_path / "scene.json")
    before = editor.scene.surfaces[0].net.copy()
    x, y = _window_of((2.0, 1.0))
    grab = (round(x) + 1, round(y) - 1)          # off the point by a pixel or two
    editor.mouse_down(*grab, LEFT)
    revision = editor.document.revision
    editor.mouse_move(grab[0] + 10, grab[1])
    # each motion is a new revision of the document (what the window's layers compare)
    assert editor.document.revision != revision
    revision = editor.document.revision
    editor.mouse_move(grab[0] + 40, grab[1] - 30)
    assert editor.document.revision != revision
    editor.mouse_up(grab[0] + 40, grab[1] - 30, LEFT)
    net = editor.scene.surfaces[0].net
    np.testing.assert_allclose(net[2, 1], [2.0 + 40 * PER_PIXEL, 1.0 + 30 * PER_PIXEL, 0.0],
                               atol=1e-9)
    changed = np.argwhere((net != before).any(axis=-1))
    assert changed.tolist() == [[2, 1]]
    assert editor.modified and editor.surface_selection.index == (2, 1)
    recovery = editor.autosave(now=100.0)
    assert recovery is not None
    np.testing.assert_array_equal(Scene.load(recovery).surfaces[0].net, net)
    assert editor.undo()
    np.testing.assert_array_equal(editor.scene.surfaces[0].net, before)
    assert not editor.modified
    assert editor.redo()
    np.testing.assert_array_equal(editor.scene.surfaces[0].net, net)


def test_a_click_is_no_edit_and_a_hidden_net_is_not_picked(tmp_path):
    editor = Editor(_scene(), tmp_path / "scene.json")
    x, y = _window_of((1.0, 2.0))
    editor.mouse_down(x, y, LEFT)
    editor.mouse_up(x, y, LEFT)
    assert not editor.modified and editor.surface_selection.index == (1, 2)
    hidden = Editor(_scene(show_net=False), tmp_path / "hidden.json")
    before = hidden.scene.surfaces[0].net.copy()
    _drag(hidden, (x, y), [(x + 30, y + 30)])            # an orbit instead
    np.testing.assert_array_equal(hidden.scene.surfaces[0].net, before)
    assert hidden.surface_selection is None


def test_alt_moves_along_the_view_direction_and_ctrl_snaps(tmp_path):
    editor = Editor(_scene(), tmp_path / "scene.json")
    x, y = _window_of((1.0, 1.0))
    _drag(editor, (x, y), [(x, y - 10), (x, y - 30)], ALT)      # cursor up: towards the eye
    start = np.array([1.0, 1.0, 0.0])
    toward_eye = (np.array(EYE) - start) / np.linalg.norm(np.array(EYE) - start)
    # world per pixel at the point's own distance (not straight below the eye)
    distance = np.dot(np.array(EYE) - start, [0, 0, 1.0])
    amount = 30 * 2 * distance * math.tan(math.radians(FOV / 2)) / SIZE[1]
    np.testing.assert_allclose(editor.scene.surfaces[0].net[1, 1], start + toward_eye * amount,
                               rtol=1e-6, atol=1e-9)
    x, y = _window_of((3.0, 0.0))
    _drag(editor, (x, y), [(x + 17, y + 11)], CTRL)
    point = editor.scene.surfaces[0].net[3, 0]
    exponent = math.floor(math.log10(SNAP_PIXELS * PER_PIXEL))
    steps = [m * 10.0**exponent for m in (1, 2, 5, 10)]
    step = min(steps, key=lambda s: abs(math.log(s / (SNAP_PIXELS * PER_PIXEL))))
    np.testing.assert_allclose(point / step, np.round(point / step), atol=1e-9)
    unsnapped = np.array([3.0 + 17 * PER_PIXEL, -11 * PER_PIXEL, 0.0])
    assert np.abs(point - unsnapped).max() <= step / 2 + 1e-9
    assert not np.array_equal(point, [3.0, 0.0, 0.0])


def test_a_patch_set_point_moves_with_its_copies(tmp_path):
    x, y = np.mgrid[0:4, 0:4] / 3.0 * 1.5
    left = np.dstack([x, y, 0 * x])
    patches = np.array([left, left + [1.5, 0.0, 0.0]])   # left[3] == right[0]: shared edge
    editor = Editor(_scene(net=None, patches=patches), tmp_path / "scene.json")
    corner = (1.5, 1.5)
    start = _window_of(corner)
    _drag(editor, start, [(start[0] + 20, start[1] + 20)])
    moved = editor.scene.surfaces[0].patches
    expected = [1.5 + 20 * PER_PIXEL, 1.5 - 20 * PER_PIXEL, 0.0]
    np.testing.assert_allclose(moved[0, 3, 3], expected, atol=1e-9)
    np.testing.assert_array_equal(moved[1, 0, 3], moved[0, 3, 3])     # its copy
    assert ((moved != patches).any(axis=-1)).sum() == 2
    assert editor.undo()
    np.testing.assert_array_equal(editor.scene.surfaces[0].patches, patches)


def test_a_surface_built_from_curves_follows_its_dragged_key(tmp_path):
    scene = _scene()
    scene.surfaces = [SurfaceSpec(source={"op": "extrude", "curves": [0],
                                          "vector": [0.0, 0.0, -1.0]})]
    scene.curves = [CurveSpec("catmull-rom", [[0.0, 0.0, 0.0], [1.0, 2.0, 0.0],
                                              [3.0, 1.0, 0.0]])]
    editor = Editor(scene, tmp_path / "scene.json")
    before, _ = scene.surfaces[0].bezier_patches(scene)
    x, y = _window_of((1.0, 2.0))
    _drag(editor, (x, y), [(x + 25, y)])
    after, _ = scene.surfaces[0].bezier_patches(scene)
    np.testing.assert_allclose(scene.curves[0].points[1], [1.0 + 25 * PER_PIXEL, 2.0, 0.0],
                               atol=1e-9)
    # the extrusion of the dragged curve, built by the library itself
    expected = sp.extrude(scene.curves[0].to_curve(), (0.0, 0.0, -1.0)).to_bezier()
    np.testing.assert_array_equal(after, expected.reshape(-1, 4, 4, 3))
    assert not np.allclose(after, before)


@pytest.mark.parametrize("shading", ["zebra"])
def test_the_drag_leaves_the_surface_valid_for_its_scene_file(tmp_path, shading):
    editor = Editor(_scene(shading=shading), tmp_path / "scene.json")
    x, y = _window_of((0.0, 3.0))
    _drag(editor, (x, y), [(x - 15, y - 5)])
    path = editor.save()
    assert Scene.load(path) == editor.scene
