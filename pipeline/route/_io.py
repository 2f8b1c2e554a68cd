"""Building a :class:`Route` from ``route.yaml`` or from the contacts stage's CSV tables."""

from __future__ import annotations

import csv
from pathlib import Path

from pipeline.body._config import ClimberConfig
from pipeline.config._load import read_yaml_mapping, validate_section
from pipeline.errors import ConfigError, InputError
from pipeline.route._schema import LIMBS, Route
from pipeline.timing._config import TimingConfig

__all__ = ["load_route", "route_from_tables"]


def load_route(path: Path) -> Route:
    """Load and validate a ``route.yaml`` file.

    Parameters
    ----------
    path : Path
        YAML file with keys ``name, wall_normal, holds, contact_sets, climber, timing``.

    Returns
    -------
    Route
        The validated route.

    Raises
    ------
    ConfigError
        Unreadable file, unknown key, or an inconsistent route (the message names the file, the
        contact set and the limb).
    """
    try:
        return validate_section(Route, read_yaml_mapping(Path(path)), source=str(path))
    except ConfigError as exc:
        raise ConfigError(str(exc) if str(exc).startswith(str(path)) else f"{path}: {exc}") from None


def route_from_tables(
    contact_sets_csv: Path,
    holds_csv: Path,
    *,
    climber: ClimberConfig,
    timing: TimingConfig,
    name: str = "observed",
    wall_normal: tuple[float, float, float] = (0.0, 0.0, 1.0),
    wall_point: tuple[float, float, float] = (0.0, 0.0, 0.0),
    intervals_csv: Path | None = None,
    faces: tuple[dict, ...] = (),
) -> Route:
    """Build a route from the contacts stage's tables.

    Parameters
    ----------
    contact_sets_csv : Path
        Columns ``index, t_start, t_end, RF, LF, RH, LH`` (hold id, empty = free limb).
    holds_csv : Path
        Columns ``id, x, y, z, observations`` (wall frame, m).
    climber, timing : ClimberConfig, TimingConfig
        The run's sections.
    name : str
        Route name.
    wall_normal, wall_point : (3,)
        The wall's outward normal in W and a point of its plane, m (the wall artefact's; a tilted
        board is not vertical).
    intervals_csv : Path, optional
        The contacts stage's ``intervals.csv``: a foot whose contact on its set's hold is of
        ``kind`` ``hook`` during the set is listed in the set's ``hooks``.
    faces : tuple of dict
        The wall's other faces (``Face`` fields: ``normal``, ``point``), meeting the wall plane in
        concave corners (an SfM wall's: ``pipeline.route.concave_faces``).

    Raises
    ------
    InputError
        A missing file or column.
    ConfigError
        An inconsistent route (unknown hold id, a move that changes no limb, ...).
    """
    holds = [
        {"id": r["id"], "position": (r["x"], r["y"], r["z"]), "type": "jug"}
        for r in _rows(holds_csv, ("id", "x", "y", "z"))
    ]
    rows = _rows(contact_sets_csv, ("index", "t_start", "t_end", *LIMBS))
    try:
        rows.sort(key=lambda r: int(r["index"]))
    except ValueError as exc:
        raise InputError(f"{contact_sets_csv}: column 'index' must hold integers: {exc}") from exc
    sets = [{**{limb: (r[limb] or None) for limb in LIMBS}, "t_start": r["t_start"], "t_end": r["t_end"]} for r in rows]
    if intervals_csv is not None:
        from pipeline.dynamics import hook_contacts

        _rows(Path(intervals_csv), ("limb", "hold", "t_start", "t_end"))  # its columns, or a clear error
        hooks = hook_contacts(Path(intervals_csv))
        for cs in sets:
            span = (float(cs["t_start"]), float(cs["t_end"]))
            hooked = (f for f in ("RF", "LF") if cs[f])
            cs["hooks"] = [f for f in hooked if any(_overlap(span, iv) for iv in hooks.get((f, cs[f]), ()))]
    plane = {"wall_normal": tuple(map(float, wall_normal)), "wall_point": tuple(map(float, wall_point)),
             "faces": list(faces)}  # fmt: skip
    data = {"name": name, "holds": holds, "contact_sets": sets, "climber": climber, "timing": timing, **plane}
    source = f"{contact_sets_csv} + {holds_csv}"
    try:
        return validate_section(Route, data, source=source)
    except ConfigError as exc:
        raise ConfigError(str(exc) if str(exc).startswith(source) else f"{source}: {exc}") from None


def _overlap(a: tuple[float, float], b: tuple[float, float]) -> bool:
    return a[0] <= b[1] and b[0] <= a[1]


def _rows(path: Path, columns: tuple[str, ...]) -> list[dict[str, str]]:
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: table not found; run the contacts stage first")
    with path.open(newline="") as fh:
        reader = csv.DictReader(fh)
        missing = [c for c in columns if c not in (reader.fieldnames or [])]
        if missing:
            raise InputError(f"{path}: missing column(s) {missing}; expected {list(columns)}")
        try:
            return list(reader)
        except csv.Error as exc:
            raise InputError(f"{path}: bad CSV: {exc}") from exc
