"""The centroidal fit (``pipeline.bodyfit._physics``): a centre-of-mass path the contacts can carry."""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from pipeline.body import ClimberConfig, body_data, build_body_model, com, contact_points, default_pose
from pipeline.bodyfit import BodyFitConfig
from pipeline.bodyfit._physics import centroidal_fit, solve_centroidal
from pipeline.dynamics import DynamicsConfig, configured_contacts

WALL = (np.array([0.0, 0.0, 1.0]), 0.0)
MASS, DT, G = 70.0, 1.0 / 30.0, 9.81
UP = np.array([0.0, 1.0, 0.0])


def _pendulum(n: int, length: float = 0.9, theta0: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """A point mass swinging to and from the wall below a hold on a volume 0.6 m out, (0, 2, 0.6): its
    path (N, 3) at 30 frames/s (integrated to 1e-11) and the hold."""
    hold = np.array([0.0, 2.0, 0.6])

    def rhs(_t, y):
        return [y[1], -G / length * np.sin(y[0])]

    t = DT * np.arange(n)
    theta = solve_ivp(rhs, (0.0, t[-1]), [theta0, 0.0], t_eval=t, rtol=1e-11, atol=1e-12).y[0]
    c = hold + length * np.stack([np.zeros(n), -np.cos(theta), np.sin(theta)], axis=1)
    return c, hold


def _two_hands(n: int):
    alpha = np.zeros((n, 4))
    alpha[:, 2:] = 1.0  # hands on, feet cut
    return configured_contacts(alpha, DynamicsConfig())


def _skew(r: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


def _moment_lacking(c: np.ndarray, hands: np.ndarray) -> np.ndarray:
    """(N - 2,) per interior frame, the least moment about c that two bilateral hands at ``hands``
    (N, 2, 3) leave unbalanced while their forces give m (c'' - g) exactly (a point mass: dL/dt = 0)."""
    out = []
    for k in range(1, len(c) - 1):
        total = MASS * ((c[k + 1] - 2 * c[k] + c[k - 1]) / DT**2 + G * UP)
        A = np.vstack([1e6 * np.hstack([np.eye(3), np.eye(3)]), np.hstack([_skew(h - c[k]) for h in hands[k]])])
        f = np.linalg.lstsq(A, np.r_[1e6 * total, np.zeros(3)], rcond=None)[0]
        out.append(np.linalg.norm(A[3:] @ f))
    return np.array(out)


def test_a_perturbed_swing_is_brought_back_to_one_the_hands_can_carry():
    n = 45
    truth, hold = _pendulum(n)
    # the kinematic fit's centre of mass: the swing seen from the front, its depth wrong by up to 12 cm
    kin = truth + np.outer(0.12 * np.sin(np.linspace(0.0, 2 * np.pi, n)), [0.0, 0.0, 1.0])
    p = np.zeros((n, 4, 3))
    p[:, 2:] = hold + np.array([[0.15, 0.0, 0.0], [-0.15, 0.0, 0.0]])  # both hands on the hold's two sides
    contacts = _two_hands(n)
    before = np.median(_moment_lacking(kin, p[:, 2:]))
    assert before > 20.0  # the hands cannot carry the perturbed path
    assert np.median(_moment_lacking(truth, p[:, 2:])) < 1.0  # they carry the truth

    rays = np.tile([0.0, 0.0, -1.0], (n, 1))  # a camera in front of the wall: depth is along the ray
    fit = solve_centroidal(MASS, kin, p, np.zeros((n, 3)), DT, contacts, rays, WALL, BodyFitConfig())
    assert np.median(fit.moment_residual[1:-1]) < 0.05 * before
    assert np.median(_moment_lacking(fit.c, p[:, 2:])) < 0.05 * before
    # it moves along the ray, where the image does not fix the centre of mass, and no further than the
    # perturbation (the truth is not the only path the hands can carry: a swing of another depth is one)
    assert np.abs(fit.c[2:-2, :2] - kin[2:-2, :2]).max() < 0.02  # the ends have no second difference
    assert np.abs(fit.c[:, 2] - kin[:, 2]).max() < 0.15
    # and its forces are a pendulum's: the total force balances m (c'' - g)
    acc = (fit.c[2:] - 2 * fit.c[1:-1] + fit.c[:-2]) / DT**2
    total = fit.f[1:-1].sum(1)
    np.testing.assert_allclose(total, MASS * (acc + G * UP), atol=25.0)


def test_a_still_two_hand_hang_moves_its_centre_of_mass_towards_the_wall_but_not_into_it():
    body = build_body_model(ClimberConfig())
    q = np.repeat(default_pose(body)[None], 30, axis=0)
    data = body_data(body)
    c0, hands = com(body, data, q[0]), contact_points(body, data, q[0])[2:]
    out = c0[2] - hands[:, 2].mean()
    assert out > 0.2  # the default pose's centre of mass is 0.24 m out from its hands: held still, it lacks
    lacking = _moment_lacking(np.repeat(c0[None], len(q), axis=0), np.repeat(hands[None], len(q), axis=0))
    assert np.median(lacking) > 0.9 * body.mass * G * out  # m g times that lever
    rays = np.tile([0.0, 0.0, -1.0], (len(q), 1))
    config = BodyFitConfig()
    fit = centroidal_fit(body, q, DT, _two_hands(len(q)), rays, WALL, config)
    assert np.median(fit.moment_residual[1:-1]) < 0.05 * np.median(lacking)
    # towards the wall (along the camera's ray), barely across it, and never into it
    assert (fit.c[1:-1, 2] < c0[2] - 0.05).all() and np.abs(fit.c[:, 0] - c0[0]).max() < 1e-6
    assert np.abs(fit.c[2:-2, 1] - c0[1]).max() < 0.03  # near the ends (no second difference there) it may swing
    assert fit.c[:, 2].min() > config.physics_wall_distance_m - 0.01  # a stiff penalty, not a hard bound
    np.testing.assert_array_equal(fit.f[:, :2], 0.0)  # the cut feet carry nothing
