#!/bin/sh
# The quick pull of the compact test plant at the paper's five speeds, one core each, timed
# (the target: one quick pull in under a minute on one core, so a loop of dozens of pulls is affordable). Settles the quick bed once.
# Usage: bench/pull_quick.sh BUILD_DIR    (e.g. build/release)
set -e
BUILD=${1:-build/release}
OMP_NUM_THREADS=1 "$BUILD/bench/plantdem_pull_quick" --cache "$BUILD/bench-beds" --out "$BUILD/bench-pull" 0.1 0.2 0.3 0.4 0.5
