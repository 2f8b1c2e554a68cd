"""Non-planar wall by SfM on the renderer's dihedral photo sweep: faces, normals and holds against the truth."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest
from wall_helpers import run_wall, similarity

from pipeline.errors import InputError
from pipeline.route import wall_faces
from pipeline.wall import WallConfig, map_points, run_sfm
from pipeline.wall._config import SfmConfig
from pipeline.wall._sfm import Plane, intersect_planes, wall_up

SCENE = Path(__file__).resolve().parents[2] / "fixtures" / "scenes" / "dihedral_sweep"


def _axis_distance(p: np.ndarray, foot: np.ndarray, top: np.ndarray) -> np.ndarray:
    """Distances (n, H) of points (n, 3) to the hold axes foot -> top (H, 3)."""
    ab = (top - foot)[None]
    t = np.clip(((p[:, None] - foot[None]) * ab).sum(-1) / (ab * ab).sum(-1), 0, 1)
    return np.linalg.norm(p[:, None] - (foot[None] + t[..., None] * ab), axis=-1)


@pytest.fixture(scope="module")
def sfm_result(tmp_path_factory):
    if not (SCENE / "sweep" / "sweep.npz").is_file():
        pytest.skip(f"{SCENE}/sweep is absent (scripts/render_fixtures.py re-creates it)")
    with np.load(SCENE / "sweep" / "sweep.npz") as sweep:  # the tape-measured distance between two photo spots
        a, b = (-sweep["camera_R_world"][k].T @ sweep["camera_t_world"][k] for k in (0, 23))
    known = {"photo_a": "photo_000.jpg", "photo_b": "photo_023.jpg", "distance_m": float(np.linalg.norm(a - b))}
    sfm = {
        "photos": SCENE / "sweep",
        "max_features": 2048,
        "clip_stride": 37,
        "known_distance": known,
        "hold_min_views": 4,
    }
    config = WallConfig(type="sfm", sfm=sfm)
    out, model = run_wall(config, SCENE / "clip.mp4", tmp_path_factory.mktemp("sfm"))
    meta = json.loads((out / "wall.json").read_text())
    with np.load(out / "cameras.npz", allow_pickle=False) as cams, np.load(SCENE / "sweep" / "sweep.npz") as sweep:
        names = json.loads((SCENE / "sweep" / "sweep.json").read_text())["photos"]
        index = [names.index(str(n)) for n in cams["names"]]
        truth_centres = np.array(
            [-R.T @ t for R, t in zip(sweep["camera_R_world"], sweep["camera_t_world"], strict=True)]
        )
        alignment = similarity(cams["world_T_camera"][:, :3, 3], truth_centres[index])
    with np.load(SCENE / "truth.npz", allow_pickle=False) as npz:
        truth = {k: npz[k] for k in ("holds_W", "holds_uv", "wall_grid_normal", "wall_grid_W", "K", "dist",
                                     "camera_R_world", "camera_t_world")}  # fmt: skip
    return out, meta, alignment, truth, model


def test_sfm_writes_its_artefacts(sfm_result):
    out, meta, _, _, _ = sfm_result
    assert meta["type"] == "sfm" and not meta["approximate"] and meta["note"] == ""
    assert meta["cameras"]["count"] == 24 and meta["points"]["count"] > 1000
    assert (out / "points.ply").stat().st_size > 10_000
    assert json.loads((out / "wall.json").read_text()) == meta


def test_sfm_faces_and_their_normals_within_3deg(sfm_result):
    _, meta, (_, R, _), truth, _ = sfm_result
    assert len(meta["planes"]) == 2  # the dihedral's two faces
    for plane in meta["planes"]:
        n = R @ np.asarray(plane["normal_W"])
        assert np.degrees(np.arccos(np.clip(truth["wall_grid_normal"] @ n, -1, 1))).min() < 3.0
    assert np.degrees(np.arccos(abs(R[1, 1]))) < 3.0  # our y (gravity, from the fold line) is the truth's


def test_the_dihedral_reaches_the_physics_with_both_faces(sfm_result):
    """The keyposes stage's route takes the second face of the open book (``pipeline.route.wall_faces``)."""
    _, meta, _, _, model = sfm_result
    faces = wall_faces(model)
    assert len(faces) == 1 and faces[0]["normal"] != tuple(model.normal)
    turn = np.degrees(np.arccos(np.clip(np.dot(faces[0]["normal"], model.normal), -1, 1)))
    assert turn == pytest.approx(50.0, abs=6.0)  # each face turned 25° from the fold
    smaller = min(meta["planes"], key=lambda p: p["inliers"])
    np.testing.assert_allclose(faces[0]["normal"], smaller["normal_W"], atol=1e-12)
    assert np.dot(faces[0]["normal"], faces[0]["point"]) == pytest.approx(-smaller["offset_m"], abs=1e-9)


def test_sfm_scale_from_a_known_distance(sfm_result):
    _, _, (s, _, _), _, _ = sfm_result
    assert s == pytest.approx(1.0, abs=0.01)  # metres already: the alignment to the truth needs no scaling


def test_sfm_holds_within_3cm_after_scaling(sfm_result):
    _, meta, (s, R, t), truth, _ = sfm_result
    found = np.array([h["xyz_m"] for h in meta["holds"]]) * s @ R.T + t
    uv, phi = truth["holds_uv"], np.radians(25.0)  # the scene's fold: X = (u cos φ, v, |u| sin φ)
    foot = np.stack([uv[:, 0] * np.cos(phi), uv[:, 1], np.abs(uv[:, 0]) * np.sin(phi)], axis=1)
    distance = _axis_distance(found, foot, truth["holds_W"])
    matched = distance.min(axis=1) < 0.03
    assert matched.mean() >= 0.6, f"{matched.sum()} of {len(found)} detected holds within 3 cm of a true hold"
    assert np.median(distance.min(axis=1)) < 0.02
    assert (distance.min(axis=0) < 0.03).sum() >= 30  # of the 45 holds (some are outside every photo)
    normals = np.array([h["normal_W"] for h in meta["holds"]])[matched] @ R.T
    assert (normals[:, 2] > 0.85).all()


def test_wall_up_from_a_fold_and_from_one_face():
    a = Plane(np.array([-np.sin(0.4), 0.0, np.cos(0.4)]), 0.0, 100)
    b = Plane(np.array([np.sin(0.4), 0.0, np.cos(0.4)]), 0.0, 90)
    assert wall_up([a, b], np.array([0.1, 1.0, 0.0])) == pytest.approx([0, 1, 0])
    facing = Plane(np.array([0.0, 0.0, 1.0]), 0.0, 100)  # one vertical face: the hint, made parallel to it
    assert wall_up([facing], np.array([0.0, 1.0, 0.3])) == pytest.approx([0, 1, 0])


def test_ray_casting_picks_the_face_where_the_wall_is():
    left = Plane(np.array([-np.sin(0.4), 0.0, np.cos(0.4)]), 0.0, 1)
    right = Plane(np.array([np.sin(0.4), 0.0, np.cos(0.4)]), 0.0, 1)
    u = np.linspace(0.1, 2.0, 20)
    cloud = np.concatenate([np.stack([-u * np.cos(0.4), 0 * u, u * np.sin(0.4)], 1),
                            np.stack([u * np.cos(0.4), 0 * u, u * np.sin(0.4)], 1)])  # fmt: skip
    origin = np.array([0.0, 0.0, 4.0])
    target = np.array([[1.0 * np.cos(0.4), 0.0, 1.0 * np.sin(0.4)]])
    hit = intersect_planes(origin, (target - origin) / np.linalg.norm(target - origin), [left, right], cloud)
    assert hit == pytest.approx(target)


def test_sfm_needs_photos(tmp_path):
    with pytest.raises(InputError, match="at least 3"):
        run_sfm(tmp_path, tmp_path / "out", SfmConfig())


def test_clip_frames_registered_and_mapped_onto_the_surface(sfm_result):
    """Frames of the hand-held clip (lens distortion, blur) get a pose; wall points map back by ray casting."""
    _, meta, (s, R, t), truth, model = sfm_result
    assert meta["clip"] == {"file": "mapping.npz", "frames": 75, "registered": 3}
    assert model.type == "sfm" and not model.approximate and np.flatnonzero(model.mapped).tolist() == [0, 37, 74]
    for frame in (0, 37, 74):
        centre = s * R @ model.surface.registration.world_T_camera[frame][:3, 3] + t
        truth_centre = -truth["camera_R_world"][frame].T @ truth["camera_t_world"][frame]
        assert np.linalg.norm(centre - truth_centre) < 0.05
        rvec = cv2.Rodrigues(truth["camera_R_world"][frame])[0]
        px = cv2.projectPoints(truth["wall_grid_W"], rvec, truth["camera_t_world"][frame], truth["K"], truth["dist"])[0]
        px = px.reshape(-1, 2)
        seen = np.all((px >= 0) & (px <= [639, 359]), axis=1)
        points = map_points(model, frame, px[seen])
        assert points.mapped and not points.approximate
        hits = points.xyz * s @ R.T + t
        error = np.linalg.norm(hits - truth["wall_grid_W"][seen], axis=1)
        assert np.nanmedian(error) < 0.01 and np.nanpercentile(error, 90) < 0.015
    points = map_points(model, 1, np.zeros((2, 2)))
    assert not points.mapped and np.isnan(points.xyz).all()  # not registered (off the stride)
