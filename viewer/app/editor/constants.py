"""Values the editor's parts share: modifier bits, buttons, gesture tunables, kind groups."""

from __future__ import annotations

from splines.registry import REGISTRY

# Modifier bits and buttons: glfw's values, so the window passes them through unchanged.
SHIFT, CTRL, ALT = 1, 2, 4
LEFT, RIGHT, MIDDLE = 0, 1, 2

PICK_RADIUS = 8.0          # window units: a click within this distance picks
#: Window units: a double-click on empty space this near an end key of the active curve
#: (or its selected key) extends the curve there; farther away it is refused.
APPEND_RADIUS = 80.0
DOUBLE_CLICK_SECONDS = 0.4
ORBIT_RADIANS_PER_UNIT = 0.01
ZOOM_PER_WHEEL_STEP = 0.85
SNAP_PIXELS = 20.0         # the grid step is the "nice" number nearest to this many pixels
PARAMETER_STEP = 0.1
ANIMATION_SAMPLES = 513

#: Kinds whose tangents follow from the keys by a rule: shown as ghost handles; dragging
#: one converts the curve to an explicit Hermite curve of the same shape.
GHOST_KINDS = tuple(name for name, info in REGISTRY.items() if info.ghost_handles)
#: Kinds whose keys lie on the curve and whose segment k runs from key k to key k + 1.
INTERPOLATING_KINDS = tuple(name for name, info in REGISTRY.items() if info.interpolating)
