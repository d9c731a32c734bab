"""The one table of curve kinds: every other place that lists kinds reads it.

Scene validation (which fields a curve of a kind may carry, which end conditions it
takes), the GPU packer (which GLSL evaluation path and where the tangents come from), the
editor (interpolating or approximating; which kinds show ghost tangent handles), the
command line and the tests all read :data:`REGISTRY`. The GLSL kind ids reach the shaders
as defines made from :data:`GPU_PATHS` (``viewer.gl.glsl``), never typed twice.

Examples
--------
>>> from splines.registry import REGISTRY, kind_info
>>> kind_info("cardinal").fields
('closed', 'ends', 'start_tangent', 'end_tangent', 'tension')
>>> [k.name for k in REGISTRY.values() if not k.interpolating]
['bezier', 'b-spline']
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from .basis import BEZIER, BSPLINE, HERMITE, cardinal_matrix, kochanek_bartels_matrix, monomial
from .curve import Curve
from .kinds import (
    BezierSpline,
    BSpline,
    CardinalSpline,
    CatmullRomSpline,
    HermiteSpline,
    KochanekBartelsSpline,
    NaturalCubicSpline,
)

__all__ = [
    "BEZIER_KIND",
    "GPU_PATHS",
    "KINDS",
    "KIND_NAMES",
    "REGISTRY",
    "KindInfo",
    "basis_for_kind",
    "blending_functions",
    "gpu_path",
    "kind_info",
]

#: The evaluation paths of the tessellation stages (``KIND_<name>`` defines in GLSL):
#: which basis matrix and which geometry the control stage assembles.
#:
#: - ``BEZIER``, ``BSPLINE``, ``CARDINAL``: G is the patch's four keys.
#: - ``HERMITE``: G = two keys and their tangents, read from the key buffer.
#: - ``KOCHANEK_BARTELS``, ``CATMULL_ROM``: G = two keys and tangents computed on the GPU
#:   from the neighbouring keys by the kind's rule (explicit keys take the buffer's).
GPU_PATHS: dict[str, int] = {
    "BEZIER": 0,
    "BSPLINE": 1,
    "CARDINAL": 2,
    "HERMITE": 3,
    "KOCHANEK_BARTELS": 4,
    "CATMULL_ROM": 5,
}

_END_FIELDS = ("ends", "start_tangent", "end_tangent")
_HERMITE_ENDS = ("natural", "clamped")


@dataclass(frozen=True)
class KindInfo:
    """One kind of curve, as every part of the program needs to know it.

    Attributes
    ----------
    name : str
        As in scene files and on the command line.
    cls : type
        The :class:`splines.Curve` subclass.
    fields : tuple of str
        Scene-file fields a curve of this kind may carry, beside the ones every curve has
        (kind, points, color, width, name, min_continuity).
    ends : tuple of str
        End conditions of an open curve (``ends=``); the first is the default.
    gpu_path : str
        Key of :data:`GPU_PATHS`: the evaluation path in the tessellation stages.
    tangents : {"keys", "cpu", "gpu"}
        Where the segment's geometry comes from: ``"keys"``, the four keys themselves;
        ``"cpu"``, Hermite tangents computed here (a global solve, or given by the user)
        and uploaded per key; ``"gpu"``, Hermite tangents computed on the GPU from the
        neighbouring keys (only the open ends' come from the CPU).
    interpolating : bool
        The curve passes through its keys.
    ghost_handles : bool
        The editor shows tangent handles for it that convert it to Hermite when dragged.
    basis : callable
        ``basis(tension, bias, continuity)`` → the kind's 4×4 matrix ``M`` (the parameters
        a kind does not have are ignored).
    surface : bool
        It can be a direction of a tensor-product :class:`splines.Surface`: its geometry
        comes from its keys alone (linearly), so it applies to every row of a net.
    joint_stride : int
        Keys from one joint to the next: 3 for Bezier (joint, handle, handle; ``3k + 1``
        points), 1 for kinds whose every key is a joint.
    per_key : tuple of str
        Fields that may hold one value per key (Kochanek-Bartels' ``tension``, ``bias``,
        ``continuity``).
    """

    name: str
    cls: type[Curve]
    fields: tuple[str, ...]
    ends: tuple[str, ...]
    gpu_path: str
    tangents: str
    interpolating: bool
    ghost_handles: bool
    basis: Callable[[float, float, float], np.ndarray]
    surface: bool = True
    joint_stride: int = 1
    per_key: tuple[str, ...] = ()

    def takes(self, field: str) -> bool:
        """Whether a curve of this kind may carry scene field ``field``.

        Examples
        --------
        >>> kind_info("hermite").takes("tangents"), kind_info("natural").takes("tangents")
        (True, False)
        """
        return field in self.fields

    @property
    def handles(self) -> bool:
        """Keys between joints are handles (Bezier): a joint moves, splits and goes with
        its two handles."""
        return self.joint_stride > 1

    @property
    def gpu_id(self) -> int:
        """The GLSL ``KIND_*`` id of :attr:`gpu_path`."""
        return GPU_PATHS[self.gpu_path]


def _constant(matrix: np.ndarray) -> Callable[[float, float, float], np.ndarray]:
    return lambda tension, bias, continuity: matrix.copy()


def _cardinal(tension: float, bias: float, continuity: float) -> np.ndarray:
    return cardinal_matrix((1.0 - tension) / 2.0)


def _catmull_rom(tension: float, bias: float, continuity: float) -> np.ndarray:
    return cardinal_matrix(0.5)


#: Kind name → :class:`KindInfo`, in the order the program lists kinds.
REGISTRY: dict[str, KindInfo] = {
    info.name: info
    for info in (
        KindInfo("natural", NaturalCubicSpline, ("closed", *_END_FIELDS), _HERMITE_ENDS,
                 "HERMITE", "cpu", True, True, _constant(HERMITE)),
        KindInfo("hermite", HermiteSpline, ("closed", "tangents", "tangents_in", "tangents_out"),
                 _HERMITE_ENDS, "HERMITE", "cpu", True, False, _constant(HERMITE),
                 surface=False),
        KindInfo("cardinal", CardinalSpline, ("closed", *_END_FIELDS, "tension"), _HERMITE_ENDS,
                 "CARDINAL", "keys", True, True, _cardinal),
        KindInfo("catmull-rom", CatmullRomSpline, ("closed", *_END_FIELDS, "alpha"),
                 _HERMITE_ENDS, "CATMULL_ROM", "gpu", True, True, _catmull_rom),
        KindInfo("kochanek-bartels", KochanekBartelsSpline,
                 ("closed", *_END_FIELDS, "tension", "bias", "continuity"), _HERMITE_ENDS,
                 "KOCHANEK_BARTELS", "gpu", True, True, kochanek_bartels_matrix,
                 per_key=("tension", "bias", "continuity")),
        KindInfo("bezier", BezierSpline, ("closed",), (), "BEZIER", "keys", False, False,
                 _constant(BEZIER), joint_stride=3),
        KindInfo("b-spline", BSpline, ("closed", "ends"), ("natural", "open"), "BSPLINE",
                 "keys", False, False, _constant(BSPLINE)),
    )
}  # fmt: skip

#: Kind names (as in scene files and on the command line) → classes.
KINDS: dict[str, type[Curve]] = {name: info.cls for name, info in REGISTRY.items()}

#: The kind whose keys are cubic Bezier control points: the form every kind converts to
#: exactly (``to_bezier``), and the one a patch set of a surface is written in.
BEZIER_KIND = "bezier"

#: Kind names in registry order.
KIND_NAMES: tuple[str, ...] = tuple(REGISTRY)


def kind_info(name: str) -> KindInfo:
    """The registry entry of a kind name; ValueError naming the choices otherwise.

    Examples
    --------
    >>> kind_info("bezier").gpu_id
    0
    """
    info = REGISTRY.get(name)
    if info is None:
        raise ValueError(f"kind: unknown kind {name!r}, expected one of {', '.join(KIND_NAMES)}")
    return info


def basis_for_kind(
    kind: str, *, tension: float = 0.0, bias: float = 0.0, continuity: float = 0.0
) -> np.ndarray:
    """The 4×4 basis matrix of a kind named as in scene files.

    For the Hermite-form kinds (``hermite``, ``natural``) the geometry is two points and
    two tangents; ``kochanek-bartels`` is given in its four-point form
    (:func:`splines.basis.kochanek_bartels_matrix`), ``catmull-rom`` as ``M_C(1/2)``.

    Examples
    --------
    >>> basis_for_kind("cardinal", tension=0.0)[0]   # M_C(1/2): Catmull-Rom
    array([-0.5,  1.5, -1.5,  0.5])
    """
    return kind_info(kind).basis(tension, bias, continuity)


def blending_functions(kind_or_curve: str | Curve, u: ArrayLike, **parameters: float) -> np.ndarray:
    """The blending functions, the columns of ``U · M``, at parameters ``u``: ``(len(u), 4)``.

    ``kind_or_curve`` is a kind name (with ``tension=``, ``bias=``, ``continuity=`` where the
    kind has them) or a curve, whose own ``basis`` is used.

    Examples
    --------
    >>> blending_functions("hermite", [0.0, 1.0])   # H0..H3 at the ends
    array([[1., 0., 0., 0.],
           [0., 1., 0., 0.]])
    """
    if isinstance(kind_or_curve, str):
        matrix = basis_for_kind(kind_or_curve, **parameters)
    else:
        if parameters:
            raise ValueError("blending_functions: parameters are taken from the curve itself")
        matrix = kind_or_curve.basis
    return monomial(u) @ matrix


def gpu_path(curve: Any) -> str:
    """The evaluation path a particular curve takes on the GPU.

    Uniform Catmull-Rom (α = 0) is cardinal with s = 1/2, so it takes the cheaper
    ``CARDINAL`` path (G = the four keys) instead of computing tangents per patch.

    Examples
    --------
    >>> import splines as sp
    >>> gpu_path(sp.CatmullRomSpline([[0, 0], [1, 1], [2, 0]])), gpu_path(
    ...     sp.CatmullRomSpline([[0, 0], [1, 1], [2, 0]], alpha=0.5))
    ('CARDINAL', 'CATMULL_ROM')
    """
    info = kind_info(curve.kind)
    if info.name == "catmull-rom" and float(curve.alpha) == 0.0:
        return "CARDINAL"
    return info.gpu_path
