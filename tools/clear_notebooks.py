"""Clear outputs, execution counts and widget state from notebooks (they are stored cleared).

.venv/bin/python tools/clear_notebooks.py                 # every notebooks/*.ipynb
.venv/bin/python tools/clear_notebooks.py path.ipynb ...  # these files
.venv/bin/python tools/clear_notebooks.py --check         # exit 1 if one has outputs
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import nbformat

ROOT = Path(__file__).resolve().parents[1]


def is_clear(nb: nbformat.NotebookNode) -> bool:
    """True when no code cell has outputs or an execution count and no widget state is stored."""
    for c in nb.cells:
        if c.cell_type == "code" and (c.get("outputs") or c.get("execution_count") is not None):
            return False
    return "widgets" not in nb.metadata


def clear(nb: nbformat.NotebookNode) -> nbformat.NotebookNode:
    """The notebook with outputs, execution counts and widget state removed (in place)."""
    for c in nb.cells:
        if c.cell_type == "code":
            c.outputs = []
            c.execution_count = None
            c.metadata.pop("execution", None)
    nb.metadata.pop("widgets", None)
    return nb


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("paths", nargs="*", type=Path)
    ap.add_argument("--check", action="store_true", help="only report; exit 1 if not clear")
    args = ap.parse_args(argv)
    paths = args.paths or sorted((ROOT / "notebooks").glob("*.ipynb"))
    dirty = []
    for p in paths:
        nb = nbformat.read(p, as_version=4)
        if is_clear(nb):
            continue
        dirty.append(p)
        if not args.check:
            nbformat.write(clear(nb), p)
            print(f"cleared {p}")
    if args.check and dirty:
        print("notebooks with outputs:", ", ".join(str(p) for p in dirty))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
