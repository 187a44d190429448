#!/usr/bin/env bash
# The integrator's end-of-session benchmark set (docs/performance.md, "Quiet-machine
# figures, 2026-12-23"): render A/B of a base binary against this build (pt, standard,
# qs), megakernel against wavefront, the path tracer's throughput roulette off and on,
# BVH 4- against 8-wide, bench_trace, bench_photons of both binaries, then
# bench-peers.sh at T = 20 s with the roulette off and on. Run it on an idle machine
# (about 25 minutes; the bench-peers reference is cached after the first run).
# usage: scripts/bench-quiet.sh BASE_DIR [BUILD_DIR]
#   BASE_DIR holds quasar and bench_photons of the commit to compare against;
#   BUILD_DIR (default build) holds this tree's quasar, bench_trace, bench_photons.
set -uo pipefail
cd "$(dirname "$0")/.."
BASE_DIR="${1:?usage: scripts/bench-quiet.sh BASE_DIR [BUILD_DIR]}"
BUILD="${2:-build}"
B="$PWD/$BUILD/quasar"; BASE="$BASE_DIR/quasar"
export QUASAR_BIN="$B"
RR="$(mktemp -d)"
trap 'rm -rf "$RR"' EXIT
cp -r kernels "$RR/kernels"
sed -i "s/^#define WALK_PT_THROUGHPUT_RR 1/#define WALK_PT_THROUGHPUT_RR 0/" "$RR/kernels/shared/path_walk.h"
grep -q "^#define WALK_PT_THROUGHPUT_RR 0" "$RR/kernels/shared/path_walk.h" || { echo "bench-quiet: could not switch the roulette off" >&2; exit 1; }
S=(--width 256 --height 256)
echo "== base vs this build: cornell_box pt"; scripts/bench-ab.sh "$BASE" "$B" 3 -- scenes/cornell_box.json --method pt --spp 16 "${S[@]}"
echo "== base vs this build: cornell_box standard bdd 0"; scripts/bench-ab.sh "$BASE" "$B" 3 -- scenes/cornell_box.json --method standard --bdd 0 --photons 50000 --spp 8 "${S[@]}"
echo "== base vs this build: cornell_qs qs bdd 0"; scripts/bench-ab.sh "$BASE" "$B" 3 -- scenes/cornell_qs.json --method qs --bdd 0 --spp 8 "${S[@]}"
echo "== megakernel vs wavefront: cornell_box pt"; scripts/bench-ab.sh "$B | --pt-kernel mega" "$B | --pt-kernel wavefront" 3 -- scenes/cornell_box.json --method pt --spp 16 "${S[@]}"
echo "== roulette off vs on: cornell_box pt"; scripts/bench-ab.sh "QUASAR_KERNEL_DIR=$RR/kernels $B" "$B" 3 -- scenes/cornell_box.json --method pt --spp 16 "${S[@]}"
echo "== bvh 4 vs 8: cornell_box pt"; scripts/bench-ab.sh "$B | --bvh 4" "$B | --bvh 8" 3 -- scenes/cornell_box.json --method pt --spp 16 "${S[@]}"
echo "== bench_trace"; "$BUILD/bench_trace" --bvh 4,8 --rays 5e5
echo "== bench_photons, this build"; "$BUILD/bench_photons" --sizes 1e6,1e7 --reps 3
echo "== bench_photons, base"; "$BASE_DIR/bench_photons" --sizes 1e6,1e7 --reps 3
echo "== bench-peers 20, roulette off"; QUASAR_KERNEL_DIR="$RR/kernels" scripts/bench-peers.sh 20
echo "== bench-peers 20, roulette on (the default)"; scripts/bench-peers.sh 20
