"""Plain-language sentences for the report's warnings: what the upstream artefacts say is off.

Each function returns its sentence, or None (an empty tuple for the ``*_notes`` ones) when the
condition is absent. :mod:`pipeline.report._cautions` ranks them and adds how to fix each.
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "bridged_note",
    "climb_notes",
    "observed_physics_notes",
    "plausibility_notes",
    "reach_note",
    "slow_optimum_note",
    "torque_note",
    "unseen_notes",
    "unsupported_note",
]

#: Keypose contact points farther than this from their hold make the optimal timing unreliable, m.
REACH_TOLERANCE_M = 0.05
#: A larger share of unsupported or unfitted frames in the observed motion gets a caution.
OBSERVED_SHARE_TOLERANCE = 0.10


def reach_note(max_contact_distance_m: float) -> str | None:
    """A limb of the planned path stays farther than ``REACH_TOLERANCE_M`` from its hold."""
    if max_contact_distance_m <= REACH_TOLERANCE_M:
        return None
    return (
        f"Some holds are out of the body model's reach in the planned poses (a limb stays up to "
        f"{100 * max_contact_distance_m:.0f} cm from its hold): the optimal timing of those moves is not "
        "reliable."
    )


def slow_optimum_note(optimal_s: float, observed_s: float) -> str | None:
    """The optimum is slower than the climb it should beat."""
    if optimal_s <= observed_s:
        return None
    return (
        f"The optimal timing ({optimal_s:.1f} s) is slower than the observed climb ({observed_s:.1f} s), "
        "the opposite of what least effort predicts for a real ascent: treat the optimum with caution "
        "(contact sets, reach or wall scale are likely off)."
    )


def plausibility_notes(max_contact_distance_m: float, optimal_s: float, observed_s: float) -> tuple[str, ...]:
    """Cautions about the optimal timing (empty when nothing is suspicious).

    Parameters
    ----------
    max_contact_distance_m : float
        Largest distance of a limb from its hold along the planned path (trajectory stage), m.
    optimal_s, observed_s : float
        Total optimal and observed time of the same moves, s.
    """
    notes = (reach_note(max_contact_distance_m), slow_optimum_note(optimal_s, observed_s))
    return tuple(n for n in notes if n is not None)


def unsupported_note(unsupported: np.ndarray) -> str | None:
    """``unsupported`` (N,) bool: frames of the observed dynamics whose motion needs force from a limb
    the contacts have off its hold (dynamics status 2)."""
    if unsupported.sum() <= OBSERVED_SHARE_TOLERANCE * max(len(unsupported), 1):
        return None
    return (
        f"In {100 * unsupported.mean():.0f} % of the climb's frames the fitted motion needs force from a "
        "hand or foot that the contact detection has off its hold (dynamics/frames.csv, status "
        "'unsupported'): contacts were probably missed there, and the observed forces and torques of "
        "those frames are not the climber's."
    )


def torque_note(over_limit: np.ndarray) -> str | None:
    """``over_limit`` (N,) bool: frames where a joint torque exceeds its maximal voluntary torque."""
    if over_limit.sum() <= OBSERVED_SHARE_TOLERANCE * max(len(over_limit), 1):
        return None
    return (
        f"In {100 * over_limit.mean():.0f} % of the climb's frames a joint torque of the observed "
        "dynamics exceeds the maximal voluntary torque of that joint (thesis table 3.1): no climber "
        "produces it, so read those torques as a sign of missed contacts or a misfitted pose, not as "
        "effort."
    )


def bridged_note(fitted: np.ndarray) -> str | None:
    """``fitted`` (N,) bool: frames whose body pose was fitted to the image (bodyfit status 0)."""
    if (~fitted).sum() <= OBSERVED_SHARE_TOLERANCE * max(len(fitted), 1):
        return None
    return (
        f"In {100 * (~fitted).mean():.0f} % of the frames too few body landmarks were seen to fit the "
        "body (bodyfit status 'weak' or no camera): the observed motion there is bridged from the "
        "frames around them, not measured."
    )


def observed_physics_notes(
    unsupported: np.ndarray, fitted: np.ndarray, over_limit: np.ndarray | None = None
) -> tuple[str, ...]:
    """The cautions about the observed forces (:func:`unsupported_note`, :func:`torque_note`,
    :func:`bridged_note`) that apply, in that order."""
    notes = (
        unsupported_note(unsupported),
        None if over_limit is None else torque_note(over_limit),
        bridged_note(fitted),
    )
    return tuple(n for n in notes if n is not None)


def climb_notes(climb: dict | None) -> tuple[str, ...]:
    """Which contact sets seen in the video were left out of the climb proper and why (``climb.json``
    of the keyposes stage; None or nothing left out: no note)."""
    if not climb or not climb["left_out"]:
        return ()
    groups: dict[str, list[int]] = {}
    for item in climb["left_out"]:
        groups.setdefault(item["reason"], []).append(item["set"])
    parts = [f"{_span(sets)} {reason}" for reason, sets in groups.items()]
    return (
        f"The moves are those of the climb proper, contact sets {climb['first']}-{climb['last']} of the "
        f"{climb['n_sets']} seen in the video (keyposes.climb); left out: {'; '.join(parts)}.",
    )


def unseen_notes(t: np.ndarray, seen: np.ndarray, *, min_s: float = 0.3) -> tuple[str, ...]:
    """Where the video did not show the climber (``seen`` (N,) bool per frame at times ``t`` (N,) s,
    ``contacts.climber_frames``): spans of at least ``min_s``, whose contacts are not measured."""
    spans, k, n = [], 0, len(t)
    while k < n:
        if seen[k]:
            k += 1
            continue
        j = k
        while j + 1 < n and not seen[j + 1]:
            j += 1
        if t[j] - t[k] >= min_s:
            spans.append(f"{t[k]:.1f}-{t[j]:.1f} s")
        k = j + 1
    if not spans:
        return ()
    return (
        f"The climber was not seen (no person with a hand or foot in view) at {', '.join(spans)} of the clip: "
        "no contact is measured there, and the moves there come from the contacts on either side.",
    )


def _span(sets: list[int]) -> str:
    return f"set {sets[0]}" if len(sets) == 1 else f"sets {sets[0]}-{sets[-1]}"
