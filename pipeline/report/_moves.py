"""The per-move comparison of observed and optimal timing (thesis §4.4.3, fig. 4.47, tab. 4.11).

A move k goes from contact set k to set k+1. The observed keypose instant of set k is the time it
is established (``t_start``); its observed *dwell* is how long it is held (``t_end − t_start``)
when all four limbs are on holds (a set with a limb in the air is part of a move):
contact adjustment, observation, rest — what the physics does not model (§4.4.3, 30 % moving /
70 % still). The optimal keypose instants come from the timing optimisation of the same sets.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass

import numpy as np

__all__ = ["MoveRow", "ObservedSets", "hold_label", "move_table", "totals"]

LIMBS = ("RF", "LF", "RH", "LH")


@dataclass(frozen=True)
class ObservedSets:
    """Observed contact sets: ``holds`` (K, 4) hold id or None per limb (RF, LF, RH, LH),
    ``t_start``/``t_end`` (K,) s in video time, ``names`` (K,) labels."""

    names: tuple[str, ...]
    holds: tuple[tuple[str | None, ...], ...]
    t_start: np.ndarray
    t_end: np.ndarray


@dataclass(frozen=True)
class MoveRow:
    """One row of the coach's table; times in s, energy ∫‖τ‖² dt in N²·m²·s. ``holds``: where each
    moving limb goes, e.g. ``"RH → F12, LF off"`` (hold names from ``holds.csv``, else ``#<id>``)."""

    index: int
    move: str
    limbs: str
    holds: str
    video_time_s: float
    observed_s: float
    optimal_s: float
    difference_s: float
    dwell_s: float
    supports: int
    available_supports: int
    energy_optimal: float
    energy_observed: float
    flags: tuple[str, ...]

    def to_json(self) -> dict:
        return asdict(self)


def move_table(
    observed: ObservedSets,
    optimal_key_times: np.ndarray,
    *,
    energy_optimal: np.ndarray,
    energy_observed: np.ndarray | None = None,
    latency_threshold_s: float = 0.5,
    hesitation_threshold_s: float = 0.5,
    hold_names: Mapping[str, str] | None = None,
) -> list[MoveRow]:
    """One :class:`MoveRow` per move; ``optimal_key_times`` (K,) s, ``energy_*`` (K−1,);
    ``hold_names``: hold id → name (``holds.csv``'s ``name``; an id without one shows as ``#<id>``)."""
    k = len(observed.names)
    if optimal_key_times.shape != (k,) or energy_optimal.shape != (k - 1,):
        raise ValueError(
            f"expected {k} optimal key times and {k - 1} energies, got "
            f"{optimal_key_times.shape} and {energy_optimal.shape}"
        )
    rows = []
    for i in range(k - 1):
        rows.append(
            _row(
                observed,
                optimal_key_times,
                i,
                energy_optimal,
                energy_observed,
                latency_threshold_s,
                hesitation_threshold_s,
                hold_names or {},
            )
        )
    return rows


def hold_label(hold: str, names: Mapping[str, str]) -> str:
    """A hold as the coach reads it: its name, or ``#<id>`` when it has none."""
    return names.get(hold) or f"#{hold}"


def hold_or_off(hold: str | None, names: Mapping[str, str]) -> str:
    """Where a limb is, as the move table says it: its hold's label, or ``off``."""
    return "off" if hold is None else hold_label(hold, names)


def _placement(limb: str, hold: str | None, names: Mapping[str, str]) -> str:
    return f"{limb} off" if hold is None else f"{limb} → {hold_label(hold, names)}"


def _row(obs, opt_times, i, e_opt, e_obs, latency_s, hesitation_s, names) -> MoveRow:
    observed_s = float(obs.t_start[i + 1] - obs.t_start[i])
    optimal_s = float(opt_times[i + 1] - opt_times[i])
    # Only a set with every limb on a hold is a still phase; a set with a limb in the air is
    # itself part of a move, its duration is moving time.
    dwell = float(obs.t_end[i] - obs.t_start[i]) if None not in obs.holds[i] else 0.0
    changed = [limb for j, limb in enumerate(LIMBS) if obs.holds[i][j] != obs.holds[i + 1][j]]
    supports = sum(1 for j in range(4) if obs.holds[i][j] is not None and obs.holds[i][j] == obs.holds[i + 1][j])
    available = 4 - _needed_changes(obs, i)
    flags = _flags(observed_s - optimal_s, dwell, supports, available, latency_s, hesitation_s)
    return MoveRow(
        index=i,
        move=f"{obs.names[i]}→{obs.names[i + 1]}",
        limbs="+".join(changed) or "-",
        holds=", ".join(_placement(limb, obs.holds[i + 1][LIMBS.index(limb)], names) for limb in changed) or "-",
        video_time_s=float(obs.t_start[i]),
        observed_s=observed_s,
        optimal_s=optimal_s,
        difference_s=observed_s - optimal_s,
        dwell_s=dwell,
        supports=supports,
        available_supports=available,
        energy_optimal=float(e_opt[i]),
        energy_observed=float("nan") if e_obs is None else float(e_obs[i]),
        flags=flags,
    )


def _needed_changes(obs: ObservedSets, i: int) -> int:
    """Limbs that move i itself takes off their holds: those it places on a new hold or releases.

    A limb that was already free before the move (released in an earlier one) is not needed
    off for it: a move made while such a limb is still free is done on fewer contacts than were
    available (the thesis's "two contact points instead of three", fig. 4.53c).
    """
    before, after = obs.holds[i], obs.holds[i + 1]
    moved = [j for j in range(4) if before[j] != after[j] and not (before[j] is None and after[j] is None)]
    placed_from_air = [j for j in moved if before[j] is None]
    return max(1, len(moved) - len(placed_from_air) + (1 if placed_from_air else 0))


def _flags(extra, dwell, supports, available, latency_s, hesitation_s) -> tuple[str, ...]:
    flags = []
    if dwell >= latency_s:
        flags.append("latency")
    if extra - dwell >= hesitation_s:
        flags.append("hesitation?")
    if supports < available:
        flags.append(f"{supports} contacts of {available}")
    return tuple(flags)


def totals(rows: list[MoveRow]) -> dict[str, float]:
    """Optimal, observed and observed/3 total times (s), and total energies."""
    observed = float(sum(r.observed_s for r in rows))
    return {
        "optimal_s": float(sum(r.optimal_s for r in rows)),
        "observed_s": observed,
        "observed_over_3_s": observed / 3.0,
        "energy_optimal": float(sum(r.energy_optimal for r in rows)),
        "energy_observed": float(sum(r.energy_observed for r in rows)),
    }
