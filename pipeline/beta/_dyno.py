"""Dynamic moves of the beta search (dynos): from a launch set, a crouch on its feet, a flight with no
contact, then a catch with both hands on new, higher holds and the feet landing. One move of the
search, priced as one by the timing core on the sub-route launch -> crouch -> flight -> catch
(``MoveEvaluator.move``: the sets in between are the catch state's ``via``).

The crouch is optional: each catch is two moves of the search, with it and without (the flight
straight from the launch); the cost decides. The sets come from the geometry of the holds and the
body, never from a route's own sets:

- crouch: the launch's feet alone (their hooks kept), no CoM hint: the keyposes put its CoM where
  the default pose stands on those feet (``pipeline.keyposes.com_target``);
- catch: both hands on the new holds, each foot on the hold nearest its point in the default pose
  hanging from those hands (a catch with the feet free is no static set: the CoM out from the wall
  under a point or a line of hand holds has a moment nothing holds; the body would swing);
- flight: no contact; its CoM hint is ``flight_fraction`` (half) of the way up from the crouch's
  CoM to the catch's (mid-flight), and out from the wall as far as the feet's push along their
  cone's axis (tilted 30° out from the wall) takes it over that rise: the body leaves the wall in
  flight and the catch brings it back.

The launch is a search state (statically feasible when it was reached); the catch gets the static
check of every set (``MoveEvaluator.feasible``); whether the flight is ballistic is the timing core's
to price (no contact force is available in the air).
"""

from __future__ import annotations

import functools
from collections.abc import Iterator

import numpy as np

from pipeline.beta._config import BetaConfig
from pipeline.beta._state import FEET, FOOT_ONLY, BetaState, reach_ok
from pipeline.body import ClimberConfig, body_data, build_body_model, com, contact_points, default_pose
from pipeline.dynamics import DynamicsConfig
from pipeline.keyposes import KeyposesConfig, com_target
from pipeline.route import Route, route_in_wall_frame, wall_rotation

__all__ = ["dynos", "flight_com"]


def dynos(state: BetaState, route: Route, config: BetaConfig) -> Iterator[BetaState]:
    """Every catch one dyno from ``state``: both hands on holds higher than its highest hand (on no hold
    it holds), uncrossed (RH not left of LH; a match allowed), within ``hand_span`` of each other and
    ``dyno_span`` x the climber's height of every hold of the launch; the feet landing on the holds
    nearest where the default pose hanging from those hands has them (``_landing``)."""
    if not config.dynos:
        return
    positions = {h.id: np.asarray(h.position, float) for h in route.holds}
    held = [positions[h] for h in state.holds if h is not None]
    hands = [positions[h][1] for h in state.holds[2:] if h is not None] or [p[1] for p in held]
    height = route.climber.height_m

    def catchable(hold: str) -> bool:
        p = positions[hold]
        return p[1] > max(hands) + 1e-9 and all(np.linalg.norm(p - r) <= config.dyno_span * height for r in held)

    up = [h.id for h in route.holds if h.type not in FOOT_ONLY and h.id not in state.holds and catchable(h.id)]
    for rh in up:
        for lh in up:
            if positions[rh][0] < positions[lh][0] - 1e-9:
                continue
            catch = BetaState((*_landing(route, (rh, lh), positions), rh, lh))
            if reach_ok(catch, positions, height, config):
                yield from (BetaState(catch.holds, via=via) for via in _ways(route, state, catch, config))


def _landing(route: Route, hands: tuple[str, str], positions: dict[str, np.ndarray]) -> tuple[str, str]:
    """Where the feet land at the catch: each on the hold (not a hand's) nearest its point in the default
    pose hanging from the two hands, as the keyposes hang a set with free feet."""
    _, points = _keypose_points(route, BetaState((None, None, *hands)))
    free = [h for h in positions if h not in hands]
    where = np.array([positions[h] for h in free])
    rf, lf = (free[int(np.argmin(np.linalg.norm(where - p, axis=1)))] for p in points[:2])
    return rf, lf


def _ways(route: Route, launch: BetaState, catch: BetaState, config: BetaConfig) -> list[tuple[BetaState, ...]]:
    """The sets between ``launch`` and ``catch``: a crouch on the launch's feet, then the flight; or the
    flight straight from the launch (two moves of the search: the cost decides; a launch with no foot
    on a hold has only the second)."""

    def flight(before: BetaState) -> BetaState:
        return BetaState((None, None, None, None), com=flight_com(route, before, catch, config))

    feet = tuple(h if i in FEET else None for i, h in enumerate(launch.holds))
    straight = (flight(launch),)
    if not any(feet):
        return [straight]
    crouch = BetaState(feet, launch.hooks)
    return [(crouch, flight(crouch)), straight]


def flight_com(route: Route, before: BetaState, catch: BetaState, config: BetaConfig) -> tuple[float, float, float]:
    """The flight's CoM hint in W, m: ``flight_fraction`` of the way from the CoM of the set ``before``
    it (the crouch) to the catch's, as the keyposes place them, and out from the wall as far as the
    feet's push takes it: along their cone's axis (up the wall, tilted ``foot_tilt_deg`` out from it,
    ``pipeline.dynamics.DynamicsConfig``) over that rise."""
    a, b = _keypose_points(route, before)[0], _keypose_points(route, catch)[0]
    R = _wall_axes(tuple(route.wall_normal))  # columns: across, up the wall, out of it
    rise = config.flight_fraction * float((b - a) @ R[:, 1])
    c = a + config.flight_fraction * (b - a) + max(rise, 0.0) * _FOOT_LEAN * R[:, 2]
    return tuple(float(x) for x in c)


#: how far out from the wall per metre up a push along the feet's default cone axis goes
_FOOT_LEAN = float(np.tan(np.radians(DynamicsConfig().foot_tilt_deg)))


@functools.lru_cache(maxsize=8)
def _wall_axes(normal: tuple[float, float, float]) -> np.ndarray:
    return wall_rotation(np.asarray(normal, float))


def _keypose_points(route: Route, state: BetaState) -> tuple[np.ndarray, np.ndarray]:
    """The CoM target the keyposes give the one-set route of ``state`` (default settings), and each
    limb's contact point (4, 3) in the default pose at that CoM, W, m; computed once per route and set
    (a MoonBoard's start has 42 catches, each expansion asks again)."""
    memo = _memo(route)
    if state not in memo:
        memo[state] = _solve_points(route, state)
    return memo[state]


#: id(route) -> (the route, its sets' keypose points): a route is immutable, and it is kept here so
#: that its id is not reused while the entry lives
_MEMO: dict[int, tuple[Route, dict[BetaState, tuple[np.ndarray, np.ndarray]]]] = {}


def _memo(route: Route) -> dict[BetaState, tuple[np.ndarray, np.ndarray]]:
    entry = _MEMO.get(id(route))
    if entry is None or entry[0] is not route:
        if len(_MEMO) >= 8:
            _MEMO.clear()
        entry = _MEMO[id(route)] = (route, {})
    return entry[1]


def _solve_points(route: Route, state: BetaState) -> tuple[np.ndarray, np.ndarray]:
    kp = KeyposesConfig()
    used = set(state.holds)  # the set's holds alone: turning every hold of a large board costs more
    holds = tuple(h for h in route.holds if h.id in used)
    one = route.model_copy(update={"holds": holds, "contact_sets": (state.contact_set(),)})
    on_wall, R, origin = route_in_wall_frame(one)
    up = None if kp.com_out_of_hands_m is None else R.T @ np.array([0.0, 1.0, 0.0])
    offsets = _default_offsets(route.climber)
    c = com_target(on_wall, 0, offsets, kp.com_offset_m, up, kp.com_out_of_hands_m or 0.0)
    return R @ c + origin, (c + offsets) @ R.T + origin


@functools.lru_cache(maxsize=8)
def _default_offsets(climber: ClimberConfig) -> np.ndarray:
    """Each limb's contact point from the CoM in the default pose (4, 3), m: what the keyposes hang a
    set with free limbs from."""
    body = build_body_model(climber)
    data = body_data(body)
    q = default_pose(body)
    return contact_points(body, data, q) - com(body, data, q)
