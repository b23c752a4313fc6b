#!/usr/bin/env python3
"""Markdown tables of benchmark studies, from the CSV files `wetgrain bench` writes.

    usage: scripts/bench-summary.py STUDY_DIR...

For each study directory (OUT/bench/<study>/, as the workflow or scripts/bench-all.sh leaves it)
prints its command (the CSV's first comment line) and one row per point of its
work_precision.csv or stability.csv: integrator, setting, status, error against the study's
reference, CPU seconds, steps, and for CVODE and IDA the events and KLU factorisations. The
numbers are printed as the CSV has them, rounded to three significant digits.
"""
import csv
import math
import os
import sys


def fail(message):
    sys.exit(f"bench-summary: {message}")


def short(value):
    try:
        x = float(value)
    except (TypeError, ValueError):
        return value or "—"
    if math.isnan(x):
        return "—"
    if x == int(x) and abs(x) < 1e9:
        return str(int(x))  # counts
    return f"{x:.3g}"


def table(path):
    with open(path) as f:
        lines = f.read().splitlines()
    comments = [l[2:] for l in lines if l.startswith("# ")]
    rows = list(csv.DictReader(l for l in lines if not l.startswith("#")))
    if not rows:
        fail(f"{path}: no rows")
    columns = [("integrator", "integrator"), ("setting", "setting"), ("status", "status"),
               ("error", "error"), ("cpu_seconds", "CPU s"), ("steps", "steps"),
               ("events", "events"), ("klu_factorisations", "factorisations"),
               ("energy_growth", "energy growth"), ("time_to_blowup", "blow-up at s")]
    present = [(k, name) for k, name in columns if k in rows[0]]
    out = []
    if comments:
        out.append(f"`{comments[0]}`")
        out.extend(f"{c}" for c in comments[1:3])
        out.append("")
    out.append("| " + " | ".join(name for _, name in present) + " |")
    out.append("|" + "---|" * len(present))
    for r in rows:
        cells = [r[k] if k in ("integrator", "setting", "status") else short(r[k]) for k, _ in present]
        out.append("| " + " | ".join(c.replace("|", "/") for c in cells) + " |")
    return out


def main(argv):
    if len(argv) < 2:
        fail("usage: bench-summary.py STUDY_DIR...")
    for d in argv[1:]:
        found = [os.path.join(d, f) for f in ("work_precision.csv", "stability.csv") if os.path.isfile(os.path.join(d, f))]
        if not found:
            fail(f"{d}: no work_precision.csv or stability.csv (not a collected study?)")
        print(f"### {os.path.basename(os.path.normpath(d))}\n")
        for path in found:
            print("\n".join(table(path)))
            print()


if __name__ == "__main__":
    main(sys.argv)
