#!/usr/bin/env python3
"""The table of bench/lammps/compare.sh (python3, stdlib only).

report.py OUT: reads OUT/runs.tsv (group, round, name, code, wall and CPU seconds measured by
compare.sh, run directory), each run's own statistics (wetgrain: stats.json; LAMMPS:
lammps_stats.json and log.lammps) and the t = 0 row of wetgrain's measures of its final state
(RUN/measure/timeseries.csv). Prints Markdown tables (also OUT/table.md) and writes OUT/table.json.
Times: each run's fastest round (the machine is shared; interference only slows a run down), and
the ratio to wetgrain explicit in the same round, over all rounds.
"""
import csv
import json
import os
import re
import sys


def measure_row(run_dir):
    with open(os.path.join(run_dir, "measure", "timeseries.csv")) as f:
        rows = [line for line in f if not line.startswith("#")]
    return list(csv.DictReader(rows))[0]


def loop_time(log):
    seconds = None
    with open(log) as f:
        for line in f:
            m = re.match(r"Loop time of ([0-9.eE+-]+) on", line)
            if m:
                seconds = float(m.group(1))  # the last one: the path's run
    return seconds


def load(group, rnd, name, code, wall, cpu, run_dir):
    r = {"group": group, "round": int(rnd), "name": name, "code": code, "wall_seconds": float(wall),
         "cpu_seconds": float(cpu), "dir": run_dir}
    if code == "failed":
        with open(run_dir + ".log") as f:
            r["message"] = f.read().strip().splitlines()[-1]
        return r
    if code == "wetgrain":
        with open(os.path.join(run_dir, "stats.json")) as f:
            s = json.load(f)
        r.update(steps=s["steps"], simulated_time=s["simulated_time"], own_seconds=s["wall_seconds"],
                 boundary_seconds=None)
    else:
        with open(os.path.join(run_dir, "lammps_stats.json")) as f:
            s = json.load(f)
        r.update(steps=s["steps"], simulated_time=s["simulated_time"],
                 own_seconds=loop_time(os.path.join(run_dir, "log.lammps")),
                 boundary_seconds=s["callback_seconds"])
    m = measure_row(run_dir)
    r.update(porosity=float(m["porosity"]), core_porosity=float(m["core_porosity"]),
             coordination=float(m["coordination"]), kinetic_energy=float(m["kinetic_energy"]))
    return r


def main():
    out = sys.argv[1]
    with open(os.path.join(out, "runs.tsv")) as f:
        runs = [load(*line.rstrip("\n").split("\t")) for line in f if line.strip()]
    start = measure_row(os.path.join(out, "start"))
    lines = []
    if os.path.exists(os.path.join(out, "machine.txt")):
        with open(os.path.join(out, "machine.txt")) as f:
            lines += ["Machine: " + "; ".join(f.read().strip().splitlines()) + ".", ""]
    lines.append(f"Start (both codes): porosity {float(start['porosity']):.5f}, core porosity "
                 f"{float(start['core_porosity']):.5f}, coordination {float(start['coordination']):.3f}.")
    titles = {"path": "The whole path (hold 2 kPa 20 us, ramp to 10 kPa in 100 us, hold 1 ms)",
              "window": "The first 20 us only (the hold at 2 kPa), where CVODE can be afforded"}
    summary = []
    for group in dict.fromkeys(r["group"] for r in runs):
        rows = [r for r in runs if r["group"] == group]
        rounds = sorted({r["round"] for r in rows})
        names = list(dict.fromkeys(r["name"] for r in rows))
        base_name = "wetgrain explicit"
        base = {r["round"]: r for r in rows if r["name"] == base_name}
        lines += [
            "",
            f"{titles.get(group, group)}; {len(rounds)} round{'s' if len(rounds) > 1 else ''}:",
            "",
            "| run | wall s | CPU s | of which boundary walk (Python) | steps | simulated time | "
            "final porosity | core porosity | coordination | kinetic energy (J) | wall / wetgrain explicit | "
            "the same without the walk |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|",
        ]
        fastest_base = min(base.values(), key=lambda r: r["wall_seconds"])
        for name in names:
            mine = [r for r in rows if r["name"] == name]
            best = min(mine, key=lambda r: r["wall_seconds"])
            walls = "/".join(f"{r['wall_seconds']:.1f}" for r in sorted(mine, key=lambda r: r["round"]))
            ratios = [r["wall_seconds"] / base[r["round"]]["wall_seconds"] for r in mine if r["round"] in base]
            ratio = best["wall_seconds"] / fastest_base["wall_seconds"]
            spread = f" ({min(ratios):.2f}-{max(ratios):.2f})" if len(ratios) > 1 else ""
            if best["code"] == "failed":
                lines.append(f"| {name} | {walls} | {best['cpu_seconds']:.1f} | - | - | - | "
                             f"failed: {best['message']} | | | | {ratio:.2f} | |")
                summary.append({"group": group, "name": name, "failed": best["message"]})
                continue
            same = all(r.get("porosity") == best["porosity"] and r.get("steps") == best["steps"] for r in mine)
            mark = "" if same else " (rounds differ!)"
            b = best["boundary_seconds"]
            bare = (best["wall_seconds"] - (b or 0.0)) / fastest_base["wall_seconds"]
            lines.append(
                f"| {name} | {walls} | {best['cpu_seconds']:.1f} | {'-' if b is None else f'{b:.1f}'} | "
                f"{best['steps']} | {best['simulated_time'] * 1e3:.3f} ms | {best['porosity']:.5f}{mark} | "
                f"{best['core_porosity']:.5f} | {best['coordination']:.3f} | {best['kinetic_energy']:.2e} | "
                f"{ratio:.2f}{spread} | {'-' if b is None else f'{bare:.2f}'} |")
            summary.append({"group": group, "name": name, "walls": [r["wall_seconds"] for r in mine],
                            "cpu_fastest": best["cpu_seconds"], "boundary_seconds_fastest": b,
                            "ratio_fastest": ratio, "ratio_fastest_without_walk": bare, "ratios_per_round": ratios, "steps": best["steps"],
                            "simulated_time": best["simulated_time"], "porosity": best["porosity"],
                            "core_porosity": best["core_porosity"], "coordination": best["coordination"],
                            "kinetic_energy": best["kinetic_energy"], "rounds_identical": same})
    lines += ["", "wall s: every round in order; CPU s and the boundary walk: the fastest round. The ratios use "
              "the fastest round of each run (in brackets: the range of the same-round ratios); \"without "
              "the walk\" takes LAMMPS's Python boundary callbacks off its wall time. The physics columns "
              "are the same in every round (both codes are deterministic) unless marked."]
    text = "\n".join(lines) + "\n"
    print(text, end="")
    with open(os.path.join(out, "table.md"), "w") as f:
        f.write(text)
    with open(os.path.join(out, "table.json"), "w") as f:
        json.dump({"start": {k: float(start[k]) for k in ("porosity", "core_porosity", "coordination")},
                   "runs": summary}, f, indent=1)
        f.write("\n")


if __name__ == "__main__":
    main()
