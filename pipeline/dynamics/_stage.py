"""The ``dynamics`` stage kernel: inverse dynamics of the timed trajectory (analysis mode)."""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from pipeline.body import LIMBS, ClimberConfig, body_data, build_body_model
from pipeline.cache import Artefact
from pipeline.dynamics._cones import foot_normal, hook_normal
from pipeline.dynamics._config import DynamicsConfig
from pipeline.dynamics._io import (
    DynamicsOutput,
    foot_hold_frames,
    hook_frames,
    read_intervals,
    read_trajectory,
    write_results,
)
from pipeline.dynamics._trajectory import configured_contacts, trajectory_inverse_dynamics
from pipeline.dynamics._weights import analysis_availability

__all__ = ["INTERVALS_CSV", "TRAJECTORY_NPZ", "load_dynamics", "run_files", "run_stage"]

TRAJECTORY_NPZ = "trajectory.npz"
INTERVALS_CSV = "intervals.csv"


def run_files(
    config: DynamicsConfig,
    climber: ClimberConfig,
    trajectory: Path,
    intervals: Path,
    out: Path,
    *,
    wall_normal: np.ndarray = (0.0, 0.0, 1.0),
    hold_faces: dict[str, np.ndarray] | None = None,
) -> dict:
    """Inverse dynamics of ``trajectory`` (NPZ t, q) with contact ``intervals`` (CSV) into ``out``,
    the feet's cones about the wall with outward ``wall_normal`` (W), or, on a wall of several
    faces, about the face of the hold each foot is on (``hold_faces``: hold id -> outward normal).

    Returns the summary written to ``out/summary.json``.
    """
    body = build_body_model(climber)
    t, q = read_trajectory(trajectory, body.nq)
    alpha = analysis_availability(t, read_intervals(intervals), config.transition_s)
    hooking = hook_frames(intervals, t)
    contacts = configured_contacts(alpha, config, wall_normal, hooking)
    if hold_faces:
        contacts = _on_their_faces(contacts, config, foot_hold_frames(intervals, t), hold_faces, hooking)
    result, v, a = trajectory_inverse_dynamics(body, body_data(body), t, q, contacts, config)
    Path(out).mkdir(parents=True, exist_ok=True)
    extra = {"mass_kg": body.mass, "wall_normal": np.asarray(wall_normal, float).tolist(),
             "hook_frames": {limb: int(n) for limb, n in zip(LIMBS, hooking.sum(axis=0), strict=True) if n},
             "config": config.model_dump(mode="json"), "n_fallback": result.n_fallback}  # fmt: skip
    write_results(Path(out), t, q, v, a, alpha, result, extra)
    return json.loads((Path(out) / "summary.json").read_text())


def _on_their_faces(contacts, config: DynamicsConfig, holds: np.ndarray, faces: dict[str, np.ndarray],
                    hooking: np.ndarray):  # fmt: skip
    """``contacts`` with each foot's cone, frame by frame, about the face of the hold it is on."""
    from dataclasses import replace

    normals = np.asarray(contacts.normals, float)
    if normals.ndim == 2:  # per frame already when a foot hooks (configured_contacts)
        normals = np.repeat(normals[None], len(holds), axis=0)
    normals = normals.copy()
    for k, i in zip(*np.nonzero(holds != ""), strict=True):
        face = faces.get(holds[k, i])
        if face is not None:
            normals[k, i] = (hook_normal if hooking[k, i] else foot_normal)(config.foot_tilt_deg, face)
    return replace(contacts, normals=normals)


def run_stage(config: DynamicsConfig, climber: ClimberConfig, *, inputs: Mapping[str, Artefact], out: Path) -> None:
    """Stage kernel: reads the observed motion ``bodyfit/trajectory.npz`` (t, q), ``contacts/intervals.csv``
    and the wall's normal (the feet's cones turn with a tilted board); on an SfM wall with faces in
    concave corners (``pipeline.route.wall_faces``) each foot's cone is about its hold's face."""
    from pipeline.wall import load_wall

    normal, faces = np.array([0.0, 0.0, 1.0]), None
    if "wall" in inputs:
        wall = load_wall(inputs["wall"])
        normal, faces = wall.normal, _hold_faces(wall, inputs["contacts"])
    run_files(config, climber, inputs["bodyfit"].file(TRAJECTORY_NPZ), inputs["contacts"].file(INTERVALS_CSV), out,
              wall_normal=normal, hold_faces=faces)  # fmt: skip


def _hold_faces(wall, contacts: Artefact) -> dict[str, np.ndarray] | None:
    """Hold id -> the outward normal of the face it is on (the plane nearest it), for a wall with
    faces besides its main plane; None for a planar wall."""
    import csv

    from pipeline.route import wall_faces

    faces = wall_faces(wall)
    if not faces:
        return None
    normals = np.array([wall.normal, *(f["normal"] for f in faces)], float)
    offsets = np.einsum("ij,ij->i", normals, np.array([wall.point, *(f["point"] for f in faces)], float))
    with open(contacts.file("holds.csv"), newline="") as fh:
        rows = list(csv.DictReader(fh))
    points = np.array([[float(r["x"]), float(r["y"]), float(r["z"])] for r in rows]).reshape(-1, 3)
    nearest = np.abs(points @ normals.T - offsets).argmin(axis=1)
    return {r["id"]: normals[j] for r, j in zip(rows, nearest, strict=True)}


def load_dynamics(artefact: Artefact) -> DynamicsOutput:
    """The per-frame arrays written by the ``dynamics`` stage."""
    return DynamicsOutput.read(artefact.file("dynamics.npz"))
