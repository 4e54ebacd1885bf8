#!/usr/bin/python3
"""Compare two sweep or run folders value by value: are the results of two builds the same?

  scripts/compare_runs.py OLD NEW

Reads every checkpoint (CBOR), JSON, JSONL, CSV and YAML file under OLD and its namesake under
NEW, and compares what they hold except what differs between builds or machines by design: wall
times and rates, the source revision and version lines, absolute paths, the file hashes and
checksums that cover a revision, the lock and run-identity files. Prints the number of files
compared and each file that differs with the first differing keys; exits 1 if any differs or is
missing from NEW, 2 on bad input. Needs python3-cbor2.
"""

import csv
import io
import json
import sys
from pathlib import Path

import cbor2

# keys whose values differ between two builds or machines with the same results: a key is volatile
# when one of its underscore-separated words is (wall_seconds, source_revision, parent_hash), so
# update_norm or episodes_per_candidate are compared
VOLATILE_WORDS = {"wall", "seconds", "second", "revision", "path", "hash", "checksum", "host",
                  "pid", "started"}


def volatile(key):
    return any(word in VOLATILE_WORDS for word in str(key).lower().split("_"))


SUFFIXES = (".ckpt", ".json", ".jsonl", ".csv", ".yaml")
SKIP_FILES = {"run.lock", "tdes-run.json", "builds.log"}


def clean(value, roots):
    if isinstance(value, dict):
        return {k: clean(v, roots) for k, v in value.items() if not volatile(k)}
    if isinstance(value, list):
        return [clean(v, roots) for v in value]
    if isinstance(value, str):
        for root in roots:
            value = value.replace(root, "<run>")
    return value


def load(path, roots):
    data = path.read_bytes()
    if path.suffix == ".ckpt":
        return clean(cbor2.loads(data), roots)
    text = data.decode()
    if path.suffix == ".json":
        return clean(json.loads(text), roots)
    if path.suffix == ".jsonl":
        return [clean(json.loads(line), roots) for line in text.splitlines() if line.strip()]
    if path.suffix == ".csv":
        rows = list(csv.DictReader(io.StringIO(text)))
        return [clean(row, roots) for row in rows]
    return clean(text, roots)


def differing_keys(a, b, prefix=""):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b), key=str):
            if a.get(k) != b.get(k):
                yield from differing_keys(a.get(k), b.get(k), f"{prefix}/{k}")
    elif isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b)):
            if x != y:
                yield from differing_keys(x, y, f"{prefix}[{i}]")
    elif a != b:
        yield prefix or "(whole file)"


def main(argv):
    if len(argv) != 3:
        print("usage: compare_runs.py OLD NEW", file=sys.stderr)
        return 2
    old, new = Path(argv[1]), Path(argv[2])
    for d in (old, new):
        if not d.is_dir():
            print(f"compare_runs: {d} is not a folder", file=sys.stderr)
            return 2
    roots = [str(old.resolve()), str(new.resolve()), str(old), str(new)]
    compared, bad = 0, []
    for p in sorted(old.rglob("*")):
        if not p.is_file() or p.suffix not in SUFFIXES or p.name in SKIP_FILES:
            continue
        q = new / p.relative_to(old)
        compared += 1
        if not q.is_file():
            bad.append((p.relative_to(old), ["missing from NEW"]))
            continue
        try:
            a, b = load(p, roots), load(q, roots)
        except (ValueError, UnicodeDecodeError, cbor2.CBORDecodeError) as e:
            print(f"compare_runs: cannot read {p} or {q}: {e}", file=sys.stderr)
            return 2
        if a != b:
            bad.append((p.relative_to(old), list(differing_keys(a, b))[:5]))
    print(f"{compared} files compared (wall times, revisions, paths and revision-covering hashes "
          f"excepted): {len(bad)} differ")
    for path, keys in bad:
        print(f"  {path}: {', '.join(keys)}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
