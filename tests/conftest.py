"""Test folders keep small helper modules (``fake_stages``, ``wall_helpers``, ``browser``, ...)
imported by name. Test files share basenames across folders, so pytest runs with
``--import-mode=importlib``, which puts no test folder on ``sys.path``: put them there once."""

import sys
from pathlib import Path

for _folder in sorted(p for p in Path(__file__).parent.iterdir() if p.is_dir() and not p.name.startswith(("_", "."))):
    sys.path.insert(0, str(_folder))
