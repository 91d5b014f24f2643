#!/usr/bin/env python3
"""No merge-conflict markers in the sources, docs and examples: a merge once
committed ARCHITECTURE.md with its markers, and nothing else would notice.

usage: conflict_markers_test.py <repo root>"""
import os
import re
import sys

MARKER = re.compile(r"^(<<<<<<< |>>>>>>> |=======$)", re.M)
SKIP_DIRS = {".git", "build", "out"}
TEXT = (".cpp", ".hpp", ".h", ".py", ".sh", ".md", ".toml", ".txt", ".cmake", ".csv", ".json", ".in")


def main(root):
    found = []
    for d, dirs, files in os.walk(root):
        dirs[:] = [x for x in dirs if x not in SKIP_DIRS and not x.startswith("build")]
        for name in files:
            if not (name.endswith(TEXT) or name in ("Makefile", "run")):
                continue
            path = os.path.join(d, name)
            try:
                with open(path, encoding="utf-8", errors="replace") as f:
                    text = f.read()
            except OSError:
                continue
            for m in MARKER.finditer(text):
                found.append(f"{os.path.relpath(path, root)}:{text.count(chr(10), 0, m.start()) + 1}: {m.group(0)}")
    for line in found:
        print(line)
    print(f"conflict markers: {len(found)}")
    return 1 if found else 0


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1]))
