"""fit_homography: exact on exact points, robust to an outlier, fails with a reason."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.wall import apply_homography, fit_homography

IMAGE_H_WALL = np.array([[210.0, 15.0, 40.0], [-8.0, -190.0, 600.0], [0.01, 0.03, 1.0]])


def _points(n: int, seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    uv = np.random.default_rng(seed).uniform(0, 3, (n, 2))
    return apply_homography(IMAGE_H_WALL, uv), uv


def test_four_points_fit_exactly_and_inverse_undoes():
    px, uv = _points(4)
    fit = fit_homography(px, uv)
    assert fit and fit.H.shape == (3, 3) and fit.H[2, 2] == 1.0
    assert apply_homography(fit.H, px) == pytest.approx(uv, abs=1e-6)
    assert apply_homography(np.linalg.inv(fit.H), uv) == pytest.approx(px, abs=1e-4)
    assert fit.rmse_px < 1e-4 and fit.n_inliers == 4


def test_ransac_rejects_an_outlier():
    px, uv = _points(12)
    px[3] += [40.0, -25.0]
    fit = fit_homography(px, uv, ransac_px=1.0)
    assert fit and not fit.inliers[3] and fit.n_inliers == 11
    assert np.linalg.inv(fit.H) / np.linalg.inv(fit.H)[2, 2] == pytest.approx(IMAGE_H_WALL, rel=1e-6)


@pytest.mark.parametrize(
    ("px", "uv", "reason"),
    [
        (np.zeros((3, 2)), np.zeros((3, 2)), "at least 4"),
        (np.arange(8.0).reshape(4, 2), np.arange(8.0).reshape(4, 2), "collinear"),
    ],
)
def test_failures_carry_a_reason(px, uv, reason):
    fit = fit_homography(px, uv)
    assert not fit and reason in fit.reason and np.isnan(fit.H).all()


def test_too_large_error_fails():
    px, uv = _points(8)
    px += np.random.default_rng(1).normal(0, 3.0, px.shape)
    fit = fit_homography(px, uv, ransac_px=50.0, max_rmse_px=0.5)
    assert not fit and "exceeds" in fit.reason


def test_shapes_are_checked():
    with pytest.raises(ValueError, match=r"\(N, 2\)"):
        fit_homography(np.zeros((4, 2)), np.zeros((5, 2)))
    with pytest.raises(ValueError, match="points"):
        apply_homography(np.eye(3), np.zeros((4, 3)))
