"""Hold positions from the wall image: free frames, rectified patches, the hold blob under a contact."""

from __future__ import annotations

import cv2
import numpy as np
from limb_frames import frame_reader

from pipeline.contacts._hold_image import PATCH_M, PATCH_PPM, blob_offset, free_frames, holds_from_image
from pipeline.synth import WallTexture, look_at_wall, render_view, tilted_plane

SIZE = (640, 360)
HOLD_UV = np.array([0.5, 1.8])


def _texture(holds_uv=(HOLD_UV,), radius_m: float = 0.04) -> WallTexture:
    ppm, (w, h) = 200.0, (3.0, 3.0)
    rng = np.random.default_rng(0)
    image = np.clip(np.array([120, 160, 190]) + rng.normal(0, 6, (round(h * ppm), round(w * ppm), 3)), 0, 255)
    image = image.astype(np.uint8)
    texture = WallTexture(image, ppm)
    for uv in holds_uv:
        x, y = (texture.texture_H_plane @ [uv[0], uv[1], 1.0])[:2]
        cv2.circle(image, (round(x), round(y)), round(radius_m * ppm), (40, 40, 220), -1)
    return texture


def _clip(n: int = 10, covered: tuple[int, ...] = (0, 1, 2, 3, 4, 5)):
    """Frames of a static camera, wall_H_image (n, 3, 3), and landmarks (n, 33, 3): the body over the
    hold (a grey arm drawn on it) in ``covered``, far from it otherwise."""
    cam = look_at_wall(np.array([0.25, 0.9, 4.0]), yaw_deg=3.0, pitch_deg=7.0, f_px=474.0, size=SIZE)
    image_H_wall = cam.image_H_plane(tilted_plane(0.0))  # plane (u, v) -> pixels
    base = render_view(_texture(), cam, supersample=1)
    hold_px = image_H_wall @ [*HOLD_UV, 1.0]
    hold_px = hold_px[:2] / hold_px[2]
    frames, landmarks = [], np.full((n, 33, 3), [20.0, 20.0, 1.0])
    for k in range(n):
        img = base.copy()
        if k in covered:
            cv2.rectangle(img, (int(hold_px[0]) - 6, int(hold_px[1]) - 40), (int(hold_px[0]) + 6, int(hold_px[1]) + 40),
                          (128, 128, 128), -1)  # fmt: skip
            landmarks[k, :, :2] = hold_px
        frames.append((k, k / 25.0, img))
    H = np.linalg.inv(image_H_wall)
    return frames, np.repeat((H / H[2, 2])[None], n, axis=0), landmarks


def _patch(offset_m=(0.02, -0.01), second_m=None) -> np.ndarray:
    n = round(PATCH_M * PATCH_PPM)
    patch = np.full((n, n, 3), (120, 160, 190), np.uint8)
    for off in [offset_m] + ([second_m] if second_m is not None else []):
        centre = (round((n - 1) / 2 + off[0] * PATCH_PPM), round((n - 1) / 2 - off[1] * PATCH_PPM))
        cv2.circle(patch, centre, round(0.035 * PATCH_PPM), (40, 40, 220), -1)
    return patch


def test_blob_offset_finds_the_one_hold_under_the_contact():
    np.testing.assert_allclose(blob_offset(_patch(), on_m=0.03), [0.02, -0.01], atol=0.003)
    assert blob_offset(_patch((0.12, 0.0)), on_m=0.03) is None  # the hold is too far from the contact
    assert blob_offset(_patch((0.045, 0.0), (-0.045, 0.0)), on_m=0.03) is None  # two holds: ambiguous
    n = round(PATCH_M * PATCH_PPM)
    assert blob_offset(np.full((n, n, 3), 150, np.uint8), on_m=0.03) is None


def test_free_frames_leave_out_busy_covered_and_out_of_view_frames():
    _, H, landmarks = _clip()
    busy = np.zeros((10, 2), bool)
    busy[6:8, 0] = True
    holds = np.array([HOLD_UV, [5.0, 1.8]])  # the second one is outside the image
    free = free_frames(H, np.ones(10, bool), landmarks, holds, busy, SIZE)
    assert free.shape == (10, 2)
    assert np.flatnonzero(free[:, 0]).tolist() == [8, 9] and not free[:, 1].any()
    landmarks[9] = np.nan  # no person found: the climber may be anywhere
    assert not free_frames(H, np.ones(10, bool), landmarks, holds, busy, SIZE)[9, 0]


def test_holds_from_image_puts_a_contact_on_its_hold():
    """A contact 2.2 cm off its hold moves onto the hold's centre (seen in the free frames; in the
    covered ones an arm lies over it); a contact with no hold under it keeps its position."""
    frames, H, landmarks = _clip()
    contacts = np.array([HOLD_UV + np.array([0.02, -0.01]), [1.2, 1.2]])
    uv, found = holds_from_image(contacts, np.zeros((10, 2), bool), frame_reader(frames), H, np.ones(10, bool),
                                 landmarks, SIZE, on_m=0.03)  # fmt: skip
    assert found.tolist() == [True, False]
    np.testing.assert_allclose(uv[0], HOLD_UV, atol=0.005)
    np.testing.assert_allclose(uv[1], contacts[1])
