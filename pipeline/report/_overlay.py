"""The overlay video: the clip with skeleton (the pose model's landmarks, and the fitted body seen
through the clip's camera), holds, contact-force arrows and the current move, and beside it the
optimal-timing replay of the same moves (the body model seen from behind)."""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction
from pathlib import Path

import av
import cv2
import numpy as np

from pipeline.progress import track
from pipeline.video import VideoInfo, iter_frames, prefetch

__all__ = ["ClipLayers", "ReplayLayer", "write_overlay"]

#: Overlay frames decoded and drawn ahead of the encoder.
PANELS_AHEAD = 4
#: x264 speed preset of the overlay: "superfast" encodes the gym clip's report in 2.6 s instead of
#: 3.2-3.4 s ("veryfast") and cypher's (1080x1440) in 4.6 s instead of 5.6 s, for a file twice as
#: large at the same quality setting (crf 26: 2.6 MB instead of 1.2, 3.5 MB instead of 1.7).
X264_PRESET = "superfast"
_LIMB_BGR = ((40, 39, 214), (180, 119, 31), (14, 127, 255), (44, 160, 44))  # RF, LF, RH, LH
# BlazePose landmark pairs drawn as the skeleton.
_BONES = (
    (11, 12),
    (11, 13),
    (13, 15),
    (12, 14),
    (14, 16),
    (11, 23),
    (12, 24),
    (23, 24),
    (23, 25),
    (25, 27),
    (27, 31),
    (24, 26),
    (26, 28),
    (28, 32),
)


@dataclass(frozen=True)
class ClipLayers:
    """What is drawn on the clip, per frame: ``landmarks`` (N, 33, 3) px + confidence or None,
    ``holds_px`` (N, H, 2) (NaN where unmapped), ``contact_px`` (N, 4, 2), ``force_tip_px``
    (N, 4, 2) arrow ends (NaN: no force), ``labels`` (N,) current move text; ``body_px`` (N, J, 2)
    the fitted body's joints projected into each frame (NaN: not fitted) and ``body_bones`` index
    pairs into them, or None."""

    landmarks: np.ndarray | None
    holds_px: np.ndarray
    contact_px: np.ndarray
    force_tip_px: np.ndarray
    labels: tuple[str, ...]
    body_px: np.ndarray | None = None
    body_bones: tuple[tuple[int, int], ...] = ()


@dataclass(frozen=True)
class ReplayLayer:
    """The optimal motion: ``t`` (M,) s from its start, ``joints`` (M, J, 3) and ``contacts``
    (M, 4, 3) wall-frame metres, ``bones`` index pairs into ``joints``, ``holds`` (H, 3) m,
    ``t_offset`` the video time at which the replay starts."""

    t: np.ndarray
    joints: np.ndarray
    contacts: np.ndarray
    bones: tuple[tuple[int, int], ...]
    holds: np.ndarray
    t_offset: float


def write_overlay(path: Path, info: VideoInfo, clip: ClipLayers, replay: ReplayLayer | None, *, max_width: int) -> Path:
    """Encode the side-by-side overlay as H.264 MP4 at the clip's nominal rate."""
    scale = min(1.0, max_width / info.width)
    size = (_even(info.width * scale), _even(info.height * scale))
    width = size[0] * (2 if replay is not None else 1)
    with av.open(str(path), "w") as container:
        stream = container.add_stream("libx264", rate=Fraction(round(info.fps_nominal or 25)))
        stream.width, stream.height, stream.pix_fmt = width, size[1], "yuv420p"
        stream.options = {"crf": "26", "preset": X264_PRESET, "threads": "1", "movflags": "+faststart"}
        panels = (_panel(image, clip, replay, index, t, size) for index, t, image in iter_frames(info))
        # decoding and drawing run ahead in a producer thread while the encoder works (both release the GIL)
        for panel in track(prefetch(panels, PANELS_AHEAD), total=info.frames, description="overlay video"):
            container.mux(stream.encode(av.VideoFrame.from_ndarray(panel, format="bgr24")))
        container.mux(stream.encode())
    return path


def _panel(image: np.ndarray, clip: ClipLayers, replay: ReplayLayer | None, index: int, t: float,
           size: tuple[int, int]) -> np.ndarray:  # fmt: skip
    """One frame of the overlay: the clip with its layers, and the optimal replay beside it."""
    left = cv2.resize(_draw_clip(image, clip, index), size, interpolation=cv2.INTER_AREA)
    return left if replay is None else np.hstack([left, _draw_replay(replay, t, size)])


def _draw_clip(image: np.ndarray, clip: ClipLayers, k: int) -> np.ndarray:
    out = image.copy()
    thick = max(1, round(image.shape[1] / 300))
    for p in clip.holds_px[k]:
        if np.all(np.isfinite(p)):
            cv2.circle(out, _pt(p), 4 * thick, (255, 255, 255), thick, cv2.LINE_AA)
    if clip.landmarks is not None:
        _draw_skeleton(out, clip.landmarks[k], thick)
    if clip.body_px is not None:
        for a, b in clip.body_bones:
            pa, pb = clip.body_px[k, a], clip.body_px[k, b]
            if np.all(np.isfinite(pa)) and np.all(np.isfinite(pb)):
                cv2.line(out, _pt(pa), _pt(pb), (255, 0, 255), thick, cv2.LINE_AA)
    for j in range(4):
        base, tip = clip.contact_px[k, j], clip.force_tip_px[k, j]
        if np.all(np.isfinite(base)) and np.all(np.isfinite(tip)):
            cv2.arrowedLine(out, _pt(base), _pt(tip), _LIMB_BGR[j], 2 * thick, cv2.LINE_AA, tipLength=0.25)
    label = clip.labels[k].replace("→", "->")  # OpenCV fonts are ASCII only
    cv2.putText(out, label, (10, 30 * thick), cv2.FONT_HERSHEY_SIMPLEX, 0.7 * thick, (0, 0, 0), 3 * thick)
    cv2.putText(out, label, (10, 30 * thick), cv2.FONT_HERSHEY_SIMPLEX, 0.7 * thick, (255, 255, 255), thick)
    return out


def _draw_skeleton(out: np.ndarray, lm: np.ndarray, thick: int) -> None:
    for a, b in _BONES:
        if lm[a, 2] > 0.5 and lm[b, 2] > 0.5:
            cv2.line(out, _pt(lm[a, :2]), _pt(lm[b, :2]), (0, 255, 255), thick, cv2.LINE_AA)


def _draw_replay(replay: ReplayLayer, t_video: float, size: tuple[int, int]) -> np.ndarray:
    canvas = np.full((size[1], size[0], 3), 235, np.uint8)
    k = int(np.clip(np.searchsorted(replay.t, t_video - replay.t_offset), 0, len(replay.t) - 1))
    to_px = _wall_to_canvas(replay, size)
    for h in replay.holds:
        cv2.circle(canvas, to_px(h), 5, (90, 90, 90), -1, cv2.LINE_AA)
    joints = replay.joints[k]
    for a, b in replay.bones:
        cv2.line(canvas, to_px(joints[a]), to_px(joints[b]), (60, 60, 160), 4, cv2.LINE_AA)
    for j in range(4):
        cv2.circle(canvas, to_px(replay.contacts[k, j]), 6, _LIMB_BGR[j], -1, cv2.LINE_AA)
    cv2.putText(canvas, f"optimal  t = {replay.t[k]:.2f} s", (10, 25), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (0, 0, 0), 1)
    return canvas


def _wall_to_canvas(replay: ReplayLayer, size: tuple[int, int]):
    pts = np.concatenate([replay.holds.reshape(-1, 3), replay.joints.reshape(-1, 3)])
    lo, hi = pts[:, :2].min(axis=0) - 0.3, pts[:, :2].max(axis=0) + 0.3
    s = min(size[0] / (hi[0] - lo[0]), size[1] / (hi[1] - lo[1]))
    return lambda p: (round((p[0] - lo[0]) * s), round(size[1] - (p[1] - lo[1]) * s))


def _pt(p: np.ndarray) -> tuple[int, int]:
    return round(float(p[0])), round(float(p[1]))


def _even(x: float) -> int:
    return max(2, int(x) // 2 * 2)
