"""The report's figures (matplotlib, Agg): timing along the route, forces and torques over time
with contact phases, the hold map with the sequence, the CoM path. Each returns the PNG path."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from pipeline.report._moves import LIMBS, MoveRow

__all__ = ["plot_com_path", "plot_forces_torques", "plot_hold_map", "plot_timing"]

_LIMB_COLOURS = {"RF": "#d62728", "LF": "#1f77b4", "RH": "#ff7f0e", "LH": "#2ca02c"}


def _save(fig: plt.Figure, path: Path, dpi: int) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return path


def plot_timing(rows: list[MoveRow], path: Path, *, dpi: int = 110) -> Path:
    """Cumulative time at each keypose: optimal, observed and observed/3 (thesis fig. 4.47)."""
    fig, ax = plt.subplots(figsize=(9, 4))
    keys = np.arange(len(rows) + 1)
    observed = np.concatenate([[0.0], np.cumsum([r.observed_s for r in rows])])
    optimal = np.concatenate([[0.0], np.cumsum([r.optimal_s for r in rows])])
    ax.plot(keys, observed, "o-", color="#444", label="observed")
    ax.plot(keys, observed / 3.0, "o--", color="#999", label="observed / 3")
    ax.plot(keys, optimal, "o-", color="#d62728", label="optimal")
    for r in rows:
        if r.flags:
            ax.annotate(", ".join(r.flags), (r.index + 1, observed[r.index + 1]), fontsize=7, rotation=30)
    ax.set_xticks(keys[:: max(1, len(keys) // 15)])
    ax.set(xlabel="keypose (contact set)", ylabel="time since first keypose (s)", title="Optimal vs observed timing")
    ax.legend(loc="upper left")
    ax.grid(alpha=0.3)
    return _save(fig, path, dpi)


def plot_forces_torques(
    t: np.ndarray,
    forces: np.ndarray,
    torques: np.ndarray,
    in_contact: np.ndarray,
    path: Path,
    *,
    title: str,
    dpi: int = 110,
) -> Path:
    """Contact-force norms per limb (N) and the torque norm (N·m) over time; shaded contact phases.

    ``t`` (N,) s, ``forces`` (N, 4, 3) N, ``torques`` (N, n_joints) N·m, ``in_contact`` (N, 4) bool.
    """
    fig, (ax_f, ax_t) = plt.subplots(2, 1, figsize=(9, 5), sharex=True)
    for j, limb in enumerate(LIMBS):
        ax_f.plot(t, np.linalg.norm(forces[:, j], axis=1), color=_LIMB_COLOURS[limb], label=limb)
        ax_f.fill_between(t, -30.0 * (j + 1), -30.0 * j, where=in_contact[:, j], color=_LIMB_COLOURS[limb], alpha=0.5)
    ax_f.set(ylabel="|f| (N); bars: contact", title=title)
    ax_f.legend(ncol=4, fontsize=8)
    ax_t.plot(t, np.linalg.norm(torques, axis=1), color="#333")
    ax_t.set(xlabel="time (s)", ylabel="‖τ‖ (N·m)")
    for ax in (ax_f, ax_t):
        ax.grid(alpha=0.3)
    return _save(fig, path, dpi)


def plot_hold_map(
    holds: dict[str, np.ndarray],
    sequence: list[tuple[str | None, ...]],
    path: Path,
    *,
    wall_image: np.ndarray | None = None,
    extent: tuple[float, float, float, float] | None = None,
    dpi: int = 110,
) -> Path:
    """Holds on the wall (x, y in m) with each limb's sequence of holds drawn as a path.

    ``wall_image`` (H, W, 3) RGB with its wall ``extent`` (x0, x1, y0, y1) m is drawn beneath.
    """
    fig, ax = plt.subplots(figsize=(5, 8))
    if wall_image is not None and extent is not None:
        ax.imshow(wall_image, extent=extent, origin="upper")
    xy = np.array(list(holds.values()))
    ax.scatter(xy[:, 0], xy[:, 1], s=60, facecolor="none", edgecolor="k")
    for hid, p in holds.items():
        ax.annotate(hid, p[:2], fontsize=7, xytext=(4, 4), textcoords="offset points")
    for j, limb in enumerate(LIMBS):
        path_ids = _dedupe([s[j] for s in sequence if s[j] is not None])
        pts = np.array([holds[h][:2] for h in path_ids if h in holds])
        if len(pts):
            ax.plot(pts[:, 0], pts[:, 1], "-o", color=_LIMB_COLOURS[limb], ms=3, alpha=0.8, label=limb)
    ax.set(xlabel="x (m)", ylabel="y (m)", title="Holds and sequence", aspect="equal")
    ax.legend(fontsize=8)
    return _save(fig, path, dpi)


def plot_com_path(paths: dict[str, np.ndarray], holds: dict[str, np.ndarray], path: Path, *, dpi: int = 110) -> Path:
    """CoM paths (each (N, 3) m, wall frame) on the wall plane, with the holds."""
    fig, ax = plt.subplots(figsize=(5, 8))
    xy = np.array(list(holds.values()))
    ax.scatter(xy[:, 0], xy[:, 1], s=30, color="#999")
    for label, com in paths.items():
        ax.plot(com[:, 0], com[:, 1], label=label)
    ax.set(xlabel="x (m)", ylabel="y (m)", title="Centre of mass", aspect="equal")
    ax.legend(fontsize=8)
    return _save(fig, path, dpi)


def _dedupe(ids: list[str]) -> list[str]:
    return [h for k, h in enumerate(ids) if k == 0 or h != ids[k - 1]]
