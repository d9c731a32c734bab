"""The window's panel and help, in Dear ImGui (:mod:`viewer.app.imgui_backend`).

:class:`Panel` builds the widgets of one frame from the :class:`~viewer.app.editor.Editor`
and turns what the user does with them into editor calls — the same calls the keys make
(:mod:`viewer.app.editor.keymap`), so the panel adds no editing logic of its own:

- a menu bar: File (Open, Save, Save As, Screenshot), Edit (Undo, Redo), View (frame
  all, 2D/3D, help);
- the curves, listed by name with their colour; the current one's kind, closed,
  parameters (tension, bias and continuity per selected key for Kochanek-Bartels, α,
  width);
- the selected key's coordinates as editable numbers;
- overlays (with the continuity markers' colour legend), animation (play, speed,
  position), sketching (the fitting tolerance in pixels);
- the frame rate, the view, unsaved state, the last status and any error;
- the editor's questions (:attr:`Editor.prompt`) as modal popups (:mod:`.imgui_popups`,
  with the help window): Save As and Open (a file name, and the scene files of its
  folder), overwrite?, restore a recovery copy?

A slider held or a number being typed is one undo step (:meth:`Editor.begin_gesture`).
:attr:`Panel.widgets` keeps where each named widget was drawn (window units), which the
window's debug log reports so that tests can click them with real X events.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from typing import Any

from splines.registry import kind_info
from viewer.app.editor import CONTINUITY_COLORS, Editor, keymap
from viewer.app.editor.operations import PARAMETER_RANGES, kind_parameters, parameter_value
from viewer.app.editor.sketch import SKETCH_TOLERANCE_RANGE
from viewer.app.imgui_backend import imgui
from viewer.app.imgui_popups import Popups
from viewer.app.imgui_surface import ITEM_WIDTH as _ITEM_WIDTH
from viewer.app.imgui_surface import SurfaceSection
from viewer.scene import KINDS, Overlays

__all__ = ["Panel", "PANEL_WIDTH", "PANEL_ORIGIN"]

#: Where the panel opens, and how wide it is, in window units.
PANEL_ORIGIN = (8.0, 8.0)
PANEL_WIDTH = 250.0

_OVERLAY_KEYS = {b.args[0]: b.chord.label for b in keymap.BINDINGS
                 if b.action == "toggle_overlay"}
_ERROR = imgui.ImVec4(0.80, 0.05, 0.05, 1.0)
_DIM = imgui.ImVec4(0.35, 0.35, 0.35, 1.0)
_ALPHA_NAMES = {0.0: "uniform", 0.5: "centripetal", 1.0: "chordal"}


def _rgba(color: str | tuple[float, ...]) -> imgui.ImVec4:
    """``"#rrggbb"`` (or ``#rrggbbaa``, or an RGBA tuple in 0..1) as an ImVec4."""
    if isinstance(color, str):
        text = color.lstrip("#")
        try:
            values = [int(text[i:i + 2], 16) / 255 for i in range(0, len(text), 2)]
        except ValueError:
            values = [0.5, 0.5, 0.5]
        if len(values) < 3:
            values = [0.5, 0.5, 0.5]
        color = (*values[:3], values[3] if len(values) > 3 else 1.0)
    return imgui.ImVec4(*[float(v) for v in color[:4]])


def _label(name: str) -> str:
    return name.replace("_", " ")


#: What an automatic (None) overlay follows, as the panel's tooltip says.
_AUTOMATIC = {"legend": "on when a curve has a name",
              "control_points": "on for curves whose keys are sparse on screen",
              "control_graph": "on for curves whose keys are sparse on screen"}


def _shown(editor: Editor, name: str, value: bool | None) -> bool:
    """Whether overlay ``name`` is drawn; None is "automatic" (``viewer.scene.Overlays``:
    :func:`viewer.layers.overlay_shown`)."""
    if value is not None:
        return bool(value)
    from viewer.layers import overlay_shown

    return overlay_shown(editor.scene, name, editor.framebuffer_size, curves=editor.curves())


class Panel(SurfaceSection):
    """The panel of one window.

    Call :meth:`draw` between :meth:`ImGuiLayer.new_frame
    <viewer.app.imgui_backend.ImGuiLayer.new_frame>` and its ``render``.

    Attributes
    ----------
    widgets : dict of str to (float, float, float, float)
        ``(x0, y0, x1, y1)`` in window units of each named widget of the last frame:
        ``"overlay:convex_hull"``, ``"key:0"`` (the first coordinate field),
        ``"header:overlays"``, ``"prompt:restore"`` ...
    """

    def __init__(self) -> None:
        self.widgets: dict[str, tuple[float, float, float, float]] = {}
        self._gestures: dict[str, Any] = {}
        self.popups = Popups(self._track, self._track_window)

    @property
    def awaiting_field(self) -> bool:
        """A question with a file-name field was just opened and the field has not taken
        the keyboard yet (it does a frame or two later): keys typed now are for it."""
        return self.popups.awaiting_field

    # ------------------------------------------------------------------ helpers

    def _track(self, name: str) -> None:
        """Keep where the last widget was drawn, if it is visible (not scrolled away)."""
        if not imgui.is_item_visible():
            return
        low, high = imgui.get_item_rect_min(), imgui.get_item_rect_max()
        self.widgets[name] = (round(low.x, 1), round(low.y, 1), round(high.x, 1),
                              round(high.y, 1))

    def _track_window(self, name: str) -> None:
        """Keep where the current window is."""
        position, size = imgui.get_window_pos(), imgui.get_window_size()
        self.widgets[name] = (round(position.x, 1), round(position.y, 1),
                              round(position.x + size.x, 1), round(position.y + size.y, 1))

    def _gesture(self, editor: Editor, name: str) -> Any:
        """The undo gesture of widget ``name``: begun when it is activated, ended when it
        is let go (read after the widget)."""
        if imgui.is_item_activated() or name not in self._gestures:
            self._gestures[name] = editor.begin_gesture()
        return self._gestures[name]

    def _end_gesture(self, name: str) -> None:
        if imgui.is_item_deactivated():
            self._gestures.pop(name, None)

    # ------------------------------------------------------------------ the frame

    def draw(self, editor: Editor, frame_rate: float = 0.0, frame_ms: float = 0.0) -> None:
        """Build this frame's panel (and help, and any prompt) for ``editor``.

        ``frame_rate`` (frames per second over the last second) and ``frame_ms`` (the
        time to draw the last frame) are shown at the bottom.
        """
        self.widgets = {}
        height = float(editor.window_size[1])
        imgui.set_next_window_pos(imgui.ImVec2(*PANEL_ORIGIN), imgui.Cond_.first_use_ever)
        imgui.set_next_window_size_constraints(
            imgui.ImVec2(PANEL_WIDTH, 0.0),
            imgui.ImVec2(PANEL_WIDTH, max(height - 2 * PANEL_ORIGIN[1], 60.0)))
        name = editor.path.name if editor.path else "untitled"
        title = f"{name}{' *' if editor.modified else ''}###panel"
        flags = imgui.WindowFlags_.menu_bar | imgui.WindowFlags_.always_auto_resize
        imgui.set_next_window_bg_alpha(0.82)
        expanded, _ = imgui.begin(title, None, flags)
        self._track_window("panel")
        x0, _, x1, _ = self.widgets["panel"]
        # What the panel covers, for framing the keys beside it (collapsed: nothing).
        editor.covered_left = x1 + PANEL_ORIGIN[0] if expanded and x0 < PANEL_WIDTH else 0.0
        if expanded:
            self._menu_bar(editor)
            self._messages(editor)
            self._curves(editor)
            self._curve(editor)
            self._key(editor)
            self._surface(editor)
            self._overlays(editor)
            self._animation(editor)
            self._sketch(editor)
            self._footer(editor, frame_rate, frame_ms)
        imgui.end()
        if editor.show_help:
            self.popups.help(editor)
        self.popups.draw(editor)

    def _menu_bar(self, editor: Editor) -> None:
        if not imgui.begin_menu_bar():
            return
        opened = imgui.begin_menu("File")
        self._track("menu:file")
        if opened:
            if imgui.menu_item("Open...", "Ctrl+O", False)[0]:
                editor.request_open()
            self._track("menu:open")
            if imgui.menu_item("Save", "Ctrl+S", False)[0]:
                editor.save_scene()
            self._track("menu:save")
            if imgui.menu_item("Save As...", "Ctrl+Shift+S", False)[0]:
                editor.request_save_as()
            self._track("menu:save-as")
            imgui.separator()
            if imgui.menu_item("Screenshot", "P", False)[0]:
                editor.request_screenshot()
            self._track("menu:screenshot")
            imgui.end_menu()
        if imgui.begin_menu("Edit"):
            if imgui.menu_item("Undo", "Ctrl+Z", False, bool(editor.history.undo_stack))[0]:
                editor.undo()
            if imgui.menu_item("Redo", "Ctrl+Y", False, bool(editor.history.redo_stack))[0]:
                editor.redo()
            imgui.end_menu()
        if imgui.begin_menu("View"):
            if imgui.menu_item("Frame all", "F", False)[0]:
                editor.frame_all()
            three_d = editor.scene.camera.mode == "3d"
            if imgui.menu_item("3D perspective", "Tab", three_d)[0]:
                editor.toggle_view()
            if imgui.menu_item("Keys and mouse", "H", editor.show_help)[0]:
                editor.toggle_help()
            imgui.end_menu()
        imgui.end_menu_bar()

    def _messages(self, editor: Editor) -> None:
        if editor.error:
            imgui.push_text_wrap_pos(PANEL_WIDTH - 40)
            imgui.text_colored(_ERROR, editor.error)
            imgui.pop_text_wrap_pos()
            self._track("error")
            imgui.same_line()
            if imgui.small_button("x##error"):
                editor.dismiss_error()
            self._track("error:dismiss")

    def _curves(self, editor: Editor) -> None:
        curves = editor.scene.curves
        if not imgui.collapsing_header(f"Curves ({len(curves)})###curves",
                                       imgui.TreeNodeFlags_.default_open):
            self._track("header:curves")
            return
        self._track("header:curves")
        if not curves:
            imgui.text_colored(_DIM, "no curves: ctrl+drag to sketch one")
            return
        row = imgui.get_text_line_height_with_spacing()
        active = editor.active_curve
        imgui.begin_child("curve-list", imgui.ImVec2(0, row * min(len(curves), 5) + 4))
        clipper = imgui.ListClipper()
        clipper.begin(len(curves))
        while clipper.step():
            for index in range(clipper.display_start, clipper.display_end):
                spec = curves[index]
                imgui.color_button(f"##swatch{index}", _rgba(spec.color),
                                   imgui.ColorEditFlags_.no_tooltip,
                                   imgui.ImVec2(row - 4, row - 4))
                imgui.same_line()
                label = spec.name or f"curves[{index}]"
                if imgui.selectable(f"{label}  ({spec.kind})##curve{index}",
                                    index == active)[0]:
                    editor.select_curve(index)
                self._track(f"curve:{index}")
        clipper.end()
        imgui.end_child()

    def _curve(self, editor: Editor) -> None:
        index = editor.active_curve
        if index is None:
            return
        if not imgui.collapsing_header("Curve###curve", imgui.TreeNodeFlags_.default_open):
            self._track("header:curve")
            return
        self._track("header:curve")
        spec = editor.scene.curves[index]
        curve = editor.curve(index)
        imgui.text(f"curves[{index}]: {len(spec.points)} keys, {curve.segments} segments")
        imgui.set_next_item_width(_ITEM_WIDTH)
        if imgui.begin_combo("kind", spec.kind):
            for number, kind in enumerate(KINDS, 1):
                if imgui.selectable(f"{kind}  ({number})", kind == spec.kind)[0]:
                    editor.set_kind(kind)
                self._track(f"kind:{kind}")
            imgui.end_combo()
        self._track("kind")
        changed, _ = imgui.checkbox("closed (O)", bool(spec.closed))
        self._track("closed")
        if changed:
            editor.toggle_closed()
            spec = editor.scene.curves[index]
        selection = editor.selection
        key = selection.key if selection is not None and selection.curve == index else None
        if kind_info(spec.kind).per_key:
            imgui.text_colored(_DIM, f"t, b, c of key {key}" if key is not None
                               else "t, b, c of every key (select one for its own)")
        for name in (*kind_parameters(spec.kind), "width"):
            low, high = PARAMETER_RANGES[name]
            value = parameter_value(spec, name, key or 0)
            fmt = "%.2f"
            if name == "alpha":
                fmt = f"%.2f {_ALPHA_NAMES.get(round(value, 2), '')}"
            imgui.set_next_item_width(_ITEM_WIDTH)
            changed, value = imgui.slider_float(f"{name}##{name}", value, low, high, fmt)
            self._track(f"parameter:{name}")
            gesture = self._gesture(editor, f"parameter:{name}")
            if changed:
                editor.slide_parameter(name, value, gesture)
            self._end_gesture(f"parameter:{name}")

    def _key(self, editor: Editor) -> None:
        selection = editor.selection
        if selection is None or selection.curve >= len(editor.scene.curves):
            return
        spec = editor.scene.curves[selection.curve]
        if selection.key >= len(spec.points):
            return
        if not imgui.collapsing_header("Selected key###key", imgui.TreeNodeFlags_.default_open):
            self._track("header:key")
            return
        self._track("header:key")
        imgui.text(f"key {selection.key} of curves[{selection.curve}]")
        self._coordinates(editor, "key", spec.points[selection.key].copy(),
                          editor.move_selected_key)

    def _coordinates(self, editor: Editor, tag: str, point: Any,
                     move: Callable[[Any, Any], Any]) -> None:
        """A typed field per coordinate of ``point``; an entered value goes to
        ``move(point, gesture)`` (one undo step per field while it is being typed in)."""
        for axis, name in enumerate("xyz"[: len(point)]):
            imgui.set_next_item_width(_ITEM_WIDTH)
            changed, value = imgui.input_double(f"{name}##{tag}{axis}", float(point[axis]),
                                                0.0, 0.0, "%.6g")
            self._track(f"{tag}:{axis}")
            gesture = self._gesture(editor, f"{tag}:{axis}")
            if changed and value != point[axis]:
                point[axis] = value
                move(point, gesture)
            self._end_gesture(f"{tag}:{axis}")

    def _overlays(self, editor: Editor) -> None:
        if not imgui.collapsing_header("Overlays###overlays"):
            self._track("header:overlays")
            return
        self._track("header:overlays")
        overlays = editor.scene.overlays
        for field in dataclasses.fields(Overlays):
            value = getattr(overlays, field.name)
            if value is not None and not isinstance(value, bool):
                continue
            shown = _shown(editor, field.name, value)
            shortcut = _OVERLAY_KEYS.get(field.name)
            label = _label(field.name) + (f" ({shortcut.upper()})" if shortcut else "")
            if value is None:
                label += " (auto)"
            changed, _ = imgui.checkbox(f"{label}##{field.name}", shown)
            self._track(f"overlay:{field.name}")
            if value is None and imgui.is_item_hovered():
                imgui.set_tooltip("automatic: " + _AUTOMATIC.get(field.name, "on in 3D"))
            if changed:
                editor.set_overlay(field.name, not shown)
        if overlays.continuity_markers:
            imgui.text_colored(_DIM, "joints:")
            for order, color in CONTINUITY_COLORS.items():
                imgui.same_line()
                imgui.color_button(f"##{order}", _rgba(color), imgui.ColorEditFlags_.no_tooltip,
                                   imgui.ImVec2(10, 10))
                imgui.same_line()
                imgui.text(order)

    def _animation(self, editor: Editor) -> None:
        if not imgui.collapsing_header("Animation###animation"):
            self._track("header:animation")
            return
        self._track("header:animation")
        if imgui.button("Pause (space)" if editor.playing else "Play (space)"):
            editor.toggle_playing()
        self._track("animation:play")
        imgui.set_next_item_width(_ITEM_WIDTH)
        changed, speed = imgui.slider_float("speed", float(editor.speed), 1 / 64, 64.0,
                                            "x%.2f", imgui.SliderFlags_.logarithmic)
        self._track("animation:speed")
        if changed:
            editor.set_speed(speed)
        imgui.set_next_item_width(_ITEM_WIDTH)
        changed, phase = imgui.slider_float("position", float(editor.phase), 0.0, 0.999,
                                            "%.3f")
        self._track("animation:phase")
        if changed:
            editor.set_phase(phase)
        time_text = editor.animation_time()     # the current time on the path (issue 21)
        if time_text is not None:
            imgui.text(time_text)
            self._track("animation:time")

    def _sketch(self, editor: Editor) -> None:
        if not imgui.collapsing_header("Sketch###sketch"):
            self._track("header:sketch")
            return
        self._track("header:sketch")
        imgui.text_colored(_DIM, "ctrl+drag on empty canvas")
        low, high = SKETCH_TOLERANCE_RANGE
        imgui.set_next_item_width(_ITEM_WIDTH)
        changed, value = imgui.slider_float("tolerance", float(editor.sketch_tolerance),
                                            low, high, "%.2f px",
                                            imgui.SliderFlags_.logarithmic)
        self._track("sketch:tolerance")
        if changed:
            editor.set_sketch_tolerance(value)

    def _footer(self, editor: Editor, frame_rate: float, frame_ms: float) -> None:
        imgui.separator()
        mode = editor.scene.camera.mode.upper()
        imgui.text_colored(_DIM, f"{mode}  {frame_rate:3.0f} frames/s  {frame_ms:5.1f} ms")
        if imgui.is_item_hovered():
            imgui.set_tooltip("frames drawn in the last second; time to draw the last one "
                              "(frames are drawn on events, not continuously)")
        self._track("frame-rate")
        if editor.status and editor.status != editor.error:
            imgui.push_text_wrap_pos(PANEL_WIDTH - 16)
            imgui.text_colored(_DIM, editor.status)
            imgui.pop_text_wrap_pos()
            self._track("status")
        imgui.text_colored(_DIM, "H: keys and mouse")

    # ------------------------------------------------------------------ help

