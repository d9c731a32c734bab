"""docs/scene.schema.json: generated from viewer/scene/schema.py, and true to the loader.

The committed file must equal :func:`viewer.scene.schema_file.schema_text` (regenerate with the
command in the failure message); every scene file in the repository validates against it
(with the ``jsonschema`` package, an implementation independent of msgspec); and the
malformed catalogue is refused by it except where only the checks across fields or the
kind's constructor can tell.
"""

from __future__ import annotations

import json
from pathlib import Path

import jsonschema
import pytest

from splines.registry import REGISTRY
from viewer.scene import Scene
from viewer.scene.schema_file import json_schema, schema_text

ROOT = Path(__file__).resolve().parent.parent
SCHEMA_FILE = ROOT / "docs" / "scene.schema.json"
REGENERATE = (
    ".venv/bin/python -c 'from viewer.scene.schema_file import schema_text; "
    "print(schema_text(), end=\"\")' > docs/scene.schema.json"
)


def _scene_files() -> list[Path]:
    files = sorted((ROOT / "tests" / "data").glob("*.json"))
    files += sorted((ROOT / "docs" / "gallery").glob("*.json"))
    files += sorted((ROOT / "tests" / "data" / "real").rglob("*.json"))
    return files


@pytest.fixture(scope="module")
def validator() -> jsonschema.protocols.Validator:
    schema = json.loads(SCHEMA_FILE.read_text())
    cls = jsonschema.validators.validator_for(schema)
    cls.check_schema(schema)
    return cls(schema, format_checker=cls.FORMAT_CHECKER)


def test_committed_schema_is_the_generated_one() -> None:
    assert SCHEMA_FILE.read_text() == schema_text(), f"regenerate it: {REGENERATE}"


@pytest.mark.parametrize("path", _scene_files(), ids=lambda p: str(p.relative_to(ROOT)))
def test_every_scene_in_the_repository_validates(path: Path, validator) -> None:
    document = json.loads(path.read_text())
    if document.get("version") != 1:  # older files are upgraded on loading, not described
        document = Scene.load(path).to_dict()
    errors = sorted(validator.iter_errors(document), key=lambda e: list(e.path))
    assert not errors, [f"{list(e.path)}: {e.message}" for e in errors[:3]]


def test_saved_scenes_validate(validator) -> None:
    validator.validate(json.loads(Scene.demo().dumps()))


def test_repository_has_scene_files_to_check() -> None:
    assert len(_scene_files()) >= 7


def test_curve_fields_are_the_dataclass_fields() -> None:
    from dataclasses import fields

    from viewer.scene import CurveSpec
    from viewer.scene.schema import CURVE_FIELDS

    assert CURVE_FIELDS == tuple(f.name for f in fields(CurveSpec))


def test_each_kind_has_its_registry_fields_and_ends() -> None:
    definitions = json_schema()["$defs"]
    common = {"kind", "points", "color", "width", "name", "min_continuity",
              "times", "ease_to", "ease_from"}   # the last three: any curve can be a path
    mapping = definitions["Scene"]["properties"]["curves"]["items"]["discriminator"]["mapping"]
    assert set(mapping) == set(REGISTRY)
    for kind, info in REGISTRY.items():
        curve = definitions[mapping[kind].rsplit("/", 1)[1]]
        assert set(curve["properties"]) == common | set(info.fields), kind
        assert curve["required"] == ["kind", "points"]
        assert curve["additionalProperties"] is False
        if "ends" in info.fields:
            assert set(curve["properties"]["ends"]["enum"]) == set(info.ends), kind
    tension = {k: definitions[mapping[k].rsplit("/", 1)[1]]["properties"]["tension"]
               for k in ("cardinal", "kochanek-bartels")}
    assert tension["cardinal"]["type"] == "number"  # one number
    assert len(tension["kochanek-bartels"]["anyOf"]) == 2  # a number or one per key


#: Malformed files the schema cannot refuse: only the checks across fields, the kind's
#: constructor, the reader (a key given twice, NaN) or a lower test limit find them.
SCHEMA_CANNOT_TELL = {
    "animation_curve_missing.json", "bezier_five_points.json", "camera_bounds_inverted.json",
    "camera_eye_is_target.json", "camera_up_parallel.json", "clamped_without_tangent.json",
    "closed_with_clamped_ends.json", "coincident_centripetal.json", "coordinate_infinity.json",
    "coordinate_nan.json", "coordinate_overflow.json", "duplicate_field.json",
    "hermite_no_tangents.json", "hermite_only_tangents_in.json", "hermite_tangents_length.json",
    "huge_points.json", "lone_surrogate.json", "natural_one_point.json",
    "per_key_length.json", "per_key_nan.json", "point_mixed_dims.json",
    "tangent_with_natural_ends.json", "tangent_wrong_dim.json", "width_nan.json",
}  # fmt: skip


def test_the_schema_refuses_the_malformed_catalogue(validator) -> None:
    passed = set()
    for path in sorted((ROOT / "tests" / "data" / "bad_scenes").glob("*.json")):
        try:
            document = json.loads(path.read_bytes().decode("utf-8"))
        except (ValueError, RecursionError):
            continue  # not UTF-8 JSON at all
        if validator.is_valid(document):
            passed.add(path.name)
    assert passed == SCHEMA_CANNOT_TELL
