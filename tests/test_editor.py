"""viewer.app.editor without a window: events in, scene edits out.

References are independent of the editor: camera.project_to_pixels for where things are on
screen, the splines kinds built directly for shapes, dense sampling for arc length and
curvature, hand-built Bezier joints of known continuity.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

import splines as sp
from viewer.app import editor as ed
from viewer.app.editor import ALT, CTRL, LEFT, MIDDLE, SHIFT, Editor
from viewer.camera import project_to_pixels, view_projection
from viewer.scene import KINDS, Camera, CurveSpec, Scene

KEYS = [[100.0, 150.0], [200.0, 220.0], [300.0, 120.0], [360.0, 200.0]]


def scene_2d(kind: str = "catmull-rom", points=KEYS, **fields) -> Scene:
    # 400 × 300 window showing exactly (0, 0)–(400, 300): one window unit = one scene unit.
    return Scene(size=(400, 300), camera=Camera(bounds=(0, 0, 400, 300)),
                 curves=[CurveSpec(kind, points, **fields)])


def scene_3d() -> Scene:
    points = [[-1.0, 0.0, 0.5], [0.0, 1.0, -0.5], [1.0, 0.2, 0.3], [1.5, -0.8, 0.0]]
    return Scene(size=(400, 300), camera=Camera(mode="3d", eye=(0.5, 1.0, 6.0),
                                                target=(0.2, 0.1, 0.0), fov=45.0),
                 curves=[CurveSpec("catmull-rom", points)])


def window_xy(editor: Editor, point) -> tuple[float, float]:
    """Window coordinates (y down) of a scene point, by the camera module alone."""
    pixels, _ = project_to_pixels(np.atleast_2d(point), view_projection(
        editor.scene.camera, editor.framebuffer_size), editor.framebuffer_size)
    scale = np.array(editor.framebuffer_size) / np.array(editor.window_size)
    x, y = pixels[0] / scale
    return float(x), float(editor.window_size[1] - y)


def drag(editor: Editor, start, end, mods: int = 0, button: int = LEFT, steps: int = 3,
         time: float = 0.0) -> None:
    editor.mouse_down(*start, button, mods, time=time)
    for f in np.linspace(0, 1, steps + 1)[1:]:
        editor.mouse_move(*(np.asarray(start) + f * (np.asarray(end) - start)), mods)
    editor.mouse_up(*end, button, mods)


def click(editor, xy, time):
    editor.mouse_down(*xy, LEFT, time=time)
    editor.mouse_up(*xy, LEFT)


# ---------------------------------------------------------------------------- dragging keys


def test_drag_moves_key_by_the_cursor_delta_in_scene_units():
    editor = Editor(scene_2d())
    drag(editor, (100, 150), (140, 120))          # window y down: scene y up by 30
    np.testing.assert_allclose(editor.scene.curves[0].points[0], [140, 180], atol=1e-9)
    np.testing.assert_array_equal(editor.scene.curves[0].points[1:], np.array(KEYS)[1:])
    assert editor.modified


def test_grab_offset_kept_and_hidpi_framebuffer():
    # A 2× framebuffer: the same window-unit drag moves the key by the same scene amount.
    editor = Editor(scene_2d(), window_size=(400, 300), framebuffer_size=(800, 600))
    drag(editor, (103, 152), (153, 152))          # grabbed 3, 2 units off the key centre
    np.testing.assert_allclose(editor.scene.curves[0].points[0], [150, 150], atol=1e-9)


def test_pick_nearest_within_radius():
    scene = scene_2d(points=[[100, 150], [110, 150], [300, 150]])
    editor = Editor(scene)
    assert editor.pick(104, 150).key == 0
    assert editor.pick(106, 150).key == 1
    assert editor.pick(300, 150 + ed.PICK_RADIUS - 0.5).key == 2
    assert editor.pick(300, 150 + ed.PICK_RADIUS + 0.5) is None


def test_hover_shows_what_a_click_would_pick():
    editor = Editor(scene_2d())
    editor.mouse_move(201, 81)
    assert editor.hover == ed.Pick(0, 1)
    diameters = [p.width for p in editor.overlay_primitives()]
    assert 17.0 in diameters
    editor.mouse_move(20, 20)
    assert editor.hover is None


def test_3d_drag_stays_in_view_plane_and_alt_moves_along_view_direction():
    editor = Editor(scene_3d())
    key = editor.scene.curves[0].points[2].copy()
    start = window_xy(editor, key)
    depth_before = editor.view.ndc_depth(key)
    drag(editor, start, (start[0] + 30, start[1] - 20))
    moved = editor.scene.curves[0].points[2]
    np.testing.assert_allclose(window_xy(editor, moved), (start[0] + 30, start[1] - 20),
                               atol=1e-6)
    assert editor.view.ndc_depth(moved) == pytest.approx(depth_before, abs=1e-9)
    # Alt: the projection stays put, the distance to the eye changes.
    before = moved.copy()
    eye = np.array(editor.scene.camera.eye)
    xy = window_xy(editor, before)
    drag(editor, xy, (xy[0], xy[1] - 40), mods=ALT)
    after = editor.scene.curves[0].points[2]
    np.testing.assert_allclose(window_xy(editor, after), xy, atol=1e-6)
    assert np.linalg.norm(after - eye) < np.linalg.norm(before - eye) - 0.1


def test_snap_to_grid_with_ctrl():
    editor = Editor(scene_2d())
    drag(editor, (100, 150), (147.3, 131.1), mods=CTRL)
    # 20 pixels at one unit per pixel: the grid step is 20 scene units.
    np.testing.assert_allclose(editor.scene.curves[0].points[0], [140, 160], atol=1e-9)


def test_2d_curve_in_3d_view_stays_in_its_plane():
    scene = scene_2d()
    scene.camera = Camera(mode="3d", eye=(200, -300, 500), target=(200, 150, 0))
    editor = Editor(scene)
    start = window_xy(editor, [200, 220, 0])
    drag(editor, start, (start[0] + 25, start[1] + 10))
    moved = editor.scene.curves[0].points[1]
    assert moved.shape == (2,)
    np.testing.assert_allclose(window_xy(editor, [*moved, 0]), (start[0] + 25, start[1] + 10),
                               atol=1e-6)


# ---------------------------------------------------------------------------- camera


def test_zoom_keeps_the_point_under_the_cursor():
    for scene in (scene_2d(), scene_3d()):
        editor = Editor(scene)
        cursor = (290.0, 75.0)
        anchor = editor.view.unproject(editor.to_pixels(*cursor), editor.view.ndc_depth(
            np.array(scene.camera.target if scene.camera.mode == "3d" else [0, 0, 0.0])))
        editor.scroll(*cursor, 2)
        np.testing.assert_allclose(window_xy(editor, anchor[: 2 if scene.camera.mode == "2d"
                                                       else 3]), cursor, atol=1e-6)


def test_pan_moves_the_scene_with_the_cursor():
    editor = Editor(scene_2d())
    drag(editor, (50, 50), (80, 70), button=MIDDLE)
    assert window_xy(editor, [0, 300]) == pytest.approx((30, 20))
    editor = Editor(scene_2d())
    drag(editor, (50, 50), (80, 70), mods=SHIFT)      # shift-drag pans too
    assert window_xy(editor, [0, 300]) == pytest.approx((30, 20))
    assert not editor.modified                         # views are not edits


def test_orbit_keeps_distance_to_target():
    editor = Editor(scene_3d())
    camera = editor.scene.camera
    distance = np.linalg.norm(np.subtract(camera.eye, camera.target))
    eye_before = camera.eye
    drag(editor, (20, 280), (120, 200))                # empty space
    assert camera.eye != eye_before
    assert np.linalg.norm(np.subtract(camera.eye, camera.target)) == pytest.approx(distance)


def test_frame_all_and_view_toggle():
    for scene in (scene_2d(), scene_3d()):
        editor = Editor(scene)
        editor.scroll(5, 5, -8)                        # zoom far out, off centre
        editor.key("f")
        pixels, w = project_to_pixels(scene.curves[0].points, view_projection(
            scene.camera, editor.framebuffer_size), editor.framebuffer_size)
        assert (w > 0).all() and (pixels >= 0).all() and (pixels <= [400, 300]).all()
        assert np.ptp(pixels, axis=0).max() > 200      # and fills the view
    editor = Editor(scene_3d())
    before = copy.deepcopy(editor.scene.camera)
    editor.key("tab")
    assert editor.scene.camera.mode == "2d"
    editor.key("tab")
    after = editor.scene.camera
    assert (after.mode, after.eye, after.target, after.up, after.fov) == (
        before.mode, before.eye, before.target, before.up, before.fov)


def test_minimized_window_is_ignored():
    editor = Editor(scene_2d())
    editor.resize((0, 0), (0, 0))
    assert editor.framebuffer_size == (400, 300)
    editor.resize((200, 150), (400, 300))
    assert editor.to_pixels(100, 75).tolist() == [200, 150]


# ---------------------------------------------------------------------------- handles


def test_hermite_handle_drag_sets_the_tangent():
    tangents = [[50, 0], [0, 80], [60, -20], [40, 40]]
    editor = Editor(scene_2d("hermite", tangents=tangents))
    editor.key("n")                                    # show tangent handles
    spec = editor.scene.curves[0]
    tip = spec.points[1] + spec.tangents[1] / 3
    xy = window_xy(editor, tip)
    drag(editor, xy, (xy[0] + 12, xy[1]))
    np.testing.assert_allclose(editor.scene.curves[0].tangents[1],
                               [3 * 12, 80], atol=1e-9)


def test_ghost_handle_converts_to_hermite_with_same_shape_elsewhere():
    points = [[40, 40], [100, 200], [200, 250], [300, 100], [360, 200], [380, 60]]
    editor = Editor(scene_2d("catmull-rom", points=points))
    original = sp.CatmullRomSpline(points)
    editor.key("n")
    _, outgoing = original.key_tangents()
    tip = np.array(points[2]) + outgoing[2] / 3
    xy = window_xy(editor, tip)
    assert editor.pick(*xy).ghost
    drag(editor, xy, (xy[0] + 10, xy[1] - 10))
    spec = editor.scene.curves[0]
    assert spec.kind == "hermite"
    curve = spec.to_curve()
    t = np.linspace(0, 1, 9)
    for segment in (0, 3, 4):                          # away from key 2: unchanged
        np.testing.assert_allclose(curve(segment + t), original(segment + t), atol=1e-9)
    assert np.abs(curve(2 + t[1:-1]) - original(2 + t[1:-1])).max() > 1


# ---------------------------------------------------------------------------- insert / delete


def test_double_click_on_curve_inserts_on_it():
    editor = Editor(scene_2d("catmull-rom"))
    curve = editor.curve(0)
    on_curve = curve(1.4)
    xy = window_xy(editor, on_curve)
    click(editor, xy, 0.0)
    click(editor, xy, 0.2)
    spec = editor.scene.curves[0]
    assert len(spec.points) == 5
    np.testing.assert_allclose(spec.points[2], on_curve, atol=1e-3)
    np.testing.assert_array_equal(spec.points[[0, 1, 3, 4]], np.array(KEYS))


@pytest.mark.parametrize("kind, fields", [
    ("bezier", {}), ("hermite", {"tangents": [[50, 0], [0, 80], [60, -20], [40, 40]]})])
def test_insert_keeps_bezier_and_hermite_shapes(kind, fields):
    editor = Editor(scene_2d(kind, **fields))
    before = editor.curve(0)
    assert editor.insert_at(0, 0.3)
    after = editor.curve(0)
    assert after.segments == before.segments + (1 if kind == "hermite" else 1)
    dense = np.linspace(0, before.segments, 201)
    # Same point set: every old sample lies on the new curve (split segments re-spanned).
    new_t = np.where(dense < 0.3, dense / 0.3, np.where(dense < 1, 1 + (dense - 0.3) / 0.7,
                                                        dense + 1))
    np.testing.assert_allclose(after(new_t), before(dense), atol=1e-9)


def test_double_click_on_empty_space_appends_and_delete_removes():
    editor = Editor(scene_2d())
    click(editor, (380, 30), 1.0)
    click(editor, (380, 30), 1.1)
    spec = editor.scene.curves[0]
    assert len(spec.points) == 5
    np.testing.assert_allclose(spec.points[-1], [380, 270], atol=1e-9)
    assert editor.selection == ed.Pick(0, 4)
    editor.key("delete")
    assert len(editor.scene.curves[0].points) == 4
    # Too few keys: refused, with a message.
    editor = Editor(scene_2d(points=[[10, 10], [50, 50]]))
    click(editor, (10, 290), 0.0)
    editor.key("backspace")
    assert len(editor.scene.curves[0].points) == 2 and "refused" in editor.status


def test_delete_bezier_joint_takes_its_handles():
    points = [[0, 0], [10, 20], [20, 20], [30, 0], [40, -20], [50, -20], [60, 0]]
    editor = Editor(scene_2d("bezier", points=points))
    editor.selection = ed.Pick(0, 3)
    assert editor.delete_selected()
    np.testing.assert_array_equal(editor.scene.curves[0].points, np.array(points)[[0, 1, 5, 6]])
    editor.selection = ed.Pick(0, 1)
    assert not editor.delete_selected()


# ---------------------------------------------------------------------------- kinds and parameters


def test_number_keys_switch_kinds_and_keep_shape_where_exact():
    editor = Editor(scene_2d("natural"))
    natural = editor.curve(0)
    editor.key("2")
    assert editor.scene.curves[0].kind == "hermite"
    t = np.linspace(0, natural.segments, 61)
    np.testing.assert_allclose(editor.curve(0)(t), natural(t), atol=1e-9)
    editor.key("6")
    assert editor.scene.curves[0].kind == "bezier"
    np.testing.assert_allclose(editor.curve(0)(t), natural(t), atol=1e-9)
    for digit, kind in enumerate(KINDS, start=1):
        editor.key(str(digit))
        assert editor.scene.curves[0].kind == kind
        editor.curve(0)  # builds
    assert editor.scene.validate() is None


def test_kochanek_bartels_parameters_per_selected_key():
    editor = Editor(scene_2d("kochanek-bartels"))
    editor.key("c")                                    # no selection: the whole curve
    assert editor.scene.curves[0].continuity == pytest.approx(0.1)
    click(editor, (200, 80), 0.0)                      # select key 1
    for _ in range(3):
        editor.key("b", SHIFT)
    editor.key("t")
    spec = editor.scene.curves[0]
    np.testing.assert_allclose(spec.bias, [0, -0.3, 0, 0])
    np.testing.assert_allclose(spec.tension, [0, 0.1, 0, 0])
    reference = sp.KochanekBartelsSpline(KEYS, tension=[0, 0.1, 0, 0], bias=[0, -0.3, 0, 0],
                                         continuity=0.1)
    t = np.linspace(0, 3, 31)
    np.testing.assert_allclose(editor.curve(0)(t), reference(t), atol=1e-12)
    for _ in range(30):
        editor.key("t")
    assert editor.scene.curves[0].tension[1] == 1.0   # clamped to the range


def test_cardinal_tension_alpha_width_and_refusals():
    editor = Editor(scene_2d("cardinal"))
    editor.key("t", SHIFT)
    assert editor.scene.curves[0].tension == pytest.approx(-0.1)
    editor.key("b")
    assert "no bias" in editor.status
    editor.key("w")
    assert editor.scene.curves[0].width == 3.5
    editor = Editor(scene_2d("catmull-rom"))
    editor.key("a")
    editor.key("a")
    assert editor.scene.curves[0].alpha == 1.0


def test_toggle_closed():
    editor = Editor(scene_2d("b-spline"))
    editor.key("o")
    assert editor.scene.curves[0].closed and editor.curve(0).segments == 4
    editor = Editor(scene_2d("bezier"))
    editor.key("o")
    assert editor.scene.curves[0].closed and len(editor.scene.curves[0].points) == 3
    editor.key("o")
    assert not editor.scene.curves[0].closed and len(editor.scene.curves[0].points) == 4


def test_panel_slider_sets_parameter_in_one_undo_step():
    editor = Editor(scene_2d("cardinal"))
    row = next(r for r in editor.panel() if r.parameter == "tension")
    x0, y0, x1, y1 = row.rect
    y = (y0 + y1) / 2
    editor.mouse_down(x0 + 0.75 * (x1 - x0), y, LEFT, time=0.0)
    editor.mouse_move(x0 + 0.25 * (x1 - x0), y)
    editor.mouse_up(x0 + 0.25 * (x1 - x0), y, LEFT)
    assert editor.scene.curves[0].tension == pytest.approx(-0.5)
    np.testing.assert_array_equal(editor.scene.curves[0].points, KEYS)  # no pick through
    editor.key("z", CTRL)
    assert editor.scene.curves[0].tension == 0.0 and not editor.modified


# ---------------------------------------------------------------------------- undo / redo


def test_undo_redo_sequence_restores_every_state():
    editor = Editor(scene_2d())
    states = [copy.deepcopy(editor.scene.curves)]
    actions = [
        lambda: drag(editor, (100, 150), (130, 100)),
        lambda: editor.key("3"),
        lambda: editor.key("t"),
        lambda: editor.insert_at(0, 1.5),
        lambda: editor.key("o"),
        lambda: editor.key("delete"),
        lambda: editor.key("5"),
    ]
    for action in actions:
        action()
        states.append(copy.deepcopy(editor.scene.curves))
    assert all(a != b for a, b in zip(states, states[1:], strict=False))
    for state in reversed(states[:-1]):
        editor.key("z", CTRL)
        assert editor.scene.curves == state
    assert not editor.modified
    editor.key("z", CTRL)
    assert editor.status == "nothing to undo"
    for state in states[1:4]:
        editor.key("y", CTRL)
        assert editor.scene.curves == state
    editor.key("z", CTRL | SHIFT)                       # redo, too
    assert editor.scene.curves == states[4]
    editor.key("g")                                     # a new edit clears redo
    editor.key("y", CTRL)
    assert editor.status == "nothing to redo"


def test_overlay_toggles_are_undoable():
    editor = Editor(scene_2d())
    for key, name in (("g", "control_graph"), ("x", "convex_hull"), ("v", "control_points"),
                      ("n", "tangents"), ("m", "curvature_comb"), ("j", "continuity_markers")):
        before = getattr(editor.scene.overlays, name)
        editor.key(key)
        assert getattr(editor.scene.overlays, name) is not before
        editor.key("z", CTRL)
        assert getattr(editor.scene.overlays, name) is before


# ---------------------------------------------------------------------------- overlays


def test_animation_marker_moves_at_constant_speed():
    editor = Editor(scene_2d("natural"))
    editor.scene.animation.duration = 1.0
    editor.key("space")
    positions = []
    for _ in range(8):
        positions.append(editor.marker()[0][:2])
        editor.tick(0.1)
    steps = np.linalg.norm(np.diff(positions, axis=0), axis=1)
    # Arc length between the markers by dense sampling of the curve: equal steps.
    curve = editor.curve(0)
    dense = curve(np.linspace(0, curve.segments, 20001))
    cumulative = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(dense, axis=0), axis=1))])
    along = [cumulative[np.argmin(np.linalg.norm(dense - p, axis=1))] for p in positions]
    np.testing.assert_allclose(np.diff(along), cumulative[-1] * 0.1, rtol=2e-3)
    assert steps.min() > 0
    _, tangent, normal = editor.marker()
    assert abs(tangent @ normal) < 1e-9
    editor.key("space")                                  # pause
    paused = editor.marker()[0]
    editor.tick(0.3)
    np.testing.assert_array_equal(editor.marker()[0], paused)
    editor.key("equal")
    assert editor.speed == 1.25
    editor.key("minus")
    editor.key("minus")
    assert editor.speed == pytest.approx(0.8)
    assert any(p.color == ed.MARKER_COLOR for p in editor.overlay_primitives())


def test_help_lists_every_key():
    text = "\n".join(Editor(scene_2d()).help_lines())
    for key in ["1-7", "t ", "b ", "c ", "a ", "w ", "o ", "delete", "[ / ]", "escape", "g ",
                "x ", "v ", "n ", "m ", "j ", "space", "= / -", "f ", "tab", "ctrl+z",
                "ctrl+y", "ctrl+s", "p ", "h ", "ctrl+q", "wheel", "double-click", "alt+",
                "middle"]:
        assert key in text, key
    editor = Editor(scene_2d())
    editor.key("h")
    assert editor.show_help
    editor.key("p")
    assert editor.screenshot_requested


# ---------------------------------------------------------------------------- files


def test_save_and_recovery(tmp_path):
    path = tmp_path / "scene.json"
    scene = scene_2d()
    scene.save(path)
    editor = Editor(Scene.load(path), path)
    assert editor.close() is None and not editor.recovery_path().exists()
    drag(editor, (100, 150), (120, 150))
    assert editor.modified
    editor.key("s", CTRL)
    assert not editor.modified
    np.testing.assert_allclose(Scene.load(path).curves[0].points[0], [120, 150], atol=1e-9)
    editor.key("z", CTRL)
    assert editor.modified
    message = editor.close()
    recovery = tmp_path / "scene.recovery.json"
    assert str(recovery) in message
    assert Scene.load(recovery).curves == editor.scene.curves
    np.testing.assert_allclose(Scene.load(path).curves[0].points[0], [120, 150], atol=1e-9)


# ---------------------------------------------------------------------------- soak


def test_soak_random_events_no_exception_no_nan():
    rng = np.random.default_rng(7)
    base = scene_2d()
    base.curves.append(CurveSpec("kochanek-bartels", [[50, 50], [150, 80], [250, 40]]))
    editor = Editor(base)
    original = copy.deepcopy(base.curves)
    keys = list("1234567tbcawognvxmjf") + ["delete", "tab", "space", "equal", "minus",
                                           "left_bracket", "right_bracket", "escape"]
    time = 0.0
    for step in range(2000):
        time += float(rng.uniform(0.01, 0.5))
        x, y = rng.uniform(-20, 420), rng.uniform(-20, 320)
        event = rng.integers(0, 9)
        mods = int(rng.choice([0, 0, 0, SHIFT, CTRL, ALT]))
        if event <= 2:
            spec = editor.scene.curves[int(rng.integers(len(editor.scene.curves)))]
            if spec.points.shape[1] == 2 and rng.random() < 0.7:
                x, y = window_xy(editor, spec.points[int(rng.integers(len(spec.points)))]
                                 if editor.scene.camera.mode == "2d" else
                                 [*spec.points[0], 0])
            editor.mouse_down(x, y, int(rng.choice([LEFT, LEFT, MIDDLE])), mods, time=time)
            for _ in range(int(rng.integers(1, 4))):
                editor.mouse_move(x + rng.normal(0, 30), y + rng.normal(0, 30), mods)
            editor.mouse_up(x, y, LEFT, mods)
        elif event == 3:
            editor.mouse_move(x, y)
        elif event == 4:
            editor.scroll(x, y, float(rng.normal(0, 1.5)))
        elif event == 5:
            editor.key(str(rng.choice(keys)), int(rng.choice([0, SHIFT])))
        elif event == 6:
            editor.key(str(rng.choice(["z", "y"])), CTRL)
        elif event == 7:
            editor.resize((int(rng.integers(0, 600)), int(rng.integers(0, 500))))
        else:
            editor.tick(float(rng.uniform(0, 0.2)))
        for spec in editor.scene.curves:
            assert np.isfinite(spec.points).all()
            for name in ("tangents", "tangents_in", "tangents_out"):
                value = getattr(spec, name)
                assert value is None or np.isfinite(value).all()
        if step % 25 == 0:      # what the window asks for every frame (slow-ish: frames)
            editor.overlay_primitives()
        editor.panel()
    editor.scene.validate()
    while editor.undo():
        pass
    assert editor.scene.curves == original


def test_a_click_on_a_key_selects_it_without_an_edit():
    # A 3D view: unprojecting the cursor back to the key's depth is not exact.
    editor = Editor(scene_3d())
    key = editor.scene.curves[0].points[2].copy()
    x, y = window_xy(editor, key)
    click(editor, (x + 0.4, y - 0.3), time=0.0)
    assert editor.selection == ed.Pick(0, 2)
    assert not editor.modified
    np.testing.assert_array_equal(editor.scene.curves[0].points[2], key)


def test_every_kind_switch_round_trips_through_undo_and_redo():
    # From each kind (reached by a switch, then made the undo floor) to each other kind:
    # undo gives back the kind, the keys and every field exactly; redo the switched curve.
    demo = Scene.demo()
    for index in (0, len(demo.curves) - 1):
        for start in KINDS:
            for target in KINDS:
                editor = Editor(Scene.demo())
                editor.current_curve = index
                editor.set_kind(start)
                editor.history.undo_stack.clear()
                before = editor.scene.to_dict()
                if not editor.set_kind(target):
                    assert start == target, (start, target, editor.status)
                    continue
                switched = editor.scene.to_dict()
                assert editor.undo() and editor.scene.to_dict() == before, (start, target)
                assert editor.curve(index).points.shape == \
                    np.asarray(before["curves"][index]["points"]).shape
                assert editor.redo() and editor.scene.to_dict() == switched, (start, target)


def test_bezier_switch_says_how_many_control_points_and_undo_restores_the_keys():
    editor = Editor(Scene.demo())
    spec = editor.scene.curves[0]
    before = editor.scene.to_dict()
    assert (spec.kind, len(spec.points)) == ("natural", 7)
    editor.key("6")
    assert len(editor.scene.curves[0].points) == 19
    assert "19 control points" in editor.status and "ctrl+z" in editor.status
    editor.key("z", CTRL)
    assert editor.scene.to_dict() == before


def test_double_click_far_from_the_curve_is_refused_and_near_an_end_extends_it():
    # The curve ends at window (100, 150) and (360, 100); the middle of the window is far
    # from both (more than APPEND_RADIUS).
    editor = Editor(scene_2d())
    before = editor.scene.to_dict()
    click(editor, (200, 280), 1.0)
    click(editor, (200, 280), 1.1)
    assert editor.scene.to_dict() == before and not editor.modified
    assert "within 80 px of an end" in editor.status
    # Near the first key: a key before it (an open curve grows at either end).
    click(editor, (60, 170), 2.0)
    click(editor, (60, 170), 2.1)
    points = editor.scene.curves[0].points
    np.testing.assert_allclose(points[0], [60, 130], atol=1e-9)
    np.testing.assert_array_equal(points[1:], KEYS)
    assert editor.selection == ed.Pick(0, 0) and "prepended" in editor.status
    # Near the selected key (now key 0) and the first key: before it again; a selected key
    # in the middle takes the new key after it.
    editor.selection = ed.Pick(0, 2)                  # (200, 220) is window (200, 80)
    click(editor, (230, 40), 3.0)
    click(editor, (230, 40), 3.1)
    np.testing.assert_allclose(editor.scene.curves[0].points[3], [230, 260], atol=1e-9)
    assert len(editor.scene.curves[0].points) == 6


def test_double_click_before_the_first_joint_of_a_bezier_curve_keeps_its_shape():
    points = [[100, 100], [150, 200], [250, 200], [300, 100]]
    editor = Editor(scene_2d("bezier", points=points))
    old = editor.curve(0)
    click(editor, (60, 220), 1.0)                     # scene (60, 80), near key 0
    click(editor, (60, 220), 1.1)
    spec = editor.scene.curves[0]
    assert len(spec.points) == 7
    np.testing.assert_allclose(spec.points[0], [60, 80], atol=1e-9)
    np.testing.assert_array_equal(spec.points[3:], points)
    t = np.linspace(0, 1, 21)
    np.testing.assert_allclose(editor.curve(0)(t + 1), old(t), atol=1e-9)
    np.testing.assert_allclose(editor.curve(0)(t), np.outer(1 - t, [60, 80]) +
                               np.outer(t, [100, 100]), atol=1e-9)   # a straight lead-in
