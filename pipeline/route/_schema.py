"""The route model: holds in the wall frame and the ordered contact sets that climb them.

See ``fixtures/routes/README.md`` for the YAML layout. Limbs are ordered RF, LF, RH, LH.
"""

from __future__ import annotations

from typing import Any, Literal

import numpy as np
from pydantic import Field, field_validator, model_validator

from pipeline.body._config import ClimberConfig
from pipeline.config._base import StrictModel
from pipeline.errors import ConfigError
from pipeline.timing._config import TimingConfig

__all__ = ["HOLD_TYPES", "LIMBS", "ContactSet", "Face", "Hold", "Route"]

LIMBS: tuple[str, ...] = ("RF", "LF", "RH", "LH")
HOLD_TYPES = ("jug", "crimp", "sloper", "pinch", "pocket", "sidepull", "undercling", "foothold", "smear", "volume")
FOOT_ONLY = ("foothold", "smear")

Vec3 = tuple[float, float, float]


def _unit(n: Vec3) -> Vec3:
    norm = float(np.linalg.norm(n))
    if norm < 1e-9:
        raise ValueError("normal must be a non-zero vector")
    return tuple(float(c) / norm for c in n)


def _as_id(value: Any) -> Any:
    """Hold ids are strings; YAML integers (the thesis numbers holds 1..34) are accepted."""
    return str(value) if isinstance(value, int) and not isinstance(value, bool) else value


class Hold(StrictModel):
    """One hold: a single contact point on the wall (§4.4.1: the hold point farthest from the wall)."""

    id: str = Field(min_length=1, description="Unique hold id, e.g. '12' or 'top'.")
    position: Vec3 = Field(description="Contact point in the wall frame W (x right, y up, z out), m.")
    normal: Vec3 | None = Field(
        None,
        description="Outward unit normal in W, the axis of a foot's friction cone on this hold; None: the "
        "thesis' standing cone turned with the wall (a smear: the wall's normal).",
    )
    mu: float | None = Field(None, gt=0.0, le=3.0, description="Friction coefficient; None: dynamics.foot_mu.")
    type: Literal[HOLD_TYPES] = Field("jug", description="Hold kind; 'foothold'/'smear' are for feet only.")

    _coerce_id = field_validator("id", mode="before")(_as_id)

    _unit_normal = field_validator("normal")(lambda n: None if n is None else _unit(n))


class Face(StrictModel):
    """One more planar face of a wall that is not one plane: a dihedral's second face, a volume's side."""

    normal: Vec3 = Field(description="Outward unit normal in W (normalised on load).")
    point: Vec3 = Field(description="A point of the face's plane in W, m.")
    name: str | None = Field(None, description="Label, e.g. 'right face'.")

    _unit_normal = field_validator("normal")(lambda n: _unit(n))


class ContactSet(StrictModel):
    """One contact set: the hold each limb is on (None: in the air). A YAML list [RF, LF, RH, LH] works too."""

    RF: str | None = None
    LF: str | None = None
    RH: str | None = None
    LH: str | None = None
    name: str | None = Field(None, description="Label, e.g. 'A1' (thesis table 4.6).")
    com: Vec3 | None = Field(None, description="Keypose hint: CoM in W, m (for sets with no contact, a flight).")
    t_start: float | None = Field(None, description="Observed start time, s (from the contacts stage).")
    t_end: float | None = Field(None, description="Observed end time, s.")
    hooks: tuple[Literal["RF", "LF"], ...] = Field(
        (), description="Feet that heel-hook their hold in this set (pulling up and into the wall), e.g. [RF]."
    )

    @model_validator(mode="before")
    @classmethod
    def _from_list(cls, data: Any) -> Any:
        if isinstance(data, list | tuple):
            if len(data) != len(LIMBS):
                raise ValueError(f"a contact set list needs 4 entries [RF, LF, RH, LH], got {len(data)}")
            data = dict(zip(LIMBS, data, strict=True))
        if isinstance(data, dict):
            data = {k: (_as_id(v) if k in LIMBS else v) for k, v in data.items()}
        return data

    def holds(self) -> tuple[str | None, ...]:
        """Hold id per limb, in the order RF, LF, RH, LH."""
        return (self.RF, self.LF, self.RH, self.LH)

    def label(self, index: int) -> str:
        """How errors name this set: its name if any, else its 1-based number."""
        return f"contact set {index + 1}" + (f" ({self.name})" if self.name else "")


class Route(StrictModel):
    """A route (``route.yaml``): holds, the ordered contact sets, the climber and the solver settings."""

    name: str = Field("route", description="Route name, used in reports.")
    wall_normal: Vec3 = Field((0.0, 0.0, 1.0), description="Outward wall normal in W (planar wall).")
    wall_point: Vec3 = Field((0.0, 0.0, 0.0), description="A point of the wall plane in W, m.")
    faces: tuple[Face, ...] = Field(
        (),
        description="More planar faces beyond the wall plane, forming concave corners with it (a dihedral, an "
        "open book): the climber stays in front of every face.",
    )
    holds: tuple[Hold, ...] = Field(min_length=1)
    contact_sets: tuple[ContactSet, ...] = Field(min_length=2, description="Ordered; a move = two successive sets.")
    climber: ClimberConfig = Field(default_factory=ClimberConfig)
    timing: TimingConfig = Field(default_factory=TimingConfig)

    @model_validator(mode="after")
    def _check(self) -> Route:
        # Raises ConfigError (not ValueError) so pydantic lets it through unwrapped, without echoing the input.
        ids = [h.id for h in self.holds]
        dup = sorted({i for i in ids if ids.count(i) > 1})
        if dup:
            raise ConfigError(f"holds: duplicate hold id(s) {dup}; every hold id must be unique")
        by_id = {h.id: h for h in self.holds}
        for k, cs in enumerate(self.contact_sets):
            _check_set(k, cs, by_id)
            if k > 0 and cs.holds() == self.contact_sets[k - 1].holds():
                raise ConfigError(
                    f"{cs.label(k)} is identical to {self.contact_sets[k - 1].label(k - 1)}: "
                    "a move must change at least one limb; merge or remove one of them"
                )
        return self

    def hold(self, hold_id: str) -> Hold:
        """The hold with this id."""
        return {h.id: h for h in self.holds}[hold_id]

    def hold_positions(self) -> np.ndarray:
        """All hold points, shape (n_h, 3), wall frame, m (order of ``holds``)."""
        return np.array([h.position for h in self.holds], dtype=float)

    def set_positions(self, k: int) -> np.ndarray:
        """Hold point per limb of contact set ``k``, shape (4, 3), NaN where a limb is free."""
        out = np.full((len(LIMBS), 3), np.nan)
        for i, hid in enumerate(self.contact_sets[k].holds()):
            if hid is not None:
                out[i] = self.hold(hid).position
        return out

    def planes(self) -> tuple[np.ndarray, np.ndarray]:
        """The wall's planes: outward unit normals (n_p, 3) and offsets (n_p,), the wall plane first;
        a point p is ``n @ p - offset`` in front of each (W, m)."""
        normals = np.array([self.wall_normal, *(f.normal for f in self.faces)], float)
        points = np.array([self.wall_point, *(f.point for f in self.faces)], float)
        return normals, np.einsum("ij,ij->i", normals, points)

    @property
    def n_keys(self) -> int:
        """Number of contact sets = keyposes."""
        return len(self.contact_sets)


def _check_set(k: int, cs: ContactSet, by_id: dict[str, Hold]) -> None:
    for limb, hid in zip(LIMBS, cs.holds(), strict=True):
        if hid is None:
            continue
        if hid not in by_id:
            raise ConfigError(
                f"{cs.label(k)}, limb {limb}: unknown hold id {hid!r}; "
                f"add it to 'holds' or use one of {sorted(by_id)[:8]}..."
            )
        if limb.endswith("H") and by_id[hid].type in FOOT_ONLY:
            raise ConfigError(f"{cs.label(k)}, limb {limb}: hold {hid!r} is a {by_id[hid].type}, feet only")
    for limb in cs.hooks:
        if getattr(cs, limb) is None:
            raise ConfigError(f"{cs.label(k)}: {limb} in hooks is on no hold; give it one or drop the hook")
    if cs.t_start is not None and cs.t_end is not None and cs.t_end < cs.t_start:
        raise ConfigError(f"{cs.label(k)}: t_end {cs.t_end} is before t_start {cs.t_start}")
