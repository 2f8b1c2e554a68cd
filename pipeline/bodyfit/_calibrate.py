"""Where the pose model marks each landmark on this climber: per-clip offsets from the body model's points.

BlazePose's landmarks are not the body model's points (its shoulder sits above the joint centre,
its knuckles nearer the wrist, its toe above the sole), and by how much depends on the detector,
the clothing and the climber. With the clip's poses fitted, a landmark's constant offset ``d`` in
the frame of the body it sits on explains its pixels best where, over every frame that sees it,
``Σ w² Jᵀ J d = Σ w² Jᵀ r`` (``r`` the pixel residual, ``J`` the projection's derivative along that
body's axes, ``w`` the landmark's weight, each residual capped at ``robust_scale`` sigmas); a
left landmark and its right partner share one offset, mirrored (x -> -x), and a Gaussian prior of
``landmark_offset_sigma_m`` keeps what the frames do not fix (mostly the depth along the camera ray)
near the body model's point.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from pipeline.bodyfit._terms import FitModel, FrameEvidence

__all__ = ["landmark_offsets"]

_MIRROR = np.diag([-1.0, 1.0, 1.0])


def landmark_offsets(fm: FitModel, q: np.ndarray, evidence: list[FrameEvidence], prior: np.ndarray) -> np.ndarray:
    """(M, 3) m: each landmark's offset from its body-model point, in its body's frame.

    ``fm`` places the landmarks already ``prior`` (M, 3) from their points (the last estimate);
    ``q`` (N, nq) are poses fitted with ``fm`` to ``evidence``. Returns the new total offsets.
    """
    cfg, data, m = fm.config, fm.model.createData(), fm.n_landmarks
    normal = np.zeros((m, 3, 3))
    rhs = np.zeros((m, 3))
    for qk, ev in zip(q, evidence, strict=True):
        seen = np.flatnonzero(ev.weight > 0)
        if not len(seen):
            continue
        pin.framesForwardKinematics(fm.model, data, qk)
        f = np.array([ev.K[0, 0], ev.K[1, 1]])
        for i in seen:
            placement = data.oMf[fm.landmark_frames[i]]
            xc = ev.R @ placement.translation + ev.t
            z = max(xc[2], 1e-3)
            uv = f * xc[:2] / z + ev.K[:2, 2]
            J = (f[:, None] / z) * (np.eye(2, 3) - np.outer(xc[:2] / z, [0.0, 0.0, 1.0])) @ ev.R @ placement.rotation
            r = ev.px[i] - uv
            w = ev.weight[i]
            cap = min(1.0, cfg.robust_scale / max(w * float(np.linalg.norm(r)), 1e-12))  # soft outliers
            normal[i] += cap * w**2 * J.T @ J
            rhs[i] += cap * w**2 * J.T @ r
    index = [int(i) for i in fm.landmark_index]
    ridge = np.eye(3) / cfg.landmark_offset_sigma_m**2
    out = prior.copy()
    for row, i in enumerate(index):
        partner = i + 1 if i % 2 else i - 1  # left landmarks have odd indices, their right partners the next
        A, b = normal[row], rhs[row]
        if i != 0 and partner in index:
            p = index.index(partner)
            A, b = A + _MIRROR @ normal[p] @ _MIRROR, b + _MIRROR @ rhs[p]
        # the step d from the current placement: prior on the total (prior + d) about the model's point
        out[row] = prior[row] + np.linalg.solve(A + ridge, b - ridge @ prior[row])
    return out
