#!/usr/bin/env bash
# Orientations of the capillary forces in one meniscus table (menisci_NNN.csv of `wetgrain run`),
# for the polar diagram of Figure 32: the share of the capillary force (and of the number of
# menisci) in 10-degree classes of the orientation of the force's line, mirrored over 360 degrees
# (a pull along a line has no sense), written as a closed outline for gnuplot, and a one-line
# summary: the force-weighted fabric tensor of the orientations, F_xx = sum f cos^2 / sum f and
# F_yy = sum f sin^2 / sum f, for all menisci and for those whose total normal force is negative.
#   usage: scripts/orientation-rose.sh MENISCI.csv OUT_PREFIX
#   writes OUT_PREFIX_rose.dat (theta_deg, force share all, count share all, force share of the
#   negative ones) and OUT_PREFIX_fabric.csv
set -euo pipefail
table=${1:?usage: orientation-rose.sh MENISCI.csv OUT_PREFIX}
prefix=${2:?usage: orientation-rose.sh MENISCI.csv OUT_PREFIX}
[ -f "$table" ] || { echo "orientation-rose.sh: $table not found" >&2; exit 2; }
awk -F, -v rose="$prefix"_rose.dat.tmp -v fabric="$prefix"_fabric.csv.tmp '
  BEGIN { pi = atan2(0, -1); nb = 18 }
  /^#/ { next }
  !header { for (k = 1; k <= NF; ++k) col[$k] = k; header = 1
            if (!("orientation" in col) || !("capillary_force" in col) || !("total_normal" in col)) {
              print "orientation-rose.sh: the table has no orientation, capillary_force or total_normal column" > "/dev/stderr"; exit 2 }
            next }
  {
    th = $col["orientation"]; f = $col["capillary_force"]; neg = $col["total_normal"] < 0
    b = int(th / pi * nb); if (b >= nb) b = nb - 1; if (b < 0) b = 0
    force[b] += f; count[b] += 1; total_f += f; total_n += 1
    xx += f * cos(th)^2; yy += f * sin(th)^2
    if (neg) { nforce[b] += f; total_nf += f; nxx += f * cos(th)^2; nyy += f * sin(th)^2; nn += 1 }
  }
  END {
    if (total_n == 0) { print "orientation-rose.sh: no menisci in the table" > "/dev/stderr"; exit 2 }
    print "# theta_deg,force_share,count_share,negative_force_share (per 10-degree class, mirrored)" > rose
    for (half = 0; half < 2; ++half) {
      for (b = 0; b < nb; ++b) {
        fa = force[b] / total_f; ca = count[b] / total_n; na = total_nf > 0 ? nforce[b] / total_nf : 0
        lo = (half * nb + b) * 180 / nb; hi = lo + 180 / nb
        printf "%g,%g,%g,%g\n%g,%g,%g,%g\n", lo, fa, ca, na, hi, fa, ca, na > rose
      }
    }
    printf "%g,%g,%g,%g\n", 0, force[0] / total_f, count[0] / total_n, (total_nf > 0 ? nforce[0] / total_nf : 0) > rose
    print "set,menisci,F_xx,F_yy" > fabric
    printf "all,%d,%.4f,%.4f\n", total_n, xx / total_f, yy / total_f > fabric
    if (nn > 0) printf "negative_total_normal,%d,%.4f,%.4f\n", nn, nxx / total_nf, nyy / total_nf > fabric
    else printf "negative_total_normal,0,,\n" > fabric
  }' "$table"
mv "$prefix"_rose.dat.tmp "$prefix"_rose.dat
mv "$prefix"_fabric.csv.tmp "$prefix"_fabric.csv
