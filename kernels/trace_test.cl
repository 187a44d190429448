#line 2 "trace_test.cl"
/* trace_test.cl: the BVH queries of shared/intersect.h on a device, for
 * tests/device/test_bvh_device.cpp (bit-identical to the host build) and
 * bench/bench_trace.cpp (rays per second).
 *
 * A ray is 8 floats: origin xyz, tmax, direction xyz, unused. trace_* take
 * the 4-wide tree (BvhNode), trace8_* the 8-wide one (BvhNode8). */
#include "shared/intersect.h"

__kernel void trace_closest(__global const BvhNode* nodes, __global const TriVerts* tris,
                            __global const float* rays, int n_rays, __global Hit* hits) {
  int i = (int)get_global_id(0);
  if (i >= n_rays) return;
  __global const float* r = rays + 8 * i;
  Hit h;
  bvh4_intersect(nodes, tris, v3(r[0], r[1], r[2]), v3(r[4], r[5], r[6]), r[3], &h);
  hits[i] = h;
}

__kernel void trace_occluded(__global const BvhNode* nodes, __global const TriVerts* tris,
                             __global const float* rays, int n_rays, __global int* occluded) {
  int i = (int)get_global_id(0);
  if (i >= n_rays) return;
  __global const float* r = rays + 8 * i;
  occluded[i] = bvh4_occluded(nodes, tris, v3(r[0], r[1], r[2]), v3(r[4], r[5], r[6]), r[3]);
}

/* The same queries on the 8-wide compressed tree (BvhNode8). */
__kernel void trace8_closest(__global const BvhNode8* nodes, __global const TriVerts* tris,
                             __global const float* rays, int n_rays, __global Hit* hits) {
  int i = (int)get_global_id(0);
  if (i >= n_rays) return;
  __global const float* r = rays + 8 * i;
  Hit h;
  bvh8_intersect(nodes, tris, v3(r[0], r[1], r[2]), v3(r[4], r[5], r[6]), r[3], &h);
  hits[i] = h;
}

__kernel void trace8_occluded(__global const BvhNode8* nodes, __global const TriVerts* tris,
                              __global const float* rays, int n_rays, __global int* occluded) {
  int i = (int)get_global_id(0);
  if (i >= n_rays) return;
  __global const float* r = rays + 8 * i;
  occluded[i] = bvh8_occluded(nodes, tris, v3(r[0], r[1], r[2]), v3(r[4], r[5], r[6]), r[3]);
}
