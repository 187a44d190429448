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
static_assert(BvhBuildOptions{}.max_depth == -1, "the default depth bound is what the traversal stack allows");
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
constexpr int kMaxWidth = 8;
struct BuildInner {
  BuildNode h;
  int n;  // children (0..width)
  BuildNode* child[kMaxWidth];
  float bmin[kMaxWidth][3], bmax[kMaxWidth][3];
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
  if (child_count < 2 || child_count > kMaxWidth) return nullptr;  // maxBranchingFactor is 4 or 8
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

// ---- Fallback: median split on centroids, depth about log_w(n / leaf size) --
// Used only when Embree's SAH tree would be deeper than the traversal stack
// allows (e.g. coordinates spread over many orders of magnitude).
struct MedianBuilder {
  const float* pos;  // 9 floats per triangle
  int max_leaf;
  int width;  // 4 or 8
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
    // Four quarters (eight eighths): halve at the median, then halve each
    // part that is larger than a leaf, once more (twice more).
    unsigned* part[kMaxWidth] = {ids};
    size_t size[kMaxWidth] = {n};
    int k = 1;
    for (int round = 0; round < (width == 8 ? 3 : 2); ++round)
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

// ---- Flattening the 8-wide tree -------------------------------------------
// Quantisation of one axis (intersect.h, "Compressed boxes"): the smallest
// exponent e with s = 2^e such that org = k s (k = floor(lo / s)) and
// org + 255 s >= hi, with |k| + 255 < 2^24 so that every plane org + q s is a
// float and computed exactly. Double holds all of these exactly.
struct AxisQuant {
  double org, s;
  int e;
};
AxisQuant quantise_axis(float lo, float hi) {
  int e = 0;
  std::frexp(((double)hi - (double)lo) / 255.0, &e);  // (hi - lo) / 255 < 2^e
  e = std::max(e - 1, -100);                          // try one finer first
  for (;; ++e) {
    if (e > 126) throw std::invalid_argument("build_bvh: a node box too large to quantise");
    double s = std::ldexp(1.0, e);
    double k = std::floor((double)lo / s);
    if (k * s > (double)lo) k -= 1.0;
    if (std::fabs(k) + 256.0 > 16777216.0) continue;
    if ((double)hi - k * s > 255.0 * s) continue;
    return AxisQuant{k * s, s, e};
  }
}
// The largest q with org + q s <= x, the smallest with org + q s >= x.
int quant_down(double x, const AxisQuant& a) {
  double q = std::floor((x - a.org) / a.s);
  while (a.org + q * a.s > x) q -= 1.0;
  while (a.org + (q + 1.0) * a.s <= x) q += 1.0;
  if (q < 0.0 || q > 255.0) throw std::logic_error("build_bvh: quantised plane out of range");
  return (int)q;
}
int quant_up(double x, const AxisQuant& a) {
  double q = std::ceil((x - a.org) / a.s);
  while (a.org + q * a.s < x) q += 1.0;
  while (a.org + (q - 1.0) * a.s >= x) q -= 1.0;
  if (q < 0.0 || q > 255.0) throw std::logic_error("build_bvh: quantised plane out of range");
  return (int)q;
}

// Octant order (types.h): slot s gets the child nearest along the diagonal
// direction of sign bits s, by a greedy assignment on the cost
// dot(child centre - node centre, direction of s), smallest first
// (Ylitie et al. 2017, section 3.2, with a greedy instead of an auction).
void octant_slots(const BuildInner* n, int slot_child[8]) {
  double pc[3];
  for (int a = 0; a < 3; ++a) {
    double lo = INFINITY, hi = -INFINITY;
    for (int c = 0; c < n->n; ++c) lo = std::min(lo, (double)n->bmin[c][a]), hi = std::max(hi, (double)n->bmax[c][a]);
    pc[a] = 0.5 * (lo + hi);
  }
  struct Pair {
    double cost;
    int c, s;
  };
  Pair pairs[kMaxWidth * 8];
  int np = 0;
  for (int c = 0; c < n->n; ++c)
    for (int sl = 0; sl < 8; ++sl) {
      double cost = 0.0;
      for (int a = 0; a < 3; ++a) {
        double d = 0.5 * ((double)n->bmin[c][a] + (double)n->bmax[c][a]) - pc[a];
        cost += (sl >> a & 1) ? -d : d;
      }
      pairs[np++] = Pair{cost, c, sl};
    }
  std::sort(pairs, pairs + np, [](const Pair& x, const Pair& y) {
    return x.cost < y.cost || (x.cost == y.cost && (x.c < y.c || (x.c == y.c && x.s < y.s)));
  });
  bool used[kMaxWidth] = {};
  for (int sl = 0; sl < 8; ++sl) slot_child[sl] = -1;
  for (int i = 0; i < np; ++i)
    if (!used[pairs[i].c] && slot_child[pairs[i].s] < 0) slot_child[pairs[i].s] = pairs[i].c, used[pairs[i].c] = true;
}

struct Flattener8 {
  const float* pos;
  BvhNode8* nodes;
  TriVerts* tris;

  // Node n goes to slot ni; its inner children to [kids, kids + k) in slot
  // order, their subtrees after them, one after the other; its leaf
  // children's triangles to [ti, ti + L) in slot order, the inner children's
  // subtrees' triangles after them.
  void run(const BuildInner* n, int ni, int kids, int ti) const {
    BvhNode8& out = nodes[ni];
    std::memset(&out, 0, sizeof out);
    int slot_child[8];
    octant_slots(n, slot_child);
    AxisQuant ax[3];
    for (int a = 0; a < 3; ++a) {
      float lo = INFINITY, hi = -INFINITY;
      for (int c = 0; c < n->n; ++c) lo = std::min(lo, pad_down(n->bmin[c][a])), hi = std::max(hi, pad_up(n->bmax[c][a]));
      if (n->n == 0) lo = hi = 0.0f;
      ax[a] = quantise_axis(lo, hi);
      out.org[a] = (float)ax[a].org;
      out.exps |= (uint)(ax[a].e + 127) << (8 * a);
    }
    uint8_t* q = reinterpret_cast<uint8_t*>(out.q);
    uint8_t* first = reinterpret_cast<uint8_t*>(out.lane);
    uint8_t* count = first + 8;
    int leaf_tris = 0, inner = 0;
    for (int c = 0; c < n->n; ++c) {
      if (n->child[c]->leaf) leaf_tris += n->child[c]->tris;
      else ++inner;
    }
    out.child_base = kids;
    out.tri_base = ti;
    struct Sub {
      const BuildInner* n;
      int ni, kids, ti;
    } sub[8];
    int nsub = 0;
    int next_leaf = 0, next_kids = kids + inner, next_tri = ti + leaf_tris;
    for (int sl = 0; sl < 8; ++sl) {
      int c = slot_child[sl];
      if (c < 0) {
        for (int a = 0; a < 3; ++a) q[8 * (2 * a) + sl] = 255, q[8 * (2 * a + 1) + sl] = 0;
        first[sl] = 0;
        count[sl] = BVH8_COUNT_EMPTY;
        continue;
      }
      for (int a = 0; a < 3; ++a) {
        q[8 * (2 * a) + sl] = (uint8_t)quant_down(pad_down(n->bmin[c][a]), ax[a]);
        q[8 * (2 * a + 1) + sl] = (uint8_t)quant_up(pad_up(n->bmax[c][a]), ax[a]);
      }
      const BuildNode* ch = n->child[c];
      if (ch->leaf) {
        first[sl] = (uint8_t)next_leaf;
        count[sl] = (uint8_t)ch->tris;
        const auto* l = reinterpret_cast<const BuildLeaf*>(ch);
        for (int i = 0; i < l->h.tris; ++i) {
          TriVerts& t = tris[ti + next_leaf + i];
          const float* p = pos + 9 * static_cast<size_t>(l->prim[i]);
          std::memcpy(t.p0, p, 12);
          std::memcpy(t.p1, p + 3, 12);
          std::memcpy(t.p2, p + 6, 12);
          t.prim = l->prim[i];
          t.kind = t.pad1 = 0;
        }
        next_leaf += ch->tris;
      } else {
        first[sl] = (uint8_t)nsub;
        count[sl] = BVH8_COUNT_INNER;
        sub[nsub] = Sub{reinterpret_cast<const BuildInner*>(ch), kids + nsub, next_kids, next_tri};
        next_kids += ch->nodes - 1, next_tri += ch->tris;
        ++nsub;
      }
    }
    auto do_sub = [&](int j) { run(sub[j].n, sub[j].ni, sub[j].kids, sub[j].ti); };
    if (n->h.tris > 16384) {
      tbb::parallel_for(0, nsub, do_sub);
    } else {
      for (int j = 0; j < nsub; ++j) do_sub(j);
    }
  }
};

}  // namespace

FlatBvh build_bvh(const float* tri_pos, size_t tri_count, const BvhBuildOptions& options) {
  FlatBvh out;
  auto t0 = Clock::now();
  if (options.width != 4 && options.width != 8)
    throw std::invalid_argument("build_bvh: width must be 4 or 8 (is " + std::to_string(options.width) + ")");
  out.width = options.width;
  out.traversal_cost = options.traversal_cost > 0.0f ? options.traversal_cost : auto_traversal_cost(tri_count);
  const int depth_limit = options.width == 8 ? BVH8_MAX_DEPTH : BVH_MAX_DEPTH;
  const int max_depth = options.max_depth < 0 ? depth_limit : options.max_depth;
  if (options.max_leaf_size < 1 || options.max_leaf_size > RTC_BUILD_MAX_PRIMITIVES_PER_LEAF)
    throw std::invalid_argument("build_bvh: max_leaf_size must be in 1.." +
                                std::to_string(RTC_BUILD_MAX_PRIMITIVES_PER_LEAF));
  if (max_depth > depth_limit)
    throw std::invalid_argument("build_bvh: max_depth must be in 0.." + std::to_string(depth_limit) + " for width " +
                                std::to_string(options.width));
  // Offsets are int (a tree has fewer nodes than triangles).
  if (tri_count > static_cast<size_t>(INT_MAX / 2))
    throw std::length_error("build_bvh: " + std::to_string(tri_count) + " triangles exceed the int offsets of BvhNode");

  // The root is always a node: it holds the root's children, or, when the
  // whole tree is one leaf (or empty), that leaf (or nothing) in lane 0.
  BuildInner wrapper{};
  if (tri_count == 0) {
    finish_inner(&wrapper);
    if (out.width == 8) {
      out.nodes8.resize(1);
      Flattener8{tri_pos, out.nodes8.data(), nullptr}.run(&wrapper, 0, 1, 0);
    } else {
      out.nodes.resize(1);
      Flattener{tri_pos, out.nodes.data(), nullptr}.run(&wrapper, 0, 0);
    }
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
  args.maxBranchingFactor = static_cast<unsigned>(options.width);
  // Embree's builder turns every subtree that starts within 8 levels of
  // maxDepth into a "large leaf", split without SAH. For the 4-wide tree
  // (maxDepth 21) that only touches pathological input; for the 8-wide one
  // (BVH8_MAX_DEPTH 12) it would start at depth 4 and spoil every tree
  // (measured: leaves 18 times wider). So the 8-wide build leaves Embree the
  // 8 levels and relies on the depth check below and its fallback.
  args.maxDepth = static_cast<unsigned>(options.width == 8 ? max_depth + 8 : max_depth);  // checked again below
  args.sahBlockSize = 1;
  args.minLeafSize = 1;
  args.maxLeafSize = static_cast<unsigned>(options.max_leaf_size);
  args.traversalCost = out.traversal_cost;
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
  if (!root || root->depth > max_depth) {
    RTCError err = rtcGetDeviceError(dev);
    if (!root && err != RTC_ERROR_UNKNOWN && err != RTC_ERROR_NONE) {
      rtcReleaseBVH(bvh);
      throw std::runtime_error("build_bvh: rtcBuildBVH failed, RTCError " + std::to_string(static_cast<int>(err)));
    }
    median.reset(new MedianBuilder{tri_pos, options.max_leaf_size, options.width, {}, {}});
    median_ids.resize(tri_count);
    for (size_t i = 0; i < tri_count; ++i) median_ids[i] = static_cast<unsigned>(i);
    root = median->build(median_ids.data(), tri_count);
    out.fallback = true;
  }
  out.build_ms = ms_since(t0);
  if (root->depth > max_depth) {
    rtcReleaseBVH(bvh);
    throw std::invalid_argument("build_bvh: even a median split needs depth " + std::to_string(root->depth) +
                                " > max_depth " + std::to_string(max_depth));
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
  out.tris.resize(tri_count);
  if (out.width == 8) {
    out.nodes8.resize(static_cast<size_t>(root->nodes));
    Flattener8{tri_pos, out.nodes8.data(), out.tris.data()}.run(reinterpret_cast<const BuildInner*>(root), 0, 1, 0);
  } else {
    out.nodes.resize(static_cast<size_t>(root->nodes));
    Flattener{tri_pos, out.nodes.data(), out.tris.data()}.run(reinterpret_cast<const BuildInner*>(root), 0, 0);
  }
  rtcReleaseBVH(bvh);  // frees the node memory: only after flattening
  out.flatten_ms = ms_since(t1);
  return out;
}

}  // namespace quasar
