"""How each limb touches each hold: the cone axis and friction of every (limb, hold) pair (issue 17).

The thesis gives every foot one cone, "bent 30° from the vertical towards the wall normal"
(§4.4.3), and names its error itself: a smearing foot pushes along the wall normal, an undercling
pulls downwards (§4.5, fig. 4.53). Here a foot's cone comes from the hold it is on:

- a hold with its own outward ``normal`` (``route.yaml``, an SfM hold): the cone about it;
- a ``smear`` (no hold, shoe on the wall): the cone about the wall's normal;
- a heel hook (a foot hooked on the hold, ``hooks`` in ``route.yaml`` or found by the contacts
  stage): the standing cone mirrored about the wall's plane, up and into it (``hook_normal``);
- any other hold: the thesis' standing cone turned with the wall (``foot_normal``).

Its friction is the hold's ``mu`` where given, else ``DynamicsConfig.foot_mu``. Hands stay
bilateral (a hand can pull any way on a hold, as in the thesis), so their axis is unused.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.dynamics._cones import cone_facets, foot_normal, hook_normal
from pipeline.dynamics._inverse import ContactSpec
from pipeline.errors import InputError

__all__ = ["HoldContactModel", "hold_contact_model"]

_HAND_AXIS = (0.0, 1.0, 0.0)  # bilateral: never enters a constraint
_UNILATERAL = np.array([True, True, False, False])  # RF, LF, RH, LH


@dataclass(frozen=True)
class HoldContactModel:
    """The contact model of each limb on each hold.

    Attributes
    ----------
    normals : ndarray, shape (4, n_h, 3)
        Cone axis of limb i on hold h (the direction of the hold's push on the limb), W.
    mu : ndarray, shape (4, n_h)
        Friction coefficient of limb i on hold h.
    unilateral : ndarray, shape (4,), bool
        Feet: force inside the cone; hands: bilateral.
    n_facets : int
        Facets per polyhedral cone.
    """

    normals: np.ndarray
    mu: np.ndarray
    unilateral: np.ndarray
    n_facets: int

    def spec(self, alpha: np.ndarray, near: np.ndarray, weights: np.ndarray | None = None) -> ContactSpec:
        """The contact spec of N frames whose limbs are nearest the holds ``near`` (N, 4) int, with
        availabilities ``alpha`` (N, 4) (weights 10^(4(1 - 2 alpha)) unless ``weights`` given)."""
        from pipeline.dynamics._weights import availability_to_weight

        alpha, near = np.atleast_2d(alpha), np.atleast_2d(near)
        if alpha.shape[1:] != (4,) or near.shape != alpha.shape:
            raise InputError(f"hold contacts: alpha and near must both be (N, 4); got {alpha.shape}, {near.shape}")
        limb = np.arange(4)
        w = availability_to_weight(alpha) if weights is None else np.asarray(weights, float)
        return ContactSpec(w, alpha > 0.0, self.normals[limb, near], self.mu[limb, near], self.unilateral,
                           self.n_facets)  # fmt: skip

    def facet_rows(self) -> np.ndarray:
        """Facet rows (n_unilateral, n_h, n_facets, 3) of every unilateral limb on every hold."""
        feet = np.flatnonzero(self.unilateral)
        return cone_facets(self.normals[feet], self.mu[feet], self.n_facets)

    @property
    def uniform(self) -> bool:
        """Whether every hold gives each limb the same cone (the thesis' model)."""
        return bool(np.all(self.normals == self.normals[:, :1]) and np.all(self.mu == self.mu[:, :1]))


def hold_contact_model(
    n_holds: int,
    *,
    foot_mu: float,
    foot_tilt_deg: float,
    n_facets: int,
    wall_normal: np.ndarray = (0.0, 0.0, 1.0),
    hold_normals: np.ndarray | None = None,
    hold_mu: np.ndarray | None = None,
    smear: np.ndarray | None = None,
    hooked: np.ndarray | None = None,
) -> HoldContactModel:
    """The contact model of ``n_holds`` holds on the wall with outward ``wall_normal`` (W).

    Parameters
    ----------
    wall_normal : ndarray, shape (3,) or (n_h, 3)
        The wall's outward normal, or that of the face each hold is on (a dihedral).
    hold_normals : ndarray, shape (n_h, 3), optional
        A hold's own outward normal; NaN rows (or None): the hold has none.
    hold_mu : ndarray, shape (n_h,), optional
        A hold's friction; NaN (or None): ``foot_mu``.
    smear : ndarray, shape (n_h,), bool, optional
        Holds that are smears (the shoe on the wall): cone about the wall normal.
    hooked : ndarray, shape (4, n_h), bool, optional
        Limb i heel-hooks hold h (feet only).
    """
    if n_holds < 1:
        raise InputError("hold contacts: a route needs at least one hold")
    faces = np.asarray(wall_normal, float)
    faces = np.broadcast_to(faces / np.linalg.norm(faces, axis=-1, keepdims=True), (n_holds, 3))
    normals = np.array([foot_normal(foot_tilt_deg, n) for n in faces], float)
    if smear is not None:
        normals[np.asarray(smear, bool)] = faces[np.asarray(smear, bool)]
    if hold_normals is not None:
        own = np.asarray(hold_normals, float)
        given = np.isfinite(own).all(axis=1)
        normals[given] = own[given] / np.linalg.norm(own[given], axis=1, keepdims=True)
    per_limb = np.repeat(normals[None], 4, axis=0)
    per_limb[2:] = _HAND_AXIS
    if hooked is not None:
        hooked = np.asarray(hooked, bool)
        if hooked.shape != (4, n_holds) or hooked[2:].any():
            raise InputError(f"hold contacts: hooked must be (4, {n_holds}) with feet only (RF, LF) hooking")
        for i, h in zip(*np.nonzero(hooked), strict=True):
            per_limb[i, h] = hook_normal(foot_tilt_deg, faces[h])
    mu = np.full(n_holds, float(foot_mu))
    if hold_mu is not None:
        own_mu = np.asarray(hold_mu, float)
        mu = np.where(np.isfinite(own_mu), own_mu, mu)
    return HoldContactModel(per_limb, np.repeat(mu[None], 4, axis=0), _UNILATERAL.copy(), int(n_facets))
