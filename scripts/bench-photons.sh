#!/usr/bin/env bash
# kd-tree build time of a photon pass: the selection build against the
# reference build it replaced, interleaved, medians and ranges of wall and
# CPU time, and the canonical order before the build (comparison sort against
# counting sort + gather) (bench/bench_photons.cpp). Then, with --render, one photon pass
# breakdown of `quasar render --stats` on the Cornell box (trace, read-back,
# canonical order, kd build, upload) at 1e6 and 1e7 photons a pass. With
# --pipeline, the photon pipeline off against on (--photon-pipeline: the next
# pass's photons traced during this pass's build) at 1e7 photons a pass, six
# passes, three interleaved rounds: each run's wall time and the later passes'
# --stats line (docs/performance.md, "Session 14"; DEVICE=SEL picks the device).
# Arguments go to bench_photons, e.g.:
#   scripts/bench-photons.sh --sizes 1e6,1e7 --reps 5
#   scripts/bench-photons.sh --threads 2 --render
#   scripts/bench-photons.sh --sizes 1e6 --reps 1 --pipeline
# Peak memory at 1e7 photons is about 2.5 GB (input, reference copy,
# scratch, trees).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
render=0
pipeline=0
args=()
for a in "$@"; do
  case "$a" in
    --render) render=1 ;;
    --pipeline) pipeline=1 ;;
    *) args+=("$a") ;;
  esac
done
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j2 --target bench_photons quasar
./build/bench_photons "${args[@]+"${args[@]}"}"
if [ "$render" = 1 ]; then
  out="$(mktemp -d)"
  trap 'rm -rf "$out"' EXIT
  for n in 1000000 10000000; do
    echo "cornell_box, standard BDD 0, $n photons a pass, 2 passes, 64 x 64:"
    ./build/quasar render scenes/cornell_box.json --method standard --photons "$n" --spp 2 --width 64 --height 64 \
      --stats --quiet --out "$out/x.exr" 2>&1 | grep -E "stats: photon" || true
  done
fi
if [ "$pipeline" = 1 ]; then
  out="$(mktemp -d)"
  trap 'rm -rf "$out"' EXIT
  echo "cornell_box, standard BDD 0, 1e7 photons a pass, 6 passes, 64 x 64: --photon-pipeline off / on"
  for round in 1 2 3; do
    for p in off on; do
      t0=$(date +%s.%N)
      ./build/quasar render scenes/cornell_box.json --method standard --photons 10000000 --spp 6 --width 64 \
        --height 64 --seed 7 --photon-pipeline "$p" ${DEVICE:+--device "$DEVICE"} --stats --quiet \
        --out "$out/p$p.exr" 2> "$out/p$p.err"
      t1=$(date +%s.%N)
      echo "round $round, pipeline $p: $(awk -v a="$t0" -v b="$t1" 'BEGIN {printf "%.2f s", b - a}') whole run"
      grep "photon passes 2-" "$out/p$p.err" | sed 's/^stats: /  /'
    done
  done
fi
