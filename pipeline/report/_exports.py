"""Exports of a motion for other tools: OpenSim ``.mot`` (coordinates), the ``.osim`` model they
animate, ``.trc`` (virtual markers: joint centres and contact points), BVH, and the contact forces
as CSV.

Coordinates in the ``.mot``: the root's translation (``root_tx/ty/tz``, m) and, for the root and
every ball joint, body-fixed X-Y-Z angles (``<joint>_rx/ry/rz``, degrees, unwrapped over time: the
``.osim``'s CustomJoint turns X, then Y, then Z); hinges as one angle (``<joint>``, degrees). Euler
angles appear only here, at the boundary with tools that need them.
"""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pinocchio as pin

from pipeline.body import LIMBS, BodyModel, body_data
from pipeline.formats import MarkerTrajectories, Storage, coordinate_table, write_bvh, write_mot, write_osim, write_trc

__all__ = ["coordinates_storage", "marker_trajectories", "write_forces_csv", "write_motion_exports"]


def coordinates_storage(body: BodyModel, t: np.ndarray, q: np.ndarray, *, name: str) -> Storage:
    """The motion ``q`` (N, nq) as the ``.osim``'s coordinates (degrees for angles)."""
    columns, values = coordinate_table(body, q)
    return Storage(name, np.asarray(t, float), columns, values, True)


def marker_trajectories(body: BodyModel, t: np.ndarray, q: np.ndarray) -> MarkerTrajectories:
    """Virtual markers: every joint centre (named by its joint) and the four contact points."""
    data = body_data(body)
    model = body.model
    names = [*model.names[1:], *(f"contact_{limb}" for limb in LIMBS)]
    out = np.empty((q.shape[0], len(names), 3))
    for k, qk in enumerate(q):
        pin.forwardKinematics(model, data, qk)
        pin.updateFramePlacements(model, data)
        joints = [data.oMi[j].translation for j in range(1, model.njoints)]
        contacts = [data.oMf[f].translation for f in body.contact_frame_ids]
        out[k] = np.array(joints + contacts)
    rate = 1.0 / float(np.median(np.diff(t))) if len(t) > 1 else 30.0
    return MarkerTrajectories(tuple(names), np.asarray(t, float), out, rate)


def write_forces_csv(path: Path, t: np.ndarray, forces: np.ndarray) -> Path:
    """Contact forces (N, 4, 3), wall frame, N: columns time, RF_fx, RF_fy, RF_fz, LF_fx, ..."""
    with open(path, "w", newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(["time", *(f"{limb}_f{a}" for limb in LIMBS for a in "xyz")])
        for tk, fk in zip(t, forces.reshape(len(t), 12), strict=True):
            writer.writerow([f"{tk:.6f}", *(f"{v:.6f}" for v in fk)])
    return path


def write_motion_exports(
    folder: Path, body: BodyModel, name: str, t: np.ndarray, q: np.ndarray, forces: np.ndarray | None
) -> list[Path]:
    """``<name>.mot``, ``<name>.osim`` (the body the ``.mot`` animates), ``<name>.trc``,
    ``<name>.bvh`` and, with forces, ``<name>_forces.csv``."""
    folder.mkdir(parents=True, exist_ok=True)
    write_mot(folder / f"{name}.mot", coordinates_storage(body, t, q, name=name))
    write_osim(folder / f"{name}.osim", body, name=name)
    write_trc(folder / f"{name}.trc", marker_trajectories(body, t, q))
    write_bvh(folder / f"{name}.bvh", body, t, q)
    written = [folder / f"{name}.{ext}" for ext in ("mot", "osim", "trc", "bvh")]
    if forces is not None:
        written.append(write_forces_csv(folder / f"{name}_forces.csv", t, forces))
    return written
