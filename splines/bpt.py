"""The ``.bpt`` text format of Bezier patch models (the Newell teapot, Gumbo, ...).

The first line is the number of patches; each patch is a line ``3 3`` (the degrees in u and
v) followed by its 16 control points, one ``x y z`` per line, four rows of four. Row ``a``
of the source is the patch's ``net[a]`` (u), the point within the row ``net[a][b]`` (v).
"""

from __future__ import annotations

import os

import numpy as np

from .surface import Surface

__all__ = ["read_bpt", "parse_bpt"]


def parse_bpt(text: str, source: str = "<bpt>") -> np.ndarray:
    """The patches of ``.bpt`` text, ``(N, 4, 4, 3)`` float64; errors name ``source:line``.

    Examples
    --------
    >>> text = "1\\n3 3\\n" + "\\n".join(f"{i % 4} {i // 4} 0" for i in range(16))
    >>> parse_bpt(text).shape
    (1, 4, 4, 3)
    """
    lines = text.splitlines()
    # (line number, fields) of the lines that say something.
    rows = [(n + 1, line.split()) for n, line in enumerate(lines) if line.strip()]
    if not rows:
        raise ValueError(f"{source}: empty file (expected the number of patches first)")
    first_line, first = rows[0]
    try:
        if len(first) != 1:
            raise ValueError
        count = int(first[0])
    except ValueError:
        raise ValueError(
            f"{source}:{first_line}: expected the number of patches, got {' '.join(first)!r}"
        ) from None
    if count < 1:
        raise ValueError(f"{source}:{first_line}: the number of patches must be >= 1, got {count}")
    expected = 1 + 17 * count
    if len(rows) < expected:
        last = rows[-1][0]
        missing_patch = (len(rows) - 1) // 17
        raise ValueError(
            f"{source}:{last}: file ends in patch {missing_patch} of {count} "
            f"(expected {expected} lines with content, got {len(rows)})"
        )
    if len(rows) > expected:
        raise ValueError(f"{source}:{rows[expected][0]}: more lines than {count} patches hold")
    patches = np.empty((count, 4, 4, 3))
    for p in range(count):
        header_line, header = rows[1 + 17 * p]
        if header != ["3", "3"]:
            raise ValueError(
                f"{source}:{header_line}: patch {p}: expected the degrees '3 3' "
                f"(bicubic), got {' '.join(header)!r}"
            )
        for k in range(16):
            line_no, fields = rows[2 + 17 * p + k]
            try:
                if len(fields) != 3:
                    raise ValueError
                xyz = [float(f) for f in fields]
            except ValueError:
                raise ValueError(
                    f"{source}:{line_no}: patch {p} point {k}: expected 'x y z', "
                    f"got {' '.join(fields)!r}"
                ) from None
            if not all(np.isfinite(xyz)):
                raise ValueError(
                    f"{source}:{line_no}: patch {p} point {k}: not finite: {' '.join(fields)!r}"
                )
            patches[p, k // 4, k % 4] = xyz
    return patches


def read_bpt(path: str | os.PathLike) -> list[Surface]:
    """Read a ``.bpt`` model: one 4×4 Bezier :class:`Surface` per patch.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> text = "1\\n3 3\\n" + "\\n".join(f"{i % 4} {i // 4} 0" for i in range(16))
    >>> with tempfile.TemporaryDirectory() as d:
    ...     _ = (pathlib.Path(d) / "a.bpt").write_text(text)
    ...     [s.patches for s in read_bpt(pathlib.Path(d) / "a.bpt")]
    [(1, 1)]
    """
    name = os.fspath(path)
    try:
        with open(name, encoding="utf-8") as handle:
            text = handle.read()
    except UnicodeDecodeError as error:
        raise ValueError(f"{name}: not a text file ({error.reason})") from None
    return [Surface("bezier", patch) for patch in parse_bpt(text, name)]
