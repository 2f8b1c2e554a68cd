"""The hand labels as a ``contacts`` artefact: an oracle for the body-fit benchmarks, never a pipeline input.

``labelled_contacts`` writes a copy of the contacts stage's artefact whose contacts are those of the
hand labels (``fixtures/labels/<clip>_intervals.csv``, made by eye, ``fixtures/labels/README.md``):

- ``intervals.csv`` (the dynamics' availabilities, and the physics re-fit's): every labelled touch, a
  named hold, ``floor`` or ``unknown`` (as ``bench_body_fit_support.py``'s "with the labels as
  contacts"), frames ``first..last`` at the video's times; ``kind`` as the contacts stage sets it
  (``hand``, ``foot``, or ``hook`` for a foot on a hold at or above the mid-hip, ``_hooks.py``);
- ``contacts.npz``'s ``hold_per_frame`` and ``holds`` (the body fit's pins): a limb is pinned only
  where its label names a hold whose position is known: on the MoonBoard the wall's grid hole
  (``wall.holds``), on gym and cypher the hold's pixel position in ``<clip>_holds.csv`` mapped onto
  the wall at its frame; both ``hold_protrusion_m`` out of the wall, as the contacts stage places
  its holds. ``floor``, ``unknown`` and the MoonBoard's ``kicker`` are touches without a pin. Other
  pins, to tell how much the pins alone matter: ``labelled_contacts``' ``holds_from``.

It measures how far the body fit and the observed dynamics get with the right contacts (issue #16
against the contacts' issue #15); it uses the labels, so its numbers are not the pipeline's.
``bench_body_fit.py --contacts labels`` and ``bench_body_fit_support.py --contacts labels`` use it; run
alone it writes one clip's labelled artefact, to look at:

    .venv/bin/python scripts/bench_body_fit_labels.py gym_bouldering --out DIR [--work DIR] [--holds-from stage]
"""

from __future__ import annotations

import argparse
import csv
import shutil
import sys
import tempfile
from pathlib import Path

import numpy as np

from pipeline.cache import Artefact
from pipeline.contacts import ContactsConfig
from pipeline.contacts._hooks import contact_kinds, hips_px
from pipeline.contacts._intervals import Interval
from pipeline.contacts._labels import LIMBS, UNSCORED_HOLDS, read_interval_rows
from pipeline.contacts._stage import map_limbs
from pipeline.pose2d import load_pose2d
from pipeline.wall import load_wall

ROOT = Path(__file__).resolve().parents[1]
LABELS = ROOT / "fixtures" / "labels"

__all__ = ["LABELS", "has_labels", "labelled_contacts"]


def has_labels(name: str) -> bool:
    """Whether the clip ``name`` has hand-labelled contact intervals."""
    return (LABELS / f"{name}_intervals.csv").is_file()


def label_rows(name: str, n_frames: int) -> list[dict]:
    """The labelled touches of clip ``name``: ``limb`` (index), ``hold`` (str), ``first``, ``last`` (frames)."""
    return read_interval_rows(LABELS / f"{name}_intervals.csv", n_frames)


def hold_positions(name: str, wall, pose, config: ContactsConfig) -> dict[str, np.ndarray]:
    """The labelled holds' grip points (3,) m in W, by label id: the wall's named holds, and the
    pixel positions of ``<clip>_holds.csv`` mapped onto the wall at their frame (NaN ones left out)."""
    out = {n: np.asarray(p, float) + config.hold_protrusion_m * wall.normal for n, p in wall.holds.items()}
    table = LABELS / f"{name}_holds.csv"
    if not table.is_file():
        return out
    with open(table, newline="") as f:
        labelled = [(r["id"], int(r["frame"]), float(r["x_px"]), float(r["y_px"])) for r in csv.DictReader(f)]
    px = np.full((len(pose.t), len(labelled), 2), np.nan)
    for j, (_, frame, x, y) in enumerate(labelled):
        px[frame, j] = (x, y)
    xyz = map_limbs(wall, px, image_size=(pose.width, pose.height), protrusion_m=config.hold_protrusion_m,
                    prior_hfov_deg=config.camera_hfov_deg)  # fmt: skip
    for j, (hold, frame, _, _) in enumerate(labelled):
        if np.isfinite(xyz[frame, j]).all():
            out[hold] = xyz[frame, j]
    return out


def limb_positions(rows: list[dict], limb_xyz: np.ndarray) -> dict[str, np.ndarray]:
    """Each labelled hold's position where the limbs were on it: the per-axis median of the contacts
    stage's mapped limb points (``limb_xyz`` (N, 4, 3), m) over every labelled frame on that hold."""
    points: dict[str, list[np.ndarray]] = {}
    for r in rows:
        p = limb_xyz[r["first"] : r["last"] + 1, r["limb"]]
        points.setdefault(r["hold"], []).append(p[np.isfinite(p).all(axis=1)])
    return {h: np.median(np.concatenate(p), axis=0) for h, p in points.items() if sum(map(len, p)) >= 3}


def labelled_contacts(name: str, arts: dict[str, Artefact], out: Path, config: ContactsConfig,
                      holds_from: str = "labels") -> Artefact:  # fmt: skip
    """A contacts artefact in ``out`` with clip ``name``'s hand labels as its contacts (module docstring);
    ``holds_from`` "limbs": each labelled hold where the limbs were on it (:func:`limb_positions`, as
    the contacts stage places a hold it does not see), instead of the labels' hold positions;
    "stage": the contacts stage's pins kept (only the availabilities from the labels); "labels+stage":
    the labels' pins, and the contacts stage's where the labels have a touch without a known hold
    (``unknown``, ``floor``, the kicker).

    Raises
    ------
    FileNotFoundError
        The clip has no ``fixtures/labels/<name>_intervals.csv``.
    """
    source = arts["contacts"].path
    shutil.copytree(source, out, dirs_exist_ok=True)
    pose, wall = load_pose2d(arts["pose2d"]), load_wall(arts["wall"])
    t, n = pose.t, len(pose.t)
    rows = label_rows(name, n)
    with np.load(source / "contacts.npz", allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    if holds_from == "limbs":
        positions = limb_positions(rows, arrays["limb_xyz"])
    else:
        positions = hold_positions(name, wall, pose, config)
    names = sorted({r["hold"] for r in rows if r["hold"] in positions and r["hold"] not in UNSCORED_HOLDS})
    holds = np.array([positions[h] for h in names]).reshape(-1, 3)
    hold_per_frame = np.full((n, 4), -1, int)
    intervals, interval_holds = [], []
    for r in rows:
        h = names.index(r["hold"]) if r["hold"] in names else -1
        hold_per_frame[r["first"] : r["last"] + 1, r["limb"]] = h
        position = holds[h] if h >= 0 else np.full(3, np.nan)
        intervals.append(Interval(r["limb"], r["first"], r["last"], float(t[r["first"]]), float(t[r["last"]]),
                                  position))  # fmt: skip
        interval_holds.append(h)
    hips = map_limbs(wall, hips_px(pose.landmarks_raw), image_size=(pose.width, pose.height),
                     protrusion_m=config.hold_protrusion_m, prior_hfov_deg=config.camera_hfov_deg)[:, 0, 1]  # fmt: skip
    # a touch without a known hold (floor, unknown, kicker) is a hand or a standing foot, never a hook
    known = [(iv, h) for iv, h in zip(intervals, interval_holds, strict=True) if h >= 0]
    hook_kinds = iter(contact_kinds([iv for iv, _ in known], [h for _, h in known], holds, hips))
    kinds = [next(hook_kinds) if h >= 0 else ("hand" if iv.limb >= 2 else "foot")
             for iv, h in zip(intervals, interval_holds, strict=True)]  # fmt: skip
    with open(out / "intervals.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["limb", "hold", "t_start", "t_end", "first_frame", "last_frame", "kind"])
        for iv, r, kind in zip(intervals, rows, kinds, strict=True):
            w.writerow([LIMBS[iv.limb], r["hold"], f"{iv.t_start:.4f}", f"{iv.t_end:.4f}", iv.first, iv.last, kind])
    if holds_from == "labels+stage":
        stage = arrays["hold_per_frame"]
        touch = np.zeros((n, 4), bool)
        for r in rows:
            touch[r["first"] : r["last"] + 1, r["limb"]] = True
        borrow = touch & (hold_per_frame < 0) & (stage >= 0)
        hold_per_frame[borrow] = len(holds) + stage[borrow]
        holds = np.vstack([holds, arrays["holds"].reshape(-1, 3)])
    if holds_from != "stage":
        np.savez(out / "contacts.npz", **(arrays | {"hold_per_frame": hold_per_frame, "holds": holds}))
    return Artefact("contacts", f"{arts['contacts'].key}-labels", out)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("clip", help="a clip with hand labels: gym_bouldering, cypher or moonboard_bluebird")
    parser.add_argument("--out", type=Path, required=True, help="folder to write the labelled contacts artefact to")
    parser.add_argument("--work", type=Path, default=Path(tempfile.gettempdir()) / "climbtime_bench_body_fit")
    parser.add_argument("--holds-from", choices=("labels", "limbs", "stage", "labels+stage"), default="labels")
    args = parser.parse_args()
    if not has_labels(args.clip):
        parser.error(f"{args.clip}: no {LABELS}/{args.clip}_intervals.csv")
    sys.path.insert(0, str(ROOT / "scripts"))
    from bench_body_fit import clip_config, upstream

    config, clip, _ = clip_config(args.clip)
    arts = upstream(clip, config, args.work / args.clip)
    print(labelled_contacts(args.clip, arts, args.out, config.contacts, args.holds_from).path)


if __name__ == "__main__":
    main()
