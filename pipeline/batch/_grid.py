"""The grid of a sweep: ``--grid timing.n_x=12,24,timing.n_id=48,96`` over a route's settings.

A key is a setting of the route file's ``timing`` or ``climber`` section (``pipeline.route.Route``),
dotted (``timing.subkeys_per_interval``, ``climber.mass_kg``), or one of two names for the sizes of
the timing problem (thesis §4.4.2): ``timing.n_x``, the optimisation intervals N_x of the whole
route (a multiple of its moves: ``subkeys_per_interval = N_x / moves``), and ``timing.n_id``, its
inverse-dynamics frames N_id (``id_frames_per_x = N_id / N_x``). Values are YAML scalars; the grid
is every combination, the first key varying slowest.
"""

from __future__ import annotations

import itertools
import types
import typing
from dataclasses import dataclass
from typing import Any

import yaml
from pydantic import BaseModel

from pipeline.batch._errors import UsageError
from pipeline.config import validate_section
from pipeline.errors import ConfigError

__all__ = ["ALIASES", "GridError", "GridPoint", "grid_points", "parse_grid", "sweep_keys"]

#: The sweep's own names for the sizes of the timing problem, and the setting each one sets.
ALIASES = {"timing.n_x": "timing.subkeys_per_interval", "timing.n_id": "timing.id_frames_per_x"}
_SECTIONS = ("timing", "climber")


class GridError(UsageError):
    """A ``--grid`` that cannot be read: a usage error (exit 2), naming the valid keys."""


@dataclass(frozen=True)
class GridPoint:
    """One point of the grid: its values by grid key, and the route with them applied (or why not)."""

    index: int
    values: dict[str, Any]
    route: Any = None  # pipeline.route.Route
    error: str = ""

    @property
    def label(self) -> str:
        return ", ".join(f"{k}={v}" for k, v in self.values.items())


def sweep_keys() -> list[str]:
    """Every key a grid may sweep."""
    from pipeline.route import Route

    keys = []
    for section in _SECTIONS:
        keys += _leaves(_model_of(Route.model_fields[section].annotation), section)
    return sorted(keys) + sorted(ALIASES)


def parse_grid(specs: list[str]) -> dict[str, list[Any]]:
    """``["timing.n_x=12,24,timing.n_id=48"]`` -> ``{"timing.n_x": [12, 24], "timing.n_id": [48]}``.

    A comma-separated item with ``=`` starts a key, the items after it are more of its values;
    ``--grid`` may be given several times. Raises :class:`GridError` for an unknown key, a key given
    twice, a key without values, or two keys that set the same setting.
    """
    grid: dict[str, list[Any]] = {}
    key = None
    for item in (part.strip() for spec in specs for part in spec.split(",")):
        if "=" in item:
            key, item = (s.strip() for s in item.split("=", 1))
            if key in grid:
                raise GridError(f"--grid: {key} is given twice; list all its values after one {key}=")
            grid[key] = []
        if key is None:
            raise GridError(f"--grid {','.join(specs)!r}: expected KEY=V1,V2,... (e.g. timing.n_x=12,24)")
        if item:
            grid[key].append(yaml.safe_load(item))
    if not grid:
        raise GridError("--grid: no keys; e.g. --grid timing.n_x=12,24,timing.n_id=48,96")
    valid = sweep_keys()
    for key, values in grid.items():
        if key not in valid:
            raise GridError(f"--grid: unknown key {key!r}; valid keys: {', '.join(valid)}")
        if not values:
            raise GridError(f"--grid: {key} has no values; e.g. {key}=V1,V2")
    for alias, setting in ALIASES.items():
        if alias in grid and setting in grid:
            raise GridError(f"--grid: {alias} and {setting} set the same thing; sweep one of them")
    return grid


def grid_points(route, grid: dict[str, list[Any]], *, source: str = "route") -> list[GridPoint]:
    """Every combination of ``grid`` applied to ``route``; a point whose values the route's
    validation refuses carries its error instead of a route."""
    points = []
    for index, combo in enumerate(itertools.product(*grid.values())):
        values = dict(zip(grid, combo, strict=True))
        try:
            points.append(GridPoint(index, values, route=_applied(route, values, source)))
        except ConfigError as exc:
            points.append(GridPoint(index, values, error=str(exc)))
    return points


def _applied(route, values: dict[str, Any], source: str):
    from pipeline.route import Route
    from pipeline.timing import sample_counts

    data = route.model_dump(mode="json")
    settings = {k: v for k, v in values.items() if k not in ALIASES}
    moves = route.n_keys - 1
    if "timing.n_x" in values:
        n_x = values["timing.n_x"]
        if not isinstance(n_x, int) or isinstance(n_x, bool) or n_x < moves or n_x % moves:
            raise ConfigError(f"timing.n_x = {n_x!r}: N_x must be a multiple of the route's {moves} moves "
                              f"(e.g. {', '.join(str(moves * k) for k in (1, 2, 4, 8))})")  # fmt: skip
        settings["timing.subkeys_per_interval"] = n_x // moves
    for key, value in settings.items():
        _set(data, key.split("."), value)
    point = validate_section(Route, data, source=f"{source} at {_label(values)}")
    if "timing.n_id" in values:
        n_x, _ = sample_counts(point.n_keys, point.timing.subkeys_per_interval, 1.0)
        n_id = values["timing.n_id"]
        if not isinstance(n_id, int) or isinstance(n_id, bool):
            raise ConfigError(f"timing.n_id = {n_id!r}: N_id is a whole number of frames")
        _set(data, ["timing", "id_frames_per_x"], n_id / n_x)
        try:
            point = validate_section(Route, data, source=f"{source} at {_label(values)}")
        except ConfigError as exc:
            raise ConfigError(f"{exc}\n  (timing.n_id = {n_id} with N_x = {n_x} sets timing.id_frames_per_x = "
                              f"N_id / N_x = {n_id / n_x:g})") from None  # fmt: skip
        if sample_counts(point.n_keys, point.timing.subkeys_per_interval, point.timing.id_frames_per_x)[1] != n_id:
            raise ConfigError(f"timing.n_id = {n_id}: not reachable with N_x = {n_x}")
    return point


def _set(data: dict, path: list[str], value: Any) -> None:
    for part in path[:-1]:
        if data.get(part) is None:  # an optional section left out (climber.segment_lengths)
            data[part] = {}
        data = data[part]
    data[path[-1]] = value


def _label(values: dict[str, Any]) -> str:
    return ", ".join(f"{k}={v}" for k, v in values.items())


def _model_of(annotation: Any) -> type[BaseModel] | None:
    """The model class of a field's annotation (``Model`` or ``Model | None``), else None."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    if typing.get_origin(annotation) in (typing.Union, types.UnionType):
        models = [m for a in typing.get_args(annotation) if (m := _model_of(a)) is not None]
        return models[0] if len(models) == 1 else None
    return None


def _leaves(model: type[BaseModel], prefix: str) -> list[str]:
    keys = []
    for name, field in model.model_fields.items():
        nested = _model_of(field.annotation)
        keys += _leaves(nested, f"{prefix}.{name}") if nested is not None else [f"{prefix}.{name}"]
    return keys
