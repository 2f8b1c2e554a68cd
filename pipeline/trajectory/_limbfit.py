"""Limb IK over the whole path at once: one smooth least-squares fit per limb (step 3 of fig. 4.37).

Per limb, the unknowns are the limb's joint corrections ``d_n = q_spline[n] ⊖ q[n]`` (pinocchio
``difference``) at every sample n; the trunk and root keep their spline values. The body's manifold
Levenberg–Marquardt (:func:`pipeline.body.levenberg_marquardt`, the four limbs as independent
blocks side by side) minimises, over all samples together,

    sum_n |w_c (p_n - t_n)|^2 + |w_wall min(z_n - c, 0)|^2 + |w_h (hinge overshoot)|^2 + |w_p d_n|^2
    + sum_n |w_s (d_{n-1} - 2 d_n + d_{n+1})|^2,

with p_n the contact point and t_n its target (rows without target keep the point off the wall),
z_n the height off the wall of the limb's contact point, knee/ankle or elbow. The last term
(second difference of the correction across samples and across keyposes) keeps q(s) smooth: a
sample-by-sample IK lets the redundant limb drift in its null space and jump back at keyposes.
Deviation from the thesis, which gives no IK details.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import pinocchio as pin
import scipy.sparse as sp
from scipy.interpolate import CubicSpline
from scipy.linalg import solveh_banded
from threadpoolctl import threadpool_limits

from pipeline.body import HINGE_RANGES, BodyModel, Damping, levenberg_marquardt
from pipeline.errors import InputError
from pipeline.route import height_in_front

__all__ = ["LIMB_JOINTS", "LimbWeights", "fit_limbs"]

#: Joints re-solved per limb (RF, LF, RH, LH).
LIMB_JOINTS = (
    ("r_hip", "r_knee", "r_ankle"),
    ("l_hip", "l_knee", "l_ankle"),
    ("r_sc", "r_shoulder", "r_elbow", "r_wrist"),
    ("l_sc", "l_shoulder", "l_elbow", "l_wrist"),
)
#: Frames of each limb kept off the wall besides its contact point.
_LIMB_FRAMES = (("r_knee", "r_ankle"), ("l_knee", "l_ankle"), ("r_elbow",), ("l_elbow",))
_LWA = pin.LOCAL_WORLD_ALIGNED
_MAX_STEP = 0.6  # rad per sample and LM iteration: no jump of a sample into another IK branch


@dataclass(frozen=True)
class LimbWeights:
    """Weights of :func:`fit_limbs`: contact (1/m), wall (1/m), hinge (1/rad), posture and smooth (1/rad)."""

    contact: float = 1000.0
    posture: float = 1.0
    key: float = 10.0  # posture weight at the keyposes: q(s) passes through them
    smooth: float = 30.0
    wall: float = 1000.0
    hinge: float = 100.0
    clearance: float = 0.03
    planes: tuple[np.ndarray, np.ndarray] | None = None  # a wall of several faces (Route.planes); None: z = 0


@dataclass(frozen=True)
class _Limb:
    index: int  # limb order RF, LF, RH, LH
    cols: np.ndarray  # velocity indices of the limb's joints, (nv_l,)
    block: tuple[np.ndarray, np.ndarray]  # np.ix_(cols, cols)
    frames: tuple[int, ...]  # contact frame first, then clearance frames
    hinges: tuple[tuple[int, int, float, float], ...]  # (column in cols, q index, lo, hi)


def _limbs(body: BodyModel) -> list[_Limb]:
    out = []
    for i, (joints, names) in enumerate(zip(LIMB_JOINTS, _LIMB_FRAMES, strict=True)):
        cols = np.concatenate([np.arange(body.idx_v[j].start, body.idx_v[j].stop) for j in joints])
        hinges = tuple(
            (int(np.flatnonzero(cols == body.idx_v[j].start)[0]), body.idx_q[j].start, *HINGE_RANGES[j])
            for j in joints
            if j in HINGE_RANGES
        )
        frames = (body.contact_frame_ids[i], *(body.frame_id(n) for n in names))
        out.append(_Limb(i, cols, np.ix_(cols, cols), frames, hinges))
    return out


def fit_limbs(
    body: BodyModel,
    data: pin.Data,
    q_spline: np.ndarray,
    targets: np.ndarray,
    weights: LimbWeights,
    *,
    is_key: np.ndarray | None = None,
    max_iter: int = 40,
    rtol: float = 1e-6,
    coarse: int = 4,
) -> np.ndarray:
    """Limbs re-solved over the whole path so contact points follow ``targets`` smoothly.

    Solved first on every ``coarse``-th sample (smoothness weight scaled by 1/coarse^2, the same
    continuous problem), the corrections interpolated by cubic splines, then refined on all samples.

    Parameters
    ----------
    q_spline : ndarray, shape (N, nq)
        Spline poses (trunk and root are kept).
    targets : ndarray, shape (N, 4, 3)
        Contact targets, W, m; NaN rows only keep that limb's contact point off the wall.
    is_key : ndarray of bool, shape (N,) or None
        Keypose samples, where the posture weight is ``weights.key`` instead of ``weights.posture``.
    max_iter, rtol : LM iterations per limb and level, and the relative cost decrease that stops them.

    Returns
    -------
    ndarray, shape (N, nq)
        Corrected poses, hinges clamped to ``HINGE_RANGES``.

    Raises
    ------
    InputError
        When the shapes do not match.
    """
    q_spline = np.asarray(q_spline, float)
    n_s = q_spline.shape[0]
    if q_spline.shape != (n_s, body.nq) or targets.shape != (n_s, 4, 3) or n_s < 3:
        raise InputError(
            f"fit_limbs: q_spline {q_spline.shape} and targets {targets.shape} must be (N, {body.nq}) "
            "and (N, 4, 3) with N >= 3 samples"
        )
    w_post = np.where(np.zeros(n_s, bool) if is_key is None else is_key, weights.key, weights.posture)
    with threadpool_limits(1):  # small banded solves: BLAS threads only add overhead
        q = q_spline.copy()
        if coarse > 1 and (n_s - 1) % coarse == 0 and (n_s - 1) // coarse >= 4:
            sub = slice(None, None, coarse)
            w_c = replace(weights, smooth=weights.smooth / coarse**2)
            q_c = _lm(body, data, q_spline[sub].copy(), q_spline[sub], targets[sub], w_c, w_post[sub], max_iter, rtol)
            q = _upsample(body, q_spline, q_c, coarse)
        return _clamp(body, _lm(body, data, q, q_spline, targets, weights, w_post, max_iter, rtol))


def _upsample(body: BodyModel, q_spline: np.ndarray, q_coarse: np.ndarray, coarse: int) -> np.ndarray:
    """Fine poses: the coarse limb corrections (tangent space of the spline poses) by cubic spline."""
    model = body.model
    d = np.stack([pin.difference(model, a, b) for a, b in zip(q_spline[::coarse], q_coarse, strict=True)])
    n = np.arange(q_spline.shape[0])
    d_fine = CubicSpline(n[::coarse], d, axis=0)(n)
    return np.stack([pin.integrate(model, a, v) for a, v in zip(q_spline, d_fine, strict=True)])


def _lm(
    body, data, q, q_spline, targets, weights: LimbWeights, w_post: np.ndarray, max_iter: int, rtol: float
) -> np.ndarray:
    """The shared manifold Levenberg-Marquardt from ``q``, the four limbs as independent blocks."""
    problem = _PathProblem(body, data, _limbs(body), q_spline, targets, weights, w_post)
    return levenberg_marquardt(problem, q, max_iter=max_iter, rtol=rtol).q


@dataclass(frozen=True)
class _PathProblem:
    """All samples of the path; block k = limb k's joints at every sample (see the module docstring)."""

    body: BodyModel
    data: pin.Data
    limbs: list[_Limb]
    q_spline: np.ndarray
    targets: np.ndarray
    weights: LimbWeights
    w_post: np.ndarray

    def linearise(self, q: np.ndarray) -> list[_Lin]:
        return _linearise(self.body, self.data, q, self.q_spline, self.limbs, self.targets, self.weights)

    def cost(self, lin: _Lin) -> float:
        return _cost(lin, self.weights, self.w_post)

    def step(self, lin: _Lin, lam: float, damping: Damping) -> np.ndarray:
        return _clip(_step(lin, self.weights, self.w_post, lam, damping))

    def retract(self, q: np.ndarray, k: int, step: np.ndarray) -> None:
        _apply(self.body, q, self.limbs[k], step)

    def block(self, k: int) -> tuple[slice, np.ndarray]:
        return (slice(None), _qcols(self.body, self.limbs[k]))


def _qcols(body: BodyModel, limb: _Limb) -> np.ndarray:
    return np.concatenate([np.arange(body.idx_q[j].start, body.idx_q[j].stop) for j in LIMB_JOINTS[limb.index]])


def _clip(step: np.ndarray, max_norm: float = _MAX_STEP) -> np.ndarray:
    """Steps (N, nv_l) shortened per sample to at most ``max_norm`` rad (a trust region per sample)."""
    norm = np.linalg.norm(step, axis=1, keepdims=True)
    return step * np.minimum(1.0, max_norm / np.maximum(norm, 1e-12))


def _apply(body: BodyModel, q: np.ndarray, limb: _Limb, step: np.ndarray) -> None:
    v = np.zeros(body.nv)
    for n in range(q.shape[0]):
        v[limb.cols] = step[n]
        q[n] = pin.integrate(body.model, q[n], v)


@dataclass
class _Lin:
    r: np.ndarray  # (N, m) pointwise residual rows
    J: np.ndarray  # (N, m, nv_l)
    d: np.ndarray  # (N, nv_l) correction
    Jd: np.ndarray  # (N, nv_l, nv_l) its Jacobian


def _linearise(body, data, q, q_spline, limbs, targets, w: LimbWeights) -> list[_Lin]:
    """Residual rows and Jacobians per limb at every sample (one pinocchio pass per sample)."""
    model, n_s = body.model, q.shape[0]
    out = [
        _Lin(
            np.zeros((n_s, 3 + len(lb.frames) - 1 + len(lb.hinges))),
            np.zeros((n_s, 3 + len(lb.frames) - 1 + len(lb.hinges), lb.cols.size)),
            np.zeros((n_s, lb.cols.size)),
            np.zeros((n_s, lb.cols.size, lb.cols.size)),
        )
        for lb in limbs
    ]
    for n in range(n_s):
        pin.computeJointJacobians(model, data, q[n])
        pin.updateFramePlacements(model, data)
        d = pin.difference(model, q_spline[n], q[n])
        Jd = pin.dDifference(model, q_spline[n], q[n], pin.ARG1)
        for lb, ln in zip(limbs, out, strict=True):
            _rows(model, data, lb, targets[n, lb.index], q[n], w, ln.r[n], ln.J[n])
            ln.d[n], ln.Jd[n] = d[lb.cols], Jd[lb.block]
    return out


def _rows(model, data, lb: _Limb, target, qn, w: LimbWeights, r, J) -> None:
    """Fill the pointwise rows of one limb at one sample: contact (3), clearance (1 per frame), hinges."""
    Jc = pin.getFrameJacobian(model, data, lb.frames[0], _LWA)[:3, lb.cols]
    p = data.oMf[lb.frames[0]].translation
    if np.isnan(target[0]):
        gap, Jgap = height_in_front(p, Jc, w.planes)
        _one_sided(r, J, 0, gap - w.clearance, Jgap, w.wall)
    else:
        r[:3], J[:3] = w.contact * (p - target), w.contact * Jc
    for k, fid in enumerate(lb.frames[1:], start=3):
        gap, Jgap = height_in_front(
            data.oMf[fid].translation, pin.getFrameJacobian(model, data, fid, _LWA)[:3, lb.cols], w.planes
        )
        _one_sided(r, J, k, gap - w.clearance, Jgap, w.wall)
    for k, (col, iq, lo, hi) in enumerate(lb.hinges, start=len(lb.frames) + 2):
        over = min(qn[iq] - lo, 0.0) + max(qn[iq] - hi, 0.0)
        r[k], J[k, col] = w.hinge * over, w.hinge * (over != 0.0)


def _one_sided(r, J, k, gap, Jrow, weight) -> None:
    if gap < 0.0:
        r[k], J[k] = weight * gap, weight * Jrow


def _cost(ln: _Lin, w: LimbWeights, w_post: np.ndarray) -> float:
    dd = ln.d[:-2] - 2.0 * ln.d[1:-1] + ln.d[2:]
    return float(np.sum(ln.r**2) + np.sum(w_post[:, None] ** 2 * ln.d**2) + w.smooth**2 * np.sum(dd**2))


def _step(ln: _Lin, w: LimbWeights, w_post: np.ndarray, lam: float, damping: Damping) -> np.ndarray:
    """LM step (N, nv_l) of one limb: block-diagonal pointwise terms + banded second-difference term."""
    n_s, m = ln.d.shape
    wp2 = w_post[:, None, None] ** 2
    A = np.einsum("nri,nrj->nij", ln.J, ln.J) + wp2 * np.einsum("nri,nrj->nij", ln.Jd, ln.Jd)
    g = np.einsum("nri,nr->ni", ln.J, ln.r) + wp2[:, :, 0] * np.einsum("nri,nr->ni", ln.Jd, ln.d)
    blocks = sp.bsr_matrix((A, np.arange(n_s), np.arange(n_s + 1)), shape=(n_s * m, n_s * m))
    B = sp.bsr_matrix((ln.Jd, np.arange(n_s), np.arange(n_s + 1)), shape=(n_s * m, n_s * m)).tocsr()
    D = sp.kron(sp.diags([1.0, -2.0, 1.0], [0, 1, 2], shape=(n_s - 2, n_s)), sp.identity(m)).tocsr()
    DB = D @ B
    H = (blocks.tocsr() + w.smooth**2 * (DB.T @ DB)).tocsc()
    g = g.ravel() + w.smooth**2 * (DB.T @ (D @ ln.d.ravel()))
    H = damping.augment(H, lam).tocoo()
    H.sum_duplicates()
    up = 3 * m - 1  # block n couples with n + 2 through the second difference
    ab = np.zeros((up + 1, n_s * m))
    keep = H.row <= H.col
    ab[up + H.row[keep] - H.col[keep], H.col[keep]] = H.data[keep]
    return -solveh_banded(ab, g, check_finite=False).reshape(n_s, m)


def _clamp(body: BodyModel, q: np.ndarray) -> np.ndarray:
    for joint, (lo, hi) in HINGE_RANGES.items():
        sl = body.idx_q[joint]
        q[:, sl] = np.clip(q[:, sl], lo, hi)
    return q
