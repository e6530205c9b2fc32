#!/usr/bin/env bash
# plantdem's DEM solver against LIGGGHTS-PUBLIC 3.8 on the paper's settled soil trough
# (../shared/peers/README.md): same bed (common/settled.data, 37,875 spheres), same Hertz-Mindlin +
# CDT rolling friction with the same parameters, same step (5.84e-6 s), same skin (2 mm), 2000
# untimed then 10,000 timed steps, timed the same way (the loop over the timed steps only).
# Configurations run interleaved, REPS times each; medians are reported because the machine drifts.
#
#   bench/solver_vs_liggghts.sh [PLANTDEM_BENCH_EXE]
#   env: REPS (3), NBENCH (10000), NRELAX (2000), PEERS (/work/shared/peers or ../shared/peers)
# The last lines are `ratio_1thread = X` (plantdem 1 thread / LIGGGHTS 1 rank, particle-steps/s) and
# `speedup_2threads = Y` (plantdem 2 threads / plantdem 1 thread).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
exe="${1:-${PLANTDEM_BENCH_EXE:-$here/../build/release/bench/plantdem_trough_bench}}"
reps="${REPS:-3}"
nbench="${NBENCH:-10000}"
nrelax="${NRELAX:-2000}"
peers="${PEERS:-}"
if [[ -z "$peers" ]]; then
  for p in /work/shared/peers "$here/../../shared/peers"; do [[ -d "$p" ]] && peers="$p" && break; done
fi
[[ -d "$peers" ]] || { echo "peer decks not found (set PEERS)" >&2; exit 2; }
[[ -x "$exe" ]] || { echo "plantdem bench driver not found: $exe (build target plantdem_trough_bench)" >&2; exit 2; }
command -v liggghts >/dev/null || { echo "liggghts not installed (Debian package liggghts)" >&2; exit 2; }

work="$(mktemp -d /tmp/plantdem_bench.XXXXXX)"
trap 'rm -rf "$work"' EXIT
cp -r "$peers"/. "$work"/           # the peer folder is read-only where CI lays it
cp "$here/trough.toml" "$work/common/trough.toml"
natoms=37875
mpi=(mpirun --allow-run-as-root --oversubscribe -np)

lig() {  # ranks -> particle-steps/s
  local np="$1" log="$work/lig_np$1_$RANDOM.log"
  (cd "$work/liggghts" && "${mpi[@]}" "$np" liggghts -in in.bench -var coh 0 -var nbench "$nbench" \
     -var nrelax "$nrelax" -log "$log" -screen none)
  local loop
  loop="$(grep -E "^Loop time of .* for $nbench steps" "$log" | head -1 | awk '{print $4}')"
  awk -v n="$natoms" -v s="$nbench" -v l="$loop" 'BEGIN{printf "%.5e\n", n*s/l}'
}

pdm() {  # threads -> particle-steps/s ; also records bytes per particle
  local out
  out="$(OMP_NUM_THREADS="$1" OMP_PROC_BIND=close "$exe" "$work/common/trough.toml" "$nbench" "$nrelax" "$1")"
  echo "$out" | awk -F' = ' '/^bytes_per_particle/{print $2}' > "$work/bytes"
  echo "$out" | awk -F' = ' '/^contacts/{print $2}' > "$work/contacts"
  echo "$out" | awk -F' = ' '/^particle_steps_per_s/{print $2}'
}

median() { sort -g | awk '{a[NR]=$1} END{ if (NR%2) print a[(NR+1)/2]; else printf "%.5e\n", (a[NR/2]+a[NR/2+1])/2 }'; }

: > "$work/l1"; : > "$work/l2"; : > "$work/p1"; : > "$work/p2"
for ((r = 1; r <= reps; ++r)); do
  a="$(lig 1)"; echo "$a" >> "$work/l1"
  b="$(pdm 1)"; echo "$b" >> "$work/p1"
  c="$(lig 2)"; echo "$c" >> "$work/l2"
  d="$(pdm 2)"; echo "$d" >> "$work/p2"
  echo "rep $r: liggghts 1 rank $a | plantdem 1 thread $b | liggghts 2 ranks $c | plantdem 2 threads $d particle-steps/s" >&2
done
l1="$(median < "$work/l1")"; l2="$(median < "$work/l2")"
p1="$(median < "$work/p1")"; p2="$(median < "$work/p2")"
echo "# median of $reps runs, $nbench timed steps after $nrelax, $natoms particles, dt 5.84e-6 s, skin 2 mm"
echo "liggghts_1rank_particle_steps_per_s = $l1"
echo "liggghts_2ranks_particle_steps_per_s = $l2"
echo "plantdem_1thread_particle_steps_per_s = $p1"
echo "plantdem_2threads_particle_steps_per_s = $p2"
echo "plantdem_contacts_at_end = $(cat "$work/contacts")"
echo "plantdem_bytes_per_particle = $(cat "$work/bytes")"
awk -v a="$p1" -v b="$l1" 'BEGIN{printf "ratio_1thread = %.3f\n", a/b}'
awk -v a="$p2" -v b="$p1" 'BEGIN{printf "speedup_2threads = %.3f\n", a/b}'
