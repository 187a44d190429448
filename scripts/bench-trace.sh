#!/usr/bin/env bash
# Closest-hit rays per second on a 1.3 M-triangle displaced icosphere with 1e6
# incoherent and 1e6 camera rays: Embree rtcIntersect1, the host build of
# kernels/shared/intersect.h and kernels/trace_test.cl on an OpenCL device,
# plus BVH build/flatten and kernel build (cold, cached) times, for the 4-wide
# and the 8-wide compressed tree, with node bytes and tree memory
# (bench/bench_trace.cpp, docs/bvh.md). Arguments go to the program, e.g.:
#   scripts/bench-trace.sh --sweep 1,2,4,8,16    # leaf-size sweep
#   scripts/bench-trace.sh --level 7 --rays 2e5 --no-device
#   scripts/bench-trace.sh --device pthread --threads 2
#   scripts/bench-trace.sh --bvh 8 --cl-options -DBVH8_SORT=0
# Peak memory is about 1 GB (mesh, Embree scene, BVH, device copies).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j2 --target bench_trace
exec ./build/bench_trace "$@"
