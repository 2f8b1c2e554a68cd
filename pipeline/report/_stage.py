"""The ``report`` stage kernel: the upstream artefacts turned into the coach's report.

Files written: ``index.html`` (opens from disk), ``assets/`` (plots, ``overlay.mp4``),
``report.json`` (totals + one row per move, cautions, ``climb``: the video contact sets kept and left
out), ``moves.csv``, ``exports/`` (``observed`` and
``optimal`` motions as ``.mot``, the ``.osim`` model they animate, ``.trc``, ``.bvh`` and
``*_forces.csv``).
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import replace
from pathlib import Path

import numpy as np

from pipeline.body import BodyModel, ClimberConfig, body_data, build_body_model, com
from pipeline.bodyfit import load_bodyfit
from pipeline.cache import Artefact
from pipeline.contacts import climber_frames, load_contacts
from pipeline.dynamics import DynamicsConfig, load_dynamics, torque_bounds
from pipeline.keyposes import load_climb
from pipeline.pose2d import load_pose2d
from pipeline.report._build import Motion, ReportData, build_report
from pipeline.report._config import ReportConfig
from pipeline.report._layers import body_bones, clip_layers, fitted_body_px, replay_layer, wall_image
from pipeline.report._moves import ObservedSets
from pipeline.report._notes import climb_notes, observed_physics_notes, plausibility_notes, unseen_notes
from pipeline.report._optimal import move_energy, optimal_motion
from pipeline.route import Route, route_contact_model
from pipeline.timing import load_timing
from pipeline.trajectory import load_trajectory
from pipeline.video import load_video, read_frame
from pipeline.wall import load_wall

__all__ = ["observed_sets", "run_stage"]


def observed_sets(route: Route) -> ObservedSets:
    """The route's contact sets with their observed times, labelled 1..K."""
    sets = route.contact_sets
    return ObservedSets(
        tuple(cs.name or str(k + 1) for k, cs in enumerate(sets)),
        tuple(cs.holds() for cs in sets),
        np.array([cs.t_start for cs in sets], float),
        np.array([cs.t_end for cs in sets], float),
    )


def run_stage(
    config: ReportConfig, dynamics: DynamicsConfig, climber: ClimberConfig, *, inputs: Mapping[str, Artefact], out: Path
) -> None:
    """Build the report of one run into ``out``."""
    route, _ = load_trajectory(inputs["trajectory"])
    body = build_body_model(climber)
    observed = observed_sets(route)
    holds = route.hold_positions()
    timing = load_timing(inputs["timing"])
    key_times = np.concatenate([[0.0], np.cumsum(timing["move_durations_s"])])
    optimal = optimal_motion(body, timing["t"], timing["q"], holds, dynamics, route_contact_model(route, dynamics))
    seen = _observed_motion(body, inputs["dynamics"])
    climb = load_climb(inputs["keyposes"]) if "keyposes" in inputs else None
    data = ReportData(
        title=f"ClimbTime report: {route.name}",
        observed=observed,
        holds={h.id: np.asarray(h.position) for h in route.holds},
        optimal_key_times=key_times,
        energy_optimal=move_energy(optimal.t, optimal.torques, key_times),
        body=body,
        optimal=optimal,
        observed_motion=seen,
        energy_observed=move_energy(seen.t, seen.torques, observed.t_start),
        notes=climb_notes(climb)
        + _notes(inputs, body, dynamics, float(key_times[-1]), float(observed.t_start[-1] - observed.t_start[0])),
        climb=climb,
        **_video_parts(inputs, observed, holds, seen, optimal, body, config),
    )
    build_report(out, data, config)


def _observed_motion(body: BodyModel, artefact: Artefact) -> Motion:
    d = load_dynamics(artefact)
    return Motion(
        t=d.t,
        q=d.q,
        forces=np.nan_to_num(d.f),
        torques=np.nan_to_num(d.tau),
        in_contact=d.alpha > 0.5,
        com=com(body, body_data(body), d.q),
    )


def _video_parts(inputs, observed, holds, seen, optimal, body, config: ReportConfig) -> dict:
    if not config.overlay_video:
        return {}
    video, pose, wall = load_video(inputs["video"]), load_pose2d(inputs["pose2d"]), load_wall(inputs["wall"])
    contacts = load_contacts(inputs["contacts"])
    n = min(video.frames, len(pose.t))
    layers = clip_layers(pose.t[:n], pose.landmarks[:n], pose.limbs[:n], contacts.path[:n], wall, holds, observed, seen)
    if "bodyfit" in inputs:
        fit = load_bodyfit(inputs["bodyfit"])
        body_px = fitted_body_px(body, fit.q[:n], fit.fitted[:n], fit.K[:n], fit.R[:n], fit.t_cam[:n])
        layers = replace(layers, body_px=body_px, body_bones=body_bones(body))
    k = int(np.argmin(np.abs(pose.t[:n] - observed.t_start[0])))  # the climb's first set: wall in view
    return {
        "video": video,
        "clip_layers": layers,
        "replay": replay_layer(body, optimal, holds, observed.t_start[0]),
        "wall_image": wall_image(read_frame(video, k), wall, k, holds),
    }


def _notes(inputs, body: BodyModel, dynamics: DynamicsConfig, optimal_s: float, observed_s: float) -> tuple[str, ...]:
    notes = []
    if load_contacts(inputs["contacts"]).approximate:
        notes.append(
            "The wall mapping is approximate (no references: fronto-parallel plane scaled by the "
            "climber's height): positions and forces carry its scale error."
        )
    pose = load_pose2d(inputs["pose2d"])
    notes += unseen_notes(pose.t, climber_frames(pose.landmarks_raw))
    if "bodyfit" in inputs:
        fitted = load_bodyfit(inputs["bodyfit"]).motion_observed  # on the dynamics' frames
        dyn = load_dynamics(inputs["dynamics"])
        over = (np.abs(np.nan_to_num(dyn.tau)) > torque_bounds(body, dynamics.torque_limits)).any(axis=1)
        notes += observed_physics_notes(dyn.status == 2, fitted, over)
    reach = json.loads(inputs["trajectory"].file("trajectory.json").read_text())["max_contact_distance_m"]
    return tuple(notes) + plausibility_notes(float(reach), optimal_s, observed_s)
