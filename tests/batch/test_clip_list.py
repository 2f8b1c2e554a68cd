"""The clips of a batch: a CSV list with per-clip inputs, run folder names, and its errors."""

from __future__ import annotations

from pathlib import Path

import pytest

from pipeline.batch import UsageError, clip_jobs, read_clip_list
from pipeline.errors import InputError


def test_a_list_resolves_paths_against_its_folder_and_falls_back_to_the_defaults(tmp_path):
    (tmp_path / "lists").mkdir()
    listing = tmp_path / "lists" / "clips.csv"
    listing.write_text("clip,climber,config\nmon/a.mp4,anna.yaml,\n/abs/b.mp4,,../fast.yaml\n")
    default_wall = tmp_path / "wall.yaml"
    jobs = clip_jobs([Path("c.mp4")], clip_list=listing, wall=default_wall, climber=tmp_path / "me.yaml")
    assert [j.name for j in jobs] == ["c", "a", "b"]
    assert jobs[0].clip == Path("c.mp4").resolve() and jobs[0].climber == tmp_path / "me.yaml"
    assert jobs[1].clip == tmp_path / "lists" / "mon" / "a.mp4" and jobs[1].climber == tmp_path / "lists" / "anna.yaml"
    assert jobs[2].clip == Path("/abs/b.mp4") and jobs[2].config == tmp_path / "fast.yaml"
    assert {j.wall for j in jobs} == {default_wall} and jobs[2].climber == tmp_path / "me.yaml"


def test_repeated_clip_names_get_numbered_folders_and_a_named_row_keeps_its_name(tmp_path):
    listing = tmp_path / "clips.csv"
    listing.write_text("clip,name\nx/clip.mp4,\ny/clip.mp4,\nz/clip.mp4,clip\n")
    assert [j.name for j in clip_jobs([], clip_list=listing)] == ["clip-2", "clip-3", "clip"]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("video,wall\na.mp4,w.yaml\n", "no 'clip' column"),
        ("clip,mass\na.mp4,60\n", "unknown column(s) ['mass']"),
        ("clip,wall\n,w.yaml\n", "line 2: no clip"),
        ("clip\n", "has no rows"),
        ("clip,name\na.mp4,../up\n", "run folder name '../up'"),
        ("clip,name\na.mp4,same\nb.mp4,same\n", "names a run folder twice (['same'])"),
        ("clip\na.mp4,extra\n", "more cells than columns"),
    ],
)
def test_a_bad_list_is_a_clear_input_error(tmp_path, text, message):
    listing = tmp_path / "clips.csv"
    listing.write_text(text)
    with pytest.raises(InputError) as caught:
        clip_jobs([], clip_list=listing)
    assert message in str(caught.value) and caught.value.exit_code == 3


def test_no_clips_at_all_and_a_missing_list_are_errors(tmp_path):
    with pytest.raises(UsageError, match="no clips") as caught:
        clip_jobs([])
    assert caught.value.exit_code == 2
    with pytest.raises(InputError, match="clip list not found"):
        read_clip_list(tmp_path / "nope.csv")
