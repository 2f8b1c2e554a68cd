"""Set-up, README, CI and Dockerfile stay in step."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).parents[1]
REQUIREMENT_FILES = ("requirements.txt", "requirements-sfm.txt", "requirements-dev.txt", "pyproject.toml")


def _readme_commands() -> list[str]:
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```(?:bash|sh)?\n(.*?)```", text, flags=re.S)
    return [line.strip() for block in blocks[:2] for line in block.strip().splitlines()]


def test_readme_starts_with_the_two_commands():
    demo, tests = _readme_commands()[:2]
    assert "scripts/setup.sh" in demo and "climbtime demo" in demo
    assert "scripts/setup.sh" in tests and "pytest" in tests


def test_ci_runs_the_readme_test_command():
    ci = (ROOT / ".ci" / "run").read_text()
    assert _readme_commands()[1].replace("./", "") in ci.replace("./", "")


def test_dockerfile_builds_with_the_setup_script_and_same_requirements():
    docker = (ROOT / "Dockerfile").read_text()
    assert re.search(r"^FROM python:3\.11", docker, flags=re.M)
    assert re.search(r"^RUN \./scripts/setup\.sh", docker, flags=re.M)
    setup = (ROOT / "scripts" / "setup.sh").read_text()
    for needed in REQUIREMENT_FILES:
        assert needed in setup and needed in docker


def test_requirements_are_pinned_and_free_of_torch():
    lines = [
        line.strip()
        for line in (ROOT / "requirements.txt").read_text().splitlines()
        if line.strip() and not line.startswith("#")
    ]
    assert all(re.fullmatch(r"[A-Za-z0-9_.\-]+==[0-9][\w.]*", line) for line in lines), lines
    # torch (multi-GB, pulled by kornia) is used by no stage: keep it out
    assert not any(re.match(r"(torch|kornia)==", line) for line in lines), lines


def _stages(docker: str) -> dict[str, str]:
    """Dockerfile stage name -> its text (from its FROM to the next)."""
    parts = re.split(r"^(?=FROM )", docker, flags=re.M)
    return {re.match(r"FROM \S+ AS (\w+)", part).group(1): part for part in parts if part.startswith("FROM ")}


def test_dockerfile_has_a_runtime_stage_without_dev_tools_and_a_dev_stage():
    docker = (ROOT / "Dockerfile").read_text()
    stages = _stages(docker)
    assert list(stages)[-1] == "runtime", "a plain docker build must give the runtime image"
    runtime, dev = stages["runtime"], stages["dev"]
    assert re.search(r'^ARG SETUP_OPTIONS="--runtime"$', runtime, flags=re.M)
    assert re.search(r"^RUN \./scripts/setup\.sh \$\{SETUP_OPTIONS\}", runtime, flags=re.M)
    assert not re.search(r"^COPY", runtime, flags=re.M), "the runtime stage copies nothing past base's package"
    assert re.search(r"^ENTRYPOINT \[\"climbtime\"\]", runtime, flags=re.M)
    assert re.search(r"^RUN \./scripts/setup\.sh( |$)(?!-)", dev, flags=re.M) and "COPY . ." in dev
    base = stages["base"]
    assert not re.search(r"^COPY (\.|tests|fixtures)( |$)", base, flags=re.M), "base copies only the package"
    ignored = (ROOT / ".dockerignore").read_text().splitlines()
    assert ".venv/" in ignored and "runs/" in ignored, "COPY . . would carry the host's venv and runs"


_FAKE_PYTHON = """#!/usr/bin/env bash
# stands in for python3.11 and the venv's python: records what setup.sh asks of it
case "$1" in
  -c) exit 0 ;;
  -m) if [ "$2" = venv ]; then mkdir -p "$3/bin" && cp "$0" "$3/bin/python"; exit 0; fi ;;
esac
echo "python $*" >> "$SETUP_LOG"
"""


@pytest.fixture()
def setup_sandbox(tmp_path):
    """setup.sh in a copy of the repository's set-up files, with apt, dpkg and Python faked (records)."""
    repo, bin_ = tmp_path / "repo", tmp_path / "bin"
    (repo / "scripts").mkdir(parents=True)
    bin_.mkdir()
    shutil.copy(ROOT / "scripts" / "setup.sh", repo / "scripts" / "setup.sh")
    for name in REQUIREMENT_FILES:
        shutil.copy(ROOT / name, repo / name)
    fakes = {"python3.11": _FAKE_PYTHON, "dpkg-query": "#!/bin/sh\nexit 1\n",
             "apt-get": '#!/bin/sh\necho "apt-get $*" >> "$SETUP_LOG"\n', "sudo": '#!/bin/sh\nexec "$@"\n'}  # fmt: skip
    for name, text in fakes.items():
        (bin_ / name).write_text(text)
        (bin_ / name).chmod(0o755)
    log = tmp_path / "log"

    def run(*options: str) -> tuple[int, list[str]]:
        log.write_text("")
        env = {**os.environ, "PATH": f"{bin_}:{os.environ['PATH']}", "PYTHON": str(bin_ / "python3.11"),
               "SETUP_LOG": str(log)}  # fmt: skip
        done = subprocess.run(["bash", str(repo / "scripts" / "setup.sh"), *options], env=env, capture_output=True,
                              text=True, timeout=60)  # fmt: skip
        return done.returncode, log.read_text().splitlines()

    return run


def _apt(log: list[str]) -> set[str]:
    return {pkg for line in log if line.startswith("apt-get install") for pkg in line.split()[2:] if pkg[0] != "-"}


def _pip_requirements(log: list[str]) -> list[str]:
    return [w for line in log if " -m pip install " in line and " -r " in line for w in line.split() if ".txt" in w]


def test_setup_for_development_installs_the_extra_and_the_dev_tools(setup_sandbox):
    code, log = setup_sandbox()
    assert code == 0
    assert _pip_requirements(log) == ["requirements-dev.txt"]
    assert {"chromium", "libusb-1.0-0"} <= _apt(log) and not any("vulkan" in p for p in _apt(log))
    code, again = setup_sandbox()
    assert code == 0 and _pip_requirements(again) == [], "nothing changed: no reinstall"


def test_setup_runtime_leaves_out_the_dev_tools_and_chromium(setup_sandbox):
    code, log = setup_sandbox("--runtime")
    assert code == 0
    assert _pip_requirements(log) == ["requirements.txt", "requirements-sfm.txt"]
    assert "chromium" not in _apt(log) and {"libusb-1.0-0", "libgl1", "libegl1"} <= _apt(log)


def test_setup_runtime_without_sfm_is_the_runtime_pins_only(setup_sandbox):
    docker = (ROOT / "Dockerfile").read_text()
    assert 'SETUP_OPTIONS="--runtime --without-sfm"' in docker  # the planar image the Dockerfile documents
    code, log = setup_sandbox("--runtime", "--without-sfm")
    assert code == 0
    assert _pip_requirements(log) == ["requirements.txt"] and _apt(log) == set()


@pytest.mark.parametrize("options", [["--without-sfm"], ["--bogus"]])
def test_setup_refuses_options_it_does_not_know_or_that_would_skip_sfm_tests(setup_sandbox, options):
    code, log = setup_sandbox(*options)
    assert code == 2 and log == []
