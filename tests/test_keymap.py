"""viewer.app.editor.keymap: one table for the bindings and the help.

Every binding has help text and shows up in it, no two bindings share a chord, every
binding reaches an Editor method that does something, and keys outside the table do
nothing at all.
"""

from __future__ import annotations

import copy
import re

import numpy as np
import pytest

from viewer.app.editor import ALT, CTRL, KEY_HELP, SHIFT, Editor, keymap
from viewer.app.editor.picking import Pick
from viewer.scene import KINDS, Camera, CurveSpec, Scene


def editor_with_selection(tmp_path) -> Editor:
    scene = Scene(size=(400, 300), camera=Camera(bounds=(0, 0, 400, 300)), curves=[
        CurveSpec("kochanek-bartels", [[100, 150], [200, 220], [300, 120], [360, 200]]),
        CurveSpec("catmull-rom", [[50, 50], [150, 80], [250, 40]])])
    editor = Editor(scene, tmp_path / "scene.json")
    editor.selection = Pick(0, 1)
    return editor


def state(editor: Editor):
    camera = editor.scene.camera
    return (repr(editor.scene.curves), repr(editor.scene.overlays), editor.selection,
            editor.current_curve, editor.status, editor.show_help, editor.screenshot_requested,
            editor.close_requested, editor.playing, editor.marker_visible, editor.speed,
            camera.mode, camera.bounds, camera.eye, camera.target, editor.modified)


def test_every_binding_has_help_text():
    for entry in keymap.TABLE:
        assert entry.keys.strip() and entry.help.strip(), entry
    for binding in keymap.BINDINGS:
        entry = next(e for e in keymap.TABLE if binding in e.bindings)
        assert entry.help and (entry.keys, entry.help) in KEY_HELP


def test_help_lists_every_binding():
    lines = Editor(Scene.demo()).help_lines()
    assert lines[0] == "keys and mouse" and len(lines) == len(keymap.TABLE) + 1
    for entry, line in zip(keymap.TABLE, lines[1:], strict=True):
        assert line.startswith(entry.keys) and line.endswith(entry.help)
        shown = entry.keys.split(" / ")
        for binding in entry.bindings:
            label = binding.chord.label
            ranged = [s for s in shown if re.fullmatch(r"\d-\d", s)]
            in_range = bool(ranged) and label.isdigit() and any(
                int(r[0]) <= int(label) <= int(r[2]) for r in ranged)
            assert label in shown or in_range, (label, entry.keys)
    # The help writes modifiers and key names as a user reads them.
    labels = {b.chord.label for b in keymap.BINDINGS}
    assert {"ctrl+z", "ctrl+shift+z", "shift+t", "[", "]", "=", "-"} <= labels
    assert KEY_HELP[8][0] == f"1-{len(KINDS)}"


def test_no_two_bindings_clash():
    chords = [(b.chord.key, b.chord.mods) for b in keymap.BINDINGS]
    assert len(chords) == len(set(chords))
    for key, mods in chords:
        assert mods & ~(SHIFT | CTRL) == 0        # Alt is no key modifier
        assert keymap.lookup(key, mods).chord == keymap.Chord(key, mods)
    helps = [entry.keys for entry in keymap.TABLE]
    assert len(helps) == len(set(helps))


def test_lookup_falls_back_from_shift_and_ignores_alt():
    assert keymap.lookup("o", SHIFT).action == "toggle_closed"
    assert keymap.lookup("t", SHIFT).args == ("tension", -1.0)
    assert keymap.lookup("t", ALT).args == ("tension", 1.0)
    assert keymap.lookup("y", CTRL | SHIFT).action == "redo"
    assert keymap.lookup("t", CTRL) is None and keymap.lookup("z", SHIFT) is None


def test_every_binding_reaches_an_editor_method_that_does_something(tmp_path):
    for binding in keymap.BINDINGS:
        editor = editor_with_selection(tmp_path)
        # NB: on an editor, not its class: the class holds most actions as Shared
        # descriptors that reach the part (session, edits, controller) doing the work.
        assert callable(getattr(editor, binding.action, None)), binding
        if binding.action in ("undo", "redo"):
            editor.key("x")                        # something to undo
            if binding.action == "redo":
                editor.key("z", CTRL)
        before = state(editor)
        editor.key(binding.chord.key, binding.chord.mods)
        if binding.action == "set_kind":              # kochanek-bartels already is one
            assert editor.scene.curves[0].kind == binding.args[0], binding
        else:
            assert state(editor) != before, binding


@pytest.mark.parametrize("key, mods", [
    ("k", 0), ("8", 0), ("0", 0), ("1", CTRL), ("t", CTRL), ("z", 0), ("z", SHIFT),
    ("q", 0), ("s", 0), ("y", 0), ("enter", 0), ("f1", 0)])
def test_keys_outside_the_table_do_nothing(tmp_path, key, mods):
    assert keymap.lookup(key, mods) is None
    editor = editor_with_selection(tmp_path)
    before, curves = state(editor), copy.deepcopy(editor.scene.curves)
    editor.key(key, mods)
    assert state(editor) == before and editor.scene.curves == curves
    assert not list(tmp_path.iterdir())


def test_mouse_gestures_are_in_the_help_with_the_modifiers_the_drags_read():
    text = "\n".join(keymap.help_lines())
    for gesture in ("left-drag point", "alt+left-drag point", "ctrl+left-drag",
                    "left-drag handle", "left-drag empty", "middle/shift-drag", "wheel",
                    "double-click"):
        assert gesture in text
    assert (keymap.DRAG_ALONG_VIEW, keymap.DRAG_SNAP, keymap.DRAG_PAN) == (ALT, CTRL, SHIFT)
    assert np.all([not e.bindings for e in keymap.TABLE[:8]])
