"""Validate the inverse dynamics against measured contact forces; prints one JSON object.

``--opensim-dir``: OpenSim Gait2354 walking, each foot's force against its plate over OpenSim's IK
window 0.4-1.6 s (mean / RMS over all frames and both feet of the norm of the 3D error, % body
weight; ``floor_mean_pct_bw`` = the same statistic for the total force against m (a_CoM - g) of our
kinematics). ``--parkour-dir``: every ``*.npz`` of a LAAS Parkour folder, the dataset's metric (mean
norm of the linear-force error per contact [lf, rf, lh, rh] over captured frames, first frames - 3).
The method of each is documented in ``pipeline/dynamics/validation`` (``_walk.py``, ``_parkour.py``).

    .venv/bin/python scripts/validate_dynamics.py --parkour-dir ../shared/data/parkour-dev --out v.json
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from pipeline.dynamics.validation import opensim_walk, parkour_folder

DEFAULT_OPENSIM = Path("../shared/data/opensim-gait2354")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--opensim-dir", type=Path, default=None, help=f"default {DEFAULT_OPENSIM} when present")
    parser.add_argument("--parkour-dir", type=Path, default=None)
    parser.add_argument("--walk-contacts", choices=("kinematics", "plates"), default="kinematics")
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    opensim = args.opensim_dir or (DEFAULT_OPENSIM if DEFAULT_OPENSIM.is_dir() else None)
    report = {}
    if opensim is not None:
        report["opensim_walk"] = opensim_walk(opensim, contact_source=args.walk_contacts)
    if args.parkour_dir is not None:
        report["parkour"] = parkour_folder(args.parkour_dir)
    text = json.dumps(report, indent=1)
    print(text)
    if args.out:
        args.out.write_text(text + "\n")


if __name__ == "__main__":
    main()
