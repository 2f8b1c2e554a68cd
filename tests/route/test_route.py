"""Tests of the route schema, its validation and its two sources (YAML and contacts CSVs)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from pipeline.body._config import ClimberConfig
from pipeline.errors import ConfigError, InputError
from pipeline.route import LIMBS, Route, load_route, route_from_tables
from pipeline.timing._config import TimingConfig

FIXTURES = Path(__file__).resolve().parents[2] / "fixtures" / "routes"


def _route(**over):
    data = {
        "holds": [{"id": 1, "position": (0.2, 0.3, 0.04)}, {"id": "h", "position": (0.3, 1.8, 0.04), "type": "jug"}],
        "contact_sets": [[1, None, "h", None], {"RF": 1, "LF": 1, "RH": "h"}],
    }
    data.update(over)
    return Route.model_validate(data)


def test_route_smoke_shapes():
    r = _route()
    assert r.n_keys == 2 and r.contact_sets[0].holds() == ("1", None, "h", None)
    p = r.set_positions(0)
    assert p.shape == (4, 3) and np.isnan(p[1]).all() and np.allclose(p[2], (0.3, 1.8, 0.04))
    assert r.hold_positions().shape == (2, 3)


def test_unknown_hold_names_set_and_limb(tmp_path):
    f = tmp_path / "r.yaml"
    f.write_text("holds: [{id: 1, position: [0, 0, 0]}]\ncontact_sets: [[1, null, null, null], [1, 7, null, null]]\n")
    with pytest.raises(ConfigError, match=r"r\.yaml.*contact set 2, limb LF: unknown hold id '7'"):
        load_route(f)


def test_move_must_change_a_limb():
    with pytest.raises(ConfigError, match="a move must change at least one limb"):
        _route(contact_sets=[[1, None, "h", None], [1, None, "h", None]])


def test_hand_on_foothold_and_duplicates_rejected():
    holds = [{"id": 1, "position": (0, 0, 0), "type": "foothold"}, {"id": 2, "position": (0, 1, 0)}]
    with pytest.raises(ConfigError, match="limb RH: hold '1' is a foothold"):
        _route(holds=holds, contact_sets=[[1, None, 1, None], [2, None, 2, None]])
    with pytest.raises(ConfigError, match="duplicate hold id"):
        _route(holds=[{"id": 1, "position": (0, 0, 0)}, {"id": "1", "position": (0, 1, 0)}])


def test_normal_is_normalised_and_list_length_checked():
    r = _route(holds=[{"id": 1, "position": (0, 0, 0), "normal": (0, 0, 2)}, {"id": "h", "position": (0, 1, 0)}])
    assert r.hold("1").normal == (0.0, 0.0, 1.0)
    with pytest.raises(ValueError, match="needs 4 entries"):
        _route(contact_sets=[[1, None, "h"], [1, 1, "h", None]])


@pytest.mark.parametrize(
    ("name", "n_holds", "n_sets"),
    [("vertical_44", 34, 45), ("boulder_dyno", 8, 8), ("boulder_deadpoint", 8, 7)],
)
def test_fixtures_load(name, n_holds, n_sets):
    r = load_route(FIXTURES / f"{name}.yaml")
    assert (len(r.holds), r.n_keys) == (n_holds, n_sets)


def test_vertical_44_matches_thesis_table():
    r = load_route(FIXTURES / "vertical_44.yaml")
    assert r.contact_sets[0].holds() == ("1", "2", "5", "6")  # fig. 2.21b, pose 1
    assert r.contact_sets[9].holds() == ("6", "6", "11", "10")  # foot match (B3)
    assert r.contact_sets[44].holds() == ("29", "30", "34", "33")  # pose 45
    y = r.hold_positions()[:, 1]
    assert 10.3 < y.max() < 10.7 and y.min() < 0.5  # a 10.5 m route
    sets = [cs.holds() for cs in r.contact_sets]
    changes = [sum(a != b for a, b in zip(sets[k], sets[k + 1], strict=True)) for k in range(44)]
    assert min(changes) == 1 and changes.count(2) >= 2  # single and double moves


def test_route_from_tables(tmp_path):
    (tmp_path / "holds.csv").write_text("id,x,y,z,observations\na,0.1,0.3,0.02,4\nb,0.2,1.9,0.03,2\n")
    header = "index,t_start,t_end," + ",".join(LIMBS)
    (tmp_path / "sets.csv").write_text(header + "\n1,1.0,2.0,a,a,b,\n0,0.0,0.8,a,,b,b\n")
    r = route_from_tables(tmp_path / "sets.csv", tmp_path / "holds.csv", climber=ClimberConfig(), timing=TimingConfig())
    assert r.contact_sets[0].holds() == ("a", None, "b", "b") and r.contact_sets[1].t_start == 1.0
    (tmp_path / "bad.csv").write_text("index,t_start\n0,0\n")
    with pytest.raises(InputError, match="missing column"):
        route_from_tables(tmp_path / "bad.csv", tmp_path / "holds.csv", climber=ClimberConfig(), timing=TimingConfig())


def test_route_from_tables_lists_the_feet_that_hook(tmp_path):
    """A foot whose contact on its set's hold is of kind ``hook`` during the set hooks it there."""
    (tmp_path / "holds.csv").write_text("id,x,y,z,observations\na,0.1,0.3,0.02,4\nb,0.2,1.9,0.03,2\nc,0.4,1.1,0.03,2\n")
    header = "index,t_start,t_end," + ",".join(LIMBS)
    (tmp_path / "sets.csv").write_text(header + "\n0,0.0,0.8,a,a,b,b\n1,1.0,2.0,c,a,b,b\n2,2.2,3.0,c,a,,b\n")
    (tmp_path / "intervals.csv").write_text(
        "limb,hold,t_start,t_end,first_frame,last_frame,kind\n"
        "RF,a,0.0,0.8,0,24,foot\nRF,c,1.0,3.0,30,90,hook\nLF,a,0.0,3.0,0,90,foot\n"
    )
    tables = (tmp_path / "sets.csv", tmp_path / "holds.csv")
    r = route_from_tables(
        *tables, climber=ClimberConfig(), timing=TimingConfig(), intervals_csv=tmp_path / "intervals.csv"
    )
    assert [cs.hooks for cs in r.contact_sets] == [(), ("RF",), ("RF",)]
    assert all(
        cs.hooks == () for cs in route_from_tables(*tables, climber=ClimberConfig(), timing=TimingConfig()).contact_sets
    )
