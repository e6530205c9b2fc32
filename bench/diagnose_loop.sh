#!/bin/sh
# One diagnosis and its add-effect against a bench that is not the model, timed in full: SYNTHETIC bench
# curves at 0.3 and 0.5 m/s with viscous drag (120 N s/m, three times the probe) hidden and the truth
# pulled on another bed realisation (--bed-seed 11), then `diagnose` from an empty pull cache (the base,
# the base on three more beds, every candidate's probe, the confirmation runs) and `add-effect` started
# at the diagnosis' estimate. The peer in the same script is one quick pull of the same plant at 0.3 m/s,
# so the ratios (diagnose_pulls_equivalent, add_effect_pulls_equivalent) hold on a loaded machine too.
# Beds are cached in BUILD/bench-beds and settled before the clock starts.
# Usage: bench/diagnose_loop.sh BUILD_DIR [PLANT.h5]
#   PLANT.h5 defaults to the quick plant built from models/taro-quick.toml.
set -e
BUILD=${1:-build/release}
PLANT=$2
OUT="$BUILD/bench-diagnose-loop"
EXE="$BUILD/tools/plantdem"
BEDS="$BUILD/bench-beds"
mkdir -p "$OUT"
if [ -z "$PLANT" ]; then
  PLANT="$OUT/plant.h5"
  [ -f "$PLANT" ] || "$EXE" build models/taro-quick.toml -o "$PLANT" > /dev/null
fi
rm -rf "$OUT/pulls" "$OUT/truth" "$OUT/csv" "$OUT/peer" "$OUT/peer-run"
now() { date +%s.%N; }
# Truth (and its bed) before the clock.
"$EXE" synth-bench --model "$PLANT" --quick --speed 0.3,0.5 --effect viscous_drag \
  --set viscous_drag.coefficient=120 --bed-seed 11 --noise 0.8 --offset 0.3 --rate 1000 --shift 0.05 --seed 3 \
  --cache "$OUT/truth" --bed-cache "$BEDS" -o "$OUT/csv" > /dev/null 2> "$OUT/synth.log"
# The peer: one quick pull of the plant as it is (its bed is the model's, settled here if new).
"$EXE" pull "$PLANT" --quick --speed 0.3 --bed-cache "$BEDS" -o "$OUT/peer-run" > /dev/null 2>&1
rm -rf "$OUT/peer-run"
t0=$(now)
"$EXE" pull "$PLANT" --quick --speed 0.3 --bed-cache "$BEDS" -o "$OUT/peer-run" > /dev/null 2> "$OUT/peer.log"
t1=$(now)
# Spread beds settled before the clock as well: a diagnosis with no candidate but the base's beds.
"$EXE" diagnose --model "$PLANT" --measured "$OUT"/csv/*.csv --quick --no-params --effects viscous_drag \
  --confirm 0 --cache "$OUT/pulls-beds" --bed-cache "$BEDS" > /dev/null 2> "$OUT/beds.log"
rm -rf "$OUT/pulls-beds"
t2=$(now)
"$EXE" diagnose --model "$PLANT" --measured "$OUT"/csv/*.csv --quick --params X3,X4,petiole_steel.static_friction \
  --cache "$OUT/pulls" --bed-cache "$BEDS" --json "$OUT/diagnose.json" > "$OUT/diagnose.txt" 2> "$OUT/diagnose.log"
t3=$(now)
START=$(python3 -c "
import json
d = json.load(open('$OUT/diagnose.json'))
for c in d['confirmed']['candidates']:
    if c['effect'] == 'viscous_drag': print('coefficient=%.6g' % c['best']['estimate'])
")
if [ -n "$START" ]; then START="--start $START"; fi
"$EXE" add-effect viscous_drag --model "$PLANT" --measured "$OUT"/csv/*.csv --quick $START --max-evaluations 16 \
  -o "$OUT/plant2.h5" --ledger "$OUT/ledger.json" --cache "$OUT/pulls" --bed-cache "$BEDS" \
  --json "$OUT/add.json" > "$OUT/add.txt" 2> "$OUT/add.log"
t4=$(now)
echo "load $(cut -d' ' -f1 /proc/loadavg), $(nproc) cores"
python3 - "$OUT/diagnose.json" "$OUT/add.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1])); a = json.load(open(sys.argv[2]))
print("diagnose_verdict", d["verdict"])
print("diagnose_floor_N %.3f" % d["floor_N"])
print("diagnose_screening_pulls", d["simulations"], "confirmation_pulls", d["confirmed"]["simulations"])
print("add_effect_rmse_N %.3f -> %.3f (%.2f x the floor)" % (a["rmse_before"], a["rmse_after"], a["rmse_after"] / d["floor_N"]))
print("add_effect_coefficient %.4g (truth 120)" % a["effect_params"]["coefficient"])
PY
pull_s=$(echo "$t1 - $t0" | bc)
diag_s=$(echo "$t3 - $t2" | bc)
add_s=$(echo "$t4 - $t3" | bc)
echo "pull_s = $pull_s"
echo "diagnose_s = $diag_s"
echo "add_effect_s = $add_s"
echo "diagnose_pulls_equivalent = $(echo "scale=2; $diag_s / $pull_s" | bc)"
echo "add_effect_pulls_equivalent = $(echo "scale=2; $add_s / $pull_s" | bc)"
