"""The fitted motion on a regular time grid, as the dynamics' finite differences need it."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from pipeline.body import BodyModel

__all__ = ["regular_motion"]


def regular_motion(body: BodyModel, t: np.ndarray, q: np.ndarray, observed: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:  # fmt: skip
    """``(t_reg, q_reg, observed_reg)``: q (N, nq) at times ``t`` (N,) resampled every median step.

    Each regular time lies between two frames and is interpolated on the configuration manifold;
    a regular sample counts as observed when both frames around it are. Regularly timed input
    comes back unchanged (to rounding).
    """
    dt = float(np.median(np.diff(t)))
    n = int(np.floor((t[-1] - t[0]) / dt + 1e-6)) + 1
    t_reg = t[0] + dt * np.arange(n)
    j = np.clip(np.searchsorted(t, t_reg, side="right") - 1, 0, len(t) - 2)
    u = np.clip((t_reg - t[j]) / (t[j + 1] - t[j]), 0.0, 1.0)
    q_reg = np.array([pin.interpolate(body.model, q[a], q[a + 1], float(w)) for a, w in zip(j, u, strict=True)])
    return t_reg, q_reg, observed[j] & observed[j + 1]
