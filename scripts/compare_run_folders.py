"""Whether two run folders of the same clip computed the same data (issue 20: a speed-up must not
change a stage's numbers).

Usage: .venv/bin/python scripts/compare_run_folders.py RUN_A RUN_B

Compares, for every linked stage, each ``.npz``/``.csv``/``.ply`` file byte for byte and each JSON
file's content without its volatile keys (``pipeline.batch._compare.run_data``: times, dates, the
clip's path), then every other file byte for byte (the report's exports, overlay video, wall image
and plotly.js; ``index.html`` with the date it was made blanked), manifests aside (they hold times
and library versions). Prints one JSON line and exits 1 when anything differs.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import re
import sys
from pathlib import Path

from pipeline.batch._compare import run_data

_DATE = re.compile(rb"\d{4}-\d\d-\d\d \d\d:\d\d UTC")  # when the report page was made


def other_files(run: Path) -> dict[str, str]:
    """SHA-256 of every linked artefact file that ``run_data`` leaves out (manifests aside)."""
    found = {}
    for link in sorted(p for p in Path(run).iterdir() if p.is_symlink()):
        folder = link.resolve()
        for path in sorted(p for p in folder.rglob("*") if p.is_file()):
            if path.suffix in (".npz", ".csv", ".ply", ".json"):
                continue
            content = path.read_bytes()
            if path.name == "index.html":
                content = _DATE.sub(b"<date>", content)
            found[f"{link.name}/{path.relative_to(folder)}"] = hashlib.sha256(content).hexdigest()
    return found


def compare(a: Path, b: Path) -> dict:
    """The names of the data files and other files that differ, or exist in one run only."""
    result = {}
    for kind, read in (("data", run_data), ("files", other_files)):
        left, right = read(a), read(b)
        result[f"{kind}_compared"] = len(set(left) & set(right))
        result[f"{kind}_differ"] = sorted(n for n in set(left) | set(right) if left.get(n) != right.get(n))
    return result


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("run_a", type=Path)
    p.add_argument("run_b", type=Path)
    args = p.parse_args()
    result = compare(args.run_a, args.run_b)
    print(json.dumps({"a": str(args.run_a), "b": str(args.run_b), **result}))
    sys.exit(1 if result["data_differ"] or result["files_differ"] else 0)


if __name__ == "__main__":
    main()
