"""The scene model and its files: plain data (no GL), JSON scene files, points files.

``viewer.scene.model`` holds the dataclasses and the JSON format; ``viewer.scene.points``
reads points files. The public names are re-exported here, so ``from viewer.scene import
Scene`` is the import to use.
"""

from .model import (
    KIND_FIELDS,
    KINDS,
    MAX_POINTS_PER_CURVE,
    Animation,
    Camera,
    CurveSpec,
    Overlays,
    Scene,
    SceneError,
    SurfaceSpec,
    parse_color,
)

__all__ = [
    "KIND_FIELDS",
    "KINDS",
    "MAX_POINTS_PER_CURVE",
    "Animation",
    "Camera",
    "CurveSpec",
    "Overlays",
    "Scene",
    "SceneError",
    "SurfaceSpec",
    "parse_color",
]
