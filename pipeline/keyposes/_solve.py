"""One keypose per contact set (§4.4.3): CoM at the centre of the holds, 25 cm out, limbs on holds.

Solved in the wall's own frame (``pipeline.route.route_in_wall_frame``), where any planar wall is
the vertical plane z = 0: "out" is along the wall's normal and the default pose leans with the
wall; the keyposes are then turned back into W (``Keyposes.turned``). On an overhang the CoM
target is also kept no nearer the wall than the hands (``KeyposesConfig.com_out_of_hands_m``): gravity
is the one thing that is not turned with the wall.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.body import BodyModel, body_data, com, contact_points, default_pose, rotated_body
from pipeline.errors import EstimationError
from pipeline.keyposes._config import KeyposesConfig
from pipeline.keyposes._ik import IKTask, solve_ik
from pipeline.route import LIMBS, Route, hold_faces, route_in_wall_frame

__all__ = ["Keyposes", "com_target", "solve_keyposes"]


@dataclass(frozen=True)
class Keyposes:
    """The keyposes of a route.

    Attributes
    ----------
    q : ndarray, shape (N_keys, nq)
        One configuration per contact set.
    targets : ndarray, shape (N_keys, 4, 3)
        Hold point per limb (NaN = free limb), W, m.
    distance : ndarray, shape (N_keys, 4)
        Remaining distance contact point -> hold per limb (NaN = free), m.
    com_target, com : ndarray, shape (N_keys, 3)
        Requested and achieved CoM, W, m.
    success : ndarray of bool, shape (N_keys,)
    """

    q: np.ndarray
    targets: np.ndarray
    distance: np.ndarray
    com_target: np.ndarray
    com: np.ndarray
    success: np.ndarray

    def turned(self, R: np.ndarray, shift: np.ndarray) -> Keyposes:
        """These keyposes with the whole scene rotated by ``R`` (3, 3) about W's origin, then
        shifted by ``shift`` (3,) m (from the wall's frame into W)."""
        move = lambda x: x @ R.T + shift  # noqa: E731  (row vectors)
        return Keyposes(rotated_body(self.q, R, shift), move(self.targets), self.distance, move(self.com_target),
                        move(self.com), self.success)  # fmt: skip


def com_target(
    route: Route,
    k: int,
    offsets: np.ndarray,
    com_offset_m: float,
    up: np.ndarray | None = None,
    out_of_hands_m: float = 0.0,
) -> np.ndarray:
    """CoM target of contact set ``k`` (3,), W, m.

    With all four limbs on holds: the centre of the holds (§4.4.3). With some limbs free: the mean
    over the limbs in contact of (hold - that limb's offset from the CoM in the default pose), so a
    hanging or standing set puts the CoM where the default pose would have it. The set's ``com``
    hint wins when given. z is ``com_offset_m`` out from the wall plane (z = 0); on a wall of
    several faces the CoM is moved out along the mean normal of the faces of its holds until it is
    ``com_offset_m`` in front of every face. Given ``up`` (3,), the direction against gravity in
    the route's frame, the target is then moved horizontally out from the wall until it is
    ``out_of_hands_m`` farther out than the mean of the set's hand holds (``_not_behind_the_hands``).
    """
    cs = route.contact_sets[k]
    if cs.com is not None:
        return np.asarray(cs.com, float)
    P = route.set_positions(k)
    on = ~np.isnan(P[:, 0])
    if not on.any():
        raise EstimationError(f"{cs.label(k)}: no limb on a hold and no 'com' hint; add com: [x, y, z] to the set")
    c = P[on].mean(0) if on.all() else (P[on] - offsets[on]).mean(0)
    if not route.faces:
        c = np.array([c[0], c[1], com_offset_m])
    else:
        c = _out_in_front(c, route, [h for h in cs.holds() if h is not None], com_offset_m)
    return c if up is None else _not_behind_the_hands(c, P[2:][on[2:]], np.asarray(up, float), out_of_hands_m)


def _not_behind_the_hands(c: np.ndarray, hands: np.ndarray, up: np.ndarray, margin_m: float) -> np.ndarray:
    """``c`` moved horizontally out from the wall z = 0 (``up``: against gravity, in the wall's frame)
    until it is ``margin_m`` farther out than the mean of the ``hands`` (n, 3) holds.

    Why: the hands hold the body at points, so the moment of gravity about the line through them
    must come from the feet. With the CoM nearer the wall than that line (horizontally), gravity
    swings the feet away from an overhanging board, and only a foot pulling into the board holds
    them; a foot that pushes within a cone about the board's normal cannot. On a 40° board the
    thesis' target (centre of the holds, 25 cm out along the normal) is 12-25 cm behind the hands
    on ``boulder_deadpoint``: no static solution with such feet. The climber filmed on the 40°
    MoonBoard keeps the CoM at that plane (median 1 cm behind it over the clip's contact sets;
    ``pipeline/keyposes/README.md``). On a vertical wall or a slab the CoM is in front of the
    hands already: unchanged.
    """
    out = np.array([0.0, 0.0, 1.0]) - up[2] * up  # the wall's normal made horizontal
    if not len(hands) or np.linalg.norm(out) < 1e-9:
        return c
    out /= np.linalg.norm(out)
    return c + max((hands.mean(0) - c) @ out + margin_m, 0.0) * out


def _out_in_front(c: np.ndarray, route: Route, hold_ids: list[str], offset_m: float) -> np.ndarray:
    """``c`` moved along the mean outward normal of the faces of ``hold_ids`` until it is ``offset_m``
    in front of every face it moves away from (a concave corner: all of them)."""
    normals, offsets = route.planes()
    index = {h.id: i for i, h in enumerate(route.holds)}
    n = hold_faces(route)[[index[h] for h in hold_ids]].mean(axis=0)
    n /= np.linalg.norm(n)
    along = normals @ n
    facing = along > 1e-6
    t = np.max((offset_m - (normals[facing] @ c - offsets[facing])) / along[facing])
    return c + t * n


def solve_keyposes(route: Route, body: BodyModel, config: KeyposesConfig) -> Keyposes:
    """IK keyposes for every contact set, each warm-started from the previous one, on the route's
    wall (``route.wall_normal``: solved in the wall's frame, returned in W).

    Raises
    ------
    EstimationError
        When ``config.strict`` and a hold is farther than ``reach_tol_m`` from its limb after IK;
        the message names the contact set and the limb.
    """
    on_wall, R, origin = route_in_wall_frame(route)
    up = None if config.com_out_of_hands_m is None else R.T @ np.array([0.0, 1.0, 0.0])  # gravity stays in W
    keyposes = _solve_on_vertical_wall(on_wall, body, config, up)
    return keyposes if np.array_equal(R, np.eye(3)) and not origin.any() else keyposes.turned(R, origin)


def _solve_on_vertical_wall(route: Route, body: BodyModel, config: KeyposesConfig, up: np.ndarray | None) -> Keyposes:
    data = body_data(body)
    q_def = default_pose(body)
    c_def = com(body, data, q_def)
    offsets = contact_points(body, data, q_def) - c_def
    weights = {
        "contact": config.w_contact,
        "com": config.w_com,
        "posture": config.w_posture,
        "root": config.w_root,
        "wall": config.w_wall,
        "clearance": config.wall_clearance_m,
    }
    out = {k: [] for k in ("q", "targets", "distance", "com_target", "com", "success")}
    q_prev, c_prev = q_def, c_def
    for k in range(route.n_keys):
        ct = com_target(route, k, offsets, config.com_offset_m, up, config.com_out_of_hands_m or 0.0)
        q_init = q_prev.copy()
        q_init[:3] += ct - c_prev  # move the previous pose so its CoM is on the target
        task = IKTask(route.set_positions(k), q_def, ct, None, weights, route.planes() if route.faces else None)
        res = solve_ik(body, data, q_init, task, max_iter=config.max_iter, tol=config.reach_tol_m)
        if config.strict and not res.success:
            raise _unreachable(route, k, res.distance, config.reach_tol_m)
        q_prev, c_prev = res.q, com(body, data, res.q)
        for key, val in zip(out, (res.q, task.targets, res.distance, ct, c_prev, res.success), strict=True):
            out[key].append(val)
    return Keyposes(*(np.array(out[k]) for k in out))


def _unreachable(route: Route, k: int, distance: np.ndarray, tol: float) -> EstimationError:
    i = int(np.nanargmax(distance))
    cs = route.contact_sets[k]
    return EstimationError(
        f"{cs.label(k)}, limb {LIMBS[i]}: hold {cs.holds()[i]!r} is unreachable (contact point "
        f"{distance[i]:.3f} m away after IK, tolerance {tol} m); move the hold closer to the others, "
        "change the climber's height, or set keyposes.strict: false"
    )
