#!/usr/bin/env bash
# The path tracer's throughput roulette at several start depths (WALK_RR_DEPTH,
# kernels/shared/path_walk.h) against the albedo roulette, on one binary: each
# variant is a copy of kernels/ with the two defines set, loaded through
# QUASAR_KERNEL_DIR. Per repetition, scene and variant (interleaved, so a loaded
# machine slows all alike): two renders of N spp with independent seeds;
#   noise per sample = relMSE(a, b) x N / 2   (both unbiased: no reference needed),
#   samples/s        = the renders' samples over their pass seconds,
#   relMSE at equal time, relative = noise per sample / samples/s, over the first
#                                     variant's (lower is better).
# Prints one line per run and, last, the medians per scene and variant.
# usage: scripts/bench-roulette.sh [QUASAR_BINARY]
#   env: VARIANTS ("off 1 2 3 5": off = the albedo roulette, a number = that start
#        depth, a number with c (e.g. 2c) = that depth with Mitsuba's cap 0.95),
#        SCENES ("cornell_box cornell_glossy_ggx"), N (64), W (128), REPS (3).
set -euo pipefail
cd "$(dirname "$0")/.."
Q="$(realpath "${1:-build/quasar}")"
VARIANTS="${VARIANTS:-off 1 2 3 5}"
SCENES="${SCENES:-cornell_box cornell_glossy_ggx}"
N="${N:-64}"; W="${W:-128}"; REPS="${REPS:-3}"
NICE="${NICE:-nice -n 19}"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
for v in $VARIANTS; do
  cp -r kernels "$TMP/k_$v"
  f="$TMP/k_$v/shared/path_walk.h"
  if [ "$v" = off ]; then
    sed -i 's/^#define WALK_PT_THROUGHPUT_RR [01]/#define WALK_PT_THROUGHPUT_RR 0/' "$f"
  else
    sed -i "s/^#define WALK_PT_THROUGHPUT_RR [01]/#define WALK_PT_THROUGHPUT_RR 1/; s/^#define WALK_RR_DEPTH [0-9]*/#define WALK_RR_DEPTH ${v%c}/" "$f"
    [[ "$v" == *c ]] && sed -i 's/^#define WALK_RR_QMAX .*/#define WALK_RR_QMAX 0.95f/' "$f"
    grep -q "^#define WALK_RR_DEPTH ${v%c}$" "$f" || { echo "bench-roulette: could not set depth $v" >&2; exit 1; }
  fi
done
run() { # variant scene seed -> samples/s; image at $TMP/<scene>-<variant>-<seed>.exr
  local v="$1" sc="$2" seed="$3"
  $NICE env QUASAR_KERNEL_DIR="$TMP/k_$v" QUASAR_CACHE_DIR="$TMP/qc_$v" POCL_CACHE_DIR="$TMP/pc_$v" "$Q" render \
    "scenes/$sc.json" --method pt --spp "$N" --spp-per-pass 16 --width "$W" --height "$W" --seed "$seed" \
    --out "$TMP/$sc-$v-$seed.exr" --quiet --log json > "$TMP/run.log" 2>/dev/null
  python3 - "$TMP/run.log" <<'PYEOF'
import json, sys
r = [json.loads(l) for l in open(sys.argv[1]) if l.strip().startswith("{")]
r = [x for x in r if x.get("type") == "pass"]
spp = [x["spp"] - (r[i - 1]["spp"] if i else 0) for i, x in enumerate(r)]  # samples per pixel of each pass
print("%.6g" % (sum(spp) / sum(k / x["samples_per_s"] for k, x in zip(spp, r))))  # total samples / total pass time
PYEOF
}
for v in $VARIANTS; do for sc in $SCENES; do N=4 W=32 run "$v" "$sc" 1 > /dev/null; done; done  # warm the caches
echo "rep scene variant samples/s(a) samples/s(b) relMSE(a,b) noise/sample load"
RES="$TMP/results.txt"; : > "$RES"
for ((r = 0; r < REPS; ++r)); do
  for sc in $SCENES; do
    for v in $VARIANTS; do
      sa="$(run "$v" "$sc" $((11 + r)))"; sb="$(run "$v" "$sc" $((51 + r)))"
      rel="$("$Q" compare "$TMP/$sc-$v-$((11 + r)).exr" "$TMP/$sc-$v-$((51 + r)).exr" --json |
             python3 -c "import json, sys; print(json.load(sys.stdin)['results']['a']['all']['rel_mse'])")"
      line="$r $sc $v $sa $sb $rel $(python3 -c "print('%.4g' % ($rel * $N / 2))") $(cut -d' ' -f1 /proc/loadavg)"
      echo "$line"; echo "$line" >> "$RES"
    done
  done
done
python3 - "$RES" "$VARIANTS" <<'PYEOF'
import statistics, sys, collections
rows = [l.split() for l in open(sys.argv[1])]
variants = sys.argv[2].split()
by = collections.defaultdict(lambda: ([], []))
for _, sc, v, sa, sb, rel, nps, _ in rows:
    by[(sc, v)][0].extend([float(sa), float(sb)]); by[(sc, v)][1].append(float(nps))
print("scene variant median_samples/s median_noise_per_sample relMSE_at_equal_time_vs_%s" % variants[0])
for sc in dict.fromkeys(r[1] for r in rows):
    base = statistics.median(by[(sc, variants[0])][1]) / statistics.median(by[(sc, variants[0])][0])
    for v in variants:
        s, n = statistics.median(by[(sc, v)][0]), statistics.median(by[(sc, v)][1])
        print("%s %s %.4g %.4g %.3f" % (sc, v, s, n, n / s / base))
PYEOF
