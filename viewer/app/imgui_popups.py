"""The window's popups in Dear ImGui (:class:`Popups`): the help window (H), and the
editor's questions as modal popups — Save As and Open (a file name, and the scene files of
its folder), overwrite?, restore a recovery copy?, and the close question (save, discard,
cancel). Part of the window's panel
(:mod:`viewer.app.imgui_panel`); the answers are :meth:`Editor.answer
<viewer.app.editor.Editor.answer>`'s.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

from viewer.app.editor import Editor, keymap
from viewer.app.editor.files import scene_files
from viewer.app.imgui_backend import imgui

__all__ = ["Popups"]

_DIM = imgui.ImVec4(0.35, 0.35, 0.35, 1.0)


class Popups:
    """The help window and the popup of the editor's open question, one per panel.

    Parameters
    ----------
    track, track_window : callable (name) -> None
        Keep where the last widget, or the current window, was drawn (the panel's
        :attr:`~viewer.app.imgui_panel.Panel.widgets`, which tests click).

    Examples
    --------
    >>> popups = Popups(print, print); popups.awaiting_field
    False
    """

    def __init__(self, track: Callable[[str], None], track_window: Callable[[str], None]
                 ) -> None:
        self._track, self._track_window = track, track_window
        self._prompt: Any = None          # the prompt the open popup shows
        self._path_text = ""
        self._focus_path = False
        self._field_frames = 0            # frames left for the path field to take focus

    @property
    def awaiting_field(self) -> bool:
        """A question with a file-name field was just opened and the field has not taken
        the keyboard yet (it does a frame or two later)."""
        return self._field_frames > 0

    _TITLES = {"save_as": "Save as", "open": "Open", "overwrite": "Overwrite?",
               "recovery": "Unsaved edits found", "close": "Unsaved edits"}

    def help(self, editor: Editor) -> None:
        """The help window: every key and gesture (:data:`keymap.TABLE
        <viewer.app.editor.keymap.TABLE>`); its close button hides it."""
        width, height = (float(v) for v in editor.window_size)
        imgui.set_next_window_pos(imgui.ImVec2(width / 2, height / 2), imgui.Cond_.appearing,
                                  imgui.ImVec2(0.5, 0.5))
        imgui.set_next_window_size_constraints(imgui.ImVec2(200, 80),
                                               imgui.ImVec2(width - 16, height - 16))
        expanded, still_open = imgui.begin("Keys and mouse (H)###help", True,
                                           imgui.WindowFlags_.always_auto_resize)
        self._track_window("help")
        if expanded:
            mouse = [e for e in keymap.TABLE if not e.bindings]
            keys = [e for e in keymap.TABLE if e.bindings]
            for title, entries in (("mouse", mouse), ("keys", keys)):
                imgui.separator_text(title)
                if imgui.begin_table(f"help-{title}", 2):
                    for entry in entries:
                        imgui.table_next_row()
                        imgui.table_next_column()
                        imgui.text(entry.keys)
                        imgui.table_next_column()
                        imgui.text(entry.help)
                    imgui.end_table()
        imgui.end()
        if still_open is False:
            editor.toggle_help()

    def draw(self, editor: Editor) -> None:
        """Show :attr:`Editor.prompt` (opened when it appears, closed when answered)."""
        prompt = editor.prompt
        if prompt is not self._prompt:
            self._prompt = prompt
            if prompt is not None:
                path = prompt.path
                self._path_text = (os.fspath(path) + os.sep if prompt.kind == "open"
                                   and path.is_dir() else os.fspath(path))
                self._focus_path = True
                self._field_frames = 10 if prompt.kind in ("save_as", "open") else 0
                imgui.open_popup("###prompt")
            else:
                self._field_frames = 0
        if prompt is None:
            if imgui.is_popup_open("###prompt"):
                # Answered elsewhere (a key, a script): close the popup too, or the modal
                # would keep every click.
                if imgui.begin_popup_modal("###prompt")[0]:
                    imgui.close_current_popup()
                    imgui.end_popup()
            return
        width, height = (float(v) for v in editor.window_size)
        imgui.set_next_window_pos(imgui.ImVec2(width / 2, height / 2), imgui.Cond_.appearing,
                                  imgui.ImVec2(0.5, 0.5))
        imgui.set_next_window_size_constraints(imgui.ImVec2(min(320.0, width - 16), 0),
                                               imgui.ImVec2(width - 16, height - 16))
        shown, _ = imgui.begin_popup_modal(f"{self._TITLES[prompt.kind]}###prompt", None,
                                           imgui.WindowFlags_.always_auto_resize)
        if not shown:
            # NB: never answer for the user (for a recovery copy "no" deletes it): ask again.
            imgui.open_popup("###prompt")
            return
        self._track_window("prompt")
        imgui.push_text_wrap_pos(min(420.0, width - 40))
        imgui.text_wrapped(prompt.message)
        imgui.pop_text_wrap_pos()
        if prompt.kind in ("save_as", "open"):
            self._path_prompt(editor, prompt)
        elif prompt.kind == "close":
            for index, choice in enumerate(("save", "discard", "cancel")):
                if index:
                    imgui.same_line()
                if imgui.button(f"{choice.capitalize()}##{choice}"):
                    self._close_prompt(editor, choice == "save", choice=choice)
                self._track(f"prompt:{choice}")
            if imgui.is_key_pressed(imgui.Key.escape):
                self._close_prompt(editor, False, choice="cancel")
        else:
            yes, no = (("Restore", "Discard") if prompt.kind == "recovery"
                       else ("Overwrite", "Cancel"))
            if imgui.button(f"{yes}##yes"):
                self._close_prompt(editor, True)
            self._track(f"prompt:{yes.lower()}")
            imgui.same_line()
            if imgui.button(f"{no}##no"):
                self._close_prompt(editor, False)
            self._track(f"prompt:{no.lower()}")
            if prompt.kind == "overwrite" and imgui.is_key_pressed(imgui.Key.escape):
                self._close_prompt(editor, False)
        imgui.end_popup()

    def _path_prompt(self, editor: Editor, prompt: Any) -> None:
        if self._focus_path:
            imgui.set_keyboard_focus_here()
            self._focus_path = False
        imgui.set_next_item_width(min(420.0, float(editor.window_size[0]) - 40))
        entered, self._path_text = imgui.input_text(
            "##path", self._path_text, imgui.InputTextFlags_.enter_returns_true)
        self._track("prompt:path")
        self._field_frames = 0 if imgui.is_item_active() else max(self._field_frames - 1, 0)
        if prompt.kind == "open":
            text = Path(os.path.expanduser(self._path_text or "."))
            folder = text if self._path_text.endswith(os.sep) or text.is_dir() else text.parent
            found = scene_files(folder)
            row = imgui.get_text_line_height_with_spacing()
            imgui.begin_child("files", imgui.ImVec2(0, row * min(max(len(found), 1), 8) + 6),
                              imgui.ChildFlags_.borders)
            for path in found:
                clicked, _ = imgui.selectable(path.name, os.fspath(path) == self._path_text,
                                              imgui.SelectableFlags_.allow_double_click)
                self._track(f"prompt:file:{path.name}")
                if clicked:
                    self._path_text = os.fspath(path)
                    if imgui.is_mouse_double_clicked(0):
                        entered = True
            if not found:
                imgui.text_colored(_DIM, f"no scene files in {folder}")
            imgui.end_child()
        label = "Save" if prompt.kind == "save_as" else "Open"
        if imgui.button(f"{label}##yes") or entered:
            self._close_prompt(editor, True, self._path_text)
        self._track(f"prompt:{label.lower()}")
        imgui.same_line()
        if imgui.button("Cancel##no") or imgui.is_key_pressed(imgui.Key.escape):
            self._close_prompt(editor, False)
        self._track("prompt:cancel")

    def _close_prompt(self, editor: Editor, yes: bool, path: str | None = None,
                      choice: str | None = None) -> None:
        asked = editor.prompt
        imgui.close_current_popup()
        editor.answer(yes, path, choice)
        if editor.prompt is asked:      # the same question again: nothing changed
            editor.prompt = None
