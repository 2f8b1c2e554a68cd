"""Holds: a route's holds, the scene's inline holds and seeded decoration, as shaded lobes on the wall.

A hold's *point* (what the truth reports, what limbs touch) is the route's position, or for other
holds the lobe's outermost point. Its shape is one to three ellipsoid lobes sitting on the wall
(only the part in front of the wall's tangent plane is visible), sized by the hold type.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from pipeline.errors import ConfigError
from pipeline.route import HOLD_TYPES, Route
from pipeline.synth._raycast import Primitive
from pipeline.synth._scene_wall import HoldsConfig
from pipeline.synth._surface import WallSurface

__all__ = ["HOLD_GROUP", "HoldInstance", "hold_primitives", "place_holds"]

#: Group ids of holds in the render's id buffer: HOLD_GROUP + hold index.
HOLD_GROUP = 1000
#: Lobe semi-axes (along, across) in m per type; the height is the hold's protrusion.
_SIZES = {
    "jug": (0.075, 0.05), "crimp": (0.07, 0.022), "sloper": (0.10, 0.085), "pinch": (0.035, 0.08),
    "pocket": (0.055, 0.05), "sidepull": (0.06, 0.035), "undercling": (0.065, 0.035),
    "foothold": (0.035, 0.028), "smear": (0.03, 0.03), "volume": (0.25, 0.2),
}  # fmt: skip
_PALETTE = (
    (220, 30, 30), (30, 80, 220), (40, 170, 60), (240, 210, 30), (250, 120, 20), (140, 50, 180),
    (250, 110, 170), (30, 30, 30), (235, 235, 235), (20, 170, 170),
)  # fmt: skip


@dataclass(frozen=True)
class HoldInstance:
    """One rendered hold: id, point (3,) in W, its wall foot uv (2,), type, colour (RGB), source."""

    id: str
    point: np.ndarray
    uv: np.ndarray
    type: str
    colour: tuple[int, int, int]
    source: str  # "route", "scene" or "extra"


def place_holds(spec: HoldsConfig, route: Route | None, surface: WallSurface, seed: int) -> list[HoldInstance]:
    """Every hold of the scene, route holds first (their order), then inline, then decoration."""
    rng = np.random.default_rng([seed, 303])
    holds = []
    for h in route.holds if route else ():
        uv = surface.to_uv(np.array(h.position))[0]
        holds.append(HoldInstance(h.id, np.array(h.position, float), uv, h.type, _colour(rng), "route"))
    for item in spec.items:
        if item.type not in HOLD_TYPES:
            raise ConfigError(f"scene holds.items[{item.id}]: unknown type {item.type!r}; use one of {HOLD_TYPES}")
        holds.append(_on_wall(item.id, np.array(item.uv_m), item.type, item.colour or _colour(rng), "scene",
                              surface, spec.protrusion_m))  # fmt: skip
    _check_unique([h.id for h in holds])
    holds += _decoration(spec, surface, rng, [h.uv for h in holds])
    return holds


def _on_wall(hid, uv, kind, colour, source, surface: WallSurface, protrusion: float) -> HoldInstance:
    point = surface.to_world(uv)[0] + protrusion * surface.normal(uv)[0]
    return HoldInstance(hid, point, np.asarray(uv, float), kind, tuple(colour), source)


def _colour(rng: np.random.Generator) -> tuple[int, int, int]:
    return _PALETTE[int(rng.integers(len(_PALETTE)))]


def _check_unique(ids: list[str]) -> None:
    dup = sorted({i for i in ids if ids.count(i) > 1})
    if dup:
        raise ConfigError(f"scene holds: duplicate hold id(s) {dup} (route + items); rename the scene's items")


def _decoration(spec: HoldsConfig, surface: WallSurface, rng: np.random.Generator, taken: list) -> list[HoldInstance]:
    """``spec.extra`` holds at random places at least 0.2 m from the others (seeded)."""
    (u0, u1), (v0, v1) = surface.spec.u_range_m, surface.spec.v_range_m
    out, taken = [], [np.asarray(t) for t in taken]
    kinds = [k for k in HOLD_TYPES if k != "volume"]
    for _ in range(spec.extra * 20):
        if len(out) == spec.extra:
            break
        uv = np.array([rng.uniform(u0 + 0.1, u1 - 0.1), rng.uniform(v0 + 0.15, v1 - 0.1)])
        if taken and min(np.linalg.norm(uv - t) for t in taken) < 0.2:
            continue
        kind = kinds[int(rng.integers(len(kinds)))]
        out.append(_on_wall(f"x{len(out)}", uv, kind, _colour(rng), "extra", surface,
                            float(rng.uniform(0.6, 1.2)) * spec.protrusion_m))  # fmt: skip
        taken.append(uv)
    return out


def hold_primitives(holds: list[HoldInstance], surface: WallSurface, seed: int) -> list[Primitive]:
    """Lobes of every hold (W), seeded shapes; group id = HOLD_GROUP + index."""
    rng = np.random.default_rng([seed, 404])
    prims = []
    for k, hold in enumerate(holds):
        foot = surface.to_world(hold.uv)[0]
        n = surface.normal(hold.uv)[0]
        height = max(float((hold.point - foot) @ n), 0.008)
        along, across = _SIZES[hold.type]
        e1 = _tangent(n, rng.uniform(0, np.pi))
        e2 = np.cross(n, e1)
        colour = np.array(hold.colour[::-1], np.float32)
        lobes = [(np.zeros(2), 1.0)] + [(rng.uniform(-0.5, 0.5, 2), rng.uniform(0.45, 0.8))
                                          for _ in range(int(rng.integers(0, 3)))]  # fmt: skip
        for offset, size in lobes:
            centre = foot + offset[0] * along * e1 + offset[1] * across * e2
            radii = np.array([along * size, across * size, height * (size if size < 1 else 1.0)])
            prims.append(Primitive("ellipsoid", centre, radii, colour * rng.uniform(0.85, 1.0), HOLD_GROUP + k,
                                   axes=np.column_stack([e1, e2, n]), clip=(foot, n)))  # fmt: skip
    return prims


def _tangent(n: np.ndarray, angle: float) -> np.ndarray:
    """Unit vector in the plane normal to ``n``, at ``angle`` from the horizontal."""
    x = np.cross([0.0, 1.0, 0.0], n)
    x = x / np.linalg.norm(x) if np.linalg.norm(x) > 1e-6 else np.array([1.0, 0.0, 0.0])
    y = np.cross(n, x)
    return np.cos(angle) * x + np.sin(angle) * y
