"""``climbtime wall frame``: writes the frame with a pixel grid and says which frame it is."""

from __future__ import annotations

import cv2
import numpy as np
from typer.testing import CliRunner
from wall_helpers import write_clip

from pipeline.cli import app

runner = CliRunner()


def test_wall_frame_writes_a_grid_png(tmp_path):
    clip = tmp_path / "c.mp4"
    write_clip(clip, [np.full((48, 64, 3), 40 * k, np.uint8) for k in range(5)], fps=25)
    out = tmp_path / "f.png"
    result = runner.invoke(app, ["wall", "frame", str(clip), "--at", "0.08", "--out", str(out), "--zoom", "3"])
    assert result.exit_code == 0, result.output
    assert "frame 2" in result.output and "{2: [x, y]}" in result.output
    image = cv2.imread(str(out))
    assert image.shape == (144, 192, 3)


def test_wall_frame_errors(tmp_path):
    clip = tmp_path / "c.mp4"
    write_clip(clip, [np.zeros((48, 64, 3), np.uint8)] * 3, fps=25)
    result = runner.invoke(app, ["wall", "frame", str(clip), "--at", "5"])
    assert result.exit_code != 0 and "outside the clip" in str(result.exception)
    result = runner.invoke(app, ["wall", "frame", str(clip), "--at", "0", "--crop", "1,2,3"])
    assert "four integers" in str(result.exception)


def test_wall_help():
    result = runner.invoke(app, ["wall", "--help"])
    assert result.exit_code == 0 and "frame" in result.output
