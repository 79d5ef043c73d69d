"""The rooms of the code and the arrows between them, read from the real imports, written
into docs/architecture.md between its two ``rooms`` markers.

A room is a package (a folder with ``__init__.py``) of bench/ or firmware_emulators/, without
its sub-packages; a module directly in bench/ or firmware_emulators/ is a room of its own (the
ground floor, ``bench.errors``, and the top, ``bench.pytest_plugin``, live side by side there).
An arrow A -> B means a module of A imports one of B (at the top of a module
or inside a function: both are dependencies). Run it after moving code:

    python docs/make_rooms.py           # rewrite the section
    python docs/make_rooms.py --check   # exit 1 if the section is not what the code says
"""

from __future__ import annotations

import argparse
import ast
import sys
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("bench", "firmware_emulators")
DOC = ROOT / "docs" / "architecture.md"
BEGIN, END = "<!-- rooms: begin (python docs/make_rooms.py) -->", "<!-- rooms: end -->"


def room_of(module: str, rooms: set[str]) -> str | None:
    """The deepest room that holds ``module`` (a dotted name), None outside the packages."""
    parts = module.split(".")
    for n in range(len(parts), 0, -1):
        if ".".join(parts[:n]) in rooms:
            return ".".join(parts[:n])
    return None


def modules() -> dict[str, Path]:
    found = {}
    for package in PACKAGES:
        for path in sorted((ROOT / package).rglob("*.py")):
            dotted = ".".join(path.relative_to(ROOT).with_suffix("").parts)
            found[dotted.removesuffix(".__init__")] = path
    return found


def imports(path: Path, dotted: str) -> set[str]:
    names = set()
    package = dotted if path.name == "__init__.py" else dotted.rpartition(".")[0]
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                base = ".".join(package.split(".")[:len(package.split(".")) - node.level + 1]
                                + ([base] if base else []))
            names.add(base)
            names.update(f"{base}.{alias.name}" for alias in node.names)
    return names


def graph() -> tuple[dict[str, int], dict[str, set[str]]]:
    """Each room's number of modules, and the rooms each imports (both change only when the
    house does, not with every edit)."""
    found = modules()
    rooms = {m for m, p in found.items() if p.name == "__init__.py" and m not in PACKAGES}
    rooms |= {m for m, p in found.items() if p.parent.name in PACKAGES
              and p.parent.parent == ROOT and p.name not in ("__init__.py", "__main__.py")}
    size: dict[str, int] = defaultdict(int)
    arrows: dict[str, set[str]] = defaultdict(set)
    for dotted, path in found.items():
        room = room_of(dotted, rooms)
        if room is None:  # bench/__init__.py, __main__.py: the package's door, not a room
            continue
        size[room] += path.name != "__init__.py"
        for name in imports(path, dotted):
            target = room_of(name, rooms)
            if target is not None and target != room:
                arrows[room].add(target)
    return dict(size), {room: arrows.get(room, set()) for room in size}


def section() -> str:
    size, arrows = graph()
    lines = [BEGIN, "", "| room | modules | imports |", "|---|---:|---|"]
    for room in sorted(size):
        targets = ", ".join(sorted(arrows[room])) or "-"
        lines.append(f"| `{room}` | {size[room]} | {targets} |")
    lines += ["", END]
    return "\n".join(lines)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="only say whether it is current")
    args = parser.parse_args()
    text = DOC.read_text()
    if BEGIN not in text or END not in text:
        print(f"{DOC}: no rooms markers", file=sys.stderr)
        return 2
    head, rest = text.split(BEGIN, 1)
    tail = rest.split(END, 1)[1]
    new = head + section() + tail
    if args.check:
        if new != text:
            print(f"{DOC}: the rooms section is not what the imports say; run "
                  "python docs/make_rooms.py", file=sys.stderr)
            return 1
        return 0
    DOC.write_text(new)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
