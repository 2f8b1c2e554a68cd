"""A route climbed: keyposes (``pipeline.keyposes``) -> q(s) (``pipeline.trajectory``) -> q(t) by a timing.

The timing maps time to the path parameter s. A given schedule holds each contact set still for
its ``pause_s`` (s = s_k), optionally hesitates (s goes a fraction of the way to s_{k+1} and back
over ``hesitation_s``), then moves to s_{k+1} in ``duration_s`` with a smooth (zero end speed)
profile. During a move or a hesitation only the limbs on the same hold in both sets are in contact.
"""

from __future__ import annotations

import numpy as np

from pipeline.body import BodyModel
from pipeline.errors import ConfigError
from pipeline.keyposes import KeyposesConfig, solve_keyposes
from pipeline.route import Route
from pipeline.synth._motion import ContactInterval, Motion, frame_times
from pipeline.synth._scene import MoveSpec, Scene
from pipeline.synth._surface import WallSurface
from pipeline.trajectory import TrajectoryConfig, build_trajectory

__all__ = ["Segment", "route_motion", "schedule_segments", "sub_route"]

#: One piece of the time law: (t0, t1, s0, s1, kind) with kind "hold", "move" or "hesitate".
Segment = tuple[float, float, float, float, str]


def sub_route(route: Route, sets: tuple[int, int] | None) -> tuple[Route, int]:
    """The route restricted to contact sets ``sets = (first, last)`` (inclusive), and ``first``."""
    if sets is None:
        return route, 0
    first, last = sets
    if not 0 <= first < last < route.n_keys:
        raise ConfigError(f"scene motion.sets {list(sets)}: need 0 <= first < last < {route.n_keys} (the route's sets)")
    data = route.model_dump(mode="json")
    data["contact_sets"] = data["contact_sets"][first : last + 1]
    return Route.model_validate(data), first


def _move(scene: Scene, m: int) -> MoveSpec:
    sched = scene.motion.schedule
    if m < len(sched.moves):
        return sched.moves[m]
    return MoveSpec(duration_s=sched.move_s, pause_s=sched.pause_s)


def schedule_segments(scene: Scene, n_keys: int) -> list[Segment]:
    """The time law of a given schedule over ``n_keys`` keyposes at s_k = k / (n_keys - 1)."""
    ds, t, segs = 1.0 / (n_keys - 1), 0.0, []
    for m in range(n_keys - 1):
        spec, s0 = _move(scene, m), m * ds
        segs.append((t, t + spec.pause_s, s0, s0, "hold"))
        t += spec.pause_s
        if spec.hesitation > 0:
            segs.append((t, t + spec.hesitation_s, s0, s0 + spec.hesitation * ds, "hesitate"))
            t += spec.hesitation_s
        segs.append((t, t + spec.duration_s, s0, s0 + ds, "move"))
        t += spec.duration_s
    segs.append((t, t + scene.motion.schedule.final_pause_s, 1.0, 1.0, "hold"))
    return segs


def _s_of_t(segs: list[Segment], t: np.ndarray) -> np.ndarray:
    s = np.full(len(t), segs[-1][3])
    for t0, t1, s0, s1, kind in reversed(segs):
        inside = (t >= t0) & (t < t1)
        u = np.clip((t[inside] - t0) / max(t1 - t0, 1e-12), 0.0, 1.0)
        if kind == "hesitate":  # out and back: sin^2 bump
            s[inside] = s0 + (s1 - s0) * np.sin(np.pi * u) ** 2
        else:
            s[inside] = s0 + (s1 - s0) * (3 * u**2 - 2 * u**3)
    return s


def _contacts(route: Route, s: np.ndarray) -> np.ndarray:
    """Hold id per frame and limb ('' = free): set k at s = s_k, else the limbs kept from k to k + 1."""
    n_keys = route.n_keys
    sets = np.array([[h or "" for h in cs.holds()] for cs in route.contact_sets], dtype="<U16")
    x = np.clip(s, 0.0, 1.0) * (n_keys - 1)
    k = np.minimum(np.floor(x + 1e-9).astype(int), n_keys - 1)
    at_key = np.abs(x - np.rint(x)) < 1e-9
    nxt = np.minimum(k + 1, n_keys - 1)
    kept = np.where(sets[k] == sets[nxt], sets[k], "")
    return np.where(at_key[:, None], sets[np.rint(x).astype(int)], kept)


def _intervals(route: Route, segs: list[Segment], first: int, n_keys: int) -> tuple[ContactInterval, ...]:
    """Each set's still interval: arrival at s_k to its first departure (hesitation or move)."""
    out, arrive = [], 0.0
    for t0, t1, s0, _s1, kind in segs:
        k = round(s0 * (n_keys - 1))
        if kind == "hold" and k == n_keys - 1:
            out.append(ContactInterval(first + k, route.contact_sets[k].holds(), arrive, t1))
        elif kind != "hold" and (not out or out[-1].index != first + k):
            out.append(ContactInterval(first + k, route.contact_sets[k].holds(), arrive, t0))
        if kind == "move":
            arrive = t1
    return tuple(out)


def _optimal(sub: Route, body: BodyModel, path, scene: Scene) -> tuple[list[Segment], np.ndarray, np.ndarray]:
    """The timing optimiser's t(s) (``pipeline.timing``, the route's ``timing:`` section), then a final hold."""
    from pipeline.dynamics import DynamicsConfig
    from pipeline.route import route_contact_model
    from pipeline.timing import PathPhysics, optimize_timing, s_of_t

    config = DynamicsConfig()
    physics = PathPhysics(body, path, sub.hold_positions(), config, contact_model=route_contact_model(sub, config))
    res = optimize_timing(physics, sub.n_keys, sub.timing)
    t_keys = np.concatenate([[0.0], np.cumsum(res.move_durations)])
    ds = 1.0 / (sub.n_keys - 1)
    segs = [(t_keys[m], t_keys[m + 1], m * ds, (m + 1) * ds, "move") for m in range(sub.n_keys - 1)]
    segs.append((res.T, res.T + scene.motion.schedule.final_pause_s, 1.0, 1.0, "hold"))
    t = frame_times(segs[-1][1], scene.video.fps)
    s = np.where(t < res.T, s_of_t(res.t_subkeys, res.s_subkeys, np.minimum(t, res.T)), 1.0)
    return segs, t, s


def _check_board(scene: Scene, surface: WallSurface, route: Route) -> None:
    board = surface.normal(np.zeros((1, 2)))[0]
    if not np.allclose(route.wall_normal, board, atol=1e-4):
        raise ConfigError(
            f"scene {scene.name!r}: the route's wall_normal {tuple(np.round(route.wall_normal, 4))} is not the "
            f"scene's wall ({scene.wall.tilt_deg}° overhang: {tuple(np.round(board, 4))}); turn the route onto "
            "the wall (pipeline.route.route_turned_onto, scripts/make_route_fixtures.py) or set wall.tilt_deg"
        )


def _check_faces(scene: Scene, surface: WallSurface, route: Route) -> None:
    """A dihedral's two faces must be the route's planes (its wall plane and one ``faces`` entry): the
    keyposes keep the body in front of the route's planes, the renderer draws the scene's."""
    fold = scene.wall.fold_u_m
    sides = np.array([[fold - 1.0, 0.0], [fold + 1.0, 0.0]])
    normals = surface.normal(sides)
    offsets = np.einsum("ij,ij->i", normals, surface.to_world(sides))
    route_normals, route_offsets = route.planes()
    match = (np.abs(normals @ route_normals.T - 1.0) < 1e-6) & (np.abs(offsets[:, None] - route_offsets) < 1e-4)
    if len(route_normals) != 2 or not match.any(axis=1).all():
        raise ConfigError(
            f"scene {scene.name!r}: the route's planes (normals {np.round(route_normals, 4).tolist()}, offsets "
            f"{np.round(route_offsets, 4).tolist()}) are not the dihedral's two faces (normals "
            f"{np.round(normals, 4).tolist()}, offsets {np.round(offsets, 4).tolist()}); give the route its "
            "wall_normal and one face, or set wall.fold_u_m, fold_deg and fold_left_deg"
        )


def route_motion(scene: Scene, body: BodyModel, surface: WallSurface, route: Route | None) -> Motion:
    """q(t) of the climber climbing ``route`` (or its ``motion.sets``) with the scene's timing.

    ``motion.timing: schedule`` follows ``motion.schedule``; ``optimal`` runs the timing optimiser
    (``pipeline.timing``, with the route's ``timing:`` section) and holds the last set for
    ``schedule.final_pause_s``. Contact sets of the optimal timing are held for an instant only.
    A planar wall must be the route's (``wall_normal``); a dihedral's two faces its two planes (its
    wall plane and one of ``faces``).
    """
    if route is None:
        raise ConfigError(f"scene {scene.name!r}: motion.source 'route' needs holds.route")
    if surface.spec.shape == "dihedral":
        _check_faces(scene, surface, route)
    elif not surface.is_planar:
        raise ConfigError(
            f"scene {scene.name!r}: route motion is for planar and dihedral walls (keyposes solve on planar faces)"
        )
    else:
        _check_board(scene, surface, route)
    sub, first = sub_route(route, scene.motion.sets)
    keys = solve_keyposes(sub, body, KeyposesConfig(strict=False))
    path = build_trajectory(sub, keys, body, TrajectoryConfig()).path
    if scene.motion.timing == "optimal":
        segs, t, s = _optimal(sub, body, path, scene)
    else:
        segs = schedule_segments(scene, sub.n_keys)
        t = frame_times(segs[-1][1], scene.video.fps)
        s = _s_of_t(segs, t)
    return Motion(t, path(s), _contacts(sub, s), _intervals(sub, segs, first, sub.n_keys), "route")
