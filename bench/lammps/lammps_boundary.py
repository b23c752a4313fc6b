"""wetgrain's boundary tractions inside LAMMPS (loaded by in.dry_loading's `python` command).

LAMMPS has no traction on a polygon of boundary grains, so this does what wetgrain does
(docs/theory/mechanics.md, "The boundary and the applied stress"; src/geometry/boundary.cpp):
every `refresh` steps (fix python/invoke ... end_of_step; wetgrain: every 50 steps) it takes the
pairs whose discs overlap (compute property/local patom1 patom2 cutoff radius), walks the outer
face of the largest bonded cluster with wetgrain's rule (wgsample.outer_walk, checked against
wetgrain's on_boundary output) and puts the tractions -p n L t, half of each segment to each end
grain, into `fix external pf/array`, which adds them to the forces every step until the next
refresh. p is wetgrain's path (hold p0, linear ramp to p1, hold) at the middle of the coming
steps; the walk's geometry is that of the refresh step (wetgrain re-reads the positions of the
walk's grains every step).

wg_finish writes OUT/lammps_stats.json: the boundary's own cost (seconds in these callbacks), the
refresh count, and the final kinetic energy (translation and spin, I = 2/5 m r^2, as wetgrain's).
Runs in LAMMPS's embedded Python (Debian's python3 with python3-lammps); stdlib only otherwise.
"""
import json
import os
import sys
import time

_config = {}


def _lammps(ptr):
    # One Python wrapper for the run: building one declares the whole C interface (~1 ms).
    if "lmp" not in _config:
        from lammps import lammps
        _config["lmp"] = lammps(ptr=ptr)
    return _config["lmp"]


def wg_setup(ptr, here, params, out, dt, refresh, p0, p1, hold0, ramp, hold1):
    if here not in sys.path:
        sys.path.insert(0, here)  # for wgsample.py beside this file
    with open(params) as f:
        prm = json.load(f)
    _config.update(dict(params=prm, out=out, dt=dt, refresh=refresh, p0=p0, p1=p1, hold0=hold0,
                        ramp=ramp, hold1=hold1, seconds=0.0, callback_seconds=0.0, refreshes=0, walk_sizes=[]))
    lmp = _lammps(ptr)
    rmass = lmp.extract_atom("rmass")
    mass = sum(rmass[k] for k in range(lmp.extract_global("nlocal")))
    if abs(mass - prm["total_mass"]) > 1e-9 * prm["total_mass"]:
        raise SystemExit(f"lammps_boundary.py: LAMMPS's total mass {mass} is not wetgrain's {prm['total_mass']}")
    _config["setup_wall"] = time.perf_counter()
    _refresh(lmp, 0)


def _p(t):
    c = _config
    if t <= c["hold0"]:
        return c["p0"]
    if t >= c["hold0"] + c["ramp"]:
        return c["p1"]
    return c["p0"] + (c["p1"] - c["p0"]) * (t - c["hold0"]) / c["ramp"]


def _refresh(lmp, step):
    import wgsample
    from lammps import LMP_STYLE_LOCAL, LMP_TYPE_ARRAY, LMP_SIZE_ROWS
    c = _config
    t0 = time.perf_counter()
    n = c["params"]["grains"]
    nlocal = lmp.extract_global("nlocal")
    x = lmp.extract_atom("x")
    tag = lmp.extract_atom("id")
    xs, ys, index = [0.0] * n, [0.0] * n, [0] * n
    for k in range(nlocal):
        g = tag[k] - 1
        xs[g], ys[g] = x[k][0], x[k][1]
        index[g] = k
    rows = lmp.extract_compute("bonds", LMP_STYLE_LOCAL, LMP_SIZE_ROWS)
    bonds = []
    if rows:
        pairs = lmp.extract_compute("bonds", LMP_STYLE_LOCAL, LMP_TYPE_ARRAY)
        for r in range(rows):
            i, j = int(pairs[r][0]) - 1, int(pairs[r][1]) - 1
            bonds.append((i, j) if i < j else (j, i))
    walk = wgsample.outer_walk(xs, ys, bonds)
    unit = wgsample.unit_tractions(xs, ys, walk, c["params"]["thickness"])
    p = _p((step + 0.5 * (c["refresh"] + 1)) * c["dt"])
    fext = lmp.fix_external_get_force("tractions")
    for k in range(nlocal):
        fext[k][0] = fext[k][1] = fext[k][2] = 0.0
    for g, (fx, fy) in unit.items():
        k = index[g]
        fext[k][0] = p * fx
        fext[k][1] = p * fy
    c["walk_sizes"].append(len(unit))
    c["refreshes"] += 1
    c["seconds"] += time.perf_counter() - t0


def wg_refresh(ptr):
    t0 = time.perf_counter()
    lmp = _lammps(ptr)
    _refresh(lmp, lmp.extract_global("ntimestep"))
    _config["callback_seconds"] += time.perf_counter() - t0


def wg_finish(ptr):
    c = _config
    run_wall = time.perf_counter() - c["setup_wall"]
    lmp = _lammps(ptr)
    v, omega = lmp.extract_atom("v"), lmp.extract_atom("omega")
    rmass, radius = lmp.extract_atom("rmass"), lmp.extract_atom("radius")
    kinetic = 0.0
    for k in range(lmp.extract_global("nlocal")):
        kinetic += 0.5 * rmass[k] * (v[k][0] ** 2 + v[k][1] ** 2)
        kinetic += 0.2 * rmass[k] * radius[k] ** 2 * omega[k][2] ** 2
    steps = lmp.extract_global("ntimestep")
    stats = {
        "code": "LAMMPS",
        "time_step": c["dt"],
        "steps": steps,
        "simulated_time": steps * c["dt"],
        "refresh_steps": c["refresh"],
        "boundary_refreshes": c["refreshes"],
        "boundary_grains_first": c["walk_sizes"][0],
        "boundary_grains_last": c["walk_sizes"][-1],
        "run_wall_seconds": run_wall,
        "boundary_seconds": c["seconds"],
        "callback_seconds": c["callback_seconds"],
        "final_kinetic_energy": kinetic,
    }
    with open(os.path.join(c["out"], "lammps_stats.json"), "w") as f:
        json.dump(stats, f, indent=1)
        f.write("\n")

