"""Bounded work: every limit refuses in one line that names it and how to raise it, exit 2,
before the work (well within a second), and the environment variable raises it."""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from viewer.app.cli import main
from viewer.export.animate import animate
from viewer.export.svg import scene_to_svg
from viewer.scene import CurveSpec, Scene
from viewer.scene import model as scene_module
from viewer.scene.model import LIMITS, LimitError, check_limit, limit

ROOT = Path(__file__).resolve().parent.parent
DATA = Path(__file__).parent / "data"


def _refusal(capsys: pytest.CaptureFixture[str], argv: list[str]) -> str:
    start = time.perf_counter()
    assert main(argv) == 2
    assert time.perf_counter() - start < 1.0
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("splineview: error: "), err
    return err.strip()


def test_every_limit_has_a_constant_and_a_variable() -> None:
    for name, spec in LIMITS.items():
        assert isinstance(getattr(scene_module, spec.constant), int), name
        assert spec.variable.startswith("SPLINEVIEW_MAX_"), name
        assert limit(name) == getattr(scene_module, spec.constant)
    documented = (ROOT / "docs" / "limits.md").read_text()
    for spec in LIMITS.values():
        assert spec.variable in documented, spec.variable


def test_environment_variable_raises_and_lowers(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("SPLINEVIEW_MAX_FRAMES", "20_000")
    assert limit("frames") == 20_000
    monkeypatch.setenv("SPLINEVIEW_MAX_FRAMES", "1e5")
    assert limit("frames") == 100_000
    for bad in ("0", "-3", "2.5", "many", "nan", "inf"):
        monkeypatch.setenv("SPLINEVIEW_MAX_FRAMES", bad)
        with pytest.raises(ValueError, match="SPLINEVIEW_MAX_FRAMES: expected a positive whole"):
            limit("frames")


def test_check_limit_message() -> None:
    with pytest.raises(LimitError) as caught:
        check_limit("svg_bytes", 10**10, "out.svg")
    assert str(caught.value) == f"out.svg: {10**10} bytes is more than the limit of {2**28}"
    assert caught.value.hint == "raise the limit with SPLINEVIEW_MAX_SVG_BYTES=N"
    check_limit("svg_bytes", 2**28, "out.svg")  # at the limit is allowed


def test_animation_frames(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    err = _refusal(capsys, ["animate", str(DATA / "hermite.json"), "-o",
                            str(tmp_path / "f.gif"), "--frames", "100000000"])
    assert err == ("splineview: error: --frames 100000000: 100000000 frames is more than the "
                   "limit of 10000; raise the limit with SPLINEVIEW_MAX_FRAMES=N")
    assert not (tmp_path / "f.gif").exists()


def test_animation_memory(tmp_path: Path) -> None:
    scene = Scene.load(DATA / "hermite.json")
    with pytest.raises(LimitError, match=r"^5000 frames of 4000x4000: 80000000000 pixels is "
                                         r"more than the limit of 1000000000$"):
        animate(scene, tmp_path / "f.gif", frames=5000, size=(4000, 4000), progress=None)


def test_picture_size(capsys: pytest.CaptureFixture[str], tmp_path: Path,
                      monkeypatch: pytest.MonkeyPatch) -> None:
    err = _refusal(capsys, ["render", "--size", "16000x16000", "-o", str(tmp_path / "x.png")])
    assert "256000000 pixels is more than the limit of 100000000" in err
    assert err.endswith("raise the limit with SPLINEVIEW_MAX_IMAGE_PIXELS=N")
    err = _refusal(capsys, ["compare", str(DATA / "hermite.json"), "--panel-size", "9000x9000",
                            "-o", str(tmp_path / "c.png")])
    assert "7 panels of 36000x18000" in err or "panels of" in err
    monkeypatch.setenv("SPLINEVIEW_MAX_IMAGE_PIXELS", "100")
    err = _refusal(capsys, ["basis", "bezier", "-o", str(tmp_path / "b.png")])
    assert "--size 800x500: 400000 pixels is more than the limit of 100" in err
    assert not list(tmp_path.iterdir())


def test_export_size_is_estimated_before_writing(capsys: pytest.CaptureFixture[str],
                                                 tmp_path: Path) -> None:
    keys = np.cumsum(np.random.default_rng(1).standard_normal((2_000_001, 2)), axis=0)
    path = tmp_path / "keys.npy"
    np.save(path, keys)
    out = tmp_path / "big.svg"
    # NB: the markers and graph asked for: automatic ones leave these dense keys without
    # (48 bytes a key, within the limit).
    err = _refusal(capsys, ["export", str(path), "--kind", "b-spline", "--overlay",
                            "points,graph", "-o", str(out)])
    assert "SVG export of 2000001 keys (estimated): 300000150 bytes is more than the limit" in err
    assert err.endswith("raise the limit with SPLINEVIEW_MAX_SVG_BYTES=N")
    assert not out.exists()


def test_export_estimate_is_near_the_real_size(monkeypatch: pytest.MonkeyPatch) -> None:
    keys = np.cumsum(np.random.default_rng(2).standard_normal((3001, 2)), axis=0) * 100
    for kind in ("natural", "bezier", "b-spline"):
        scene = Scene.from_points(keys, kind=kind)
        real = len(scene_to_svg(scene))
        monkeypatch.setenv("SPLINEVIEW_MAX_SVG_BYTES", "1")
        with pytest.raises(LimitError) as caught:
            scene_to_svg(scene)
        monkeypatch.delenv("SPLINEVIEW_MAX_SVG_BYTES")
        estimate = int(str(caught.value).split(": ")[1].split()[0])
        assert real / 2 < estimate < 3 * real, (kind, real, estimate)


def test_points_per_curve(capsys: pytest.CaptureFixture[str], tmp_path: Path,
                          monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("SPLINEVIEW_MAX_POINTS", "3")
    path = tmp_path / "keys.csv"
    path.write_text("0,0\n1,1\n2,0\n3,1\n4,0\n")
    err = _refusal(capsys, ["check", str(path)])
    assert err == ("splineview: error: " + str(path) + ": more than 3 points is more than the "
                   "limit of 3; raise the limit with SPLINEVIEW_MAX_POINTS=N")
    path = tmp_path / "keys.npy"
    np.save(path, np.zeros((5, 2)))
    err = _refusal(capsys, ["check", str(path)])
    assert f"{path}: 5 points is more than the limit of 3" in err


def test_bytes_read(capsys: pytest.CaptureFixture[str], tmp_path: Path,
                    monkeypatch: pytest.MonkeyPatch) -> None:
    big = tmp_path / "big.json"
    with open(big, "wb") as file:
        file.truncate(10**12)  # sparse: a terabyte that nothing reads
    err = _refusal(capsys, ["check", str(big)])
    assert err == (f"splineview: error: {big}: file of {10**12} bytes is over the limit of "
                   f"{2**28}; raise the limit with SPLINEVIEW_MAX_FILE_BYTES=N")
    csv = tmp_path / "big.csv"
    with open(csv, "wb") as file:
        file.truncate(10**12)
    assert "file of 1000000000000 bytes is over the limit" in _refusal(capsys, ["check", str(csv)])


def test_dev_zero_is_refused_in_a_second() -> None:
    start = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "viewer", "render", "/dev/zero", "-o",
                           "/nonexistent/x.png"], cwd=ROOT, capture_output=True, text=True,
                          timeout=30, check=False)
    assert done.returncode == 2
    assert done.stderr.count("\n") == 1 and "NUL byte" in done.stderr
    assert time.perf_counter() - start < 5.0  # the interpreter's start-up included


def test_check_summarizes_long_curves() -> None:
    import io

    from viewer.export.check import check

    keys = np.cumsum(np.random.default_rng(3).standard_normal((3000, 2)), axis=0)
    scene = Scene(curves=[CurveSpec("cardinal", keys, tension=0.5, min_continuity="C2",
                                    name="long"),
                          CurveSpec("natural", keys[:5])])
    out = io.StringIO()
    assert check(scene, out) == 1
    lines = out.getvalue().splitlines()
    assert len(lines) == 7, lines  # table of the short curve (1 + 3), summary, verdicts
    assert lines[0].split()[:2] == ["curve", "name"]
    assert lines[4] == "curves[0] (long) cardinal: 2998 joints: C1 2998; G1 2998"
    assert lines[5] == ("curves[0] (long): C2 required, below at joint 1 (C1/G1), 2 (C1/G1), "
                        "3 (C1/G1), 4 (C1/G1), 5 (C1/G1) and 2993 more (2998 joints)")
    assert lines[-1] == "1 curve(s) below their minimum continuity"


def _limits_table() -> dict[str, str]:
    """docs/limits.md's table of limits: environment variable -> its default column."""
    rows = {}
    for line in (ROOT / "docs" / "limits.md").read_text().splitlines():
        cells = [cell.strip() for cell in line.strip().strip("|").split("|")]
        if len(cells) == 4 and cells[2].startswith("`SPLINEVIEW_MAX_"):
            rows[cells[2].strip("`")] = cells[1]
    return rows


def test_documented_defaults_are_the_constants_in_the_code() -> None:
    # Issue 17: the doc's numbers were only checked for the variables' names, so a
    # default changed in the code (or the doc) went unnoticed.
    import re

    from viewer.export import check, svg
    from viewer.scene import schema

    table = _limits_table()
    assert sorted(table) == sorted(spec.variable for spec in LIMITS.values())
    for spec in LIMITS.values():
        value = getattr(scene_module, spec.constant)
        default = table[spec.variable]
        number = re.match(r"(\d+)(?: \((\d+) (KiB|MiB|GiB)\))?$", default)
        assert number, f"{spec.variable}: unreadable default {default!r}"
        assert int(number.group(1)) == value, spec.variable
        if number.group(2):   # "268435456 (256 MiB)": both figures agree
            power = {"KiB": 10, "MiB": 20, "GiB": 30}[number.group(3)]
            assert int(number.group(2)) << power == value, spec.variable
    text = (ROOT / "docs" / "limits.md").read_text()
    side = re.search(r"sides are at most (\d+)", text)
    assert side and int(side.group(1)) == schema.MAX_IMAGE_SIDE
    joints = re.search(r"for curves of up to (\d+) joints", text)
    assert joints and int(joints.group(1)) == check.SUMMARY_JOINTS
    first = re.search(r"names its first (\d+) failing joints", text)
    assert first and int(first.group(1)) == check.FIRST_BELOW
    estimate = re.search(r"path ≈ (\d+) bytes a key, control points ≈ (\d+), control graph ≈ "
                         r"(\d+), tangents or curvature combs ≈ (\d+)", text)
    assert estimate, "the SVG estimate's figures"
    assert [int(v) for v in estimate.groups()] == list(svg.SVG_BYTES_PER_KEY.values())
