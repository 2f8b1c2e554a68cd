"""The report's warnings box: each condition the upstream artefacts show, what it means for the
numbers, and how to fix it; ranked most serious first.

A warning is raised only when its condition holds (each builder returns None otherwise), so a
clean run shows no box at all.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from pipeline.report._notes import (
    bridged_note,
    climb_notes,
    reach_note,
    slow_optimum_note,
    torque_note,
    unseen_notes,
    unsupported_note,
)

__all__ = [
    "LEVELS",
    "Caution",
    "climber_caution",
    "detection_caution",
    "force_caution",
    "observed_cautions",
    "optimum_cautions",
    "ranked",
    "trimmed_caution",
    "unseen_caution",
    "wall_caution",
]

#: Most serious first: "serious" numbers are wrong in scale or physically impossible; "caution" some
#: numbers are unreliable; "note" something was assumed or left out.
LEVELS = ("serious", "caution", "note")
#: A lower share of frames with the climber's pose detected makes every later stage guess.
MIN_DETECTION_RATE = 0.8
#: A contact force above this many body weights is implausible outside a dynamic moment.
FORCE_LIMIT_BW = 3.0
#: A frame whose centre-of-mass acceleration exceeds this (in g) is dynamic (a jump, a catch).
DYNAMIC_ACCELERATION_G = 1.0
_G = 9.81


@dataclass(frozen=True)
class Caution:
    """One warning: ``level`` (one of ``LEVELS``), a short ``title``, what it ``means`` for the numbers
    and how to ``fix`` it."""

    level: str
    title: str
    means: str
    fix: str

    @property
    def text(self) -> str:
        return f"{self.title}: {self.means} Fix: {self.fix}"

    def to_json(self) -> dict:
        return asdict(self)


def ranked(cautions: list[Caution | None]) -> tuple[Caution, ...]:
    """The cautions that apply, most serious level first (the given order within a level)."""
    present = [c for c in cautions if c is not None]
    return tuple(sorted(present, key=lambda c: LEVELS.index(c.level)))


def wall_caution(approximate: bool, kind: str = "fronto_parallel") -> Caution | None:
    """The wall is the fronto-parallel fallback (no references), or an SfM wall (``kind`` ``"sfm"``)
    of unknown scale."""
    if not approximate:
        return None
    if kind == "sfm":
        return Caution(
            "serious",
            "Approximate wall (scale unknown)",
            "The wall was reconstructed by structure from motion without a known distance, so its unit is "
            "arbitrary: positions, distances, speeds and forces are off by one unknown factor; the timing of "
            "moves is not affected.",
            "Give wall.sfm.known_distance (two points of the wall and the distance between them).",
        )
    return Caution(
        "serious",
        "Approximate wall",
        "No wall references were given, so the wall is taken as the image plane scaled by the climber's "
        "height (perspective ignored). Hold positions, distances, speeds and forces carry this scale error "
        "(typically tens of percent); the timing of moves is not affected.",
        "Run again with --wall wall.yaml giving reference points with measured wall coordinates or ArUco "
        "markers (configs/wall.example.yaml).",
    )


def detection_caution(detected: np.ndarray, *, min_rate: float = MIN_DETECTION_RATE) -> Caution | None:
    """``detected`` (N,) bool: frames where the pose model found the climber (pose2d)."""
    rate = float(np.mean(detected)) if len(detected) else 0.0
    if rate >= min_rate:
        return None
    return Caution(
        "serious",
        "Low pose detection rate",
        f"The climber's pose was detected in only {100 * rate:.0f} % of the frames. Contacts, the fitted body "
        "and its forces in the other frames are interpolated, and moves made there may be missed entirely.",
        "Film the climber whole and large in the frame, in good light, with a steady camera; with several "
        "people in view give --climber-box around the climber.",
    )


def force_caution(
    t: np.ndarray,
    forces: np.ndarray,
    com: np.ndarray,
    mass_kg: float,
    *,
    limit_bw: float = FORCE_LIMIT_BW,
    dynamic_g: float = DYNAMIC_ACCELERATION_G,
) -> Caution | None:
    """Contact forces (N, 4, 3) N above ``limit_bw`` body weights in frames that are not dynamic: the
    centre of mass ``com`` (N, 3) m at ``t`` (N,) s accelerates by less than ``dynamic_g``."""
    if len(t) < 3:
        return None
    peak_bw = np.linalg.norm(np.nan_to_num(forces), axis=2).max(axis=1) / (mass_kg * _G)
    acceleration_g = np.linalg.norm(np.gradient(np.gradient(com, t, axis=0), t, axis=0), axis=1) / _G
    bad = (peak_bw > limit_bw) & (acceleration_g < dynamic_g)
    if not bad.any():
        return None
    worst = int(np.argmax(np.where(bad, peak_bw, 0.0)))
    return Caution(
        "serious",
        "Implausible contact forces",
        f"In {bad.sum()} frames ({100 * bad.mean():.0f} %) a single hand or foot carries more than "
        f"{limit_bw:g} body weights while the body is not moving dynamically (centre of mass accelerating by "
        f"less than {dynamic_g:g} g); the largest is {peak_bw[worst]:.1f} body weights at {t[worst]:.2f} s. "
        "No climber pushes that hard holding still: those forces, their torques and the observed effort "
        "(∫‖τ‖² dt) are artefacts of missed contacts or a misfitted pose, not measurements.",
        "Check the overlay video around that time for a missed contact or a wrong hold; a measured wall "
        "(--wall) and the climber's real mass and height (--climber) make the fit better.",
    )


def observed_cautions(unsupported: np.ndarray, fitted: np.ndarray, over_limit: np.ndarray) -> list[Caution | None]:
    """Unsupported frames, torques beyond a climber's strength and bridged frames of the observed
    dynamics (each (N,) bool, see :mod:`pipeline.report._notes`)."""
    fix_contacts = (
        "Look at the overlay video where contacts are missing; a measured wall (--wall) and the "
        "climber's height (--climber) make contact detection more reliable."
    )
    notes = (unsupported_note(unsupported), torque_note(over_limit), bridged_note(fitted))
    titles = (
        ("serious", "Unsupported frames in the observed dynamics", fix_contacts),
        ("caution", "Joint torques beyond a climber's strength", fix_contacts),
        (
            "caution",
            "Observed motion bridged over unseen frames",
            "Film so that the whole body stays in view (arms and legs not hidden behind the body or the wall).",
        ),
    )
    return [
        None if n is None else Caution(level, title, n, fix)
        for n, (level, title, fix) in zip(notes, titles, strict=True)
    ]


def optimum_cautions(max_contact_distance_m: float, optimal_s: float, observed_s: float) -> list[Caution | None]:
    """Holds out of the body model's reach, and an optimum slower than the climb."""
    reach, slow = reach_note(max_contact_distance_m), slow_optimum_note(optimal_s, observed_s)
    return [
        None
        if reach is None
        else Caution(
            "caution",
            "Holds out of reach of the body model",
            reach,
            "Check the wall scale (--wall) and the climber's height (--climber).",
        ),
        None
        if slow is None
        else Caution(
            "caution",
            "Optimal timing slower than observed",
            slow,
            "Check the contact sets in the overlay video, the wall scale (--wall) and the climber (--climber).",
        ),
    ]


def unseen_caution(t: np.ndarray, seen: np.ndarray) -> Caution | None:
    """Spans of the clip without the climber in view (``contacts.climber_frames``)."""
    notes = unseen_notes(t, seen)
    if not notes:
        return None
    return Caution(
        "caution",
        "Climber out of view",
        notes[0],
        "Keep the climber in the frame for the whole climb (zoom out or pan).",
    )


def climber_caution(defaulted: bool, mass_kg: float, height_m: float) -> Caution | None:
    """The climber's mass and height were not given (``climber.yaml``)."""
    if not defaulted:
        return None
    return Caution(
        "caution",
        "Default climber",
        f"No climber was given, so the climber is assumed to weigh {mass_kg:g} kg and be {height_m:g} m tall. "
        "Forces, torques and effort scale with the mass; the body's size (and, with an approximate wall, the "
        "wall's scale) comes from the height.",
        "Run again with --climber climber.yaml stating mass_kg and height_m.",
    )


def trimmed_caution(climb: dict | None, route_sets: int) -> Caution | None:
    """Contact sets seen in the video (``climb.json``) that are not moves of the report."""
    notes = climb_notes(climb)
    if not notes:
        return None
    return Caution(
        "note",
        f"{route_sets} of {climb['n_sets']} contact sets analysed",
        f"{notes[0]} Those sets (contacts/contact_sets.csv lists them all) are in no move, total or plot.",
        "If the climb proper was cut wrongly, change keyposes.climb in the run config.",
    )
