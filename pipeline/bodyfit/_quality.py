"""How well the fitted poses explain each frame: reprojection, pins, wall penetration."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from pipeline.bodyfit._terms import FitModel, FrameEvidence

__all__ = ["fit_quality"]


def fit_quality(fm: FitModel, q: np.ndarray, evidence: list[FrameEvidence], torso_px: float) -> dict[str, np.ndarray]:
    """Per frame (N,): ``reprojection_px`` (median over seen landmarks), ``reprojection_rel`` (over
    ``torso_px``), ``pin_error_m`` (worst pinned limb, NaN: none), ``penetration_m`` (deepest landmark
    behind the wall, 0: none)."""
    data = fm.model.createData()
    n = len(q)
    out = {k: np.full(n, np.nan) for k in ("reprojection_px", "pin_error_m", "penetration_m")}
    for k, (qk, ev) in enumerate(zip(q, evidence, strict=True)):
        pin.framesForwardKinematics(fm.model, data, qk)
        P = np.array([data.oMf[f].translation for f in fm.landmark_frames])
        seen = ev.weight > 0
        if seen.any():
            x = (P[seen] @ ev.R.T + ev.t) @ ev.K.T
            px = x[:, :2] / x[:, 2:3]
            out["reprojection_px"][k] = np.median(np.linalg.norm(px - ev.px[seen], axis=1))
        pinned = np.isfinite(ev.pins).all(1)
        if pinned.any():
            pc = np.array([data.oMf[f].translation for f in fm.contact_frames])[pinned]
            out["pin_error_m"][k] = np.linalg.norm(pc - ev.pins[pinned], axis=1).max()
        out["penetration_m"][k] = max(0.0, -float((P @ ev.normal - ev.offset).min()))
    out["reprojection_rel"] = out["reprojection_px"] / torso_px
    return out
