"""What a move costs: static feasibility of a contact set and the optimal timing cost of a two-set move.

The physics core is imported, never copied: keyposes by ``pipeline.keyposes.solve_keyposes``, the
path by ``pipeline.trajectory.build_trajectory``, the cost by ``pipeline.timing.optimize_timing`` and
the static check by ``pipeline.dynamics.inverse_dynamics`` (v = a = 0).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from pipeline.beta._config import BetaConfig
from pipeline.beta._state import BetaState
from pipeline.body import body_data, build_body_model
from pipeline.dynamics import DynamicsConfig, inverse_dynamics, torque_weights
from pipeline.errors import EstimationError
from pipeline.keyposes import KeyposesConfig, solve_keyposes
from pipeline.route import Route, route_contact_model
from pipeline.timing import PathPhysics, TimingConfig, optimize_timing
from pipeline.trajectory import TrajectoryConfig, build_trajectory

__all__ = ["MoveCost", "MoveEvaluator", "route_of"]


@dataclass(frozen=True)
class MoveCost:
    """The optimal timing of a move (or a route): its cost (eq. 4.28), total time and per-move durations, s."""

    cost: float
    T: float
    durations: tuple[float, ...] = ()


def route_of(route: Route, states: list[BetaState] | tuple[BetaState, ...]) -> Route:
    """``route`` (its holds, wall, climber) with the contact sets of ``states``: each state's own and,
    before it, those of its ``via`` (a dyno's crouch and flight), but the first's (the route starts there).

    ``model_copy`` skips the route validation on purpose: a one-set route is what the keypose of a
    single state needs, and every set here is built from the route's own holds.
    """
    sets = (states[0].bare, *(t for s in states[1:] for t in s.sets()))
    return route.model_copy(update={"contact_sets": tuple(s.contact_set() for s in sets)})


@dataclass
class MoveEvaluator:
    """Static feasibility per state and optimal cost per move, each computed once (cached)."""

    route: Route
    config: BetaConfig
    dynamics: DynamicsConfig = field(default_factory=DynamicsConfig)
    keyposes: KeyposesConfig = field(default_factory=KeyposesConfig)
    n_static: int = 0
    n_moves: int = 0
    static_s: float = 0.0
    moves_s: float = 0.0
    whole_s: float = 0.0

    def __post_init__(self) -> None:
        self.body = build_body_model(self.route.climber)
        self._data = body_data(self.body)
        self._w_tau = torque_weights(self.body, self.dynamics.torque_weighting)
        self._index = {h.id: i for i, h in enumerate(self.route.holds)}
        self._static: dict[BetaState, bool] = {}
        self._moves: dict[tuple[BetaState, BetaState], MoveCost | None] = {}
        self._whole: dict[tuple[BetaState, ...], MoveCost | None] = {}

    def feasible(self, state: BetaState) -> bool:
        """Reachable (keypose IK within ``reach_tol_m``) and statically feasible (the contact-force QP
        at the keypose with zero velocity and acceleration finds forces inside the cones: status 0). Of
        the set alone: the way into it (``via``) is the move's."""
        state = state.bare
        if state not in self._static:
            t0 = time.perf_counter()
            self._static[state] = self._check_static(state)
            self.n_static += 1
            self.static_s += time.perf_counter() - t0
        return self._static[state]

    def _check_static(self, state: BetaState) -> bool:
        one = route_of(self.route, [state])
        try:
            q = solve_keyposes(one, self.body, self.keyposes).q
        except EstimationError:
            return False  # a hold out of reach
        on = np.array([h is not None for h in state.holds])
        near = np.array([[self._index[h] if h is not None else 0 for h in state.holds]])
        spec = route_contact_model(one, self.dynamics).spec(on[None].astype(float), near)
        zero = np.zeros((1, self.body.nv))
        unsupported = self.dynamics.unsupported_tol_bw * self.body.mass * 9.81
        result = inverse_dynamics(
            self.body, self._data, q, zero, zero, spec, self._w_tau, unsupported_tol_n=unsupported
        )
        return bool(result.success[0])

    def has_priced(self, a: BetaState, b: BetaState) -> bool:
        """Whether the move a -> b is known: b found not feasible, or the move priced."""
        return self._static.get(b.bare) is False or (a, b) in self._moves

    def learn(self, a: BetaState, b: BetaState, feasible: bool, cost: MoveCost | None) -> None:
        """Keep what a worker found for the move a -> b (``pipeline.beta._pool``), counted as if priced here."""
        if b.bare not in self._static:
            self._static[b.bare] = feasible
            self.n_static += 1
        if feasible and (a, b) not in self._moves:
            self._moves[(a, b)] = cost
            self.n_moves += 1

    def move(self, a: BetaState, b: BetaState) -> MoveCost | None:
        """The optimal timing of the move a -> b (None: its keyposes are out of reach)."""
        if (a, b) not in self._moves:
            t0 = time.perf_counter()
            self._moves[(a, b)] = self.optimise([a, b])
            self.n_moves += 1
            self.moves_s += time.perf_counter() - t0
        return self._moves[(a, b)]

    def whole(self, states: Sequence[BetaState]) -> MoveCost | None:
        """The route through ``states`` optimised whole in one go with the route's own timing settings and
        the default path, as ``climbtime optimize`` does (cached; None: out of reach)."""
        key = tuple(states)
        if key not in self._whole:
            t0 = time.perf_counter()
            self._whole[key] = self.optimise(list(key), self.route.timing, TrajectoryConfig())
            self.whole_s += time.perf_counter() - t0
        return self._whole[key]

    def optimise(self, states: list[BetaState], timing: TimingConfig | None = None,
                 trajectory: TrajectoryConfig | None = None) -> MoveCost | None:  # fmt: skip
        """Keyposes, path and optimal timing of the route through ``states`` (None: out of reach), with
        the search's cheap settings unless ``timing`` and ``trajectory`` are given."""
        sub = route_of(self.route, states)
        try:
            kp = solve_keyposes(sub, self.body, self.keyposes)
        except EstimationError:
            return None
        path = build_trajectory(sub, kp, self.body, trajectory or self.config.trajectory).path
        model = route_contact_model(sub, self.dynamics)
        physics = PathPhysics(self.body, path, sub.hold_positions(), self.dynamics, contact_model=model)
        res = optimize_timing(physics, sub.n_keys, timing or self.config.timing)
        return MoveCost(float(res.cost.total), float(res.T), tuple(float(d) for d in res.move_durations))
