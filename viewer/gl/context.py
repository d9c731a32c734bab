"""The one place that creates OpenGL contexts.

splineview needs OpenGL 4.1 core (tessellation and geometry shaders). Offscreen rendering
uses a standalone EGL context, which Mesa's llvmpipe provides on a machine with no GPU and
no display. When no such context can be made, :class:`GLUnavailableError` says what is
missing and how to install it; the command line turns it into a message and exit code.

Example
-------
>>> ctx = create_offscreen_context()          # doctest: +SKIP
>>> ctx.version_code >= 410                   # doctest: +SKIP
True
"""

from __future__ import annotations

import ctypes
from collections.abc import Callable
from typing import Any

import moderngl
import numpy as np

__all__ = [
    "REQUIRED_GL_VERSION",
    "INSTALL_HINT",
    "GLUnavailableError",
    "GLError",
    "create_offscreen_context",
    "attach_window_context",
    "check_gl_error",
    "max_tess_gen_level",
]

REQUIRED_GL_VERSION = 410

INSTALL_HINT = (
    "Install Mesa's EGL and DRI drivers (llvmpipe renders on the CPU, no GPU or display "
    "needed): on Debian/Ubuntu `apt-get install libegl1 libgl1-mesa-dri`, on Fedora "
    "`dnf install mesa-libEGL mesa-dri-drivers`; Mesa 20 or newer gives OpenGL 4.5."
)


class GLUnavailableError(RuntimeError):
    """No OpenGL 4.1 core context could be created; the message says why and what to install."""


class GLError(RuntimeError):
    """OpenGL reported an error (``glGetError`` was not ``GL_NO_ERROR``)."""


def _version_text(code: int) -> str:
    return f"{code // 100}.{code % 100 // 10}"


def _check_version(ctx: moderngl.Context, require: int, how: str) -> moderngl.Context:
    if ctx.version_code < require:
        renderer = ctx.info.get("GL_RENDERER", "unknown renderer")
        version = ctx.info.get("GL_VERSION", _version_text(ctx.version_code))
        ctx.release()
        raise GLUnavailableError(
            f"{how} gave OpenGL {version} ({renderer}), but splineview needs OpenGL "
            f"{_version_text(require)} core for tessellation shaders. {INSTALL_HINT}"
        )
    return ctx


_EGL: list[Any] = []


def _egl_library() -> Any:
    """libEGL with the prototypes :func:`current_egl_binding` calls, loaded once (None
    where there is none). NB: once: ``viewer.render`` asks for the binding on every call."""
    if not _EGL:
        try:
            egl = ctypes.CDLL("libEGL.so.1")
        except OSError:
            egl = None
        if egl is not None:
            for name in ("eglGetCurrentDisplay", "eglGetCurrentContext",
                         "eglGetCurrentSurface"):
                getattr(egl, name).restype = ctypes.c_void_p
            egl.eglGetCurrentSurface.argtypes = [ctypes.c_int]
            egl.eglMakeCurrent.argtypes = [ctypes.c_void_p] * 4
        _EGL.append(egl)
    return _EGL[0]


def current_egl_binding() -> Callable[[], object]:
    """A function that makes the EGL context current now current again (no-op without one).

    Creating a context makes it current, and releasing a current one leaves none; code that
    makes a context of its own while another (a test session's, a window's) is in use puts
    the caller's back with this.

    Examples
    --------
    >>> restore = current_egl_binding()
    >>> restore()  # doctest: +SKIP
    """
    egl = _egl_library()
    if egl is None:
        return lambda: None
    display, context = egl.eglGetCurrentDisplay(), egl.eglGetCurrentContext()
    draw, read = egl.eglGetCurrentSurface(0x3059), egl.eglGetCurrentSurface(0x305A)  # DRAW, READ
    if not context:
        return lambda: None
    return lambda: egl.eglMakeCurrent(display, draw, read, context)


def create_offscreen_context(
    require: int = REQUIRED_GL_VERSION, *, libegl: str | None = None, libgl: str | None = None
) -> moderngl.Context:
    """Create a standalone, windowless OpenGL context through EGL.

    Parameters
    ----------
    require : int
        Minimum OpenGL version as ``major * 100 + minor * 10`` (410 = 4.1).
    libegl, libgl : str, optional
        Library names to load instead of the system's ``libEGL.so.1`` / ``libGL.so.1``.

    Returns
    -------
    moderngl.Context
        The caller releases it (``ctx.release()``).

    Raises
    ------
    GLUnavailableError
        EGL or an OpenGL driver is missing, or the driver's version is below ``require``.

    Examples
    --------
    >>> ctx = create_offscreen_context()          # doctest: +SKIP
    >>> ctx.info["GL_RENDERER"]                   # doctest: +SKIP
    'llvmpipe (LLVM 15.0.6, 256 bits)'
    """
    libraries = {}
    if libegl is not None:
        libraries["libegl"] = libegl
    if libgl is not None:
        libraries["libgl"] = libgl
    # NB: a failed attempt must not leave the caller without its current context.
    restore = current_egl_binding()
    try:
        ctx = moderngl.create_context(standalone=True, backend="egl", **libraries)
    except Exception as exc:  # glcontext raises plain Exception subclasses with no common base
        restore()
        raise GLUnavailableError(
            f"could not create an offscreen OpenGL context through EGL ({exc}). "
            f"splineview needs EGL and an OpenGL {_version_text(require)} driver. {INSTALL_HINT}"
        ) from exc
    try:
        return _check_version(ctx, require, "EGL")
    except GLUnavailableError:
        restore()
        raise


def attach_window_context(require: int = REQUIRED_GL_VERSION) -> moderngl.Context:
    """Wrap the OpenGL context current in this thread (e.g. a glfw window's).

    Raises
    ------
    GLUnavailableError
        No current context, or its version is below ``require``.

    Examples
    --------
    >>> ctx = attach_window_context()             # doctest: +SKIP
    """
    try:
        ctx = moderngl.create_context()
    except Exception as exc:
        raise GLUnavailableError(
            f"no usable OpenGL context is current in this window ({exc}). {INSTALL_HINT}"
        ) from exc
    return _check_version(ctx, require, "the window")


def check_gl_error(ctx: moderngl.Context, where: str = "") -> None:
    """Raise :class:`GLError` if OpenGL recorded an error since the last check.

    Examples
    --------
    >>> check_gl_error(ctx, "after drawing the curves")   # doctest: +SKIP
    """
    error = ctx.error
    if error != "GL_NO_ERROR":
        raise GLError(f"OpenGL error {error}" + (f" {where}" if where else ""))


_MAX_LEVEL_SHADER = """
#version 410 core
out int max_level;
void main() { max_level = gl_MaxTessGenLevel; }
"""


def max_tess_gen_level(ctx: moderngl.Context) -> int:
    """``GL_MAX_TESS_GEN_LEVEL`` (at least 64 by the spec), read through the GLSL built-in.

    NB: moderngl does not expose ``glGetIntegerv`` for this limit; the built-in constant
    ``gl_MaxTessGenLevel`` holds the same value and works on every backend. The transform
    runs with a scratch framebuffer bound, because a standalone EGL context has no complete
    default framebuffer (drawing, even with rasterizer discard, then fails).

    Examples
    --------
    >>> max_tess_gen_level(ctx)                   # doctest: +SKIP
    64
    """
    previous = ctx.detect_framebuffer()
    scratch = ctx.simple_framebuffer((1, 1))
    program = ctx.program(vertex_shader=_MAX_LEVEL_SHADER, varyings=["max_level"])
    out = ctx.buffer(reserve=4)
    vao = ctx.vertex_array(program, [])
    try:
        scratch.use()
        vao.transform(out, mode=moderngl.POINTS, vertices=1)
        return int(np.frombuffer(out.read(), dtype=np.int32)[0])
    finally:
        previous.use()
        for resource in (vao, out, program, scratch):
            resource.release()
