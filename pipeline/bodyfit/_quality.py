"""How well the fitted poses explain each frame: reprojection, pins, wall penetration."""

from __future__ import annotations

import numpy as np

from pipeline.bodyfit._terms import FitModel, FrameEvidence, point_positions
from pipeline.wall._camera import pinhole

__all__ = ["fit_quality"]


def fit_quality(fm: FitModel, q: np.ndarray, evidence: list[FrameEvidence], torso_px: float) -> dict[str, np.ndarray]:
    """Per frame (N,): ``reprojection_px`` (median over seen landmarks), ``reprojection_rel`` (over
    ``torso_px``), ``pin_error_m`` (worst pinned limb, NaN: none), ``penetration_m`` (deepest landmark
    behind the wall, 0: none); per frame and fitted landmark (N, M): ``landmark_error_px`` (NaN: not
    seen), which landmarks the fit does not follow."""
    data, m = fm.model.createData(), fm.n_landmarks
    out = {k: np.full(len(q), np.nan) for k in ("reprojection_px", "pin_error_m", "penetration_m")}
    out["landmark_error_px"] = np.full((len(q), m), np.nan)
    for k, (qk, ev) in enumerate(zip(q, evidence, strict=True)):
        points = point_positions(fm, data, qk)
        P, contacts = points[:m], points[m : m + 4]
        seen = ev.weight > 0
        if seen.any():
            error = np.linalg.norm(pinhole(ev.K, ev.R, ev.t, P[seen]) - ev.px[seen], axis=1)
            out["landmark_error_px"][k, seen] = error
            out["reprojection_px"][k] = np.median(error)
        pinned = np.isfinite(ev.pins).all(1)
        if pinned.any():
            out["pin_error_m"][k] = np.linalg.norm(contacts[pinned] - ev.pins[pinned], axis=1).max()
        out["penetration_m"][k] = max(0.0, -float((P @ ev.normal - ev.offset).min()))
    out["reprojection_rel"] = out["reprojection_px"] / torso_px
    return out
