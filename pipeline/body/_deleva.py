"""Segment inertia parameters of de Leva (1996), as data.

Source: P. de Leva, "Adjustments to Zatsiorsky-Seluyanov's segment inertia parameters",
*Journal of Biomechanics* 29(9):1223-1230, 1996, table 4 (adjusted parameters, young adults).

For each segment and sex: mean segment length (mm, between the listed endpoints), mass (% of body
mass), centre-of-mass position (% of the length, measured from the *first* endpoint) and radii of
gyration about the sagittal, transverse and longitudinal axes (% of the length). The reference
statures are 1741 mm (male) and 1735 mm (female).

Endpoints (de Leva's abbreviations): VERT vertex, MIDG mid-gonion, CERV cervicale (C7), XYPH
xiphoid, OMPH omphalion, MIDH mid hip joint centres, SJC/EJC/WJC shoulder/elbow/wrist joint
centres, MET3 3rd metacarpale, HJC/KJC hip/knee joint centres, LMAL lateral malleolus, HEEL, TTIP
tip of the longest toe.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["DELEVA_1996", "STATURE_MM", "DeLevaSegment"]


@dataclass(frozen=True)
class DeLevaSegment:
    """One row of de Leva's table 4 for one sex.

    Attributes
    ----------
    endpoints : tuple[str, str]
        (first, second) landmark; ``com_pct`` is measured from the first.
    length_mm, mass_pct, com_pct : float
        Mean length (mm), mass (% body mass), CoM position (% length from the first endpoint).
    r_sag_pct, r_trans_pct, r_long_pct : float
        Radii of gyration (% length) about the sagittal, transverse and longitudinal axes.
    """

    endpoints: tuple[str, str]
    length_mm: float
    mass_pct: float
    com_pct: float
    r_sag_pct: float
    r_trans_pct: float
    r_long_pct: float


STATURE_MM = {"female": 1735.0, "male": 1741.0}


def _row(ends: str, *values: float) -> DeLevaSegment:
    first, second = ends.split("-")
    return DeLevaSegment((first, second), *values)


DELEVA_1996: dict[str, dict[str, DeLevaSegment]] = {
    "female": {
        "head": _row("VERT-MIDG", 200.2, 6.68, 58.94, 33.0, 35.9, 31.8),
        "upper_trunk": _row("CERV-XYPH", 142.5, 15.45, 20.77, 74.6, 50.2, 71.8),
        "mid_trunk": _row("XYPH-OMPH", 205.3, 14.65, 45.12, 43.3, 35.4, 41.5),
        "lower_trunk": _row("OMPH-MIDH", 181.5, 12.47, 49.20, 43.3, 40.2, 44.4),
        "upper_arm": _row("SJC-EJC", 275.1, 2.55, 57.54, 27.8, 26.0, 14.8),
        "forearm": _row("EJC-WJC", 264.3, 1.38, 45.59, 26.1, 25.7, 9.4),
        "hand": _row("WJC-MET3", 78.0, 0.56, 74.74, 53.1, 45.4, 33.5),
        "thigh": _row("HJC-KJC", 368.5, 14.78, 36.12, 36.9, 36.4, 16.2),
        "shank": _row("KJC-LMAL", 432.3, 4.81, 44.16, 27.1, 26.7, 9.3),
        "foot": _row("HEEL-TTIP", 228.3, 1.29, 40.14, 29.9, 27.9, 13.9),
    },
    "male": {
        "head": _row("VERT-MIDG", 203.3, 6.94, 59.76, 36.2, 37.6, 31.2),
        "upper_trunk": _row("CERV-XYPH", 170.7, 15.96, 29.99, 71.6, 45.4, 65.9),
        "mid_trunk": _row("XYPH-OMPH", 215.5, 16.33, 45.02, 48.2, 38.3, 46.8),
        "lower_trunk": _row("OMPH-MIDH", 145.7, 11.17, 61.15, 61.5, 55.1, 58.7),
        "upper_arm": _row("SJC-EJC", 281.7, 2.71, 57.72, 28.5, 26.9, 15.8),
        "forearm": _row("EJC-WJC", 268.9, 1.62, 45.74, 27.6, 26.5, 12.1),
        "hand": _row("WJC-MET3", 86.2, 0.61, 79.00, 62.8, 51.3, 40.1),
        "thigh": _row("HJC-KJC", 422.2, 14.16, 40.95, 32.9, 32.9, 14.9),
        "shank": _row("KJC-LMAL", 434.0, 4.33, 44.59, 25.5, 24.9, 10.3),
        "foot": _row("HEEL-TTIP", 258.1, 1.37, 44.15, 25.7, 24.5, 12.4),
    },
}
