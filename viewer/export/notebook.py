"""Jupyter display: scenes and curves show themselves as PNG images (``_repr_png_``).

``Scene._repr_png_`` calls :func:`repr_png`, which renders offscreen through
:func:`viewer.gl.renderer.render` (EGL; no window or display). ``splines`` knows nothing of
``viewer``, so curves get theirs from IPython's display formatter, which
:func:`register_ipython_formatters` fills in when ``viewer`` is imported inside IPython. A curve is
shown alone, framed, with its control points and control graph (:func:`spec_of_curve`).

Example
-------
>>> from viewer.scene import Scene
>>> repr_png(Scene.demo())[:8]                      # doctest: +SKIP
b'\\x89PNG\\r\\n\\x1a\\n'
"""

from __future__ import annotations

import io
from typing import Any

__all__ = [
    "NOTEBOOK_SIZE",
    "register_ipython_formatters",
    "repr_png",
    "scene_of_curve",
    "spec_of_curve",
]

#: Longest side, in pixels, of a notebook image (scenes keep their aspect ratio).
NOTEBOOK_SIZE = 640


def spec_of_curve(curve: Any) -> Any:
    """A :class:`viewer.scene.CurveSpec` that draws exactly ``curve``.

    The curve's own kind and parameters when they rebuild it (checked: same Bezier control
    points); otherwise — e.g. clamped ends, whose end tangents a curve does not keep — the
    curve's exact piecewise Bezier form (``to_bezier()``), whose control points are then
    the ones shown.

    Examples
    --------
    >>> import splines as sp
    >>> spec_of_curve(sp.CardinalSpline([[0, 0], [1, 2], [3, 2], [4, 0]], tension=0.5)).tension
    0.5
    """
    import numpy as np

    from viewer.scene import KIND_FIELDS, CurveSpec

    kind = getattr(curve, "kind", None)
    if kind in KIND_FIELDS:
        fields = {"closed": curve.closed}
        for name in ("tension", "bias", "alpha", "ends"):
            if name in KIND_FIELDS[kind] and hasattr(curve, name):
                fields[name] = getattr(curve, name)
        if "continuity" in KIND_FIELDS[kind] and hasattr(curve, "continuity_parameter"):
            fields["continuity"] = curve.continuity_parameter
        if "tangents_in" in KIND_FIELDS[kind]:
            fields["tangents_in"], fields["tangents_out"] = curve.tangents_in, curve.tangents_out
        fields = {name: value for name, value in fields.items() if name in KIND_FIELDS[kind]}
        try:
            spec = CurveSpec(kind, curve.points, **fields)
            same = spec.to_curve().to_bezier()
            if same.shape == curve.to_bezier().shape and np.allclose(
                    same, curve.to_bezier(), rtol=1e-12, atol=1e-12):
                return spec
        except (ValueError, TypeError):
            pass
    control = curve.to_bezier()
    points = np.concatenate([control[:, :3].reshape(-1, control.shape[2]), control[-1:, 3]])
    return CurveSpec("bezier", points)


def scene_of_curve(curve: Any, size: tuple[int, int] = (480, 360)) -> Any:
    """A scene that shows one ``splines.Curve``, framed, with its keys and control graph.

    Examples
    --------
    >>> import splines as sp
    >>> scene_of_curve(sp.BSpline([[0, 0], [1, 2], [3, 2], [4, 0]])).curves[0].kind
    'b-spline'
    """
    from viewer.scene import Scene

    spec = spec_of_curve(curve)
    framing = Scene.from_points(spec.points, kind="natural", size=size).camera
    return Scene(size=size, camera=framing, curves=[spec])


def repr_png(obj: Any) -> bytes:
    """PNG bytes of a :class:`viewer.scene.Scene` or a ``splines.Curve``, rendered offscreen.

    Scenes are scaled to at most :data:`NOTEBOOK_SIZE` pixels on their longer side.

    Raises
    ------
    TypeError
        ``obj`` is neither a scene nor a curve.

    Examples
    --------
    >>> import splines as sp
    >>> png = repr_png(sp.CatmullRomSpline([[0, 0], [1, 2], [3, 2], [4, 0]]))  # doctest: +SKIP
    >>> png.startswith(b"\\x89PNG")                                            # doctest: +SKIP
    True
    """
    from viewer.gl.renderer import render
    from viewer.scene import Scene

    if isinstance(obj, Scene):
        width, height = obj.size
        scale = min(1.0, NOTEBOOK_SIZE / max(width, height))
        image = render(obj, (max(1, round(width * scale)), max(1, round(height * scale))))
    elif hasattr(obj, "to_bezier") and hasattr(obj, "points"):
        image = render(scene_of_curve(obj))
    else:
        raise TypeError(f"repr_png: expected a Scene or a splines curve, got {type(obj)!r}")
    buffer = io.BytesIO()
    image.save(buffer, format="PNG")
    return buffer.getvalue()


def register_ipython_formatters() -> bool:
    """Show ``splines`` curves as PNG images in a running IPython/Jupyter session.

    Returns True when a formatter was registered (False outside IPython). Importing
    ``viewer`` calls this, so ``import viewer`` in a notebook is all it takes.

    Examples
    --------
    >>> register_ipython_formatters()   # outside IPython: nothing to do
    False
    """
    import sys

    ipython_module = sys.modules.get("IPython")
    shell = ipython_module.get_ipython() if ipython_module is not None else None
    if shell is None:
        return False
    import splines

    shell.display_formatter.formatters["image/png"].for_type(splines.Curve, repr_png)
    return True


def _register_scene_renderer() -> None:
    """Give ``Scene._repr_png_`` its renderer (the scene model imports nothing that draws)."""
    from viewer.scene import model

    if repr_png not in model.PNG_RENDERERS:
        model.PNG_RENDERERS.append(repr_png)


_register_scene_renderer()
