"""Finding a climber the person detector misses, with the landmark model itself.

BlazePose's detector boxes a *face*; a climber filmed from behind, small in a tall frame, often
has none it can see (``cypher.mp4``: nobody found in its first 95 frames). The landmark model
does not need the face: run on a region of interest that holds the body, it finds it. So, while
nobody is found, a grid of square ROIs (three sizes, 30-65 % of the frame height, half-overlapping)
is tried and the best pose kept: the highest presence score among those whose hands and feet
it sees (mean visibility of the four limb joints at least ``MIN_LIMB_VISIBILITY``). On the empty
wall of ``cypher.mp4`` (its right part, cropped) the best presence scores reach 0.86 with limb
visibilities of 0.36 at most; on the climber 0.9999 and 0.87-0.91.
"""

from __future__ import annotations

import numpy as np

from pipeline.pose2d._geometry import Roi
from pipeline.pose2d._limbs import LIMB_JOINTS
from pipeline.pose2d._models import LandmarkResult, PoseModels, estimate_landmarks

__all__ = ["MIN_LIMB_VISIBILITY", "SEARCH_SIZES", "search_grid", "search_person"]

#: ROI sides tried, as fractions of the frame height.
SEARCH_SIZES = (0.3, 0.45, 0.65)
#: A pose found by the search counts only if it sees the limbs this well (mean joint visibility).
MIN_LIMB_VISIBILITY = 0.5


def search_grid(width: int, height: int) -> list[Roi]:
    """Upright square ROIs covering a ``width`` x ``height`` frame at each of :data:`SEARCH_SIZES`,
    half-overlapping."""
    out = []
    for frac in SEARCH_SIZES:
        side = frac * height
        for cy in np.arange(side / 2, height - side / 4, side / 2):
            for cx in np.arange(side / 4, width - side / 4 + 1e-9, side / 2):
                out.append(Roi(float(cx), float(cy), float(side), 0.0))
    return out


def search_person(
    models: PoseModels, image: np.ndarray, *, min_score: float, near: tuple[np.ndarray, float] | None = None
) -> LandmarkResult | None:
    """The best pose found on the :func:`search_grid` of a BGR image, or None; with ``near``
    ``(hip centre px, radius px)``, only poses whose hip centre lies within it."""
    h, w = image.shape[:2]
    best, best_score = None, -1.0
    for roi in search_grid(w, h):
        res = estimate_landmarks(models, image, roi)
        if res.score < min_score or float(np.mean(res.visibility[list(LIMB_JOINTS)])) < MIN_LIMB_VISIBILITY:
            continue
        if near is not None and np.linalg.norm(res.aux_xy[0] - near[0]) > near[1]:
            continue
        if res.score > best_score:
            best, best_score = res, res.score
    return best
