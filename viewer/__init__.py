"""viewer — scenes of splines, drawn by the GPU pipeline offscreen or in a window.

Examples
--------
>>> import viewer
>>> scene = viewer.Scene.demo()
>>> image = viewer.render(scene, size=(400, 300))   # PIL.Image, no window needed
>>> image.size
(400, 300)
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from .export.notebook import register_ipython_formatters
from .scene import Animation, Camera, CurveSpec, Overlays, Scene, SceneError, parse_color
from .scene.points import load_points

if TYPE_CHECKING:
    from os import PathLike

    from .export.animate import animate
    from .export.plots import basis_plot, compare_image
    from .export.svg import scene_to_svg, write_svg
    from .gl.context import GLUnavailableError
    from .gl.renderer import Renderer, render

#: Names imported on first use (module ``__getattr__``), so that ``import viewer.scene``
#: and ``import viewer.layers`` — which run this file first — load no OpenGL.
_LAZY = {
    "animate": ".export.animate",
    "basis_plot": ".export.plots",
    "compare_image": ".export.plots",
    "scene_to_svg": ".export.svg",
    "write_svg": ".export.svg",
    "GLUnavailableError": ".gl.context",
    "Renderer": ".gl.renderer",
    "render": ".gl.renderer",
}


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'viewer' has no attribute {name!r}")
    value = getattr(importlib.import_module(module, __name__), name)
    globals()[name] = value  # NB: later lookups skip this function
    return value


def __dir__() -> list[str]:
    return sorted({*globals(), *_LAZY})


def show(scene: Scene, path: str | PathLike[str] | None = None) -> None:
    """Open the interactive window on ``scene`` (saved to ``path`` with Ctrl+S).

    Needs a display (X11; Xvfb works). The window module is imported here, on first use,
    so that importing ``viewer`` never needs glfw or a display.
    """
    from .app.window import show as show_window

    show_window(scene, path)


register_ipython_formatters()

__all__ = [
    "Animation",
    "GLUnavailableError",
    "Camera",
    "CurveSpec",
    "Overlays",
    "Renderer",
    "Scene",
    "SceneError",
    "animate",
    "basis_plot",
    "compare_image",
    "load_points",
    "parse_color",
    "render",
    "scene_to_svg",
    "show",
    "write_svg",
]
