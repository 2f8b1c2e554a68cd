"""The two BlazePose ONNX models shipped in ``models/`` and how one frame goes through each."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import onnxruntime as ort

from pipeline.errors import ArtefactError
from pipeline.pose2d._detect import DETECTOR_SIDE, Detection, decode_detections, ssd_anchors, weighted_nms
from pipeline.pose2d._geometry import Roi, image_from_letterbox, image_from_roi, tensor_to_image, warp_to_tensor

__all__ = [
    "LANDMARK_SIDE",
    "MODEL_DIR",
    "MODEL_FILES",
    "LandmarkResult",
    "PoseModels",
    "detect_people",
    "estimate_landmarks",
    "load_models",
    "model_hashes",
    "refine_from_heatmap",
]

MODEL_DIR = Path(__file__).parent / "models"
MODEL_FILES = {"detector": "pose_detection.onnx", "landmarks": "pose_landmark_full.onnx"}
LANDMARK_SIDE = 256
_N_OUT = 39  # 33 landmarks, 2 auxiliary ROI points (hip centre, size point), 4 unused


@dataclass(frozen=True)
class PoseModels:
    """onnxruntime sessions of the detector and landmark models, plus the detector's anchors."""

    detector: ort.InferenceSession
    landmarks: ort.InferenceSession
    anchors: np.ndarray


@dataclass(frozen=True)
class LandmarkResult:
    """Landmark model output for one ROI, mapped to image pixels.

    Attributes
    ----------
    xy : (33, 2) landmark pixels.
    visibility : (33,) probability that the landmark is in view and not occluded.
    presence : (33,) probability that the landmark is inside the frame.
    aux_xy : (2, 2) hip centre and size/rotation point, for the next frame's ROI.
    score : pose-presence score in [0, 1] for the whole ROI.
    world : (33, 3) the model's 3D landmarks, m, origin between the hips, x right, y down in the
        image's axes (turned back by the ROI's rotation, as MediaPipe does), z away from the camera.
    """

    xy: np.ndarray
    visibility: np.ndarray
    presence: np.ndarray
    aux_xy: np.ndarray
    score: float
    world: np.ndarray


def load_models(threads: int = 2, model_dir: Path = MODEL_DIR) -> PoseModels:
    """Open both models on the CPU with ``threads`` intra-op threads each (no download, ever).

    The intra-op threads do not spin while idle: on shared cores, spinning threads take the
    time the decoder thread needs (measured in ``scripts/bench_video.py``).
    """
    opts = ort.SessionOptions()
    opts.intra_op_num_threads, opts.inter_op_num_threads = threads, 1
    opts.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
    opts.add_session_config_entry("session.intra_op.allow_spinning", "0")
    sessions = {}
    for role, name in MODEL_FILES.items():
        path = model_dir / name
        if not path.is_file():
            raise ArtefactError(
                f"pose model {path} is missing; restore it from git or run scripts/convert_pose_model.sh"
            )
        sessions[role] = ort.InferenceSession(str(path), opts, providers=["CPUExecutionProvider"])
    return PoseModels(sessions["detector"], sessions["landmarks"], ssd_anchors())


def model_hashes(model_dir: Path = MODEL_DIR) -> dict[str, str]:
    """sha256 of each shipped model file, by file name."""
    return {n: hashlib.sha256((model_dir / n).read_bytes()).hexdigest() for n in MODEL_FILES.values()}


def _sigmoid(v: np.ndarray) -> np.ndarray:
    return 0.5 * (1.0 + np.tanh(0.5 * np.asarray(v, np.float64)))


def _rgb_tensor(crop_bgr: np.ndarray, lo: float, hi: float) -> np.ndarray:
    rgb = cv2.cvtColor(crop_bgr, cv2.COLOR_BGR2RGB).astype(np.float32)
    return (rgb * ((hi - lo) / 255.0) + lo)[None]


def detect_people(models: PoseModels, image: np.ndarray, *, min_score: float, nms_iou: float) -> list[Detection]:
    """Person candidates in a BGR image (H, W, 3), best first, box and keypoints in image pixels."""
    h, w = image.shape[:2]
    M = image_from_letterbox(w, h, DETECTOR_SIDE)
    x = _rgb_tensor(warp_to_tensor(image, M, DETECTOR_SIDE), -1.0, 1.0)
    boxes, scores = models.detector.run(["Identity", "Identity_1"], {"input_1": x})
    found = decode_detections(boxes[0], scores[0], models.anchors, min_score=min_score)
    found = weighted_nms(found, iou=nms_iou)
    to_px = lambda p: tensor_to_image(M, p * DETECTOR_SIDE)  # noqa: E731
    return [Detection(d.score, to_px(d.box.reshape(2, 2)).ravel(), to_px(d.keypoints)) for d in found]


def refine_from_heatmap(xy: np.ndarray, heatmap: np.ndarray, *, kernel: int = 7, min_conf: float = 0.5) -> np.ndarray:
    """MediaPipe's RefineLandmarksFromHeatmap: replace each landmark by the heatmap-weighted mean
    cell in the ``kernel`` x ``kernel`` window around it, where that window is confident.

    Parameters
    ----------
    xy : (L, 2) landmarks in tensor corner units (0..LANDMARK_SIDE).
    heatmap : (h, w, L) logits; the weights are their sigmoid.
    min_conf : refine a landmark only if the window's highest weight reaches this.

    Returns (L, 2) refined landmarks, same units. As in MediaPipe, cell (r, c) stands for the
    normalised position (c / w, r / h); on the real clips this agrees with the regressed
    landmarks on average (-0.2 px of 256), so no half-cell offset is added.
    """
    h, w, _ = heatmap.shape
    out, off = np.array(xy, float), (kernel - 1) // 2
    cells = (out / LANDMARK_SIDE * [w, h]).astype(int)
    c, r = cells[:, 0], cells[:, 1]
    inner = (c >= off) & (c < w - off) & (r >= off) & (r < h - off)
    _refine_inner(out, heatmap, np.flatnonzero(inner), cells, off, min_conf)
    for k in np.flatnonzero(~inner & (c >= 0) & (c < w) & (r >= 0) & (r < h)):  # windows cut by the edge
        r0, c0 = max(0, r[k] - off), max(0, c[k] - off)
        win = _sigmoid(heatmap[r0 : r[k] + off + 1, c0 : c[k] + off + 1, k])
        if win.max() >= min_conf:
            cols, rows = np.arange(c0, c0 + win.shape[1]), np.arange(r0, r0 + win.shape[0])
            _set_mean(out, [k], win[None], cols[None], rows[None], w, h)
    return out


def _refine_inner(
    out: np.ndarray, heatmap: np.ndarray, ks: np.ndarray, cells: np.ndarray, off: int, min_conf: float
) -> None:
    """:func:`refine_from_heatmap` for the landmarks ``ks`` whose window lies inside the map, all at once."""
    span = np.arange(-off, off + 1)
    cols, rows = cells[ks, 0][:, None] + span, cells[ks, 1][:, None] + span
    win = _sigmoid(heatmap[rows[:, :, None], cols[:, None, :], ks[:, None, None]])  # (K, kernel, kernel)
    keep = win.reshape(len(ks), win.shape[1] * win.shape[2]).max(axis=1, initial=-np.inf) >= min_conf
    _set_mean(out, ks[keep], win[keep], cols[keep], rows[keep], heatmap.shape[1], heatmap.shape[0])


def _set_mean(out: np.ndarray, ks, win: np.ndarray, cols: np.ndarray, rows: np.ndarray, w: int, h: int) -> None:
    """``out[ks]`` = weighted mean cell of windows ``win`` (K, nr, nc) at ``rows`` (K, nr), ``cols`` (K, nc)."""
    total = win.reshape(len(win), win.shape[1] * win.shape[2]).sum(axis=1)  # same order as win[k].sum()
    col = (win.sum(axis=1) * cols).sum(axis=1) / total
    row = (win.sum(axis=2) * rows).sum(axis=1) / total
    out[ks] = np.column_stack([col / w * LANDMARK_SIDE, row / h * LANDMARK_SIDE])


def estimate_landmarks(models: PoseModels, image: np.ndarray, roi: Roi, *, refine: bool = True) -> LandmarkResult:
    """Run the landmark model on the ROI crop of a BGR image; landmarks come back in image pixels.

    ``refine`` applies :func:`refine_from_heatmap` (as MediaPipe does) before mapping back.
    """
    M = image_from_roi(roi, LANDMARK_SIDE)
    x = _rgb_tensor(warp_to_tensor(image, M, LANDMARK_SIDE, border=cv2.BORDER_REPLICATE), 0.0, 1.0)
    lm, flag, heatmap, world = models.landmarks.run(["Identity", "Identity_1", "Identity_3", "Identity_4"],
                                                    {"input_1": x})  # fmt: skip
    raw = lm.reshape(_N_OUT, 5)
    xy_t = refine_from_heatmap(raw[:, :2], heatmap[0]) if refine else raw[:, :2]
    xy = tensor_to_image(M, xy_t)
    vis, pres = _sigmoid(raw[:33, 3]), _sigmoid(raw[:33, 4])
    world = world.reshape(-1, 3)[:33].astype(float)
    c, s = np.cos(roi.rotation), np.sin(roi.rotation)
    world[:, :2] = world[:, :2] @ np.array([[c, s], [-s, c]])  # x' = c x - s y, y' = s x + c y
    return LandmarkResult(xy[:33], vis, pres, xy[33:35], float(flag.reshape(-1)[0]), world)
