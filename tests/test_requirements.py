"""Declared dependencies and imports agree (issue 19): requirements.txt lists nothing that pipeline/ does
not import, everything pipeline/ imports is declared, and the SfM extra is imported only on demand."""

from __future__ import annotations

import ast
import re
import sys
import tomllib
from importlib import metadata, util
from pathlib import Path

import pytest

from pipeline.runner._execute import _LIBRARIES
from pipeline.wall._sfm_extra import SFM_MODULES

ROOT = Path(__file__).resolve().parents[1]
# Distribution -> import name, where that is not the distribution's name lower-cased with "-" as "_".
IMPORT_NAMES = {"opencv-contrib-python-headless": "cv2", "pin": "pinocchio", "PyYAML": "yaml"}
# Scripts run in a throw-away environment that their own shell script sets up and pins.
THROWAWAY = {"scripts/convert_pose_model.py": "scripts/convert_pose_model.sh"}


def _pins(file: str) -> dict[str, str]:
    """Distribution name -> pinned version of a requirements file (``-r`` lines and comments skipped)."""
    pins = {}
    for line in (ROOT / file).read_text().splitlines():
        line = line.split("#")[0].strip()
        if line and not line.startswith("-r"):
            name, version = line.split("==")
            pins[name] = version
    return pins


def _import_name(distribution: str) -> str:
    return IMPORT_NAMES.get(distribution, distribution.lower().replace("-", "_"))


def _imports(folder: str) -> dict[str, set[str]]:
    """Absolute top-level module names imported anywhere in ``folder``'s .py files -> the files."""
    found: dict[str, set[str]] = {}
    for path in sorted((ROOT / folder).rglob("*.py")):
        for node in ast.walk(ast.parse(path.read_text(), filename=str(path))):
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            else:
                continue
            for name in names:
                found.setdefault(name.split(".")[0], set()).add(str(path.relative_to(ROOT)))
    return found


def _third_party(imports: dict[str, set[str]]) -> dict[str, set[str]]:
    own = {"pipeline", "__future__"}
    return {name: files for name, files in imports.items() if name not in sys.stdlib_module_names and name not in own}


RUNTIME, SFM, DEV = _pins("requirements.txt"), _pins("requirements-sfm.txt"), _pins("requirements-dev.txt")


def test_every_runtime_requirement_is_imported_by_the_package():
    imported = _imports("pipeline")
    unused = [name for name in RUNTIME if _import_name(name) not in imported]
    assert not unused, f"requirements.txt pins {unused}, which nothing in pipeline/ imports: drop them"


def test_every_sfm_extra_requirement_is_the_module_its_loader_imports():
    assert sorted(_import_name(name) for name in SFM) == sorted(SFM_MODULES)


def test_every_third_party_import_of_the_package_is_declared():
    declared = {_import_name(name) for name in {**RUNTIME, **SFM}}
    undeclared = {name: sorted(files) for name, files in _third_party(_imports("pipeline")).items()
                  if name not in declared}  # fmt: skip
    assert not undeclared, f"imported by pipeline/ but in no requirements file: {undeclared}"


def test_scripts_and_tests_import_only_declared_packages():
    declared = {_import_name(name) for name in {**RUNTIME, **SFM, **DEV}}
    declared |= {p.stem for folder in ("tests", "scripts") for p in (ROOT / folder).rglob("*.py")}  # helpers
    imports: dict[str, set[str]] = {}
    for folder in ("scripts", "tests"):
        for name, files in _third_party(_imports(folder)).items():
            imports.setdefault(name, set()).update(files)
    undeclared = {}
    for name, files in imports.items():
        if name in declared:
            continue
        for script in files & set(THROWAWAY):
            assert re.search(rf"\b{name}(-cpu)?==", (ROOT / THROWAWAY[script]).read_text()), (script, name)
        if files - set(THROWAWAY):
            undeclared[name] = sorted(files - set(THROWAWAY))
    assert not undeclared, f"imported by scripts/ or tests/ but in no requirements file: {undeclared}"


def test_the_sfm_extra_is_never_imported_at_module_level():
    """pycolmap and open3d come only through ``pipeline.wall._sfm_extra.sfm_module`` (its error names the
    extra); a plain import is allowed only under ``if TYPE_CHECKING:`` (annotations)."""
    offenders = []
    for path in sorted((ROOT / "pipeline").rglob("*.py")):
        tree = ast.parse(path.read_text())
        typing_only = {
            id(n)
            for node in ast.walk(tree)
            if isinstance(node, ast.If) and ast.unparse(node.test) in ("TYPE_CHECKING", "typing.TYPE_CHECKING")
            for n in ast.walk(node)
        }
        for node in ast.walk(tree):
            if isinstance(node, ast.Import | ast.ImportFrom) and id(node) not in typing_only:
                names = [a.name for a in node.names] if isinstance(node, ast.Import) else [node.module or ""]
                if any(name.split(".")[0] in SFM_MODULES for name in names):
                    offenders.append(f"{path.relative_to(ROOT)}:{node.lineno}")
    assert not offenders, offenders


def test_pyproject_declares_the_same_names_as_the_requirement_files():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    assert sorted(project["dependencies"]) == sorted(RUNTIME)
    assert sorted(project["optional-dependencies"]["sfm"]) == sorted(SFM)


def test_development_installs_the_runtime_and_the_sfm_extra():
    lines = (ROOT / "requirements-dev.txt").read_text().splitlines()
    assert "-r requirements.txt" in lines and "-r requirements-sfm.txt" in lines
    assert not set(DEV) & (set(RUNTIME) | set(SFM)), "a package pinned twice"


def test_the_run_manifest_records_declared_libraries_only():
    assert set(_LIBRARIES) <= set(RUNTIME) | set(SFM), set(_LIBRARIES) - set(RUNTIME) - set(SFM)


@pytest.mark.parametrize("distribution", sorted({**RUNTIME, **SFM}))
def test_each_import_name_belongs_to_its_distribution(distribution):
    """The distribution -> import name map is checked against the installed files (where installed)."""
    try:
        dist = metadata.distribution(distribution)
    except metadata.PackageNotFoundError:
        pytest.skip(f"{distribution} is not installed here")
    spec = util.find_spec(_import_name(distribution))
    assert spec is not None and spec.origin, _import_name(distribution)
    origin = Path(spec.origin).resolve()
    files = {Path(dist.locate_file(f)).resolve() for f in dist.files or ()}
    assert origin in files, f"{_import_name(distribution)} ({origin}) is not a file of {distribution}"
    assert re.fullmatch(r"[0-9][\w.]*", {**RUNTIME, **SFM}[distribution])
