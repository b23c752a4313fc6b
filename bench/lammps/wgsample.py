#!/usr/bin/env python3
"""wetgrain sample files <-> LAMMPS, and wetgrain's boundary walk (python3, stdlib only).

Subcommands:
  to-lammps SAMPLE --data OUT.data --plain OUT.sample [--params OUT.json] [--density 2650]
      A LAMMPS data file (atom_style sphere, 2d, one atom type) with the sample's grains, and a
      copy of the sample without its contact history ("contacts 0"): the state both codes start
      from in bench/lammps/compare.sh (LAMMPS has no way to read wetgrain's tangential springs and
      largest overlaps). --params writes the numbers the LAMMPS run needs (thickness, skin, box).
  to-sample DUMP --out OUT.sample
      A LAMMPS text dump (columns id x y radius vx vy omegaz) back to a wetgrain sample file
      (contacts 0), so that wetgrain's own measures (porosity on the boundary walk, core
      porosity, coordination) can be taken of LAMMPS's final state: one ruler for both codes.
  walk SAMPLE
      Prints wetgrain's boundary walk of the sample's overlapping pairs.
  check-walk SAMPLE SNAPSHOT.vtp
      Exit 1 unless the walk's grains are those that wetgrain marked on_boundary in the snapshot
      of the same state (compare.sh checks the start and the end of its wetgrain run).

Masses: wetgrain's grains are spheres in the plane, m = rho 4/3 pi R^3, I = 2/5 m R^2
(docs/theory/mechanics.md, "Grains"). LAMMPS's read_data for atom_style sphere sets
m = density 4/3 pi r^3 in 2d as in 3d (this LAMMPS, 29 Sep 2021; lammps_boundary.py checks
LAMMPS's total mass against params.json's at the start of every run), and fix nve/sphere uses
I = 2/5 m r^2: so the data file carries the solid density itself, 2650 kg/m^3.
"""
import argparse
import json
import math
import sys


def read_sample(path):
    """Returns (grains, contacts, header_comments): grains are dicts id, x, y, r, angle, vx, vy, spin."""
    grains, contacts, comments = [], [], []
    stage, expected = "magic", 0
    with open(path) as f:
        for number, line in enumerate(f, 1):
            text = line.split("#", 1)[0].strip()
            if line.lstrip().startswith("#") and stage == "magic":
                comments.append(line.rstrip("\n"))
            if not text:
                continue
            fields = text.split()
            if stage == "magic":
                if fields[0] != "wetgrain-sample":
                    raise SystemExit(f"{path}:{number}: expected 'wetgrain-sample 1'")
                stage = "grains_count"
            elif stage == "grains_count":
                if fields[0] != "grains":
                    raise SystemExit(f"{path}:{number}: expected 'grains N'")
                expected = int(fields[1])
                stage = "grains"
            elif stage == "grains":
                if len(fields) != 8:
                    raise SystemExit(f"{path}:{number}: a grain has 8 columns")
                g = dict(zip(("id", "x", "y", "r", "angle", "vx", "vy", "spin"),
                             [int(fields[0])] + [float(v) for v in fields[1:]]))
                if g["id"] != len(grains):
                    raise SystemExit(f"{path}:{number}: grain ids must be 0..N-1 in order")
                grains.append(g)
                if len(grains) == expected:
                    stage = "contacts_count"
            elif stage == "contacts_count":
                if fields[0] != "contacts":
                    raise SystemExit(f"{path}:{number}: expected 'contacts M'")
                expected = int(fields[1])
                stage = "contacts" if expected else "done"
            elif stage == "contacts":
                contacts.append((int(fields[0]), int(fields[1]), float(fields[2]), float(fields[3]), int(fields[4])))
                if len(contacts) == expected:
                    stage = "done"
            else:
                raise SystemExit(f"{path}:{number}: unexpected text after the last record")
    if stage != "done":
        raise SystemExit(f"{path}: truncated")
    return grains, contacts, comments


def write_sample(path, grains, comments):
    with open(path, "w") as f:
        for c in comments:
            f.write(c + "\n")
        f.write("wetgrain-sample 1\n")
        f.write(f"grains {len(grains)}\n")
        f.write("# id x y radius angle vx vy spin   [m, m, m, rad, m/s, m/s, rad/s]\n")
        for k, g in enumerate(grains):
            f.write(f"{k} {g['x']!r} {g['y']!r} {g['r']!r} {g['angle']!r} {g['vx']!r} {g['vy']!r} {g['spin']!r}\n")
        f.write("contacts 0\n")


def sphere_mass(r, density):
    return density * 4.0 / 3.0 * math.pi * r ** 3


# ---- wetgrain's boundary walk (src/geometry/boundary.cpp, outer_boundary), line for line ----

TWO_PI = 2.0 * math.pi


def _angle(dx, dy):
    a = math.atan2(dy, dx)
    return a + TWO_PI if a < 0.0 else a


def _ccw_from(a, b):
    d = b - a
    while d <= 0.0:
        d += TWO_PI
    while d > TWO_PI:
        d -= TWO_PI
    return d


def overlapping_pairs(xs, ys, rs):
    """Pairs (i < j) whose discs overlap (gap < 0), by a cell list: wetgrain's dry-mode bonds."""
    n = len(xs)
    cell = 2.0 * max(rs)
    cells = {}
    for k in range(n):
        cells.setdefault((int(math.floor(xs[k] / cell)), int(math.floor(ys[k] / cell))), []).append(k)
    pairs = []
    for (cx, cy), members in cells.items():
        for ox, oy in ((0, 0), (1, -1), (1, 0), (1, 1), (0, 1)):
            other = cells.get((cx + ox, cy + oy))
            if other is None:
                continue
            same = ox == 0 and oy == 0
            for a_index, i in enumerate(members):
                for j in (members[a_index + 1:] if same else other):
                    dx, dy = xs[j] - xs[i], ys[j] - ys[i]
                    reach = rs[i] + rs[j]
                    if dx * dx + dy * dy < reach * reach:
                        pairs.append((i, j) if i < j else (j, i))
    return pairs


def outer_walk(xs, ys, bonds):
    """The counter-clockwise outer-face walk of the largest bonded component (list of grain ids)."""
    n = len(xs)
    adjacent = [[] for _ in range(n)]
    for i, j in bonds:
        adjacent[i].append(j)
        adjacent[j].append(i)
    label = [-1] * n
    best, best_size, components = -1, 0, []
    for s in range(n):
        if label[s] >= 0 or not adjacent[s]:
            continue
        members = [s]
        label[s] = len(components)
        k = 0
        while k < len(members):
            for m in adjacent[members[k]]:
                if label[m] < 0:
                    label[m] = label[s]
                    members.append(m)
            k += 1
        if len(members) > best_size:
            best_size, best = len(members), label[s]
        components.append(members)
    if best < 0 or best_size < 3:
        return []
    component = sorted(components[best])
    start = component[0]
    for k in component:
        if ys[k] < ys[start] or (ys[k] == ys[start] and xs[k] < xs[start]):
            start = k

    def next_from(v, back_angle, exclude):
        chosen, best_turn = -1, math.inf
        for w in adjacent[v]:
            turn = _ccw_from(back_angle, _angle(xs[w] - xs[v], ys[w] - ys[v]))
            if w == exclude and len(adjacent[v]) > 1:
                turn = TWO_PI
            if turn < best_turn or (turn == best_turn and w < chosen):
                best_turn, chosen = turn, w
        return chosen

    first = next_from(start, 1.5 * math.pi, -1)
    u, v = start, first
    walk = [start]
    for _ in range(2 * len(bonds) + 4):
        w = next_from(v, _angle(xs[u] - xs[v], ys[u] - ys[v]), u)
        if v == start and w == first:
            break
        walk.append(v)
        u, v = v, w
    return walk


def unit_tractions(xs, ys, walk, thickness):
    """Forces per pascal of isotropic p on the walk's grains: each segment of length L and outward
    normal n carries -p n L t, half to each end (src/geometry/boundary.cpp, add_boundary_tractions).
    Returns {grain: [fx, fy]} in N/Pa."""
    forces = {}
    m = len(walk)
    if m < 3:
        return forces
    for k in range(m):
        a, c = walk[k], walk[(k + 1) % m]
        ex, ey = xs[c] - xs[a], ys[c] - ys[a]
        tx, ty = -ey * thickness, ex * thickness  # -(e.y, -e.x) t
        for g in (a, c):
            f = forces.setdefault(g, [0.0, 0.0])
            f[0] += 0.5 * tx
            f[1] += 0.5 * ty
    return forces


# ---- subcommands ----

def to_lammps(args):
    grains, contacts, comments = read_sample(args.sample)
    rs = [g["r"] for g in grains]
    xs = [g["x"] for g in grains]
    ys = [g["y"] for g in grains]
    thickness = sum(2.0 * r for r in rs) / len(rs)  # boundary.thickness = mean_diameter
    span = max(max(abs(v) for v in xs), max(abs(v) for v in ys)) + 2.0 * max(rs)
    half = 2.0 * span  # room to spare: the walls of the box never touch the sample
    with open(args.data, "w") as f:
        f.write(f"LAMMPS data file from {args.sample} (bench/lammps/wgsample.py; SI units)\n\n")
        f.write(f"{len(grains)} atoms\n1 atom types\n\n")
        f.write(f"{-half!r} {half!r} xlo xhi\n{-half!r} {half!r} ylo yhi\n-0.5 0.5 zlo zhi\n\n")
        f.write("Atoms # sphere\n\n")
        for g in grains:
            f.write(f"{g['id'] + 1} 1 {2.0 * g['r']!r} {args.density!r} {g['x']!r} {g['y']!r} 0.0\n")
        f.write("\nVelocities\n\n")
        for g in grains:
            f.write(f"{g['id'] + 1} {g['vx']!r} {g['vy']!r} 0.0 0.0 0.0 {g['spin']!r}\n")
    plain_comments = comments + [
        f"# {args.sample} without its {len(contacts)} contact rows (tangential springs, largest overlaps): "
        "the state LAMMPS starts from too (bench/lammps/wgsample.py)"]
    write_sample(args.plain, grains, plain_comments)
    if args.params:
        masses = [sphere_mass(r, args.density) for r in rs]
        params = {
            "grains": len(grains),
            "thickness": thickness,
            "mean_radius": sum(rs) / len(rs),
            "radii": sorted(set(rs)),
            "total_mass": sum(masses),
            "skin": 0.05 * thickness,  # wetgrain's neighbour skin: 5 % of the mean diameter
            "box_half": half,
            "dropped_contact_rows": len(contacts),
        }
        with open(args.params, "w") as f:
            json.dump(params, f, indent=1)
            f.write("\n")


def to_sample(args):
    grains = []
    with open(args.dump) as f:
        lines = f.read().splitlines()
    k = 0
    columns = None
    while k < len(lines):
        if lines[k].startswith("ITEM: ATOMS"):
            columns = lines[k].split()[2:]
            grains = []
            k += 1
            while k < len(lines) and not lines[k].startswith("ITEM:"):
                grains.append(dict(zip(columns, lines[k].split())))
                k += 1
            continue
        k += 1
    if columns is None:
        raise SystemExit(f"{args.dump}: no 'ITEM: ATOMS' section")
    grains.sort(key=lambda g: int(g["id"]))
    out = []
    for g in grains:
        out.append({"x": float(g["x"]), "y": float(g["y"]), "r": float(g["radius"]), "angle": 0.0,
                    "vx": float(g["vx"]), "vy": float(g["vy"]), "spin": float(g["omegaz"])})
    write_sample(args.out, out, [f"# LAMMPS final state from {args.dump} (bench/lammps/wgsample.py to-sample)"])


def walk_command(args):
    grains, _, _ = read_sample(args.sample)
    xs = [g["x"] for g in grains]
    ys = [g["y"] for g in grains]
    rs = [g["r"] for g in grains]
    walk = outer_walk(xs, ys, overlapping_pairs(xs, ys, rs))
    print(" ".join(str(v) for v in walk))


def check_walk(args):
    import re
    grains, _, _ = read_sample(args.sample)
    xs = [g["x"] for g in grains]
    ys = [g["y"] for g in grains]
    rs = [g["r"] for g in grains]
    mine = set(outer_walk(xs, ys, overlapping_pairs(xs, ys, rs)))
    with open(args.snapshot) as f:
        text = f.read()
    arrays = {m.group(1): m.group(2).split() for m in
              re.finditer(r'<DataArray[^>]*Name="(\w+)"[^>]*>(.*?)</DataArray>', text, re.S)}
    theirs = {int(i) for i, flag in zip(arrays["id"], arrays["on_boundary"]) if flag != "0"}
    if mine != theirs:
        print(f"check-walk: {args.sample}: {len(mine ^ theirs)} grains differ from {args.snapshot}'s on_boundary")
        return 1
    print(f"check-walk: {len(mine)} boundary grains, the same as wetgrain's ({args.snapshot})")
    return 0


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("to-lammps")
    p.add_argument("sample")
    p.add_argument("--data", required=True)
    p.add_argument("--plain", required=True)
    p.add_argument("--params")
    p.add_argument("--density", type=float, default=2650.0)
    p.set_defaults(func=to_lammps)
    p = sub.add_parser("to-sample")
    p.add_argument("dump")
    p.add_argument("--out", required=True)
    p.set_defaults(func=to_sample)
    p = sub.add_parser("walk")
    p.add_argument("sample")
    p.set_defaults(func=walk_command)
    p = sub.add_parser("check-walk")
    p.add_argument("sample")
    p.add_argument("snapshot")
    p.set_defaults(func=check_walk)
    args = parser.parse_args(argv)
    return args.func(args)


if __name__ == "__main__":
    sys.exit(main())
