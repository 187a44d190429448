#!/usr/bin/env bash
# The speed-accuracy trade, measured: relMSE against a long path-traced
# reference as a function of wall-clock time, 3 seeds per point, for every
# setting a user chooses between, on the Cornell box and the paper's modified
# box. Writes out/tradeoff/results.csv, one log-log plot per scene
# (out/tradeoff/<scene>.png, seed spread as error bars) and prints the
# efficiency table 1 / (relMSE x time) at the longest budget.
#
# usage: scripts/tradeoff.sh [BUDGETS="1 3 9"] [SEEDS="1 2 3"]
#   RES=128 (resolution), REF_TIME=300 (seconds per reference), SCENES="cornell_box cornell_qs"
#   ONLY=REGEX   run only the settings whose name matches (grep -E), e.g. ONLY='std_bdd0($|_alpha|_fixed)'
# The photon settings run at the defaults unless they say otherwise: since
# the accuracy release that is a radius shrinking with alpha 0.7 from scene
# radius / 50 (std_bdd0); std_bdd0_fixed is the earlier default, a fixed
# radius of scene radius / 100.
set -euo pipefail
cd "$(dirname "$0")/.."
BUDGETS="${1:-1 3 9}"
SEEDS="${2:-1 2 3}"
RES="${RES:-128}"
REF_TIME="${REF_TIME:-300}"
SCENES="${SCENES:-cornell_box cornell_qs}"
OUT=out/tradeoff
PY=/usr/bin/python3
scripts/setup.sh
scripts/build.sh --target quasar >/dev/null
Q="${QUASAR_BIN:-build/quasar}"
mkdir -p "$OUT"

# name | options (every setting a user chooses between)
SETTINGS=(
  "pt|--method pt"
  "std_bdd0|--method standard --bdd 0"
  "std_bdd1|--method standard --bdd 1"
  "std_bdd2|--method standard --bdd 2"
  "qs_main_bdd0|--method qs --bdd 0 --variant main"
  "qs_alt_bdd0|--method qs --bdd 0 --variant alt"
  "qs_main_bdd1|--method qs --bdd 1 --variant main"
  "std_bdd0_photons50k|--method standard --bdd 0 --photons 50000"
  "std_bdd0_photons800k|--method standard --bdd 0 --photons 800000"
  "std_bdd0_knn32|--method standard --bdd 0 --knn 32 --radius 0.02"
  "std_bdd0_radius2x|--method standard --bdd 0 --radius 0.0096"
  "std_bdd0_fixed|--method standard --bdd 0 --alpha 1"
  "std_bdd0_alpha0.5|--method standard --bdd 0 --alpha 0.5"
  "std_bdd0_alpha0.9|--method standard --bdd 0 --alpha 0.9"
  "std_bdd0_fastmath|--method standard --bdd 0 --fast-math"
  "pt_fastmath|--method pt --fast-math"
)

# Results of earlier runs for other scenes are kept (SCENES=... runs one at a time).
CSV="$OUT/results.csv"
[ -f "$CSV" ] || echo "scene,setting,budget_s,seed,seconds,spp,rel_mse,mse" > "$CSV"
# (With ONLY, only the rows of the settings run again are replaced.)
for scene in $SCENES; do
  if [ -n "${ONLY:-}" ]; then
    awk -F, -v sc="$scene" -v re="$ONLY" '!($1 == sc && $2 ~ re)' "$CSV" > "$CSV.tmp" || true
  else
    grep -v "^$scene," "$CSV" > "$CSV.tmp" || true
  fi
  mv "$CSV.tmp" "$CSV"
done
for scene in $SCENES; do
  ref="$OUT/${scene}_reference.exr"
  # A reference is reused only if it was made at this resolution and length.
  if [ ! -f "$ref" ] || [ "$(cat "$ref.settings" 2>/dev/null)" != "$RES $REF_TIME" ]; then
    echo "tradeoff: $scene reference, path tracing for $REF_TIME s"
    $Q render "scenes/$scene.json" --method pt --time "$REF_TIME" --spp-per-pass 16 --seed 999 \
      --width "$RES" --height "$RES" --out "$ref" --quiet
    echo "$RES $REF_TIME" > "$ref.settings"
  fi
  for s in "${SETTINGS[@]}"; do
    name="${s%%|*}"; opts="${s#*|}"
    if [ -n "${ONLY:-}" ] && ! echo "$name" | grep -Eq "$ONLY"; then continue; fi
    for b in $BUDGETS; do
      for seed in $SEEDS; do
        img="$OUT/${scene}_${name}_${b}s_${seed}.exr"
        # shellcheck disable=SC2086
        # shellcheck disable=SC2086
        $Q render "scenes/$scene.json" $opts --time "$b" --seed "$seed" --width "$RES" --height "$RES" \
          --out "$img" --log json --quiet > "$img.log"
        secs=$($PY -c 'import json,sys; r=[json.loads(l) for l in open(sys.argv[1]) if l.strip()]; r=[x for x in r if x.get("type")=="pass"]; print(r[-1]["elapsed_s"], r[-1]["spp"])' "$img.log")
        cmp=$($Q compare "$img" "$ref" --json | $PY -c 'import json,sys; a=json.load(sys.stdin)["results"]["a"]["all"]; print(a["rel_mse"], a["mse"])')
        echo "$scene,$name,$b,$seed,${secs% *},${secs#* },${cmp% *},${cmp#* }" >> "$CSV"
      done
    done
    echo "tradeoff: $scene $name done"
  done
done
$PY scripts/tradeoff_plot.py "$CSV" "$OUT"
