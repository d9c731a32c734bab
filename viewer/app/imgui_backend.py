"""Dear ImGui in the splineview window: a context fed from glfw events, drawn with moderngl.

Why imgui-bundle rather than pyimgui
------------------------------------
Both bind the C++ Dear ImGui and leave drawing to the host program. pyimgui (the
``imgui`` package) binds Dear ImGui 1.82 (2021) and has seen no release since 2.0;
imgui-bundle binds a current Dear ImGui (1.9x, with ImGui 1.92's dynamic font atlas and
"renderer has textures" protocol), is maintained, has typed stubs, and installs as one
manylinux wheel with no further dependencies (``pip install imgui-bundle``; note that
``pip index versions`` does not answer on some package indexes, which once made it look
missing). We use only its ``imgui`` module: no hello_imgui runner, no bundled backend.

Why a renderer of our own
-------------------------
imgui-bundle's C++ OpenGL3 backend loads GL entry points itself and saves and restores GL
state behind moderngl's back; its Python backends need PyOpenGL. The draw lists are simple
to draw with the moderngl context the window already holds, and that is robust under
Xvfb + llvmpipe: :class:`ImGuiRenderer` has one program, one vertex and one index buffer
(grown in place with ``orphan``, so the number of GL objects stays constant), one
moderngl texture per ImGui texture (the font atlas; created, updated by rectangles and
destroyed as ImGui asks), and one draw per command with its scissor rectangle.

Input
-----
:class:`ImGuiLayer` receives the window's glfw events (it installs no callbacks of its
own: the window decides who gets an event) and says whether the user interface wants
them: :meth:`ImGuiLayer.over_ui` hit-tests the pointer against the windows of the last
frame *now* (ImGui's own ``io.want_capture_mouse`` is only updated by the next frame, and
a click may arrive before that), :attr:`ImGuiLayer.wants_keyboard` is true while a text
field is being edited (or a slider held, or a modal question open). ImGui takes its queued
input a few events a frame; :attr:`ImGuiLayer.queued_events` and
:meth:`ImGuiLayer.processed` say how far it has got, so that the window hands on each key
only once ImGui has seen what came before it.
"""

from __future__ import annotations

import ctypes
import os
from typing import Any

import moderngl
import numpy as np

__all__ = ["ImGuiRenderer", "ImGuiLayer", "imgui"]

# NB: importing imgui_bundle sets PYGLFW_LIBRARY to imgui-bundle's own libglfw (for its
# C++ glfw backend, which we do not use) and imports pyglfw, which then loads that library
# unless glfw was imported before (the window imports glfw first). Either libglfw works;
# the environment is put back so that child processes load their usual one.
_GLFW_LIBRARY = os.environ.get("PYGLFW_LIBRARY")
from imgui_bundle import imgui  # noqa: E402

if _GLFW_LIBRARY is None:
    os.environ.pop("PYGLFW_LIBRARY", None)
else:
    os.environ["PYGLFW_LIBRARY"] = _GLFW_LIBRARY

_VERTEX = """
#version 410 core
// Dear ImGui's vertices: position in window units (y down), atlas uv, colour (RGBA8).
in vec2 Position;
in vec2 UV;
in vec4 Color;
uniform vec2 display_size;
out vec2 uv;
out vec4 color;
void main() {
    vec2 ndc = Position / display_size * 2.0 - 1.0;
    gl_Position = vec4(ndc.x, -ndc.y, 0.0, 1.0);
    uv = UV;
    color = Color;
}
"""
_FRAGMENT = """
#version 410 core
in vec2 uv;
in vec4 color;
uniform sampler2D atlas;
out vec4 out_color;
void main() { out_color = color * texture(atlas, uv); }
"""


class ImGuiRenderer:
    """Draws ImGui's draw data into the bound framebuffer with moderngl.

    Parameters
    ----------
    ctx : moderngl.Context
        The window's context; everything is created in it and :meth:`release`\\ d by it.

    Notes
    -----
    ImGui's vertex is 20 bytes (``2f`` position, ``2f`` uv, ``4`` normalized bytes of
    colour) and its index 4 bytes in imgui-bundle (``imgui.INDEX_SIZE``). The draw lists
    of one frame go into the buffers together, each list's indices offset by the vertices
    before it, so a frame is two buffer writes and one draw per command.
    """

    def __init__(self, ctx: moderngl.Context) -> None:
        self.ctx = ctx
        self.program = ctx.program(vertex_shader=_VERTEX, fragment_shader=_FRAGMENT)
        self.vertices = ctx.buffer(reserve=64 * 1024, dynamic=True)
        self.indices = ctx.buffer(reserve=32 * 1024, dynamic=True)
        color = "4f1" if imgui.VERTEX_BUFFER_COL_OFFSET == 16 else None
        assert imgui.VERTEX_SIZE == 20 and color, "unexpected ImDrawVert layout"
        self.vao = ctx.vertex_array(
            self.program, [(self.vertices, f"2f 2f {color}", "Position", "UV", "Color")],
            index_buffer=self.indices, index_element_size=imgui.INDEX_SIZE)
        self.textures: dict[int, moderngl.Texture] = {}
        self.index_dtype = np.uint32 if imgui.INDEX_SIZE == 4 else np.uint16

    # ------------------------------------------------------------------ textures

    def update_textures(self) -> None:
        """Create, update and destroy textures as ImGui asks (``ImTextureData.status``)."""
        status = imgui.ImTextureStatus
        for tex in imgui.get_platform_io().textures:
            if tex.status == status.want_create:
                texture = self.ctx.texture((tex.width, tex.height), 4,
                                           tex.get_pixels_array().tobytes())
                texture.repeat_x = texture.repeat_y = False
                texture.filter = (moderngl.LINEAR, moderngl.LINEAR)
                self.textures[texture.glo] = texture
                tex.set_tex_id(texture.glo)
                tex.status = status.ok
            elif tex.status == status.want_updates:
                texture = self.textures[tex.tex_id]
                pixels = tex.get_pixels_array().reshape(tex.height, tex.width, 4)
                for r in tex.updates:
                    block = np.ascontiguousarray(pixels[r.y:r.y + r.h, r.x:r.x + r.w])
                    texture.write(block.tobytes(), viewport=(r.x, r.y, r.w, r.h))
                tex.status = status.ok
            elif tex.status == status.want_destroy and tex.unused_frames > 0:
                texture = self.textures.pop(tex.tex_id, None)
                if texture is not None:
                    texture.release()
                tex.set_tex_id(0)
                tex.status = status.destroyed

    # ------------------------------------------------------------------ drawing

    def render(self, draw_data: Any, framebuffer_size: tuple[int, int]) -> int:
        """Draw ``draw_data`` (``imgui.get_draw_data()``) over the bound framebuffer of
        ``framebuffer_size`` pixels; return the number of draw calls."""
        self.update_textures()
        lists = [draw_data.cmd_lists[i] for i in range(draw_data.cmd_lists_count)]
        if not lists:
            return 0
        vertex_parts, index_parts, base = [], [], 0
        for draw_list in lists:
            count = draw_list.vtx_buffer.size()
            vertex_parts.append(ctypes.string_at(draw_list.vtx_buffer.data_address(),
                                                 count * imgui.VERTEX_SIZE))
            indices = np.frombuffer(ctypes.string_at(
                draw_list.idx_buffer.data_address(),
                draw_list.idx_buffer.size() * imgui.INDEX_SIZE), self.index_dtype)
            index_parts.append(indices + self.index_dtype(base) if base else indices)
            base += count
        self._write(self.vertices, b"".join(vertex_parts))
        self._write(self.indices, np.concatenate(index_parts).tobytes())

        ctx = self.ctx
        width, height = framebuffer_size
        display_w, display_h = draw_data.display_size.x, draw_data.display_size.y
        scale_x, scale_y = width / max(display_w, 1.0), height / max(display_h, 1.0)
        ctx.viewport = (0, 0, width, height)
        ctx.disable(moderngl.DEPTH_TEST | moderngl.CULL_FACE)
        ctx.enable(moderngl.BLEND)
        ctx.blend_func = (moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA,
                          moderngl.ONE, moderngl.ONE_MINUS_SRC_ALPHA)
        self.program["display_size"].value = (display_w, display_h)
        self.program["atlas"].value = 0
        draws, first = 0, 0
        offset_x, offset_y = draw_data.display_pos.x, draw_data.display_pos.y
        try:
            for draw_list in lists:
                for command in draw_list.cmd_buffer:
                    x0, y0, x1, y1 = command.clip_rect.x, command.clip_rect.y, \
                        command.clip_rect.z, command.clip_rect.w
                    x0, x1 = (x0 - offset_x) * scale_x, (x1 - offset_x) * scale_x
                    y0, y1 = (y0 - offset_y) * scale_y, (y1 - offset_y) * scale_y
                    x0, y0 = max(x0, 0.0), max(y0, 0.0)
                    x1, y1 = min(x1, float(width)), min(y1, float(height))
                    if x1 <= x0 or y1 <= y0 or command.elem_count == 0:
                        continue
                    texture = self.textures.get(command.tex_ref.get_tex_id())
                    if texture is None:
                        continue
                    # NB: GL's scissor box is in pixels from the bottom-left corner.
                    ctx.scissor = (int(x0), int(height - y1), int(np.ceil(x1 - x0)),
                                   int(np.ceil(y1 - y0)))
                    texture.use(0)
                    self.vao.render(moderngl.TRIANGLES, vertices=command.elem_count,
                                    first=first + command.idx_offset)
                    draws += 1
                first += draw_list.idx_buffer.size()
        finally:
            ctx.scissor = None
            ctx.blend_func = moderngl.SRC_ALPHA, moderngl.ONE_MINUS_SRC_ALPHA
        return draws

    @staticmethod
    def _write(buffer: moderngl.Buffer, data: bytes) -> None:
        if len(data) > buffer.size:
            # NB: orphan keeps the GL name (the window's GL object count stays constant).
            buffer.orphan(max(len(data), 2 * buffer.size))
        buffer.write(data)

    def release(self) -> None:
        """Free every GL object (ImGui's textures included)."""
        for tex in imgui.get_platform_io().textures:
            if tex.tex_id in self.textures:
                tex.set_tex_id(0)
                tex.status = imgui.ImTextureStatus.destroyed
        for texture in self.textures.values():
            texture.release()
        self.textures.clear()
        for obj in (self.vao, self.vertices, self.indices, self.program):
            obj.release()


def _glfw_keys() -> dict[int, Any]:
    """glfw key codes → ``imgui.Key``."""
    import glfw

    keys: dict[int, Any] = {}
    for offset in range(26):
        keys[glfw.KEY_A + offset] = getattr(imgui.Key, chr(ord("a") + offset))
    for digit in range(10):
        keys[glfw.KEY_0 + digit] = getattr(imgui.Key, f"_{digit}")
        keys[glfw.KEY_KP_0 + digit] = getattr(imgui.Key, f"keypad{digit}")
    for number in range(1, 13):
        keys[getattr(glfw, f"KEY_F{number}")] = getattr(imgui.Key, f"f{number}")
    for name, key in (
        ("TAB", "tab"), ("LEFT", "left_arrow"), ("RIGHT", "right_arrow"),
        ("UP", "up_arrow"), ("DOWN", "down_arrow"), ("PAGE_UP", "page_up"),
        ("PAGE_DOWN", "page_down"), ("HOME", "home"), ("END", "end"), ("INSERT", "insert"),
        ("DELETE", "delete"), ("BACKSPACE", "backspace"), ("SPACE", "space"),
        ("ENTER", "enter"), ("ESCAPE", "escape"), ("KP_ENTER", "keypad_enter"),
        ("KP_DECIMAL", "keypad_decimal"), ("KP_SUBTRACT", "keypad_subtract"),
        ("KP_ADD", "keypad_add"), ("MINUS", "minus"), ("EQUAL", "equal"),
        ("PERIOD", "period"), ("COMMA", "comma"), ("SLASH", "slash"),
        ("LEFT_BRACKET", "left_bracket"), ("RIGHT_BRACKET", "right_bracket"),
        ("LEFT_SHIFT", "left_shift"), ("RIGHT_SHIFT", "right_shift"),
        ("LEFT_CONTROL", "left_ctrl"), ("RIGHT_CONTROL", "right_ctrl"),
        ("LEFT_ALT", "left_alt"), ("RIGHT_ALT", "right_alt"),
    ):
        keys[getattr(glfw, f"KEY_{name}")] = getattr(imgui.Key, key)
    return keys


class ImGuiLayer:
    """One ImGui context for one window: input in, draw data out (:class:`ImGuiRenderer`).

    Parameters
    ----------
    ctx : moderngl.Context

    Examples
    --------
    >>> layer = ImGuiLayer(ctx)                          # doctest: +SKIP
    >>> layer.new_frame((400, 300), (400, 300), 1 / 60)  # doctest: +SKIP
    >>> imgui.text("hello")                              # doctest: +SKIP
    >>> layer.render((400, 300))                         # doctest: +SKIP
    """

    #: Extra window units around each ImGui window that still count as on it (its
    #: resize borders reach a little outside).
    HIT_MARGIN = 4.0

    def __init__(self, ctx: moderngl.Context) -> None:
        self.context = imgui.create_context()
        imgui.set_current_context(self.context)
        io = imgui.get_io()
        io.set_ini_filename(None)   # NB: no imgui.ini written into the working folder
        io.backend_flags |= imgui.BackendFlags_.renderer_has_textures
        io.config_input_text_cursor_blink = False   # no redraws just to blink
        io.config_windows_move_from_title_bar_only = True
        # NB: a widget call that raises leaves Begin/End unbalanced; ImGui then closes
        # what was left open at the end of the frame (and logs it) instead of asserting.
        io.config_error_recovery_enable_assert = False
        io.config_error_recovery_enable_tooltip = False
        imgui.style_colors_light()
        style = imgui.get_style()
        style.window_rounding = 4.0
        style.frame_rounding = 3.0
        self.renderer = ImGuiRenderer(ctx)
        platform = imgui.get_platform_io()
        size = ctx.info.get("GL_MAX_TEXTURE_SIZE", 4096)
        platform.renderer_texture_max_width = platform.renderer_texture_max_height = int(size)
        self._keys = _glfw_keys()
        self._buttons_down = 0

    def _use(self) -> Any:
        imgui.set_current_context(self.context)
        return imgui.get_io()

    # ------------------------------------------------------------------ input

    def mouse_pos(self, x: float, y: float) -> None:
        self._use().add_mouse_pos_event(float(x), float(y))

    def mouse_button(self, button: int, down: bool) -> None:
        if 0 <= button < 5:
            self._use().add_mouse_button_event(button, bool(down))

    def wheel(self, dx: float, dy: float) -> None:
        self._use().add_mouse_wheel_event(float(dx), float(dy))

    def key(self, code: int, down: bool, mods: int) -> None:
        """A glfw key event: modifiers first, then the key (``mods`` are glfw's bits)."""
        self.modifiers(mods)
        key = self._keys.get(code)
        if key is not None:
            self._use().add_key_event(key, bool(down))

    def modifiers(self, mods: int) -> None:
        """The modifier keys held (glfw's bits), e.g. with a key ImGui does not get."""
        io = self._use()
        io.add_key_event(imgui.Key.mod_shift, bool(mods & 1))
        io.add_key_event(imgui.Key.mod_ctrl, bool(mods & 2))
        io.add_key_event(imgui.Key.mod_alt, bool(mods & 4))
        io.add_key_event(imgui.Key.mod_super, bool(mods & 8))

    def char(self, codepoint: int) -> None:
        self._use().add_input_character(int(codepoint))

    def focus(self, focused: bool) -> None:
        self._use().add_focus_event(bool(focused))

    # ------------------------------------------------------------------ who gets input

    def over_ui(self, x: float, y: float) -> bool:
        """Whether window point (x, y) is on a window ImGui drew last frame (popups and
        menus included, tooltips not)."""
        imgui.set_current_context(self.context)
        margin = self.HIT_MARGIN
        no_input = imgui.WindowFlags_.no_mouse_inputs | imgui.WindowFlags_.tooltip
        for window in imgui.get_current_context().windows:
            if not window.was_active or window.hidden or window.flags & no_input:
                continue
            if window.flags & imgui.WindowFlags_.child_window:
                continue        # inside its parent anyway
            px, py, w, h = window.pos.x, window.pos.y, window.size.x, window.size.y
            if px - margin <= x <= px + w + margin and py - margin <= y <= py + h + margin:
                return True
        return False

    @property
    def modal_open(self) -> bool:
        """A modal popup is open: every click and key belongs to ImGui."""
        imgui.set_current_context(self.context)
        return imgui.internal.get_top_most_popup_modal() is not None

    @property
    def popup_open(self) -> bool:
        """A popup (menu, combo, modal question) is open: a click anywhere is ImGui's
        (outside the popup it closes it, as in any menu)."""
        imgui.set_current_context(self.context)
        return imgui.is_popup_open("", imgui.PopupFlags_.any_popup_id |
                                   imgui.PopupFlags_.any_popup_level)

    @property
    def wants_keyboard(self) -> bool:
        """A widget is active (a text field being typed in, a slider held) or a modal is
        open, as of the last frame: keys go to ImGui only."""
        return self.item_active or self.modal_open

    @property
    def next_event_id(self) -> int:
        """The id ImGui gives the next input event it queues (ids count up from 1)."""
        imgui.set_current_context(self.context)
        return int(imgui.get_current_context().input_events_next_event_id)

    @property
    def queued_events(self) -> int:
        """Input events given to ImGui that it has not processed yet.

        NB: ImGui trickles its queue (``io.config_input_trickle_event_queue``): a frame
        takes at most one change of each key or button, and no text after a key change,
        so typed text takes a few frames per letter. Frames must go on while this is
        non-zero, or the rest waits for the next event.
        """
        imgui.set_current_context(self.context)
        return int(imgui.get_current_context().input_events_queue.size())

    def processed(self, event_id: int) -> bool:
        """Whether ImGui has processed every event queued before id ``event_id`` (a value
        of :attr:`next_event_id` read earlier); the widgets of the frame that processed
        them have run."""
        return self.next_event_id - self.queued_events >= event_id

    @property
    def item_active(self) -> bool:
        """A widget is being dragged or edited (it keeps the mouse until released)."""
        imgui.set_current_context(self.context)
        return imgui.is_any_item_active()

    # ------------------------------------------------------------------ frames

    def new_frame(self, window_size: tuple[int, int], framebuffer_size: tuple[int, int],
                  seconds: float) -> None:
        """Start a frame: display size in window units, its framebuffer scale, time step."""
        io = self._use()
        w, h = (max(float(v), 1.0) for v in window_size)
        io.display_size = imgui.ImVec2(w, h)
        io.display_framebuffer_scale = imgui.ImVec2(framebuffer_size[0] / w,
                                                    framebuffer_size[1] / h)
        io.delta_time = float(min(max(seconds, 1e-4), 1.0))
        imgui.new_frame()

    def end_frame_undrawn(self) -> None:
        """End the frame without drawing it (its input is processed, its widgets ran);
        textures ImGui asked for are still made."""
        self._use()
        imgui.render()
        self.renderer.update_textures()

    def render(self, framebuffer_size: tuple[int, int]) -> int:
        """End the frame and draw it; the number of draw calls."""
        self._use()
        imgui.render()
        return self.renderer.render(imgui.get_draw_data(), framebuffer_size)

    def release(self) -> None:
        self._use()
        self.renderer.release()
        imgui.destroy_context(self.context)
        self.context = None
