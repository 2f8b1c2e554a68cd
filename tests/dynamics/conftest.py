"""Shared fixtures: a body model and smooth climbing trajectories."""

import numpy as np
import pinocchio as pin
import pytest

from pipeline.body import ClimberConfig, body_data, build_body_model, default_pose


@pytest.fixture(scope="session")
def body():
    return build_body_model(ClimberConfig(mass_kg=65.0, height_m=1.75))


@pytest.fixture()
def data(body):
    return body_data(body)


def smooth_trajectory(body, n: int = 120, dt: float = 0.01, amplitude: float = 0.1, seed: int = 0) -> np.ndarray:
    """q (n, nq): the default pose moved by smooth random tangent-space cosines (starts at rest)."""
    rng = np.random.default_rng(seed)
    modes = rng.normal(size=(3, body.nv)) * amplitude
    q0 = default_pose(body)
    t = np.arange(n) * dt
    return np.stack(
        [
            pin.integrate(body.model, q0, sum(m * (1 - np.cos((j + 1) * 2.0 * tk)) for j, m in enumerate(modes)))
            for tk in t
        ]
    )


@pytest.fixture(scope="session")
def make_trajectory():
    return smooth_trajectory
