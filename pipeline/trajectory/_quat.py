"""Unit-quaternion helpers (pinocchio order x, y, z, w) and the SQUAD cubic spline (shortest/longest path)."""

from __future__ import annotations

import numpy as np

__all__ = ["qexp", "qinv", "qlog", "qmul", "slerp", "squad"]


def qmul(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Hamilton product, (..., 4) x (..., 4) -> (..., 4), xyzw."""
    av, aw, bv, bw = a[..., :3], a[..., 3:], b[..., :3], b[..., 3:]
    return np.concatenate([aw * bv + bw * av + np.cross(av, bv), aw * bw - np.sum(av * bv, -1, keepdims=True)], -1)


def qinv(a: np.ndarray) -> np.ndarray:
    """Inverse of a unit quaternion (..., 4)."""
    return np.concatenate([-a[..., :3], a[..., 3:]], -1)


def qlog(a: np.ndarray) -> np.ndarray:
    """Log of a unit quaternion: (..., 4) -> (..., 3) (half rotation vector)."""
    v, w = a[..., :3], np.clip(a[..., 3:], -1.0, 1.0)
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    ang = np.arctan2(n, w)
    return np.where(n > 1e-12, v * ang / np.maximum(n, 1e-12), v)


def qexp(v: np.ndarray) -> np.ndarray:
    """Exp of a pure quaternion: (..., 3) -> unit (..., 4)."""
    n = np.linalg.norm(v, axis=-1, keepdims=True)
    s = np.where(n > 1e-12, np.sin(n) / np.maximum(n, 1e-12), 1.0)
    return np.concatenate([v * s, np.cos(n)], -1)


def slerp(a: np.ndarray, b: np.ndarray, u: np.ndarray) -> np.ndarray:
    """Spherical interpolation from ``a`` to ``b`` (no sign flip: b's sign chooses the path); u (...,)."""
    return qmul(a, qexp(u[..., None] * qlog(qmul(qinv(a), b))))


def squad(keys: np.ndarray, u: np.ndarray, seg: np.ndarray, flip: np.ndarray | None = None) -> np.ndarray:
    """SQUAD cubic spline through unit quaternions.

    Parameters
    ----------
    keys : ndarray, shape (K, 4)
        Key orientations.
    u : ndarray, shape (N,)
        Local parameter in [0, 1] within segment ``seg``.
    seg : ndarray of int, shape (N,)
        Segment index 0..K-2 of each sample.
    flip : ndarray of bool, shape (K - 1,) or None
        Segments to interpolate along the longest path (the other hemisphere).

    Returns
    -------
    ndarray, shape (N, 4)
    """
    q = _chain(keys, flip)
    inner = np.empty_like(q)
    for i in range(len(q)):
        prev, nxt = q[max(i - 1, 0)], q[min(i + 1, len(q) - 1)]
        inv = qinv(q[i])
        inner[i] = qmul(q[i], qexp(-(qlog(qmul(inv, nxt)) + qlog(qmul(inv, prev))) / 4.0))
    a, b, sa, sb = q[seg], q[seg + 1], inner[seg], inner[seg + 1]
    out = slerp(slerp(a, b, u), slerp(sa, sb, u), 2.0 * u * (1.0 - u))
    return out / np.linalg.norm(out, axis=-1, keepdims=True)


def _chain(keys: np.ndarray, flip: np.ndarray | None) -> np.ndarray:
    """Keys with signs chosen so each segment takes the shortest path (or the longest where flipped)."""
    q = keys / np.linalg.norm(keys, axis=-1, keepdims=True)
    out = [q[0]]
    for i in range(1, len(q)):
        nxt = q[i] if np.dot(out[-1], q[i]) >= 0 else -q[i]
        out.append(-nxt if flip is not None and flip[i - 1] else nxt)
    return np.array(out)
