#!/usr/bin/env bash
# kd-tree build time of a photon pass: the selection build against the
# reference build it replaced, interleaved, medians and ranges of wall and
# CPU time, and the canonical order before the build (comparison sort against
# counting sort + gather) (bench/bench_photons.cpp). Then, with --render, one photon pass
# breakdown of `quasar render --stats` on the Cornell box (trace, read-back,
# canonical order, kd build, upload) at 1e6 and 1e7 photons a pass.
# Arguments go to bench_photons, e.g.:
#   scripts/bench-photons.sh --sizes 1e6,1e7 --reps 5
#   scripts/bench-photons.sh --threads 2 --render
# Peak memory at 1e7 photons is about 2.5 GB (input, reference copy,
# scratch, trees).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
render=0
args=()
for a in "$@"; do
  if [ "$a" = "--render" ]; then render=1; else args+=("$a"); fi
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
