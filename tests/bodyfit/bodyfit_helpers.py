"""Evidence for the body fit made from a synthetic scene's truth body (the tests' "pose model")."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from pipeline.bodyfit import BodyFitConfig
from pipeline.bodyfit._evidence import frame_evidence
from pipeline.wall._camera import WallCameras


def truth_evidence(fm, seen_by, z, frames: slice, noise_px: float, seed: int, config: BodyFitConfig):
    """(q, evidence, seen) of ``z``'s frames (a scene's truth.npz): the landmarks of the truth body
    where ``seen_by`` places them, projected through the renderer's cameras with Gaussian pixel noise,
    as ``fm`` reads them; the truth's contacts as pins."""
    data, q = seen_by.model.createData(), z["q"][frames]
    n, rng = len(q), np.random.default_rng(seed)
    lm = np.zeros((n, 33, 3))
    R, t, K = z["camera_R_world"][frames], z["camera_t_world"][frames], z["K"]
    for k in range(n):
        pin.framesForwardKinematics(seen_by.model, data, q[k])
        P = np.array([data.oMf[f].translation for f in seen_by.landmark_frames])
        x = (P @ R[k].T + t[k]) @ K.T
        lm[k, fm.landmark_index, :2] = x[:, :2] / x[:, 2:3] + noise_px * rng.standard_normal((len(P), 2))
        lm[k, fm.landmark_index, 2] = 1.0
    cams = WallCameras(np.broadcast_to(K, (n, 3, 3)), R, t, np.ones(n, bool), False)
    pins = np.where(z["in_contact"][frames][..., None], z["contacts_W"][frames], np.nan)
    evidence, seen = frame_evidence(fm, lm, None, cams, pins, np.array([0.0, 0.0, 1.0]), 0.0, config)
    return q, evidence, seen
