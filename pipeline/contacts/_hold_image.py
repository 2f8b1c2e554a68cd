"""Hold positions from the wall image: the hold a contact is on, seen when the climber is elsewhere.

A limb point from the pose model is a few centimetres off the hold it is on (BlazePose's hand and
foot points on 640 x 360 synthetic clips: 2-5 cm). The hold itself is in the video: in the frames
where no limb is on it and the climber's body does not cover it, the wall around a contact's
position, rectified onto the wall plane (``wall_H_image``), shows the hold as a blob that differs
from the wall around it. The median of up to :data:`MAX_FRAMES` such rectified patches removes
noise and passing limbs; the blob the contact point lies on (within ``on_m``) gives the hold's
centre. A contact whose hold is never free, or whose patch holds no blob, or two blobs within
``on_m`` (an ambiguous spot: printed letters, lights, a dense board), keeps its pose position.

The climber's body is the BlazePose skeleton mapped onto the wall plane (where the body's image
covers the wall), widened by :data:`LIMB_CLEARANCE_M` around limb bones and
:data:`TORSO_CLEARANCE_M` around the torso.
"""

from __future__ import annotations

from collections.abc import Iterable

import cv2
import numpy as np

from pipeline.contacts._blobs import HOLD_SIZE_M, PATCH_PPM, one_blob_offset, wall_colour_mask
from pipeline.contacts._hold_under_limb import FEET, LIMB_BONES, bone_in_patch, partly_seen_offset
from pipeline.video import FrameReader

__all__ = ["MAX_FRAMES", "blob_offset", "free_frames", "holds_from_image", "patch_homographies", "rectified_patches"]

#: Side of the square patch around a contact (m).
PATCH_M = 0.30
#: Rectified patches whose median is the hold's image.
MAX_FRAMES = 25
#: Skeleton bones (BlazePose landmark pairs): limbs, then the torso and head.
_LIMB_BONES = ((11, 13), (13, 15), (12, 14), (14, 16), (15, 19), (16, 20), (23, 25), (25, 27), (24, 26), (26, 28),
               (27, 29), (27, 31), (28, 30), (28, 32))  # fmt: skip
_TORSO_BONES = ((11, 12), (23, 24), (11, 23), (12, 24), (0, 11), (0, 12))
#: Distance (m) from a bone within which the body may cover a hold: a limb's half-width (5-7 cm)
#: plus a hold's (3-5 cm); the torso's half-width is ~17 cm.
LIMB_CLEARANCE_M, TORSO_CLEARANCE_M = 0.12, 0.22
#: Frames before a limb lands on a hold and after it leaves in which it is still over it (s).
BUSY_MARGIN_S = 0.2


def _to_plane(H: np.ndarray, px: np.ndarray) -> np.ndarray:
    """Pixels (N, K, 2) of each frame through its homography (N, 3, 3) -> (N, K, 2)."""
    x = np.einsum("nij,nkj->nki", H, np.concatenate([px, np.ones((*px.shape[:-1], 1))], axis=-1))
    return x[..., :2] / x[..., 2:3]


def _bone_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of points p (N, H, 1, 2) to segments a-b (N, 1, B, 2) -> (N, H, B)."""
    ab = b - a
    s = np.clip(((p - a) * ab).sum(-1) / np.maximum((ab * ab).sum(-1), 1e-12), 0.0, 1.0)
    return np.linalg.norm(a + s[..., None] * ab - p, axis=-1)


def free_frames(wall_H_image: np.ndarray, mapped: np.ndarray, landmarks_px: np.ndarray, holds_uv: np.ndarray,
                busy: np.ndarray, size: tuple[int, int]) -> np.ndarray:  # fmt: skip
    """Frames (N, H) bool in which each hold's patch is in view, no limb is on it and no bone near it.

    ``wall_H_image`` (N, 3, 3), ``mapped`` (N,), ``landmarks_px`` (N, 33, ≥2) BlazePose pixels
    (NaN: no person, then not free), ``holds_uv`` (H, 2) wall-plane m, ``busy`` (N, H) frames a
    limb is on (or near in time to) each hold, ``size`` (width, height) px.
    """
    ok = mapped & np.isfinite(wall_H_image).all(axis=(1, 2))
    H = np.where(ok[:, None, None], wall_H_image, np.eye(3))
    bones = np.array(_LIMB_BONES + _TORSO_BONES)
    uv = _to_plane(H, np.asarray(landmarks_px, float)[..., :2])
    p = np.asarray(holds_uv, float)[None, :, None, :]
    d = _bone_distance(p, uv[:, None, bones[:, 0]], uv[:, None, bones[:, 1]])
    clearance = np.where(np.arange(len(bones)) < len(_LIMB_BONES), LIMB_CLEARANCE_M, TORSO_CLEARANCE_M)
    far = np.all(np.nan_to_num(d, nan=0.0) > clearance, axis=2)
    half = PATCH_M / 2
    corners = holds_uv[:, None, :] + half * np.array([[-1, -1], [1, -1], [-1, 1], [1, 1]])[None]  # (H, 4, 2)
    px = _to_plane(np.linalg.inv(H), np.broadcast_to(corners.reshape(1, -1, 2), (len(H), corners.size // 2, 2)))
    inside = np.all((px >= 0) & (px <= np.array(size) - 1), axis=2).reshape(len(H), len(holds_uv), 4).all(axis=2)
    return ok[:, None] & far & inside & ~busy


def patch_homographies(wall_H_image: np.ndarray, uv: np.ndarray) -> np.ndarray:
    """``image_H_patch`` (N, 3, 3): patch pixels around wall-plane point ``uv`` (2,) -> image pixels per frame."""
    half, c = PATCH_M / 2, 0.5 / PATCH_PPM  # pixel centres: the middle pixel is uv
    plane_H_patch = np.array([[1 / PATCH_PPM, 0, uv[0] - half + c], [0, -1 / PATCH_PPM, uv[1] + half - c], [0, 0, 1]])
    return np.linalg.inv(wall_H_image) @ plane_H_patch


def rectified_patches(frames: Iterable[tuple[int, float, np.ndarray]], wall_H_image: np.ndarray, holds_uv: np.ndarray,
                      chosen: list[np.ndarray]) -> list[np.ndarray | None]:  # fmt: skip
    """Per hold, the median (n, n, 3) uint8 of its rectified patches in frames ``chosen[h]`` (None if none).

    ``frames`` yields ``(index, t, image)`` (``pipeline.video.iter_frames``); one pass, each frame
    warped only for the holds that chose it.
    """
    n = round(PATCH_M * PATCH_PPM)
    wanted: dict[int, list[int]] = {}
    for h, ks in enumerate(chosen):
        for k in ks:
            wanted.setdefault(int(k), []).append(h)
    stacks: list[list[np.ndarray]] = [[] for _ in chosen]
    last = max(wanted, default=-1)
    for k, _, image in frames if last >= 0 else ():
        for h in wanted.get(k, ()):
            M = patch_homographies(wall_H_image[k : k + 1], holds_uv[h])[0]
            stacks[h].append(cv2.warpPerspective(image, M, (n, n), flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP))
        if k >= last:
            break
    return [np.median(np.array(s), axis=0).astype(np.uint8) if s else None for s in stacks]


def blob_offset(patch: np.ndarray, on_m: float) -> np.ndarray | None:
    """Offset (2,) m in wall-plane (u, v) from the patch centre to the centre of the one hold blob
    within ``on_m`` of it, or None (no blob, or more than one).

    Wall = the colour of the patch's border (median, CIELAB); a pixel is hold where its colour
    differs by more than Otsu's threshold (at least :data:`MIN_CONTRAST`); blobs of
    :data:`HOLD_SIZE_M` only.
    """
    _, not_wall = wall_colour_mask(patch)
    return one_blob_offset(not_wall, on_m, HOLD_SIZE_M)


def holds_from_image(holds_uv: np.ndarray, busy: np.ndarray, read_frames: FrameReader,
                     wall_H_image: np.ndarray, mapped: np.ndarray, landmarks_px: np.ndarray, size: tuple[int, int],
                     *, on_m: float, resting: tuple[np.ndarray, np.ndarray] | None = None,
                     ) -> tuple[np.ndarray, np.ndarray]:  # fmt: skip
    """Hold centres (H, 2) wall-plane m from the image where found, else ``holds_uv``; and which were found (H,).

    ``busy`` (N, H): frames a limb is on each hold (widen by :data:`BUSY_MARGIN_S` first);
    ``read_frames(needed)``: the clip's frames ``(index, t, image)`` in order, at least ``needed``
    (``iter_frames(info, only=needed)``); the rest as :func:`free_frames`, :func:`rectified_patches`
    and :func:`blob_offset`. ``resting``: the
    frames (N, H) bool a limb rests on each hold and which limb (H,) (-1: none): a foothold with no
    free frame is looked for beside the foot in them (``_hold_under_limb``).
    """
    free = free_frames(wall_H_image, mapped, landmarks_px, holds_uv, busy, size)
    chosen, beside = [], {}
    for h in range(len(holds_uv)):
        ks = np.flatnonzero(free[:, h])
        if not len(ks) and resting is not None and resting[1][h] in FEET:
            ks = np.flatnonzero(resting[0][:, h] & mapped)
            beside[h] = resting[1][h]
        chosen.append(ks[np.linspace(0, len(ks) - 1, min(MAX_FRAMES, len(ks))).astype(int)] if len(ks) else ks)
    needed = {int(k) for ks in chosen for k in ks}
    patches = rectified_patches(read_frames(needed), wall_H_image, holds_uv, chosen)
    out, found = np.array(holds_uv, float), np.zeros(len(holds_uv), bool)
    for h, patch in enumerate(patches):
        if patch is None:
            continue
        if h in beside:
            patch_H_image = np.linalg.inv(patch_homographies(wall_H_image[chosen[h]], holds_uv[h]))
            bone_px = np.asarray(landmarks_px, float)[chosen[h]][:, LIMB_BONES[beside[h]], :2]
            bone = bone_in_patch(patch_H_image, bone_px)
            offset = partly_seen_offset(patch, bone, on_m)
        else:
            offset = blob_offset(patch, on_m)
        if offset is not None:
            out[h], found[h] = out[h] + offset, True
    return out, found
