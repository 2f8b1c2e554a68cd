"""SSD anchors, detector output decoding and weighted non-maximum suppression."""

from __future__ import annotations

import numpy as np
import pytest

from pipeline.pose2d import Detection, decode_detections, ssd_anchors, weighted_nms


def test_anchors_match_blazepose_layout():
    a = ssd_anchors()
    assert a.shape == (2254, 2)
    np.testing.assert_allclose(a[0], a[1])  # two anchors per 28x28 cell
    np.testing.assert_allclose(a[0], [0.5 / 28, 0.5 / 28])
    np.testing.assert_allclose(a[2], [1.5 / 28, 0.5 / 28])  # x runs fastest
    np.testing.assert_allclose(a[1568], [0.5 / 14, 0.5 / 14])  # second map starts after 28*28*2
    last = a[-6:]  # six anchors per 7x7 cell (three layers of stride 32)
    np.testing.assert_allclose(last, np.tile([6.5 / 7, 6.5 / 7], (6, 1)))
    assert np.all((a > 0) & (a < 1))


def _raw(anchors, hits):
    boxes = np.zeros((len(anchors), 12), np.float32)
    scores = np.full((len(anchors), 1), -10.0, np.float32)
    for k, logit, offsets in hits:
        scores[k] = logit
        boxes[k] = offsets
    return boxes, scores


def test_decode_applies_anchor_offsets_and_threshold():
    anchors = ssd_anchors()
    offsets = np.array([22.4, -11.2, 44.8, 67.2, 0, 22.4, 0, -22.4, 11.2, 0, 0, 0], np.float32)
    boxes, scores = _raw(anchors, [(100, 3.0, offsets), (200, -1.0, offsets)])
    (d,) = decode_detections(boxes, scores, anchors, min_score=0.5)
    centre = anchors[100] + [0.1, -0.05]
    half = np.array([0.1, 0.15])
    np.testing.assert_allclose(d.box, np.concatenate([centre - half, centre + half]), atol=1e-6)
    np.testing.assert_allclose(d.keypoints[0], anchors[100] + [0.0, 0.1], atol=1e-6)
    np.testing.assert_allclose(d.keypoints[1], anchors[100] + [0.0, -0.1], atol=1e-6)
    assert d.score == pytest.approx(1 / (1 + np.exp(-3.0)))


def test_decode_rejects_wrong_shapes():
    anchors = ssd_anchors()
    with pytest.raises(ValueError, match="2254 anchors"):
        decode_detections(np.zeros((10, 12)), np.zeros(10), anchors, min_score=0.5)


def _det(score, box):
    box = np.asarray(box, float)
    return Detection(score, box, np.tile(box[:2], (4, 1)))


def test_weighted_nms_merges_overlaps_and_keeps_the_rest():
    a, b = _det(0.9, [0.0, 0.0, 1.0, 1.0]), _det(0.6, [0.1, 0.0, 1.1, 1.0])
    far = _det(0.7, [5.0, 5.0, 6.0, 6.0])
    out = weighted_nms([b, far, a], iou=0.3)
    assert [d.score for d in out] == [0.9, 0.7]
    np.testing.assert_allclose(out[0].box, (0.9 * a.box + 0.6 * b.box) / 1.5)
    np.testing.assert_allclose(out[0].keypoints[0], (0.9 * a.box[:2] + 0.6 * b.box[:2]) / 1.5)
    np.testing.assert_allclose(out[1].box, far.box)


def test_weighted_nms_of_nothing_is_nothing():
    assert weighted_nms([], iou=0.3) == []
