"""A photo sweep of the wall alone (no climber) from many viewpoints, for structure-from-motion tests.

Like the thesis's Grenoble reconstruction (§2.3.2): photos at ``distances_m`` from the wall, at
heights across ``heights_m``, spread along the wall, each aimed at a point of the wall.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np

from pipeline.synth._background import WallLook
from pipeline.synth._camera import Camera, intrinsics, look_at
from pipeline.synth._io import write_json, write_npz
from pipeline.synth._render import make_renderer, render_frame
from pipeline.synth._scene import RenderSpec, SweepSpec
from pipeline.synth._surface import WallSurface

__all__ = ["sweep_cameras", "write_sweep"]


def sweep_cameras(spec: SweepSpec, surface: WallSurface, seed: int) -> list[Camera]:
    """``spec.views`` cameras in front of the wall (seeded), looking at points on it."""
    rng = np.random.default_rng([seed, 707])
    K = intrinsics(spec.width, spec.height, spec.hfov_deg)
    (u0, u1), (v0, v1) = surface.spec.u_range_m, surface.spec.v_range_m
    cams = []
    for k in range(spec.views):
        frac = (k + 0.5) / spec.views
        aim_uv = np.array([[u0 + (u1 - u0) * (0.15 + 0.7 * frac), rng.uniform(v0 + 0.6, min(v1, v0 + 2.6))]])
        aim = surface.to_world(aim_uv)[0]
        n = surface.normal(aim_uv)[0]
        dist = spec.distances_m[k % len(spec.distances_m)]
        side = np.cross([0.0, 1.0, 0.0], n)
        pos = aim + dist * n + rng.uniform(-0.35, 0.35) * dist * side
        pos[1] = rng.uniform(*spec.heights_m)
        R, t = look_at(pos, aim)
        cams.append(Camera(K, R, t, np.zeros(5), (spec.width, spec.height)))
    return cams


def write_sweep(out: Path, spec: SweepSpec, look: WallLook, render: RenderSpec, seed: int) -> list[Path]:
    """Render the sweep into ``out`` (photo_000.jpg ... + sweep.npz + sweep.json); returns the photo paths."""
    out.mkdir(parents=True, exist_ok=True)
    cams = sweep_cameras(spec, look.surface, seed)
    if not cams:
        return []
    renderer = make_renderer(look, None, render, cams[0].K, cams[0].dist, cams[0].size, seed)
    paths = []
    for k, cam in enumerate(cams):
        image = render_frame(renderer, cam, [], np.random.default_rng([seed, 808, k]))
        _ok, buf = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, spec.jpeg_quality])
        path = out / f"photo_{k:03d}.jpg"
        path.write_bytes(buf.tobytes())
        paths.append(path)
    write_npz(out / "sweep.npz", {"K": cams[0].K, "camera_R_world": np.stack([c.R for c in cams]),
                                  "camera_t_world": np.stack([c.t for c in cams])})  # fmt: skip
    write_json(out / "sweep.json", {"photos": [p.name for p in paths], "width": spec.width, "height": spec.height,
                                    "views": len(cams)})  # fmt: skip
    return paths
