#!/usr/bin/env python3
"""The force network as the paper's force figures draw it (Figures 13 and 16), from a run's snapshots.

    usage: scripts/force-network.py RUN_DIR [T ...]

For each time T (seconds; default every snapshot) takes the run's last contact snapshot at or
before T (snapshot.pvd, the snapshot_contacts_*.vtp files) and prints the time, the solid contacts,
the largest total contact force |(N, T)| and how many solid contacts carry more than 15 % of it:
the contacts the paper's Figures 13 and 16 draw ("only forces larger than 15 per cent of the
maximum are plotted"), as the run's forces_*.svg do. The same measure as the time series' column
negative_drawn_fraction counts from (src/model/measures.cpp).
"""
import math
import os
import re
import sys

DRAWN_FRACTION = 0.15


def fail(message):
    sys.exit(f"force-network: {message}")


def snapshots(run):
    pvd = os.path.join(run, "snapshot.pvd")
    if not os.path.isfile(pvd):
        fail(f"{pvd}: no such file (run with output.snapshot_interval > 0)")
    found = []
    for m in re.finditer(r'<DataSet\s+timestep="([^"]+)"[^>]*file="([^"]*contacts[^"]*)"', open(pvd).read()):
        found.append((float(m.group(1)), os.path.join(run, m.group(2))))
    if not found:
        fail(f"{pvd}: no contact snapshots listed")
    return sorted(found)


def arrays(path):
    text = open(path).read()
    out = {m.group(1): m.group(2).split()
           for m in re.finditer(r'<DataArray[^>]*Name="(\w+)"[^>]*>(.*?)</DataArray>', text, re.S)}
    for name in ("in_contact", "total_normal", "tangential"):
        if name not in out:
            fail(f"{path}: no array {name}")
    return out


def network(path):
    a = arrays(path)
    forces = [math.hypot(float(n), float(t))
              for n, t, c in zip(a["total_normal"], a["tangential"], a["in_contact"]) if int(c)]
    largest = max(forces, default=0.0)
    drawn = sum(1 for f in forces if f > DRAWN_FRACTION * largest)
    return len(forces), largest, drawn


def main(argv):
    if len(argv) < 2:
        fail("usage: force-network.py RUN_DIR [T ...]")
    run = argv[1]
    shots = snapshots(run)
    try:
        times = [float(x) for x in argv[2:]]
    except ValueError as e:
        fail(f"a time must be a number of seconds ({e})")
    picked = shots if not times else []
    for t in times:
        before = [s for s in shots if s[0] <= t * (1 + 1e-9) + 1e-15]
        if not before:
            fail(f"{run}: no snapshot at or before t = {t} s")
        picked.append(before[-1])
    print("t_s,solid_contacts,largest_force_N,drawn_contacts")
    for t, path in picked:
        solid, largest, drawn = network(path)
        print(f"{t:.6g},{solid},{largest:.4g},{drawn}")


if __name__ == "__main__":
    main(sys.argv)
