#!/bin/sh
# Build time of the paper's plant (models/taro-paper.toml: the sample scan through mesh-to-model, two
# sister corms, three petioles, bonds, exports) and of the 12-model example library
# (models/library-example.toml), serial and with 2 threads. Wall time of the whole plantdem command,
# best of N runs (default 1), printed as a table. Never part of the tests (timing is not asserted).
#
# Serial: one core (taskset -c 0) and OMP_NUM_THREADS=1. Two threads: the plant build gets two cores and
# OMP_NUM_THREADS=2 (the sphere filling's OpenMP loops and OpenVDB's TBB pool are its parallel parts);
# the library runs `--threads 2`, one model per thread (tools/cmd_library.cpp), each model serial inside
# (OMP_NUM_THREADS=1), on two cores. Every run writes into a fresh folder, so nothing is skipped as up to
# date, and the two library catalogs are compared byte for byte.
#
# Usage: bench/build_times.sh [BUILD_DIR] [RUNS]     (e.g. bench/build_times.sh build/release 3)
set -e
BUILD=${1:-build/release}
RUNS=${2:-1}
EXE="$BUILD/tools/plantdem"
SRC=$(cd "$(dirname "$0")/.." && pwd)
[ -x "$EXE" ] || { echo "build_times.sh: no $EXE; build the plantdem target first" >&2; exit 2; }
OUT=$(mktemp -d "${TMPDIR:-/tmp}/plantdem-build-times.XXXXXX")
trap 'rm -rf "$OUT"' EXIT

# best_of LABEL CORES OMP KIND: runs the build KIND (plant, library1, library2) RUNS times into fresh
# folders, prints the best wall time in seconds.
best_of() {
  label=$1 cores=$2 omp=$3 kind=$4
  best=""
  i=0
  while [ "$i" -lt "$RUNS" ]; do
    i=$((i + 1))
    dir="$OUT/$label-$i"
    mkdir -p "$dir"
    case $kind in
      plant) set -- build "$SRC/models/taro-paper.toml" -q -o "$dir/taro-paper.h5" ;;
      library1) set -- library "$SRC/models/library-example.toml" -q --threads 1 -o "$dir" ;;
      library2) set -- library "$SRC/models/library-example.toml" -q --threads 2 -o "$dir" ;;
    esac
    t0=$(date +%s.%N)
    OMP_NUM_THREADS=$omp taskset -c "$cores" "$EXE" "$@" >"$dir.log" 2>&1 || { cat "$dir.log" >&2; exit 3; }
    t1=$(date +%s.%N)
    t=$(echo "$t1 - $t0" | bc -l)
    if [ -z "$best" ] || [ "$(echo "$t < $best" | bc -l)" = 1 ]; then best=$t; fi
  done
  echo "$best"
}

p1=$(best_of plant1 0 1 plant)
p2=$(best_of plant2 0,1 2 plant)
l1=$(best_of lib1 0 1 library1)
l2=$(best_of lib2 0,1 1 library2)
same=yes
cmp -s "$OUT/lib1-1/catalog.csv" "$OUT/lib2-1/catalog.csv" || same=NO
models=$(($(wc -l <"$OUT/lib1-1/catalog.csv") - 1))

echo "plantdem $("$EXE" --version)  $(uname -n), $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg), best of $RUNS"
printf '%-44s %12s %12s %9s\n' "build" "serial s" "2 threads s" "speed-up"
printf '%-44s %12.2f %12.2f %9.2f\n' "taro-paper.toml (1 plant)" "$p1" "$p2" "$(echo "$p1 / $p2" | bc -l)"
printf '%-44s %12.2f %12.2f %9.2f\n' "library-example.toml ($models models)" "$l1" "$l2" "$(echo "$l1 / $l2" | bc -l)"
echo "library catalogs serial vs 2 threads identical: $same"
