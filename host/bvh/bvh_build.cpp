// bvh_build.cpp: Embree rtcBuildBVH -> depth-first BvhNode/TriVerts arrays.
//
// The shape follows LuxCore's bvhembreebuild.cpp: Embree allocates and links
// our own node structs through callbacks, then one pass lays them out. Here the
// callbacks also record each subtree's node count, triangle count and depth
// (setNodeChildren runs after all children are complete), so every subtree's
// place in the output arrays is known and the flattening runs in parallel.
#include "bvh/bvh_build.h"

#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstring>
#include <deque>
#include <memory>
#include <stdexcept>
#include <string>

#include "kernels/shared/intersect.h"

namespace quasar {
static_assert(BvhBuildOptions{}.max_depth == BVH_MAX_DEPTH, "the default depth bound is what the traversal stack allows");
namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

// ---- Build tree (Embree's callbacks or the fallback fill it) ----------------
// A leaf is no node of the output: it becomes a lane of its parent. So a
// leaf's subtree has 0 nodes and depth -1, and an inner node whose children
// are all leaves has depth 0 (BvhBuildOptions::max_depth counts nodes).
struct BuildNode {
  int leaf;   // 1: BuildLeaf, 0: BuildInner
  int nodes;  // output nodes in this subtree
  int tris;   // triangles in this subtree
  int depth;  // edges to the deepest node below
};
struct BuildInner {
  BuildNode h;
  int n;  // children (0..4)
  BuildNode* child[4];
  float bmin[4][3], bmax[4][3];
};
struct BuildLeaf {
  BuildNode h;
  int prim[RTC_BUILD_MAX_PRIMITIVES_PER_LEAF];
};

void finish_inner(BuildInner* in) {
  in->h = BuildNode{0, 1, 0, 0};
  for (int c = 0; c < in->n; ++c) {
    const BuildNode* ch = in->child[c];
    in->h.nodes += ch->nodes;
    in->h.tris += ch->tris;
    in->h.depth = std::max(in->h.depth, ch->depth + 1);
  }
}

void* cb_create_node(RTCThreadLocalAllocator alloc, unsigned int child_count, void*) {
  if (child_count < 2 || child_count > 4) return nullptr;  // maxBranchingFactor is 4
  auto* n = static_cast<BuildInner*>(rtcThreadLocalAlloc(alloc, sizeof(BuildInner), 16));
  n->h.leaf = 0;
  n->n = static_cast<int>(child_count);
  return n;
}
void cb_set_bounds(void* node, const RTCBounds** b, unsigned int child_count, void*) {
  auto* n = static_cast<BuildInner*>(node);
  for (unsigned c = 0; c < child_count; ++c) {
    n->bmin[c][0] = b[c]->lower_x, n->bmin[c][1] = b[c]->lower_y, n->bmin[c][2] = b[c]->lower_z;
    n->bmax[c][0] = b[c]->upper_x, n->bmax[c][1] = b[c]->upper_y, n->bmax[c][2] = b[c]->upper_z;
  }
}
void cb_set_children(void* node, void** children, unsigned int child_count, void*) {
  auto* n = static_cast<BuildInner*>(node);
  for (unsigned c = 0; c < child_count; ++c) n->child[c] = static_cast<BuildNode*>(children[c]);
  finish_inner(n);
}
void* cb_create_leaf(RTCThreadLocalAllocator alloc, const RTCBuildPrimitive* prims, size_t count, void*) {
  auto* n = static_cast<BuildLeaf*>(rtcThreadLocalAlloc(alloc, sizeof(BuildLeaf), 16));
  n->h = BuildNode{1, 0, static_cast<int>(count), -1};
  // Only primID is read: the builder may use geomID's high bits (platform.md).
  for (size_t i = 0; i < count; ++i) n->prim[i] = static_cast<int>(prims[i].primID);
  return n;
}

RTCDevice embree_device() {
  struct Holder {
    RTCDevice dev = rtcNewDevice(nullptr);
    ~Holder() {
      if (dev) rtcReleaseDevice(dev);
    }
  };
  static Holder holder;
  if (!holder.dev) throw std::runtime_error("build_bvh: rtcNewDevice failed");
  return holder.dev;
}

// ---- Fallback: median split on centroids, depth about log4(n / leaf size) ---
// Used only when Embree's SAH tree would be deeper than the traversal stack
// allows (e.g. coordinates spread over many orders of magnitude).
struct MedianBuilder {
  const float* pos;  // 9 floats per triangle
  int max_leaf;
  std::deque<BuildInner> inners;
  std::deque<BuildLeaf> leaves;

  void bounds_of(const unsigned* ids, size_t n, float* lo, float* hi) const {
    lo[0] = lo[1] = lo[2] = INFINITY;
    hi[0] = hi[1] = hi[2] = -INFINITY;
    for (size_t i = 0; i < n; ++i)
      for (int v = 0; v < 3; ++v)
        for (int a = 0; a < 3; ++a) {
          float x = pos[9 * static_cast<size_t>(ids[i]) + 3 * v + a];
          lo[a] = std::min(lo[a], x), hi[a] = std::max(hi[a], x);
        }
  }
  // Twice the centre of the triangle's box on axis a.
  float centre2(unsigned id, int a) const {
    const float* p = pos + 9 * static_cast<size_t>(id);
    return std::min({p[a], p[3 + a], p[6 + a]}) + std::max({p[a], p[3 + a], p[6 + a]});
  }
  // Reorders ids[0, n) so that the first n / 2 have the lower centres on the
  // axis where the centres spread most; returns n / 2.
  size_t median_split(unsigned* ids, size_t n) const {
    float clo[3] = {INFINITY, INFINITY, INFINITY}, chi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < n; ++i)
      for (int a = 0; a < 3; ++a) {
        float c = centre2(ids[i], a);
        clo[a] = std::min(clo[a], c), chi[a] = std::max(chi[a], c);
      }
    int axis = 0;
    for (int a = 1; a < 3; ++a)
      if (chi[a] - clo[a] > chi[axis] - clo[axis]) axis = a;
    size_t mid = n / 2;
    std::nth_element(ids, ids + mid, ids + n, [this, axis](unsigned x, unsigned y) {
      float cx = centre2(x, axis), cy = centre2(y, axis);
      return cx < cy || (cx == cy && x < y);
    });
    return mid;
  }
  BuildNode* build(unsigned* ids, size_t n) {
    if (n <= static_cast<size_t>(max_leaf)) {
      leaves.emplace_back();
      BuildLeaf* l = &leaves.back();
      l->h = BuildNode{1, 0, static_cast<int>(n), -1};
      for (size_t i = 0; i < n; ++i) l->prim[i] = static_cast<int>(ids[i]);
      return &l->h;
    }
    // Four quarters: halve at the median, then halve each half that is
    // larger than a leaf.
    unsigned* part[4] = {ids};
    size_t size[4] = {n};
    int k = 1;
    for (int round = 0; round < 2; ++round)
      for (int i = 0, m = k; i < m; ++i)
        if (size[i] > static_cast<size_t>(max_leaf)) {
          size_t mid = median_split(part[i], size[i]);
          part[k] = part[i] + mid, size[k] = size[i] - mid, ++k;
          size[i] = mid;
        }
    inners.emplace_back();
    BuildInner* in = &inners.back();
    in->n = k;
    for (int c = 0; c < k; ++c) {
      bounds_of(part[c], size[c], in->bmin[c], in->bmax[c]);
      in->child[c] = build(part[c], size[c]);
    }
    finish_inner(in);
    return &in->h;
  }
};

// ---- Flattening -------------------------------------------------------------
// Boxes are padded outward: relative 2^-20 (8-16 ulps) plus an absolute 1e-10;
// intersect.h ("Boxes") explains why. Rounded outward in double then to float.
float pad_down(float x) {
  double d = static_cast<double>(x) - (std::fabs(static_cast<double>(x)) * 0x1p-20 + 1e-10);
  float f = static_cast<float>(d);
  return f < x ? f : std::nextafter(x, -INFINITY);
}
float pad_up(float x) {
  double d = static_cast<double>(x) + (std::fabs(static_cast<double>(x)) * 0x1p-20 + 1e-10);
  float f = static_cast<float>(d);
  return f > x ? f : std::nextafter(x, INFINITY);
}

struct Flattener {
  const float* pos;
  BvhNode* nodes;
  TriVerts* tris;

  // Node n goes to slot ni; its descendants fill [ni + 1, ni + n->h.nodes):
  // depth first, each inner child's subtree after the previous one's, so
  // the first inner child directly follows its parent. Its leaves' triangles
  // go to [ti, ti + n->h.tris) in lane order.
  void run(const BuildInner* n, int ni, int ti) const {
    BvhNode& out = nodes[ni];
    int slot[4], first[4];
    for (int c = 0, next_node = ni + 1, next_tri = ti; c < 4; ++c) {
      if (c >= n->n) {  // empty lane (see types.h)
        for (int a = 0; a < 3; ++a) out.box[2 * a][c] = BVH_EMPTY_LO, out.box[2 * a + 1][c] = BVH_EMPTY_HI;
        out.child[c] = 0;
        out.count[c] = 0;
        continue;
      }
      for (int a = 0; a < 3; ++a)
        out.box[2 * a][c] = pad_down(n->bmin[c][a]), out.box[2 * a + 1][c] = pad_up(n->bmax[c][a]);
      const BuildNode* ch = n->child[c];
      slot[c] = next_node, first[c] = next_tri;
      next_node += ch->nodes, next_tri += ch->tris;
      out.child[c] = ch->leaf ? first[c] : slot[c];
      out.count[c] = ch->leaf ? ch->tris : 0;
    }
    auto do_child = [&](int c) {
      const BuildNode* ch = n->child[c];
      if (!ch->leaf) return run(reinterpret_cast<const BuildInner*>(ch), slot[c], first[c]);
      const auto* l = reinterpret_cast<const BuildLeaf*>(ch);
      for (int i = 0; i < l->h.tris; ++i) {
        TriVerts& t = tris[first[c] + i];
        const float* p = pos + 9 * static_cast<size_t>(l->prim[i]);
        std::memcpy(t.p0, p, 12);
        std::memcpy(t.p1, p + 3, 12);
        std::memcpy(t.p2, p + 6, 12);
        t.prim = l->prim[i];
        t.kind = t.pad1 = 0;
      }
    };
    if (n->h.tris > 16384) {
      tbb::parallel_for(0, n->n, do_child);
    } else {
      for (int c = 0; c < n->n; ++c) do_child(c);
    }
  }
};

}  // namespace

FlatBvh build_bvh(const float* tri_pos, size_t tri_count, const BvhBuildOptions& options) {
  FlatBvh out;
  auto t0 = Clock::now();
  if (options.max_leaf_size < 1 || options.max_leaf_size > RTC_BUILD_MAX_PRIMITIVES_PER_LEAF)
    throw std::invalid_argument("build_bvh: max_leaf_size must be in 1.." +
                                std::to_string(RTC_BUILD_MAX_PRIMITIVES_PER_LEAF));
  if (options.max_depth < 0 || options.max_depth > BVH_MAX_DEPTH)
    throw std::invalid_argument("build_bvh: max_depth must be in 0.." + std::to_string(BVH_MAX_DEPTH));
  // Offsets are int (a tree has fewer nodes than triangles).
  if (tri_count > static_cast<size_t>(INT_MAX / 2))
    throw std::length_error("build_bvh: " + std::to_string(tri_count) + " triangles exceed the int offsets of BvhNode");

  // The root is always a node: it holds the root's children, or, when the
  // whole tree is one leaf (or empty), that leaf (or nothing) in lane 0.
  BuildInner wrapper{};
  if (tri_count == 0) {
    finish_inner(&wrapper);
    out.nodes.resize(1);
    Flattener{tri_pos, out.nodes.data(), nullptr}.run(&wrapper, 0, 0);
    out.build_ms = ms_since(t0);
    return out;
  }

  // Validate and make the build primitives (their bounds) in one pass; the root
  // box (needed when the root is a leaf) is taken here because the builder
  // reorders the array (platform.md).
  std::vector<RTCBuildPrimitive> prims(tri_count);
  float root_lo[3] = {INFINITY, INFINITY, INFINITY}, root_hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t i = 0; i < tri_count; ++i) {
    const float* p = tri_pos + 9 * i;
    for (int k = 0; k < 9; ++k)
      if (!std::isfinite(p[k]))
        throw std::invalid_argument("build_bvh: triangle " + std::to_string(i) + " has a non-finite vertex coordinate (" +
                                    std::to_string(p[k]) + ")");
    RTCBuildPrimitive& b = prims[i];
    b.lower_x = std::min({p[0], p[3], p[6]}), b.upper_x = std::max({p[0], p[3], p[6]});
    b.lower_y = std::min({p[1], p[4], p[7]}), b.upper_y = std::max({p[1], p[4], p[7]});
    b.lower_z = std::min({p[2], p[5], p[8]}), b.upper_z = std::max({p[2], p[5], p[8]});
    b.geomID = 0;
    b.primID = static_cast<unsigned>(i);
    root_lo[0] = std::min(root_lo[0], b.lower_x), root_hi[0] = std::max(root_hi[0], b.upper_x);
    root_lo[1] = std::min(root_lo[1], b.lower_y), root_hi[1] = std::max(root_hi[1], b.upper_y);
    root_lo[2] = std::min(root_lo[2], b.lower_z), root_hi[2] = std::max(root_hi[2], b.upper_z);
  }

  RTCDevice dev = embree_device();
  RTCBVH bvh = rtcNewBVH(dev);
  RTCBuildArguments args = rtcDefaultBuildArguments();
  args.byteSize = sizeof(args);
  args.buildQuality = RTC_BUILD_QUALITY_MEDIUM;  // binned SAH (HIGH = spatial splits, no gain here)
  args.buildFlags = RTC_BUILD_FLAG_NONE;
  args.maxBranchingFactor = 4;
  args.maxDepth = static_cast<unsigned>(options.max_depth);  // checked again below
  args.sahBlockSize = 1;
  args.minLeafSize = 1;
  args.maxLeafSize = static_cast<unsigned>(options.max_leaf_size);
  args.traversalCost = options.traversal_cost;
  args.intersectionCost = options.intersection_cost;
  args.bvh = bvh;
  args.primitives = prims.data();
  args.primitiveCount = prims.size();
  args.primitiveArrayCapacity = prims.size();
  args.createNode = cb_create_node;
  args.setNodeChildren = cb_set_children;
  args.setNodeBounds = cb_set_bounds;
  args.createLeaf = cb_create_leaf;
  args.splitPrimitive = nullptr;
  args.buildProgress = nullptr;
  args.userPtr = nullptr;
  auto* root = static_cast<const BuildNode*>(rtcBuildBVH(&args));

  // Embree throws (and returns null) when its SAH tree would pass maxDepth; the
  // median split cannot. Any other error is real.
  std::unique_ptr<MedianBuilder> median;
  std::vector<unsigned> median_ids;
  if (!root || root->depth > options.max_depth) {
    RTCError err = rtcGetDeviceError(dev);
    if (!root && err != RTC_ERROR_UNKNOWN && err != RTC_ERROR_NONE) {
      rtcReleaseBVH(bvh);
      throw std::runtime_error("build_bvh: rtcBuildBVH failed, RTCError " + std::to_string(static_cast<int>(err)));
    }
    median.reset(new MedianBuilder{tri_pos, options.max_leaf_size, {}, {}});
    median_ids.resize(tri_count);
    for (size_t i = 0; i < tri_count; ++i) median_ids[i] = static_cast<unsigned>(i);
    root = median->build(median_ids.data(), tri_count);
    out.fallback = true;
  }
  out.build_ms = ms_since(t0);
  if (root->depth > options.max_depth) {
    rtcReleaseBVH(bvh);
    throw std::invalid_argument("build_bvh: even a median split needs depth " + std::to_string(root->depth) +
                                " > max_depth " + std::to_string(options.max_depth));
  }

  auto t1 = Clock::now();
  if (root->leaf) {
    wrapper.n = 1;
    wrapper.child[0] = const_cast<BuildNode*>(root);
    for (int a = 0; a < 3; ++a) wrapper.bmin[0][a] = root_lo[a], wrapper.bmax[0][a] = root_hi[a];
    finish_inner(&wrapper);
    root = &wrapper.h;
  }
  out.depth = root->depth;
  out.nodes.resize(static_cast<size_t>(root->nodes));
  out.tris.resize(tri_count);
  Flattener f{tri_pos, out.nodes.data(), out.tris.data()};
  f.run(reinterpret_cast<const BuildInner*>(root), 0, 0);
  rtcReleaseBVH(bvh);  // frees the node memory: only after flattening
  out.flatten_ms = ms_since(t1);
  return out;
}

}  // namespace quasar
