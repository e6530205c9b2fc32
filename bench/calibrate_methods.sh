#!/bin/sh
# Simulations and wall time of each calibration method (single_factor, plackett_burman, steepest_ascent,
# bobyqa) on the same plan, with the index each reaches: the question whether BOBYQA beats the
# paper's climb for the same number of simulations or fewer.
# Usage: bench/calibrate_methods.sh BUILD_DIR [BASE.toml]
#   BASE.toml: a plan without [method] and [output] tables ([model], [measured], [index], [[parameter]]
#   with lower and upper); measured paths relative to BASE's folder. Without BASE: the closed-form
#   surrogate (calibration/surrogate.hpp) on X1-X5 at 0.2 and 0.4 m/s, where a simulation takes about a
#   millisecond (the counts are what it measures; the times are the calibration's own overhead).
# Env: MAX_EVALUATIONS (bobyqa budget, default 60), STEPS (climb steps, 11), LEVELS (single-factor levels
#   per factor, 6), NP (> 1: run each method under mpirun -np NP).
# simulations_method: before the identifiability check (2n more simulations per condition at the optimum).
# Output: BUILD_DIR/bench-calibrate/methods.csv: method,evaluations,simulations,simulations_method,wall_s,index,R_C,R_L
set -e
BUILD=${1:-build/release}
BASE=$2
OUT="$BUILD/bench-calibrate"
rm -rf "$OUT"
mkdir -p "$OUT"
if [ -z "$BASE" ]; then
  "$BUILD/bench/plantdem_surrogate_curves" "$OUT" 0.2 0.4 > /dev/null
  BASE="$OUT/base.toml"
  cat > "$BASE" <<'TOML'
[model]
surrogate = "analytic"

[measured]
files = ["bench_0.2.csv", "bench_0.4.csv"]

[[parameter]]
name = "X1"
lower = 6.0e9
upper = 1.0e10
[[parameter]]
name = "X2"
lower = 9.0e8
upper = 1.5e9
[[parameter]]
name = "X3"
lower = 4.5e6
upper = 8.5e6
[[parameter]]
name = "X4"
lower = 7.0e4
upper = 1.6e5
[[parameter]]
name = "X5"
lower = 2.0e6
upper = 6.0e6
TOML
fi
BASE_DIR=$(cd "$(dirname "$BASE")" && pwd)
EXE=$(cd "$BUILD" && pwd)/tools/plantdem
[ -x "$EXE" ] || EXE=$(cd "$BUILD" && pwd)/plantdem
RUN=""
if [ "${NP:-1}" -gt 1 ]; then
  RUN="mpirun -np $NP"
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
fi
echo "method,evaluations,simulations,simulations_method,wall_s,index,R_C,R_L" > "$OUT/methods.csv"
for m in single_factor plackett_burman steepest_ascent bobyqa; do
  plan="$BASE_DIR/calibrate_bench_$m.toml"
  cp "$BASE" "$plan"
  case $m in
    single_factor) extra="levels = ${LEVELS:-6}" ;;
    steepest_ascent) extra="steps = ${STEPS:-11}" ;;
    bobyqa) extra="max_evaluations = ${MAX_EVALUATIONS:-60}" ;;
    *) extra="" ;;
  esac
  printf '\n[method]\nname = "%s"\n%s\n\n[output]\ndir = "%s"\n' "$m" "$extra" "$(cd "$OUT" && pwd)/$m" >> "$plan"
  t0=$(date +%s.%N)
  $RUN "$EXE" calibrate -q --no-plots --fresh "$plan" --json "$OUT/$m.json" > "$OUT/$m.log"
  t1=$(date +%s.%N)
  rm -f "$plan"
  python3 - "$OUT/$m.json" "$m" "$t0" "$t1" >> "$OUT/methods.csv" <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
o = j.get("optimum")
if o is None:  # screening methods: their best evaluated run
    best = None
    for f in (j["result"].get("factors") or []):
        for l in f["levels"]:
            if best is None or l["index"] > best["index"]: best = l
    for r in (j["result"].get("runs") or []):
        if best is None or r["index"] > best["index"]: best = r
    o = best
print("%s,%d,%d,%d,%.3f,%.6f,%.6f,%.6f" % (sys.argv[2], j["evaluations"], j["simulations"], j["simulations_method"],
      float(sys.argv[4]) - float(sys.argv[3]), o["index"], o["R_C"], o["R_L"]))
PY
done
cat "$OUT/methods.csv"
