"""Config of the ``pose2d`` stage."""

from __future__ import annotations

from pydantic import Field, field_validator

from pipeline.config._base import RESOURCE_SETTING, StrictModel

__all__ = ["Pose2dConfig"]


class Pose2dConfig(StrictModel):
    """Settings of the ``pose2d`` stage (BlazePose detector + landmark model on onnxruntime).

    Pixel coordinates are in the displayed (rotated upright) frame, OpenCV convention: the
    centre of pixel (0, 0) is at (0, 0), x to the right, y down.
    """

    threads: int = Field(
        2,
        ge=1,
        le=64,
        description="CPU threads of the stage: with 2 or more, one decodes frames ahead while the "
        "models run on the others (onnxruntime intra-op threads = threads - 1); 1: in turn. "
        "The same landmarks for any value: not part of the cache key.",
        json_schema_extra=RESOURCE_SETTING,
    )
    detect_min_score: float = Field(
        0.5, gt=0.0, lt=1.0, description="Minimum detector score (sigmoid) for a person candidate."
    )
    nms_iou: float = Field(0.3, gt=0.0, lt=1.0, description="IoU above which detector boxes are merged (weighted NMS).")
    presence_min: float = Field(
        0.5,
        gt=0.0,
        lt=1.0,
        description="Landmark model's pose-presence score below which the person is lost in a "
        "region of interest: the frame is re-detected, and without a new person it is not detected.",
    )
    landmark_min_conf: float = Field(
        0.5,
        ge=0.0,
        le=1.0,
        description="Visibility below which a landmark is flagged occluded/unreliable (`visible` "
        "false). Its position is the model's estimate and is kept, not replaced.",
    )
    roi_scale: float = Field(
        1.25, gt=1.0, le=2.0, description="Region of interest side = roi_scale x 2 x (hip centre to scale point)."
    )
    climber_box: tuple[float, float, float, float] | None = Field(
        None,
        description="Hint (x0, y0, x1, y1) in displayed-frame pixels around the climber at the "
        "start of the clip; the first person whose hip centre lies inside it is followed. Unset: "
        "the climber is chosen automatically (see select_window_s).",
    )
    select_window_s: float = Field(
        3.0,
        ge=0.0,
        le=60.0,
        description="Seconds at the start of the clip over which every person found by the "
        "detector is followed to choose the climber (the track whose hips rise most, weighted "
        "with height in the image and size). 0: the first frame only (highest and largest person).",
    )
    select_stride: int = Field(3, ge=1, le=30, description="Run the detector every this many frames while choosing.")
    max_jump: float = Field(
        0.5,
        gt=0.0,
        le=5.0,
        description="On re-detection, a candidate is the same climber only if its hip centre is "
        "within max_jump x (last region-of-interest side) of the last known hip centre; the gate "
        "grows by 0.5 side per second lost.",
    )
    lost_hold_s: float = Field(
        1.0,
        ge=0.0,
        le=30.0,
        description="While the climber is lost, keep trying the landmark model on their last region "
        "of interest for this many seconds (as well as the detector on the whole frame).",
    )
    refine_landmarks: bool = Field(
        True, description="Refine landmark positions from the model's heatmaps, as MediaPipe does."
    )
    smooth: bool = Field(True, description="Apply the One-Euro filter to landmark positions.")
    filter_min_cutoff_hz: float = Field(
        0.05, gt=0.0, le=30.0, description="One-Euro minimum cutoff frequency (Hz) at rest (MediaPipe's pose value)."
    )
    filter_beta: float = Field(
        80.0,
        ge=0.0,
        le=1000.0,
        description="One-Euro speed coefficient: cutoff = min_cutoff + beta x speed, speed in "
        "person sizes per second (size = mean side of the landmarks' bounding box).",
    )
    filter_d_cutoff_hz: float = Field(1.0, gt=0.0, le=30.0, description="One-Euro cutoff (Hz) of the speed estimate.")

    @field_validator("climber_box")
    @classmethod
    def _box_ordered(cls, box: tuple[float, float, float, float] | None) -> tuple[float, float, float, float] | None:
        if box is not None and not (box[2] > box[0] and box[3] > box[1]):
            raise ValueError(f"climber_box must be (x0, y0, x1, y1) with x1 > x0 and y1 > y0, got {box}")
        return box
