"""Footholds never free of the climber, found from the part the foot leaves visible (``_hold_under_limb``)."""

from __future__ import annotations

import cv2
import numpy as np
from limb_frames import frame_reader

from pipeline.contacts._blobs import PATCH_PPM
from pipeline.contacts._hold_image import PATCH_M, blob_offset, holds_from_image
from pipeline.contacts._hold_under_limb import bone_in_patch, partly_seen_offset

N_PX = round(PATCH_M * PATCH_PPM)
WALL, HOLD, SHANK, SHOE = (150, 190, 210), (170, 170, 20), (90, 40, 30), (20, 20, 20)
HOLD_OFFSET = np.array([0.01, -0.02])  # m from the patch centre (the pose point) to the hold's centre


def _px(offset_m: np.ndarray) -> np.ndarray:
    return np.array([(N_PX - 1) / 2 + offset_m[0] * PATCH_PPM, (N_PX - 1) / 2 - offset_m[1] * PATCH_PPM])


def _patch(hold: tuple[int, int, int] = HOLD) -> tuple[np.ndarray, np.ndarray]:
    """A foot standing on a 4 cm foothold, seen from behind: the shank comes down from the patch's top
    edge to a shoe that covers the hold down to 0.5 cm above its centre. Returns the patch and the
    bone (knee, ankle) px."""
    patch = np.full((N_PX, N_PX, 3), WALL, np.uint8)
    hold_px = _px(HOLD_OFFSET)
    cv2.circle(patch, tuple(int(v) for v in np.round(hold_px)), round(0.02 * PATCH_PPM), hold, -1)
    ankle = hold_px + np.array([0.0, -0.04 * PATCH_PPM])
    knee = np.array([ankle[0] + 3, -20.0])
    cv2.line(patch, tuple(int(v) for v in knee), tuple(int(v) for v in np.round(ankle)), SHANK, round(0.09 * PATCH_PPM))
    cv2.ellipse(patch, tuple(int(v) for v in np.round(hold_px + np.array([0.0, -0.03 * PATCH_PPM]))),
                (round(0.045 * PATCH_PPM), round(0.025 * PATCH_PPM)), 0, 0, 360, SHOE, -1)  # fmt: skip
    return patch, np.array([knee, ankle])


def test_the_part_below_the_shoe_gives_the_hold_within_two_centimetres():
    patch, bone = _patch()
    offset = partly_seen_offset(patch, bone, on_m=0.045)
    assert offset is not None
    assert np.linalg.norm(offset - HOLD_OFFSET) < 0.02, offset
    # the plain blob search sees shank, shoe and hold as one blob, far from the hold
    plain = blob_offset(patch, on_m=0.045)
    assert plain is None or np.linalg.norm(plain - HOLD_OFFSET) > 0.03


def test_a_hold_of_the_shoes_colour_is_not_found():
    patch, bone = _patch(hold=SHOE)
    assert partly_seen_offset(patch, bone, on_m=0.045) is None
    assert partly_seen_offset(patch, np.full((2, 2), np.nan), on_m=0.045) is None  # no bone: no limb colours


def test_bone_in_patch_is_the_median_of_the_frames():
    H = np.repeat(np.eye(3)[None], 3, 0)
    bone = np.array([[[10.0, 0.0], [10.0, 30.0]], [[12.0, 0.0], [12.0, 30.0]], [[np.nan, np.nan], [11.0, 33.0]]])
    np.testing.assert_allclose(bone_in_patch(H, bone), [[11.0, 0.0], [11.0, 30.0]])


def test_holds_from_image_looks_beside_the_foot_when_the_hold_is_never_free():
    """A static camera that sees the wall at ``PATCH_PPM`` pixels per metre: the foot is on the hold
    in every frame (no free frame); the hold is found beside it, for a foot, not for a hand."""
    patch, bone = _patch()
    n, contact = 6, np.array([1.0, 1.0])
    image_H_wall = np.array([[PATCH_PPM, 0, (N_PX - 1) / 2 - contact[0] * PATCH_PPM],
                             [0, -PATCH_PPM, (N_PX - 1) / 2 + contact[1] * PATCH_PPM], [0, 0, 1]])  # fmt: skip
    H = np.repeat(np.linalg.inv(image_H_wall)[None], n, 0)
    frames = [(k, k / 25.0, patch.copy()) for k in range(n)]
    landmarks = np.full((n, 33, 3), 1.0)
    landmarks[:, :, :2] = bone[1]  # the whole body on the foot: never free
    landmarks[:, 26, :2], landmarks[:, 28, :2] = bone[0], bone[1]  # right knee, right ankle
    on, busy = np.ones((n, 1), bool), np.ones((n, 1), bool)
    for limb, found_expected in ((0, True), (2, False)):  # right foot, right hand
        uv, found = holds_from_image(contact[None], busy, frame_reader(frames), H, np.ones(n, bool), landmarks,
                                     (N_PX, N_PX), on_m=0.045, resting=(on, np.array([limb])))  # fmt: skip
        assert found.tolist() == [found_expected]
        if found_expected:
            assert np.linalg.norm(uv[0] - (contact + HOLD_OFFSET)) < 0.02, uv
