"""Holds the climber never leaves free, seen around the limb that rests on them.

A hold the body covers in every frame its limb is not on it has no free frame for
``_hold_image`` (``static_vertical``'s upper footholds lie behind the shanks until the feet step
onto them). While the limb is on it, though, part of it shows beside the limb: a foot covers the
top of a foothold and its lower part shows below the shoe. The median patch of the contact's
frames shows wall, limb and that part. The limb's colours are read off the patch along its last
bone (knee to ankle, elbow to wrist, and on towards the contact point); what differs from both the
wall and the limb, of the size of a partly seen hold, within ``on_m`` of the contact, is the hold.
Its centre is that of the part seen, so it errs towards the side the limb leaves free: on
``static_vertical``'s two such footholds 0.5 and 1.8 cm from the hold's centre, where the pose
points were 4.0 and 5.0 cm off.

Feet only (:data:`FEET`): a hand wraps its hold and covers its middle, so the part seen is a rim
around the hand whose centre says little. Measured by treating every hold of the synthetic clips
as never free (so that all go this way): feet within 0.4-1.8 cm on ``static_vertical`` (pose
points 1.8-5.0) and 9 of 14 within 3 cm on ``pan_tall`` (pose points 5 of 14, the worst 6.4 cm
against 5.0); hands 6 of 14 within 3 cm on ``pan_tall`` (pose points 7 of 14).
"""

from __future__ import annotations

import cv2
import numpy as np

from pipeline.contacts._blobs import HOLD_SIZE_M, MIN_CONTRAST, one_blob_offset, wall_colour_mask

__all__ = ["FEET", "LIMB_BONES", "bone_in_patch", "partly_seen_offset"]

#: The limbs (RF, LF) whose holds are looked for beside them.
FEET = (0, 1)

#: Each limb's last bone, BlazePose landmarks (RF, LF, RH, LH): knee to ankle, elbow to wrist.
LIMB_BONES = ((26, 28), (25, 27), (14, 16), (13, 15))
#: A partly seen hold: from a third of the smallest foothold (3 cm: ``HOLD_SIZE_M``) seen.
PART_SIZE_M = (0.02, HOLD_SIZE_M[1])
#: The limb's colours are read from its bone on to this fraction of the way to the contact point
#: (the rest may lie on the hold).
TOWARDS_CONTACT = 0.6


def bone_in_patch(patch_H_image: np.ndarray, bone_px: np.ndarray) -> np.ndarray:
    """The bone's two ends (2, 2) in patch pixels: the median over the frames of ``bone_px`` (K, 2, 2)
    image pixels through each frame's ``patch_H_image`` (K, 3, 3); NaN if never known."""
    h = np.concatenate([bone_px, np.ones((*bone_px.shape[:2], 1))], axis=-1)
    x = np.einsum("kij,kbj->kbi", patch_H_image, h)
    with np.errstate(invalid="ignore"):
        return np.nanmedian(x[..., :2] / x[..., 2:3], axis=0) if len(x) else np.full((2, 2), np.nan)


def partly_seen_offset(patch: np.ndarray, bone: np.ndarray, on_m: float) -> np.ndarray | None:
    """Offset (2,) m in wall-plane (u, v) from the centre of the median ``patch`` (n, n, 3) of a
    contact's frames to the centre of the part of its hold seen beside the limb, or None (no such
    part or more than one). ``bone`` (2, 2): the limb's last bone, joint then end, in patch pixels."""
    if not np.isfinite(bone).all():
        return None
    lab, not_wall = wall_colour_mask(patch)
    n = patch.shape[0]
    centre = np.full(2, (n - 1) / 2.0)
    end = bone[1] + TOWARDS_CONTACT * (centre - bone[1])
    line = np.zeros((n, n), np.uint8)
    for a, b in ((bone[0], bone[1]), (bone[1], end)):
        cv2.line(line, tuple(int(v) for v in np.round(a)), tuple(int(v) for v in np.round(b)), 1, 3)
    limb = lab[(line > 0) & not_wall]
    if len(limb):
        far_from_limb = np.min(np.linalg.norm(lab[:, :, None] - limb[None, None], axis=3), axis=2) > MIN_CONTRAST
    else:
        far_from_limb = np.ones((n, n), bool)
    return one_blob_offset(not_wall & far_from_limb, on_m, PART_SIZE_M)
