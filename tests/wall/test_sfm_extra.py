"""The SfM extra (pycolmap, open3d) loads only for an SfM wall; without it an SfM run fails with exit 6."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from pipeline.errors import EXIT_UNAVAILABLE, ExtraNotInstalledError
from pipeline.wall import WallConfig, run_sfm
from pipeline.wall._sfm_extra import SFM_INSTALL, SFM_MODULES

ROOT = Path(__file__).resolve().parents[2]
LOADED = f"import sys; print([m for m in {SFM_MODULES!r} if m in sys.modules])"
# a Python run in which the extra's modules cannot be imported, as if not installed
WITHOUT_EXTRA = "import sys\n" + "".join(f"sys.modules[{m!r}] = None\n" for m in SFM_MODULES)


def _python(code: str, cwd: Path = ROOT) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=cwd, timeout=300)


def test_importing_the_wall_package_and_its_names_loads_no_sfm_library():
    code = (
        "import pipeline.wall as wall, pipeline.stages, pipeline.api, pipeline.cli\n"
        "for name in wall.__all__: getattr(wall, name)\n" + LOADED
    )
    done = _python(code)
    assert done.returncode == 0 and done.stdout.strip() == "[]", done.stdout + done.stderr


def test_a_planar_demo_run_loads_no_sfm_library(tmp_path):
    code = (
        "import sys\nfrom pipeline.cli import main\n"
        f"sys.argv = ['climbtime', '-q', 'demo', '--out', {str(tmp_path / 'demo')!r}]\n"
        "try:\n    main()\nexcept SystemExit as e:\n    assert not e.code, e.code\n" + LOADED
    )
    done = _python(code)
    assert done.returncode == 0 and done.stdout.strip().splitlines()[-1] == "[]", done.stdout + done.stderr
    assert (tmp_path / "demo" / "report" / "index.html").is_file()


@pytest.mark.parametrize("missing", SFM_MODULES)
def test_sfm_without_the_extra_says_how_to_install_it_before_writing(monkeypatch, tmp_path, missing):
    monkeypatch.setitem(sys.modules, missing, None)  # import raises ModuleNotFoundError, as if not installed
    out = tmp_path / "model"
    with pytest.raises(ExtraNotInstalledError) as caught:
        run_sfm(tmp_path, out, WallConfig().sfm)
    assert caught.value.exit_code == EXIT_UNAVAILABLE == 6
    message = str(caught.value)
    assert missing in message and SFM_INSTALL in message and "climbtime[sfm]" in message
    assert not out.exists()


def test_the_cli_exits_6_naming_the_extra(tmp_path):
    code = (
        WITHOUT_EXTRA + "from pipeline.cli import main\n"
        f"sys.argv = ['climbtime', 'wall', 'sfm', {str(tmp_path)!r}, '--out', {str(tmp_path / 'model')!r}]\n"
        "main()\n"
    )
    done = _python(code)
    assert done.returncode == 6, done.stdout + done.stderr
    said = " ".join((done.stdout + done.stderr).split())  # rich wraps long lines
    assert "pip install 'climbtime[sfm]'" in said and "Traceback" not in said, said


def test_an_sfm_wall_run_exits_6_at_the_wall_stage_and_leaves_no_wall_artefact(tmp_path):
    """``climbtime run`` with ``type: sfm`` in its wall file on the demo clip, without the extra (video and pose2d
    run first: the wall stage is where the extra is first needed)."""
    wall = tmp_path / "wall.yaml"
    wall.write_text("type: sfm\n")
    demo = ROOT / "pipeline" / "demo"
    argv = ["climbtime", "-q", "run", str(demo / "clip.mp4"), "--wall", str(wall), "--climber",
            str(demo / "climber.yaml"), "--out", str(tmp_path / "run")]  # fmt: skip
    done = _python(WITHOUT_EXTRA + f"from pipeline.cli import main\nsys.argv = {argv!r}\nmain()\n")
    assert done.returncode == 6, done.stdout + done.stderr
    assert "climbtime[sfm]" in " ".join((done.stdout + done.stderr).split())
    run = tmp_path / "run"
    assert not (run / "wall").exists() and not list(run.glob(".cache/wall/*")), "the wall stage left an artefact"
