#!/usr/bin/env bash
# Device time per kernel of a render, from OpenCL profiling events (the queue
# is created with CL_QUEUE_PROFILING_ENABLE) as PoCL's tracing writes them
# (POCL_TRACING=text: pocl_trace_events.log in the working directory), beside
# the render's wall time: the rest is host work (kd-tree build, film, I/O)
# and start-up.
# usage: scripts/kernel-times.sh quasar-render-args...   (PoCL devices only)
set -euo pipefail
cd "$(dirname "$0")/.."
Q="$(realpath "${QUASAR_BIN:-build/quasar}")"
ROOT="$PWD"
TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT
args=()
for a in "$@"; do [[ -e "$a" ]] && args+=("$(realpath "$a")") || args+=("$a"); done
# A first render compiles the kernels, so that the timed one holds no compilation.
(cd "$TMP" && nice -n 19 "$Q" render "${args[@]}" --out "$TMP/warm.exr" --quiet >/dev/null 2>&1)
rm -f "$TMP/pocl_trace_events.log"
t0=$(date +%s.%N)
(cd "$TMP" && POCL_TRACING=text nice -n 19 "$Q" render "${args[@]}" --out "$TMP/x.exr" --quiet >/dev/null 2>&1)
t1=$(date +%s.%N)
python3 - "$TMP/pocl_trace_events.log" "$t0" "$t1" <<'PYEOF'
import collections, re, sys
start = {}; busy = collections.Counter(); n = collections.Counter()
for line in open(sys.argv[1]):
    f = [x.strip() for x in line.split("|")]
    if len(f) < 8 or f[4] not in ("ndrange_kernel", "read_buffer", "write_buffer"): continue
    ev, state, ts = f[1], f[5], int(f[0])
    name = f[4] if f[4] != "ndrange_kernel" else re.sub(r"^name=", "", f[7])
    if state == "running": start[ev] = ts
    elif state == "complete" and ev in start:
        busy[name] += ts - start.pop(ev); n[name] += 1
wall = float(sys.argv[3]) - float(sys.argv[2])
dev = sum(busy.values()) * 1e-9
print("%-16s %9s %7s %8s" % ("command", "seconds", "count", "% wall"))
for k, v in busy.most_common():
    print("%-16s %9.3f %7d %8.1f" % (k, v * 1e-9, n[k], 100 * v * 1e-9 / wall))
print("%-16s %9.3f %7s %8.1f" % ("host and start-up", wall - dev, "", 100 * (wall - dev) / wall))
print("%-16s %9.3f" % ("wall", wall))
PYEOF
