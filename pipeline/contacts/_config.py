"""Config of the ``contacts`` stage: when a hand or foot counts as on a hold."""

from __future__ import annotations

from pydantic import Field, model_validator

from pipeline.config._base import StrictModel

__all__ = ["ContactsConfig"]


class ContactsConfig(StrictModel):
    """Stillness detection (with hysteresis), gap bridging, and hold merging (thesis §2.3.2)."""

    speed_on_mps: float = Field(0.15, gt=0, description="A limb point slower than this may be starting a contact.")
    speed_off_mps: float = Field(0.40, gt=0, description="A contact ends once the point moves faster than this.")
    anchor_radius_m: float = Field(
        0.05, gt=0, description="A contact also ends when the point strays this far from where it landed."
    )
    min_dwell_s: float = Field(0.25, ge=0, description="Shorter still phases are not contacts.")
    max_gap_s: float = Field(0.35, ge=0, description="Low-confidence or unmapped gaps up to this long are bridged.")
    min_confidence: float = Field(0.5, ge=0, le=1, description="Limb points below this confidence are unknown.")
    smoothing_s: float = Field(0.12, ge=0, description="Width of the moving median applied to limb paths.")
    hold_merge_radius_m: float = Field(0.10, gt=0, description="Contacts closer than this are the same hold.")
    min_set_s: float = Field(0.0, ge=0, description="Contact sets shorter than this are dropped.")

    @model_validator(mode="after")
    def _hysteresis(self) -> ContactsConfig:
        if self.speed_off_mps < self.speed_on_mps:
            raise ValueError("speed_off_mps must be >= speed_on_mps (hysteresis)")
        return self
