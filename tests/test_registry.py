"""The registry's descriptions of the kinds agree with the kinds themselves.

Code outside ``splines/registry.py`` asks the registry instead of naming kinds
(``tests/test_layout.py`` holds it to that), so what the registry says must be what each
class does: checked here against the curves' own patch structure, constructors and
matrices, and against the textbook matrices typed out independently.
"""

from __future__ import annotations

import inspect

import numpy as np
import pytest

import splines as sp
from splines.registry import KINDS, REGISTRY, basis_for_kind, kind_info

POINTS = np.array([[0.0, 0.0], [1.0, 2.0], [3.0, 2.5], [4.0, 0.5], [6.0, 1.0], [7.0, 3.0],
                   [9.0, 2.0]])


def _curve(name: str) -> sp.Curve:
    extra = {"tangents": np.gradient(POINTS, axis=0)} if kind_info(name).takes("tangents") else {}
    return REGISTRY[name].cls(POINTS, **extra)


@pytest.mark.parametrize("name", list(REGISTRY))
def test_joint_stride_is_keys_per_segment(name: str) -> None:
    curve = _curve(name)  # open: n keys make (n - 1) / stride segments
    assert curve.segments * kind_info(name).joint_stride == len(POINTS) - 1
    assert kind_info(name).handles == (kind_info(name).joint_stride > 1)


@pytest.mark.parametrize("name", list(REGISTRY))
def test_fields_are_the_constructors_keywords(name: str) -> None:
    info = kind_info(name)
    accepted = set(inspect.signature(info.cls).parameters)
    # NB: the scene calls the Kochanek-Bartels keyword "continuity", as the class does
    assert set(info.fields) <= accepted, set(info.fields) - accepted
    for field in ("tangents", "tension", "alpha"):
        assert info.takes(field) == (field in accepted), field


@pytest.mark.parametrize("name", list(REGISTRY))
def test_per_key_fields_hold_one_value_per_key(name: str) -> None:
    info = kind_info(name)
    values = np.linspace(-0.5, 0.5, len(POINTS))
    for field in ("tension", "bias", "continuity"):
        if field not in info.fields:
            continue
        if field in info.per_key:
            curve = info.cls(POINTS, **{field: values})
            got = curve.continuity_parameter if field == "continuity" else getattr(curve, field)
            np.testing.assert_allclose(np.asarray(got)[curve.key_offset:][:len(POINTS)], values)
        else:
            with pytest.raises(ValueError):
                info.cls(POINTS, **{field: values})


def test_each_kinds_basis_is_its_curves_and_the_textbooks() -> None:
    textbook = {
        "hermite": [[2, -2, 1, 1], [-3, 3, -2, -1], [0, 0, 1, 0], [1, 0, 0, 0]],
        "bezier": [[-1, 3, -3, 1], [3, -6, 3, 0], [-3, 3, 0, 0], [1, 0, 0, 0]],
        "b-spline": np.array([[-1, 3, -3, 1], [3, -6, 3, 0], [-3, 0, 3, 0], [1, 4, 1, 0]]) / 6,
        # M_C(s) with s = (1 - t)/2 = 1/2: Catmull-Rom
        "catmull-rom": np.array([[-1, 3, -3, 1], [2, -5, 4, -1], [-1, 0, 1, 0], [0, 2, 0, 0]]) / 2,
    }
    textbook["natural"] = textbook["hermite"]
    textbook["cardinal"] = textbook["catmull-rom"]
    for name, matrix in textbook.items():
        np.testing.assert_allclose(basis_for_kind(name), matrix, atol=1e-15, err_msg=name)
    for name in ("natural", "hermite", "cardinal", "bezier", "b-spline"):
        np.testing.assert_allclose(basis_for_kind(name), _curve(name).basis, atol=1e-15)
    curve = sp.CardinalSpline(POINTS, tension=0.25)
    np.testing.assert_allclose(basis_for_kind("cardinal", tension=0.25), curve.basis, atol=1e-15)
    s = (1 - 0.25) / 2
    np.testing.assert_allclose(basis_for_kind("cardinal", tension=0.25)[1],
                               [2 * s, s - 3, 3 - 2 * s, -s])
    # Kochanek-Bartels in its four-point form: with t = b = c = 0 it is Catmull-Rom
    np.testing.assert_allclose(basis_for_kind("kochanek-bartels"), textbook["catmull-rom"],
                               atol=1e-15)


def test_kinds_table_and_unknown_kind() -> None:
    assert KINDS == {name: info.cls for name, info in REGISTRY.items()}
    assert sp.KINDS is KINDS and sp.basis_for_kind is basis_for_kind
    with pytest.raises(ValueError, match=r"^kind: unknown kind 'nurbs', expected one of natural, "):
        basis_for_kind("nurbs")


def test_the_bezier_kind_is_the_one_with_handles() -> None:
    from splines.registry import BEZIER_KIND

    assert [name for name, info in REGISTRY.items() if info.handles] == [BEZIER_KIND]
    assert kind_info(BEZIER_KIND).cls is sp.BezierSpline
