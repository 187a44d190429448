#!/usr/bin/env bash
# Distributed rendering on this machine (docs/distributed.md): throughput of
# 1 and 2 MPI ranks on the same scene and time budget, as samples per second
# and as the scaling efficiency (2-rank rate / (2 x 1-rank rate)), once with
# PoCL's default threads (every rank uses every core) and once with one
# thread per rank (POCL_MAX_PTHREAD_COUNT=1, the distribution alone); then the
# reduction time per MB of accumulation buffer at three film sizes.
# Every mpirun here has --bind-to none: Open MPI binds each rank to one core
# by default, which confines PoCL's worker threads to that core (measured:
# one bound rank renders at half the speed of the same process unbound).
# usage: scripts/bench-mpi.sh [SECONDS_PER_RUN=10] [extra render flags, e.g. --device SEL]
set -euo pipefail
cd "$(dirname "$0")/.."
T="${1:-10}"; shift || true
scripts/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"$(nproc)" --target quasar-mpi >/dev/null
Q="${QUASAR_BIN:-build/quasar-mpi}"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl=self,vader
LOG=$(mktemp /tmp/quasar-bench-mpi.XXXXXX)
mkdir -p out/bench
# Prints "spp seconds" of the run logged in $LOG ("wrote ... (N spp in T s)").
spp_and_seconds() { sed -n 's/.*(\([0-9]*\) spp in \([0-9.]*\) s).*/\1 \2/p' "$LOG" | tail -1; }

echo "== throughput (cornell_box, 256 x 256, ${T} s per run, $(nproc) cores) =="
printf "%-26s %-18s %6s %14s %12s\n" "PoCL threads" method ranks "samples/s" efficiency
for threads in default 1; do
  for m in "pt" "standard --bdd 1"; do
    base=""
    for ranks in 1 2; do
      env_threads=()
      [ "$threads" = 1 ] && env_threads=(-x POCL_MAX_PTHREAD_COUNT=1)
      # shellcheck disable=SC2086
      mpirun -np "$ranks" --oversubscribe --bind-to none "${env_threads[@]}" "$Q" render scenes/cornell_box.json --method $m \
        --time "$T" --spp-per-pass 4 --out out/bench/mpi.exr "$@" > "$LOG" 2>&1
      read -r spp secs < <(spp_and_seconds)
      rate=$(awk -v s="$spp" -v t="$secs" 'BEGIN { printf "%.4g", s * 256 * 256 / t }')
      if [ -z "$base" ]; then base=$rate; eff="-"; else
        eff=$(awk -v r="$rate" -v b="$base" -v k="$ranks" 'BEGIN { printf "%.2f", r / (k * b) }'); fi
      printf "%-26s %-18s %6s %14s %12s\n" "$threads" "$m" "$ranks" "$rate" "$eff"
    done
  done
done

echo "== reduction to rank 0 (2 ranks, path tracer, 1 spp per pass, reduce every 0.2 s) =="
printf "%-12s %12s %12s %14s %14s\n" film "MiB/rank" reductions "ms each" "ms per MiB"
for size in 256 512 1024; do
  mpirun -np 2 --oversubscribe --bind-to none "$Q" render scenes/cornell_box.json --width "$size" --height "$size" --time 3 \
    --checkpoint-every 0.2 --out out/bench/mpi_reduce.exr "$@" > "$LOG" 2>&1
  sed -n 's/^distributed: 2 ranks, \([0-9]*\) reductions of \([0-9.]*\) MiB per rank: \([0-9.]*\) ms each reducing (\([0-9.]*\) ms\/MiB).*/\1 \2 \3 \4/p' "$LOG" |
    while read -r n mib ms per; do printf "%-12s %12s %12s %14s %14s\n" "${size}x${size}" "$mib" "$n" "$ms" "$per"; done
done
rm -f "$LOG"
