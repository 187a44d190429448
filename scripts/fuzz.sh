#!/usr/bin/env bash
# Builds the libFuzzer targets in build-fuzz (clang, QUASAR_FUZZ=ON) and runs
# each for SECONDS (docs/production.md).
#   scripts/fuzz.sh [SECONDS] [TARGET...]      TARGET: scene obj ply mitsuba (default all)
# Seeds come from tests/fuzz/corpus/<target> and tests/data/fuzz_regressions;
# inputs the fuzzer finds go to build-fuzz/corpus/<target> (not the source
# tree), crashes to build-fuzz/artifacts/<target>/, the log to
# build-fuzz/logs/<target>.log. Exits non-zero when any target found a crash.
# JOBS (default 2) is the build parallelism.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_EACH=${1:-300}
shift || true
TARGETS=("$@")
[ ${#TARGETS[@]} -eq 0 ] && TARGETS=(scene obj ply mitsuba)
CLANG=${CLANG:-clang-15}
CLANGXX=${CLANGXX:-clang++-15}
command -v "$CLANGXX" >/dev/null || { echo "fuzz.sh: $CLANGXX not found (apt-get install clang-15)" >&2; exit 2; }

B=build-fuzz
CC=$CLANG CXX=$CLANGXX cmake -S . -B $B -DCMAKE_BUILD_TYPE=RelWithDebInfo -DQUASAR_FUZZ=ON >/dev/null
cmake --build $B -j"${JOBS:-2}" --target "${TARGETS[@]/#/fuzz_}"

status=0
for t in "${TARGETS[@]}"; do
  mkdir -p $B/corpus/$t $B/artifacts/$t $B/logs
  log=$B/logs/$t.log
  echo "fuzz.sh: fuzz_$t for ${SECONDS_EACH} s (log $log)"
  set +e
  ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1} "$B/fuzz_$t" -max_total_time="$SECONDS_EACH" -timeout=10 \
    -rss_limit_mb=2048 -print_final_stats=1 -dict="tests/fuzz/$t.dict" -artifact_prefix="$B/artifacts/$t/" \
    "$B/corpus/$t" "tests/fuzz/corpus/$t" tests/data/fuzz_regressions >"$log" 2>&1
  rc=$?
  set -e
  # The last status line (#N DONE/pulse cov: ft: corp: exec/s) and the final stats.
  grep -E '^#[0-9]+' "$log" | tail -1 || true
  grep -E '^stat::(number_of_executed_units|peak_rss_mb)' "$log" || true
  crashes=$(ls $B/artifacts/$t | wc -l)
  echo "fuzz.sh: fuzz_$t exit $rc, $crashes artifact(s) in $B/artifacts/$t"
  [ $rc -ne 0 ] && status=1
done
exit $status
