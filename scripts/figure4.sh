#!/usr/bin/env bash
# Draws the paper's Figure 4 (force against filling angle, equal spheres, several gaps; toroidal
# and exact Young-Laplace on the same axes) and the toroidal model's error chart (relative error
# in force and volume against suction), from `wetgrain bridge-table`, with gnuplot.
#   usage: scripts/figure4.sh [BUILD_DIR] [OUT_DIR]     (defaults: build docs/figures)
# Writes OUT_DIR/figure4_force.png, OUT_DIR/figure4_error.png and the CSV tables beside them.
# Each file is written to a temporary name and renamed when complete.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
out=${2:-docs/figures}
wg="$build/wetgrain"
[ -x "$wg" ] || { echo "figure4.sh: $wg not found; build first (see README)" >&2; exit 2; }
command -v gnuplot >/dev/null || { echo "figure4.sh: gnuplot not installed (scripts/install-deps.sh)" >&2; exit 2; }
mkdir -p "$out"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# Figure 4: R = 20 um, gaps as fractions of R like the paper's curves.
for gap in -0.2um 0 0.2um 0.5um 1um; do
  name=${gap//./p}
  "$wg" bridge-table --r1 20um --r2 20um --gap "$gap" --sweep filling-angle \
        --from 0.01 --to 1.0 --points 60 > "$tmp/figure4_gap_${name}.csv"
done
# Error chart: strict contact and two quasi-contacts, suction 1 kPa .. 1 MPa.
for gap in 0 0.2um; do
  name=${gap//./p}
  "$wg" bridge-table --r1 20um --r2 20um --gap "$gap" --sweep suction \
        --from 1kPa --to 1MPa --points 40 > "$tmp/error_gap_${name}.csv"
done
"$wg" bridge-table --r1 15um --r2 25um --gap 0 --sweep suction --from 1kPa --to 1MPa --points 40 \
      > "$tmp/error_unequal.csv"

gnuplot -e "dir='$tmp'" scripts/plots/figure4.gp
for f in "$tmp"/*.csv "$tmp"/*.png; do mv "$f" "$out/"; done
echo "figure4.sh: wrote $out/figure4_force.png and $out/figure4_error.png"
