#!/usr/bin/env python3
"""Compares two output trees of the workflow (workflow/Snakefile) file by file.

    usage: scripts/compare-outputs.py A B

Every result file of A must be in B with the same content, and B must have no result file that A
lacks. What may differ, and is left out: what a run measures of its machine (CSV columns of CPU
and wall seconds and of memory; stats.json's and run.json's times, pids and hosts; point.txt,
the record of a point's resources; a benchmark script's script.done, time_*.txt and log_*.txt),
the logs, the charts (drawn from those columns), and each
tree's own path, which is replaced by <OUT> before comparing. Exit 0 when they agree, 1 with the
differences listed, 2 on bad arguments.
"""
import csv
import io
import json
import os
import sys

SKIP_NAMES = {"log.txt", "point.txt", ".snakemake_timestamp", "script.done"}
# A benchmark script's own records of each run: /usr/bin/time's output and the run's log.
SKIP_PREFIXES = ("time_", "log_")
SKIP_DIRS = {"logs"}
SKIP_SUFFIXES = (".png", ".svg")
# CSV columns that measure the machine, not the model.
MACHINE_WORDS = ("cpu", "wall", "rss", "seconds")
# stats.json / run.json keys of the same kind.
MACHINE_KEYS = {"wall_seconds", "cpu_seconds", "pid", "started", "updated", "host", "peak_rss_kb"}


def result_files(root):
    out = set()
    for d, dirs, files in os.walk(root):
        dirs[:] = [x for x in dirs if os.path.relpath(os.path.join(d, x), root) not in SKIP_DIRS]
        for f in files:
            if f in SKIP_NAMES or f.endswith(SKIP_SUFFIXES) or (f.startswith(SKIP_PREFIXES) and f.endswith(".txt")):
                continue
            out.add(os.path.relpath(os.path.join(d, f), root))
    return out


def machine_column(name):
    n = name.lower()
    return any(w in n for w in MACHINE_WORDS)


def normal_csv(text):
    rows = list(csv.reader(io.StringIO(text)))
    header = None
    keep = None
    out = []
    for row in rows:
        if row and row[0].startswith("#"):
            out.append(row)
            continue
        if header is None:
            header = row
            keep = [k for k, name in enumerate(row) if not machine_column(name)]
        out.append([row[k] for k in keep if k < len(row)])
    return out


def drop_machine_keys(value):
    if isinstance(value, dict):
        return {k: drop_machine_keys(v) for k, v in value.items() if k not in MACHINE_KEYS and "seconds" not in k}
    if isinstance(value, list):
        return [drop_machine_keys(v) for v in value]
    return value


def content(path, root):
    with open(path, "rb") as f:
        data = f.read()
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError:
        return data
    text = text.replace(os.path.abspath(root), "<OUT>").replace(root.rstrip("/"), "<OUT>")
    if path.endswith(".csv"):
        return normal_csv(text)
    if path.endswith(".json"):
        try:
            return drop_machine_keys(json.loads(text))
        except ValueError:
            return text
    return text


def main(argv):
    if len(argv) != 3 or not all(os.path.isdir(a) for a in argv[1:]):
        print("usage: compare-outputs.py A B (two output directories of the workflow)", file=sys.stderr)
        return 2
    a, b = argv[1], argv[2]
    fa, fb = result_files(a), result_files(b)
    problems = [f"only in {a}: {f}" for f in sorted(fa - fb)] + [f"only in {b}: {f}" for f in sorted(fb - fa)]
    for f in sorted(fa & fb):
        if content(os.path.join(a, f), a) != content(os.path.join(b, f), b):
            problems.append(f"differs: {f}")
    if problems:
        print("\n".join(problems))
        print(f"compare-outputs: {len(problems)} differences between {a} and {b} ({len(fa)} and {len(fb)} result files)")
        return 1
    print(f"compare-outputs: {a} and {b} agree on all {len(fa)} result files")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
