"""viewer.scene: exact round trips, defaults, migration, the demo, and atomic saving."""

from __future__ import annotations

import errno
import inspect
import json
import os
import stat
import subprocess
import sys
import tempfile
from dataclasses import fields
from pathlib import Path

import numpy as np
import pytest

import splines as sp
from viewer.camera import frame_bounds
from viewer.scene import (
    KIND_FIELDS,
    KINDS,
    Animation,
    Camera,
    CurveSpec,
    Overlays,
    Scene,
    SceneError,
    SurfaceSpec,
    parse_color,
)
from viewer.scene import model as scene_module

DATA = Path(__file__).parent / "data"
REPO = Path(__file__).parent.parent


def _awkward_floats(generator: np.random.Generator, shape: tuple[int, ...]) -> np.ndarray:
    """float64 values that a lossy encoding would change: random mantissas over many
    magnitudes, subnormals, -0.0 and values with 17 significant digits."""
    values = generator.standard_normal(shape) * 10.0 ** generator.integers(-12, 12, shape)
    flat = values.reshape(-1)
    flat[: min(4, flat.size)] = [5e-324, -0.0, 0.1 + 0.2, 1 / 3][: min(4, flat.size)]
    return values


def _every_field_scene() -> Scene:
    generator = np.random.default_rng(7)

    def keys(count: int, dim: int = 2) -> np.ndarray:
        return np.cumsum(1.0 + np.abs(_awkward_floats(generator, (count, dim))), axis=0)

    per_key = 0.3 * generator.standard_normal((3, 6))
    per_key[:, 0] = [0.1 + 0.2, -0.0, 1 / 3]
    return Scene(
        size=(1234, 567),
        background="#10203040",
        camera=Camera(
            mode="3d",
            bounds=(-1.5, -2.25, 3.125, 4.0),
            eye=(4.000000000000001, 3.0, 5.0),
            target=(0.1, 0.2, 0.30000000000000004),
            up=(0.0, 0.0, 1.0),
            fov=33.3,
            aspect="fill",
        ),
        overlays=Overlays(
            control_points=False,
            control_graph=False,
            convex_hull=True,
            tangents=True,
            curvature_comb=True,
            continuity_markers=True,
            legend=True,
            grid=False,
            axes=True,
            halo=False,
            depth_fade=True,
            tubes=True,
        ),
        curves=[
            CurveSpec(
                "kochanek-bartels",
                keys(6),
                ends="clamped",
                start_tangent=_awkward_floats(generator, (2,)),
                end_tangent=_awkward_floats(generator, (2,)),
                tension=per_key[0],
                bias=per_key[1],
                continuity=per_key[2],
                color="#abcdef",
                width=0.7071067811865476,
                name="tcb é ✓",
                min_continuity="G1",
            ),
            CurveSpec("kochanek-bartels", keys(4, 3), tension=0.25, bias=-0.125, continuity=1e-17),
            CurveSpec(
                "hermite",
                keys(5),
                tangents_in=_awkward_floats(generator, (5, 2)),
                tangents_out=_awkward_floats(generator, (5, 2)),
                closed=True,
            ),
            CurveSpec("hermite", keys(3, 3), tangents=_awkward_floats(generator, (3, 3))),
            CurveSpec("catmull-rom", keys(5), alpha=0.5, closed=True, color="navy",
                      times=np.cumsum([0.1 + 0.2, 1 / 3, 1.0, 2.5, 1e-3, 7.0]),
                      ease_to=0.25, ease_from=[0.0, 0.5, 1 / 3, 0.0, 1.0, 0.1]),
            CurveSpec("cardinal", keys(4), tension=-0.3, min_continuity="C1"),
            CurveSpec("natural", keys(4, 3), width=12.0),
            CurveSpec("bezier", keys(6), closed=True, color="transparent"),
            CurveSpec("b-spline", keys(5), ends="open"),
        ],
        animation=Animation(curve=4, duration=2.5, shape="triangle", size=9.75,
                            object={"curve": 6}, origin=(1 / 3, 0.1 + 0.2, -0.0),
                            orientation="up", up=(0.0, 0.0, 1.0), max_bank=30.5, gravity=1.5,
                            speed="keys", easing="ease-in", camera_path=1, rate=24.0),
        surfaces=[
            SurfaceSpec(("b-spline", "cardinal"), _awkward_floats(generator, (4, 5, 3)),
                        closed=(True, False), tension=0.25, color="#102030", name="net ✓",
                        shading="mean", min_continuity="G1"),
            SurfaceSpec(patches=_awkward_floats(generator, (2, 4, 4, 3)),
                        weights=1.0 + np.abs(_awkward_floats(generator, (2, 4, 4)))),
        ],
    )


def _bits(value: object) -> object:
    """A value's exact bit pattern (so -0.0 != 0.0 and every ulp counts)."""
    if isinstance(value, np.ndarray):
        return (value.shape, value.dtype.str, value.tobytes())
    if isinstance(value, float):
        return np.float64(value).tobytes()
    if isinstance(value, tuple):
        return tuple(_bits(v) for v in value)
    return value


def _assert_bit_identical(a: Scene, b: Scene) -> None:
    assert a == b
    for part in ("camera", "overlays", "animation"):
        for f in fields(getattr(a, part)):
            assert _bits(getattr(getattr(a, part), f.name)) == _bits(
                getattr(getattr(b, part), f.name)
            ), f"{part}.{f.name}"
    for index, (left, right) in enumerate(zip(a.curves, b.curves, strict=True)):
        for f in fields(CurveSpec):
            assert _bits(getattr(left, f.name)) == _bits(getattr(right, f.name)), (
                f"curves[{index}].{f.name}"
            )


def test_round_trip_every_field_exactly() -> None:
    scene = _every_field_scene()
    _assert_bit_identical(Scene.from_dict(scene.to_dict()), scene)
    _assert_bit_identical(Scene.loads(scene.dumps()), scene)
    # dumps is plain JSON and says the same as to_dict
    assert json.loads(scene.dumps()) == json.loads(json.dumps(scene.to_dict()))


def test_round_trip_scene_covers_every_field() -> None:
    """Each field differs from its default somewhere, so the round trip tests it."""
    scene = _every_field_scene()
    for part, cls in (("camera", Camera), ("overlays", Overlays), ("animation", Animation)):
        for f in fields(cls):
            assert getattr(getattr(scene, part), f.name) != getattr(cls(), f.name), f.name
    for f in fields(Scene):
        if f.name != "curves":
            assert getattr(scene, f.name) != getattr(Scene(), f.name), f.name
    default = CurveSpec("natural", [[0, 0]])
    for f in fields(CurveSpec)[2:]:
        assert any(
            not scene_module._equal(getattr(c, f.name), getattr(default, f.name))
            for c in scene.curves
        ), f.name
    assert {c.kind for c in scene.curves} == set(KINDS)


def test_2d_camera_keeps_non_default_3d_fields() -> None:
    scene = Scene(camera=Camera(mode="2d", bounds=(1.0, 2.0, 3.0, 4.0), fov=60.0))
    written = scene.to_dict()["camera"]
    assert written == {"mode": "2d", "bounds": [1.0, 2.0, 3.0, 4.0], "fov": 60.0}
    assert Scene.from_dict(scene.to_dict()) == scene


def test_minimal_file_gets_documented_defaults() -> None:
    text = '{"version": 1, "curves": [{"kind": "natural", "points": [[0, 0], [1, 1]]}]}'
    scene = Scene.loads(text)
    assert scene.size == (800, 600) and scene.background == "#ffffff"
    # No camera in the file: the keys framed (issue 17; the default 800 x 600 pixel
    # bounds drew them as a dot in a corner).
    assert scene.camera == Camera(mode="2d", bounds=frame_bounds([[0, 0], [1, 1]], (800, 600)))
    # Automatic control points and graph: shown while the keys are sparse (issue 17).
    assert scene.overlays == Overlays(control_points=None, control_graph=None)
    assert not scene.overlays.convex_hull and not scene.overlays.tangents
    assert scene.animation == Animation(curve=0, duration=4.0, shape="arrow", size=16.0)
    curve = scene.curves[0]
    assert (curve.closed, curve.ends, curve.color, curve.width, curve.name) == (
        False,
        "natural",
        "#1f77b4",
        3.0,
        "",
    )
    assert curve.points.dtype == np.float64 and curve.points.shape == (2, 2)
    assert curve.min_continuity is None and curve.tangents is None


def test_utf8_byte_order_mark_and_bytes_are_accepted() -> None:
    text = '{"version": 1, "curves": []}'
    expected = Scene.loads(text)
    assert Scene.loads(b"\xef\xbb\xbf" + text.encode()) == expected
    assert Scene.loads("\ufeff" + text) == expected
    assert Scene.loads(text.encode()) == expected


def test_null_means_absent_for_optional_fields() -> None:
    curve = {"kind": "natural", "points": [[0, 0], [1, 1]], "start_tangent": None}
    curve.update(end_tangent=None, min_continuity=None)
    scene = Scene.from_dict({"version": 1, "curves": [curve]})
    assert scene.curves[0] == CurveSpec("natural", [[0, 0], [1, 1]])


def test_version_0_files_are_upgraded() -> None:
    scene = Scene.load(DATA / "legacy_v0.json")
    assert scene == Scene(
        size=(640, 480),
        background="#ffffff",
        camera=Camera(mode="2d", bounds=(0.0, 0.0, 640.0, 480.0)),
        overlays=Overlays(control_points=True, control_graph=False, convex_hull=True),
        curves=[
            CurveSpec(
                "catmull-rom",
                [[40, 40], [200, 400], [440, 80], [600, 440]],
                color="#2ca02c",
                width=2.5,
            ),
            CurveSpec(
                "kochanek-bartels",
                [[40, 240], [320, 300], [600, 240]],
                tension=0.5,
                color="navy",
                width=1.0,
                name="old tcb",
            ),
        ],
    )
    assert json.loads(scene.dumps())["version"] == 1  # saving writes the current version


def test_dumps_layout() -> None:
    text = Scene.demo().dumps()
    lines = text.splitlines()
    assert lines[:3] == ["{", '  "version": 1,', '  "size": [1200, 800],']
    assert text.endswith("}\n")
    assert "        [40.0, 470.0]," in lines  # one point a line
    assert '    "bounds": [0.0, 0.0, 1200.0, 800.0]' in lines


def test_sample_scene_files_load() -> None:
    names = sorted(path.name for path in DATA.glob("*.json"))
    assert len(names) >= 6
    for name in names:
        scene = Scene.load(DATA / name)
        assert scene.curves, name
        for spec in scene.curves:
            spec.to_curve()
    assert Scene.load(DATA / "demo.json") == Scene.demo()
    assert Scene.load(DATA / "path_3d.json").camera.mode == "3d"


def test_kind_fields_match_the_constructors() -> None:
    assert KINDS == tuple(sp.KINDS)
    for kind, names in KIND_FIELDS.items():
        parameters = set(inspect.signature(sp.KINDS[kind].__init__).parameters) - {"self"}
        assert set(names) <= parameters, kind
        # Whatever the file cannot set, the constructor must not need: only the "ends"
        # of kinds that accept nothing but the default are left out.
        assert parameters - set(names) - {"points"} <= {"ends"}, kind


def test_to_curve_builds_the_same_curve_as_splines() -> None:
    points = np.array([[0.0, 0.0], [1.0, 2.0], [3.0, 2.5], [4.0, 0.0], [6.0, 1.0]])
    tension = np.array([0.0, 0.3, -0.2, 0.5, 0.0])
    spec = CurveSpec("kochanek-bartels", points, tension=tension, bias=0.2, continuity=-0.4)
    direct = sp.KochanekBartelsSpline(points, tension=tension, bias=0.2, continuity=-0.4)
    t = np.linspace(0.0, direct.segments, 41)
    np.testing.assert_array_equal(spec.to_curve().evaluate(t), direct.evaluate(t))
    spec = CurveSpec("b-spline", points, ends="open")
    assert spec.to_curve().segments == sp.BSpline(points, ends="open").segments == 2


def test_curve_errors_from_splines_get_the_json_path() -> None:
    data = {"version": 1, "curves": [{"kind": "natural", "points": [[0, 0], [1, 1]]}]}
    data["curves"].append({"kind": "bezier", "points": [[0, 0], [1, 1], [2, 0], [3, 1], [4, 0]]})
    with pytest.raises(SceneError) as caught:
        Scene.from_dict(data, "x.json")
    assert caught.value.place == "curves[1].points"
    assert "3k+1" in caught.value.problem


def test_demo_scene() -> None:
    demo = Scene.demo()
    assert [c.kind for c in demo.curves] == [
        "natural",
        "catmull-rom",
        "cardinal",
        "kochanek-bartels",
        "bezier",
        "b-spline",
    ]
    assert demo.curves[2].tension == 0.5 and demo.curves[3].continuity != 0
    assert len({c.color for c in demo.curves}) == len(demo.curves)
    assert demo.overlays.control_points and demo.overlays.control_graph
    first = demo.curves[0].points
    x0, y0, x1, y1 = demo.camera.bounds
    for index, spec in enumerate(demo.curves):
        # the same keys, moved into cell (column, row) of a 3 x 2 grid of 400-unit cells
        offset = spec.points - first
        assert np.ptp(offset, axis=0).max() == 0
        column, row = index % 3, index // 3
        samples = spec.to_curve().sample(per_segment=64)
        cell_x, cell_y = 400 * column, 400 * (1 - row)
        assert np.all((samples[:, 0] > cell_x + 10) & (samples[:, 0] < cell_x + 390)), spec.kind
        assert np.all((samples[:, 1] > cell_y + 10) & (samples[:, 1] < cell_y + 390)), spec.kind
        assert x0 <= samples.min() and samples[:, 0].max() <= x1 and samples[:, 1].max() <= y1
    assert demo.size[0] / demo.size[1] == (x1 - x0) / (y1 - y0)
    assert Scene.loads(demo.dumps()) == demo


def test_from_points_frames_the_keys() -> None:
    points = np.array([[10.0, 5.0], [30.0, 45.0], [70.0, 20.0]])
    scene = Scene.from_points(points, kind="natural", size=(400, 200), closed=True)
    x0, y0, x1, y1 = scene.camera.bounds
    assert x0 < 10 and x1 > 70 and y0 < 5 and y1 > 45
    assert (x1 - x0) / (y1 - y0) == pytest.approx(2.0)
    assert scene.curves[0].closed and scene.size == (400, 200)
    scene_3d = Scene.from_points([[0, 0, 0], [1, 1, 1], [2, 0, 2]])
    assert scene_3d.camera.mode == "3d"
    np.testing.assert_allclose(scene_3d.camera.target, [1.0, 0.5, 1.0])
    with pytest.raises(SceneError, match=r"^<points>: curves\[0\]\.kind: unknown kind"):
        Scene.from_points(points, kind="spline")


def test_parse_color() -> None:
    assert parse_color("#ff8000") == (1.0, 128 / 255, 0.0, 1.0)
    assert parse_color("#FF800040") == (1.0, 128 / 255, 0.0, 64 / 255)
    assert parse_color("Navy") == (0.0, 0.0, 128 / 255, 1.0)
    assert parse_color("transparent")[3] == 0.0
    for bad in ("#fff", "#ff80001", "ff8000", "#gg8000", "", "bleu"):
        with pytest.raises(ValueError):
            parse_color(bad)


def test_invalid_python_scene_is_not_saved(tmp_path: Path) -> None:
    target = tmp_path / "scene.json"
    Scene.demo().save(target)
    before = target.read_bytes()
    broken = Scene(curves=[CurveSpec("natural", [[0, 0], [1, np.nan]])])
    with pytest.raises(SceneError, match=r"^<scene>: curves\[0\]\.points\[1\]\[1\]: "):
        broken.save(target)
    assert target.read_bytes() == before


# ----------------------------------------------------------------------------- saving


def _leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.endswith(".tmp"))


def test_save_writes_a_loadable_file_with_default_permissions(tmp_path: Path) -> None:
    target = tmp_path / "scene.json"
    Scene.demo().save(target)
    assert Scene.load(target) == Scene.demo()
    umask = os.umask(0o022)
    os.umask(umask)
    assert stat.S_IMODE(target.stat().st_mode) == 0o666 & ~umask
    assert _leftovers(tmp_path) == []


def test_save_keeps_permissions_and_follows_symlinks(tmp_path: Path) -> None:
    target = tmp_path / "scene.json"
    target.write_text("old")
    target.chmod(0o640)
    link = tmp_path / "link.json"
    link.symlink_to(target)
    Scene.demo().save(link)
    assert link.is_symlink() and Scene.load(target) == Scene.demo()
    assert stat.S_IMODE(target.stat().st_mode) == 0o640
    assert _leftovers(tmp_path) == []


@pytest.mark.parametrize(
    ("function", "code"),
    [("write", errno.ENOSPC), ("fsync", errno.EIO), ("replace", errno.EXDEV)],
)
def test_failed_save_leaves_the_previous_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, function: str, code: int
) -> None:
    target = tmp_path / "scene.json"
    Scene(curves=[CurveSpec("natural", [[0, 0], [1, 1]])]).save(target)
    target.chmod(0o600)
    before = target.read_bytes()
    real = getattr(os, function)
    calls = []

    def failing(*args: object) -> object:
        calls.append(args)
        if function == "write" and len(calls) == 1:
            return real(args[0], bytes(args[1])[:100])  # a short write first, then disk full
        raise OSError(code, os.strerror(code))

    monkeypatch.setattr(os, function, failing)
    with pytest.raises(OSError) as caught:
        Scene.demo().save(target)
    monkeypatch.undo()
    assert caught.value.errno == code and caught.value.filename == str(target)
    assert "cannot save scene" in str(caught.value)
    assert target.read_bytes() == before
    assert stat.S_IMODE(target.stat().st_mode) == 0o600
    assert _leftovers(tmp_path) == []


_SAVE_SCRIPT = """
import resource, signal, sys
from viewer.scene import Scene
signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # so a write past the limit fails with EFBIG
resource.setrlimit(resource.RLIMIT_FSIZE, (int(sys.argv[2]), resource.RLIM_INFINITY))
try:
    Scene.demo().save(sys.argv[1])
except OSError as error:
    print(error.errno)
"""


def test_save_past_the_file_size_limit_leaves_the_previous_file(tmp_path: Path) -> None:
    """A real kernel write failure: RLIMIT_FSIZE makes write() fail with EFBIG, as a
    full disk makes it fail with ENOSPC, part-way through the file."""
    target = tmp_path / "scene.json"
    Scene(curves=[CurveSpec("natural", [[0, 0], [1, 1]])]).save(target)
    before = target.read_bytes()
    assert len(Scene.demo().dumps()) > 1024
    result = subprocess.run(
        [sys.executable, "-c", _SAVE_SCRIPT, str(target), "1024"],
        capture_output=True,
        text=True,
        cwd=REPO,
        check=True,
        timeout=60,
    )
    assert result.stdout.strip() == str(errno.EFBIG)
    assert target.read_bytes() == before
    assert _leftovers(tmp_path) == []


_READ_ONLY_SCRIPT = """
import os, sys
from viewer.scene import Scene  # first: 'nobody' may not read the Python installation
if os.getuid() == 0:
    os.setgid(65534)
    os.setuid(65534)  # as 'nobody' the folder's permission bits apply
try:
    Scene.demo().save(sys.argv[1])
except OSError as error:
    print(error.errno)
"""


def test_save_into_a_read_only_folder_fails_cleanly() -> None:
    # NB: a world-readable folder outside pytest's private tmp_path, so that 'nobody'
    # (when the tests run as root) can reach it.
    folder = Path(tempfile.mkdtemp(prefix="splineview-ro-"))
    try:
        target = folder / "scene.json"
        Scene(curves=[CurveSpec("natural", [[0, 0], [1, 1]])]).save(target)
        target.chmod(0o644)
        before = target.read_bytes()
        folder.chmod(0o555)
        result = subprocess.run(
            [sys.executable, "-c", _READ_ONLY_SCRIPT, str(target)],
            capture_output=True,
            text=True,
            cwd=REPO,
            env={**os.environ, "PYTHONPATH": str(REPO)},
            check=True,
            timeout=60,
        )
        assert result.stdout.strip() == str(errno.EACCES), result.stderr
        assert target.read_bytes() == before
        assert _leftovers(folder) == []
    finally:
        folder.chmod(0o755)
        for path in folder.iterdir():
            path.unlink()
        folder.rmdir()
