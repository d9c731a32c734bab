"""``splineview check SCENE``: the continuity order of every joint, and a pass/fail exit code.

Each curve of the scene is built by ``splines`` and asked for ``continuity()``: per joint
(every interior key, and the wrap joint of a closed curve) the highest parametric order
``C0..C2`` and geometric order ``G0..G2``. A curve's ``min_continuity`` (``"C1"``, ``"G2"``
...) is met when every joint reaches it: ``Ck`` asks for parametric order >= k, ``Gk``
for geometric order >= k.

Example
-------
>>> from viewer.scene import CurveSpec, Scene
>>> scene = Scene(curves=[CurveSpec("cardinal", [[0, 0], [1, 1], [2, 0], [3, 1]],
...                                 tension=0.5, min_continuity="C2")])
>>> [(row.joint, row.parametric, row.ok) for row in continuity_report(scene)]
[(1, 1, False), (2, 1, False)]
"""

from __future__ import annotations

import sys
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any, TextIO

from viewer.scene import Scene

__all__ = ["JointRow", "SeamRow", "check", "continuity_report", "format_report", "meets",
           "summarize", "surface_report"]

#: Exit codes of :func:`check`.
EXIT_OK, EXIT_BELOW_MINIMUM = 0, 1


@dataclass(frozen=True)
class JointRow:
    """One joint of one curve in the continuity report.

    Attributes
    ----------
    curve : int
        Index of the curve in ``scene.curves``.
    name, kind : str
        The curve's name and kind.
    joint : int
        Key index of the joint (0 is the wrap joint of a closed curve).
    parametric, geometric : int
        Highest order 0..2 reached (``C``/``G``); -1 when even the positions differ.
    required : str or None
        The curve's ``min_continuity``.
    ok : bool
        Whether ``required`` is met here (True when nothing is required).
    """

    curve: int
    name: str
    kind: str
    joint: int
    parametric: int
    geometric: int
    required: str | None
    ok: bool


def meets(required: str | None, parametric: int, geometric: int) -> bool:
    """Whether a joint of orders ``parametric``/``geometric`` satisfies ``required``.

    Examples
    --------
    >>> meets("G1", parametric=0, geometric=1), meets("C1", parametric=0, geometric=1)
    (True, False)
    """
    if required is None:
        return True
    order = int(required[1:])
    return (parametric if required[0] == "C" else geometric) >= order


#: A curve with more joints than this is summarized by :func:`check` (counts per order and
#: the first joints below the minimum) instead of one table row per joint.
SUMMARY_JOINTS = 50
#: How many joints below the minimum :func:`check` names per curve.
FIRST_BELOW = 5


def _rows(index: int, spec: Any, joints: Any) -> Iterator[JointRow]:
    for joint in joints:
        yield JointRow(
            curve=index,
            name=spec.name,
            kind=spec.kind,
            joint=int(joint.index),
            parametric=int(joint.parametric),
            geometric=int(joint.geometric),
            required=spec.min_continuity,
            ok=meets(spec.min_continuity, joint.parametric, joint.geometric),
        )


def continuity_report(scene: Scene) -> list[JointRow]:
    """Continuity of every joint of every curve, in curve then joint order.

    Parameters
    ----------
    scene : Scene
        A valid scene (as :meth:`Scene.load` returns).

    Returns
    -------
    list of JointRow
        One row per joint; a curve of one open segment has none.

    Examples
    --------
    >>> from viewer.scene import CurveSpec, Scene
    >>> rows = continuity_report(Scene(curves=[CurveSpec("natural", [[0, 0], [1, 1], [2, 0]])]))
    >>> [(row.joint, row.parametric, row.geometric) for row in rows]
    [(1, 2, 2)]
    """
    rows: list[JointRow] = []
    for index, spec in enumerate(scene.curves):
        rows.extend(_rows(index, spec, spec.to_curve().continuity()))
    return rows


def _order(prefix: str, order: int) -> str:
    return f"{prefix}{order}" if order >= 0 else "gap"


def format_report(rows: list[JointRow]) -> str:
    """The rows as an aligned text table (no trailing newline).

    Columns: curve, name, kind, joint, parametric, geometric, required, status
    (``ok``, ``BELOW`` or empty when nothing is required).

    Examples
    --------
    >>> print(format_report([JointRow(0, "a", "natural", 1, 2, 2, "C1", True)]))
    curve  name  kind     joint  parametric  geometric  required  status
    0      a     natural  1      C2          G2         C1        ok
    """
    header = ("curve", "name", "kind", "joint", "parametric", "geometric", "required", "status")
    if not rows:
        return "no joints: every curve is a single open segment"
    table = [header] + [
        (
            str(row.curve),
            row.name or "-",
            row.kind,
            str(row.joint),
            _order("C", row.parametric),
            _order("G", row.geometric),
            row.required or "-",
            ("ok" if row.ok else "BELOW") if row.required else "",
        )
        for row in rows
    ]
    widths = [max(len(line[column]) for line in table) for column in range(len(header))]
    return "\n".join(
        "  ".join(cell.ljust(width) for cell, width in zip(line, widths, strict=True)).rstrip()
        for line in table
    )


def summarize(rows: list[JointRow]) -> str:
    """One line for a long curve: its joints counted per order.

    Examples
    --------
    >>> rows = [JointRow(0, "", "natural", k, 2, 2, None, True) for k in range(1, 100)]
    >>> rows[5] = JointRow(0, "", "natural", 6, 1, 2, None, True)
    >>> print(summarize(rows))
    curves[0] natural: 99 joints: C1 1, C2 98; G2 99
    """
    first = rows[0]
    label = f"curves[{first.curve}]" + (f" ({first.name})" if first.name else "")
    counts = []
    for prefix, orders in (("C", Counter(row.parametric for row in rows)),
                           ("G", Counter(row.geometric for row in rows))):
        counts.append(", ".join(f"{_order(prefix, order)} {orders[order]}"
                                for order in sorted(orders)))
    return f"{label} {first.kind}: {len(rows)} joints: {'; '.join(counts)}"


def check(scene: Scene, file: TextIO | None = None) -> int:
    """Print the continuity table and a verdict; return the exit code for ``splineview check``.

    A curve with more than :data:`SUMMARY_JOINTS` joints gets one summary line (joints
    counted per order, :func:`summarize`) instead of a table row per joint, and every
    verdict names at most :data:`FIRST_BELOW` joints: the output stays a screenful for a
    curve of millions of keys.

    Parameters
    ----------
    scene : Scene
    file : text stream, optional
        Where to print (default ``sys.stdout``).

    Returns
    -------
    int
        ``0`` when every curve meets its ``min_continuity`` (or declares none), ``1`` when
        some joint is below it.

    Examples
    --------
    >>> import io
    >>> from viewer.scene import CurveSpec, Scene
    >>> keys = [[0, 0], [1, 1], [2, 0], [3, 1]]
    >>> check(Scene(curves=[CurveSpec("b-spline", keys, min_continuity="C2")]), io.StringIO())
    0
    """
    out = file if file is not None else sys.stdout
    surfaces_failing = _check_surfaces(scene, out) if getattr(scene, "surfaces", None) else 0
    table: list[JointRow] = []
    summaries: list[str] = []
    failing: dict[int, list[JointRow]] = {}
    for index, spec in enumerate(scene.curves):
        rows = list(_rows(index, spec, spec.to_curve().continuity()))
        if len(rows) > SUMMARY_JOINTS:
            summaries.append(summarize(rows))
        else:
            table.extend(rows)
        below = [row for row in rows if not row.ok]
        if below:
            failing[index] = below
    if (table or not summaries) and (scene.curves or not getattr(scene, "surfaces", None)):
        print(format_report(table), file=out)
    for line in summaries:
        print(line, file=out)
    for curve, below in failing.items():
        spec = scene.curves[curve]
        label = f"curves[{curve}]" + (f" ({spec.name})" if spec.name else "")
        joints = ", ".join(
            f"{row.joint} ({_order('C', row.parametric)}/{_order('G', row.geometric)})"
            for row in below[:FIRST_BELOW]
        )
        if len(below) > FIRST_BELOW:
            joints += f" and {len(below) - FIRST_BELOW} more ({len(below)} joints)"
        print(f"{label}: {spec.min_continuity} required, below at joint {joints}", file=out)
    if failing or surfaces_failing:
        if failing:
            print(f"{len(failing)} curve(s) below their minimum continuity", file=out)
        if surfaces_failing:
            print(f"{surfaces_failing} surface(s) below their minimum continuity", file=out)
        return EXIT_BELOW_MINIMUM
    required = sum(spec.min_continuity is not None for spec in scene.curves)
    print(f"ok: {required} curve(s) with a minimum continuity, all met", file=out)
    if getattr(scene, "surfaces", None):
        required = sum(spec.min_continuity is not None for spec in scene.surfaces)
        print(f"ok: {required} surface(s) with a minimum continuity, all met", file=out)
    return EXIT_OK


# --------------------------------------------------------------------------- surfaces


@dataclass(frozen=True)
class SeamRow:
    """The seams of one surface of the scene, summed up for ``splineview check``.

    Attributes
    ----------
    surface : int
        Index in ``scene.surfaces``.
    name : str
    seams : list of splines.Seam
        Every seam: inside each net (between its patches, the wrap seam of a closed
        direction included), and between the patches of a patch set found by shared
        coordinates (``direction == "set"``).
    required : str or None
        The surface's ``min_continuity``.
    below : list of splines.Seam
        The seams that do not meet it.
    """

    surface: int
    name: str
    seams: list
    required: str | None
    below: list


def _seam_meets(required: str | None, seam: Any) -> bool:
    # NB: the patches of a set have no common parameterization, so a Ck demand on one of
    # their seams is judged by the geometric order alone.
    if required is not None and seam.direction == "set":
        return seam.geometric >= int(required[1:])
    return meets(required, seam.parametric, seam.geometric)


def surface_report(scene: Scene) -> list[SeamRow]:
    """The seams of every surface (see :class:`SeamRow`), in surface order.

    Examples
    --------
    >>> import numpy as np
    >>> from viewer.scene import Scene, SurfaceSpec
    >>> net = np.random.default_rng(0).random((5, 5, 3))
    >>> [row.seams[0].geometric for row in surface_report(
    ...     Scene(surfaces=[SurfaceSpec("b-spline", net)]))]
    [2]
    """
    import splines

    rows = []
    for index, spec in enumerate(scene.surfaces):
        surfaces = spec.to_surfaces(scene)
        seams = [seam for surface in surfaces for seam in surface.continuity()]
        if len(surfaces) > 1:
            seams += splines.patch_set_seams(surfaces)
        below = [seam for seam in seams if not _seam_meets(spec.min_continuity, seam)]
        rows.append(SeamRow(index, spec.name, seams, spec.min_continuity, below))
    return rows


def _seam_place(seam: Any) -> str:
    first, second = seam.patches
    if seam.direction == "set":
        return f"patches {first[0]}|{second[0]}"
    return f"{seam.direction} = {seam.index} ({first[0]},{first[1]})|({second[0]},{second[1]})"


def _check_surfaces(scene: Scene, out: TextIO) -> int:
    """Print one table row per surface and the seams below its minimum; count those below."""
    header = ("surface", "name", "seams", "lowest", "max gap", "max angle", "max G2 mismatch",
              "worst point", "required", "status")
    table = [header]
    failing = 0
    for row in surface_report(scene):
        seams = row.seams
        if not seams:
            table.append((str(row.surface), row.name or "-", "0", "-", "-", "-", "-", "-",
                          row.required or "-", "ok" if row.required else ""))
            continue
        lowest = min(seams, key=lambda seam: (seam.geometric, seam.parametric))
        worst = max(seams, key=lambda seam: (seam.gap, seam.angle, seam.mismatch))
        order = (f"G{lowest.geometric}" if lowest.direction == "set"
                 else f"{_order('C', lowest.parametric)}/{_order('G', lowest.geometric)}")
        table.append((
            str(row.surface), row.name or "-", str(len(seams)), order,
            f"{max(seam.gap for seam in seams):.3g}",
            f"{max(seam.angle for seam in seams):.3g}°",
            f"{max(seam.mismatch for seam in seams):.3g}",
            "(" + ", ".join(f"{x:.6g}" for x in worst.worst) + ")",
            row.required or "-",
            ("ok" if not row.below else "BELOW") if row.required else "",
        ))
        if row.below:
            failing += 1
    widths = [max(len(line[column]) for line in table) for column in range(len(header))]
    print("\n".join("  ".join(cell.ljust(width) for cell, width in zip(line, widths, strict=True))
                    .rstrip() for line in table), file=out)
    for row in surface_report(scene) if failing else []:
        if not row.below:
            continue
        label = f"surfaces[{row.surface}]" + (f" ({row.name})" if row.name else "")
        named = ", ".join(
            f"{_seam_place(seam)}: gap {seam.gap:.3g}, angle {seam.angle:.3g}°, G2 mismatch "
            f"{seam.mismatch:.3g} at ({', '.join(f'{x:.6g}' for x in seam.worst)})"
            for seam in row.below[:FIRST_BELOW])
        more = (f" and {len(row.below) - FIRST_BELOW} more ({len(row.below)} seams)"
                if len(row.below) > FIRST_BELOW else "")
        print(f"{label}: {row.required} required, below at {named}{more}", file=out)
    return failing
