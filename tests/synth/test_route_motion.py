"""Route motion: the schedule's time law, exact contacts, limbs on their holds, errors."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest
from synth_scenes import small_scene

from pipeline.body import build_body_model
from pipeline.errors import ConfigError
from pipeline.route import load_route
from pipeline.synth import make_surface
from pipeline.synth._route_motion import _s_of_t, route_motion, schedule_segments, sub_route
from pipeline.synth._scene_wall import SceneWall

ROUTE = Path(__file__).parents[2] / "fixtures" / "scenes" / "routes" / "wide_ladder.yaml"
DIHEDRAL = Path(__file__).parents[2] / "fixtures" / "routes" / "boulder_dihedral.yaml"
OPEN_BOOK = {"shape": "dihedral", "fold_u_m": 0.5, "fold_deg": 60.0, "fold_left_deg": 0.0}  # boulder_dihedral's
MOVES = [
    {"duration_s": 0.4, "pause_s": 0.2},
    {"duration_s": 0.4, "pause_s": 0.1, "hesitation": 0.5, "hesitation_s": 0.3},
]


def _scene(**motion):
    spec = {"source": "route", "sets": [0, 2], "schedule": {"moves": MOVES, "final_pause_s": 0.2}, **motion}
    return small_scene(holds={"route": str(ROUTE), "extra": 0}, motion=spec)


def test_schedule_segments_are_contiguous_and_hesitations_come_back():
    segs = schedule_segments(_scene(), 3)
    kinds = [s[4] for s in segs]
    assert kinds == ["hold", "move", "hold", "hesitate", "move", "hold"]
    assert all(a[1] == pytest.approx(b[0]) for a, b in itertools.pairwise(segs))
    assert segs[-1][1] == pytest.approx(0.2 + 0.4 + 0.1 + 0.3 + 0.4 + 0.2)
    t0, t1, s0, s1, _ = segs[3]
    s = _s_of_t(segs, np.array([t0, (t0 + t1) / 2, t1 - 1e-9]))
    assert s[0] == pytest.approx(s0) and s[1] == pytest.approx(s1) and s[2] == pytest.approx(s0, abs=1e-6)


def test_route_motion_keeps_limbs_on_their_holds():
    scene = _scene()
    route = load_route(ROUTE)
    body = build_body_model(route.climber)
    motion = route_motion(scene, body, make_surface(scene.wall), route)
    assert motion.kind == "route" and motion.q.shape == (len(motion.t), 63)
    assert [c.index for c in motion.intervals] == [0, 1, 2]
    assert motion.intervals[0].t_start == 0.0 and motion.intervals[0].t_end == pytest.approx(0.2)
    from pipeline.body import body_data, contact_points

    points = contact_points(body, body_data(body), motion.q)
    holds = {h.id: np.array(h.position) for h in route.holds}
    on = [(k, i) for k in range(len(motion.t)) for i in range(4) if motion.contact_hold[k, i]]
    err = [np.linalg.norm(points[k, i] - holds[motion.contact_hold[k, i]]) for k, i in on]
    assert len(on) > 3 * len(motion.t) and max(err) < 0.02
    hes = (motion.t > 0.2 + 0.4 + 0.1 + 0.05) & (motion.t < 0.2 + 0.4 + 0.1 + 0.25)
    assert (motion.contact_hold[hes, 3] == "").all() and (motion.contact_hold[hes, 2] == "h4").all()


def test_route_motion_errors():
    route = load_route(ROUTE)
    with pytest.raises(ConfigError, match=r"motion\.sets"):
        sub_route(route, (3, 9))
    body = build_body_model(route.climber)
    bulge = small_scene(holds={"route": str(ROUTE)}, motion={"source": "route"}, wall={"shape": "bulge"})
    with pytest.raises(ConfigError, match="planar and dihedral walls"):
        route_motion(bulge, body, make_surface(bulge.wall), route)
    other = small_scene(holds={"route": str(DIHEDRAL)}, motion={"source": "route"}, wall={**OPEN_BOOK, "fold_deg": 45})
    with pytest.raises(ConfigError, match="are not the dihedral's two faces"):
        route_motion(other, body, make_surface(other.wall), load_route(DIHEDRAL))
    with pytest.raises(ConfigError, match="are not the dihedral's two faces"):  # a one-plane route on a dihedral
        route_motion(small_scene(holds={"route": str(ROUTE)}, motion={"source": "route"}, wall=OPEN_BOOK), body,
                     make_surface(SceneWall(**OPEN_BOOK)), route)  # fmt: skip
    tilted = small_scene(holds={"route": str(ROUTE)}, motion={"source": "route"}, wall={"tilt_deg": 30.0})
    with pytest.raises(ConfigError, match=r"wall_normal .* is not the scene's wall.*route_turned_onto"):
        route_motion(tilted, body, make_surface(tilted.wall), route)  # a vertical route on an overhang


def test_a_route_climbed_on_a_dihedral_stays_in_front_of_both_faces():
    """boulder_dihedral on the synth's open book (its right face turned 60° at x = 0.5 m): the limbs
    on their holds, and every joint in front of both faces (keyposes and path solved with them)."""
    from pipeline.body import body_data, contact_points

    motion = {"source": "route", "sets": [2, 4], "schedule": {"move_s": 0.4, "pause_s": 0.1}}
    scene = small_scene(holds={"route": str(DIHEDRAL), "extra": 0}, wall=OPEN_BOOK, motion=motion)
    route = load_route(DIHEDRAL)
    body = build_body_model(route.climber)
    motion = route_motion(scene, body, make_surface(scene.wall), route)
    assert [c.index for c in motion.intervals] == [2, 3, 4]
    data = body_data(body)
    points = contact_points(body, data, motion.q)
    holds = {h.id: np.array(h.position) for h in route.holds}
    on = [(k, i) for k in range(len(motion.t)) for i in range(4) if motion.contact_hold[k, i]]
    assert max(np.linalg.norm(points[k, i] - holds[motion.contact_hold[k, i]]) for k, i in on) < 0.02
    normals, offsets = route.planes()
    joints = []
    for q in motion.q:
        pin.forwardKinematics(body.model, data, q)
        joints.append([data.oMi[j].translation.copy() for j in range(1, body.model.njoints)])
    gaps = np.array(joints) @ normals.T - offsets  # (frames, joints, faces)
    assert gaps.min() > 0.0 and (motion.contact_hold[:, 0] == "").any()  # RF lets go in set 4


def test_optimal_timing_drives_the_motion(tmp_path: Path):
    route_file = tmp_path / "route.yaml"
    text = ROUTE.read_text() + "timing: {x0_s: [0.1], subkeys_per_interval: 2}\n"
    route_file.write_text(text)
    scene = small_scene(holds={"route": str(route_file), "extra": 0},
                        motion={"source": "route", "timing": "optimal", "sets": [0, 2],
                                "schedule": {"final_pause_s": 0.1}})  # fmt: skip
    route = load_route(route_file)
    body = build_body_model(route.climber)
    motion = route_motion(scene, body, make_surface(scene.wall), route)
    t_end = motion.intervals[-1].t_start
    assert [c.index for c in motion.intervals] == [0, 1, 2] and motion.intervals[1].t_start == motion.intervals[1].t_end
    assert 0.2 < t_end < 5.0 and motion.t[-1] == pytest.approx(t_end + 0.1, abs=0.05)
    assert (motion.contact_hold[motion.t > t_end] == ["f2", "f1", "h4", "h3"]).all()
