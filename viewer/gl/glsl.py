"""GLSL shader loader: ``#version`` first, ``#include "x.glsl"`` resolved, errors mapped back.

Shader files live in the ``shaders`` package and are read through :mod:`importlib.resources`,
so they work from a source tree and from an installed wheel alike.

- A stage file (``*.vert``, ``*.tesc``, ...) starts with ``#version`` (only comments and blank
  lines may precede it); an included file must not have one.
- ``#include "name.glsl"`` is replaced by the file's text, recursively, relative to the
  including file. Each file is included once per program source (like ``#pragma once``;
  the ``.glsl`` files also carry their own ``#ifndef`` guards). A file that includes itself,
  directly or through others, is an error that names the chain; so is nesting deeper than
  ``max_depth``.
- Every line of the assembled source remembers the file and line it came from, so a driver's
  compile log (``0:42(7): error: ...``) is rewritten to ``line.geom:12(7): error: ...``.

Example
-------
>>> src = load_shader("curve.tese")                  # doctest: +SKIP
>>> src.text.splitlines()[0]                         # doctest: +SKIP
'#version 410 core'
>>> prog = build_program(ctx, vertex="curve.vert", tess_control="curve.tesc",
...                      tess_evaluation="curve.tese", geometry="readback.geom",
...                      fragment="readback.frag")    # doctest: +SKIP
"""

from __future__ import annotations

import posixpath
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from importlib import resources
from importlib.abc import Traversable
from pathlib import Path
from typing import Any

import moderngl

__all__ = [
    "ShaderIncludeError",
    "ShaderCompileError",
    "ShaderSource",
    "ShaderLoader",
    "load_shader",
    "build_program",
    "map_error_log",
    "set_uniforms",
]

_INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"\s*(//.*)?$')
_VERSION = re.compile(r"^\s*#\s*version\b")
# Driver log locations: Mesa "0:12(5):", AMD/Intel "ERROR: 0:12:", NVIDIA "0(12) :".
_LOG_LOCATION = re.compile(r"\b(\d+):(\d+)\((\d+)\)|\b(\d+):(\d+):|\b(\d+)\((\d+)\)\s*:")

# moderngl titles each stage's part of a compile log with the keyword argument's name.
_STAGE_TITLES = {
    "vertex": "vertex_shader",
    "tess_control": "tess_control_shader",
    "tess_evaluation": "tess_evaluation_shader",
    "geometry": "geometry_shader",
    "fragment": "fragment_shader",
}


class ShaderIncludeError(ValueError):
    """A shader file is missing, includes itself, nests too deep, or misplaces ``#version``."""


class ShaderCompileError(RuntimeError):
    """The driver rejected a program; the message points at the original files and lines."""


@dataclass(frozen=True)
class ShaderSource:
    """One assembled stage source.

    Attributes
    ----------
    name : str
        The stage file, e.g. ``"curve.tese"``.
    text : str
        The source handed to the driver: ``#version`` on line 1, includes expanded.
    origins : tuple of (str, int)
        ``origins[i]`` is the (file, 1-based line) that line ``i + 1`` of ``text`` came from.
    """

    name: str
    text: str
    origins: tuple[tuple[str, int], ...]

    def locate(self, line: int) -> tuple[str, int]:
        """(file, line) of 1-based line ``line`` of :attr:`text`; ``(name, line)`` if outside."""
        if 1 <= line <= len(self.origins):
            return self.origins[line - 1]
        return (self.name, line)


class ShaderLoader:
    """Reads and assembles shader files from one folder, with a cache.

    Parameters
    ----------
    root : Traversable or Path, optional
        The folder holding the shader files; the ``shaders`` package by default.
    max_depth : int
        Deepest allowed ``#include`` nesting (a stage file is depth 0).

    Examples
    --------
    >>> loader = ShaderLoader()
    >>> "HERMITE" in loader.load("curve.tese").text
    True
    """

    def __init__(self, root: Traversable | Path | None = None, *, max_depth: int = 16) -> None:
        self.root: Traversable | Path = resources.files("shaders") if root is None else root
        self.max_depth = max_depth
        self._cache: dict[tuple[str, tuple[tuple[str, str], ...]], ShaderSource] = {}

    def _read(self, name: str, included_from: str | None) -> str:
        node = self.root
        for part in name.split("/"):
            node = node / part
        try:
            return node.read_text(encoding="utf-8")
        except (FileNotFoundError, IsADirectoryError, NotADirectoryError) as exc:
            where = f" (included from {included_from})" if included_from else ""
            raise ShaderIncludeError(f"shader file not found: {name}{where}") from exc

    def load(self, name: str, defines: Mapping[str, object] | None = None) -> ShaderSource:
        """Assemble the stage file ``name``.

        Parameters
        ----------
        name : str
            File name relative to the loader's root, e.g. ``"curve.tesc"``.
        defines : mapping, optional
            ``#define KEY VALUE`` lines inserted right after ``#version``.

        Returns
        -------
        ShaderSource

        Raises
        ------
        ShaderIncludeError
            Missing file, include cycle, too deep nesting, or a misplaced ``#version``.
        """
        key = (name, tuple(sorted((str(k), str(v)) for k, v in (defines or {}).items())))
        cached = self._cache.get(key)
        if cached is not None:
            return cached
        lines: list[str] = []
        origins: list[tuple[str, int]] = []
        version = self._expand(name, stack=(), included=set(), lines=lines, origins=origins)
        if version is None:
            raise ShaderIncludeError(f"{name}: no #version line (it must come first)")
        version_text, version_line = version
        head = [version_text]
        head_origins = [(name, version_line)]
        for key_name, value in (defines or {}).items():
            head.append(f"#define {key_name} {value}")
            head_origins.append(("<defines>", len(head) - 1))
        source = ShaderSource(
            name=name,
            text="\n".join(head + lines) + "\n",
            origins=tuple(head_origins + origins),
        )
        self._cache[key] = source
        return source

    def _expand(
        self,
        name: str,
        *,
        stack: tuple[str, ...],
        included: set[str],
        lines: list[str],
        origins: list[tuple[str, int]],
    ) -> tuple[str, int] | None:
        """Append ``name``'s lines (includes expanded); return its (#version line, number)."""
        if name in stack:
            chain = " -> ".join((*stack, name))
            raise ShaderIncludeError(f"#include cycle: {chain}")
        if len(stack) > self.max_depth:
            chain = " -> ".join((*stack, name))
            raise ShaderIncludeError(f"#include nested deeper than {self.max_depth}: {chain}")
        included.add(name)
        text = self._read(name, stack[-1] if stack else None)
        version: tuple[str, int] | None = None
        seen_code = False
        in_block_comment = False
        for number, line in enumerate(text.splitlines(), start=1):
            stripped = line.strip()
            if _VERSION.match(line):
                if stack:
                    raise ShaderIncludeError(
                        f"{name}:{number}: #version in an included file (only stage files have one)"
                    )
                if seen_code or version is not None:
                    raise ShaderIncludeError(
                        f"{name}:{number}: #version must be the first line of code"
                    )
                version = (stripped, number)
                continue
            # Track what precedes #version: only comments and blank lines may.
            if not seen_code and version is None and not stack:
                rest = stripped
                if in_block_comment:
                    if "*/" in rest:
                        rest = rest.split("*/", 1)[1].strip()
                        in_block_comment = False
                    else:
                        rest = ""
                if rest.startswith("/*") and "*/" not in rest:
                    in_block_comment = True
                    rest = ""
                if rest and not rest.startswith("//") and not rest.startswith("/*"):
                    seen_code = True
            match = _INCLUDE.match(line)
            if match:
                target = posixpath.normpath(posixpath.join(posixpath.dirname(name), match[1]))
                if target in stack or target == name:
                    chain = " -> ".join((*stack, name, target))
                    raise ShaderIncludeError(f"#include cycle: {chain}")
                if target not in included:
                    self._expand(
                        target,
                        stack=(*stack, name),
                        included=included,
                        lines=lines,
                        origins=origins,
                    )
                continue
            # NB: moderngl's ctx.program() resolves `#include "..."` itself, with a regex that
            # also fires inside comments; what is left here is never a directive, so defuse it.
            lines.append(line.replace("#include", "# include"))
            origins.append((name, number))
        return version


_default_loader: ShaderLoader | None = None


def load_shader(name: str, defines: Mapping[str, object] | None = None) -> ShaderSource:
    """Assemble a stage file of the ``shaders`` package (cached).

    Examples
    --------
    >>> load_shader("curve.vert").text.startswith("#version")
    True
    """
    global _default_loader
    if _default_loader is None:
        _default_loader = ShaderLoader()
    return _default_loader.load(name, defines)


def map_error_log(log: str, source: ShaderSource) -> str:
    """Rewrite the line numbers of a driver log for ``source`` to original files and lines.

    Examples
    --------
    >>> src = ShaderSource("a.vert", "#version 410\\nx\\n", (("a.vert", 3), ("b.glsl", 7)))
    >>> map_error_log("0:2(5): error: `x' undeclared", src)
    "b.glsl:7(5): error: `x' undeclared"
    """

    def replace(match: re.Match[str]) -> str:
        if match[1] is not None:  # Mesa: string:line(column)
            file, line = source.locate(int(match[2]))
            return f"{file}:{line}({match[3]})"
        if match[4] is not None:  # string:line:
            file, line = source.locate(int(match[5]))
            return f"{file}:{line}:"
        file, line = source.locate(int(match[7]))  # string(line) :
        return f"{file}:{line}:"

    return _LOG_LOCATION.sub(replace, log)


def _split_log_by_stage(log: str) -> dict[str, str]:
    """moderngl's log is ``title\\n=====\\nmessages`` per failing stage."""
    parts: dict[str, str] = {}
    titles = set(_STAGE_TITLES.values())
    current: str | None = None
    for line in log.splitlines():
        if line.strip() in titles:
            current = line.strip()
            parts[current] = ""
        elif current is not None and not set(line.strip()) <= {"="}:
            parts[current] += line + "\n"
    return parts


def build_program(
    ctx: moderngl.Context,
    *,
    vertex: str,
    fragment: str | None = None,
    geometry: str | None = None,
    tess_control: str | None = None,
    tess_evaluation: str | None = None,
    defines: Mapping[str, object] | None = None,
    loader: ShaderLoader | None = None,
    varyings: Sequence[str] = (),
) -> moderngl.Program:
    """Compile and link a program from shader file names.

    Parameters
    ----------
    ctx : moderngl.Context
    vertex, fragment, geometry, tess_control, tess_evaluation : str
        Stage file names in the loader's folder (``None``: stage absent).
    defines : mapping, optional
        ``#define`` lines added to every stage.
    loader : ShaderLoader, optional
        Defaults to the ``shaders`` package.
    varyings : sequence of str
        Outputs of the last vertex-processing stage to capture with transform feedback,
        interleaved in this order.

    Returns
    -------
    moderngl.Program

    Raises
    ------
    ShaderCompileError
        The driver's log with every location mapped back to the original file and line.

    Examples
    --------
    >>> prog = build_program(ctx, vertex="curve.vert", tess_control="curve.tesc",
    ...                      tess_evaluation="curve.tese", geometry="readback.geom",
    ...                      fragment="readback.frag")    # doctest: +SKIP
    """
    load = loader.load if loader is not None else load_shader
    names = {
        "vertex": vertex,
        "fragment": fragment,
        "geometry": geometry,
        "tess_control": tess_control,
        "tess_evaluation": tess_evaluation,
    }
    sources: dict[str, ShaderSource] = {}
    for stage, name in names.items():
        if name is not None:
            sources[stage] = load(name, defines)
    try:
        return ctx.program(
            vertex_shader=sources["vertex"].text,
            fragment_shader=sources["fragment"].text if "fragment" in sources else None,
            geometry_shader=sources["geometry"].text if "geometry" in sources else None,
            tess_control_shader=(
                sources["tess_control"].text if "tess_control" in sources else None
            ),
            tess_evaluation_shader=(
                sources["tess_evaluation"].text if "tess_evaluation" in sources else None
            ),
            varyings=tuple(varyings),
        )
    except moderngl.Error as exc:
        log = str(exc)
        by_stage = _split_log_by_stage(log)
        if not by_stage:  # a link error: no stage, no line numbers to map
            files = ", ".join(source.name for source in sources.values())
            raise ShaderCompileError(f"linking {files} failed:\n{log.strip()}") from None
        messages = []
        for stage, source in sources.items():
            part = by_stage.get(_STAGE_TITLES[stage])
            if part is not None:
                messages.append(f"{source.name}:\n{map_error_log(part.strip(), source)}")
        raise ShaderCompileError("GLSL compile failed in " + "\n".join(messages)) from None


def set_uniforms(program: moderngl.Program, values: Mapping[str, Any]) -> None:
    """Set the uniforms ``program`` has among ``values``; the linker drops unused ones,
    which is no error.

    NB: ``name in program`` walks every member (moderngl's Program has no
    ``__contains__``); ``get`` is one dict lookup, and this runs for every stroke drawn.

    Examples
    --------
    >>> set_uniforms(program, {"viewport_size": (800.0, 600.0), "unused": 1})  # doctest: +SKIP
    """
    for name, value in values.items():
        member = program.get(name, None)
        if member is not None:
            member.value = value
