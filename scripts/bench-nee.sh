#!/usr/bin/env bash
# Next-event estimation on area lights: noise at equal samples and samples/s of the
# strategies of kernels/shared/lights.h (docs/performance.md, "Light sampling"), one binary,
# each strategy a copy of kernels/ with other defaults (QUASAR_KERNEL_DIR):
#   tri    LIGHT_SPH_RECT 0, LIGHT_AREA_BELOW_SR 0     spherical triangles (before this step)
#   rect   LIGHT_SPH_RECT 1, LIGHT_AREA_BELOW_SR 0     one spherical rectangle per quad light
#   area   LIGHT_AREA_BELOW_SR 1e30                    uniform by area (Mitsuba 3's rule)
#   rule   LIGHT_SPH_RECT 1, LIGHT_AREA_BELOW_SR $RULE area below RULE sr (A cos / d^2), else solid angle
#   trirule LIGHT_SPH_RECT 0, LIGHT_AREA_BELOW_SR $RULE  the same rule over spherical triangles
# Noise: two renders of SPP spp with seeds 1 and 2; relMSE(seed 1, seed 2) / 2 is one render's
# relMSE (no reference, so no reference noise), times SPP its noise per sample. Speed: the
# medians of REPS interleaved runs (scripts/bench-ab.sh's method, A B C D A B C D ...).
# Efficiency = 1 / (noise per sample / (samples/s)) = samples/s / noise per sample.
#   scripts/bench-nee.sh            SCENES="cornell_box cornell_glossy_ggx near_light" SPP=64 REPS=3
#                                   TIME_SPP=16 RES=128 RULE=0.1 VARIANTS="tri rect area rule"
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
cd "$ROOT"
NICE="${NICE:-nice -n 19}"
SCENES="${SCENES:-cornell_box cornell_glossy_ggx near_light}"
SPP="${SPP:-64}"
TIME_SPP="${TIME_SPP:-16}"
REPS="${REPS:-3}"
RES="${RES:-128}"
RULE="${RULE:-0.1}"
VARIANTS="${VARIANTS:-tri rect area rule}"
Q="${QUASAR_BIN:-build/quasar}"
[ -x "$Q" ] || { echo "bench-nee: $Q: no quasar binary (build first or set QUASAR_BIN)" >&2; exit 1; }
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT

defaults() { # variant -> "SPH_RECT BELOW_SR"
  case "$1" in
    tri) echo "0 0.0f" ;;
    trirule) echo "0 ${RULE}f" ;;
    rect) echo "1 0.0f" ;;
    area) echo "1 1e30f" ;;
    rule) echo "1 ${RULE}f" ;;
    *) echo "bench-nee: unknown variant \"$1\" (tri rect area rule)" >&2; exit 2 ;;
  esac
}
for v in $VARIANTS; do
  read -r rect below <<< "$(defaults "$v")"
  cp -r kernels "$TMP/k_$v"
  sed -i -e "s/^#define LIGHT_SPH_RECT .*/#define LIGHT_SPH_RECT $rect/" \
    -e "s/^#define LIGHT_AREA_BELOW_SR .*/#define LIGHT_AREA_BELOW_SR $below/" "$TMP/k_$v/shared/lights.h"
  grep -q "^#define LIGHT_SPH_RECT $rect\$" "$TMP/k_$v/shared/lights.h" || { echo "bench-nee: lights.h defaults not found" >&2; exit 1; }
done
run() { # variant scene spp seed out -> samples/s
  $NICE env QUASAR_KERNEL_DIR="$TMP/k_$1" POCL_CACHE_DIR="$TMP/kc_$1" QUASAR_CACHE_DIR="$TMP/qc_$1" \
    "$Q" render "scenes/$2.json" --method pt --spp "$3" --seed "$4" --width "$RES" --height "$RES" \
    --out "$5" --quiet --log json > "$5.log" 2>/dev/null
  python3 -c 'import json,sys; r=[json.loads(l) for l in open(sys.argv[1]) if l.strip().startswith("{")]; r=[x for x in r if x.get("type")=="pass"]; print("%.6g" % r[-1]["samples_per_s"])' "$5.log"
}
relmse() {
  "$Q" compare "$1" "$2" --json | python3 -c 'import json,sys; a=json.load(sys.stdin)["results"]["a"]["all"]; print(a["rel_mse"], a["mean"], a["mean_reference"])'
}
printf "%-20s %-5s %12s %14s %12s %10s %12s\n" scene var relMSE@spp noise/sample samples/s mean efficiency
for scene in $SCENES; do
  declare -A SPS=()
  for v in $VARIANTS; do run "$v" "$scene" 1 9 "$TMP/warm.exr" > /dev/null; done  # program caches
  for ((r = 0; r < REPS; ++r)); do
    for v in $VARIANTS; do SPS[$v]+="$(run "$v" "$scene" "$TIME_SPP" $((100 + r)) "$TMP/t.exr") "; done
  done
  for v in $VARIANTS; do
    run "$v" "$scene" "$SPP" 1 "$TMP/$scene-$v-1.exr" > /dev/null
    run "$v" "$scene" "$SPP" 2 "$TMP/$scene-$v-2.exr" > /dev/null
    read -r rm mean _ <<< "$(relmse "$TMP/$scene-$v-1.exr" "$TMP/$scene-$v-2.exr")"
    python3 - "$scene" "$v" "$rm" "$SPP" "${SPS[$v]}" "$mean" <<'PYEOF'
import statistics, sys
scene, v, rm, spp, sps, mean = sys.argv[1], sys.argv[2], float(sys.argv[3]) / 2, int(sys.argv[4]), sys.argv[5], float(sys.argv[6])
s = [float(x) for x in sps.split()]
med = statistics.median(s)
per = rm * spp
print("%-20s %-5s %12.4g %14.4g %12.4g %10.6f %12.4g   (samples/s %s)" % (scene, v, rm, per, med, mean, med / per, " ".join("%.4g" % x for x in s)))
PYEOF
  done
  unset SPS
done
