"""Orientation along paths (splines.orientation): frames orthonormal and without flips along
a helix and a closed trefoil knot, the knot's frame closing without a jump, Frenet against
the helix's closed form, the RMF's twist against the helix's torsion, banking against a
coordinated turn's ``atan(v² / (r g))``, quaternions against scipy's."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import splines as sp
from splines.orientation import orientation, quaternions
from splines.timing import Motion

RADIUS, PITCH = 2.0, 0.5     # helix (r cos s, r sin s, c s)


def helix() -> sp.Curve:
    s = np.linspace(0, 4 * np.pi, 65)
    # NB: C² (natural), so the Frenet frame is continuous too; the ends are straight.
    return sp.NaturalCubicSpline(np.stack([RADIUS * np.cos(s), RADIUS * np.sin(s),
                                           PITCH * s], 1))


def trefoil() -> sp.Curve:
    s = np.linspace(0, 2 * np.pi, 48, endpoint=False)
    points = np.stack([np.sin(s) + 2 * np.sin(2 * s), np.cos(s) - 2 * np.cos(2 * s),
                       -np.sin(3 * s)], axis=1)
    return sp.NaturalCubicSpline(points, closed=True)


def check_frames(rotations: np.ndarray, curve: sp.Curve, t: np.ndarray) -> None:
    np.testing.assert_allclose(rotations.transpose(0, 2, 1) @ rotations,
                               np.broadcast_to(np.eye(3), rotations.shape), atol=1e-12)
    np.testing.assert_allclose(np.linalg.det(rotations), 1.0, atol=1e-12)
    velocity = curve.evaluate(t, nu=1)
    np.testing.assert_allclose(rotations[:, :, 0],
                               velocity / np.linalg.norm(velocity, axis=1, keepdims=True),
                               atol=1e-12)
    # No flips: between samples 1/64 of a segment apart the normal turns by little.
    steps = np.einsum("ij,ij->i", rotations[1:, :, 1], rotations[:-1, :, 1])
    assert steps.min() > np.cos(np.radians(5))


@pytest.mark.parametrize("mode", ["rmf", "frenet", "up"])
def test_helix_frames_orthonormal_without_flips(mode):
    curve = helix()
    # Frenet is undefined where the natural ends straighten out: only inside for it.
    first = 2 if mode == "frenet" else 0
    t = np.linspace(first, curve.segments - first, 64 * curve.segments + 1)
    check_frames(orientation(curve, t, mode, up=(0, 0, 1)), curve, t)


def test_frenet_normal_of_a_helix_points_at_its_axis():
    curve = helix()
    t = np.linspace(8, 56, 97)             # away from the natural ends
    rotations = orientation(curve, t, "frenet")
    position = curve.evaluate(t)
    inward = -position[:, :2] / np.linalg.norm(position[:, :2], axis=1, keepdims=True)
    np.testing.assert_allclose(rotations[:, :2, 1], inward, atol=2e-3)
    np.testing.assert_allclose(rotations[:, 2, 1], 0.0, atol=2e-3)


def test_rmf_turns_against_frenet_at_the_helix_torsion():
    # The RMF normal turns about the tangent, relative to the Frenet normal, at the rate
    # of the torsion τ = c / (r² + c²) per unit arc length.
    curve = helix()
    t = np.linspace(8, 56, 97)
    rmf, frenet = orientation(curve, t, "rmf"), orientation(curve, t, "frenet")
    angle = np.unwrap(np.arctan2(np.einsum("ij,ij->i", rmf[:, :, 1], frenet[:, :, 2]),
                                 np.einsum("ij,ij->i", rmf[:, :, 1], frenet[:, :, 1])))
    length = sp.analysis.lengths_at_parameters(curve.coefficients(), t)
    slope = np.polyfit(length, angle, 1)[0]
    torsion = PITCH / (RADIUS**2 + PITCH**2)
    np.testing.assert_allclose(abs(slope), torsion, rtol=0.01)


@pytest.mark.parametrize("mode", ["rmf", "frenet", "up"])
def test_trefoil_frames_close_without_a_jump(mode):
    curve = trefoil()
    t = np.linspace(0, curve.segments, 64 * curve.segments + 1)
    rotations = orientation(curve, t, mode, up=(0, 0, 1))
    check_frames(rotations, curve, t)
    np.testing.assert_allclose(rotations[-1], rotations[0], atol=1e-9)
    # The twist per step is spread evenly: the wrap is no bigger a step than the others.
    turn = np.arccos(np.clip(np.einsum("ij,ij->i", rotations[1:, :, 1],
                                       rotations[:-1, :, 1]), -1, 1))
    assert turn.max() < 3 * np.median(turn) + 1e-3


def test_closed_rmf_holonomy_is_taken_out_evenly():
    curve = trefoil()
    t = np.linspace(0, curve.segments, 64 * curve.segments + 1)
    carried, plain, _ = curve.frames(t)     # tangent, and the normal carried from t = 0
    closed = orientation(curve, t)[:, :, 1]
    # The correction about the tangent grows linearly with arc length, from 0 at the start.
    correction = np.unwrap(np.arctan2(np.einsum("ij,ij->i", np.cross(plain, closed), carried),
                                      np.einsum("ij,ij->i", plain, closed)))
    length = sp.analysis.lengths_at_parameters(curve.coefficients(), t)
    np.testing.assert_allclose(correction, correction[-1] * length / length[-1], atol=1e-9)
    assert abs(correction[-1]) > 0.05     # the knot does have a holonomy to take out


def test_banking_into_a_coordinated_turn():
    # A horizontal circle of radius r at constant speed v: lateral acceleration v² / r.
    r, duration, gravity = 10.0, 8.0, 9.81
    s = np.linspace(0, 2 * np.pi, 256, endpoint=False)
    circle = sp.CatmullRomSpline(np.stack([r * np.cos(s), np.zeros_like(s), r * np.sin(s)], 1),
                                 closed=True)
    motion = Motion(circle, duration=duration, speed="constant")
    tau = np.linspace(0, duration, 17)[:-1]
    t, _ = motion.parameter(tau)
    v = 2 * np.pi * r / duration
    expected = np.arctan(v**2 / (r * gravity))
    for max_bank, bank in ((60.0, expected), (10.0, np.radians(10.0))):
        rotations = orientation(circle, t, "up", lateral=motion.lateral_acceleration(tau),
                                gravity=gravity, max_bank=max_bank)
        tilt = np.arccos(np.clip(rotations[:, 1, 1], -1, 1))   # the object's y against +y
        np.testing.assert_allclose(tilt, bank, atol=1e-3)
        # It leans into the turn: its up has a component toward the centre.
        toward_centre = -motion.position(tau) / r
        assert (np.einsum("ij,ij->i", rotations[:, :, 1], toward_centre) > 0).all()
    level = orientation(circle, t, "up")
    np.testing.assert_allclose(level[:, :, 1], np.broadcast_to([0, 1, 0], (16, 3)), atol=1e-12)


def test_quaternions_match_scipy_and_do_not_flip_sign():
    curve = trefoil()
    t = np.linspace(0, curve.segments, 400)
    rotations = orientation(curve, t)
    q = quaternions(rotations)
    theirs = Rotation.from_matrix(rotations).as_quat()          # (x, y, z, w)
    same_side = np.sign(np.einsum("ij,ij->i", q, theirs))[:, None]
    np.testing.assert_allclose(q, theirs * same_side, atol=1e-12)
    np.testing.assert_allclose(Rotation.from_quat(q).as_matrix(), rotations, atol=1e-12)
    assert (np.einsum("ij,ij->i", q[1:], q[:-1]) > 0).all()


def test_bad_orientation_arguments():
    with pytest.raises(ValueError, match="orientation: expected one of rmf, frenet, up"):
        orientation(helix(), [0.0], "spin")
    with pytest.raises(ValueError, match="up: expected 3 finite numbers"):
        orientation(helix(), [0.0], "up", up=(0, 0, 0))
    with pytest.raises(ValueError, match=r"max_bank: expected degrees in \[0, 90\)"):
        orientation(helix(), [0.0], "up", lateral=np.zeros((1, 3)), max_bank=90)
