"""The Surface section of the window's panel (:class:`SurfaceSection`, part of
:class:`viewer.app.imgui_panel.Panel`): the active surface's form, kinds and closed
directions, its shading, isocurves, normals and net, and a net surface's kind parameters
per direction. Its own module so that the surface work has it in one piece.
"""

from __future__ import annotations

from typing import Any

from splines.registry import kind_info
from viewer.app.editor import Editor, surface_edit
from viewer.app.editor.operations import PARAMETER_RANGES
from viewer.app.imgui_backend import imgui
from viewer.scene.schema import MAX_ISOCURVES, SHADINGS

__all__ = ["SurfaceSection", "ITEM_WIDTH"]

#: Widgets leave this much room for their labels on the right (the whole panel's rule).
ITEM_WIDTH = -90.0
_ITEM_WIDTH = ITEM_WIDTH


class SurfaceSection:
    """The panel's Surface section; the :class:`~viewer.app.imgui_panel.Panel` it is part
    of gives ``_track``, ``_gesture``, ``_end_gesture`` and ``_coordinates``.

    Examples
    --------
    >>> from viewer.app.imgui_panel import Panel
    >>> issubclass(Panel, SurfaceSection)
    True
    """

    _track: Any
    _gesture: Any
    _end_gesture: Any
    _coordinates: Any

    def _surface(self, editor: Editor) -> None:
        """The active surface (:attr:`Editor.active_surface`): its form, kinds and closed
        directions, a net's kind parameters, its shading mode, isocurve counts, and whether
        its net (and so draggable) and its normals are shown."""
        index = editor.active_surface
        if index is None:
            return
        if not imgui.collapsing_header("Surface###surface", imgui.TreeNodeFlags_.default_open):
            self._track("header:surface")
            return
        self._track("header:surface")
        spec = editor.scene.surfaces[index]
        label = f" {spec.name}" if spec.name else ""
        if spec.source is not None:
            curves = ", ".join(str(c) for c in spec.source.get("curves", []))
            imgui.text(f"surfaces[{index}]{label}: {spec.source['op']} of curves {curves}")
        elif spec.patches is not None:
            imgui.text(f"surfaces[{index}]{label}: {len(spec.patches)} Bezier patches")
        else:
            rows, cols = spec.net.shape[:2]
            imgui.text(f"surfaces[{index}]{label}: net {rows} x {cols}")
        if spec.source is None:
            kind_u, kind_v = spec.kinds
            imgui.text(f"kind u: {kind_u}, v: {kind_v}")
            closed_u, closed_v = ("closed" if c else "open" for c in spec.closed)
            imgui.text(f"u {closed_u}, v {closed_v}")
            self._track("surface:form")
            if spec.patches is None:
                self._surface_parameters(editor, index, spec)
        imgui.set_next_item_width(_ITEM_WIDTH)
        if imgui.begin_combo("shading", spec.shading):
            for mode in SHADINGS:
                if imgui.selectable(mode, mode == spec.shading)[0]:
                    editor.set_surface_field(index, "shading", mode)
                self._track(f"shading:{mode}")
            imgui.end_combo()
        self._track("shading")
        counts = list(spec.isocurves)
        for axis, name in enumerate("uv"):
            imgui.set_next_item_width(_ITEM_WIDTH)
            changed, count = imgui.input_int(f"isocurves {name}##iso{axis}", int(counts[axis]))
            self._track(f"isocurves:{name}")
            if changed and count != counts[axis]:
                counts[axis] = min(max(count, 0), MAX_ISOCURVES)
                editor.set_surface_field(index, "isocurves", counts)
        if spec.source is None:
            changed, shown = imgui.checkbox("net (drag its points)", bool(spec.show_net))
            self._track("surface:net")
            if changed:
                editor.set_surface_field(index, "show_net", bool(shown))
        changed, shown = imgui.checkbox("normals", bool(spec.show_normals))
        self._track("surface:normals")
        if changed:
            editor.set_surface_field(index, "show_normals", bool(shown))
        pick = editor.surface_selection
        if pick is None or pick.surface != index:
            return
        imgui.text(f"point {list(pick.index)}")
        self._coordinates(editor, "net", surface_edit.net_point(editor.scene, pick),
                          editor.move_selected_net_point)

    def _surface_parameters(self, editor: Editor, index: int, spec: Any) -> None:
        """A net's kind parameters: a slider per direction whose kind takes the parameter
        (``tension u``, ``tension v``: each its own value, a pair in the file once they
        differ), and ``ends`` (natural / open) of an open b-spline direction. Each slider
        held is one undo step."""
        for name in ("tension", "bias", "continuity", "ends"):
            value = getattr(spec, name)
            pair = list(value) if isinstance(value, tuple) else [value, value]
            takes = [kind_info(kind).takes(name) for kind in spec.kinds]

            def chosen(half: int, new: Any, pair: list = pair, takes: list = takes) -> Any:
                # NB: a parameter only one direction takes stays one value.
                if not takes[1 - half]:
                    return new
                both = list(pair)
                both[half] = new
                return both

            for half, (direction, kind) in enumerate(zip("uv", spec.kinds, strict=True)):
                if not takes[half]:
                    continue
                tag = f"surface:{name}:{direction}"
                imgui.set_next_item_width(_ITEM_WIDTH)
                if name == "ends":
                    # NB: surfaces offer no "clamped" (it needs a tangent per row).
                    choices = [e for e in kind_info(kind).ends if e != "clamped"]
                    if len(choices) < 2 or spec.closed[half]:
                        continue
                    if imgui.begin_combo(f"ends {direction}##{tag}", pair[half]):
                        for choice in choices:
                            if imgui.selectable(choice, choice == pair[half])[0]:
                                editor.set_surface_field(index, name, chosen(half, choice))
                            self._track(f"{tag}:{choice}")
                        imgui.end_combo()
                    self._track(tag)
                    continue
                low, high = PARAMETER_RANGES[name]
                changed, slid = imgui.slider_float(f"{name} {direction}##{tag}",
                                                   float(pair[half]), low, high, "%.2f")
                self._track(tag)
                gesture = self._gesture(editor, tag)
                if changed:
                    editor.set_surface_field(index, name, chosen(half, slid), gesture)
                self._end_gesture(tag)
