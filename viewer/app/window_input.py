"""The window's input: glfw's callbacks table, and the inbox that hands keys to Dear ImGui
or the editor in order (:class:`WindowInput`).

Who gets an event: ImGui gets every mouse event (so that its widgets see the mouse leave
and its text fields lose focus), the editor those that are not ImGui's — a button pressed
with the pointer on a panel window or while a popup is open belongs to ImGui until it is
released. Keys and characters wait in an inbox until ImGui has processed every event
before them (:meth:`WindowInput.dispatch_keys`); then they go to ImGui alone while one of
its widgets is active or a question is open (or about to open), else to the editor alone —
except the window's own chords (Ctrl+Q, Ctrl+S, Ctrl+Shift+S, Ctrl+O:
:data:`viewer.app.editor.keymap.WINDOW_ACTIONS`), which are always the editor's.
"""

from __future__ import annotations

import collections
import time
from dataclasses import dataclass
from typing import Any

from viewer.app.editor import keymap

__all__ = ["WindowInput"]

_KEY_NAMES: dict[int, str] = {}


def _key_names() -> dict[int, str]:
    import glfw

    if not _KEY_NAMES:
        for offset in range(26):
            _KEY_NAMES[glfw.KEY_A + offset] = chr(ord("a") + offset)
        for digit in range(10):
            _KEY_NAMES[glfw.KEY_0 + digit] = str(digit)
            _KEY_NAMES[glfw.KEY_KP_0 + digit] = str(digit)
        _KEY_NAMES.update({
            glfw.KEY_TAB: "tab", glfw.KEY_DELETE: "delete", glfw.KEY_BACKSPACE: "backspace",
            glfw.KEY_ESCAPE: "escape", glfw.KEY_SPACE: "space", glfw.KEY_EQUAL: "equal",
            glfw.KEY_KP_ADD: "equal", glfw.KEY_MINUS: "minus", glfw.KEY_KP_SUBTRACT: "minus",
            glfw.KEY_LEFT_BRACKET: "left_bracket", glfw.KEY_RIGHT_BRACKET: "right_bracket",
        })
    return _KEY_NAMES


@dataclass(frozen=True)
class _KeyEvent:
    """A glfw key (``code``, ``action``, ``mods``) or character (``codepoint``) event,
    with the ImGui event id it waits for (:meth:`WindowInput.dispatch_keys`)."""

    barrier: int
    code: int = 0
    action: int = 0
    mods: int = 0
    codepoint: int | None = None


class WindowInput:
    """The callbacks of one :class:`~viewer.app.window.Window` and its key inbox.

    Parameters
    ----------
    window : Window
        Its glfw handle, editor, ImGui layer and panel; each event marks it dirty
        (``_dirty``) and keeps it drawing a few frames (``_ui_frames``).

    Examples
    --------
    >>> WindowInput(window).install()       # doctest: +SKIP
    """

    #: ImGui frames a key waits for a question to show (or its field to take the
    #: keyboard) before it goes to ImGui anyway.
    MAX_WAIT_FRAMES = 30

    def __init__(self, window: Any) -> None:
        glfw = window._glfw
        self.window = window
        self._glfw = glfw
        self.press_owner: dict[int, str] = {}
        self.inbox: collections.deque[_KeyEvent] = collections.deque()
        self._floor = 0          # keys wait until ImGui has processed events before this id
        self._waited = 0
        self._ends_typing = frozenset({glfw.KEY_ENTER, glfw.KEY_KP_ENTER, glfw.KEY_ESCAPE,
                                       glfw.KEY_TAB})
        self._callbacks: tuple[Any, ...] = ()

    def _event(self) -> None:
        self.window._dirty = True
        self.window._ui_frames = self.window.FRAMES_AFTER_EVENT

    def ui_takes_mouse(self, x: float, y: float) -> bool:
        """A press at window point (x, y) belongs to ImGui: on its windows, or a popup is
        open (a click outside closes it), or one of its widgets is active."""
        ui = self.window.ui
        if ui is None:
            return False
        return ui.over_ui(x, y) or ui.popup_open or ui.item_active

    def install(self) -> None:
        """Set every glfw callback of the window (and keep them alive)."""
        glfw, handle = self._glfw, self.window.handle
        # NB: glfw.get_cursor_pos asks the X server for the pointer *now*; a button event
        # queued behind motion events must use the position of the last motion event.
        self._cursor = glfw.get_cursor_pos(handle)
        cursor, button, scroll = self._mouse_callbacks()
        key, char, close, focus, resized = self._other_callbacks()
        glfw.set_cursor_pos_callback(handle, cursor)
        glfw.set_mouse_button_callback(handle, button)
        glfw.set_scroll_callback(handle, scroll)
        glfw.set_key_callback(handle, key)
        glfw.set_char_callback(handle, char)
        glfw.set_window_focus_callback(handle, focus)
        glfw.set_framebuffer_size_callback(handle, resized)
        glfw.set_window_size_callback(handle, resized)
        glfw.set_window_close_callback(handle, close)
        # NB: keep them alive
        self._callbacks = (cursor, button, scroll, key, char, focus, resized, close)

    def _mouse_callbacks(self) -> tuple[Any, Any, Any]:
        glfw, window, event = self._glfw, self.window, self._event
        editor, ui = window.editor, window.ui

        def cursor(_window: Any, x: float, y: float) -> None:
            self._cursor = (x, y)
            event()
            if ui is not None:
                ui.mouse_pos(x, y)
                if "ui" in self.press_owner.values():
                    return
                if not self.press_owner and self.ui_takes_mouse(x, y):
                    if editor.hover is not None:      # the pointer went onto the panel
                        editor.hover = None
                        editor.view_changed = True
                    return
            began = time.perf_counter()
            editor.mouse_move(x, y, self.mods())
            window.times.add("drag", time.perf_counter() - began)

        def button(_window: Any, which: int, action: int, mods: int) -> None:
            x, y = self._cursor
            event()
            window.log.write(event="button", button=which, action=action, x=x, y=y, mods=mods)
            if action == glfw.PRESS:
                owner = "ui" if self.ui_takes_mouse(x, y) else "editor"
                self.press_owner[which] = owner
                if ui is not None:
                    ui.mouse_button(which, True)
                if owner == "editor":
                    editor.mouse_down(x, y, which, mods, time=glfw.get_time())
            elif action == glfw.RELEASE:
                owner = self.press_owner.pop(which, "editor")
                if ui is not None:
                    ui.mouse_button(which, False)
                if owner == "editor":
                    editor.mouse_up(x, y, which, mods)

        def scroll(_window: Any, dx: float, dy: float) -> None:
            x, y = self._cursor
            event()
            if ui is not None and self.ui_takes_mouse(x, y):
                ui.wheel(dx, dy)
                return
            editor.scroll(x, y, dy)

        return cursor, button, scroll

    def _other_callbacks(self) -> tuple[Any, Any, Any, Any, Any]:
        glfw, window, event = self._glfw, self.window, self._event
        editor, ui = window.editor, window.ui

        # Keys and characters wait in the inbox until ImGui has processed every event
        # that came before them (:meth:`dispatch_keys` decides who gets each).
        def key(_window: Any, code: int, _scancode: int, action: int, mods: int) -> None:
            event()
            self.inbox.append(_KeyEvent(self._barrier(), code, action, mods))

        def char(_window: Any, codepoint: int) -> None:
            event()
            self.inbox.append(_KeyEvent(self._barrier(), codepoint=codepoint))

        def close(_window: Any) -> None:
            # The close button asks as Ctrl+Q does while there are unsaved edits.
            event()
            if not editor.close_requested:
                glfw.set_window_should_close(window.handle, False)
                editor.request_close()
                window._close_if_requested()

        def focus(_window: Any, focused: int) -> None:
            if ui is not None:
                event()
                ui.focus(bool(focused))

        def resized(_window: Any, _width: int, _height: int) -> None:
            editor.resize(glfw.get_window_size(window.handle),
                          glfw.get_framebuffer_size(window.handle))
            event()

        return key, char, close, focus, resized

    def _barrier(self) -> int:
        """The id of the next ImGui input event: a key arriving now must wait until ImGui
        has processed every event before it."""
        ui = self.window.ui
        return 0 if ui is None else ui.next_event_id

    def _key_owner(self) -> str:
        """Who gets the next key: ``"ui"`` (a widget is active or a modal question is
        open), ``"wait"`` (the editor asked a question that the panel shows on its next
        frame, or its file-name field is about to take the keyboard) or ``"editor"``."""
        ui, panel = self.window.ui, self.window.panel
        if ui is None:
            return "editor"
        if panel is not None and panel.awaiting_field:
            return "wait"
        if ui.wants_keyboard:
            return "ui"
        if self.window.editor.prompt is not None:
            return "wait"
        return "editor"

    def dispatch_keys(self) -> None:
        """Hand the inbox's keys and characters to ImGui or the editor, in order.

        Each waits until ImGui has processed every event before it (a click into a text
        field, an Enter that closed one), so who owns the keyboard is known: keys typed
        into a field or a question go to ImGui alone and never reach the shortcuts; the
        others go to the editor alone (so Tab switches the view and never moves ImGui's
        focus into a field). Releases, modifiers and keys no shortcut uses (Enter, arrows,
        Home ...) always go to ImGui, so it never holds a key down. After Enter, Escape
        or Tab given to ImGui the rest waits again: they end or move the typing.
        """
        ui = self.window.ui
        while self.inbox:
            item = self.inbox[0]
            if ui is not None and not ui.processed(max(item.barrier, self._floor)):
                return
            owner = self._key_owner()
            if owner == "wait":
                self._waited += 1
                if self._waited < self.MAX_WAIT_FRAMES:
                    return
                owner = "ui"          # never hold the keyboard back for good
            self._waited = 0
            self.inbox.popleft()
            self._event()
            if item.codepoint is not None:
                if owner == "ui":
                    ui.char(item.codepoint)
                continue
            if not self._hand_key(item, owner):
                return

    def _hand_key(self, item: _KeyEvent, owner: str) -> bool:
        """Give one key to ImGui or the editor; False when the rest must wait again."""
        glfw, ui, editor = self._glfw, self.window.ui, self.window.editor
        down = item.action != glfw.RELEASE
        name = _key_names().get(item.code) if down else None
        binding = keymap.lookup(name, item.mods) if name is not None else None
        chord = binding is not None and binding.action in keymap.WINDOW_ACTIONS
        if ui is not None and (name is None or (owner == "ui" and not chord)):
            ui.key(item.code, down, item.mods)
            if down and item.code in self._ends_typing:
                self._floor = ui.next_event_id
                return False
            return True
        if name is not None:
            editor.key(name, item.mods)
            self.window._close_if_requested()
        return True

    def pending(self) -> bool:
        """Keys in the inbox, or events ImGui has still to process: keep drawing frames."""
        ui = self.window.ui
        return bool(self.inbox) or (ui is not None and ui.queued_events > 0)

    def mods(self) -> int:
        """The modifier keys held now (glfw's ``MOD_*`` bits)."""
        glfw, handle = self._glfw, self.window.handle
        mods = 0
        for bit, keys in ((glfw.MOD_SHIFT, (glfw.KEY_LEFT_SHIFT, glfw.KEY_RIGHT_SHIFT)),
                          (glfw.MOD_CONTROL, (glfw.KEY_LEFT_CONTROL, glfw.KEY_RIGHT_CONTROL)),
                          (glfw.MOD_ALT, (glfw.KEY_LEFT_ALT, glfw.KEY_RIGHT_ALT))):
            if any(glfw.get_key(handle, k) == glfw.PRESS for k in keys):
                mods |= bit
        return mods
