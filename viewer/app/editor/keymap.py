"""The keymap: one table of what every key and gesture does, and the help made from it.

Each :class:`Entry` of :data:`TABLE` is one line of the help overlay (H): the keys as the
user reads them, what they do, and the :class:`Binding`\\ s behind it — a :class:`Chord`
(key name and modifiers) and the :class:`~viewer.app.editor.Editor` method it calls, with
its arguments. :func:`lookup` dispatches from the same table, so a binding without help,
or help without a binding, cannot happen. Mouse gestures are entries too; their
modifiers (:data:`DRAG_ALONG_VIEW`, :data:`DRAG_SNAP`, :data:`DRAG_PAN`, :data:`DRAG_SKETCH`)
are the ones the editor's mouse handling reads. The sketch gesture (Ctrl + left-drag on
empty canvas) is listed after the keys: the first eight entries are the older gestures,
in the order the help has always shown them.

Key names are what :meth:`Editor.key <viewer.app.editor.Editor.key>` receives: a
lowercase letter or digit, or ``tab``, ``delete``, ``backspace``, ``escape``, ``space``,
``equal``, ``minus``, ``left_bracket``, ``right_bracket``. Alt is no key modifier, and
Shift with a key that has no Shift binding does what the key does alone.

Examples
--------
>>> lookup("z", CTRL | SHIFT)
Binding(chord=Chord(key='z', mods=3), action='redo', args=())
>>> lookup("6", 0).args, lookup("6", SHIFT).args          # shift: the key's own binding
(('bezier',), ('bezier',))
>>> KEY_HELP[8]
('1-7', 'kind: natural hermite cardinal catmull-rom k-b bezier b-spline')
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from viewer.scene import KINDS

from .constants import ALT, CTRL, SHIFT

__all__ = [
    "Chord", "Binding", "Entry", "TABLE", "BINDINGS", "KEY_HELP", "DRAG_ALONG_VIEW",
    "DRAG_SNAP", "DRAG_PAN", "DRAG_SKETCH", "WINDOW_ACTIONS", "lookup", "help_lines",
]

#: Modifiers of mouse drags: along the view direction, snapped to the grid, pan.
DRAG_ALONG_VIEW, DRAG_SNAP, DRAG_PAN = ALT, CTRL, SHIFT
#: Left-drag on empty canvas with this modifier sketches a curve. NB: Shift is pan and Alt
#: is taken by many window managers (Alt-drag moves the window); Ctrl on a *point* snaps,
#: on empty canvas it was unused.
DRAG_SKETCH = CTRL

_MODIFIER_NAMES = ((CTRL, "ctrl"), (SHIFT, "shift"), (ALT, "alt"))
_KEY_NAMES = {"left_bracket": "[", "right_bracket": "]", "equal": "=", "minus": "-"}
_KIND_ABBREVIATIONS = {"kochanek-bartels": "k-b"}


def _modifiers(mods: int) -> str:
    """``"ctrl+shift+"`` for CTRL | SHIFT: the prefix a chord or gesture is written with."""
    return "".join(f"{name}+" for bit, name in _MODIFIER_NAMES if mods & bit)


@dataclass(frozen=True)
class Chord:
    """A key (as :meth:`Editor.key` names it) with modifiers (SHIFT, CTRL)."""

    key: str
    mods: int = 0

    @property
    def label(self) -> str:
        """As the help writes it: ``"ctrl+shift+z"``, ``"["``."""
        return _modifiers(self.mods) + _KEY_NAMES.get(self.key, self.key)


@dataclass(frozen=True)
class Binding:
    """``chord`` calls ``Editor.<action>(*args)``."""

    chord: Chord
    action: str
    args: tuple[Any, ...] = ()


@dataclass(frozen=True)
class Entry:
    """One help line: ``keys`` (as the user reads them) do ``help``.

    ``bindings`` are the chords behind a key entry; a mouse gesture has none (the editor's
    mouse methods handle it).
    """

    keys: str
    help: str
    bindings: tuple[Binding, ...] = ()


def _bind(key: str, action: str, *args: Any, mods: int = 0) -> Binding:
    return Binding(Chord(key, mods), action, args)


def _keys(help: str, *bindings: Binding, keys: str | None = None) -> Entry:
    """An entry whose keys are written from its chords unless given: ``"t / shift+t"``."""
    if keys is None:
        keys = " / ".join(binding.chord.label for binding in bindings)
    return Entry(keys, help, bindings)


def _stepper(key: str, name: str, help: str) -> Entry:
    """``key`` steps parameter ``name`` up, Shift + ``key`` down."""
    return _keys(help, _bind(key, "step_parameter", name, 1.0),
                 _bind(key, "step_parameter", name, -1.0, mods=SHIFT))


def _overlay(key: str, name: str, what: str) -> Entry:
    return _keys(f"overlay: {what}", _bind(key, "toggle_overlay", name))


_MOUSE = (
    Entry("left-drag point", "move it in the view plane (through its depth)"),
    Entry(f"{_modifiers(DRAG_ALONG_VIEW)}left-drag point", "move it along the view direction"),
    Entry(f"{_modifiers(DRAG_SNAP)}left-drag", "snap the dragged point to the grid"),
    Entry("left-drag handle", "tangent (ghost handles make the curve Hermite)"),
    Entry("left-drag empty", "orbit (3D) / pan (2D)"),
    Entry(f"middle/{_modifiers(DRAG_PAN)[:-1]}-drag", "pan"),
    Entry("wheel", "zoom to the cursor"),
    Entry("double-click", "insert on the curve / extend it near an end key (80 px)"),
)

#: Every key and mouse gesture, in the order the help lists them.
TABLE: tuple[Entry, ...] = (
    *_MOUSE,
    _keys("kind: " + " ".join(_KIND_ABBREVIATIONS.get(kind, kind) for kind in KINDS),
          *(_bind(str(number), "set_kind", kind) for number, kind in enumerate(KINDS, 1)),
          keys=f"1-{len(KINDS)}"),
    _stepper("t", "tension", "tension + / -"),
    _stepper("b", "bias", "bias + / - (per selected key for k-b)"),
    _stepper("c", "continuity", "continuity + / - (per selected key for k-b)"),
    _keys("catmull-rom alpha 0 -> 0.5 -> 1", _bind("a", "cycle_alpha")),
    _stepper("w", "width", "line width + / -"),
    _keys("toggle closed", _bind("o", "toggle_closed")),
    _keys("delete the selected key", _bind("delete", "delete_selected"),
          _bind("backspace", "delete_selected")),
    _keys("previous / next curve", _bind("left_bracket", "cycle_curve", -1),
          _bind("right_bracket", "cycle_curve", 1)),
    _keys("deselect", _bind("escape", "deselect")),
    _overlay("g", "control_graph", "control graph"),
    _overlay("x", "convex_hull", "convex hull"),
    _overlay("v", "control_points", "control points"),
    _overlay("n", "tangents", "tangent handles"),
    _overlay("m", "curvature_comb", "curvature comb"),
    _overlay("j", "continuity_markers", "continuity markers"),
    _keys("play / pause the marker", _bind("space", "toggle_playing")),
    _keys("marker faster / slower", _bind("equal", "marker_faster"),
          _bind("minus", "marker_slower")),
    _keys("frame all", _bind("f", "frame_all")),
    _keys("2D top view / 3D perspective", _bind("tab", "toggle_view")),
    _keys("undo", _bind("z", "undo", mods=CTRL)),
    _keys("redo", _bind("y", "redo", mods=CTRL), _bind("z", "redo", mods=CTRL | SHIFT)),
    _keys("save (a points file or drawing: STEM.json beside it)",
          _bind("s", "save_scene", mods=CTRL)),
    _keys("save as", _bind("s", "request_save_as", mods=CTRL | SHIFT)),
    _keys("open a scene, points file or drawing", _bind("o", "request_open", mods=CTRL)),
    _keys("screenshot (PNG)", _bind("p", "request_screenshot")),
    _keys("help on / off", _bind("h", "toggle_help")),
    _keys("close (unsaved edits: asks to save, discard or cancel)",
          _bind("q", "request_close", mods=CTRL)),
    Entry(f"{_modifiers(DRAG_SKETCH)}left-drag empty",
          "sketch a curve (fitted on release; tolerance in pixels on the panel)"),
)

#: Every key binding of the table, in its order.
BINDINGS: tuple[Binding, ...] = tuple(b for entry in TABLE for b in entry.bindings)
_BY_CHORD: dict[tuple[str, int], Binding] = {
    (b.chord.key, b.chord.mods): b for b in BINDINGS
}

#: Actions that reach the editor even while a panel text field has the keyboard.
WINDOW_ACTIONS = frozenset({"request_close", "save_scene", "request_save_as", "request_open"})

#: ``(keys, what they do)`` for every entry of :data:`TABLE`, as the help overlay lists them.
KEY_HELP: tuple[tuple[str, str], ...] = tuple((entry.keys, entry.help) for entry in TABLE)


def lookup(key: str, mods: int = 0) -> Binding | None:
    """The binding of ``key`` pressed with ``mods``; None when the key does nothing.

    Alt is ignored; Shift falls back to the key's binding without it.
    """
    mods &= SHIFT | CTRL
    binding = _BY_CHORD.get((key, mods))
    if binding is None and mods & SHIFT:
        binding = _BY_CHORD.get((key, mods & ~SHIFT))
    return binding


def help_lines() -> list[str]:
    """The help overlay's text: a title, then one line per entry of :data:`TABLE`."""
    return ["keys and mouse"] + [f"{keys:<22} {what}" for keys, what in KEY_HELP]
