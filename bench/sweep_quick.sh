#!/bin/sh
# A sweep of the paper's five speeds with a 300 N clamp (paper 3.3), quick configuration, the README's
# plant (models/taro-quick.toml, built here): the speeds sharing the approach and squeeze (the default)
# against each speed running its own (--no-shared-squeeze), in the same script, alternating which
# goes first. The sensor rows of the two must be the same bit for bit.
# Usage: bench/sweep_quick.sh [BUILD_DIR=build/release] [THREADS=2] [PAIRS=2]
# The last lines are
#   shared_s = X (median wall of the sweep sharing the squeeze)
#   separate_s = X (median wall of the sweep without it)
#   ratio_separate_to_shared = X
#   same_rows = yes|no (every speed's sensors.csv rows, the header's notes aside)
set -e
here=$(cd "$(dirname "$0")" && pwd)
THREADS=${2:-2}
PAIRS=${3:-2}
BUILD=${1:-build/release}
FOLDER=bench-sweep
. "$here/quick_plant.sh"
speeds=0.1,0.2,0.3,0.4,0.5
run() {  # $1: folder, then extra options; prints the wall seconds
  d=$1; shift
  t0=$(date +%s.%N)
  "$exe" pull "$work/quick.h5" --quick --clamp-force 300 --speed $speeds --threads "$THREADS" \
    --bed-cache "$BUILD/bench-beds" --snapshot-interval 0 -o "$work/$d" "$@" >"$work/$d.log" 2>&1 || true
  t1=$(date +%s.%N)
  python3 -c "import sys; print('%.1f' % (float(sys.argv[1]) - float(sys.argv[2])))" "$t1" "$t0"
}
# The bed settles once, outside the timing (one speed is enough for that).
all=$speeds
speeds=0.5
run warm >/dev/null
speeds=$all
shared=""; separate=""
i=0
while [ $i -lt "$PAIRS" ]; do
  if [ $((i % 2)) -eq 0 ]; then
    a=$(run shared$i); b=$(run separate$i --no-shared-squeeze)
  else
    b=$(run separate$i --no-shared-squeeze); a=$(run shared$i)
  fi
  echo "pair $i: shared $a s, separate $b s"
  shared="$shared $a"; separate="$separate $b"
  i=$((i + 1))
done
same=yes
for v in 0.1 0.2 0.3 0.4 0.5; do
  f1="$work/shared0/pull_${v}_m_s/sensors.csv"; f2="$work/separate0/pull_${v}_m_s/sensors.csv"
  [ -f "$f1" ] && [ -f "$f2" ] || { same=no; echo "missing $f1 or $f2 (see $work/*.log)"; continue; }
  grep -v '^#' "$f1" > "$work/a.csv"
  grep -v '^#' "$f2" > "$work/b.csv"
  cmp -s "$work/a.csv" "$work/b.csv" || { same=no; echo "speed $v: the rows differ"; }
done
python3 - "$shared" "$separate" "$same" <<'PY'
import statistics, sys
a = [float(x) for x in sys.argv[1].split()]; b = [float(x) for x in sys.argv[2].split()]
print("shared_s = %.1f" % statistics.median(a))
print("separate_s = %.1f" % statistics.median(b))
print("ratio_separate_to_shared = %.3f" % (statistics.median(b) / statistics.median(a)))
print("same_rows = %s" % sys.argv[3])
PY
