"""Files of the dynamics stage: timed trajectory and contact intervals in, per-frame results out.

In:
- trajectory NPZ: ``t`` (N,) s, regular; ``q`` (N, nq) body-model configurations (see
  ``pipeline/body/README.md`` for the q layout).
- contact intervals CSV: header with at least ``limb, t_start, t_end`` (limb in RF, LF, RH, LH;
  other columns, e.g. the contacts stage's ``hold``, are ignored); one row per contact.

Out (``write_results``):
- ``dynamics.npz``: ``t`` (N,), ``q`` (N, nq), ``v``/``a`` (N, nv), ``alpha`` (N, 4) contact
  availability, ``f`` (N, 4, 3) contact forces on the climber (wall frame, N; NaN if infeasible),
  ``tau`` (N, nv-6) joint torques (N m, pinocchio joint axes), ``residual`` (N,) eq. 3.1 root
  residual, ``friction_violation`` (N,) N, ``unsupported_force`` (N,) N, ``status`` (N,) int8
  (0 ok, 1 infeasible, 2 unsupported), ``cost`` (N,).
- ``frames.csv``: ``t, status, residual, friction_violation, unsupported_force`` then
  ``RF_fx, RF_fy, RF_fz, ..., LH_fz``.
- ``summary.json``: frame counts per status, max residual / violation, mass, config.
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pipeline.body import LIMBS
from pipeline.dynamics._inverse import IDResult
from pipeline.errors import InputError

__all__ = ["DynamicsOutput", "hook_contacts", "hook_frames", "read_intervals", "read_trajectory", "write_results"]

STATUS_NAMES = ("ok", "infeasible", "unsupported")


def read_trajectory(path: Path, nq: int) -> tuple[np.ndarray, np.ndarray]:
    """``(t (N,), q (N, nq))`` from a trajectory NPZ; missing keys / shapes are InputErrors."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: trajectory file not found")
    try:
        with np.load(path, allow_pickle=False) as npz:
            if not hasattr(npz, "files"):
                raise ValueError("a single array, not an NPZ archive")
            for key in ("t", "q"):
                if key not in npz:
                    raise InputError(f"{path}: missing array {key!r}; expected 't' (N,) and 'q' (N, {nq})")
            t, q = np.asarray(npz["t"], float), np.asarray(npz["q"], float)
    except (ValueError, OSError, EOFError, TypeError) as exc:  # pickles, random bytes, truncated archives
        raise InputError(f"{path}: not a trajectory NPZ ({exc}); give an .npz with arrays t (N,) and q (N, "
                         f"{nq}), e.g. a run's bodyfit/trajectory.npz") from None  # fmt: skip
    if t.ndim != 1 or q.shape != (t.size, nq):
        raise InputError(f"{path}: t has shape {t.shape} and q {q.shape}; expected (N,) and (N, {nq})")
    if not (np.isfinite(t).all() and np.isfinite(q).all()):
        raise InputError(f"{path}: t or q holds NaN or infinite values; give a trajectory without gaps")
    if t.size > 1 and not (np.diff(t) > 0).all():
        raise InputError(f"{path}: the times t do not increase from frame to frame; sort or resample the trajectory")
    return t, q


def hook_frames(path: Path, t: np.ndarray) -> np.ndarray:
    """(N, 4) bool, limbs RF, LF, RH, LH: the frames at times ``t`` (N,) s inside a contact whose
    ``kind`` column is ``hook`` (a heel hook); all False when the CSV has no ``kind`` column.
    ``path`` is checked by :func:`read_intervals`."""
    t = np.asarray(t, float)
    hooking = np.zeros((len(t), len(LIMBS)), bool)
    for (limb, _), spans in hook_contacts(path).items():
        for t0, t1 in spans:
            hooking[:, LIMBS.index(limb)] |= (t >= t0) & (t <= t1)
    return hooking


def foot_hold_frames(path: Path, t: np.ndarray) -> np.ndarray:
    """(N, 2) str, feet RF, LF: the ``hold`` of the contact each foot is in at times ``t`` (N,) s
    ("" outside every contact, or when the CSV has no ``hold`` column)."""
    t = np.asarray(t, float)
    holds = np.full((len(t), 2), "", dtype=object)
    with open(path, newline="") as fh:
        for row in csv.DictReader(fh):
            if row.get("limb") in ("RF", "LF") and row.get("hold"):
                inside = (t >= float(row["t_start"])) & (t <= float(row["t_end"]))
                holds[inside, LIMBS.index(row["limb"])] = row["hold"]
    return holds


def hook_contacts(path: Path) -> dict[tuple[str, str], list[tuple[float, float]]]:
    """(limb, hold) -> the time spans (s) of its contacts of ``kind`` ``hook`` in an ``intervals.csv``
    (none when the CSV has no ``kind`` column)."""
    out: dict[tuple[str, str], list[tuple[float, float]]] = {}
    with open(path, newline="") as fh:
        for row in csv.DictReader(fh):
            if (row.get("kind") or "") == "hook" and row.get("limb") in LIMBS:
                span = (float(row["t_start"]), float(row["t_end"]))
                out.setdefault((row["limb"], row.get("hold") or ""), []).append(span)
    return out


def read_intervals(path: Path) -> list[list[tuple[float, float]]]:
    """Contact intervals per limb (RF, LF, RH, LH order) from a CSV with ``limb, t_start, t_end``."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: contact intervals file not found")
    intervals: list[list[tuple[float, float]]] = [[] for _ in LIMBS]
    with open(path, newline="") as fh:
        reader = csv.DictReader(fh)
        missing = {"limb", "t_start", "t_end"} - set(reader.fieldnames or ())
        if missing:
            raise InputError(f"{path}: missing column(s) {sorted(missing)}; need limb, t_start, t_end")
        for line, row in enumerate(reader, start=2):
            if row["limb"] not in LIMBS:
                raise InputError(f"{path}:{line}: limb {row['limb']!r} is not one of {', '.join(LIMBS)}")
            try:
                span = (float(row["t_start"]), float(row["t_end"]))
            except (ValueError, TypeError):
                raise InputError(f"{path}:{line}: t_start/t_end must be numbers (s)") from None
            if not (np.isfinite(span).all() and span[1] >= span[0]):
                raise InputError(f"{path}:{line}: interval {span} must be finite and end after it starts (s)")
            intervals[LIMBS.index(row["limb"])].append(span)
    return intervals


def write_results(out: Path, t, q, v, a, alpha, result: IDResult, summary_extra: dict) -> None:
    """Write ``dynamics.npz``, ``frames.csv`` and ``summary.json`` into ``out``."""
    out = Path(out)
    np.savez(
        out / "dynamics.npz",
        t=t,
        q=q,
        v=v,
        a=a,
        alpha=alpha,
        f=result.f,
        tau=result.tau,
        residual=result.residual,
        friction_violation=result.friction_violation,
        unsupported_force=result.unsupported_force,
        status=result.status,
        cost=result.cost,
    )
    header = ["t", "status", "residual", "friction_violation", "unsupported_force"]
    header += [f"{limb}_f{c}" for limb in LIMBS for c in "xyz"]
    with open(out / "frames.csv", "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(header)
        for k in range(t.size):
            row = [
                t[k],
                STATUS_NAMES[result.status[k]],
                result.residual[k],
                result.friction_violation[k],
                result.unsupported_force[k],
                *result.f[k].ravel(),
            ]
            writer.writerow([f"{x:.9g}" if isinstance(x, float | np.floating) else x for x in row])
    counts = {name: int((result.status == i).sum()) for i, name in enumerate(STATUS_NAMES)}
    summary = {
        "frames": int(t.size),
        "status_counts": counts,
        "max_residual": float(np.nanmax(result.residual, initial=0.0)),
        "max_friction_violation_N": float(np.nanmax(result.friction_violation, initial=0.0)),
        **summary_extra,
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=1) + "\n")


@dataclass(frozen=True)
class DynamicsOutput:
    """The arrays of ``dynamics.npz`` (see the module docstring for shapes and units)."""

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    alpha: np.ndarray
    f: np.ndarray
    tau: np.ndarray
    residual: np.ndarray
    friction_violation: np.ndarray
    unsupported_force: np.ndarray
    status: np.ndarray
    cost: np.ndarray

    @classmethod
    def read(cls, path: Path) -> DynamicsOutput:
        """Load a ``dynamics.npz``."""
        with np.load(path, allow_pickle=False) as npz:
            return cls(**{name: npz[name] for name in cls.__dataclass_fields__})
