"""Which config sections enter a stage's cache key: a section read only under another's setting
keys the stage only then (the body fit reads the dynamics' contact model only for its physics re-fit)."""

import pytest

from pipeline.bodyfit import BodyFitConfig
from pipeline.cache import StageSpec
from pipeline.config import load_pipeline_config
from pipeline.dynamics import DynamicsConfig
from pipeline.runner._plan import plan_stages
from pipeline.stages import STAGES


def _keys(**updates) -> dict[str, str]:
    config = load_pipeline_config(None).model_copy(update=updates)
    sections = {name: getattr(config, name) for name in type(config).model_fields}
    return {p.spec.name: p.key for p in plan_stages(STAGES, sections, {"clip": "0123456789abcdef"})}


def test_a_dynamics_setting_leaves_the_body_fit_cached_while_its_physics_re_fit_is_off():
    plain, other = _keys(), _keys(dynamics=DynamicsConfig(foot_mu=1.2))
    assert other["bodyfit"] == plain["bodyfit"]
    assert other["dynamics"] != plain["dynamics"]


def test_with_the_physics_re_fit_on_a_dynamics_setting_recomputes_the_body_fit():
    on = BodyFitConfig(physics=True)
    plain, other = _keys(bodyfit=on), _keys(bodyfit=on, dynamics=DynamicsConfig(foot_mu=1.2))
    assert other["bodyfit"] != plain["bodyfit"]
    assert plain["bodyfit"] != _keys()["bodyfit"]


def test_key_sections_must_name_sections_the_stage_reads():
    spec = StageSpec("x", inputs=(), sections=("video",), version="1", key_sections=lambda s: ("video", "wall"))
    with pytest.raises(ValueError, match="wall"):
        spec.keyed_sections({"video": None, "wall": None})
