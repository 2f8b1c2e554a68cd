"""q(s) from the keyposes (§4.3.3, fig. 4.37): splines, limit cones, contact interpolation, limb IK.

Built in the wall's own frame (``pipeline.route.route_in_wall_frame``), where lifting a limb off
the wall and keeping it clear of the wall are along the wall's normal, and turned back into W.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.body import BodyModel, body_data, contact_points, rotated_body
from pipeline.keyposes import Keyposes
from pipeline.route import Route, route_in_wall_frame
from pipeline.trajectory._config import TrajectoryConfig
from pipeline.trajectory._correct import contact_targets, correct_limbs
from pipeline.trajectory._interp import choose_longest_paths, interpolate_keys
from pipeline.trajectory._path import Path

__all__ = ["Trajectory", "build_trajectory"]


@dataclass(frozen=True)
class Trajectory:
    """The path and how well its contacts were met.

    Attributes
    ----------
    path : Path
        q(s) on the fine grid.
    targets : ndarray, shape (n_f, 4, 3)
        Contact targets per sample (NaN = limb in the air), W, m.
    distance : ndarray, shape (n_f, 4)
        Contact point -> target after IK, m (NaN = no target).
    longest : dict[str, ndarray]
        Per cone joint, (N_keys - 1,) bool: segments on the longest quaternion path.
    """

    path: Path
    targets: np.ndarray
    distance: np.ndarray
    longest: dict[str, np.ndarray]


def build_trajectory(route: Route, keyposes: Keyposes, body: BodyModel, config: TrajectoryConfig) -> Trajectory:
    """Interpolate the keyposes of ``route`` into q(s) on ``samples_per_interval`` samples per move,
    on the route's wall (solved in the wall's frame, returned in W)."""
    on_wall, R, origin = route_in_wall_frame(route)
    if np.array_equal(R, np.eye(3)) and not origin.any():
        return _build_on_vertical_wall(route, keyposes, body, config)
    tr = _build_on_vertical_wall(on_wall, keyposes.turned(R.T, -R.T @ origin), body, config)
    q = rotated_body(tr.path.q, R, origin)
    return Trajectory(Path.from_samples(body, tr.path.s, q, tr.path.s_keys), tr.targets @ R.T + origin, tr.distance,
                      tr.longest)  # fmt: skip


def _build_on_vertical_wall(route: Route, keyposes: Keyposes, body: BodyModel, config: TrajectoryConfig) -> Trajectory:
    k = route.n_keys
    s_keys = np.linspace(0.0, 1.0, k)
    s = np.linspace(0.0, 1.0, (k - 1) * config.samples_per_interval + 1)
    flips = choose_longest_paths(body, keyposes.q, s_keys) if config.longest_path_on_cone else {}
    q = interpolate_keys(body, keyposes.q, s_keys, s, flips)
    data = body_data(body)
    targets = contact_targets(
        route, contact_points(body, data, q), s, s_keys, lift_m=config.lift_m, clearance_m=config.clearance_m
    )
    sp = config.samples_per_interval
    q, dist = correct_limbs(
        body,
        data,
        q,
        targets,
        clearance_m=config.clearance_m,
        w_contact=config.w_contact,
        w_posture=config.w_posture,
        w_smooth=config.w_smooth * (sp / 16) ** 2,
        w_key=config.w_key,
        max_iter=config.ik_iter,
        is_key=np.arange(s.size) % sp == 0,
        planes=route.planes() if route.faces else None,
    )
    return Trajectory(Path.from_samples(body, s, q, s_keys), targets, dist, flips)
