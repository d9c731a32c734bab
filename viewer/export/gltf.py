"""The scene's animation for other tools: glTF 2.0 (``.glb``), and CSV / JSON tables.

``.glb`` (binary glTF 2.0, written with pygltflib): one node, the moving object, with

- **translation**: a ``CUBICSPLINE`` sampler at the path's key times whose output is, per
  key, (in-tangent, value, out-tangent) in scene units per second —
  :class:`splines.timing.HermiteKeys`, exactly our Hermite form in time units, so the
  glTF curve *is* the path (no resampling). When an easing or constant speed makes the
  time → parameter map non-linear there is no such exact form: the path is then sampled
  at ``animation.rate`` with its exact positions and velocities as tangents (a cubic
  Hermite through the samples, within O(h⁴) of the path), and the asset says so
  (``asset.extras.translation``).
- **rotation**: quaternions ``(x, y, z, w)`` sampled at ``animation.rate`` per second,
  ``LINEAR`` (glTF slerps between them), consecutive ones in one hemisphere.
- **the object's shape**: for a curve, a line strip of its samples (16 per segment)
  relative to its origin; for a surface, its triangle mesh with normals, as
  ``splineview export -o .glb`` makes it (:func:`splines.surface_mesh` within the scene's
  default tolerance). A second, static node holds the path as a line strip.

glTF times start at 0: key times before 0 are shifted (``asset.extras.time_offset``). The
file is written to a temporary name beside the target and renamed: never half-written.

``.csv`` / ``.json``: one row per sample at ``animation.rate``: time, position (x, y, z),
quaternion (x, y, z, w).

Example
-------
>>> from viewer.scene import Scene
>>> write_animation(Scene.demo(), "path.glb")          # doctest: +SKIP
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import tempfile
from typing import Any

import numpy as np

from viewer.export.animate import Poses, object_origin, poses, scene_motion

__all__ = ["ANIMATION_SUFFIXES", "sample_times", "animation_table", "write_animation",
           "write_gltf"]

#: The file types :func:`write_animation` writes.
ANIMATION_SUFFIXES = (".glb", ".csv", ".json")
_PER_SEGMENT = 16

# glTF constants (spec §5): component types, buffer-view targets, primitive modes.
_FLOAT, _UNSIGNED_INT = 5126, 5125
_ARRAY_BUFFER, _ELEMENT_ARRAY_BUFFER = 34962, 34963
_LINE_STRIP, _TRIANGLES = 3, 4


def sample_times(motion: Any, rate: float) -> np.ndarray:
    """Seconds from the pass's start to its end, ends included, ``rate`` per second or a
    little more (a whole number of steps).

    Examples
    --------
    >>> from types import SimpleNamespace
    >>> sample_times(SimpleNamespace(start=0.0, end=1.0, duration=1.0), 4).tolist()
    [0.0, 0.25, 0.5, 0.75, 1.0]
    """
    if not (np.isfinite(rate) and rate > 0):
        raise ValueError(f"rate: expected a positive number of samples per second, got {rate!r}")
    steps = max(1, math.ceil(motion.duration * rate - 1e-9))
    return np.linspace(motion.start, motion.end, steps + 1)


def animation_table(scene: Any) -> Poses:
    """The moving object's poses sampled at ``scene.animation.rate`` (CSV/JSON rows, glTF
    rotation samples)."""
    motion = scene_motion(scene)
    return poses(scene, sample_times(motion, scene.animation.rate), motion)


def _atomic_write(target: str, data: bytes) -> None:
    folder = os.path.dirname(os.path.abspath(target))
    handle, temporary = tempfile.mkstemp(prefix=".splineview-", dir=folder)
    try:
        with os.fdopen(handle, "wb") as stream:
            stream.write(data)
        os.chmod(temporary, 0o644)
        os.replace(temporary, target)
    except BaseException:
        if os.path.exists(temporary):
            os.unlink(temporary)
        raise


def write_animation(scene: Any, path: str | os.PathLike[str]) -> str:
    """Write the scene's animation as ``.glb``, ``.csv`` or ``.json`` (by suffix).

    Returns
    -------
    str
        A one-line summary of what was written.

    Raises
    ------
    ValueError
        Another suffix, an invalid path or timing, or pygltflib missing (for ``.glb``).
    """
    target = os.fspath(path)
    suffix = os.path.splitext(target)[1].lower()
    if suffix not in ANIMATION_SUFFIXES:
        raise ValueError(f"{target}: expected a .glb, .csv or .json file name")
    if suffix == ".glb":
        return write_gltf(scene, target)
    table = animation_table(scene)
    rows = np.column_stack([table.times, table.positions, table.quaternions])
    if suffix == ".csv":
        text = io.StringIO()
        writer = csv.writer(text, lineterminator="\n")
        writer.writerow(["time", "x", "y", "z", "qx", "qy", "qz", "qw"])
        writer.writerows([[repr(float(v)) for v in row] for row in rows.tolist()])
        data = text.getvalue()
    else:
        data = json.dumps({
            "rate": float(scene.animation.rate),
            "rows": [{"time": row[0], "position": row[1:4], "quaternion": row[4:8]}
                     for row in rows.tolist()],
        }, indent=1) + "\n"
    _atomic_write(target, data.encode("utf-8"))
    return f"{len(rows)} rows at {scene.animation.rate:g} per second"


def _pygltflib() -> Any:
    try:
        import pygltflib
    except ImportError:
        raise ValueError("glTF output needs pygltflib: pip install pygltflib "
                         "(or write a .csv or .json table)") from None
    return pygltflib


class _Buffer:
    """One binary buffer of float32 / uint32 arrays, each behind its own view and accessor."""

    def __init__(self, gltf: Any, lib: Any) -> None:
        self.gltf, self.lib, self.data = gltf, lib, bytearray()

    def add(self, array: np.ndarray, kind: str, target: int | None = None,
            bounds: bool = False) -> int:
        lib = self.lib
        array = np.ascontiguousarray(array, dtype=np.uint32 if kind == "SCALAR_INDEX"
                                     else np.float32)
        while len(self.data) % 4:
            self.data.append(0)
        offset = len(self.data)
        self.data += array.tobytes()
        self.gltf.bufferViews.append(lib.BufferView(buffer=0, byteOffset=offset,
                                                    byteLength=array.nbytes, target=target))
        flat = array.reshape(len(array), -1)
        accessor = lib.Accessor(
            bufferView=len(self.gltf.bufferViews) - 1,
            componentType=_UNSIGNED_INT if kind == "SCALAR_INDEX" else _FLOAT,
            count=len(array), type="SCALAR" if kind.startswith("SCALAR") else kind)
        if bounds:
            accessor.min = [float(v) for v in flat.min(axis=0)]
            accessor.max = [float(v) for v in flat.max(axis=0)]
        self.gltf.accessors.append(accessor)
        return len(self.gltf.accessors) - 1


def _lift(points: np.ndarray) -> np.ndarray:
    points = np.asarray(points, dtype=np.float64).reshape(-1, np.shape(points)[-1])
    if points.shape[1] == 2:
        return np.column_stack([points, np.zeros(len(points))])
    return points


def _object_mesh(scene: Any, buffer: _Buffer, origin: np.ndarray) -> Any:
    """The moving object's primitive, in its own frame (origin at 0)."""
    lib = buffer.lib
    (kind, index), = scene.animation.object.items()
    if kind == "curve":
        points = _lift(scene.curves[index].to_curve().sample(_PER_SEGMENT)) - origin
        position = buffer.add(points, "VEC3", _ARRAY_BUFFER, bounds=True)
        return lib.Primitive(attributes=lib.Attributes(POSITION=position), mode=_LINE_STRIP)
    from viewer.export.mesh import default_tolerance, surface_mesh

    # The tessellation of `splineview export -o .glb` (splines.surface_mesh, within the
    # scene's default chordal tolerance), about the object's origin.
    spec = scene.surfaces[index]
    group = spec.to_surfaces(scene)
    mesh = surface_mesh(group[0] if spec.patches is None else group, default_tolerance(scene))
    vertices, normals, triangles = [mesh.vertices - origin], [mesh.normals], [mesh.faces]
    position = buffer.add(np.concatenate(vertices), "VEC3", _ARRAY_BUFFER, bounds=True)
    normal = buffer.add(np.concatenate(normals), "VEC3", _ARRAY_BUFFER)
    indices = buffer.add(np.concatenate(triangles).reshape(-1), "SCALAR_INDEX",
                         _ELEMENT_ARRAY_BUFFER)
    return lib.Primitive(attributes=lib.Attributes(POSITION=position, NORMAL=normal),
                         indices=indices, mode=_TRIANGLES)


def _with_joint_times(motion: Any, times: np.ndarray) -> np.ndarray:
    """``times`` and the seconds at which the object passes each joint of its path (by
    bisection on the monotone time → parameter map), merged; near-duplicates dropped."""
    joints = np.arange(1, motion.path.segments, dtype=np.float64)
    low = np.full(len(joints), motion.start)
    high = np.full(len(joints), motion.end)
    for _ in range(64):
        middle = (low + high) / 2
        before = motion.parameter(middle)[0] < joints
        low, high = np.where(before, middle, low), np.where(before, high, middle)
    merged = np.sort(np.concatenate([times, high]))
    keep = np.concatenate([[True], np.diff(merged) > 1e-6 * motion.duration])
    keep[-1] = True
    merged = merged[keep]
    if len(merged) > 1 and merged[-1] - merged[-2] <= 1e-6 * motion.duration:
        merged = np.delete(merged, -2)
    return merged


def write_gltf(scene: Any, path: str | os.PathLike[str]) -> str:
    """Write the scene's animation as binary glTF 2.0 (see the module docstring).

    Returns
    -------
    str
        A one-line summary: keys, rotation samples and rate.
    """
    lib = _pygltflib()
    target = os.fspath(path)
    animation = scene.animation
    motion = scene_motion(scene)
    table = animation_table(scene)
    gltf = lib.GLTF2(asset=lib.Asset(version="2.0", generator="splineview"))
    buffer = _Buffer(gltf, lib)
    offset = -motion.start if motion.start < 0 else 0.0
    extras: dict[str, Any] = {"rotation_rate": float(animation.rate),
                              "orientation": animation.orientation}
    key_times, triples, extras["translation"] = _translation_keys(motion, table, animation)
    if offset:
        extras["time_offset"] = offset
    gltf.meshes = _meshes(scene, motion, buffer, lib)
    object_node = lib.Node(name="object", translation=[float(v) for v in table.positions[0]],
                           rotation=[float(v) for v in table.quaternions[0]],
                           mesh=0 if animation.object is not None else None)
    gltf.nodes = [object_node, lib.Node(name="path", mesh=len(gltf.meshes) - 1)]
    gltf.scenes = [lib.Scene(nodes=[0, 1])]
    gltf.scene = 0
    gltf.animations = [_animation(buffer, lib, key_times + offset, triples,
                                  table.times + offset, table.quaternions)]
    gltf.asset.extras = extras
    while len(buffer.data) % 4:
        buffer.data.append(0)
    gltf.buffers = [lib.Buffer(byteLength=len(buffer.data))]
    gltf.set_binary_blob(bytes(buffer.data))
    _atomic_write(target, b"".join(gltf.save_to_bytes()))
    return (f"{len(key_times)} translation keys, {len(table.times)} rotation samples at "
            f"{animation.rate:g} per second")


def _translation_keys(motion: Any, table: Any, animation: Any
                      ) -> tuple[np.ndarray, np.ndarray, str]:
    """The CUBICSPLINE translation keys: their times, their (in-tangent, value,
    out-tangent) triples as rows, and how they were made (for the asset's extras)."""
    if motion.keys is not None:
        keys = motion.keys
        triples = np.stack([_lift(keys.in_tangents), _lift(keys.values),
                            _lift(keys.out_tangents)], axis=1).reshape(-1, 3)
        return keys.times, triples, "exact: the path's key times and Hermite tangents"
    key_times = _with_joint_times(motion, table.times)
    # NB: one-sided velocities, so a corner in time (a KB continuity ≠ 0, a per-key
    # ease) stays a corner: glTF keeps a key's in- and out-tangents apart.
    step = 1e-9 * motion.duration
    arriving = _lift(motion.velocity(np.maximum(key_times - step, motion.start)))
    leaving = _lift(motion.velocity(np.minimum(key_times + step, motion.end)))
    triples = np.stack([arriving, _lift(motion.position(key_times)), leaving],
                       axis=1).reshape(-1, 3)
    return key_times, triples, (f"sampled at {animation.rate:g} per second and at every "
                                "key, with exact velocities (eased or constant-speed timing)")


def _meshes(scene: Any, motion: Any, buffer: _Buffer, lib: Any) -> list[Any]:
    """The object's mesh (when the scene names one) and the path as a line strip, last."""
    meshes = []
    if scene.animation.object is not None:
        origin = object_origin(scene)
        meshes.append(lib.Mesh(name="object", primitives=[_object_mesh(scene, buffer, origin)]))
    path_points = _lift(motion.path.sample(_PER_SEGMENT))
    path_accessor = buffer.add(path_points, "VEC3", _ARRAY_BUFFER, bounds=True)
    meshes.append(lib.Mesh(name="path", primitives=[
        lib.Primitive(attributes=lib.Attributes(POSITION=path_accessor), mode=_LINE_STRIP)]))
    return meshes


def _animation(buffer: _Buffer, lib: Any, key_times: np.ndarray, triples: np.ndarray,
               rotation_times: np.ndarray, quaternions: np.ndarray) -> Any:
    """Node 0's animation: translation by CUBICSPLINE keys, rotation by LINEAR samples."""
    key_input = buffer.add(key_times, "SCALAR", bounds=True)
    key_output = buffer.add(triples, "VEC3")
    rotation_input = buffer.add(rotation_times, "SCALAR", bounds=True)
    rotation_output = buffer.add(quaternions, "VEC4")
    return lib.Animation(
        name="path",
        samplers=[lib.AnimationSampler(input=key_input, output=key_output,
                                       interpolation="CUBICSPLINE"),
                  lib.AnimationSampler(input=rotation_input, output=rotation_output,
                                       interpolation="LINEAR")],
        channels=[lib.AnimationChannel(sampler=0, target=lib.AnimationChannelTarget(
                      node=0, path="translation")),
                  lib.AnimationChannel(sampler=1, target=lib.AnimationChannelTarget(
                      node=0, path="rotation"))],
    )
