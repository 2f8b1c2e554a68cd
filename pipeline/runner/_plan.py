"""Planning a run: every stage's cache key, computed up front from its inputs' keys and config.

Keys depend only on (stage, code version, input keys, config sections), never on output bytes, so
the whole chain of keys is known before anything runs. Resource settings (fields marked
``RESOURCE_SETTING``: thread counts) are left out of the hashed sections: they change how fast a
stage runs, not what it writes, so runs with other thread budgets share artefacts.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

from pydantic import BaseModel

from pipeline.cache import ArtefactStore, StageSpec, stage_key
from pipeline.config import RESOURCE_SETTING

__all__ = ["SOURCE_PREFIX", "StagePlan", "StageState", "keyed_settings", "plan_stages", "stage_state"]

SOURCE_PREFIX = "source:"
StageState = Literal["cached", "stale", "corrupted", "missing", "unavailable"]


@dataclass(frozen=True)
class StagePlan:
    """A stage with its resolved cache key and the keys of its inputs (by input name)."""

    spec: StageSpec
    key: str
    input_keys: dict[str, str]
    config: dict[str, dict]
    runnable: bool  # the stage and every stage it depends on have been built


def plan_stages(
    stages: Sequence[StageSpec], sections: Mapping[str, BaseModel], source_keys: Mapping[str, str]
) -> list[StagePlan]:
    """Resolve every stage's key in order (stages are listed after their inputs)."""
    keys: dict[str, str] = {f"{SOURCE_PREFIX}{k}": v for k, v in source_keys.items()}
    runnable: dict[str, bool] = {k: True for k in keys}
    plans = []
    for spec in stages:
        inputs = {_input_name(i): keys[i] for i in spec.inputs}
        config = {s: keyed_settings(sections[s]) for s in spec.keyed_sections(sections)}
        key = stage_key(spec.name, spec.version, inputs, config)
        ok = spec.available and all(runnable[i] for i in spec.inputs)
        keys[spec.name], runnable[spec.name] = key, ok
        plans.append(StagePlan(spec=spec, key=key, input_keys=inputs, config=config, runnable=ok))
    return plans


def keyed_settings(section: BaseModel) -> dict:
    """The settings of a config section that enter cache keys: all but its resource settings."""
    return section.model_dump(mode="json", exclude=_resource_fields(section) or None)


def _resource_fields(model: BaseModel) -> dict:
    """``model_dump``'s ``exclude`` for the resource settings of ``model`` and its nested models."""
    found: dict = {}
    for name, field in type(model).model_fields.items():
        value = getattr(model, name)
        if field.json_schema_extra == RESOURCE_SETTING:
            found[name] = True
        elif isinstance(value, BaseModel) and (nested := _resource_fields(value)):
            found[name] = nested
    return found


def stage_state(store: ArtefactStore, plan: StagePlan) -> StageState:
    """cached: the expected artefact verifies; corrupted: it is there but fails verification (a
    changed, missing or extra file, a symbolic link; the next run recomputes it); stale: an older
    one is linked; else missing."""
    if not plan.spec.available:
        return "unavailable"
    result = store.verify(plan.spec.name, plan.key)
    if result:
        return "cached"
    if result.reason != "missing":
        return "corrupted"
    return "stale" if store.linked_key(plan.spec.name) is not None else "missing"


def _input_name(name: str) -> str:
    return name.removeprefix(SOURCE_PREFIX)
