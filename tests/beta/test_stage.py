"""The opt-in ``beta`` stage: not in a plain run; with it, the report reads it and gets another key."""

from __future__ import annotations

from pipeline.beta import BetaConfig, stages_with_beta
from pipeline.config import load_pipeline_config
from pipeline.runner._plan import plan_stages
from pipeline.stages import STAGES


def _keys(stages) -> dict[str, str]:
    config = load_pipeline_config(None)
    sections = {name: getattr(config, name) for name in type(config).model_fields}
    return {p.spec.name: p.key for p in plan_stages(stages, sections, {"clip": "0123456789abcdef"})}


def test_a_plain_run_has_no_beta_stage_and_its_report_does_not_wait_for_one():
    assert "beta" not in [s.name for s in STAGES]
    assert "beta" not in next(s for s in STAGES if s.name == "report").inputs


def test_with_beta_the_report_reads_it_and_only_the_report_s_key_changes():
    stages = stages_with_beta(BetaConfig())
    names = [s.name for s in stages]
    assert names.index("keyposes") < names.index("beta") < names.index("report")
    assert "beta" in next(s for s in stages if s.name == "report").inputs
    plain, with_beta = _keys(STAGES), _keys(stages)
    assert {n: k for n, k in with_beta.items() if n not in ("beta", "report")} == {
        n: k for n, k in plain.items() if n != "report"
    }
    assert with_beta["report"] != plain["report"]


def test_the_search_settings_are_part_of_the_beta_stage_s_key():
    a = _keys(stages_with_beta(BetaConfig()))
    b = _keys(stages_with_beta(BetaConfig(budget_s=30.0)))
    assert a["beta"] != b["beta"] and a["report"] != b["report"] and a["keyposes"] == b["keyposes"]
