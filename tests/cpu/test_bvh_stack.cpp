// The traversal stack bounds of kernels/shared/intersect.h, observed: the
// header's BVH_STACK_PROBE hook records the stack's fill after every node's
// pushes, and over many rays on deep trees (coordinates spread over eight
// orders of magnitude; a dense soup with leaves of one triangle) it must stay
// within the proof's bound for the tree's own depth,
// 3 D + 4 (4-wide) and 7 D + 8 (8-wide), and so within BVH_STACK_SIZE and
// BVH8_STACK_SIZE. Seeds are fixed.
#include <algorithm>
static int g_stack_max = 0;
#define BVH_STACK_PROBE(sp) (g_stack_max = std::max(g_stack_max, (sp)))

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "bvh/bvh_build.h"

namespace quasar {
namespace {

// Triangles spread geometrically (as Bvh.DepthBoundOnSkewedInput): deep SAH trees.
std::vector<float> skewed(int n) {
  std::vector<float> p;
  for (int i = 0; i < n; ++i) {
    float x = std::pow(1.005f, (float)i), w = 0.001f * x;
    p.insert(p.end(), {x, -1.0f, -1.0f, x + w, 1.0f, -1.0f, x, 0.0f, 1.0f});
  }
  return p;
}

std::vector<float> soup(int n, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<float> p;
  for (int i = 0; i < n; ++i) {
    float c[3] = {u(rng), u(rng), u(rng)};
    for (int k = 0; k < 3; ++k)
      for (int a = 0; a < 3; ++a) p.push_back(c[a] + 0.3f * u(rng));
  }
  return p;
}

struct Observed {
  int closest = 0, any = 0;
};

Observed trace(const FlatBvh& bvh, const std::vector<float>& pos, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t i = 0; i < pos.size(); ++i) lo[i % 3] = std::min(lo[i % 3], pos[i]), hi[i % 3] = std::max(hi[i % 3], pos[i]);
  Observed ob;
  for (int i = 0; i < 20000; ++i) {
    vec3 o, d;
    // Rays along the long extent find the most overlapping boxes.
    size_t t = (size_t)(rng() % (pos.size() / 9));
    vec3 target = v3(pos[9 * t], 0.5f * u(rng) * (hi[1] - lo[1]), 0.5f * u(rng) * (hi[2] - lo[2]));
    o = v3(i % 2 ? lo[0] - 1.0f : hi[0] + 1.0f, lo[1] + (hi[1] - lo[1]) * 0.5f * (1.0f + u(rng)),
           lo[2] + (hi[2] - lo[2]) * 0.5f * (1.0f + u(rng)));
    d = vsub(target, o);
    Hit h;
    g_stack_max = 0;
    flat_intersect(bvh, o, d, Q_BIG, &h);
    ob.closest = std::max(ob.closest, g_stack_max);
    g_stack_max = 0;
    flat_occluded(bvh, o, d, Q_BIG);
    ob.any = std::max(ob.any, g_stack_max);
  }
  return ob;
}

TEST(BvhStack, WithinTheProvedBound) {
  std::mt19937 rng(11);
  for (int width : {4, 8}) {
    const int lanes = width;
    struct Input {
      const char* name;
      std::vector<float> pos;
    };
    std::vector<Input> inputs = {{"skewed", skewed(4000)}, {"soup", soup(20000, rng)}};
    for (Input& in : inputs) {
      BvhBuildOptions opt;
      opt.width = width;
      opt.max_leaf_size = 1;
      FlatBvh bvh = build_bvh(in.pos.data(), in.pos.size() / 9, opt);
      Observed ob = trace(bvh, in.pos, rng);
      const int bound = (lanes - 1) * bvh.depth + lanes;
      const int size = width == 8 ? BVH8_STACK_SIZE : BVH_STACK_SIZE;
      std::printf("  width %d %-7s depth %2d%s: stack used %2d (closest) %2d (any), bound %2d, size %d\n", width,
                  in.name, bvh.depth, bvh.fallback ? " (median)" : "", ob.closest, ob.any, bound, size);
      EXPECT_LE(ob.closest, bound) << width << " " << in.name;
      EXPECT_LE(ob.any, bound) << width << " " << in.name;
      EXPECT_LE(bound, size);
    }
  }
}

}  // namespace
}  // namespace quasar
