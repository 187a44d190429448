// bvh_build.h: builds the traversal BVH of kernels/shared/types.h from a triangle list.
//
// Embree's rtcBuildBVH (binned SAH) builds a 4-wide tree through callbacks; the
// tree is then flattened depth first into 128-byte BvhNodes (the boxes of up to
// four children side by side in lanes; a leaf is a lane holding its first
// triangle and count, see types.h) and 48-byte TriVerts in leaf order, each
// carrying its original triangle index in `prim`. The same layout is read by
// kernels/shared/intersect.h on the host and on every OpenCL device.
//
// With BvhBuildOptions::width 8 the tree is 8-wide and compressed (BvhNode8,
// 96 bytes; kernels/shared/types.h and intersect.h), flattened the same way.
//
// Guarantees: depth <= BVH_MAX_DEPTH, or BVH8_MAX_DEPTH for width 8 (what the
// traversal stacks of intersect.h allow); node boxes are padded outward (see intersect.h, "Boxes"); non-finite
// input is rejected before anything is built; the root is always node 0, with
// no lanes for 0 triangles and one leaf lane for a single leaf.
#pragma once

#include <cstddef>
#include <vector>

#include "kernels/shared/intersect.h"

namespace quasar {

struct BvhBuildOptions {
  // Most triangles in one leaf (1..32); the SAH decides below this bound.
  // scripts/bench-trace.sh --sweep 1,4,8 (1.3 M triangles, 2 threads, binary BVH of
  // the time, unit SAH costs): 8 gave
  // the best host rate (1.5x leaf 1 on incoherent rays), OpenCL equal to leaf 1
  // within noise, and a 4-5x faster build than leaf 1. With unit SAH costs
  // leaves above 4 are rare, so 4 and 8 give nearly the same tree.
  int max_leaf_size = 8;
  // SAH costs of one node visit and one triangle test (Embree's defaults are
  // 1, 1); 0 (the default): auto_traversal_cost() of the primitive count.
  // Explicit: bench-trace.sh --traversal-cost.
  float traversal_cost = 0.0f;
  float intersection_cost = 1.0f;
  // Deepest node allowed (0..BVH_MAX_DEPTH for width 4, 0..BVH8_MAX_DEPTH for
  // width 8; 0: the root alone; -1: that maximum), for kernels that want a
  // smaller stack. When Embree's SAH tree cannot meet it, a median split is
  // built instead (depth about log_width(n / max_leaf_size)); if even that
  // is too deep, build_bvh throws std::invalid_argument.
  int max_depth = -1;
  // 4: BvhNode (FlatBvh::nodes); 8: the compressed BvhNode8 (FlatBvh::nodes8),
  // Embree's maxBranchingFactor 8, child boxes quantised to 8 bits, slots in
  // octant order (types.h). The triangle array has the same format for both.
  int width = 4;
};

struct FlatBvh {
  int width = 4;                 // which of the two node arrays is filled
  std::vector<BvhNode> nodes;    // width 4
  std::vector<BvhNode8> nodes8;  // width 8
  std::vector<TriVerts> tris;
  double build_ms = 0.0;    // input checks, primitive setup and rtcBuildBVH
  double flatten_ms = 0.0;  // tree to arrays
  int depth = 0;            // edges from the root to the deepest node
  bool fallback = false;    // Embree could not meet the depth bound: median split used
  float traversal_cost = 0.0f;  // the SAH node-visit cost the build used
};

// The SAH node-visit cost (against a triangle test's 1) build_bvh uses when
// BvhBuildOptions::traversal_cost is 0. Above kSmallTreeTriangles primitives
// a 4-wide node visit costs about four triangle tests on PoCL: mostly the
// cache miss on the node, while a leaf's triangles share their lines; cost 4
// makes 3.4x fewer nodes than cost 1 and traces incoherent rays 1.2x faster
// on the 1.3 M-triangle benchmark (camera rays alike). A small tree stays in the L1 and L2 caches, where a
// node visit is cheap and a leaf's triangle tests are what cost: cost 1
// splits the Cornell box's 32 triangles into 8 nodes (3 at cost 4), so that
// a ray tests the walls it crosses, not most of the box (docs/bvh.md, "The SAH
// cost of a node visit"). The 20 480-triangle icosphere traces alike at 1 and 4.
inline constexpr size_t kSmallTreeTriangles = 16384;
inline float auto_traversal_cost(size_t primitives) { return primitives <= kSmallTreeTriangles ? 1.0f : 4.0f; }

// tri_pos: 9 floats per triangle (p0, p1, p2). Throws std::invalid_argument
// naming the first triangle with a NaN or infinite coordinate, std::length_error
// when the count does not fit the int offsets of BvhNode, std::runtime_error if
// Embree fails for another reason.
FlatBvh build_bvh(const float* tri_pos, size_t tri_count, const BvhBuildOptions& options = {});

// The closest hit and the any-hit query of intersect.h on whichever tree b holds.
inline int flat_intersect(const FlatBvh& b, vec3 o, vec3 d, float tmax, Hit* hit) {
  return b.width == 8 ? bvh8_intersect(b.nodes8.data(), b.tris.data(), o, d, tmax, hit)
                      : bvh4_intersect(b.nodes.data(), b.tris.data(), o, d, tmax, hit);
}
inline int flat_occluded(const FlatBvh& b, vec3 o, vec3 d, float tmax) {
  return b.width == 8 ? bvh8_occluded(b.nodes8.data(), b.tris.data(), o, d, tmax)
                      : bvh4_occluded(b.nodes.data(), b.tris.data(), o, d, tmax);
}

// Bytes of the node array (the tree's memory without the triangles).
inline size_t node_bytes(const FlatBvh& b) {
  return b.width == 8 ? b.nodes8.size() * sizeof(BvhNode8) : b.nodes.size() * sizeof(BvhNode);
}

}  // namespace quasar
