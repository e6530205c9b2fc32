#!/usr/bin/env bash
# Pull-out force cross-check against LIGGGHTS-PUBLIC 3.8 at the paper's size: the peer decks' settled
# trough (../shared/peers/common/settled.data, 37,875 spheres of 3.8-4.2 mm), the paper-size rigid corm
# (64 x 64 x 83 mm, no petioles) inserted at the centre with its top 10 mm under the surface (overlapping
# soil spheres removed), 20 ms of relaxing around the held corm, then pulled at SPEED (0.3 m/s) until its
# bottom is a soil diameter above the surface, in both engines from the same positions and parameters
# (Hertz-Mindlin, CDT rolling friction, no cohesion; pull/liggghts_crosscheck.hpp), dt 4.6 % of the
# Rayleigh step. Prints both peaks, their difference, Pearson's r and the wall times; the curves go to
# OUT/curves.csv. 63,270 steps of 37,320 spheres per engine on one core: tens of minutes (CUT=0.15: a
# 150 x 150 mm column of the same bed, 8,170 spheres, a few minutes per engine).
#
#   bench/pull_vs_liggghts.sh [DRIVER]          (DRIVER: plantdem_pull_vs_liggghts, from the bench/ target)
#   env: SPEED (0.3), BED (paper | quick | small), CUT (paper bed only: keep an M x M column around the
#        centre, e.g. 0.15, side walls at the cut), PEERS (/work/shared/peers or ../shared/peers), OUT
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
exe="${1:-${PLANTDEM_BENCH_EXE:-$here/../build/release/bench/plantdem_pull_vs_liggghts}}"
speed="${SPEED:-0.3}"
bed="${BED:-paper}"
peers="${PEERS:-}"
if [[ -z "$peers" ]]; then
  for p in /work/shared/peers "$here/../../shared/peers"; do [[ -d "$p" ]] && peers="$p" && break; done
fi
[[ "$bed" != paper || -d "$peers" ]] || { echo "peer decks not found (set PEERS)" >&2; exit 2; }
[[ -x "$exe" ]] || { echo "driver not found: $exe (build target plantdem_pull_vs_liggghts)" >&2; exit 2; }
command -v liggghts >/dev/null || { echo "liggghts not installed (Debian package liggghts)" >&2; exit 2; }
out="${OUT:-$(mktemp -d /tmp/plantdem_pull_vs_liggghts.XXXXXX)}"
mkdir -p "$out"
args=(--bed "$bed" --speed "$speed" --work "$out/liggghts" --cache "$out/beds" --csv "$out/curves.csv")
[[ "$bed" == paper ]] && args+=(--peers "$peers")
[[ "$bed" == paper && -n "${CUT:-}" ]] && args+=(--cut "$CUT")
OMP_NUM_THREADS=1 "$exe" "${args[@]}"
echo "curves = $out/curves.csv"
