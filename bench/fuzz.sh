#!/usr/bin/env bash
# Open-ended fuzzing of one reader with clang's libFuzzer, AddressSanitizer and UBSan.
#   bench/fuzz.sh TARGET [SECONDS=3600] [BUILD_DIR=build/fuzz]
# TARGET: scan | recipe | scenario | plan | csv | ledger (fuzz/fuzz_TARGET.cpp). The seed corpus
# (fuzz/corpus/TARGET plus the project's sample inputs) is copied to a work folder that grows as the
# fuzzer finds new paths; a crash, a sanitizer report, a hang over 30 s (FUZZ_TIMEOUT=S: wall seconds, so
# raise it on a loaded machine, where a slow unit waits for a core) or an internal error reaching the
# user (fuzz/fuzz_target.hpp) stops it and leaves the input in ARTIFACTS. The last lines are
#   target = T, seconds = S, runs = N, corpus = N, findings = N, artifacts = DIR
# A finding belongs in fuzz/corpus/TARGET/ once fixed, so the default test run replays it.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"; top="$here/.."
target="${1:?usage: bench/fuzz.sh TARGET [SECONDS] [BUILD_DIR]}"; secs="${2:-3600}"
build="${3:-$top/build/fuzz}"
case "$target" in scan|recipe|scenario|plan|csv|ledger) ;; *) echo "unknown target '$target'" >&2; exit 2;; esac
command -v clang++ >/dev/null || { echo "clang++ not found (Debian package clang)" >&2; exit 2; }

if [[ ! -f "$build/build.ninja" ]]; then
  CC=clang CXX=clang++ cmake -S "$top" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DPLANTDEM_FUZZ=ON -DPLANTDEM_BUILD_TESTS=OFF -DPLANTDEM_BUILD_BENCH=OFF \
    -DCMAKE_CXX_FLAGS="-fsanitize=address,undefined -fno-omit-frame-pointer" \
    -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" >/dev/null
fi
cmake --build "$build" --target "plantdem_fuzz_$target" >&2

work="$(mktemp -d /tmp/plantdem_fuzz_${target}.XXXXXX)"
mkdir -p "$work/corpus" "$work/artifacts"
cp "$top/fuzz/corpus/$target/"* "$work/corpus/"
case "$target" in
  recipe) cp "$top"/models/*.toml "$work/corpus/" ;;
  scenario) cp "$top"/tests/validation/scenarios/*.toml "$top/bench/trough.toml" "$work/corpus/" ;;
esac
log="$work/fuzz.log"
set +e
ASAN_OPTIONS=detect_leaks=0 "$build/fuzz/plantdem_fuzz_$target" "$work/corpus" \
  -max_total_time="$secs" -timeout="${FUZZ_TIMEOUT:-30}" -rss_limit_mb=4096 -max_len=65536 -print_final_stats=1 \
  -artifact_prefix="$work/artifacts/" > "$log" 2>&1
set -e
runs="$(grep -E '^stat::number_of_executed_units' "$log" | awk '{print $2}')"
findings="$(find "$work/artifacts" -type f | wc -l)"
echo "target = $target"
echo "seconds = $secs"
echo "runs = ${runs:-0}"
echo "corpus = $(find "$work/corpus" -type f | wc -l)"
echo "findings = $findings"
echo "artifacts = $work/artifacts (log: $log)"
