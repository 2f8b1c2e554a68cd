"""Set-up, README, CI and Dockerfile stay in step."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).parents[1]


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
    for needed in ("requirements.txt", "requirements-dev.txt", "pyproject.toml"):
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
