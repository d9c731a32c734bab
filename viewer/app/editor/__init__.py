"""Interactive editing as a pure model: input events in, scene edits out. No OpenGL.

:class:`Editor` holds a :class:`viewer.scene.Scene` and turns mouse, key, scroll and
resize events (the window's, or a test's) into edits of that scene, camera moves and
requests (save, screenshot). The glfw window (:mod:`viewer.app.window`) only forwards events
and draws; everything a user can do is here, so every action is testable without a window.

Coordinates of events are window coordinates as glfw gives them: x right and y *down*
from the top-left corner, in screen units. The editor maps them to framebuffer pixels
(x right, y up; HiDPI framebuffers are larger than the window) with ``resize``'s sizes,
and picks and projects there with :mod:`viewer.camera`.

Every edit of the curves or overlays is undoable: the editor snapshots the curves and
overlays before an edit (one snapshot per drag, not per motion event). Camera moves are
views, not edits: they are neither undone nor counted as unsaved changes.

The package is split by concern, one module per interaction; :class:`Editor`
(:mod:`.facade`) is the one object the window uses, and delegates to them:

==================  ==========================================================================
``viewport``        window units ↔ framebuffer pixels ↔ scene points
``picking``         :class:`Pick`; hit tests of keys, tangent handles, curves
``camera_control``  orbit, pan, zoom to the cursor, frame all, 2D/3D toggle
``dragging``        where a dragged key or handle goes (view plane, depth, snapping)
``operations``      curve edits: keys, kind, closed, parameters, handle → Hermite
``history``         undo / redo snapshots, modified state
``cache``           the ``splines`` curves of the specs, per edit
``keymap``          the one table of bindings; :data:`KEY_HELP` and the help from it
``panel``           :class:`PanelRow`\\ s: the on-screen panel and its sliders
``marker``          the animation marker
``overlays``        :class:`Primitive`\\ s drawn over the scene (hover, combs, markers ...)
``constants``       modifier bits, buttons, tunables
==================  ==========================================================================

The spline math they need (splitting, inserting keys, Hermite and Bezier forms, handles,
curvature) is :mod:`splines.surgery`.

Example
-------
>>> from viewer.scene import Scene, CurveSpec, Camera
>>> scene = Scene(size=(400, 300), camera=Camera(bounds=(0, 0, 400, 300)),
...               curves=[CurveSpec("catmull-rom", [[100, 150], [200, 200], [300, 150]])])
>>> editor = Editor(scene)
>>> editor.mouse_down(100, 150, LEFT, time=0.0)       # window y down: key 0 is at y = 150
>>> editor.mouse_move(140, 120); editor.mouse_up(140, 120, LEFT)
>>> scene.curves[0].points[0].round(9).tolist()
[140.0, 180.0]
>>> editor.key("z", CTRL); scene.curves[0].points[0].tolist()
[100.0, 150.0]
"""

from .constants import (
    ALT,
    ANIMATION_SAMPLES,
    APPEND_RADIUS,
    CTRL,
    DOUBLE_CLICK_SECONDS,
    GHOST_KINDS,
    INTERPOLATING_KINDS,
    LEFT,
    MIDDLE,
    ORBIT_RADIANS_PER_UNIT,
    PARAMETER_STEP,
    PICK_RADIUS,
    RIGHT,
    SHIFT,
    SNAP_PIXELS,
    ZOOM_PER_WHEEL_STEP,
)
from .facade import Editor
from .keymap import KEY_HELP
from .operations import PARAMETER_RANGES
from .overlays import (
    COMB_COLOR,
    CONTINUITY_COLORS,
    GHOST_COLOR,
    HOVER_COLOR,
    MARKER_COLOR,
    SELECTION_COLOR,
    Primitive,
)
from .panel import PANEL_ORIGIN, PANEL_ROW_HEIGHT, PANEL_SLIDER_X, PANEL_WIDTH, PanelRow
from .picking import Pick

__all__ = [
    "SHIFT", "CTRL", "ALT", "LEFT", "RIGHT", "MIDDLE",
    "Pick", "Primitive", "PanelRow", "Editor", "KEY_HELP", "CONTINUITY_COLORS",
    "PICK_RADIUS", "APPEND_RADIUS", "DOUBLE_CLICK_SECONDS", "ORBIT_RADIANS_PER_UNIT",
    "ZOOM_PER_WHEEL_STEP",
    "SNAP_PIXELS", "PARAMETER_STEP", "PARAMETER_RANGES", "ANIMATION_SAMPLES", "GHOST_KINDS",
    "INTERPOLATING_KINDS", "HOVER_COLOR", "SELECTION_COLOR", "GHOST_COLOR", "COMB_COLOR",
    "MARKER_COLOR", "PANEL_ORIGIN", "PANEL_ROW_HEIGHT", "PANEL_WIDTH", "PANEL_SLIDER_X",
]
