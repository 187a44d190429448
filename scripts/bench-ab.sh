#!/usr/bin/env bash
# A/B timing of two quasar configurations, interleaved in one run (A B A B ...),
# so that a loaded machine slows both alike. A configuration is "BINARY" or
# "ENV=VALUE ... BINARY" (a shell word list), optionally followed by "| ARGS"
# (render arguments for that side only, e.g. "build/quasar | --fast-math"). Prints samples/s of each run and
# the medians, the spread (min-max) and the ratio B/A of the medians.
# usage: scripts/bench-ab.sh "A-config" "B-config" REPS -- quasar-render-args...
#   e.g. scripts/bench-ab.sh /work/ab/base/quasar build/quasar 5 -- \
#          scenes/cornell_box.json --method pt --spp 16 --width 128 --height 128
# Each configuration gets its own POCL and program caches (warmed by one
# untimed run) unless POCL_CACHE_DIR / QUASAR_CACHE_DIR are given in it.
set -euo pipefail
NICE="${NICE:-nice -n 19}"
A="$1"; B="$2"; REPS="$3"; shift 3
[[ "${1:-}" == "--" ]] && shift
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
run() { # tag config -> samples/s on stdout
  local tag="$1" cfg="${2%%|*}" extra=""
  [[ "$2" == *"|"* ]] && extra="${2#*|}"
  shift 2
  # shellcheck disable=SC2086
  $NICE env POCL_CACHE_DIR="$TMP/kc_$tag" QUASAR_CACHE_DIR="$TMP/qc_$tag" $cfg render "$@" $extra --out "$TMP/$tag.exr" \
    --quiet --log json > "$TMP/$tag.log" 2>/dev/null
  python3 - "$TMP/$tag.log" <<'PYEOF'
import json, sys
recs = [json.loads(l) for l in open(sys.argv[1]) if l.strip().startswith("{")]
recs = [r for r in recs if r.get("type") == "pass"]
print("%.6g" % recs[-1]["samples_per_s"])
PYEOF
}
shift_args=("$@")
run A "$A" "${shift_args[@]}" > /dev/null   # warm-up: kernel compilation
run B "$B" "${shift_args[@]}" > /dev/null
a=(); b=()
for ((r = 0; r < REPS; ++r)); do
  a+=("$(run A "$A" "${shift_args[@]}")")
  b+=("$(run B "$B" "${shift_args[@]}")")
  echo "rep $r: A ${a[-1]}  B ${b[-1]}"
done
python3 - "${a[*]}" "${b[*]}" <<'PYEOF'
import statistics, sys
a = [float(x) for x in sys.argv[1].split()]; b = [float(x) for x in sys.argv[2].split()]
ma, mb = statistics.median(a), statistics.median(b)
print("A median %.4g samples/s (%.4g-%.4g)" % (ma, min(a), max(a)))
print("B median %.4g samples/s (%.4g-%.4g)" % (mb, min(b), max(b)))
print("B/A %.3f" % (mb / ma))
PYEOF
