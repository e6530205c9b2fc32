#!/bin/sh
# One `plantdem synth-bench` on the quick configuration (three speeds, one hidden effect, noise, offset,
# shift), timed twice: with an empty pull cache (the truth pulls themselves, the bed settled or read from
# the bed cache) and again with the cache filled (reading the pulls back and writing the bench files).
# Usage: bench/synth_bench.sh BUILD_DIR [PLANT.h5]
#   PLANT.h5 defaults to the quick plant built from models/taro-quick.toml.
set -e
BUILD=${1:-build/release}
PLANT=$2
OUT="$BUILD/bench-synth"
EXE="$BUILD/tools/plantdem"
mkdir -p "$OUT"
if [ -z "$PLANT" ]; then
  PLANT="$OUT/plant.h5"
  [ -f "$PLANT" ] || "$EXE" build models/taro-quick.toml -o "$PLANT" > /dev/null
fi
rm -rf "$OUT/pulls" "$OUT/csv"
now() { date +%s.%N; }
run() {
  "$EXE" synth-bench --model "$PLANT" --quick --speed 0.1,0.3,0.5 --effect viscous_drag \
    --set viscous_drag.coefficient=20 --noise 0.5 --offset 1 --rate 1000 --shift 0.05 --seed 1 \
    --cache "$OUT/pulls" --bed-cache "$BUILD/bench-beds" -o "$OUT/csv" --json "$OUT/synth.json" 2> "$OUT/$1.log" > /dev/null
}
t0=$(now); run cold; t1=$(now); run warm; t2=$(now)
echo "load $(cut -d' ' -f1 /proc/loadavg), $(nproc) cores"
echo "synth_bench_cold_s $(echo "$t1 - $t0" | bc)"
echo "synth_bench_warm_s $(echo "$t2 - $t1" | bc)"
