"""splines — the numpy (float64) reference of splineview's cubic curves.

Every kind is the matrix form ``P(u) = U · M · G`` per segment: ``basis`` is ``M``,
``geometry()`` is ``G``; see :mod:`splines.basis` for the matrices.

Examples
--------
>>> import splines as sp
>>> c = sp.CatmullRomSpline([[0, 0], [1, 2], [3, 2], [4, 0]])
>>> c.segments, c.sample(per_segment=8).shape
(3, (25, 2))
"""

from .analysis import Joint, convex_hull
from .basis import (
    BEZIER,
    BSPLINE,
    HERMITE,
    POWER_TO_BEZIER,
    cardinal_matrix,
    kochanek_bartels_matrix,
    monomial,
)
from .bpt import parse_bpt, read_bpt
from .construct import circle, extrude, loft, revolve, sweep
from .curve import Curve
from .fitting import FIT_KINDS, fit, simplify
from .kinds import (
    BezierSpline,
    BSpline,
    CardinalSpline,
    CatmullRomSpline,
    HermiteSpline,
    KochanekBartelsSpline,
    NaturalCubicSpline,
)
from .registry import KINDS, REGISTRY, KindInfo, basis_for_kind, blending_functions, kind_info
from .surface import (
    RationalBezierCurve,
    Seam,
    Surface,
    bezier_operator,
    bezier_patch_points,
    patch_set_seams,
    seam_curves,
    surface_kinds,
)
from .surgery import (
    curvature,
    curvature_vectors,
    insert_key,
    split_bezier,
    to_bezier_spline,
    to_hermite,
)
from .tessellate import Mesh, surface_mesh

__all__ = [
    "BEZIER",
    "BSPLINE",
    "FIT_KINDS",
    "HERMITE",
    "KINDS",
    "REGISTRY",
    "KindInfo",
    "POWER_TO_BEZIER",
    "BSpline",
    "Mesh",
    "RationalBezierCurve",
    "Seam",
    "Surface",
    "bezier_operator",
    "bezier_patch_points",
    "circle",
    "extrude",
    "loft",
    "parse_bpt",
    "patch_set_seams",
    "read_bpt",
    "revolve",
    "seam_curves",
    "surface_kinds",
    "surface_mesh",
    "sweep",
    "BezierSpline",
    "CardinalSpline",
    "CatmullRomSpline",
    "Curve",
    "HermiteSpline",
    "Joint",
    "KochanekBartelsSpline",
    "NaturalCubicSpline",
    "basis_for_kind",
    "blending_functions",
    "cardinal_matrix",
    "convex_hull",
    "fit",
    "curvature",
    "curvature_vectors",
    "insert_key",
    "split_bezier",
    "to_bezier_spline",
    "to_hermite",
    "kind_info",
    "kochanek_bartels_matrix",
    "monomial",
    "simplify",
]
