#!/bin/sh
# Regenerates the SYNTHETIC sample scans in scans/ (see scans/PROVENANCE.md) with `plantdem synth-scan`.
# The generator is deterministic: the same commands give the same bytes. Runs from the repository
# root; pass the executable as PLANTDEM=... if it is not build/release/tools/plantdem.
set -eu
cd "$(dirname "$0")/.."
plantdem=${PLANTDEM:-build/release/tools/plantdem}

# Mother corm (paper: 64.26 x 64.46 x 83.01 mm; the longer horizontal extent on x), binary STL,
# every mesh artefact at its default count.
"$plantdem" synth-scan -o scans/taro-mother-corm.stl --preset mother --seed 1 --resolution 96
# Sister corms: ascii PLY and OBJ, every mesh artefact at its default count.
"$plantdem" synth-scan -o scans/taro-sister-corm-1.ply --preset sister1 --seed 2 --resolution 64
"$plantdem" synth-scan -o scans/taro-sister-corm-2.obj --preset sister2 --seed 3 --resolution 64
# A coarser OFF of the second sister with more holes and flipped faces, fewer duplicates.
"$plantdem" synth-scan -o scans/taro-sister-corm-2-coarse.off --preset sister2 --seed 5 --resolution 48 --holes 4 --flipped 60 --duplicates 20
# Point cloud of the mother corm (no faces): noise, two small shadowed patches (1.4 mm radius, below
# the reconstruction's bridging size) and two stray points far out. No scanner table: 2.5 mm below the
# corm it is within the wrap's bridging distance and gets joined to the corm (see PROVENANCE.md).
# Face artefacts (duplicates, flips, fins) mean nothing without faces and are off.
"$plantdem" synth-scan -o scans/taro-mother-corm-points.xyz --preset mother --seed 4 --resolution 128 --holes 2 --hole-size 0.02 --spikes 2 --islands 0 --duplicates 0 --flipped 0 --non-manifold 0
