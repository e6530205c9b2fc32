#!/bin/sh
# The paper-size pull (300 x 300 x 200 mm trough, 37,875 soil spheres, dt 4.6 % of the Rayleigh step)
# of the compact test plant at 0.3 m/s. Settling the bed once takes long (it is cached); the pull is cut
# at MAX_TIME s simulated and the table extrapolates the wall time of the paper's 3 s.
# Usage: bench/pull_paper.sh BUILD_DIR [MAX_TIME] [THREADS]
set -e
BUILD=${1:-build/release}
OMP_NUM_THREADS=${3:-2} "$BUILD/bench/plantdem_pull_quick" --paper --max-time "${2:-0.05}" \
  --cache "$BUILD/bench-beds" --out "$BUILD/bench-pull" 0.3
