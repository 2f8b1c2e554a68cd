"""The pose graph over a moving camera's homographies (``_pose_graph``), on exact cameras (pure arrays, no video)."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.synth import look_at_wall, tilted_plane
from pipeline.wall import apply_homography
from pipeline.wall._chain import Track
from pipeline.wall._pose_graph import GraphOptions, smooth_homographies
from pipeline.wall._pose_graph_factors import GraphProblem, build_factors
from pipeline.wall._solve import fit_anchors, solve_moving

SIZE = (480, 360)
N_FRAMES, KEY_EVERY = 40, 5
MARKER_CENTRES = np.array([[u, v] for u in np.arange(0.5, 8.0, 1.0) for v in (0.6, 2.0, 3.4)])
CORNERS = 0.125 * np.array([[-1, 1], [1, 1], [1, -1], [-1, -1]])  # of a 25 cm marker


def _cameras():
    return [
        look_at_wall([4.0, 1.8, 4.5], yaw_deg=15 - 30 * k / (N_FRAMES - 1), pitch_deg=2 * np.sin(k / 6), f_px=400,
                     size=SIZE)
        for k in range(N_FRAMES)
    ]  # fmt: skip


def _track(image_H_wall: np.ndarray, bad: dict[int, np.ndarray] | None = None) -> Track:
    """One segment rooted at frame 0, every frame linked to the last keyframe (every 5th frame).

    The links are exact, except those of the frames in ``bad``: link @ error (image t -> image of
    its key). As in the tracker, a keyframe's error carries on into the frames tracked from it.
    """
    key = np.array([-1] + [KEY_EVERY * ((t - 1) // KEY_EVERY) for t in range(1, N_FRAMES)])
    root_H = np.zeros((N_FRAMES, 3, 3))
    root_H[0] = np.eye(3)
    for t in range(1, N_FRAMES):
        link = image_H_wall[key[t]] @ np.linalg.inv(image_H_wall[t]) @ (bad or {}).get(t, np.eye(3))
        root_H[t] = root_H[key[t]] @ link
    root_H /= root_H[:, 2:3, 2:3]
    n = N_FRAMES
    return Track(root_H, np.zeros(n, int), np.arange(n), np.full(n, 400), np.full(n, 0.4), key)


def _references(image_H_wall: np.ndarray, rng: np.random.Generator, sigma_px: float, weak: tuple[int, ...] = ()):
    """The corners of the markers wholly in view in each frame, with pixel noise.

    ``weak`` frames keep only their leftmost marker (the others hidden by the climber, say).
    """
    refs = {}
    for t, H in enumerate(image_H_wall):
        corners = [c + CORNERS for c in MARKER_CENTRES]
        seen = [
            uv
            for uv in corners
            if np.all((apply_homography(H, uv) > 5) & (apply_homography(H, uv) < np.array(SIZE) - 5))
        ]
        if t in weak:
            seen = [min(seen, key=lambda uv: apply_homography(H, uv)[:, 0].min())]
        uv = np.vstack(seen)
        refs[t] = (apply_homography(H, uv) + rng.normal(0, sigma_px, (len(uv), 2)), uv)
    return refs


def _max_errors_cm(wall_H: np.ndarray, image_H_wall: np.ndarray) -> np.ndarray:
    w, h = SIZE
    grid = np.stack(np.meshgrid(np.linspace(0, w - 1, 12), np.linspace(0, h - 1, 9)), -1).reshape(-1, 2)
    truth = [apply_homography(np.linalg.inv(H), grid) for H in image_H_wall]
    return np.array(
        [np.linalg.norm(apply_homography(e, grid) - t, axis=1).max() * 100 for e, t in zip(wall_H, truth, strict=True)]
    )


@pytest.fixture(scope="module")
def truth() -> np.ndarray:
    return np.stack([c.image_H_plane(tilted_plane(0.0)) for c in _cameras()])


def _solve(track, refs, **options):
    anchors = fit_anchors(refs, ransac_px=2.0, max_rmse_px=5.0)
    chain = solve_moving(track, anchors, refs, smoothing="none")
    graph = solve_moving(track, anchors, refs, size=SIZE, options=GraphOptions(**options))
    return chain, graph


def test_jacobian_matches_finite_differences(truth):
    rng = np.random.default_rng(0)
    refs = _references(truth, rng, 0.3)
    track = _track(truth, bad={7: np.array([[1, 0.01, 2.0], [0, 1, -1.0], [0, 0, 1]])})
    anchors = fit_anchors(refs, ransac_px=2.0, max_rmse_px=5.0)
    chain = solve_moving(track, anchors, refs, smoothing="none")
    frames = np.arange(N_FRAMES)
    w, h = SIZE
    scale, centre = max(w, h) / 2.0, np.array([(w - 1) / 2.0, (h - 1) / 2.0])
    N = np.array([[1 / scale, 0, -centre[0] / scale], [0, 1 / scale, -centre[1] / scale], [0, 0, 1.0]])
    Q0 = N @ np.linalg.inv(chain.wall_H_image[frames])
    factors = build_factors(
        track, refs, anchors, frames, chain.wall_H_image, Q0, SIZE, reference_sigma_px=0.5, link_floor_px=0.15
    )
    problem = GraphProblem(factors, N_FRAMES, scale, centre)
    x = rng.normal(0, 1e-3, 8 * N_FRAMES)
    J = problem.jacobian(x).toarray()
    eps = 1e-7
    numeric = np.stack(
        [(problem.residuals(x + eps * e) - problem.residuals(x - eps * e)) / (2 * eps) for e in np.eye(len(x))], 1
    )
    assert np.abs(J - numeric).max() < 1e-4 * np.abs(numeric).max()
    assert (factors.b >= 0).sum() > 0 and (factors.b < 0).sum() > 0  # both kinds of factor are there


def test_noisy_references_average_out(truth):
    """Exact links, 0.5 px noise on each frame's references: the graph pools them (2.6x smaller worst error)."""
    chain, graph = _solve(_track(truth), _references(truth, np.random.default_rng(1), 0.5))
    e_chain, e_graph = _max_errors_cm(chain.wall_H_image, truth), _max_errors_cm(graph.wall_H_image, truth)
    assert graph.smoothing["method"] == "pose_graph" and graph.smoothing["converged"]
    assert e_graph.max() < 0.4 * e_chain.max(), (e_graph.max(), e_chain.max())
    assert graph.mapped.all() and (graph.anchor_frame == np.arange(N_FRAMES)).all()


def test_a_frame_with_few_references_is_held_by_its_link(truth):
    """Frame 23 sees one marker (4 corners): alone they put its far side off; its link holds it."""
    refs = _references(truth, np.random.default_rng(2), 0.5, weak=(23,))
    chain, graph = _solve(_track(truth), refs)
    e_chain, e_graph = _max_errors_cm(chain.wall_H_image, truth), _max_errors_cm(graph.wall_H_image, truth)
    assert e_chain[23] > 2.0 and e_graph[23] < 0.5, (e_chain[23], e_graph[23])


def test_bad_links_cannot_throw_their_frames_off(truth):
    """Three links 5-8 px wrong (a slip of the tracker): the robust loss lets each frame's references win.

    Cauchy (the default) gives such a link next to no weight: its frame ends where its own references
    put it (the chain's own fit). A convex loss only bounds a link's pull, which stays large for a
    link as sure of itself as a tracked one: soft_l1 and plain least squares put the frame 5-10 cm off.
    """
    shift = {7: (6.0, -3.0), 18: (-8.0, 0.0), 31: (0.0, 5.0)}
    bad = {t: np.array([[1, 0, dx], [0, 1, dy], [0, 0, 1.0]]) for t, (dx, dy) in shift.items()}
    refs = _references(truth, np.random.default_rng(3), 0.5)
    chain, robust = _solve(_track(truth, bad), refs)
    _, soft = _solve(_track(truth, bad), refs, loss="soft_l1")
    _, plain = _solve(_track(truth, bad), refs, loss="linear")
    frames = list(shift)
    errors = {name: _max_errors_cm(m.wall_H_image, truth) for name, m in
              [("chain", chain), ("robust", robust), ("soft", soft), ("plain", plain)]}  # fmt: skip
    assert robust.smoothing["links_downweighted"] == 3
    assert errors["robust"].max() < 1.0 and (errors["robust"][frames] <= errors["chain"][frames] + 0.25).all(), errors
    assert errors["soft"][frames].min() > 2.0 and errors["plain"][frames].min() > 2.0, errors


def test_fallbacks_keep_the_chain_whole(truth):
    """No links (a track read back from mapping.npz) or no references: the chain's mapping, untouched."""
    refs = _references(truth, np.random.default_rng(4), 0.5)
    track = _track(truth)
    anchors = fit_anchors(refs, ransac_px=2.0, max_rmse_px=5.0)
    chain = solve_moving(track, anchors, refs, smoothing="none")
    unlinked = Track(track.root_H_image, track.segment, track.depth, track.inliers, track.rmse_px)
    kept = solve_moving(unlinked, anchors, refs, size=SIZE)
    assert np.array_equal(kept.wall_H_image, chain.wall_H_image) and "pose_graph_failed" in kept.smoothing
    assert chain.smoothing == {"method": "nearest_anchor"}
    assert np.array_equal(chain.reprojection_error_px, [anchors[t].rmse_px for t in range(N_FRAMES)])
    assert np.array_equal(kept.reprojection_error_px, chain.reprojection_error_px)
    result = smooth_homographies(track, {}, anchors, chain.wall_H_image, chain.mapped, SIZE)
    assert not result.success and result.wall_H_image is chain.wall_H_image


def test_segments_without_references_stay_unmapped(truth):
    """Frames 20.. form a second tracking segment with no reference: NaN and unmapped, as with the chain."""
    refs = {t: r for t, r in _references(truth, np.random.default_rng(5), 0.5).items() if t < 20}
    track = _track(truth)
    segment = np.where(np.arange(N_FRAMES) < 20, 0, 1)
    key = track.key_frame.copy()
    key[20] = -1
    root = track.root_H_image.copy()
    root[20:] = np.stack([truth[20] @ np.linalg.inv(h) for h in truth[20:]])
    split = Track(root / root[:, 2:3, 2:3], segment, track.depth, track.inliers, track.rmse_px, key)
    _, graph = _solve(split, refs)
    assert graph.mapped[:20].all() and not graph.mapped[20:].any() and np.isnan(graph.wall_H_image[20:]).all()
    assert graph.smoothing["method"] == "pose_graph" and graph.smoothing["frames"] == 20


def test_the_smoothing_record_holds_its_time_where_compared_runs_leave_it_out(truth):
    """Two equal runs must have equal data files: the solve's wall time sits under a volatile key."""
    from pipeline.batch._compare import _VOLATILE, _without_volatile

    first = _solve(_track(truth), _references(truth, np.random.default_rng(1), 0.5))[1].smoothing
    second = _solve(_track(truth), _references(truth, np.random.default_rng(1), 0.5))[1].smoothing
    assert "wall_s" in first and "wall_s" in _VOLATILE and "seconds" not in first
    assert _without_volatile(first) == _without_volatile(second)
