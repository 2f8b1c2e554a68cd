"""The whole clip fitted by sliding windows: each window starts where the last one left off."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from pipeline.bodyfit._terms import FitModel, FrameEvidence
from pipeline.bodyfit._window import fit_window
from pipeline.progress import track

__all__ = ["BodyFit", "fit_body"]

#: Fixed poses before a window that its acceleration terms see.
_HISTORY = 2


@dataclass(frozen=True)
class BodyFit:
    """q (N, nq) per frame; the solver's evaluations per window."""

    q: np.ndarray
    nfev: list[int]


def fit_body(fm: FitModel, t: np.ndarray, evidence: list[FrameEvidence], q_start: np.ndarray,
             progress: bool = False, q_init: np.ndarray | None = None,
             only: np.ndarray | None = None) -> BodyFit:  # fmt: skip
    """Fit every frame: windows of ``config.window`` frames, keeping ``config.stride`` of each.

    ``q_start`` (N, nq) seeds a frame that no earlier window reached (the first window's frames):
    e.g. the keypose of the contact set seen at that time. ``q_init`` (N, nq), when given, starts
    every frame there instead (a re-fit from an earlier fit); with it, ``only`` (N,) bool limits the
    re-fit to the windows that hold such a frame and the window after each (which joins the re-fitted
    poses to the kept ones); the others keep ``q_init``.
    """
    cfg, n = fm.config, len(t)
    window, stride = min(cfg.window, n), min(cfg.stride, cfg.window)
    q = np.full((n, fm.model.nq), np.nan)
    guess = np.full_like(q, np.nan) if q_init is None else np.array(q_init, float)
    nfev, starts = [], list(range(0, max(n - window, 0) + 1, stride))
    if starts[-1] + window < n:
        starts.append(n - window)
    joined = True
    for s in track(starts, description="body fit") if progress else starts:
        frames = np.arange(s, s + window)
        keep = window if s == starts[-1] else stride
        if q_init is not None and only is not None and joined and not only[frames].any():
            q[s : s + keep] = q_init[s : s + keep]
            nfev.append(0)
            continue
        joined = only is None or not only[frames].any()
        init = guess[frames]
        last = None
        for i, k in enumerate(frames):  # new frames start from the last known pose, else from q_start
            if np.isnan(init[i]).any():
                init[i] = last if last is not None else q_start[k]
            last = init[i]
        fixed = q[max(0, s - _HISTORY) : s]
        fixed = fixed[~np.isnan(fixed).any(1)]
        times = np.concatenate([t[s - len(fixed) : s], t[frames]])
        fit = fit_window(fm, [evidence[k] for k in frames], _normalised(fm, init), fixed, times)
        nfev.append(fit.nfev)
        q[s : s + keep] = fit.q[:keep]
        guess[frames] = fit.q
    return BodyFit(q, nfev)


def _normalised(fm: FitModel, q: np.ndarray) -> np.ndarray:
    return np.array([pin.normalize(fm.model, qk) for qk in q])
