"""Joint smoothing of a moving camera's per-frame homographies: a pose graph, solved robustly.

The chain (``_chain.anchor_chain``) maps each frame through *one* anchor: its own reference fit if it
has one, else the nearest anchor's through the tracking links. A frame whose own references are
weak (two markers, one of them half hidden by the climber or smeared by motion blur) then jumps,
and so does a frame past a bad link. Here every frame's homography is a variable, tied to

- its references (marker corners, hand-given points seen in it): the wall point's projection
  against the detected pixel, ``reference_sigma_px``;
- its tracking link t -> key (the keyframe it was matched against): a grid of wall points seen by
  both frames, projected into the key directly and through the link, with the link's own
  uncertainty ``hypot(rmse_px * sqrt(8 / inliers), link_floor_px)``,

and all of them are solved together, with a robust loss on each point factor's 2D residual
(``cauchy``, ``f_scale`` standard deviations): a frame's pose comes from its own references and
those of the frames it is tracked to, and a link or a corner that disagrees with the rest gets
next to no weight, so it cannot throw its frame off. Cauchy, not soft_l1 or Huber: a convex loss
only bounds a factor's pull, at ``f_scale / sigma``, which for a link as sure of itself as a
tracked one (0.15 px) is still the pull of dozens of marker corners: three links 5-8 px wrong put
their frames 5-10 cm off with soft_l1, under 1 cm with Cauchy (``tests/wall/test_pose_graph.py``).
Cauchy is not convex: the solve starts from the chain, and with references in the frames it
ends at the right minimum (for the limit where they are far apart, see below).

Solver: iteratively reweighted Levenberg-Marquardt on the sparse normal equations, each step a
direct sparse solve (SuperLU). ``scipy.optimize.least_squares`` with the same sparse Jacobian
took 2 s on ``pan_tall`` (342 frames, references every 25th): its sparse trust-region step is
LSMR, which crawls along the long chains of links between references; its exact step needs the
Jacobian dense (11 000 x 2 736).

Parameterisation: the 8-dof homography of each frame, as a correction of the chain's, ``image_H_wall
= N^-1 (I + D(δ)) N image_H_wall_0`` (δ the 8 free entries of D, N the pixels centred and scaled by
half the longest side: δ is dimensionless and small). Not a 6-dof camera pose: the stage does not
know the intrinsics (``_camera.py`` estimates the focal length from these very homographies, later),
a zoom or a lens's distortion change them, and the links the tracker measures are homographies.

Limit: each frame has one link, so the links form a tree. Between references far apart a bad link
cannot be told from the good ones around it (no loop to outvote it); the graph then spreads the
disagreement over the links between the reference frames or puts it on one (see the README).

The Jacobian is analytic and sparse (each residual depends on one or two frames): the solve takes
~0.1 s for 150 frames of a marker pan, ~0.25 s for ``pan_tall``'s 342 (see the README).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from pipeline.wall._chain import Track
from pipeline.wall._homography import HomographyFit
from pipeline.wall._pose_graph_factors import GraphProblem, build_factors, corrections
from pipeline.wall._references import Correspondences
from pipeline.wall._robust_lm import robust_levenberg_marquardt

__all__ = ["GraphOptions", "Smoothed", "smooth_homographies"]


@dataclass(frozen=True)
class GraphOptions:
    """Noise model and robust loss of the pose graph (standard deviations in pixels).

    ``loss``: ``cauchy`` (default), ``soft_l1``, ``huber`` or ``linear`` (plain least squares).
    """

    reference_sigma_px: float = 0.5
    link_floor_px: float = 0.15
    loss: Literal["cauchy", "soft_l1", "huber", "linear"] = "cauchy"
    f_scale: float = 3.0  # in standard deviations: beyond it a factor's weight falls off (as 1 / r^2 for cauchy)
    max_steps: int = 50  # Levenberg-Marquardt steps at most


@dataclass(frozen=True)
class Smoothed:
    """The pose graph's result: ``wall_H_image`` (N, 3, 3) (NaN outside ``solved``) or a reason it failed."""

    success: bool
    wall_H_image: np.ndarray  # noqa: N815
    info: dict = field(default_factory=dict)


def smooth_homographies(
    track: Track,
    refs: Correspondences,
    anchors: dict[int, HomographyFit],
    initial_wall_H: np.ndarray,
    solved: np.ndarray,
    size: tuple[int, int],
    options: GraphOptions | None = None,
) -> Smoothed:
    """Solve the pose graph over the frames ``solved`` (N,) bool, starting from ``initial_wall_H`` (N, 3, 3).

    ``solved`` must hold whole tracking segments that each contain a successful anchor (the chain's
    ``mapped``): the references fix every segment's gauge. ``anchors``' inlier masks drop a
    reference fit's RANSAC outliers; frames whose own fit failed still give their points.
    Returns a failed :class:`Smoothed` (the caller keeps the chain) when there is nothing to solve
    or the solver fails.
    """
    options = options or GraphOptions()
    start = time.perf_counter()
    if track.key_frame is None:
        return Smoothed(False, initial_wall_H, {"reason": "the track has no links (read back from mapping.npz)"})
    frames = np.flatnonzero(solved)
    column = np.full(len(solved), -1)
    column[frames] = np.arange(len(frames))
    w, h = size
    scale, centre = max(w, h) / 2.0, np.array([(w - 1) / 2.0, (h - 1) / 2.0])
    N = np.array([[1 / scale, 0, -centre[0] / scale], [0, 1 / scale, -centre[1] / scale], [0, 0, 1.0]])
    try:
        Q0 = N @ np.linalg.inv(initial_wall_H[frames])  # wall -> normalised pixels, per solved frame
        factors = build_factors(
            track, refs, anchors, column, initial_wall_H, Q0, size,
            reference_sigma_px=options.reference_sigma_px, link_floor_px=options.link_floor_px,
        )  # fmt: skip
        if factors is None:
            return Smoothed(False, initial_wall_H, {"reason": "no reference points in the tracked frames"})
        problem = GraphProblem(factors, len(frames), scale, centre)
        x0 = np.zeros(8 * len(frames))
        fit = robust_levenberg_marquardt(
            problem, x0, loss=options.loss, f_scale=options.f_scale, max_steps=options.max_steps
        )
        inverse = np.linalg.inv(np.linalg.inv(N) @ corrections(fit.x) @ Q0)
    except (ValueError, RuntimeError, np.linalg.LinAlgError) as error:
        return Smoothed(False, initial_wall_H, {"reason": f"solver failed: {error}"})
    if not np.all(np.isfinite(inverse)):
        return Smoothed(False, initial_wall_H, {"reason": "solver failed: non-finite homographies"})
    wall_H = np.full_like(initial_wall_H, np.nan)
    wall_H[frames] = inverse / inverse[:, 2:3, 2:3]
    info = problem.diagnostics(fit, x0)
    info["wall_s"] = round(time.perf_counter() - start, 4)  # a time, left out when runs are compared
    return Smoothed(True, wall_H, info)
