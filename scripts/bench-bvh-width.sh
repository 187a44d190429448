#!/usr/bin/env bash
# Render A/B of the two BVH widths (quasar render --bvh 4 against --bvh 8,
# same binary, interleaved by scripts/bench-ab.sh), the figures behind
# `--bvh auto` (docs/bvh.md, "Which layout the renderer uses"): cornell_box
# (32 triangles) and a large mesh (glass_sphere.json with its sphere replaced
# by 16 icospheres of 6 subdivisions, 1 310 742 triangles, written to a
# temporary folder), each with the path tracer and the standard photon method.
# usage: scripts/bench-bvh-width.sh [QUASAR_BINARY] [REPS]   (default build-int/quasar 3)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
Q="${1:-build-int/quasar}"
R="${2:-3}"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
python3 - "$TMP/big_mesh.json" <<'PYEOF'
import json, sys
s = json.load(open("scenes/glass_sphere.json"))
objs = [o for o in s["objects"] if o.get("name") != "glass_sphere"]
for i in range(4):
    for j in range(4):
        objs.append({"shape": "sphere", "center": [0.09 + 0.125 * i, 0.06, 0.09 + 0.125 * j], "radius": 0.06,
                     "subdivisions": 6, "material": "white"})
s["objects"] = objs
s.pop("render", None)
json.dump(s, open(sys.argv[1], "w"), indent=1)
PYEOF
ab() { echo "== $1"; shift; scripts/bench-ab.sh "$Q | --bvh 4" "$Q | --bvh 8" "$R" -- "$@" --width 128 --height 128; }
echo "load: $(cut -d' ' -f1-3 /proc/loadavg)"
ab "cornell_box pt (A: --bvh 4, B: --bvh 8)" scenes/cornell_box.json --method pt --spp 16
ab "big mesh pt" "$TMP/big_mesh.json" --method pt --spp 16
ab "cornell_box standard" scenes/cornell_box.json --method standard --photons 100000 --spp 8
ab "big mesh standard" "$TMP/big_mesh.json" --method standard --photons 100000 --spp 8
echo "load: $(cut -d' ' -f1-3 /proc/loadavg)"
