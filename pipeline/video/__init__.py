"""The ``video`` stage: probe a clip (real timestamps, rotation) and decode its frames upright."""

from pipeline.video._config import VideoConfig
from pipeline.video._frames import FrameReader, frame_reader, iter_frames, read_frame
from pipeline.video._prefetch import prefetch
from pipeline.video._probe import VideoInfo, probe_video
from pipeline.video._stage import load_video, run_stage

__all__ = [
    "FrameReader",
    "VideoConfig",
    "VideoInfo",
    "frame_reader",
    "iter_frames",
    "load_video",
    "prefetch",
    "probe_video",
    "read_frame",
    "run_stage",
]
