"""The ``dynamics`` stage kernel: inverse dynamics of the timed trajectory (analysis mode)."""

from __future__ import annotations

import json
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from pipeline.body import LIMBS, ClimberConfig, body_data, build_body_model
from pipeline.cache import Artefact
from pipeline.dynamics._config import DynamicsConfig
from pipeline.dynamics._io import DynamicsOutput, hook_frames, read_intervals, read_trajectory, write_results
from pipeline.dynamics._trajectory import configured_contacts, trajectory_inverse_dynamics
from pipeline.dynamics._weights import analysis_availability

__all__ = ["INTERVALS_CSV", "TRAJECTORY_NPZ", "load_dynamics", "run_files", "run_stage"]

TRAJECTORY_NPZ = "trajectory.npz"
INTERVALS_CSV = "intervals.csv"


def run_files(config: DynamicsConfig, climber: ClimberConfig, trajectory: Path, intervals: Path, out: Path, *,
              wall_normal: np.ndarray = (0.0, 0.0, 1.0)) -> dict:  # fmt: skip
    """Inverse dynamics of ``trajectory`` (NPZ t, q) with contact ``intervals`` (CSV) into ``out``,
    the feet's cones about the wall with outward ``wall_normal`` (W).

    Returns the summary written to ``out/summary.json``.
    """
    body = build_body_model(climber)
    t, q = read_trajectory(trajectory, body.nq)
    alpha = analysis_availability(t, read_intervals(intervals), config.transition_s)
    hooking = hook_frames(intervals, t)
    contacts = configured_contacts(alpha, config, wall_normal, hooking)
    result, v, a = trajectory_inverse_dynamics(body, body_data(body), t, q, contacts, config)
    Path(out).mkdir(parents=True, exist_ok=True)
    extra = {"mass_kg": body.mass, "wall_normal": np.asarray(wall_normal, float).tolist(),
             "hook_frames": {limb: int(n) for limb, n in zip(LIMBS, hooking.sum(axis=0), strict=True) if n},
             "config": config.model_dump(mode="json"), "n_fallback": result.n_fallback}  # fmt: skip
    write_results(Path(out), t, q, v, a, alpha, result, extra)
    return json.loads((Path(out) / "summary.json").read_text())


def run_stage(config: DynamicsConfig, climber: ClimberConfig, *, inputs: Mapping[str, Artefact], out: Path) -> None:
    """Stage kernel: reads the observed motion ``bodyfit/trajectory.npz`` (t, q), ``contacts/intervals.csv``
    and the wall's normal (the feet's cones turn with a tilted board)."""
    from pipeline.wall import load_wall

    normal = load_wall(inputs["wall"]).normal if "wall" in inputs else np.array([0.0, 0.0, 1.0])
    run_files(config, climber, inputs["bodyfit"].file(TRAJECTORY_NPZ), inputs["contacts"].file(INTERVALS_CSV), out,
              wall_normal=normal)  # fmt: skip


def load_dynamics(artefact: Artefact) -> DynamicsOutput:
    """The per-frame arrays written by the ``dynamics`` stage."""
    return DynamicsOutput.read(artefact.file("dynamics.npz"))
