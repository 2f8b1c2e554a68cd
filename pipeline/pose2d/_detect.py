"""BlazePose person detector post-processing: SSD anchors, box/keypoint decoding, weighted NMS.

The constants are those of MediaPipe's ``pose_detection_cpu`` graph (SsdAnchorsCalculator and
TensorsToDetectionsCalculator options) for the 224x224 ``pose_detection`` model.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["DETECTOR_SIDE", "Detection", "decode_detections", "ssd_anchors", "weighted_nms"]

DETECTOR_SIDE = 224
_STRIDES = (8, 16, 32, 32, 32)
_SCORE_CLIP = 100.0


@dataclass(frozen=True)
class Detection:
    """One person candidate, in the coordinates it was decoded in (tensor-normalised or pixels).

    Attributes
    ----------
    score : float
        Detector confidence in [0, 1].
    box : np.ndarray
        (4,) face box [x0, y0, x1, y1] (the detector boxes the face).
    keypoints : np.ndarray
        (4, 2) [x, y]: 0 mid-hip centre, 1 full-body size/rotation point, 2 mid-shoulder centre,
        3 upper-body size/rotation point.
    """

    score: float
    box: np.ndarray
    keypoints: np.ndarray


def ssd_anchors(side: int = DETECTOR_SIDE, strides: tuple[int, ...] = _STRIDES) -> np.ndarray:
    """Anchor centres (A, 2) [x, y], normalised to [0, 1], in the model's output order.

    Layers sharing a stride form one feature map; each layer puts 2 anchors per cell (aspect
    ratio 1 and the interpolated scale), all of fixed size 1, so only centres matter.
    2254 anchors for 224 px: 28x28x2 + 14x14x2 + 7x7x6.
    """
    out, i = [], 0
    while i < len(strides):
        j = i
        while j < len(strides) and strides[j] == strides[i]:
            j += 1
        n = int(np.ceil(side / strides[i]))
        g = (np.arange(n) + 0.5) / n
        yy, xx = np.meshgrid(g, g, indexing="ij")
        cells = np.stack([xx.ravel(), yy.ravel()], axis=1)
        out.append(np.repeat(cells, 2 * (j - i), axis=0))
        i = j
    return np.concatenate(out)


def decode_detections(
    raw_boxes: np.ndarray, raw_scores: np.ndarray, anchors: np.ndarray, *, min_score: float, side: int = DETECTOR_SIDE
) -> list[Detection]:
    """Decode the detector outputs into candidates (normalised tensor coordinates, corner units / side).

    Parameters
    ----------
    raw_boxes : (A, 12) [dx, dy, w, h, then 4 keypoints' dx, dy], in tensor pixels.
    raw_scores : (A,) or (A, 1) logits.
    anchors : (A, 2) from :func:`ssd_anchors`.
    min_score : keep candidates whose sigmoid score is at least this.
    """
    if raw_boxes.size != 12 * len(anchors) or raw_scores.size != len(anchors):
        raise ValueError(
            f"detector outputs must be ({len(anchors)}, 12) boxes and ({len(anchors)},) scores for "
            f"{len(anchors)} anchors, got {raw_boxes.shape} and {raw_scores.shape}"
        )
    raw_boxes = raw_boxes.reshape(len(anchors), 12)
    logits = np.clip(raw_scores.reshape(-1).astype(np.float64), -_SCORE_CLIP, _SCORE_CLIP)
    scores = 1.0 / (1.0 + np.exp(-logits))
    keep = np.flatnonzero(scores >= min_score)
    rel = raw_boxes[keep] / side
    centre = rel[:, 0:2] + anchors[keep]
    half = rel[:, 2:4] / 2
    boxes = np.concatenate([centre - half, centre + half], axis=1)
    kps = rel[:, 4:12].reshape(-1, 4, 2) + anchors[keep][:, None, :]
    return [Detection(float(scores[k]), boxes[n], kps[n]) for n, k in enumerate(keep)]


def _iou(box: np.ndarray, boxes: np.ndarray) -> np.ndarray:
    lo, hi = np.maximum(box[:2], boxes[:, :2]), np.minimum(box[2:], boxes[:, 2:])
    inter = np.prod(np.clip(hi - lo, 0, None), axis=1)
    area = lambda b: np.prod(np.clip(b[..., 2:] - b[..., :2], 0, None), axis=-1)  # noqa: E731
    union = area(box) + area(boxes) - inter
    return np.where(union > 0, inter / np.maximum(union, 1e-12), 0.0)


def weighted_nms(detections: list[Detection], *, iou: float) -> list[Detection]:
    """MediaPipe's weighted non-maximum suppression, best first.

    The best remaining candidate absorbs every candidate overlapping it by more than ``iou``;
    its box and keypoints become their score-weighted mean, its score stays the best one.
    """
    order = sorted(detections, key=lambda d: -d.score)
    out = []
    while order:
        boxes = np.array([d.box for d in order])
        merge = _iou(order[0].box, boxes) > iou
        merge[0] = True
        group = [d for d, m in zip(order, merge, strict=True) if m]
        w = np.array([d.score for d in group])[:, None]
        box = (w * np.array([d.box for d in group])).sum(0) / w.sum()
        kps = (w[:, :, None] * np.array([d.keypoints for d in group])).sum(0) / w.sum()
        out.append(Detection(order[0].score, box, kps))
        order = [d for d, m in zip(order, merge, strict=True) if not m]
    return out
