#!/usr/bin/env bash
# The paper's figure 2 (method.md section 6): a 3 mm plate of scattering
# medium (IOR 1.5, sigma_s 7.5 /mm, HG g = 0.9) on a checkerboard sheet, BDD 1,
# the standard method (volume scattering truly diffuse) against the
# quasi-specular medium, at equal wall-clock time, with a long path-traced
# reference. Prints, per region (under the plate; there, checker edges and
# cell centres; the paper outside), relMSE split into the image's own noise,
# its bias^2 and the reference's noise, and the mean ratio; writes the images
# and a side-by-side PNG to out/fig2/. Transport is not truncated.
#
# usage: scripts/fig2.sh [BUDGET_SECONDS=30]
#   REF_TIME=S   seconds of the path-traced reference (default 10 x budget; an
#                existing reference at least that long is reused)
#   REF2_TIME=S  also render a second, independent reference (seed 777) for S
#                seconds (an existing one is reused): the two are merged
#                (weighted by time) into the reference the methods are scored
#                against, and their difference measures the reference's own
#                noise, which is subtracted from each relMSE (relMSE against a
#                noisy reference = the method's error + the reference's noise).
#                The path tracer is slow under the plate (no next-event
#                estimation through the dielectric boundary: only paths that
#                leave the plate and hit the lamp count), so without a second
#                reference the table mostly measures the reference.
#   PHOTONS=N (default 200000)   WIDTH/HEIGHT (default: the scene's 384 x 256)
#   RADIUS=R     gather radius for both methods, fixed, metres (default 0.001: below
#                the plate's 3 mm and its 1.3 mm transport mean free path, over
#                which the radiance in the plate varies; the scene default,
#                scene radius / 100 = 2.3 mm, left both methods ~10 % dark
#                under the plate even with the boundary correction of
#                kernels/shared/volume_gather.h, and ~45 % dark without it;
#                at 1 mm the standard method is still ~3 % dark)
#   QUASAR_BIN=PATH  use this binary (default build/quasar, built first)
#   TABLE_ONLY=1 reuse the renders of an earlier run, print the table only
set -euo pipefail
cd "$(dirname "$0")/.."
BUDGET="${1:-30}"
REF_TIME="${REF_TIME:-$((BUDGET * 10))}"
PHOTONS="${PHOTONS:-200000}"
RADIUS="${RADIUS:-0.001}"
SCENE=scenes/plate_hg.json
OUT="${FIG2_OUT:-out/fig2}"
PY=/usr/bin/python3
RES=()
[ -n "${WIDTH:-}" ] && RES+=(--width "$WIDTH")
[ -n "${HEIGHT:-}" ] && RES+=(--height "$HEIGHT")
if [ -z "${QUASAR_BIN:-}" ]; then
  scripts/setup.sh
  scripts/build.sh --target quasar >/dev/null
fi
Q="${QUASAR_BIN:-build/quasar}"
# shellcheck source=scripts/figure_lib.sh
. scripts/figure_lib.sh
mkdir -p "$OUT"
# No depth cap: paths end by Russian roulette (kernels/shared/path_depth.h).
COMMON=("${RES[@]}")

REF="$OUT/reference_pt.exr"
if [ -f "$REF" ] && [ -f "$OUT/reference_time" ] && [ "$(cat "$OUT/reference_time")" -ge "$REF_TIME" ]; then
  echo "fig2: reusing $REF ($(cat "$OUT/reference_time") s of path tracing)"
else
  echo "fig2: path-traced reference, $REF_TIME s"
  $Q render "$SCENE" --method pt --time "$REF_TIME" --spp-per-pass 8 --seed 12345 "${COMMON[@]}" --out "$REF" --quiet
  echo "$REF_TIME" > "$OUT/reference_time"
fi
REF2="$OUT/reference2_pt.exr"
if [ "${REF2_TIME:-0}" -gt 0 ] && [ ! -f "$REF2" ]; then
  echo "fig2: second path-traced reference, $REF2_TIME s"
  $Q render "$SCENE" --method pt --time "$REF2_TIME" --spp-per-pass 8 --seed 777 "${COMMON[@]}" --out "$REF2" --quiet
  echo "$REF2_TIME" > "$OUT/reference2_time"
fi
T1=$(cat "$OUT/reference_time")
if [ -f "$REF2" ]; then
  T2=$(cat "$OUT/reference2_time")
  W1=$($PY -c "print($T1 / ($T1 + $T2))"); W2=$($PY -c "print($T2 / ($T1 + $T2))")
  oiiotool "$REF" --mulc "$W1" "$REF2" --mulc "$W2" --add -o "$OUT/reference_merged.exr"
  SCORE_REF="$OUT/reference_merged.exr"
else
  SCORE_REF="$REF"
fi

# Regions (scripts/regions.py): under the plate (first hit on the plate),
# there split by where the refracted camera ray meets the checkerboard:
# within 1.5 mm of a checker line (edges) or more than 3 mm from every line
# (cell centres); and the paper outside the plate.
$Q aov "$SCENE" "${RES[@]}" --out "$OUT/aov.exr" > "$OUT/materials.json"
$PY scripts/regions.py --scene "$SCENE" "$OUT/aov.exr" "$OUT/materials.json" "$OUT" under_plate=plate \
  edges=plate:edge\<0.0015 centres=plate:centre\>0.003 outside=paper all=all > /dev/null
REGIONS=(under_plate edges centres outside)

declare -a NAMES=(standard_bdd1 qs_medium_bdd1)
declare -A ARGS=([standard_bdd1]="--method standard --bdd 1" [qs_medium_bdd1]="--method qs --bdd 1 --variant main")
for n in "${NAMES[@]}"; do
  if [ "${TABLE_ONLY:-0}" != 1 ]; then
    echo "fig2: $n, $BUDGET s"
    # shellcheck disable=SC2086
    $Q render "$SCENE" ${ARGS[$n]} --time "$BUDGET" --photons "$PHOTONS" --radius "$RADIUS" --seed 1 "${COMMON[@]}" \
      --out "$OUT/${n}_${BUDGET}s.exr" --quiet
  fi
done
# One JSON line per (image, region): quasar compare, with the image's own
# noise from its variance layer (--variance), and the references' noise.
STATS="$OUT/stats_${BUDGET}s.jsonl"
: > "$STATS"
for reg in "${REGIONS[@]}"; do
  for n in "${NAMES[@]}"; do
    $Q compare "$OUT/${n}_${BUDGET}s.exr" "$SCORE_REF" --mask "$OUT/mask_$reg.png" \
      --variance "$OUT/${n}_${BUDGET}s.layers.exr" --json |
      $PY -c "import json,sys; r=json.load(sys.stdin)['results']['a']['regions']['mask']; r['name']='$n'; r['region']='$reg'; print(json.dumps(r))" >> "$STATS"
  done
  if [ -f "$REF2" ]; then
    $Q compare "$REF2" "$REF" --mask "$OUT/mask_$reg.png" --json |
      $PY -c "import json,sys; r=json.load(sys.stdin)['results']['a']['regions']['mask']; r['name']='refs'; r['region']='$reg'; print(json.dumps(r))" >> "$STATS"
  fi
done
T2=0
[ -f "$REF2" ] && T2=$(cat "$OUT/reference2_time")
{
  printf "\nFigure 2 at %s s each, BDD 1, radius %s (fixed), %s photons a pass; reference: path tracing, %s\n" \
    "$BUDGET" "$RADIUS" "$PHOTONS" "$( [ -f "$REF2" ] && echo "$T1 + $T2 s, merged" || echo "$T1 s")"
  $PY - "$STATS" "$T1" "$T2" <<'PYEOF'
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1])]
t1, t2 = float(sys.argv[2]), float(sys.argv[3])
by = {(r["region"], r["name"]): r for r in rows}
print("relMSE against the reference = noise (the image's own, from its variance layer) + bias^2 + the reference's noise")
print(f"{'region':<12} {'method':<16} {'pixels':>7} {'relMSE':>10} {'noise':>10} {'bias^2':>10} {'mean ratio':>10}")
for reg in ("under_plate", "edges", "centres", "outside"):
    # var ~ 1/T: relMSE(r1, r2) ~ 1/T1 + 1/T2, the merged reference's ~ 1/(T1 + T2).
    refs = by.get((reg, "refs"))
    floor = refs["rel_mse"] * t1 * t2 / (t1 + t2) ** 2 if refs and t2 > 0 else float("nan")
    for name in ("standard_bdd1", "qs_medium_bdd1"):
        r = by[(reg, name)]
        bias2 = r["rest_rel_mse"] - floor if floor == floor else float("nan")
        print(f"{reg:<12} {name:<16} {r['pixels']:>7} {r['rel_mse']:>10.3e} {r['noise_rel_mse']:>10.3e} "
              f"{bias2:>10.3e} {r['mean_ratio']:>10.4f}")
    print(f"{reg:<12} {'reference noise':<16} {'':>7} {floor:>10.3e}")
s = by[("under_plate", "standard_bdd1")]["rel_mse"]
q = by[("under_plate", "qs_medium_bdd1")]["rel_mse"]
better, ratio = ("quasi-specular medium", s / q) if q < s else ("standard", q / s)
print(f"under the plate, relMSE (everything included): {better} {ratio:.2f}x lower")
PYEOF
} | tee "$OUT/table_${BUDGET}s.txt"

# The reference shown: the merged one when there are two (same PNG encoding as quasar's: sRGB, clamped).
SHOWN_REF=reference
if [ -f "$REF2" ]; then
  oiiotool "$SCORE_REF" --colorconvert linear sRGB -d uint8 -o "$OUT/reference_merged_${BUDGET}s.png"
  SHOWN_REF=reference_merged
fi
labelled_mosaic "$OUT/fig2_${BUDGET}s.png" "$OUT" "$BUDGET" "${NAMES[@]}" "$SHOWN_REF"
echo "fig2: wrote $OUT/fig2_${BUDGET}s.png"
