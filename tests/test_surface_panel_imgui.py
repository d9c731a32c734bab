"""The panel's surface section without a window (issue 20): the active surface's form,
kinds and closed directions, its shading combo and net checkbox, each one undo step."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("viewer.app.imgui_backend")
from tests.test_editor_panel_imgui import HeadlessPanel, imgui  # noqa: E402
from viewer.app.editor import LEFT, Editor  # noqa: E402
from viewer.scene import Camera, Scene, SurfaceSpec  # noqa: E402


@pytest.fixture
def editor():
    x, y = np.mgrid[0:5, 0:4].astype(float)
    net = np.dstack([x, y, 0.1 * x * y])
    return Editor(Scene(size=(640, 480),
                        camera=Camera(mode="3d", eye=(2.0, 1.5, 12.0), target=(2.0, 1.5, 0.0),
                                      up=(0, 1, 0), fov=40.0),
                        surfaces=[SurfaceSpec(("b-spline", "catmull-rom"), net,
                                              closed=(False, True), name="hull")]))


@pytest.fixture
def ui(editor):
    panel = HeadlessPanel(editor)
    yield panel
    panel.close()


def _texts(ui) -> str:
    # NB: the section's text lines are not widgets; the form line is tracked by name.
    return "surface:form" in ui.panel.widgets


def test_the_surface_section_shows_and_sets_shading_and_net(editor, ui):
    assert "header:surface" in ui.panel.widgets and _texts(ui)
    ui.click("shading")
    ui.click("shading:zebra")
    assert editor.scene.surfaces[0].shading == "zebra" and editor.modified
    ui.click("surface:net")
    assert editor.scene.surfaces[0].show_net
    # the net shown is draggable: grab point [1][2]
    pixel = editor.view.project(editor.scene.surfaces[0].net[1, 2][None])[0][0]
    x, y = pixel[0], editor.framebuffer_size[1] - pixel[1]
    editor.mouse_down(x, y, LEFT)
    editor.mouse_move(x + 20, y, 0)
    editor.mouse_up(x + 20, y, LEFT)
    assert editor.surface_selection.index == (1, 2)
    assert editor.scene.surfaces[0].net[1, 2, 0] > 1.0
    ui.frames()
    assert editor.undo() and editor.undo() and editor.undo()
    spec = editor.scene.surfaces[0]
    assert spec.shading == "lit" and not spec.show_net and spec.net[1, 2, 0] == 1.0
    assert not editor.modified


def test_typing_a_net_point_coordinate_moves_it_in_one_undo_step(editor, ui):
    from viewer.app.editor.surface_edit import NetPick

    before = editor.scene.surfaces[0].net.copy()
    editor.surface_selection = NetPick(0, (3, 1))
    ui.frames()
    ui.click("net:2")
    ui.key(imgui.Key.a, (imgui.Key.mod_ctrl,))
    ui.type("-2.5")
    ui.key(imgui.Key.enter)
    net = editor.scene.surfaces[0].net
    np.testing.assert_array_equal(net[3, 1], [3.0, 1.0, -2.5])
    assert ((net != before).any(axis=-1)).sum() == 1
    assert editor.undo()
    np.testing.assert_array_equal(editor.scene.surfaces[0].net, before)
    assert not editor.modified


def test_an_isocurve_count_typed_in_the_panel(editor, ui):
    x0, y0, x1, y1 = ui.panel.widgets["isocurves:v"]
    io = imgui.get_io()
    io.add_mouse_pos_event(x0 + 12, (y0 + y1) / 2)      # the text, left of the +/- buttons
    ui.frame()
    io.add_mouse_button_event(0, True)
    ui.frame()
    io.add_mouse_button_event(0, False)
    ui.frames()
    ui.key(imgui.Key.a, (imgui.Key.mod_ctrl,))
    ui.type("6")
    ui.key(imgui.Key.enter)
    assert editor.scene.surfaces[0].isocurves == (0, 6)
    assert editor.undo() and editor.scene.surfaces[0].isocurves == (0, 0)


def _slide(ui, name: str, fractions) -> None:
    """Hold slider ``name`` and move across it to each fraction of its width, then let go."""
    x0, y0, x1, y1 = ui.panel.widgets[name]
    io = imgui.get_io()
    y = (y0 + y1) / 2
    io.add_mouse_pos_event(x0 + 2, y)
    ui.frame()
    io.add_mouse_button_event(0, True)
    ui.frame()
    for fraction in fractions:
        io.add_mouse_pos_event(x0 + fraction * (x1 - x0), y)
        ui.frame()
    io.add_mouse_button_event(0, False)
    ui.frames()


def test_kind_parameters_are_sliders_per_direction_one_undo_step_each():
    import splines as sp

    x, y = np.mgrid[0:5, 0:6].astype(float)
    net = np.dstack([x, y, np.sin(x) * np.cos(y)])
    kinds = ("cardinal", "kochanek-bartels")
    editor = Editor(Scene(size=(640, 480), surfaces=[SurfaceSpec(kinds, net)]))
    ui = HeadlessPanel(editor)
    try:
        names = {name for name in ui.panel.widgets if name.startswith("surface:")}
        # tension for both directions, bias and continuity for v's kind only
        assert {"surface:tension:u", "surface:tension:v", "surface:bias:v",
                "surface:continuity:v"} <= names
        assert not {"surface:bias:u", "surface:ends:u", "surface:ends:v"} & names
        _slide(ui, "surface:tension:u", (0.3, 0.55, 0.8))
        spec = editor.scene.surfaces[0]
        tension_u, tension_v = spec.tension
        assert 0.3 < tension_u <= 1.0 and tension_v == 0.0
        # What is drawn: u's curves (down the net's columns) with u's tension, then v's
        # curve through their points with v's: the curve classes themselves, at (u, v).
        from viewer.layers import surface_form

        u, v = 1.3, 2.6
        column_points = np.array([sp.CardinalSpline(net[:, j], tension=tension_u).evaluate(u)
                                  for j in range(net.shape[1])])
        expected = sp.KochanekBartelsSpline(column_points).evaluate(v)
        patches = surface_form(editor.scene, 0).patches.reshape(4, 5, 4, 4, 3)
        drawn = sp.Surface("bezier", patches[1, 2])          # the patch (1, 2) as drawn
        np.testing.assert_allclose(drawn.evaluate(u - 1, v - 2), expected, atol=1e-12)
        _slide(ui, "surface:bias:v", (0.1,))
        assert spec.bias < -0.5                       # one value: only v's kind takes it
        assert editor.undo() and editor.scene.surfaces[0].bias == 0.0
        assert editor.scene.surfaces[0].tension == (tension_u, 0.0)      # bias's step only
        assert editor.undo() and editor.scene.surfaces[0].tension == 0.0
        assert not editor.modified
    finally:
        ui.close()


def test_b_spline_ends_and_the_normals_box(editor, ui):
    # u is an open b-spline direction; v (closed catmull-rom) keeps its natural ends.
    assert "surface:tension:u" not in ui.panel.widgets
    assert "surface:ends:v" not in ui.panel.widgets
    ui.click("surface:ends:u")
    ui.click("surface:ends:u:open")
    spec = editor.scene.surfaces[0]
    assert spec.ends == ("open", "natural")
    assert spec.to_surfaces()[0].patches == (2, 4)       # 5 rows open: 2; 4 columns closed
    ui.click("surface:normals")
    assert spec.show_normals
    assert editor.undo() and not editor.scene.surfaces[0].show_normals
    assert editor.undo() and editor.scene.surfaces[0].ends == "natural"


def test_a_parameter_the_surface_cannot_take_is_refused():
    x, y = np.mgrid[0:3, 0:4].astype(float)
    editor = Editor(Scene(surfaces=[SurfaceSpec("b-spline", np.dstack([x, y, 0 * x]))]))
    # 3 rows: too few for open ends (4 at least)
    assert not editor.set_surface_field(0, "ends", "open")
    assert editor.scene.surfaces[0].ends == "natural"
    assert editor.status.startswith("refused: ") and not editor.modified
