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
