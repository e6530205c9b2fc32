#!/bin/sh
# One `plantdem diagnose` over the six effects of the library and five speeds (quick configuration),
# timed: bench CSVs from synth-bench with viscous drag hidden, then the diagnosis with an empty
# signature cache (the base pulls and one probe pull per effect and speed) and again with it filled.
# Model parameters are left out (--no-params) so the count is six candidates; the truth pulls are made
# before the clock starts.
# Usage: bench/diagnose_bench.sh BUILD_DIR [PLANT.h5]
#   PLANT.h5 defaults to the quick plant built from models/taro-quick.toml (803 particles, 3,631 plant
#   bonds, 1,207 soil bonds in the bin); the last recorded run (bench/README.md) used the compact test
#   plant of the e2e tests (180 plant bonds, 269 soil bonds), whose pulls are shorter.
set -e
BUILD=${1:-build/release}
PLANT=$2
OUT="$BUILD/bench-diagnose"
EXE="$BUILD/tools/plantdem"
SPEEDS=0.1,0.2,0.3,0.4,0.5
mkdir -p "$OUT"
if [ -z "$PLANT" ]; then
  PLANT="$OUT/plant.h5"
  [ -f "$PLANT" ] || "$EXE" build models/taro-quick.toml -o "$PLANT" > /dev/null
fi
rm -rf "$OUT/pulls" "$OUT/truth" "$OUT/csv"
"$EXE" synth-bench --model "$PLANT" --quick --speed "$SPEEDS" --effect viscous_drag \
  --set viscous_drag.coefficient=20 --noise 0.5 --offset 0.3 --rate 1000 --shift 0.05 --seed 3 \
  --cache "$OUT/truth" --bed-cache "$BUILD/bench-beds" -o "$OUT/csv" > /dev/null 2> "$OUT/synth.log"
now() { date +%s.%N; }
run() {
  "$EXE" diagnose --model "$PLANT" --measured "$OUT"/csv/*.csv --quick --no-params \
    --cache "$OUT/pulls" --bed-cache "$BUILD/bench-beds" --json "$OUT/diagnose.json" > "$OUT/$1.txt" 2> "$OUT/$1.log"
}
t0=$(now); run cold; t1=$(now); n=$(find "$OUT/pulls" -type f -name '*.json' | wc -l); run warm; t2=$(now)
echo "load $(cut -d' ' -f1 /proc/loadavg), $(nproc) cores"
python3 - "$OUT/diagnose.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
top = d["ranking"][0]
print("diagnose_candidates", len(d["ranking"]))
print("diagnose_verdict", d["verdict"])
print("diagnose_top", top["effect"], "explained %.3f" % top["explained_fraction"],
      "%s %.4g" % (top["estimate"]["param"], top["estimate"]["value"]))
PY
echo "diagnose_pull_files $n"
echo "diagnose_cold_s $(echo "$t1 - $t0" | bc)"
echo "diagnose_warm_s $(echo "$t2 - $t1" | bc)"
