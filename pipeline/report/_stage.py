"""The ``report`` stage kernel: the upstream artefacts turned into the coach's report.

Files written: ``index.html`` (opens from disk), ``assets/`` (``plotly.min.js``, ``wall.jpg``,
``overlay.mp4``), ``report.json`` (header, ranked warnings, totals, one row per move, ``climb``: the
video contact sets kept and left out), ``moves.csv``, ``exports/`` (``observed`` and ``optimal``
motions as ``.mot``, the ``.osim`` model they animate, ``.trc``, ``.bvh`` and ``*_forces.csv``).
"""

from __future__ import annotations

import csv
import json
from collections.abc import Callable, Mapping
from dataclasses import replace
from pathlib import Path

import numpy as np

from pipeline.body import BodyModel, ClimberConfig, body_data, build_body_model, com
from pipeline.bodyfit import load_bodyfit
from pipeline.cache import Artefact, read_manifest
from pipeline.contacts import climber_frames, load_contacts
from pipeline.dynamics import DynamicsConfig, load_dynamics, torque_bounds
from pipeline.keyposes import load_climb
from pipeline.pose2d import load_pose2d
from pipeline.report import _cautions as cautions
from pipeline.report._beta import BetaView
from pipeline.report._build import Motion, ReportData, build_report, write_observed_part
from pipeline.report._config import ReportConfig
from pipeline.report._header import ReportHeader, report_header
from pipeline.report._layers import body_bones, clip_layers, fitted_body_px, replay_layer, wall_image
from pipeline.report._moves import ObservedSets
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
    """Build the report of one run into ``out``. What needs no optimal timing is written before
    ``inputs["timing"]`` is read: a run side by side starts this stage while the timing is still
    being computed (``pipeline.runner._late``)."""
    route, _ = load_trajectory(inputs["trajectory"])
    body = build_body_model(climber)
    observed = observed_sets(route)
    holds = route.hold_positions()
    seen = _observed_motion(body, inputs["dynamics"])
    climb = load_climb(inputs["keyposes"]) if "keyposes" in inputs else None
    header = _header(inputs, climber)
    hold_by_id, hold_names = {h.id: np.asarray(h.position) for h in route.holds}, _hold_names(inputs["contacts"])
    clip = _clip_parts(inputs, observed, holds, seen, body, config)
    ranked = _cautions(inputs, header, body, dynamics, seen, climb, len(observed.names),
                       float(observed.t_start[-1] - observed.t_start[0]))  # fmt: skip
    written = write_observed_part(out, body, seen, holds=hold_by_id, route_holds=list(observed.holds),
                                  hold_names=hold_names, wall_image=clip.get("wall_image"))  # fmt: skip
    timing = load_timing(inputs["timing"])  # the last input: the rest depends on the optimal timing
    key_times = np.concatenate([[0.0], np.cumsum(timing["move_durations_s"])])
    optimal = optimal_motion(body, timing["t"], timing["q"], holds, dynamics, route_contact_model(route, dynamics))
    replay = {"replay": replay_layer(body, optimal, holds, observed.t_start[0])} if clip else {}
    data = ReportData(
        title=f"ClimbTime report: {header.clip}",
        observed=observed,
        holds=hold_by_id,
        optimal_key_times=key_times,
        energy_optimal=move_energy(optimal.t, optimal.torques, key_times),
        body=body,
        optimal=optimal,
        observed_motion=seen,
        energy_observed=move_energy(seen.t, seen.torques, observed.t_start),
        header=header,
        cautions=ranked(float(key_times[-1])),
        climb=climb,
        hold_names=hold_names,
        beta=BetaView.from_artefact(inputs["beta"]) if "beta" in inputs else None,  # climbtime beta RUN
        **clip,
        **replay,
    )
    build_report(out, data, config, written)


def _header(inputs: Mapping[str, Artefact], climber: ClimberConfig) -> ReportHeader:
    wall = inputs["wall"]
    wall_config = read_manifest(wall.path).config.get("wall", {})
    clip = Path(load_video(inputs["video"]).source_path).name
    return report_header(clip, climber, json.loads(wall.file("wall.json").read_text()), wall_config)


def _hold_names(contacts: Artefact) -> dict[str, str]:
    """Hold id → name from ``holds.csv`` (holds without a name are left out)."""
    with open(contacts.file("holds.csv"), newline="") as handle:
        return {row["id"]: row["name"] for row in csv.DictReader(handle) if row.get("name")}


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


def _clip_parts(inputs, observed, holds, seen, body, config: ReportConfig) -> dict:
    """The overlay's clip layers and the rectified wall image (ReportData fields; {}: no overlay)."""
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
        "wall_image": wall_image(read_frame(video, k), wall, k, holds),
    }


def _cautions(
    inputs,
    header: ReportHeader,
    body: BodyModel,
    dynamics: DynamicsConfig,
    seen: Motion,
    climb: dict | None,
    route_sets: int,
    observed_s: float,
) -> Callable[[float], tuple]:
    """The warnings of this run, ranked (``pipeline.report._cautions``), given the optimal duration
    (s): all but the optimum's are found before the timing is read."""
    pose = load_pose2d(inputs["pose2d"])
    found = [
        cautions.wall_caution(
            header.wall_approximate or load_contacts(inputs["contacts"]).approximate, header.wall_type
        ),
        cautions.detection_caution(pose.detected),
        cautions.force_caution(seen.t, seen.forces, seen.com, body.mass),
        cautions.unseen_caution(pose.t, climber_frames(pose.landmarks_raw)),
    ]
    if "bodyfit" in inputs:
        fitted = load_bodyfit(inputs["bodyfit"]).motion_observed  # on the dynamics' frames
        dyn = load_dynamics(inputs["dynamics"])
        over = (np.abs(np.nan_to_num(dyn.tau)) > torque_bounds(body, dynamics.torque_limits)).any(axis=1)
        found += cautions.observed_cautions(dyn.status == 2, fitted, over)
    reach = float(json.loads(inputs["trajectory"].file("trajectory.json").read_text())["max_contact_distance_m"])
    last = [
        cautions.climber_caution(header.climber_defaulted, header.mass_kg, header.height_m),
        cautions.trimmed_caution(climb, route_sets),
    ]
    return lambda optimal_s: cautions.ranked([*found, *cautions.optimum_cautions(reach, optimal_s, observed_s), *last])
