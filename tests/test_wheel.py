"""The package as a user installs it (issue 19): the built wheel, in a fresh virtual environment
without the SfM extra, runs ``climbtime demo`` from another folder (the demo clip and configs ship as
package data), and an SfM command there says which extra to install (exit code 6)."""

from __future__ import annotations

import subprocess
import sys
import sysconfig
from importlib import metadata
from pathlib import Path

from pipeline.wall._sfm_extra import SFM_INSTALL, SFM_MODULES

ROOT = Path(__file__).resolve().parents[1]
# Distributions of this environment that the new one must not see: the extra, and this checkout's
# own editable install (the wheel is the only climbtime there).
HIDDEN = (*SFM_MODULES, "climbtime")


def _site_without(hidden: tuple[str, ...], farm: Path) -> Path:
    """A folder of links to this environment's site-packages entries, less every file of ``hidden``."""
    site = Path(sysconfig.get_path("purelib"))
    left_out = set()
    for name in hidden:
        try:
            files = metadata.distribution(name).files or ()
        except metadata.PackageNotFoundError:
            continue
        left_out |= {Path(f).parts[0] for f in files if Path(f).parts[0] != ".."}
    farm.mkdir()
    for entry in site.iterdir():
        if entry.name not in left_out:
            (farm / entry.name).symlink_to(entry)
    return farm


def _in_venv(venv: Path, *args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([str(venv / "bin" / args[0]), *args[1:]], cwd=cwd, capture_output=True, text=True,
                          timeout=600)  # fmt: skip


def test_the_built_wheel_runs_the_demo_from_anywhere_without_the_sfm_extra(tmp_path):
    wheels = tmp_path / "wheels"
    subprocess.run([sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "-w", str(wheels), str(ROOT)], check=True,
                   capture_output=True, timeout=600)  # fmt: skip
    (wheel,) = wheels.glob("climbtime-*.whl")
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
    purelib = "import sysconfig; print(sysconfig.get_path('purelib'))"
    site = Path(subprocess.run([str(venv / "bin" / "python"), "-c", purelib], check=True, capture_output=True,
                               text=True).stdout.strip())  # fmt: skip
    # the declared dependencies come from this environment (no index here), added after the new one's
    # own packages, less the SfM extra and this checkout's editable install
    deps = _site_without(HIDDEN, tmp_path / "deps")
    (site / "deps.pth").write_text(f"import site; site.addsitedir({str(deps)!r})\n")
    subprocess.run([str(venv / "bin" / "pip"), "install", "-q", "--no-deps", "--no-index", str(wheel)], check=True,
                   capture_output=True, timeout=300)  # fmt: skip
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()

    probe = f"""
import importlib.util, pipeline
from importlib import metadata
print(pipeline.__file__)
print([m for m in {SFM_MODULES!r} if importlib.util.find_spec(m)])
requires = [r.split(";") for r in metadata.requires("climbtime")]
missing = []
for name in (r[0].strip() for r in requires if len(r) == 1):
    try:
        metadata.version(name)
    except metadata.PackageNotFoundError:
        missing.append(name)
print(missing)
print(sorted(r[0].strip() for r in requires if len(r) == 2 and 'extra == "sfm"' in r[1]))
"""
    where, extra_found, missing, sfm_extra = _in_venv(venv, "python", "-c", probe, cwd=elsewhere).stdout.splitlines()
    assert where.startswith(str(site)), where  # the wheel's package, not this checkout
    assert extra_found == "[]", f"the SfM extra is importable in the fresh environment: {extra_found}"
    assert missing == "[]", f"declared by the wheel, not installed: {missing}"
    assert sfm_extra == str(sorted(SFM_MODULES)), sfm_extra  # the wheel declares the extra

    demo = _in_venv(venv, "climbtime", "-q", "demo", "--out", "D", cwd=elsewhere)
    assert demo.returncode == 0, demo.stderr
    assert (elsewhere / "D" / "report" / "index.html").is_file()

    sfm = _in_venv(venv, "climbtime", "wall", "sfm", str(elsewhere / "D"), "--out", "M", cwd=elsewhere)
    said = " ".join((sfm.stdout + sfm.stderr).split())
    assert sfm.returncode == 6 and SFM_INSTALL in said, said
    assert not (elsewhere / "M").exists()
