"""The layout to live in (issue 18, part 5), checked on the source itself.

- No import circle, counting function-level imports: ``tests/test_architecture.py``
  (one circle finder, deterministic under every ``PYTHONHASHSEED``).
- ``import viewer.scene`` and ``import viewer.layers`` load no OpenGL (a fresh interpreter
  proves it), while ``viewer.render`` and the other public names still resolve.
- Kinds are described in ``splines/registry.py``: no other module compares a kind with a
  string literal (``kind == "bezier"``); they read the registry (``kind_info(k).handles``).
- No function body over 60 lines (its docstring not counted) and no class over 400 lines,
  except the ones named in :data:`LONG`, each with the reason it is still long.
- A new primitive reaches the SVG export as one entry of its table; every file reader and
  every place that reports a file's error keeps the limit's hint.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

from splines.registry import KIND_NAMES, REGISTRY

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("splines", "viewer")
MAX_FUNCTION_LINES = 60
MAX_CLASS_LINES = 400

#: Functions and classes over the limits today (lengths as measured on 2026-12-18), each
#: with why it is still long. Names only, no lengths: other branches grow some of them in
#: parallel. The test fails on a new one, and on a listed one that fits (take it off).
LONG: dict[str, str] = {
}


def _sources() -> dict[str, Path]:
    found = {}
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            parts = list(path.relative_to(ROOT).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            found[".".join(parts)] = path
    return found


@pytest.mark.parametrize("module", ["viewer.scene", "viewer.layers", "viewer.scene.opening",
                                    "viewer.export.svg"])
def test_importing_the_data_modules_loads_no_opengl(module: str) -> None:
    code = (f"import sys, {module}; "
            "gl = sorted(m for m in sys.modules if m.split('.')[0] in ('moderngl', 'glfw', "
            "'OpenGL', 'imgui') or m.startswith(('viewer.gl', 'viewer.app'))); print(gl)")
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                            text=True, check=True)
    assert result.stdout.strip() == "[]", result.stdout


def test_public_names_of_viewer_still_resolve_lazily() -> None:
    code = ("import sys, viewer; before = 'moderngl' in sys.modules; "
            "names = [viewer.render, viewer.Renderer, viewer.GLUnavailableError, viewer.animate, "
            "viewer.basis_plot, viewer.compare_image, viewer.scene_to_svg, viewer.write_svg]; "
            "from viewer import render; "
            "print(before, 'moderngl' in sys.modules, render is viewer.render, "
            "set(viewer.__all__) <= set(dir(viewer)))")
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                            text=True, check=True)
    assert result.stdout.split() == ["False", "True", "True", "True"]
    with pytest.raises(AttributeError, match="no attribute 'rendr'"):
        import viewer

        viewer.rendr  # noqa: B018


def kind_comparisons_in(source: str) -> list[str]:
    """``line: source`` of every comparison of a kind with a string literal in ``source``.
    ``"natural"`` is also an end condition: it counts only when compared with something
    named like a kind."""
    kinds = set(KIND_NAMES)
    ends = {end for info in REGISTRY.values() for end in info.ends}
    containers = ast.Tuple | ast.List | ast.Set
    found = []
    for node in ast.walk(ast.parse(source)):
        if not isinstance(node, ast.Compare):
            continue
        operands = [node.left, *node.comparators]
        literals = [value.value for operand in operands
                    for value in (operand.elts if isinstance(operand, containers) else [operand])
                    if isinstance(value, ast.Constant) and value.value in kinds]
        others = " ".join(ast.unparse(operand) for operand in operands
                          if not isinstance(operand, ast.Constant | containers))
        if any(name not in ends or "kind" in others for name in literals):
            found.append(f"{node.lineno}: {ast.unparse(node)}")
    return found


def test_no_kind_is_compared_with_a_string_outside_the_registry() -> None:
    found = [f"{path.relative_to(ROOT)}:{line}" for path in _sources().values()
             if path != ROOT / "splines" / "registry.py"
             for line in kind_comparisons_in(path.read_text())]
    assert not found, "read splines.registry instead:\n" + "\n".join(found)


def test_kind_comparison_finder_sees_them() -> None:
    source = ('a = spec.kind == "bezier"\nb = kind in ("natural", "x")\n'
              'c = ends == "natural"\nd = spec.kind == other\ne = "b-spline" != k\n')
    assert [line.split(":")[0] for line in kind_comparisons_in(source)] == ["1", "2", "5"]


def _long_definitions() -> dict[str, int]:
    found = {}
    for path in _sources().values():
        tree = ast.parse(path.read_text())
        where = str(path.relative_to(ROOT))

        def walk(node: ast.AST, prefix: str, where: str = where) -> None:
            for child in ast.iter_child_nodes(node):
                if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef):
                    body = child.body
                    if body and isinstance(body[0], ast.Expr) and isinstance(
                            getattr(body[0], "value", None), ast.Constant):
                        body = body[1:]  # the docstring
                    length = child.end_lineno - body[0].lineno + 1 if body else 0
                    if length > MAX_FUNCTION_LINES:
                        found[f"{where}::{prefix}{child.name}"] = length
                    walk(child, f"{prefix}{child.name}.")
                elif isinstance(child, ast.ClassDef):
                    length = child.end_lineno - child.lineno + 1
                    if length > MAX_CLASS_LINES:
                        found[f"{where}::{prefix}{child.name}"] = length
                    walk(child, f"{prefix}{child.name}.")
                else:
                    walk(child, prefix)

        walk(tree, "")
    return found


def test_no_function_over_60_lines_and_no_class_over_400() -> None:
    found = _long_definitions()
    new = {name: length for name, length in found.items() if name not in LONG}
    fits = sorted(set(LONG) - set(found))
    assert not new, f"split these (or say why in LONG): {new}"
    assert not fits, f"these fit now: take them off LONG: {fits}"


# -- primitives reach the SVG backend through one table ------------------------------------


def test_a_new_primitive_is_one_entry_in_the_svg_table() -> None:
    from dataclasses import dataclass

    import numpy as np

    from viewer.export.svg import SVG_DRAWERS, SvgTarget, svg_primitive
    from viewer.layers import Discs

    @dataclass
    class Cross:  # a primitive the exporter has never heard of
        at: tuple[float, float]

    target = SvgTarget(None, None, (100, 50))
    with pytest.raises(TypeError, match="unknown type Cross"):
        svg_primitive(Cross((1.0, 2.0)), target)
    SVG_DRAWERS[Cross] = lambda cross, where: f'<path d="M{cross.at[0]:g},{cross.at[1]:g}"/>'
    try:
        assert svg_primitive(Cross((1.0, 2.0)), target) == '<path d="M1,2"/>'
    finally:
        del SVG_DRAWERS[Cross]

    class BigDiscs(Discs):  # a subclass is drawn by its base's entry
        pass

    # window pixels (y up) → SVG pixels (y down): y = 50 − 20
    text = svg_primitive(BigDiscs(np.array([[10.0, 20.0]]), (0, 0, 0, 1), 4.0), target)
    assert '<circle cx="10.000" cy="30.000" r="2"/>' in text


# -- one way to read a file and word its errors --------------------------------------------


@pytest.mark.parametrize("name, argv", [
    ("scene.json", ["check"]),
    ("points.csv", ["check"]),
    ("drawing.svg", ["import"]),
    ("picture.png", ["trace"]),
])
def test_every_reader_keeps_the_limits_hint(name: str, argv: list[str], tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str],
                                            monkeypatch: pytest.MonkeyPatch) -> None:
    from viewer.app.cli import main

    path = tmp_path / name
    path.write_bytes(b"x" * 100)
    monkeypatch.setenv("SPLINEVIEW_MAX_FILE_BYTES", "10")
    command = [*argv, str(path)] + (["-o", str(tmp_path / "out.json")] if argv[0] != "check"
                                    else [])
    assert main(command) == 2
    err = capsys.readouterr().err
    assert err == (f"splineview: error: {path}: file of 100 bytes is over the limit of 10; "
                   "raise the limit with SPLINEVIEW_MAX_FILE_BYTES=N\n")


def test_the_window_and_its_open_word_errors_as_the_command_line(
        tmp_path: Path, capsys: pytest.CaptureFixture[str],
        monkeypatch: pytest.MonkeyPatch) -> None:
    from viewer.app.editor import Editor
    from viewer.app.window import main
    from viewer.scene import Scene

    path = tmp_path / "scene.json"
    path.write_bytes(b"x" * 100)
    monkeypatch.setenv("SPLINEVIEW_MAX_FILE_BYTES", "10")
    hint = "raise the limit with SPLINEVIEW_MAX_FILE_BYTES=N"
    assert main([str(path)]) == 2
    assert capsys.readouterr().err == (
        f"splineview: {path}: file of 100 bytes is over the limit of 10; {hint}\n")
    editor = Editor(Scene.demo())
    assert not editor.open(path)
    assert editor.status == f"NOT opened: {path}: file of 100 bytes is over the limit of 10; {hint}"
