#!/bin/sh
# What the contact beside the bonds costs (docs/pull.md): the README's plant (models/taro-quick.toml,
# built here) pulled quick at 0.3 m/s until no slip, the engine's default (--bonded-contact parallel)
# against bonds replacing the contact (--bonded-contact none), in the same script, alternating which
# goes first. The two compute different things: the script also prints both pulls' F_C and F_L peak.
# Usage: bench/bonded_contact_quick.sh [BUILD_DIR=build/release] [THREADS=1] [PAIRS=3]
# The last lines are
#   parallel_s = X (median wall of the pull with the contact beside the bonds)
#   none_s = X (median wall of the pull with bonds replacing the contact)
#   ratio_parallel_to_none = X
set -e
here=$(cd "$(dirname "$0")" && pwd)
THREADS=${2:-1}
PAIRS=${3:-3}
BUILD=${1:-build/release}
FOLDER=bench-bonded-contact
. "$here/quick_plant.sh"
run() {  # $1: folder, $2: the rule; prints the wall seconds
  t0=$(date +%s.%N)
  "$exe" pull "$work/quick.h5" --quick --speed 0.3 --threads "$THREADS" --bed-cache "$BUILD/bench-beds" \
    --snapshot-interval 0 --bonded-contact "$2" -o "$work/$1" --json "$work/$1.json" >"$work/$1.log" 2>&1 || true
  t1=$(date +%s.%N)
  python3 -c "import sys; print('%.1f' % (float(sys.argv[1]) - float(sys.argv[2])))" "$t1" "$t0"
}
run warm parallel >/dev/null  # the bed settles once, outside the timing
par=""; none=""
i=0
while [ $i -lt "$PAIRS" ]; do
  if [ $((i % 2)) -eq 0 ]; then
    a=$(run parallel$i parallel); b=$(run none$i none)
  else
    b=$(run none$i none); a=$(run parallel$i parallel)
  fi
  echo "pair $i: parallel $a s, none $b s"
  par="$par $a"; none="$none $b"
  i=$((i + 1))
done
python3 - "$par" "$none" "$work" <<'PY'
import json, statistics, sys
a = [float(x) for x in sys.argv[1].split()]; b = [float(x) for x in sys.argv[2].split()]
for rule in ("parallel", "none"):
    s = json.load(open("%s/%s0.json" % (sys.argv[3], rule)))
    print("%s: F_C %.1f N, F_L peak %.1f N, %d steps" % (rule, s["F_C_N"], s["F_L_peak_N"], s["steps"]))
print("parallel_s = %.1f" % statistics.median(a))
print("none_s = %.1f" % statistics.median(b))
print("ratio_parallel_to_none = %.3f" % (statistics.median(a) / statistics.median(b)))
PY
