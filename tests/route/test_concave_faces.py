"""Which of an SfM wall's planes the physics takes as faces: concave corners only (issue 17)."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.route import concave_faces

PHI = np.radians(25.0)  # each face's turn, as the synthetic dihedral_sweep scene's


def _book(sign: float, n: int = 400, seed: int = 0) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Two faces X = (u cos φ, v, sign |u| sin φ) meeting on x = 0 (sign +1: an open book, concave;
    -1: an arête, convex), sampled with 5 mm noise: plane normals, offsets (n · X + offset = 0), cloud."""
    rng = np.random.default_rng(seed)
    u, v = rng.uniform(-2.0, 2.0, n), rng.uniform(0.0, 4.0, n)
    cloud = np.stack([u * np.cos(PHI), v, sign * np.abs(u) * np.sin(PHI)], axis=1) + rng.normal(0, 0.005, (n, 3))
    left = np.array([-sign * np.sin(PHI), 0.0, np.cos(PHI)])  # outward, towards the cameras (+z)
    right = np.array([sign * np.sin(PHI), 0.0, np.cos(PHI)])
    return np.array([left, right]), np.zeros(2), cloud


def test_an_open_book_keeps_both_faces():
    normals, offsets, cloud = _book(+1.0)
    assert concave_faces(normals, offsets, np.array([210, 190]), cloud) == (0, [1])
    assert concave_faces(normals, offsets, np.array([190, 210]), cloud) == (1, [0])  # the largest is the wall


def test_an_arete_keeps_only_the_largest_face():
    normals, offsets, cloud = _book(-1.0)
    assert concave_faces(normals, offsets, np.array([210, 190]), cloud) == (0, [])


def test_a_step_between_parallel_planes_is_no_corner():
    rng = np.random.default_rng(1)
    low = np.stack([rng.uniform(-2, 2, 200), rng.uniform(0, 2, 200), np.zeros(200)], axis=1)
    high = np.stack([rng.uniform(-2, 2, 200), rng.uniform(2, 4, 200), np.full(200, 0.3)], axis=1)
    normals = np.array([[0.0, 0.0, 1.0], [0.0, 0.0, 1.0]])
    assert concave_faces(normals, np.array([0.0, -0.3]), np.array([200, 199]), np.vstack([low, high])) == (0, [])


@pytest.mark.parametrize("sign", [+1.0, -1.0])
def test_a_face_with_too_few_points_of_its_own_is_left_out(sign):
    normals, offsets, cloud = _book(sign)
    left_only = cloud[cloud[:, 0] < 0.0]
    assert concave_faces(normals, offsets, np.array([210, 190]), left_only) == (0, [])
