"""The published JSON Schema of scene files (``docs/scene.schema.json``).

It joins the two halves of the format: the declarations of :mod:`viewer.scene.schema`
(types, ranges, words) and the defaults, which live once, in the dataclasses of
:mod:`viewer.scene.model`. Sitting above both keeps the model → schema import one-way.

Example
-------
>>> sorted(json_schema()["$defs"])[:3]
['Animation', 'BSplineCurve', 'BezierCurve']
"""

from __future__ import annotations

import json
from typing import Any

import msgspec

from .model import (
    MAX_POINTS_PER_CURVE,
    Animation,
    Camera,
    CurveSpec,
    Overlays,
    Scene,
    SurfaceSpec,
)
from .schema import CURRENT_VERSION, FINITE_BOUND, scene_type

__all__ = ["json_schema", "schema_text"]


def json_schema() -> dict[str, Any]:
    """The JSON Schema (2020-12) of scene files: ``docs/scene.schema.json``.

    ``msgspec.json.schema`` of :func:`scene_type`, with the defaults of the dataclasses,
    the finiteness bounds left out (JSON numbers are finite) and ``version`` pinned to the
    current one (older files are upgraded on loading, not described).
    """
    schema = msgspec.json.schema(scene_type(MAX_POINTS_PER_CURVE))
    definitions = schema["$defs"]
    examples = {"Camera": Camera(), "Overlays": Overlays(), "Animation": Animation(),
                "Surface": SurfaceSpec(), "SurfaceSource": None}
    for name, definition in definitions.items():
        example = (examples[name] if name in examples
                   else Scene() if name == "Scene" else CurveSpec("natural", [[0, 0]]))
        for field, prop in definition.get("properties", {}).items():
            _drop_finite_bounds(prop)
            default = getattr(example, field, None)
            if isinstance(default, bool | int | float | str | tuple):
                prop["default"] = json.loads(json.dumps(default))  # tuples as lists
    definitions["Scene"]["properties"]["version"] = {
        "const": CURRENT_VERSION,
        "description": f"format version; files of versions 0 to {CURRENT_VERSION} load, "
                       "older ones are upgraded",
    }
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": "https://splineview.invalid/scene.schema.json",
        "title": "splineview scene file",
        "description": "A splineview scene (docs/scene-format.md); generated from "
                       "viewer/scene/schema.py by viewer.scene.schema_file.schema_text().",
        **schema,
    }


def _drop_finite_bounds(node: Any) -> None:
    if isinstance(node, dict):
        for key in ("minimum", "maximum"):
            if abs(node.get(key, 0)) == FINITE_BOUND:
                del node[key]
        for child in node.values():
            _drop_finite_bounds(child)
    elif isinstance(node, list):
        for child in node:
            _drop_finite_bounds(child)


def schema_text() -> str:
    """:func:`json_schema` as the committed file's text."""
    return json.dumps(json_schema(), indent=2, ensure_ascii=False) + "\n"

