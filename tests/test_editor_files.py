"""viewer.app.editor's files: where a scene saves, failures that keep the editor going,
questions for the user, autosave of the recovery copy and its offer on the next open.

The files on disk are the reference: each test reads back what the editor wrote (or
checks that it wrote nothing) with :meth:`Scene.load` and the bytes themselves.
"""

from __future__ import annotations

import os
import stat
import time

import numpy as np
import pytest

from viewer.app.editor import CTRL, LEFT, SHIFT, Editor
from viewer.app.editor import files as editor_files
from viewer.app.editor.files import AUTOSAVE_SECONDS
from viewer.scene import Camera, CurveSpec, Scene

KEYS = [[100.0, 150.0], [200.0, 220.0], [300.0, 120.0], [360.0, 200.0]]


def scene_2d() -> Scene:
    return Scene(size=(400, 300), camera=Camera(bounds=(0, 0, 400, 300)),
                 curves=[CurveSpec("catmull-rom", KEYS)])


def drag(editor: Editor, start, end, mods: int = 0) -> None:
    editor.mouse_down(*start, LEFT, mods, time=0.0)
    for f in (0.5, 1.0):
        editor.mouse_move(*(np.asarray(start) + f * (np.asarray(end) - start)), mods)
    editor.mouse_up(*end, LEFT, mods)


def read_only(path) -> None:
    path.chmod(stat.S_IMODE(path.stat().st_mode) & ~0o222)


# ---------------------------------------------------------------------------- where it saves


def test_a_points_file_saves_to_stem_json_beside_it(tmp_path):
    points = tmp_path / "horse.csv"
    points.write_text("1,2\n3,4\n5,1\n")
    editor = Editor(scene_2d(), points)
    assert editor.path == tmp_path / "horse.json"
    assert editor.recovery_path() == tmp_path / "horse.recovery.json"
    assert editor.save_scene() and editor.prompt is None
    assert Scene.load(tmp_path / "horse.json").curves == editor.scene.curves
    assert points.read_text() == "1,2\n3,4\n5,1\n"


def test_overwriting_a_file_it_did_not_open_asks_first(tmp_path):
    (tmp_path / "horse.csv").write_text("1,2\n3,4\n5,1\n")
    beside = tmp_path / "horse.json"
    Scene.demo().save(beside)
    before = beside.read_bytes()
    editor = Editor(scene_2d(), tmp_path / "horse.csv")
    assert not editor.save_scene()
    assert editor.prompt.kind == "overwrite" and editor.prompt.path == beside
    assert beside.read_bytes() == before
    editor.answer(False)                                  # no: nothing written
    assert editor.prompt is None and beside.read_bytes() == before
    editor.key("s", CTRL)
    editor.answer(True)                                   # yes: written
    assert Scene.load(beside).curves == editor.scene.curves
    drag(editor, (100, 150), (110, 150))
    assert editor.save_scene() and editor.prompt is None  # its own file now: no question


def test_the_scene_file_it_opened_saves_without_a_question(tmp_path):
    path = tmp_path / "scene.json"
    scene_2d().save(path)
    editor = Editor(Scene.load(path), path)
    drag(editor, (100, 150), (120, 150))
    assert editor.save_scene() and editor.prompt is None and not editor.modified


def test_no_file_asks_for_a_name_and_save_as_adds_json(tmp_path):
    editor = Editor(scene_2d())
    editor.key("s", CTRL)
    assert editor.prompt.kind == "save_as"
    editor.answer(True, tmp_path / "drawing")
    assert editor.path == tmp_path / "drawing.json" and not editor.modified
    assert Scene.load(tmp_path / "drawing.json").curves == editor.scene.curves
    assert not list(tmp_path.glob("untitled*"))


def test_ctrl_shift_s_and_ctrl_o_ask_in_the_panel(tmp_path):
    editor = Editor(scene_2d(), tmp_path / "scene.json")
    editor.key("s", CTRL | SHIFT)
    assert editor.prompt.kind == "save_as" and editor.prompt.path == tmp_path / "scene.json"
    editor.answer(False)
    editor.key("o", CTRL)
    assert editor.prompt.kind == "open" and editor.prompt.path == tmp_path
    assert not list(tmp_path.iterdir())


# ---------------------------------------------------------------------------- failures


def test_a_read_only_file_is_not_saved_and_nothing_raises(tmp_path):
    path = tmp_path / "scene.json"
    scene_2d().save(path)
    before = path.read_bytes()
    read_only(path)
    editor = Editor(Scene.load(path), path)
    drag(editor, (100, 150), (120, 150))
    editor.key("s", CTRL)                                   # no exception out of a key
    assert "read-only" in editor.error and editor.error in editor.status
    assert editor.modified and path.read_bytes() == before
    assert editor.notices[-1]["event"] == "save" and not editor.notices[-1]["ok"]
    with pytest.raises(OSError, match="read-only"):         # the script API raises
        editor.save()
    # Save As somewhere writable works, and clears the error.
    assert editor.save_as(tmp_path / "copy.json")
    assert editor.error == "" and not editor.modified
    editor.dismiss_error()


def test_a_missing_or_read_only_folder_is_an_error_not_a_crash(tmp_path):
    editor = Editor(scene_2d(), tmp_path / "scene.json")
    assert not editor.save_as(tmp_path / "missing" / "scene.json")
    assert "no folder" in editor.error
    locked = tmp_path / "locked"
    locked.mkdir()
    read_only(locked)
    try:
        assert not editor.save_as(locked / "scene.json")
        assert "read-only" in editor.error
        assert editor.screenshot_folder_problem(locked) is not None
        assert editor.screenshot_folder_problem(tmp_path) is None
    finally:
        locked.chmod(0o755)
    assert not (locked / "scene.json").exists()


def test_open_a_file_that_does_not_load_changes_nothing(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    editor = Editor(scene_2d(), tmp_path / "scene.json")
    curves = [spec.points.copy() for spec in editor.scene.curves]
    assert not editor.open(bad)
    assert "NOT opened" in editor.error and "bad.json" in editor.error
    np.testing.assert_array_equal(editor.scene.curves[0].points, curves[0])
    assert editor.path == tmp_path / "scene.json"


# ---------------------------------------------------------------------------- open


def test_open_replaces_the_scene_in_place_and_keeps_unsaved_edits(tmp_path):
    first = tmp_path / "first.json"
    scene_2d().save(first)
    other = tmp_path / "zebra.csv"
    other.write_text("0,0\n100,50\n200,0\n")
    editor = Editor(Scene.load(first), first)
    scene = editor.scene
    drag(editor, (100, 150), (120, 150))
    assert editor.open(other)
    assert editor.scene is scene                        # the same object, new contents
    np.testing.assert_array_equal(scene.curves[0].points, [[0, 0], [100, 50], [200, 0]])
    assert editor.path == tmp_path / "zebra.json" and not editor.modified
    assert not editor.history.undo_stack and editor.curve(0).segments == 2
    kept = Scene.load(tmp_path / "first.recovery.json")  # the edit of first.json
    np.testing.assert_allclose(kept.curves[0].points[0], [120, 150])
    assert editor.notices[-1] == {"event": "open", "path": str(other)}


# ---------------------------------------------------------------------------- autosave


def test_autosave_writes_within_the_period_and_holds_every_edit(tmp_path):
    path = tmp_path / "scene.json"
    scene_2d().save(path)
    editor = Editor(Scene.load(path), path)
    recovery = tmp_path / "scene.recovery.json"
    assert editor.autosave(now=0.0) is None and not recovery.exists()   # nothing edited
    editor.mouse_down(100, 150, LEFT, time=0.0)
    editor.mouse_move(110, 150)
    assert editor.autosave(now=10.0) == recovery                        # at once
    editor.mouse_move(130, 140)                                         # same drag
    assert editor.autosave(now=10.0 + AUTOSAVE_SECONDS / 2) is None     # not yet
    assert editor.autosave(now=10.0 + AUTOSAVE_SECONDS) == recovery
    editor.mouse_up(130, 140, LEFT)
    np.testing.assert_allclose(Scene.load(recovery).curves[0].points[0], [130, 160])
    editor.key("x")                                                     # an overlay
    assert editor.autosave(now=20.0) == recovery
    assert Scene.load(recovery).overlays.convex_hull
    assert Scene.load(path).curves[0].points[0].tolist() == KEYS[0]     # file untouched
    # Back to the saved state: the recovery copy goes.
    editor.undo()
    editor.undo()
    assert not editor.modified
    editor.autosave(now=30.0)
    assert not recovery.exists()


def test_saving_removes_the_recovery_copy(tmp_path):
    path = tmp_path / "scene.json"
    scene_2d().save(path)
    editor = Editor(Scene.load(path), path)
    drag(editor, (100, 150), (120, 150))
    editor.autosave(now=0.0)
    assert editor.recovery_path().exists()
    editor.save_scene()
    assert not editor.recovery_path().exists()
    assert editor.close() is None


def test_a_newer_recovery_copy_is_offered_and_restores_as_an_undoable_edit(tmp_path):
    path = tmp_path / "scene.json"
    scene_2d().save(path)
    editor = Editor(Scene.load(path), path)
    drag(editor, (100, 150), (150, 100))
    editor.autosave(now=0.0)
    edited = [spec.points.copy() for spec in editor.scene.curves]
    # "killed": a new editor on the same file.
    again = Editor(Scene.load(path), path)
    assert again.check_recovery() == editor.recovery_path()
    assert again.prompt.kind == "recovery" and "Restore" in again.prompt.message
    drag(again, (200, 80), (210, 80))
    assert again.autosave(now=0.0) is None            # an unanswered offer is kept
    np.testing.assert_allclose(Scene.load(again.recovery_path()).curves[0].points[0],
                               edited[0][0])
    again.answer(True)
    np.testing.assert_allclose(again.scene.curves[0].points, edited[0])
    assert again.modified and Scene.load(path).curves[0].points[0].tolist() == KEYS[0]
    again.undo()
    np.testing.assert_allclose(again.scene.curves[0].points[0], KEYS[0])


def test_an_older_recovery_copy_is_not_offered_and_discard_deletes_it(tmp_path):
    path = tmp_path / "scene.json"
    scene_2d().save(path)
    recovery = tmp_path / "scene.recovery.json"
    scene_2d().save(recovery)
    old = time.time() - 60
    os.utime(recovery, (old, old))
    editor = Editor(Scene.load(path), path)
    assert editor.check_recovery() is None and editor.prompt is None
    os.utime(recovery, None)
    assert editor.check_recovery() == recovery
    editor.answer(False)
    assert not recovery.exists() and editor.prompt is None


def test_files_module_paths():
    assert editor_files.save_target(None) is None
    assert editor_files.save_target("a/b.JSON").name == "b.JSON"
    assert editor_files.save_target("a/b.svg").name == "b.json"
    assert editor_files.recovery_path(None).name == "untitled.recovery.json"


def test_a_slow_to_write_scene_waits_for_a_pause_in_the_edits(tmp_path):
    path = tmp_path / "scene.json"
    scene_2d().save(path)
    editor = Editor(Scene.load(path), path)
    recovery = editor.recovery_path()
    editor.session.recovery.cost = 2 * editor_files.AUTOSAVE_BUSY_SECONDS   # as if it were large
    quiet = editor_files.AUTOSAVE_QUIET_SECONDS
    editor.mouse_down(100, 150, LEFT, time=0.0)
    now = 100.0
    for step in range(30):                      # a drag: an edit every 0.1 s for 3 s
        editor.mouse_move(100 + step, 150)
        assert editor.autosave(now=now) is None
        now += 0.1
    editor.mouse_up(129, 150, LEFT)
    assert editor.autosave(now=now + quiet / 2) is None and not recovery.exists()
    assert editor.autosave(now=now + quiet) == recovery       # the pause: written
    np.testing.assert_allclose(Scene.load(recovery).curves[0].points[0], [129, 150])
    assert editor.notices[-1]["event"] == "autosave"


def test_open_an_unknown_file_type_is_an_error_not_an_exception(tmp_path):
    odd = tmp_path / "points.xyz"
    odd.write_text("1 2\n")
    editor = Editor(scene_2d(), tmp_path / "scene.json")
    assert not editor.open(odd)
    assert "NOT opened" in editor.error and "xyz" in editor.error
    assert not editor.open(tmp_path)                     # a folder
    assert "folder" in editor.error


def test_save_as_an_empty_name_or_a_folder(tmp_path):
    editor = Editor(scene_2d(), tmp_path / "scene.json")
    assert not editor.save_as("  ") and "file name" in editor.status
    folder = tmp_path / "out"
    folder.mkdir()
    assert editor.save_as(folder)
    assert (folder / "scene.json").exists() and editor.path == folder / "scene.json"


# ---------------------------------------------------------------------------- closing


def _edited(tmp_path):
    path = tmp_path / "scene.json"
    scene_2d().save(path)
    editor = Editor(Scene.load(path), path)
    drag(editor, (100, 150), (120, 150))
    editor.autosave(now=0.0)
    return path, editor


def test_ctrl_q_without_edits_closes_at_once(tmp_path):
    path = tmp_path / "scene.json"
    scene_2d().save(path)
    editor = Editor(Scene.load(path), path)
    editor.key("q", CTRL)
    assert editor.close_requested and editor.prompt is None


def test_ctrl_q_with_edits_asks_and_cancel_keeps_everything(tmp_path):
    path, editor = _edited(tmp_path)
    editor.key("q", CTRL)
    assert not editor.close_requested and editor.prompt.kind == "close"
    assert editor.recovery_path().exists()          # until the answer
    editor.mouse_down(200, 80, LEFT, time=5.0)      # nothing else changes meanwhile
    editor.autosave(now=10.0)
    editor.answer(False)                            # cancel
    assert not editor.close_requested and editor.prompt is None and editor.modified
    assert editor.recovery_path().exists()
    assert Scene.load(path).curves[0].points[0].tolist() == KEYS[0]


def test_the_close_question_saves_then_closes(tmp_path):
    path, editor = _edited(tmp_path)
    editor.request_close()
    editor.answer(True, choice="save")
    assert editor.close_requested and not editor.modified
    np.testing.assert_allclose(Scene.load(path).curves[0].points[0], [120, 150])
    assert not editor.recovery_path().exists() and editor.close() is None


def test_the_close_question_discards_and_deletes_the_recovery_copy(tmp_path):
    path, editor = _edited(tmp_path)
    before = path.read_bytes()
    editor.request_close()
    editor.answer(False, choice="discard")
    assert editor.close_requested
    assert editor.autosave(now=100.0) is None       # nothing written after the answer
    assert editor.close() is None
    assert not editor.recovery_path().exists() and path.read_bytes() == before


def test_the_close_question_on_a_scene_without_file_saves_as_then_closes(tmp_path):
    editor = Editor(scene_2d())
    drag(editor, (100, 150), (120, 150))
    editor.request_close()
    editor.answer(True, choice="save")
    assert editor.prompt.kind == "save_as" and not editor.close_requested
    editor.answer(True, str(tmp_path / "named"))
    assert editor.close_requested
    np.testing.assert_allclose(Scene.load(tmp_path / "named.json").curves[0].points[0],
                               [120, 150])
    # Cancelling the Save As cancels the close.
    editor = Editor(scene_2d())
    drag(editor, (100, 150), (120, 150))
    editor.request_close()
    editor.answer(True, choice="save")
    editor.answer(False)
    assert not editor.close_requested and editor.modified
    editor.save_as(tmp_path / "later.json")
    assert not editor.close_requested


def test_the_close_question_stays_open_when_saving_fails(tmp_path):
    path, editor = _edited(tmp_path)
    read_only(path)
    try:
        editor.request_close()
        editor.answer(True, choice="save")
        assert not editor.close_requested and "NOT saved" in editor.error
        assert editor.recovery_path().exists()
    finally:
        path.chmod(0o644)


def test_framing_beside_the_panel_is_a_view_the_file_keeps_its_camera(tmp_path):
    # The window frames the scene beside its panel when the panel covers a key; that
    # is a view, not an edit: a save (and the recovery copy) keep the file's camera
    # until the user moves the view themself.
    path = tmp_path / "scene.json"
    scene_2d().save(path)
    written = Scene.load(path).camera
    editor = Editor(Scene.load(path), path)
    editor.covered_left = 150.0
    assert editor.uncover((0, 0, 150, 300))        # the panel covers the first key
    assert editor.scene.camera.bounds != (0, 0, 400, 300)
    editor.save()
    assert Scene.load(path).camera == written
    editor.key("f")
    editor.scroll(200, 150, 1.0)                   # the user zooms: that view is saved
    zoomed = editor.scene.camera.bounds
    editor.save()
    assert Scene.load(path).camera.bounds == pytest.approx(zoomed)
