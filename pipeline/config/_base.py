"""Base class of every config model: unknown keys are errors, values are validated on assignment."""

from __future__ import annotations

from pydantic import BaseModel, ConfigDict

__all__ = ["RESOURCE_SETTING", "StrictModel"]

#: ``json_schema_extra`` of a field that sets how a stage runs (thread counts), never what it
#: computes: such fields stay out of cache keys (``pipeline.runner._plan``), so a worker with
#: other cores reuses the same artefacts.
RESOURCE_SETTING = {"resource": True}


class StrictModel(BaseModel):
    """A pydantic model that forbids unknown keys and is immutable once built.

    Every stage's config derives from it; defaults are written in the model and nowhere else.
    NaN and infinity are refused in every number (a NaN hold position passed validation once,
    then failed in the timing with a LinAlgError).
    """

    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True, allow_inf_nan=False)
