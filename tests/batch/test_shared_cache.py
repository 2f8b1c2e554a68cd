"""Workers with other cores share artefacts: thread counts (resource settings) are not in cache keys,
while every setting that changes a stage's output is."""

from __future__ import annotations

from pathlib import Path

from pipeline.config import load_pipeline_config
from pipeline.runner import run_clip_into
from pipeline.runner._plan import keyed_settings, plan_stages
from pipeline.stages import STAGES

DEMO = Path(__file__).resolve().parents[2] / "pipeline" / "demo"


def _config(**pose2d):
    cfg = load_pipeline_config(DEMO / "run.yaml", wall=DEMO / "wall.yaml", climber=DEMO / "climber.yaml")
    return cfg.model_copy(update={"pose2d": cfg.pose2d.model_copy(update=pose2d)})


def _keys(cfg) -> dict[str, str]:
    sections = {name: getattr(cfg, name) for name in type(cfg).model_fields}
    return {p.spec.name: p.key for p in plan_stages(STAGES, sections, {"clip": "0" * 16})}


def test_threads_stay_out_of_the_keys_and_the_other_settings_stay_in():
    assert "threads" not in keyed_settings(_config().pose2d) and "detect_min_score" in keyed_settings(_config().pose2d)
    assert _keys(_config(threads=1)) == _keys(_config(threads=8))
    other = _keys(_config(detect_min_score=0.6))
    assert other["pose2d"] != _keys(_config())["pose2d"] and other["video"] == _keys(_config())["video"]


def test_two_runs_differing_only_in_threads_reuse_every_artefact(tmp_path):
    run = tmp_path / "run"
    first, _ = run_clip_into(run, _config(threads=1), DEMO / "clip.mp4")
    second, _ = run_clip_into(run, _config(threads=4), DEMO / "clip.mp4")
    assert {o.action for o in first} == {"computed"} and {o.action for o in second} == {"cached"}
    assert [o.key for o in first] == [o.key for o in second] and len(second) == len(STAGES)
