"""Fuzzing the readers and the command line (hypothesis): no traceback, no hang, no file
touched outside the test's own folder.

- the scene loader (:meth:`Scene.loads`) on mutated scene files, on JSON documents with
  values swapped for random JSON, and on garbage bytes: a Scene or a ``SceneError``
  naming the source, nothing else; the fast path (msgspec) and the careful path (stdlib
  json) agree on every input;
- the points reader (:func:`viewer.scene.points.load_points`) on random text and ``.npy``
  bytes: an array of finite points or a ``ValueError`` naming the file;
- the SVG importer (``viewer.scene.svg_import``) where it is installed;
- the command line (:func:`viewer.app.cli.main`) on generated argv in a temporary folder:
  an exit code, or ``SystemExit(2)`` with one line on stderr.

The budget and the seed come from the hypothesis profile (``tests/conftest.py``: ``ci`` is
derandomized with a bounded number of examples; ``HYPOTHESIS_PROFILE=long`` searches
longer). Every input that fails is saved under ``tests/data/fuzz_corpus/`` (see
``_save_finding``) and ``tests/test_fuzz_corpus.py`` keeps it as a regression test.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import os
import signal
import sys
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from viewer.scene import Scene, SceneError
from viewer.scene.points import load_points

ROOT = Path(__file__).resolve().parent.parent
DATA = Path(__file__).parent / "data"
CORPUS = DATA / "fuzz_corpus"
SEEDS = [DATA / name for name in ("demo.json", "hermite.json", "path_3d.json",
                                  "per_key_kb.json", "legacy_v0.json", "surfaces.json")]
#: Seconds one example may take before it counts as a hang.
HANG_SECONDS = 20


def _save_finding(data: bytes, suffix: str) -> Path:
    """Keep an input that broke a reader in the corpus (the regression test loads it)."""
    CORPUS.mkdir(exist_ok=True)
    path = CORPUS / f"found-{hashlib.sha1(data).hexdigest()[:12]}{suffix}"
    path.write_bytes(data)
    return path


@contextlib.contextmanager
def _bounded(what: str) -> Iterator[None]:
    """Fail (instead of hanging) when the body runs past HANG_SECONDS."""

    def expired(*_: object) -> None:
        raise TimeoutError(f"{what} ran past {HANG_SECONDS} s")

    previous = signal.signal(signal.SIGALRM, expired)
    signal.setitimer(signal.ITIMER_REAL, HANG_SECONDS)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def _outcome(load, data: bytes) -> tuple[str, str]:
    try:
        with np.errstate(all="raise"):
            scene = load(data)
    except SceneError as error:
        assert str(error).startswith("fuzz.json"), error
        return ("refused", str(error))
    return ("loaded", scene.dumps())


def check_scene_bytes(data: bytes) -> None:
    """The loader's contract on one input; a violation is saved to the corpus first."""
    try:
        with _bounded("Scene.loads"):
            fast = _outcome(lambda d: Scene.loads(d, "fuzz.json"), data)
            careful = _outcome(lambda d: Scene._loads_carefully(d, "fuzz.json"), data)
        assert fast == careful, (fast[1][:300], careful[1][:300])
    except BaseException:
        _save_finding(data, ".json")
        raise


# ------------------------------------------------------------------------- scene loader

_BYTES = b'{}[],:"0123456789.-+eE ntfaxNIul\\\xff\x00\n\t'


@st.composite
def mutated_files(draw: st.DrawFn) -> bytes:
    data = bytearray(draw(st.sampled_from(SEEDS)).read_bytes())
    for _ in range(draw(st.integers(1, 4))):
        position = draw(st.integers(0, max(len(data) - 1, 0)))
        action = draw(st.sampled_from(("delete", "replace", "insert", "cut", "repeat")))
        byte = draw(st.sampled_from(_BYTES))
        if action == "delete" and data:
            del data[position]
        elif action == "replace" and data:
            data[position] = byte
        elif action == "insert":
            data.insert(position, byte)
        elif action == "cut":
            del data[position:]
        else:  # repeat a stretch: keys given twice, longer lists
            end = draw(st.integers(position, min(len(data), position + 80)))
            data[end:end] = data[position:end]
    return bytes(data)


_JSON = st.recursive(
    st.none() | st.booleans() | st.integers(-(10**20), 10**20)
    | st.floats(allow_nan=False) | st.text(max_size=12)
    | st.sampled_from(["natural", "bezier", "b-spline", "hermite", "clamped", "open", "#ff0000",
                       "2d", "3d", "arrow", "C2", "navy", ""]),
    lambda inner: st.lists(inner, max_size=5) | st.dictionaries(
        st.sampled_from(["kind", "points", "closed", "ends", "tension", "tangents", "width",
                         "color", "name", "camera", "mode", "bounds", "curve", "x"]),
        inner, max_size=4),
    max_leaves=12,
)


@st.composite
def swapped_values(draw: st.DrawFn) -> bytes:
    """A seed document with one value (at any depth) replaced by random JSON."""
    document = json.loads(draw(st.sampled_from(SEEDS)).read_text())
    node: object = document
    for _ in range(draw(st.integers(0, 6))):
        children = (list(node.items()) if isinstance(node, dict)
                    else list(enumerate(node)) if isinstance(node, list) else [])
        if not children:
            break
        key, child = draw(st.sampled_from(children))
        if not isinstance(child, dict | list) or draw(st.booleans()):
            node[key] = draw(_JSON)  # type: ignore[index]
            break
        node = child
    return json.dumps(document).encode()


@settings(suppress_health_check=[HealthCheck.too_slow])
@given(mutated_files())
def test_loader_on_mutated_files(data: bytes) -> None:
    check_scene_bytes(data)


@settings(suppress_health_check=[HealthCheck.too_slow])
@given(swapped_values())
@example(b'{"version": 1, "curves": [{"kind": "natural", "points": [[0, 0], [1, 1]],'
         b' "name": "a:b", "name": "c"}]}')
def test_loader_on_swapped_values(data: bytes) -> None:
    check_scene_bytes(data)


@given(st.binary(max_size=200) | st.text(max_size=200).map(lambda t: t.encode("utf-8",
                                                                               "surrogatepass")))
def test_loader_on_garbage(data: bytes) -> None:
    check_scene_bytes(data)


# ------------------------------------------------------------------------- points reader

_TEXT = st.text(st.sampled_from("0123456789.,;\t -+eEnaif#x\n\r\ufeff\x00é"), max_size=120)


def check_points(tmp_path: Path, name: str, data: bytes) -> None:
    path = tmp_path / name
    path.write_bytes(data)
    try:
        with _bounded("load_points"), np.errstate(all="raise"):
            try:
                points = load_points(path)
            except ValueError as error:
                assert str(error).startswith(str(path)), error
                assert "\n" not in str(error).strip()
                return
        assert points.dtype == np.float64 and points.ndim == 2 and points.shape[1] in (2, 3)
        assert len(points) >= 1 and np.isfinite(points).all()
    except BaseException:
        _save_finding(data, Path(name).suffix)
        raise


@settings(suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(_TEXT, st.sampled_from(["p.csv", "p.tsv", "p.txt"]))
def test_points_reader_on_text(tmp_path: Path, text: str, name: str) -> None:
    check_points(tmp_path, name, text.encode("utf-8"))


@st.composite
def npy_files(draw: st.DrawFn) -> bytes:
    shape = draw(st.sampled_from([(3, 2), (2, 3), (0, 2), (4,), (2, 2, 2), (1, 4)]))
    dtype = draw(st.sampled_from(["<f8", "<f4", "<i4", "|b1", "<c16", ">f8"]))
    buffer = io.BytesIO()
    np.save(buffer, np.ones(shape, dtype=dtype))
    data = bytearray(buffer.getvalue())
    for _ in range(draw(st.integers(0, 3))):
        position = draw(st.integers(0, len(data) - 1))
        data[position] = draw(st.integers(0, 255))
    if draw(st.booleans()):
        del data[draw(st.integers(0, len(data))):]
    return bytes(data)


@settings(suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(npy_files())
@example(b"\x93NUMPY\x01\x00v\x00{'descr': '<f8', 'fortran_order': False, 'shape': "
         b"(1000000000000, 2), }" + b" " * 52 + b"\n")
def test_points_reader_on_npy(tmp_path: Path, data: bytes) -> None:
    check_points(tmp_path, "p.npy", data)


# ------------------------------------------------------------------------- SVG importer


def _svg_loader():  # the importer is another engineer's module; fuzz it where it exists
    try:
        from viewer.scene import svg_import
    except ImportError:
        return None
    for name in ("scene_from_svg", "load_svg", "import_svg"):
        if callable(getattr(svg_import, name, None)):
            return getattr(svg_import, name)
    return None


_SVG = st.builds(
    lambda body: f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 100 100">{body}</svg>',
    st.lists(st.sampled_from([
        '<path d="M0 0 C 10 10 20 10 30 0"/>', '<path d="M 0 0 L"/>', '<path d="Z"/>',
        '<rect x="1" y="1" width="-5" height="nan"/>', '<circle r="1e999"/>',
        '<path d="m1e308 1e308 c1e308 1e308 1e308 1e308 1e308 1e308"/>',
        '<polyline points="1,2 3"/>',
        '<g transform="matrix(0 0 0 0 0 0)"><path d="M0 0 L1 1"/></g>',
        '<ellipse rx="0" ry="0"/>', "<path d='M0,0 A 5 5 0 1 1 10 10'/>", "<!--", "&bad;",
    ]), max_size=6).map("".join),
)


@settings(suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(_SVG | st.text(max_size=80))
def test_svg_importer(tmp_path: Path, text: str) -> None:
    loader = _svg_loader()
    if loader is None:
        pytest.skip("viewer.scene.svg_import is not installed here")
    path = tmp_path / "drawing.svg"
    path.write_text(text, encoding="utf-8")
    try:
        with _bounded("the SVG importer"), np.errstate(all="raise"):
            try:
                loader(path)
            except ValueError as error:  # SceneError is one
                assert "\n" not in str(error).strip()
    except BaseException:
        _save_finding(text.encode("utf-8"), ".svg")
        raise


# ------------------------------------------------------------------------- command line

_VALUES = st.sampled_from([
    "0", "1", "-1", "3", "2.5", "-0.5,0,0.5", "nan", "inf", "1e999", "100000000", "x",
    "10x10", "-5x10", "0x0", "99999x2", "64x48", "", "natural,nurbs", "bezier", "natural",
])
_OPTIONS = st.sampled_from([
    "--size", "--frames", "--fps", "--kind", "--tension", "--bias", "--continuity",
    "--kinds", "--tensions", "--panel-size", "--columns",
])


@st.composite
def command_lines(draw: st.DrawFn) -> list[str]:
    command = draw(st.sampled_from(["render", "export", "animate", "basis", "compare", "check"]))
    scene = draw(st.sampled_from(["scene.json", "bad.json", "keys.csv", "missing.json",
                                  "pts.xyz", "keys.npy", "/dev/null", "-", "natural",
                                  "drawing.svg"]))
    argv = [command, scene]
    for _ in range(draw(st.integers(0, 3))):
        argv += [draw(_OPTIONS), draw(_VALUES)]
    if draw(st.booleans()):
        argv += ["-o", "out" + draw(st.sampled_from([".png", ".svg", ".gif", ".json", "", ".x"]))]
    return argv


#: Paths written, renamed or removed while a command line runs (an audit hook records them).
_WRITES: dict[str, object] = {"on": False, "paths": []}
_WRITE_FLAGS = os.O_WRONLY | os.O_RDWR | os.O_CREAT | os.O_TRUNC | os.O_APPEND


def _audit(event: str, args: tuple) -> None:
    if not _WRITES["on"]:
        return
    if event == "open" and not isinstance(args[0], int):
        mode, flags = args[1], args[2]
        if (isinstance(mode, str) and set(mode) & set("wax+")) or (flags or 0) & _WRITE_FLAGS:
            _WRITES["paths"].append(os.fspath(args[0]))
    elif event in ("os.rename", "os.remove", "os.rmdir", "os.mkdir", "os.truncate",
                   "os.chmod", "os.chown", "os.link", "os.symlink"):
        _WRITES["paths"].extend(os.fspath(a) for a in args[:2]
                                if isinstance(a, str | bytes | os.PathLike))


sys.addaudithook(_audit)  # NB: hooks stay for the session; it records only while "on"


@pytest.fixture(scope="module")
def cli_folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("cli")
    (folder / "scene.json").write_bytes((DATA / "hermite.json").read_bytes())
    (folder / "bad.json").write_bytes((DATA / "bad_scenes" / "truncated.json").read_bytes())
    (folder / "keys.csv").write_text("0,0\n10,20\n30,20\n40,0\n")
    (folder / "pts.xyz").write_text("0 0\n1 1\n")
    (folder / "drawing.svg").write_text('<svg xmlns="http://www.w3.org/2000/svg" width="60" '
                                        'height="40"><path d="M5,5 Q30,35 55,5" stroke="red"/>'
                                        "</svg>")
    np.save(folder / "keys.npy", np.array([[0.0, 0.0], [1.0, 2.0], [3.0, 1.0], [4.0, 0.0]]))
    return folder


@settings(suppress_health_check=[HealthCheck.too_slow])
@given(command_lines())
def test_command_line(cli_folder: Path, argv: list[str]) -> None:
    from viewer.app.cli import main

    inputs = {p.name: p.read_bytes() for p in cli_folder.iterdir()}
    stderr = io.StringIO()
    _WRITES["paths"] = []
    try:
        with (pytest.MonkeyPatch.context() as patch, contextlib.redirect_stderr(stderr),
              contextlib.redirect_stdout(io.StringIO()), _bounded(" ".join(argv))):
            patch.chdir(cli_folder)
            patch.delenv("DISPLAY", raising=False)
            patch.delenv("WAYLAND_DISPLAY", raising=False)
            _WRITES["on"] = True
            try:
                code = main(argv)
            except SystemExit as exit_:
                code = exit_.code
                assert code == 2, argv
            finally:
                _WRITES["on"] = False
        assert code in (0, 1, 2), argv
        if code == 2:
            errors = [line for line in stderr.getvalue().splitlines()
                      if line.startswith("splineview: error: ")]
            assert len(errors) == 1, stderr.getvalue()
        assert "Traceback" not in stderr.getvalue()
        # Written only inside the folder, and the inputs there left as they were.
        outside = [p for p in _WRITES["paths"] if p != os.devnull
                   and not os.path.realpath(os.path.join(cli_folder, p)).startswith(
                       str(cli_folder.resolve()) + os.sep)]
        assert not outside, outside
        for name, content in inputs.items():
            assert (cli_folder / name).read_bytes() == content, name
    except BaseException:
        _save_finding(json.dumps(argv).encode(), ".argv")
        raise
    finally:
        for path in cli_folder.iterdir():
            if path.name not in inputs:
                path.unlink()
