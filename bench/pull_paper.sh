#!/bin/sh
# The paper's experiment at the paper's scale, timed in full (no extrapolation): the paper's plant
# (models/taro-paper.toml, built here) in the paper's trough (300 x 300 x 200 mm, 37,875 soil spheres),
# pulled with the configuration's defaults until it is out and has hung its 0.1 s.
# Usage: bench/pull_paper.sh [BUILD_DIR=build/release] [SPEED=0.3] [THREADS=2] [EXTRA PULL OPTIONS...]
#   BED_CACHE=DIR  where the bed is kept (default BUILD_DIR/bench-beds); COLD=1 starts from an empty one,
#                  so the settle is timed as well
# e.g. bench/pull_paper.sh build/release 0.3 2 --clamp-force 300; bench/pull_paper.sh build/release 0.3 2 --no-active-zone
# The last lines are
#   wall_s = X  (the whole pull command: the settle when the cache is cold, the pull, its outputs)
#   settle_s = X  (the settle within it; 0 when the bed came from the cache)
#   particle_steps_per_s = X  (particles x steps / the pull's own wall time)
#   ratio_to_15min = X  (wall_s / 900)
set -e
here=$(cd "$(dirname "$0")" && pwd)
BUILD=${1:-build/release}
SPEED=${2:-0.3}
THREADS=${3:-2}
[ $# -gt 3 ] && shift 3 || set --
exe="$BUILD/tools/plantdem"
[ -x "$exe" ] || { echo "no $exe: build first (cmake --build $BUILD)" >&2; exit 2; }
cache=${BED_CACHE:-$BUILD/bench-beds}
work="$BUILD/bench-paper"
mkdir -p "$work"
if [ "${COLD:-0}" = 1 ]; then
  cache=$(mktemp -d "${TMPDIR:-/tmp}/plantdem-paper-beds.XXXXXX")
fi
"$exe" build "$here/../models/taro-paper.toml" -o "$work/paper.h5" >/dev/null 2>&1
run="$work/pull_v$SPEED"
rm -rf "$run"
t0=$(date +%s.%N)
# A pull that ends without the plant out exits 3 with its outputs written: reported, not fatal here.
rc=0
OMP_NUM_THREADS=$THREADS /usr/bin/time -f "peak_rss_kB = %M" -o "$work/time.txt" \
  "$exe" pull "$work/paper.h5" --speed "$SPEED" --threads "$THREADS" --bed-cache "$cache" -o "$run" "$@" \
  2>"$work/pull.log" || rc=$?
t1=$(date +%s.%N)
[ -f "$run/summary.json" ] || { echo "the pull wrote no summary (exit $rc): see $work/pull.log" >&2; exit 1; }
echo "pull_exit = $rc (3: the plant was not out within the time limit)"
python3 - "$run/summary.json" "$t0" "$t1" "$work/time.txt" <<'EOF'
import json, sys
s = json.load(open(sys.argv[1]))
wall = float(sys.argv[3]) - float(sys.argv[2])
bed = s["soil_bed"]
settle = 0.0 if bed["from_cache"] else bed["settle_wall_s"]
rss = [l for l in open(sys.argv[4]) if l.startswith("peak_rss_kB")][0].split("=")[-1].strip()
n = s["particles"]["start"]
print("| plant | speed m/s | clamp | particles | dt s | steps | simulated s | pull wall s | F_C N | F_L peak N | out | peak memory |")
print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
print("| taro-paper | %.2f | %s | %d | %.3g | %d | %.3f | %.0f | %.1f | %.1f | %s | %.0f MB |" % (
    s["pull_speed_m_s"], s["clamp_mode"], n, s["time_step_s"], s["steps"], s["simulated_s"], s["wall_s"],
    s["F_C_N"], s["F_L_peak_N"], "yes" if s["detached"] else "no", float(rss) / 1024.0))
for note in s["notes"]:
    print("note:", note)
print("wall_s = %.1f" % wall)
print("settle_s = %.1f" % settle)
print("particle_steps_per_s = %.4g" % (n * s["steps"] / s["wall_s"]))
print("ratio_to_15min = %.3f" % (wall / 900.0))
EOF
