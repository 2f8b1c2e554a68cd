"""The friction cones of the timing problem's frame QPs, frame by frame from the holds (issue 17).

Each foot's cone is that of the hold it is nearest (the hold its availability alpha measures,
eq. 4.15): a route's holds can give a foot a standing, smearing or hooking cone. Away from every
hold the foot's force is priced out by its weight (alpha -> 0), so which hold's cone it has there
does not matter. The cone is piecewise constant along the path: its derivative is zero and the
adjoint needs no term for it.
"""

from __future__ import annotations

import numpy as np

from pipeline.dynamics import HoldContactModel
from pipeline.timing._kkt import cone_rays

__all__ = ["FrameCones"]


class FrameCones:
    """Facet rows G (N, m, 3 n_c) and extreme rays of every frame's cones.

    Parameters
    ----------
    model : HoldContactModel
        Cone axis and friction of each limb on each hold.
    """

    def __init__(self, model: HoldContactModel) -> None:
        self.feet = np.flatnonzero(model.unilateral)
        self.n_contacts, self.n_facets = model.unilateral.size, model.n_facets
        self._rows = model.facet_rows()  # (n_u, n_h, nf, 3)
        self.uniform = model.uniform
        n_h = self._rows.shape[1]
        # G of one frame with every foot on hold h, for each h: its rays (contact -> (n_r, 3))
        per_hold = [cone_rays(self.rows(np.full((1, self.n_contacts), h))[0]) for h in range(n_h)]
        self._rays = {i: np.stack([r[i] for r in per_hold]) for i in per_hold[0]}  # i -> (n_h, n_r, 3)

    def rows(self, near: np.ndarray) -> np.ndarray:
        """Facet rows (N, m, 3 n_c) for the nearest holds ``near`` (N, n_c) int."""
        near = np.atleast_2d(near)
        nf = self.n_facets
        G = np.zeros((near.shape[0], self.feet.size * nf, 3 * self.n_contacts))
        for j, i in enumerate(self.feet):
            G[:, j * nf : (j + 1) * nf, 3 * i : 3 * i + 3] = self._rows[j, near[:, i]]
        return G

    def rays(self, near: np.ndarray) -> dict[int, np.ndarray]:
        """Extreme rays per unilateral contact: (n_r, 3) when every hold's cone is the same, else
        (N, n_r, 3) for the nearest holds ``near`` (N, n_c)."""
        if self.uniform:
            return {i: r[0] for i, r in self._rays.items()}
        near = np.atleast_2d(near)
        return {i: r[near[:, i]] for i, r in self._rays.items()}
