#!/usr/bin/env bash
# Installs wetgrain's build and plotting dependencies from Debian's packages.
# Idempotent: packages already present are left alone. Needs root (or sudo).
#   libsundials-dev      CVODE (BDF/Newton), serial N_Vector, sparse matrix, KLU linear solver
#   libsuitesparse-dev   KLU sparse direct LU (SUNDIALS' sunlinsolklu links it); UMFPACK, the
#                        quasi-static Newton solver's LU for large samples
#   libopenblas0-serial  an optimised BLAS (one thread) for UMFPACK's dense fronts, in place of
#                        the reference BLAS
#   libeigen3-dev        small dense linear algebra, AutoDiff for derivative checks
#   libboost-program-options-dev  command line and scene (.ini) parsing
#   catch2               unit-test framework (v2, header only)
#   gnuplot-nox          charts (PNG/SVG), no X11 needed
# With --workflow also the studies' workflow and its cluster test (workflow/, scripts/slurm-test.sh):
#   snakemake            the workflow engine (Debian's 7.x, with its own Slurm executor)
#   slurm-wlm, munge     a one-node Slurm for the test of the workflow's cluster profile
set -euo pipefail
pkgs=(build-essential cmake pkg-config libsundials-dev libsuitesparse-dev libopenblas0-serial libeigen3-dev
      libboost-program-options-dev catch2 gnuplot-nox)
case "${1:-}" in
  "") ;;
  --workflow) pkgs+=(snakemake slurm-wlm munge) ;;
  *) echo "install-deps: unknown option '$1'; expected nothing or --workflow" >&2; exit 2 ;;
esac
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all dependencies present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO=sudo
echo "install-deps: installing ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
