"""The interactive window: glfw events into :class:`viewer.app.editor.Editor`, frames from the
shared :class:`viewer.gl.renderer.Renderer`, and a Dear ImGui panel (:mod:`.imgui_panel`).

Each frame draws into a framebuffer of our own (RGBA with the scratch alpha channel the
stroke compositor needs, and depth for 3D), then the editor's overlays (hover, selection,
ghost handles, curvature combs, continuity markers, the animation marker, a stroke being
sketched) and the ImGui panel, and copies it to the window. All curves live in the
renderer's one :class:`viewer.gl.batch.CurveBatch`; after an edit only the edited curves'
changed key records are written.

Who gets an event, mouse, key or character, is :mod:`viewer.app.window_input`'s: ImGui
when the pointer is on the panel or a widget or question has the keyboard, else the
editor, and the window's own chords (Ctrl+Q, Ctrl+S ...) always the editor. Frames
are drawn on events only, plus a few after each, and go on while ImGui's input queue
(which it takes a few events a frame) or the inbox holds anything; undrawn ImGui frames
empty that queue quickly (:meth:`Window._ui_frames_until_caught_up`).

The window opens at the scene's size, fitted to the monitor's work area when larger
(:func:`fit_size`). Closing with unsaved edits (Ctrl+Q, the close button) asks first
(:meth:`Editor.request_close`). Once the panel has its size, a panel covering the curve
being edited frames the scene beside it (:meth:`Editor.uncover`).

The window writes the scene's recovery copy within
:data:`viewer.app.editor.files.AUTOSAVE_SECONDS` of every edit (:meth:`Editor.autosave`),
and offers a newer one when it opens. Failed saves and screenshots are shown in the panel.

Debugging: with ``SPLINEVIEW_WINDOW_LOG=file`` the window appends JSON lines to ``file``:
``{"event": "ready", ...}`` once it shows, ``{"event": "stats", "gl_objects": {...}}``
every 30 frames (live GL names of each kind, counted with ``glIs*``), ``{"event": "frame",
"ms": {...}}`` every frame (where its time went: :mod:`viewer.app.frame_times`), one line
per save,
autosave, screenshot (or failure), error, prompt, camera change and close, and
``{"event": "widgets", "widgets": {name: [x0, y0, x1, y1]}}`` whenever the panel's layout
changed (window units; what tests click). ``SPLINEVIEW_SCREENSHOT_DIR`` says where P
writes PNGs (default: beside the scene file, or the working folder).

Example
-------
>>> from viewer.scene import Scene
>>> show(Scene.demo())            # doctest: +SKIP
"""

from __future__ import annotations

import copy
import ctypes
import dataclasses
import json
import os
import sys
import time
import traceback
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import moderngl
import numpy as np
from PIL import Image

from viewer.app.editor import Editor
from viewer.app.editor.posed import PosedView
from viewer.app.frame_times import FrameTimes
from viewer.app.window_input import WindowInput
from viewer.gl.context import GLUnavailableError, attach_window_context, check_gl_error
from viewer.gl.renderer import Renderer
from viewer.scene import Scene

__all__ = ["show", "Window", "gl_object_counts", "fit_size", "main"]

_QUAD_VERTEX = """
#version 410 core
// A textured quad in window pixels (y down): our frame, copied to the window.
in vec2 in_position;
in vec2 in_uv;
uniform vec2 viewport_size;
out vec2 uv;
void main() {
    vec2 ndc = in_position / viewport_size * 2.0 - 1.0;
    gl_Position = vec4(ndc.x, -ndc.y, 0.0, 1.0);
    uv = in_uv;
}
"""
_QUAD_FRAGMENT = """
#version 410 core
in vec2 uv;
uniform sampler2D panel;
out vec4 color;
void main() { color = texture(panel, uv); }
"""

_GL_KINDS = ("Buffer", "Texture", "Framebuffer", "Renderbuffer", "VertexArray", "Program")


def gl_object_counts(highest_name: int = 4096) -> dict[str, int]:
    """Live OpenGL names of each kind in the current glfw context, by ``glIs<Kind>``.

    Names ``1..highest_name`` are asked; an independent count of what the program holds,
    whatever moderngl's bookkeeping says.

    Examples
    --------
    >>> gl_object_counts()                     # doctest: +SKIP
    {'Buffer': 14, 'Texture': 1, 'Framebuffer': 1, ...}
    """
    import glfw

    counts = {}
    for kind in _GL_KINDS:
        address = glfw.get_proc_address(f"glIs{kind}")
        if not address:
            continue
        is_name = ctypes.CFUNCTYPE(ctypes.c_ubyte, ctypes.c_uint)(address)
        counts[kind] = sum(1 for name in range(1, highest_name + 1) if is_name(name))
    return counts


def fit_size(size: Sequence[int], area: Sequence[int]) -> tuple[int, int]:
    """``size`` (width, height) shrunk to fit ``area`` keeping its aspect ratio; unchanged
    when it fits. The window opens at this size, so its questions stay on screen; the
    picture is the scene's camera at the window's framebuffer size.

    Examples
    --------
    >>> fit_size((2400, 1800), (1280, 1024)), fit_size((800, 600), (1280, 1024))
    ((1280, 960), (800, 600))
    """
    width, height = (max(int(v), 1) for v in size)
    scale = min(1.0, max(int(area[0]), 1) / width, max(int(area[1]), 1) / height)
    if scale >= 1.0:
        return width, height
    return max(int(width * scale), 1), max(int(height * scale), 1)


class _Log:
    def __init__(self, path: str | None) -> None:
        self.path = path

    def write(self, **record: Any) -> None:
        if self.path:
            with open(self.path, "a", encoding="utf-8") as log:
                log.write(json.dumps(record) + "\n")


class _FrameClock:
    """Frames per second over the last second, and the time the last frame took."""

    def __init__(self) -> None:
        self.stamps: list[float] = []
        self.frame_ms = 0.0

    def tick(self, began: float, ended: float) -> None:
        self.frame_ms = 1000.0 * (ended - began)
        self.stamps.append(ended)
        while self.stamps and ended - self.stamps[0] > 1.0:
            self.stamps.pop(0)

    @property
    def rate(self) -> float:
        if len(self.stamps) < 2:
            return 0.0
        span = self.stamps[-1] - self.stamps[0]
        return (len(self.stamps) - 1) / span if span > 0 else 0.0


class Window:
    """A glfw window editing ``scene``; :meth:`run` until it closes.

    Parameters
    ----------
    scene : viewer.scene.Scene
    path : str or os.PathLike, optional
        Where the scene came from: a scene file (Ctrl+S writes it), or a points file or
        drawing (Ctrl+S writes ``STEM.json`` beside it, asking before overwriting one).
    title : str, optional
    visible : bool
        False for benchmarks that need a real window system surface but no display.
    panel : bool
        Draw the Dear ImGui panel (True); False leaves the picture alone, e.g. for
        measuring the scene's own frame rate.

    Raises
    ------
    viewer.gl.context.GLUnavailableError
        No display, or no OpenGL 4.1 core context from the window system.

    Examples
    --------
    >>> window = Window(Scene.demo())      # doctest: +SKIP
    >>> window.run()                       # doctest: +SKIP
    """

    #: Frames drawn after each event (hover changes show a frame later); frames also go
    #: on while ImGui's input queue or the key inbox holds anything.
    FRAMES_AFTER_EVENT = 3
    #: At most this many undrawn ImGui frames, and this many seconds of them, before a
    #: drawn frame (:meth:`_ui_frames_until_caught_up`).
    MAX_UNDRAWN_FRAMES = 64
    UNDRAWN_SECONDS = 0.05

    def __init__(self, scene: Scene, path: str | os.PathLike[str] | None = None, *,
                 title: str | None = None, visible: bool = True, panel: bool = True) -> None:
        import glfw

        self._glfw = glfw
        if not glfw.init():
            raise GLUnavailableError(
                "glfw could not start: no display (set DISPLAY, or run under Xvfb: "
                "`Xvfb :97 & export DISPLAY=:97`)")
        glfw.window_hint(glfw.CONTEXT_VERSION_MAJOR, 4)
        glfw.window_hint(glfw.CONTEXT_VERSION_MINOR, 1)
        glfw.window_hint(glfw.OPENGL_PROFILE, glfw.OPENGL_CORE_PROFILE)
        glfw.window_hint(glfw.OPENGL_FORWARD_COMPAT, True)
        glfw.window_hint(glfw.VISIBLE, visible)
        area = self._work_area()
        width, height = fit_size(scene.size, area[2:]) if area else scene.size
        self._title = title
        self.handle = glfw.create_window(width, height, self._title_text(path, False),
                                         None, None)
        if not self.handle:
            glfw.terminate()
            raise GLUnavailableError(
                "glfw could not open an OpenGL 4.1 core window (the display's GLX/EGL "
                "driver is missing or too old; Mesa 20+ gives 4.5 through llvmpipe)")
        if area and (width, height) != tuple(int(v) for v in scene.size):
            self._fit_with_frame(scene.size, area)
        glfw.make_context_current(self.handle)
        glfw.swap_interval(0)
        self.ctx = attach_window_context()
        self.renderer = Renderer(self.ctx)
        window_size = glfw.get_window_size(self.handle)
        self.editor = Editor(scene, path, window_size, glfw.get_framebuffer_size(self.handle))
        self.posed = PosedView()
        self.log = _Log(os.environ.get("SPLINEVIEW_WINDOW_LOG"))
        self._target: tuple[moderngl.Framebuffer, Any, Any] | None = None
        self._target_size: tuple[int, int] | None = None
        self._make_quad()
        self.ui: Any = None
        self.panel: Any = None
        if panel:
            from viewer.app.imgui_backend import ImGuiLayer
            from viewer.app.imgui_panel import Panel

            self.ui, self.panel = ImGuiLayer(self.ctx), Panel()
            self.editor.panel_sliders = False   # the ImGui panel has the sliders
        self._uncovered: Any = None       # True once done; before, the panel's last rect
        self._dirty = True
        self._ui_frames = self.FRAMES_AFTER_EVENT
        self._ui_time = time.perf_counter()
        self.clock = _FrameClock()
        self.times = FrameTimes(self.renderer, bool(self.log.path))
        self.frames = 0
        self._last_time = time.perf_counter()
        self._screenshots = 0
        self.bytes_uploaded = 0
        self._logged: dict[str, Any] = {}
        self._panel_errors: set[str] = set()
        self._shown_title = None
        self.editor.check_recovery()
        self.input = WindowInput(self)
        self.input.install()

    def _make_quad(self) -> None:
        """The textured quad that copies our frame to the window (:meth:`_present`)."""
        self._quad_program = self.ctx.program(vertex_shader=_QUAD_VERTEX,
                                              fragment_shader=_QUAD_FRAGMENT)
        self._quad_buffer = self.ctx.buffer(reserve=4 * 4 * 6)
        self._quad_vao = self.ctx.vertex_array(
            self._quad_program, [(self._quad_buffer, "2f 2f", "in_position", "in_uv")])

    def _work_area(self) -> tuple[int, int, int, int] | None:
        """The primary monitor's work area ``(x, y, width, height)`` (screen units, the
        desktop's panels left out); None when glfw reports none."""
        glfw = self._glfw
        monitor = glfw.get_primary_monitor()
        if not monitor:
            return None
        area = tuple(int(v) for v in glfw.get_monitor_workarea(monitor))
        return area if min(area[2:]) > 0 else None

    def _fit_with_frame(self, size: Sequence[int], area: tuple[int, int, int, int]) -> None:
        """The window was made smaller than the scene: fit it again with the window
        manager's frame (title bar, borders) taken off the work area, and put it in it."""
        glfw = self._glfw
        left, top, right, bottom = glfw.get_window_frame_size(self.handle)
        width, height = fit_size(size, (area[2] - left - right, area[3] - top - bottom))
        glfw.set_window_size(self.handle, width, height)
        glfw.set_window_pos(self.handle, area[0] + left, area[1] + top)

    def _title_text(self, path: Any, modified: bool) -> str:
        if self._title:
            return self._title
        name = Path(path).name if path else "untitled"
        return f"splineview - {name}{' *' if modified else ''}"

    def _close_if_requested(self) -> None:
        if self.editor.close_requested:
            self._glfw.set_window_should_close(self.handle, True)

    # ------------------------------------------------------------------ drawing

    def _framebuffer(self, size: tuple[int, int]) -> moderngl.Framebuffer:
        """Our render target at the framebuffer size; recreated (old one released) on resize."""
        if self._target is None or self._target_size != size:
            if self._target is not None:
                # NB: rebind first: moderngl restores the previous binding when it creates
                # a framebuffer, and a deleted one left bound makes that INVALID_OPERATION.
                self.ctx.screen.use()
                for obj in self._target:
                    obj.release()
            color = self.ctx.texture(size, 4)
            depth = self.ctx.depth_renderbuffer(size)
            self._target = (self.ctx.framebuffer([color], depth), color, depth)
            self._target_size = size
        return self._target[0]

    def _present(self, size: tuple[int, int]) -> None:
        """Draw our target's colour texture over the whole window framebuffer.

        NB: a textured quad, not a blit: moderngl's ``ctx.screen`` keeps the size the
        window had when the context was made, so a blit to it scales after a resize.
        """
        self.ctx.screen.use()
        self.ctx.viewport = (0, 0, *size)
        self.ctx.disable(moderngl.BLEND | moderngl.DEPTH_TEST)
        w, h = (float(v) for v in size)
        quad = np.array([[0, 0, 0, 1], [w, 0, 1, 1], [w, h, 1, 0],
                         [0, 0, 0, 1], [w, h, 1, 0], [0, h, 0, 0]], "f4")
        self._quad_buffer.write(quad.tobytes())
        self._quad_program["viewport_size"].value = (w, h)
        self._target[1].use(0)
        self._quad_program["panel"].value = 0
        self._quad_vao.render(moderngl.TRIANGLES, vertices=6)

    def frame(self) -> bool:
        """Draw one frame (if the window is not minimized) and swap; False if skipped.

        With the debug log on, each frame writes where its time went
        (:class:`FrameTimes`): a ``{"event": "frame", "ms": {...}}`` line."""
        glfw, editor = self._glfw, self.editor
        began = time.perf_counter()
        times = self.times
        times.start(began)
        self.input.dispatch_keys()
        editor.tick(began - self._last_time)
        self._last_time = began
        size = tuple(int(v) for v in glfw.get_framebuffer_size(self.handle))
        if min(size) <= 0:
            return False
        if size != editor.framebuffer_size:
            editor.resize(glfw.get_window_size(self.handle), size)
        times.mark("editor")
        if self.ui is not None:
            # NB: the panel first: what its widgets change is drawn in this same frame.
            self._ui_frames_until_caught_up(size, began)
            self._uncover_once()
            times.mark("panel")
        target = self._framebuffer(size)
        target.use()
        # NB: the renderer keeps every curve in one batch across frames; the editor's
        # document says which curves (and keys) changed: only those are repacked.
        editor.take_changes()
        # NB: with animation.object, the posed view (a view, never an edit): only the
        # moving object's keys change from frame to frame.
        scene, document = self.posed.shown(editor) or (editor.scene, editor.document)
        overlay = editor.overlay_layer()
        times.mark("overlays")
        self.renderer.draw(scene, size, document=document, overlays=[overlay])
        times.mark("draw")
        self.bytes_uploaded = self.renderer.batch.bytes_uploaded
        if self.ui is not None:
            self.ui.render(size)
            times.mark("imgui")
        if editor.screenshot_requested:
            editor.screenshot_requested = False
            self._screenshot(target, size)
        self._present(size)
        check_gl_error(self.ctx, "after drawing a window frame")
        times.mark("present")
        glfw.swap_buffers(self.handle)
        times.mark("swap")
        self.frames += 1
        self.clock.tick(began, time.perf_counter())
        self._log_frame(size)
        return True

    def _log_frame(self, size: tuple[int, int]) -> None:
        if not self.log.path:
            return
        self.log.write(event="frame", frame=self.frames, ms=self.times.record())
        if self.frames % 30 == 1:
            self.log.write(event="stats", frame=self.frames, gl_objects=gl_object_counts(),
                           framebuffer=list(size), bytes_uploaded=self.bytes_uploaded)
        if self.panel is not None:
            self._log_changes("widgets", self.panel.widgets, frame=self.frames)

    def _ui_frames_until_caught_up(self, size: tuple[int, int], began: float) -> None:
        """Begin this frame's ImGui frame and build the panel, after as many undrawn ImGui
        frames as it takes to process the input waiting for it.

        NB: ImGui trickles its input queue, a few events a frame (one letter of typed
        text, one press or release of a button), so that widgets see each change;
        typing 30 letters would take 30 drawn frames, seconds on a loaded machine. Undrawn
        frames (the panel built, nothing rendered) give it those frames quickly, each
        with the keys the inbox can hand on before it
        (:meth:`~viewer.app.window_input.WindowInput.dispatch_keys`).
        """
        ui, editor = self.ui, self.editor
        steps = 0
        while True:
            now = time.perf_counter()
            ui.new_frame(editor.window_size, size, now - self._ui_time)
            self._ui_time = now
            self._draw_panel()
            waiting = ui.queued_events > 0 or bool(self.input.inbox)
            if (not waiting or steps >= self.MAX_UNDRAWN_FRAMES
                    or now - began > self.UNDRAWN_SECONDS):
                return
            ui.end_frame_undrawn()
            steps += 1
            self.input.dispatch_keys()

    def _uncover_once(self) -> None:
        """Once the panel has its size (the same two frames running: ImGui sizes an
        auto-resizing window over its first frames), frame the scene beside it if it
        covers a key of the curve being edited (:meth:`Editor.uncover`)."""
        if self._uncovered is True:
            return
        rect = self.panel.widgets.get("panel")
        if rect is not None and rect == self._uncovered:
            self._uncovered = True
            self.editor.uncover(rect)
        else:
            self._uncovered = rect

    def _draw_panel(self) -> None:
        editor = self.editor
        try:
            self.panel.draw(editor, self.clock.rate, self.clock.frame_ms)
        except Exception as error:  # noqa: BLE001
            # NB: a bug in the panel must not close the window (and lose the edits).
            if repr(error) not in self._panel_errors:     # once each, not per frame
                self._panel_errors.add(repr(error))
                traceback.print_exc()
                self.log.write(event="panel_error", error=repr(error))
            editor.report_error(f"panel: {type(error).__name__}: {error}")

    def _screenshot(self, target: moderngl.Framebuffer, size: tuple[int, int]) -> None:
        folder = os.environ.get("SPLINEVIEW_SCREENSHOT_DIR")
        path = self.editor.path
        folder = Path(folder) if folder else (path.parent if path else Path.cwd())
        stem = path.stem if path else "splineview"
        problem = self.editor.screenshot_folder_problem(folder)
        target_path = folder / f"{stem}-screenshot-{self._screenshots + 1}.png"
        if problem is None:
            data = target.read(components=3, alignment=1)
            image = Image.frombytes("RGB", size, data).transpose(
                Image.Transpose.FLIP_TOP_BOTTOM)
            try:
                image.save(target_path)
            except (OSError, ValueError) as error:
                problem = str(error)
        if problem is not None:
            self.editor.report_error(f"NO screenshot: {problem}")
            self.log.write(event="screenshot_failed", path=str(target_path), error=problem)
            return
        self._screenshots += 1
        self.editor.screenshot_saved(target_path)
        self.log.write(event="screenshot", path=str(target_path))

    # ------------------------------------------------------------------ loop

    def _log_changes(self, name: str, value: Any, **extra: Any) -> None:
        """Log ``value`` under ``name`` when it differs from what was logged last."""
        if self._logged.get(name) != value:
            self._logged[name] = copy.deepcopy(value)
            self.log.write(event=name, **{name: value}, **extra)

    def _after_events(self) -> None:
        """Autosave, the log, the window title and a close the panel answered, once per
        turn of the loop."""
        editor = self.editor
        self._close_if_requested()
        editor.autosave()
        for notice in editor.notices:
            self.log.write(**notice)
        editor.notices.clear()
        if self.log.path:
            prompt = editor.prompt
            self._log_changes("prompt", None if prompt is None else
                              {"kind": prompt.kind, "path": str(prompt.path),
                               "message": prompt.message})
            self._log_changes("error", editor.error)
            self._log_changes("camera", dataclasses.asdict(editor.scene.camera))
            if not editor.playing:       # where the timeline stopped (not every frame)
                self._log_changes("timeline", editor.animation_time(), phase=editor.phase)
        title = self._title_text(editor.path, editor.modified)
        if title != self._shown_title:
            self._glfw.set_window_title(self.handle, title)
            self._shown_title = title

    def run(self) -> None:
        """Process events and draw until the window closes; then :meth:`close`."""
        glfw = self._glfw
        self.log.write(event="ready", window=list(glfw.get_window_size(self.handle)),
                       framebuffer=list(glfw.get_framebuffer_size(self.handle)))
        try:
            while not glfw.window_should_close(self.handle):
                self.times.waiting()
                if self.editor.playing or self._ui_frames > 0 or self.input.pending():
                    glfw.poll_events()
                    self._dirty = self._dirty or self.editor.playing
                else:
                    # NB: Xvfb has no vsync: wait for events instead of spinning a core.
                    # The timeout is also the autosave check's period. Never while input
                    # waits (ImGui's queue trickles): it would wait for the next event.
                    glfw.wait_events_timeout(1 / 30)
                self.times.events()
                self._after_events()
                self.times.autosaved()
                if (self._dirty or self.editor.view_changed or self._ui_frames > 0
                        or self.editor.screenshot_requested or self.input.pending()):
                    self._dirty = self.editor.view_changed = False
                    self._ui_frames = max(self._ui_frames - 1, 0)
                    self.frame()
                    self._after_events()
        finally:
            self.close()

    def close(self) -> None:
        """Keep unsaved edits (recovery copy, with a message), free GL objects, close."""
        if self.handle is None:
            return
        message = self.editor.close()
        if message:
            print(message, file=sys.stderr)
            self.log.write(event="recovery", path=str(self.editor.recovery_path()))
        self.log.write(event="close", frames=self.frames)
        if self._target is not None:
            self.ctx.screen.use()
            for obj in self._target:
                obj.release()
        if self.ui is not None:
            self.ui.release()
            self.ui = None
        for obj in (self._quad_vao, self._quad_buffer, self._quad_program):
            obj.release()
        self.renderer.release()
        self._glfw.destroy_window(self.handle)
        self.handle = None
        self._glfw.terminate()


def show(scene: Scene, path: str | os.PathLike[str] | None = None) -> None:
    """Open the interactive window on ``scene`` and return when it is closed.

    Parameters
    ----------
    scene : viewer.scene.Scene
        Edited in place.
    path : str or os.PathLike, optional
        Where the scene came from. A scene file: Ctrl+S saves there. A points file or
        drawing (``horse.csv``): Ctrl+S saves ``horse.json`` beside it. Unsaved edits are
        kept in ``<stem>.recovery.json`` beside it (within seconds of each edit, and on
        close, which says so on stderr), and a newer one is offered on the next open.

    Raises
    ------
    viewer.gl.context.GLUnavailableError
        No display or no OpenGL 4.1 core context.

    Examples
    --------
    >>> show(Scene.load("scene.json"), "scene.json")      # doctest: +SKIP
    """
    Window(scene, path).run()


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m viewer.app.window [SCENE] [--kind KIND]``: the window on a scene file,
    points file or drawing (as ``splineview SCENE`` reads it), or the demo."""
    from viewer.scene.opening import error_line, load_scene

    args = list(sys.argv[1:] if argv is None else argv)
    kind = None
    if "--kind" in args:
        at = args.index("--kind")
        kind = args[at + 1]
        del args[at:at + 2]
    path = args[0] if args else None
    try:
        scene = load_scene(path, kind)
    except Exception as error:  # noqa: BLE001 -- the CLI's one-line errors, and the rest
        print(f"splineview: {error_line(error)}", file=sys.stderr)
        return 2
    try:
        show(scene, path)
    except GLUnavailableError as error:
        print(f"splineview: {error}", file=sys.stderr)
        return 3
    return 0


if __name__ == "__main__":
    sys.exit(main())
