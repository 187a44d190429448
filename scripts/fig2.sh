#!/usr/bin/env bash
# The paper's figure 2 (method.md section 6): a 3 mm plate of scattering
# medium (IOR 1.5, sigma_s 7.5 /mm, HG g = 0.9) on a checkerboard sheet, BDD 1,
# the standard method (volume scattering truly diffuse) against the
# quasi-specular medium, at equal wall-clock time, with a long path-traced
# reference. Prints relMSE under the plate for each and which is closer by how
# much; writes the images and a side-by-side PNG to out/fig2/.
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
#   RADIUS=R     gather radius for both methods, metres (default 0.001: below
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
COMMON=(--max-depth 256 "${RES[@]}")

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

# The region under the plate: pixels whose first hit is the plate's boundary.
$Q aov "$SCENE" "${RES[@]}" --out "$OUT/aov.exr" > "$OUT/materials.json"
$PY scripts/regions.py "$OUT/aov.exr" "$OUT/materials.json" "$OUT" under_plate=plate all=all > /dev/null

declare -a NAMES=(standard_bdd1 qs_medium_bdd1)
declare -A ARGS=([standard_bdd1]="--method standard --bdd 1" [qs_medium_bdd1]="--method qs --bdd 1 --variant main")
declare -A ERR
for n in "${NAMES[@]}"; do
  if [ "${TABLE_ONLY:-0}" != 1 ]; then
    echo "fig2: $n, $BUDGET s"
    # shellcheck disable=SC2086
    $Q render "$SCENE" ${ARGS[$n]} --time "$BUDGET" --photons "$PHOTONS" --radius "$RADIUS" --seed 1 "${COMMON[@]}" \
      --out "$OUT/${n}_${BUDGET}s.exr" --quiet
  fi
  ERR[$n]=$(region_relmse "$OUT/${n}_${BUDGET}s.exr" "$SCORE_REF" "$OUT/mask_under_plate.png")
done
FLOOR=0
if [ -f "$REF2" ]; then
  d=$(region_relmse "$REF2" "$REF" "$OUT/mask_under_plate.png")
  # var ~ 1/T: relMSE(r1, r2) ~ 1/T1 + 1/T2, the merged reference's ~ 1/(T1 + T2).
  FLOOR=$($PY -c "print($d * $T1 * $T2 / ($T1 + $T2) ** 2)")
fi
{
  printf "\nrelMSE under the plate against the path-traced reference (%s), %s s each, BDD 1, radius %s\n" \
    "$( [ -f "$REF2" ] && echo "$T1 + $T2 s, merged" || echo "$T1 s")" "$BUDGET" "$RADIUS"
  printf "%-16s %10s %14s\n" method relMSE "minus ref noise"
  $PY - "$FLOOR" "${ERR[standard_bdd1]}" "${ERR[qs_medium_bdd1]}" <<'PYEOF'
import sys
floor, s, q = (float(x) for x in sys.argv[1:4])
for name, v in (("standard_bdd1", s), ("qs_medium_bdd1", q)):
    print(f"{name:<16} {v:10.4g} {v - floor:14.4g}")
print(f"{'reference noise':<16} {floor:10.4g}   (from two independent references)" if floor > 0 else
      "reference noise  unknown: give REF2_TIME for a second reference (the values above include it)")
cs, cq = s - floor, q - floor
if floor > 0 and min(cs, cq) <= 0:
    print("the reference's noise is as large as a method's error: no verdict, render longer references")
else:
    better, worse, bv, wv = ("quasi-specular medium", "standard", cq, cs) if cq < cs else ("standard", "quasi-specular medium", cs, cq)
    what = "its own error (reference noise subtracted)" if floor > 0 else "relMSE (reference noise included)"
    print(f"closer to the reference under the plate: {better}, {what} {wv / bv:.2f}x lower than {worse}")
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
