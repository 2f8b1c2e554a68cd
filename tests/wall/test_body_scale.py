"""Image scale from the 2D pose (fronto-parallel fallback without climber_height_px)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from pipeline.body._config import ClimberConfig
from pipeline.cache import Artefact
from pipeline.config import load_pipeline_config
from pipeline.runner import create_run_folder, run_stages
from pipeline.wall import load_wall
from pipeline.wall._body_scale import BLAZEPOSE_SEGMENTS, body_scale, reference_lengths

ROOT = Path(__file__).resolve().parents[2]
SCENE = ROOT / "fixtures" / "scenes" / "static_vertical"
CLIMBER = ClimberConfig(mass_kg=65.0, height_m=1.75, sex="male")
LENGTHS = reference_lengths(CLIMBER)
PX_PER_M = 150.0


def _unit(rng: np.random.Generator, n: int) -> np.ndarray:
    a = rng.uniform(0, 2 * np.pi, n)
    return np.stack([np.cos(a), np.sin(a)], -1)


def _skeleton(n: int, *, foreshortened: float, seed: int = 0, noise_px: float = 0.5) -> np.ndarray:
    """(n, 33, 3) BlazePose landmarks of a body at PX_PER_M; a fraction ``foreshortened`` of each
    segment's frames is shortened by a factor in [0.3, 0.95], the rest in [0.98, 1]."""
    rng = np.random.default_rng(seed)

    def seg(length_m: float) -> np.ndarray:  # (n, 2) pixel vector of one segment
        f = np.where(rng.random(n) < foreshortened, rng.uniform(0.3, 0.95, n), rng.uniform(0.98, 1.0, n))
        return _unit(rng, n) * (f * length_m * PX_PER_M)[:, None]

    lm = np.zeros((n, 33, 3))
    lm[..., 2] = 0.9
    mid_hip = np.array([320.0, 300.0]) + rng.normal(0, 5, (n, 2))
    mid_sh = mid_hip + seg(LENGTHS["trunk"])
    for s, (sh, el, wr, hip, kn, an) in enumerate([(11, 13, 15, 23, 25, 27), (12, 14, 16, 24, 26, 28)]):
        sign = 1.0 if s else -1.0
        lm[:, hip, :2] = mid_hip + np.array([sign * 12.0, 0.0])
        lm[:, sh, :2] = mid_sh + np.array([sign * 25.0, 0.0])
        lm[:, kn, :2] = lm[:, hip, :2] + seg(LENGTHS["thigh"])
        lm[:, an, :2] = lm[:, kn, :2] + seg(LENGTHS["shank"])
        lm[:, el, :2] = lm[:, sh, :2] + seg(LENGTHS["upper_arm"])
        lm[:, wr, :2] = lm[:, el, :2] + seg(LENGTHS["forearm"])
    lm[..., :2] += rng.normal(0, noise_px, (n, 33, 2))
    return lm


def test_reference_lengths_are_the_body_models():
    assert set(LENGTHS) == set(BLAZEPOSE_SEGMENTS)
    assert 0.38 < LENGTHS["thigh"] < 0.46 and 0.25 < LENGTHS["forearm"] < 0.30  # de Leva, 1.75 m male
    taller = reference_lengths(ClimberConfig(mass_kg=65.0, height_m=1.925, sex="male"))
    assert taller["shank"] == pytest.approx(1.1 * LENGTHS["shank"])


def test_known_scale_is_recovered_within_2_percent():
    scale = body_scale(_skeleton(300, foreshortened=0.5), LENGTHS)
    assert scale and scale.reason == ""
    assert scale.px_per_m == pytest.approx(PX_PER_M, rel=0.02)
    assert scale.frames_used == 300 and set(scale.per_segment) == set(LENGTHS)


def test_foreshortened_frames_barely_bias_the_percentile():
    clean = body_scale(_skeleton(300, foreshortened=0.0, seed=1), LENGTHS).px_per_m
    mostly = body_scale(_skeleton(300, foreshortened=0.8, seed=1), LENGTHS).px_per_m
    assert mostly == pytest.approx(clean, rel=0.02)
    all_short = body_scale(_skeleton(300, foreshortened=1.0, seed=1, noise_px=0.0), LENGTHS).px_per_m
    assert all_short < PX_PER_M  # foreshortening only shortens: a lower bound on the scale


def test_one_wrong_segment_does_not_move_the_median():
    lm = _skeleton(200, foreshortened=0.5, seed=2)
    lm[:, [27, 28], :2] += 200.0  # ankles misdetected far away: the shank is wrong in every frame
    scale = body_scale(lm, LENGTHS)
    assert scale.per_segment["shank"] > 1.3 * PX_PER_M
    assert scale.px_per_m == pytest.approx(PX_PER_M, rel=0.03)


def test_unconfident_or_missing_landmarks_are_left_out():
    lm = _skeleton(100, foreshortened=0.5, seed=3)
    lm[:50, 25:29, 2] = 0.3  # knees and ankles unsure in half the frames
    lm[50:, 25:29, :] = np.nan  # and undetected in the other half
    scale = body_scale(lm, LENGTHS)
    assert scale and "thigh" not in scale.per_segment and "shank" not in scale.per_segment
    assert scale.px_per_m == pytest.approx(PX_PER_M, rel=0.03)


def test_no_confident_frames_is_a_failure_with_a_reason():
    lm = _skeleton(40, foreshortened=0.5)
    lm[..., 2] = 0.2
    scale = body_scale(lm, LENGTHS)
    assert not scale and np.isnan(scale.px_per_m) and scale.frames_used == 0
    assert "confidence >= 0.5" in scale.reason and "40 frames" in scale.reason
    assert not body_scale(np.zeros((0, 33, 3)), LENGTHS)


def test_bad_arguments_raise():
    with pytest.raises(ValueError, match=r"shape \(N, 33, 3\)"):
        body_scale(np.zeros((5, 17, 3)), LENGTHS)
    with pytest.raises(ValueError, match="unknown segments"):
        body_scale(np.zeros((5, 33, 3)), {"neck": 0.1})


def _truth_px_per_m(truth: np.lib.npyio.NpzFile, names: list[str]) -> np.ndarray:
    """Per frame, the truth's wall scale (px/m) at the climber's mid-hip pixel: 1 / sqrt|det d(uv)/d(px)|."""
    px = truth["landmarks_px"][:, [names.index("r_hip"), names.index("l_hip")]].mean(axis=1)
    out = []
    for H, (x, y) in zip(truth["wall_H_image"], px, strict=True):
        w = H[2] @ [x, y, 1.0]
        uv = H[:2] @ [x, y, 1.0] / w
        jacobian = (H[:2, :2] - np.outer(uv, H[2, :2])) / w
        out.append(1.0 / np.sqrt(abs(np.linalg.det(jacobian))))
    return np.array(out)


def test_fallback_without_climber_height_px_takes_the_scale_from_the_pose(tmp_path):
    """static_vertical with type fronto_parallel only: video -> pose2d -> wall, flagged approximate,
    scale within 10 % of the truth's wall scale at the climber (measured: -3.1 %)."""
    (tmp_path / "wall.yaml").write_text("type: fronto_parallel\n")
    config = load_pipeline_config(wall=tmp_path / "wall.yaml", climber=ROOT / "fixtures" / "demo" / "climber.yaml")
    run = create_run_folder(tmp_path / "run", config, {"clip": SCENE / "clip.mp4"})
    outcomes, blocked = run_stages(run, only={"video", "pose2d", "wall"})
    assert not blocked
    wall_dir = tmp_path / "run" / "wall"
    meta = json.loads((wall_dir / "wall.json").read_text())
    assert meta["approximate"] and "APPROXIMATE" in meta["note"] and "lower bound" in meta["note"]
    scale = meta["scale"]
    assert scale["scale_source"] == "pose" and scale["frames_used"] >= 60
    assert scale["climber_height_px"] == pytest.approx(scale["px_per_m"] * 1.75)
    truth = np.load(SCENE / "truth.npz", allow_pickle=False)
    names = json.loads((SCENE / "truth.json").read_text())["landmarks"]
    truth_px_per_m = float(np.median(_truth_px_per_m(truth, names)))
    assert scale["px_per_m"] == pytest.approx(truth_px_per_m, rel=0.10)
    model = load_wall(Artefact("wall", next(o.key for o in outcomes if o.name == "wall"), wall_dir))
    assert model.approximate and model.mapped.all()
    assert model.wall_H_image[0, 0, 0] == pytest.approx(1.0 / scale["px_per_m"])
