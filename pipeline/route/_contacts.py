"""The contact model of a route's holds: each foot's cone from the hold's normal, type and hooks."""

from __future__ import annotations

import numpy as np

from pipeline.dynamics import DynamicsConfig, HoldContactModel, hold_contact_model
from pipeline.route._faces import hold_faces
from pipeline.route._schema import LIMBS, Route

__all__ = ["route_contact_model"]


def route_contact_model(route: Route, config: DynamicsConfig) -> HoldContactModel:
    """Each limb's friction cone on each hold of ``route`` (order of ``route.holds``).

    A hold's ``normal`` and ``mu`` where ``route.yaml`` gives them; a ``smear`` about the wall's
    normal; a foot listed in a set's ``hooks`` heel-hooks that hold; else the thesis' standing cone
    (``pipeline.dynamics.hold_contact_model``).
    """
    index = {h.id: i for i, h in enumerate(route.holds)}
    hooked = np.zeros((len(LIMBS), len(route.holds)), bool)
    for cs in route.contact_sets:
        for limb in cs.hooks:
            hooked[LIMBS.index(limb), index[getattr(cs, limb)]] = True
    nan3 = (np.nan, np.nan, np.nan)
    return hold_contact_model(
        len(route.holds),
        foot_mu=config.foot_mu,
        foot_tilt_deg=config.foot_tilt_deg,
        n_facets=config.cone_facets,
        wall_normal=hold_faces(route) if route.faces else np.asarray(route.wall_normal, float),
        hold_normals=np.array([h.normal or nan3 for h in route.holds], float),
        hold_mu=np.array([np.nan if h.mu is None else h.mu for h in route.holds], float),
        smear=np.array([h.type == "smear" for h in route.holds]),
        hooked=hooked,
    )
