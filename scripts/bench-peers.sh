#!/usr/bin/env bash
# shellcheck disable=SC2046  # set -- $(...): the words of a command's output, on purpose
# Quasar against Mitsuba 3 at equal wall-clock time (a benchmark, not a CI test; docs/performance.md, Peers).
#
# For each scene: writes it for Mitsuba (scripts/bench_peers.py: Mitsuba XML + PLY meshes), renders a
# long reference with Quasar's path tracer (cached under out/bench-peers/ref/ by a hash of the scene
# file and the reference's length; two halves of REF_TIME/2 s with different seeds, so that the
# reference's own noise is known), then gives each of these T seconds of wall-clock time:
#   Quasar pt           --method pt ($PT_OPTS)
#   Quasar photons      Quasar's best photon setting (docs/choosing-settings.md; $PHOTON_OPTS)
#   Mitsuba path        llvm_ad_rgb, its `path` integrator at the same depth (Quasar's max_depth + 1),
#                       scene loading and the JIT compile inside the T seconds
# and prints relMSE against the reference (quasar compare), Quasar's and Mitsuba's image means and
# the reference's, the samples per pixel reached and the seconds used; last, the ratio
# relMSE(Quasar pt) / relMSE(Mitsuba) per scene. Mitsuba's JIT compile is measured separately too,
# with an empty Dr.Jit cache (cold) and inside the timed run (warm: kernels from its disk cache).
#
#   scripts/bench-peers.sh [T=20]
#   scripts/bench-peers.sh 20 --check-refs   # also: does a Mitsuba render of REF_TIME s agree with the reference?
#   SPP=256 scripts/bench-peers.sh           # equal samples instead of equal time: Quasar pt and Mitsuba
#                                            # render SPP spp each (T unused, no photon run); relMSE x spp
#                                            # is each renderer's noise per sample
# Environment:
#   SCENES="cornell_box cornell_glossy_ggx"   scenes/<name>.json
#   REF_TIME=200     seconds of Quasar path tracing for each reference
#   SEED=1           seed of the timed runs (the references use 901 and 902)
#   ROUNDS=1         rounds of the timed runs, interleaved (Quasar pt, photons, Mitsuba, Quasar pt, ...),
#                    round k with seed SEED + k; the ratio is of each run's median relMSE over the
#                    rounds, so that a machine whose speed moves from minute to minute moves both sides
#   SPP              (unset) equal-spp mode, above; a multiple of MI_CHUNK
#   MI_CHUNK=16      samples per pixel per mi.render call
#   MITSUBA_VENV     the virtual environment with Mitsuba 3.9.1 (default .venv-bench, installed if missing)
#   QUASAR_BIN       a quasar binary (default: build/quasar, built here)
#   PT_OPTS, PHOTON_OPTS   Quasar's options for the two settings
# Results: out/bench-peers/results.csv (one row per run), images and logs under out/bench-peers/<scene>/.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
cd "$ROOT"
T="${1:-20}"
shift || true
CHECK_REFS=0
for a in "$@"; do
  case "$a" in
    --check-refs) CHECK_REFS=1 ;;
    *) echo "bench-peers: unknown argument \"$a\" (usage: scripts/bench-peers.sh [T] [--check-refs])" >&2; exit 2 ;;
  esac
done
SCENES="${SCENES:-cornell_box cornell_glossy_ggx}"
REF_TIME="${REF_TIME:-200}"
SEED="${SEED:-1}"
ROUNDS="${ROUNDS:-1}"
[[ "$ROUNDS" =~ ^[1-9][0-9]*$ ]] || { echo "bench-peers: ROUNDS=$ROUNDS: a positive integer, please" >&2; exit 2; }
MI_CHUNK="${MI_CHUNK:-16}"
# 64 samples a pass: the path tracer's quasi-Monte Carlo net is a pass, and at 20 s here 64 a pass
# (about eight passes) gave 0.80x / 0.86x the relMSE of 16 a pass on the two boxes; the setting
# docs/choosing-settings.md gives for a time budget of eight or more such passes ("Samples a pass").
PT_OPTS="${PT_OPTS:---method pt --spp-per-pass 64}"
# The photon method at BDD 0 with the default 200 000 photons a pass (about 0.1 s a pass on the Zen 5
# machine): there 0.63x the relMSE of 50 000 on the glossy box and the same on cornell_box, 20 s,
# three seeds (docs/choosing-settings.md, "Photons per pass"; 50 000 was best on the AVX2 machine).
PHOTON_OPTS="${PHOTON_OPTS:---method standard --bdd 0 --photons 200000}"
SPP="${SPP:-}"
RUNS="quasar_pt quasar_photons mitsuba_path"
if [ -n "$SPP" ]; then
  RUNS="quasar_pt mitsuba_path"
  BUDGET=(--spp "$SPP")
else
  BUDGET=(--time "$T")
fi
VENV="${MITSUBA_VENV:-$ROOT/.venv-bench}"
OUT=out/bench-peers
PY3=/usr/bin/python3

# Mitsuba 3 in a venv of its own, and Dr.Jit's LLVM back end (Debian's LLVM 14-16 fail with
# "Cannot select fminimum"; libllvm19 works).
if [ ! -x "$VENV/bin/python" ] || ! "$VENV/bin/python" -c "import mitsuba, numpy" 2>/dev/null; then
  echo "bench-peers: installing Mitsuba 3.9.1 into $VENV"
  python3 -m venv "$VENV"
  "$VENV/bin/pip" install -q "mitsuba==3.9.1" numpy
fi
LLVM="$(dpkg -L libllvm19 2>/dev/null | grep 'libLLVM\.so\.19\.1$' | head -n 1 || true)"
if [ -z "$LLVM" ]; then
  echo "bench-peers: Mitsuba's llvm_ad_rgb needs libllvm19 (apt-get install libllvm19); its scalar_rgb would not be a fair peer" >&2
  exit 1
fi
export DRJIT_LIBLLVM_PATH="$LLVM"
MI=("$VENV/bin/python" "$ROOT/scripts/bench_peers.py")

if [ -z "${QUASAR_BIN:-}" ]; then
  scripts/build.sh --target quasar >/dev/null
  Q=build/quasar
else
  Q="$QUASAR_BIN"
fi
mkdir -p "$OUT/ref"
CSV="$OUT/results.csv"
[ -f "$CSV" ] || echo "date,scene,run,T_s,seconds,wall_s,spp,rel_mse,mean,mean_reference,ref_noise_rel_mse,jit_s" > "$CSV"

now() { date +%s.%N; }
# compare IMG REF -> "rel_mse mean mean_reference"
compare() {
  "$Q" compare "$1" "$2" --json |
    $PY3 -c 'import json,sys; a=json.load(sys.stdin)["results"]["a"]["all"]; print(a["rel_mse"], a["mean"], a["mean_reference"])'
}
# The last pass of a `quasar render --log json` log -> "elapsed_s spp"
quasar_log() {
  $PY3 -c 'import json,sys; r=[json.loads(l) for l in open(sys.argv[1]) if l.strip().startswith("{")]; r=[x for x in r if x.get("type")=="pass"]; print(r[-1]["elapsed_s"], r[-1]["spp"])' "$1"
}
field() { $PY3 -c 'import json,sys; print(json.loads(open(sys.argv[1]).read().strip().splitlines()[-1])[sys.argv[2]])' "$1" "$2"; }

declare -A RATIO REL PERSAMPLE
ROWS=()
JITS=()
for scene in $SCENES; do
  json="scenes/$scene.json"
  [ -f "$json" ] || { echo "bench-peers: $json: no such scene" >&2; exit 1; }
  dir="$OUT/$scene"
  mkdir -p "$dir"
  "${MI[@]}" scene "$json" "$dir/mitsuba" >/dev/null
  # Both renderers must see one scene: Quasar's Mitsuba importer reads the written XML back.
  "$Q" import "$dir/mitsuba/scene.xml" --out "$dir/mitsuba/imported.json" 2> "$dir/mitsuba/import.log"
  "${MI[@]}" same-scene "$json" "$dir/mitsuba/imported.json"

  # The reference: Quasar's path tracer, two halves with their own seeds, averaged; the
  # halves' relMSE / 4 is the noise the reference adds to every relMSE below.
  key="$( (cat "$json"; echo "pt $REF_TIME") | sha256sum | cut -c1-16)"
  ref="$OUT/ref/$scene-$key.exr"
  if [ ! -f "$ref" ] || [ ! -f "$ref.noise" ]; then
    echo "bench-peers: $scene: reference, Quasar path tracing 2 x $($PY3 -c "print($REF_TIME / 2)") s"
    for h in 1 2; do
      "$Q" render "$json" --method pt --spp-per-pass 16 --time "$($PY3 -c "print($REF_TIME / 2)")" \
        --seed $((900 + h)) --out "$OUT/ref/$scene-$key.half$h.exr" --quiet
    done
    "${MI[@]}" average "$OUT/ref/$scene-$key.half1.exr" "$OUT/ref/$scene-$key.half2.exr" "$ref"
    set -- $(compare "$OUT/ref/$scene-$key.half1.exr" "$OUT/ref/$scene-$key.half2.exr")
    $PY3 -c "print($1 / 4)" > "$ref.noise"
  fi
  refnoise="$(cat "$ref.noise")"

  # Mitsuba's JIT compile, measured apart from the timed runs: one call with an empty Dr.Jit
  # cache (a fresh HOME: Dr.Jit keeps it in ~/.drjit), then one that fills the user's cache
  # so that the timed run below starts warm, as Quasar's does.
  cold_home="$(mktemp -d)"
  HOME="$cold_home" "${MI[@]}" render "$dir/mitsuba/scene.xml" --time 0.001 --chunk "$MI_CHUNK" \
    --out "$dir/jit_probe.exr" > "$dir/jit_cold.json"
  rm -rf "$cold_home"
  "${MI[@]}" render "$dir/mitsuba/scene.xml" --time 0.001 --chunk "$MI_CHUNK" --out "$dir/jit_probe.exr" > "$dir/jit_warm.json"

  # Quasar's side of the same: one untimed pass of each setting fills its program cache and
  # PoCL's kernel cache (the photon kernels are not in the reference's).
  for opts in "$PT_OPTS" "$PHOTON_OPTS"; do
    # shellcheck disable=SC2086
    "$Q" render "$json" $opts --spp 1 --out "$dir/warm_up.exr" --quiet
  done

  # The timed runs, ROUNDS rounds of them interleaved (round 0's files keep the plain names).
  declare -A RELS=()
  for ((round = 0; round < ROUNDS; ++round)); do
  seed=$((SEED + round))
  sfx="${round#0}"
  sfx="${sfx:+.r$sfx}"
  for run in $RUNS; do
    img="$dir/$run$sfx.exr"
    t0="$(now)"
    case "$run" in
      quasar_pt | quasar_photons)
        if [ "$run" = quasar_pt ]; then opts="$PT_OPTS"; else opts="$PHOTON_OPTS"; fi
        # shellcheck disable=SC2086
        "$Q" render "$json" $opts "${BUDGET[@]}" --seed "$seed" --out "$img" --log json --quiet > "$dir/$run$sfx.log"
        wall="$($PY3 -c "print($(now) - $t0)")"
        set -- $(quasar_log "$dir/$run$sfx.log")
        secs="$1" spp="$2" jit=""
        ;;
      mitsuba_path)
        "${MI[@]}" render "$dir/mitsuba/scene.xml" "${BUDGET[@]}" --chunk "$MI_CHUNK" --seed "$seed" --out "$img" \
          > "$dir/$run$sfx.json"
        wall="$($PY3 -c "print($(now) - $t0)")"
        secs="$(field "$dir/$run$sfx.json" seconds)" spp="$(field "$dir/$run$sfx.json" spp)"
        jit="$(field "$dir/$run$sfx.json" jit_s)"
        ;;
    esac
    set -- $(compare "$img" "$ref")
    rel="$1" mean="$2" mref="$3"
    echo "$(date -u +%FT%TZ),$scene,$run,$T,$secs,$wall,$spp,$rel,$mean,$mref,$refnoise,$jit" >> "$CSV"
    ROWS+=("$scene $run $spp $secs $wall $rel $mean $mref")
    RELS[$run]+=" $rel"
  done
  done
  for run in $RUNS; do
    # shellcheck disable=SC2086
    REL[$run]="$($PY3 -c 'import statistics, sys; print(statistics.median(map(float, sys.argv[1:])))' ${RELS[$run]})"
  done
  # The ratio as measured, and with the reference's own noise taken out of both relMSEs (when
  # that noise is under 90 % of Mitsuba's relMSE, so that the difference means something).
  RATIO[$scene]="$($PY3 -c "
q, m, n = ${REL[quasar_pt]}, ${REL[mitsuba_path]}, $refnoise
print('%.3g' % (q / m) + (' (%.3g less the reference noise)' % ((q - n) / (m - n)) if n < 0.9 * m else ''))")"
  if [ -n "$SPP" ]; then
    # Noise per sample: relMSE x spp (the reference's noise taken out), each renderer's.
    PERSAMPLE[$scene]="$($PY3 -c "
q, m, n, s = ${REL[quasar_pt]}, ${REL[mitsuba_path]}, $refnoise, $SPP
print('Quasar %.4g, Mitsuba %.4g' % ((q - n) * s, (m - n) * s))")"
  fi
  JITS+=("$scene $(field "$dir/jit_cold.json" first_call_jit_s) $(field "$dir/jit_cold.json" first_call_s) \
$(field "$dir/jit_warm.json" first_call_jit_s) $(field "$dir/mitsuba_path.json" jit_s) \
$(field "$dir/mitsuba_path.json" kernels_from_disk_cache) $(field "$dir/mitsuba_path.json" load_s) $refnoise")

  if [ "$CHECK_REFS" = 1 ]; then
    # Do the two renderers converge to the same image? A Mitsuba render as long as the reference
    # (two halves): relMSE(Mitsuba, reference) should be the two images' own noise, no more.
    half="$($PY3 -c "print($REF_TIME / 2)")"
    for h in 1 2; do
      "${MI[@]}" render "$dir/mitsuba/scene.xml" --time "$half" --chunk 64 --seed $((900 + h)) \
        --out "$dir/mitsuba_ref.half$h.exr" > "$dir/mitsuba_ref.half$h.json"
    done
    "${MI[@]}" average "$dir/mitsuba_ref.half1.exr" "$dir/mitsuba_ref.half2.exr" "$dir/mitsuba_ref.exr"
    set -- $(compare "$dir/mitsuba_ref.half1.exr" "$dir/mitsuba_ref.half2.exr")
    minoise="$($PY3 -c "print($1 / 4)")"
    set -- $(compare "$dir/mitsuba_ref.exr" "$ref")
    $PY3 - "$scene" "$1" "$2" "$3" "$minoise" "$refnoise" \
      "$(field "$dir/mitsuba_ref.half1.json" spp)" "$(field "$dir/mitsuba_ref.half2.json" spp)" <<'EOF'
import sys
scene, rel, mean, mref, mn, qn, s1, s2 = sys.argv[1], *map(float, sys.argv[2:])
print(f"check-refs {scene}: Mitsuba {s1 + s2:.0f} spp against Quasar's reference: relMSE {rel:.3g}, "
      f"the two images' own noise {mn + qn:.3g} (Mitsuba {mn:.3g} + Quasar {qn:.3g}): ratio {rel / (mn + qn):.3g} "
      f"(1 or below: no difference beyond the noise); means {mean:.6g} / {mref:.6g} = {mean / mref:.5f}")
EOF
  fi
done

echo
if [ -n "$SPP" ]; then
  echo "== Quasar against Mitsuba 3 at equal samples: $SPP spp each ($(nproc) cores; load $(cut -d' ' -f1-3 /proc/loadavg)) =="
else
  echo "== Quasar against Mitsuba 3 at equal time: T = $T s each ($(nproc) cores; the machine's load is not controlled) =="
fi
printf "%-20s %-16s %8s %9s %8s %11s %11s %11s\n" scene run spp seconds wall_s relMSE mean "ref mean"
for r in "${ROWS[@]}"; do
  # shellcheck disable=SC2086
  set -- $r
  printf "%-20s %-16s %8s %9.2f %8.2f %11.4g %11.6g %11.6g\n" "$1" "$2" "$3" "$4" "$5" "$6" "$7" "$8"
done
echo "(quasar_pt: $PT_OPTS; quasar_photons: $PHOTON_OPTS; mitsuba_path: llvm_ad_rgb, path, $MI_CHUNK spp a call;"
echo " $ROUNDS round(s) of the three, interleaved, round k with seed $SEED + k;"
echo " seconds: each renderer's own clock, Quasar's from its start and Mitsuba's from before loading the scene;"
echo " wall_s: the whole process, Mitsuba's including Python's import of mitsuba)"
echo
echo "Mitsuba's JIT (seconds; code generation + LLVM compile, from Dr.Jit's kernel history):"
printf "%-20s %12s %14s %12s %14s %10s %8s %14s\n" scene "cold JIT" "cold 1st call" "warm JIT" "JIT in run" "from disk" load "ref noise"
for r in "${JITS[@]}"; do
  # shellcheck disable=SC2086
  set -- $r
  printf "%-20s %12.3f %14.3f %12.3f %14.3f %10s %8.3f %14.3g\n" "$1" "$2" "$3" "$4" "$5" "$6" "$7" "$8"
done
echo "(cold: an empty Dr.Jit cache, not part of the timed run; 'JIT in run' is inside the T seconds, as are"
echo " the scene load and Quasar's own kernel build; ref noise: the relMSE the reference's own noise adds to each figure)"
echo
if [ -n "$SPP" ]; then
  line="noise per sample, (relMSE - reference noise) x spp:"
  for scene in $SCENES; do line+=" $scene ${PERSAMPLE[$scene]};"; done
  echo "${line%;}"
  line="ratio relMSE(Quasar pt) / relMSE(Mitsuba path), $SPP spp:"
else
  line="ratio relMSE(Quasar pt) / relMSE(Mitsuba path), T = $T s$([ "$ROUNDS" -gt 1 ] && echo ", medians of $ROUNDS interleaved rounds"):"
fi
for scene in $SCENES; do line+=" $scene ${RATIO[$scene]};"; done
echo "${line%;}"
