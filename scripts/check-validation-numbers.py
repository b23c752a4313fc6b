#!/usr/bin/env python3
"""Compares the numbers of a paper run with the documented run's, section by section.

    usage: scripts/check-validation-numbers.py REFERENCE NEW

REFERENCE and NEW are outputs of scripts/validation-numbers.sh (the documented run's is
docs/figures/validation-numbers.txt, the run docs/validation.md quotes). Each section ("== name")
of NEW must equal the same section of REFERENCE line for line, except the wall-clock times
("wall_seconds": the machine's, not the model's). A section of REFERENCE that NEW lacks (a run
of fewer scenes) is listed, not an error. Prints what differs and exits 1 if any section does,
0 when every section NEW has agrees.
"""
import re
import sys

WALL = re.compile(r'"wall_seconds": [0-9.eE+-]+')


def sections(path):
    try:
        lines = open(path).read().splitlines()
    except OSError as e:
        sys.exit(f"check-validation-numbers: {path}: {e.strerror}")
    out, name = {}, None
    for line in lines:
        if line.startswith("== "):
            name = line[3:].strip()
            out[name] = []
        elif name is not None and line.strip():
            out[name].append(WALL.sub('"wall_seconds": -', line))
    if not out:
        sys.exit(f"check-validation-numbers: {path}: no sections (not an output of validation-numbers.sh?)")
    return out


def main(argv):
    if len(argv) != 3:
        sys.exit("usage: check-validation-numbers.py REFERENCE NEW")
    ref, new = sections(argv[1]), sections(argv[2])
    differ = 0
    for name, lines in new.items():
        if name not in ref:
            print(f"new section (not in the reference): {name}")
            differ += 1
            continue
        if lines != ref[name]:
            differ += 1
            print(f"differs: {name}")
            for a, b in zip(ref[name], lines):
                if a != b:
                    print(f"  reference: {a}\n  this run:  {b}")
            if len(lines) != len(ref[name]):
                print(f"  {len(ref[name])} lines in the reference, {len(lines)} in this run")
    missing = [name for name in ref if name not in new]
    same = len(new) - differ
    print(f"{same} of {len(new)} sections equal the reference's (wall times aside)"
          + (f"; not in this run: {', '.join(missing)}" if missing else ""))
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
