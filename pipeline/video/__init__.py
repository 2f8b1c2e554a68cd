"""The ``video`` stage: probe a clip (real timestamps, rotation) and decode its frames upright."""

import lazy_loader

# Names load with their submodule on first use: importing the package (or its config, for
# pipeline.config) does not load the stage's heavy libraries.
__getattr__, __dir__, __all__ = lazy_loader.attach(
    __name__,
    submod_attrs={
        "_config": ["VideoConfig"],
        "_frames": ["FrameReader", "codec_threads", "frame_reader", "iter_frames", "read_frame"],
        "_prefetch": ["prefetch"],
        "_probe": ["VideoInfo", "probe_video"],
        "_stage": ["load_video", "run_stage"],
    },
)
