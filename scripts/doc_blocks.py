#!/usr/bin/python3
"""Generated blocks in the docs: a table a report writes, carried verbatim by README.md or
docs/results.md, so that the text a reader sees is the report's own bytes.

A block is the lines between

    <!-- generated from docs/results/study/headline.md -->
    ...
    <!-- end generated -->

(the path relative to the repository root). Without --check, each block is replaced by its file's
current content; with --check, nothing is written and the exit status is 1 when a block differs
from its file (each named on one line). Exit 2: an unterminated block, a nested one, or a missing
file. Usage:
  scripts/doc_blocks.py [--check] [--root DIR] [FILE.md ...]   # default: README.md docs/results.md
"""
import argparse
import os
import re
import sys
from pathlib import Path

START = re.compile(r"^<!-- generated from (\S+) -->$")
END = "<!-- end generated -->"


class BlockError(Exception):
    pass


def fill(text, read, where):
    """text with every block replaced by read(path); the list of paths whose block changed."""
    lines = text.split("\n")
    out, changed, i = [], [], 0
    while i < len(lines):
        m = START.match(lines[i])
        if lines[i] == END:
            raise BlockError(f"{where}:{i + 1}: '{END}' without a block to end")
        out.append(lines[i])
        i += 1
        if not m:
            continue
        start = i
        while i < len(lines) and lines[i] != END:
            if START.match(lines[i]):
                raise BlockError(f"{where}:{i + 1}: a block inside the block of line {start}")
            i += 1
        if i == len(lines):
            raise BlockError(f"{where}:{start}: the block of {m.group(1)} has no '{END}'")
        new = read(m.group(1)).rstrip("\n").split("\n")
        if lines[start:i] != new:
            changed.append(m.group(1))
        out.extend(new)
        out.append(END)
        i += 1
    return "\n".join(out), changed


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("files", nargs="*", help="markdown files (default: README.md docs/results.md)")
    p.add_argument("--check", action="store_true", help="report blocks that differ; write nothing")
    p.add_argument("--root", default=str(Path(__file__).resolve().parent.parent))
    args = p.parse_args()
    root = Path(args.root)
    files = [Path(f) for f in args.files] or [root / "README.md", root / "docs" / "results.md"]

    def read(rel):
        path = root / rel
        if not path.is_file():
            raise BlockError(f"a block names {rel}, which is not a file under {root}")
        return path.read_text()

    stale = []
    try:
        updates = []
        for f in files:
            text = f.read_text()
            new, changed = fill(text, read, f)
            stale += [(f, rel) for rel in changed]
            if new != text:
                updates.append((f, new))
    except (BlockError, OSError) as e:
        print(f"doc_blocks: {e}", file=sys.stderr)
        return 2
    if args.check:
        for f, rel in stale:
            print(f"doc_blocks: {f}: the block of {rel} differs from the file "
                  "(scripts/doc_blocks.py rewrites it)", file=sys.stderr)
        return 1 if stale else 0
    for f, new in updates:  # only after every file parsed, each replaced whole: nothing half-updated
        tmp = f.with_name(f".{f.name}.doc_blocks.tmp")
        tmp.write_text(new)
        os.replace(tmp, f)
    for f, rel in stale:
        print(f"doc_blocks: {f}: the block of {rel} updated")
    return 0


if __name__ == "__main__":
    sys.exit(main())
