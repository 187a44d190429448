#!/usr/bin/env bash
# Where a render's time goes, per kernel and per stage, with perf on PoCL.
#
# PoCL inlines the whole megakernel into one work-group function and drops
# its debug information, so perf sees one symbol per kernel. This script
# renders from a copy of kernels/ in which the functions that make up each
# stage are marked noinline (nothing else changes), so that each stage gets
# its own symbols, records the render with `perf record`, and sums perf's
# self time per stage. The extra calls cost a few percent (the script prints
# samples/s beside the unchanged kernels' so the distortion is visible).
#
# usage: scripts/profile-kernels.sh OUT_DIR quasar-render-args...
#   e.g. scripts/profile-kernels.sh out/prof scenes/cornell_box.json --method pt --spp 64 --width 128 --height 128
# Needs perf (Debian: linux-perf) and perf_event_paranoid <= 2 (or root).
set -euo pipefail
cd "$(dirname "$0")/.."
OUT="$1"; shift
Q="${QUASAR_BIN:-build/quasar}"
mkdir -p "$OUT"
rm -rf "$OUT/kernels"
cp -r kernels "$OUT/kernels"
# Stage of each function: traversal, surface (hit point, frame, material),
# bsdf (evaluation, pdf, sampling), light (light sampling and pdfs), rng,
# gather (photon density estimation), photon (photon tracer records).
STAGES="traversal:bvh_intersect,bvh_occluded,tri_intersect_pre,ray_prepare
surface:surface_at,surface_orient,surface_frame,material_bsdf,spawn_ray_origin,offset_ray_origin_err,tri_hit_point,pass_null_boundary
bsdf:bsdf_eval,bsdf_pdf,bsdf_sample,bsdf_radiance_scale
light:light_sample,light_pdf,light_radiance,sph_tri_make,sph_tri_sample,sph_rect_make,sph_rect_sample,light_quad_rect,light_emit_photon,environment_pdf
rng:rng_u01,rng_u32,rng_2d,rng_qmc_next,rng_qmc_start
gather:gather_one,gather_photons,kd_knn,kd_iter_next,kd_iter_init,volume_gather,volume_gather2
photon:photon_write,photon_count_cut,photon_next_tag
media:medium_sample_flight,shadow_transmittance,medium_transmittance"
python3 - "$OUT/kernels" "$STAGES" <<'PYEOF'
import pathlib, re, sys
root = pathlib.Path(sys.argv[1])
names = [n for line in sys.argv[2].splitlines() for n in line.split(":")[1].split(",")]
pat = re.compile(r"^QFN ((?:[A-Za-z0-9_]+ )*[A-Za-z0-9_]+[ *]+)(" + "|".join(names) + r")\(", re.M)
for f in root.rglob("*.h"):
    t = f.read_text()
    u = pat.sub(lambda m: "static __attribute__((noinline)) " + m.group(1) + m.group(2) + "(", t)
    if u != t: f.write_text(u)
PYEOF
export POCL_CACHE_DIR="$OUT/pocl-cache" QUASAR_CACHE_DIR="$OUT/program-cache"
# Warm-up renders compile the kernels (PoCL compiles at the first launch, for
# each work-group size and grid), so that the profile holds no compilation.
QUASAR_KERNEL_DIR="$OUT/kernels" nice -n 19 "$Q" render "$@" --out "$OUT/warm.exr" --quiet >/dev/null 2>&1
nice -n 19 "$Q" render "$@" --out "$OUT/warm.exr" --quiet >/dev/null 2>&1
QUASAR_KERNEL_DIR="$OUT/kernels" nice -n 19 perf record -q -F 999 -o "$OUT/perf.data" -- "$Q" render "$@" \
  --out "$OUT/render.exr" --quiet --log json > "$OUT/render-noinline.log" 2>/dev/null
nice -n 19 "$Q" render "$@" --out "$OUT/render-plain.exr" --quiet --log json > "$OUT/render-plain.log" 2>/dev/null
perf report -i "$OUT/perf.data" --sort dso,sym --stdio -F overhead,dso,sym 2>/dev/null > "$OUT/perf-symbols.txt"
python3 - "$OUT" "$STAGES" <<'PYEOF'
import collections, json, re, sys
out, stages = sys.argv[1], sys.argv[2]
stage_of = {n: line.split(":")[0] for line in stages.splitlines() for n in line.split(":")[1].split(",")}
tot = collections.Counter(); kern = collections.Counter()
for line in open(out + "/perf-symbols.txt"):
    m = re.match(r"\s*([\d.]+)%\s+(\S+)\s+\[.\]\s+(.+?)\s*$", line)
    if not m: continue
    pct, dso, sym = float(m.group(1)), m.group(2), m.group(3)
    if dso.endswith(".so") and ("_trace" in dso or "gather" in dso):
        k = dso[:-3]; kern[k] += pct
        if sym.startswith("_pocl_kernel_"): st = "control (kernel body: integrator, walk, camera)"
        elif sym.startswith("Sleef_") or "argReduction" in sym or sym.startswith("_Z") and "_cl_" in sym: st = "math library (sin, cos, asin, log, exp)"
        else: st = stage_of.get(sym, "other kernel code (" + sym + ")")
        tot[(k, st)] += pct
    elif dso in ("quasar",): tot[("host", "quasar host code")] += pct
    elif dso.startswith("ld-linux"): tot[("host", "dynamic loader (start-up)")] += pct
    elif dso.startswith("[kernel"): tot[("host", "operating system")] += pct
    else: tot[("host", "libraries (" + dso + ")")] += pct
def sps(f):
    recs = [json.loads(l) for l in open(f) if l.strip().startswith("{")]
    recs = [r for r in recs if r.get("type") == "pass"]
    return recs[-1]["samples_per_s"] if recs else float("nan")
print("samples/s: noinline copy %.4g, unchanged kernels %.4g (same machine, consecutive runs)" % (sps(out + "/render-noinline.log"), sps(out + "/render-plain.log")))
print("%-14s %-52s %7s %9s" % ("kernel", "stage", "% all", "% kernel"))
for (k, st), p in sorted(tot.items(), key=lambda kv: (kv[0][0] == "host", kv[0][0], -kv[1])):
    if p < 0.2: continue
    share = 100.0 * p / kern[k] if k in kern else float("nan")
    print("%-14s %-52s %7.1f %9.1f" % (k, st, p, share))
PYEOF
