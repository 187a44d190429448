// The photon kd-tree: build invariants, fixed-radius and k-nearest queries
// against brute force (exact index sets), degenerate inputs, the normal
// encoding, the gather filter, kernel normalisation and a plane furnace.
// Seeds are fixed; QUASAR_TEST_SEED=<n> overrides them to reproduce a failure.
#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <random>
#include <vector>

#include "kernels/shared/kdtree.h"
#include "photon/kdtree_build.h"

namespace quasar {
namespace {

unsigned test_seed(unsigned fallback) {
  const char* s = std::getenv("QUASAR_TEST_SEED");
  return s ? (unsigned)std::strtoul(s, nullptr, 10) : fallback;
}

// A photon whose payload fields name its original index, to check that the
// build only permutes.
Photon make_photon(int i, float x, float y, float z) {
  Photon p{};
  p.pos[0] = x;
  p.pos[1] = y;
  p.pos[2] = z;
  p.tag = i;
  p.power[0] = (float)i;
  p.power[1] = 1.0f;
  p.power[2] = 2.0f;
  p.flags = 0x7c;  // garbage the build must overwrite
  p.wi[0] = 0.0f;
  p.wi[1] = 0.0f;
  p.wi[2] = 1.0f;
  p.nrm = i * 7 + 1;
  return p;
}

void check_tree(const std::vector<Photon>& tree, int n_before) {
  const int n = (int)tree.size();
  ASSERT_EQ(n, n_before);
  std::vector<int> seen(n, 0);
  for (int i = 0; i < n; ++i) {
    const Photon& p = tree[i];
    ASSERT_GE(p.tag, 0);
    ASSERT_LT(p.tag, n);
    seen[p.tag] += 1;
    EXPECT_EQ(p.power[0], (float)p.tag);
    EXPECT_EQ(p.nrm, p.tag * 7 + 1);
    EXPECT_GE(p.flags, 0);
    EXPECT_LE(p.flags, 2) << "only the axis bits may be set";
    // Every ancestor's split must put this node on the right side.
    for (int c = i; c > 0;) {
      int a = (c - 1) / 2;
      int axis = tree[a].flags & PHOTON_AXIS_MASK;
      if (c == 2 * a + 1)
        ASSERT_LE(p.pos[axis], tree[a].pos[axis]) << "node " << i << " ancestor " << a;
      else
        ASSERT_GE(p.pos[axis], tree[a].pos[axis]) << "node " << i << " ancestor " << a;
      c = a;
    }
  }
  for (int i = 0; i < n; ++i) ASSERT_EQ(seen[i], 1) << "photon " << i << " lost or duplicated";
}

std::vector<int> brute_radius(const std::vector<Photon>& ph, vec3 x, float r2) {
  std::vector<int> out;
  for (int i = 0; i < (int)ph.size(); ++i)
    if (kd_dist2(&ph[i], x) < r2) out.push_back(i);
  return out;
}

std::vector<int> tree_radius(const std::vector<Photon>& ph, vec3 x, float r2) {
  std::vector<int> out;
  KdIter it;
  kd_iter_init(&it, x, r2);
  const int n = (int)ph.size();
  for (int i = kd_iter_next(&it, ph.data(), n); i >= 0; i = kd_iter_next(&it, ph.data(), n)) out.push_back(i);
  EXPECT_EQ(kd_iter_next(&it, ph.data(), n), -1) << "an exhausted iterator stays exhausted";
  std::sort(out.begin(), out.end());
  return out;
}

// kd_knn against brute force. Ties at the k-th distance make the index set
// ambiguous, so: the sorted distances must equal the k smallest brute-force
// distances exactly, every photon strictly closer than the k-th must be
// there, indices must be distinct and d2 must be their kd_dist2.
void check_knn(const std::vector<Photon>& ph, vec3 x, float max_r2, int k) {
  const int n = (int)ph.size();
  int idx[KD_KNN_MAX];
  float d2[KD_KNN_MAX];
  const int got = kd_knn(ph.data(), n, x, max_r2, k, idx, d2);
  const int kk = std::min(std::max(k, 0), KD_KNN_MAX);

  std::vector<std::pair<float, int>> all;
  for (int i = 0; i < n; ++i) {
    float d = kd_dist2(&ph[i], x);
    if (d < max_r2) all.push_back({d, i});
  }
  std::sort(all.begin(), all.end());
  const int want = std::min<int>(kk, (int)all.size());
  ASSERT_EQ(got, want) << "k " << k << " n " << n;
  if (got == 0) return;

  std::vector<float> got_d(d2, d2 + got);
  for (int j = 0; j < got; ++j) {
    ASSERT_GE(idx[j], 0);
    ASSERT_LT(idx[j], n);
    EXPECT_EQ(d2[j], kd_dist2(&ph[idx[j]], x));
    EXPECT_LE(d2[j], d2[0]) << "d2[0] must be the largest";
  }
  std::vector<int> got_i(idx, idx + got);
  std::sort(got_i.begin(), got_i.end());
  ASSERT_TRUE(std::adjacent_find(got_i.begin(), got_i.end()) == got_i.end()) << "duplicate index";
  std::sort(got_d.begin(), got_d.end());
  for (int j = 0; j < got; ++j) ASSERT_EQ(got_d[j], all[j].first) << "j " << j;
  const float kth = all[got - 1].first;
  for (int j = 0; j < got && all[j].first < kth; ++j)
    ASSERT_TRUE(std::binary_search(got_i.begin(), got_i.end(), all[j].second)) << "missing " << all[j].second;
}

// Radius and kNN queries at the photons themselves, at jittered points and
// outside the cloud, at several radii and k.
void check_queries(const std::vector<Photon>& ph, std::mt19937& rng, int n_queries, float scale) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const float radii[] = {0.0f, 1e-6f * scale, 0.01f * scale, 0.05f * scale, 0.3f * scale, 10.0f * scale};
  const int ks[] = {1, 2, 5, 50, KD_KNN_MAX, KD_KNN_MAX + 10};
  for (int q = 0; q < n_queries; ++q) {
    vec3 x;
    if (!ph.empty() && q % 3 != 2) {
      const Photon& p = ph[rng() % ph.size()];
      x = v3(p.pos[0], p.pos[1], p.pos[2]);
      if (q % 3 == 1) x = vadd(x, vscale(v3(u(rng), u(rng), u(rng)), 0.02f * scale));
    } else {
      x = vscale(v3(u(rng), u(rng), u(rng)), 1.5f * scale);
    }
    float r = radii[q % 6];
    ASSERT_EQ(tree_radius(ph, x, r * r), brute_radius(ph, x, r * r)) << "query " << q << " r " << r;
    check_knn(ph, x, Q_BIG, ks[q % 6]);
    check_knn(ph, x, r * r, ks[(q + 3) % 6]);
    if (::testing::Test::HasFatalFailure()) return;
  }
}

std::vector<Photon> build_from(std::vector<Photon> ph) {
  int n = (int)ph.size();
  build_photon_kdtree(ph);
  check_tree(ph, n);
  return ph;
}

TEST(KdTree, LeftSizeMatchesHeapLayout) {
  // The left subtree of the root of an n-node left-balanced (complete) heap
  // is the set of heap indices reachable from 1.
  for (long long n = 0; n < 2100; ++n) {
    long long count = 0;
    std::vector<long long> st = {1};
    while (!st.empty()) {
      long long j = st.back();
      st.pop_back();
      if (j >= n) continue;
      ++count;
      st.push_back(2 * j + 1);
      st.push_back(2 * j + 2);
    }
    ASSERT_EQ(kdtree_left_size(n), count) << "n " << n;
  }
}

TEST(KdTree, RandomCloudMatchesBruteForce) {
  std::mt19937 rng(test_seed(1));
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int n : {0, 1, 2, 3, 4, 7, 100, 5000}) {
    std::vector<Photon> ph;
    for (int i = 0; i < n; ++i) ph.push_back(make_photon(i, u(rng), 0.3f * u(rng), 2.0f * u(rng)));
    ph = build_from(ph);
    check_queries(ph, rng, n < 100 ? 60 : 300, 1.0f);
    if (::testing::Test::HasFatalFailure()) return;
  }
}

TEST(KdTree, IdenticalPositions) {
  std::mt19937 rng(test_seed(2));
  // All photons at one point, then clusters of identical points.
  std::vector<Photon> ph;
  for (int i = 0; i < 1000; ++i) ph.push_back(make_photon(i, 0.25f, -0.5f, 1.0f));
  ph = build_from(ph);
  check_queries(ph, rng, 60, 1.0f);
  for (int k : {1, 50, KD_KNN_MAX}) check_knn(ph, v3(0.25f, -0.5f, 1.0f), Q_BIG, k);

  ph.clear();
  std::uniform_int_distribution<int> c(0, 9);
  for (int i = 0; i < 3000; ++i) ph.push_back(make_photon(i, 0.1f * c(rng), 0.1f * c(rng), 0.0f));
  ph = build_from(ph);
  check_queries(ph, rng, 300, 1.0f);
}

TEST(KdTree, PhotonsOnAWall) {
  // All on the plane x = 0.5, on a coarse grid so that many distances tie.
  std::mt19937 rng(test_seed(3));
  std::uniform_int_distribution<int> g(-20, 20);
  std::vector<Photon> ph;
  for (int i = 0; i < 4000; ++i) ph.push_back(make_photon(i, 0.5f, 0.025f * g(rng), 0.025f * g(rng)));
  ph = build_from(ph);
  check_queries(ph, rng, 300, 1.0f);
}

TEST(KdTree, PhotonsOnALine) {
  std::mt19937 rng(test_seed(4));
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  std::vector<Photon> axis_line, diagonal;
  for (int i = 0; i < 3000; ++i) {
    float t = u(rng);
    axis_line.push_back(make_photon(i, 0.0f, t, 0.0f));
    diagonal.push_back(make_photon(i, t, -t, 2.0f * t));
  }
  axis_line = build_from(axis_line);
  check_queries(axis_line, rng, 300, 1.0f);
  diagonal = build_from(diagonal);
  check_queries(diagonal, rng, 300, 1.0f);
}

// The parallel selection build against the reference build (nth_element on
// (coordinate, index) per subtree): the same photon at every node, bit for
// bit, on one thread and on all, with the portable code alone (no SSSE3),
// through a builder reused for a smaller and a larger input. The clouds have
// many equal coordinates (a coarse grid on the walls of a box, -0 and +0
// mixed, whole clusters at one point), so the order of ties decides the tree.
// Then radius and kNN queries against brute force on the largest one.
TEST(KdTree, ParallelBuildMatchesReference) {
  std::mt19937 rng(test_seed(7));
  std::uniform_int_distribution<int> g(0, 64);
  auto cloud = [&](int n) {
    std::vector<Photon> ph;
    for (int i = 0; i < n; ++i) {
      float a = g(rng) / 64.0f, b = g(rng) / 64.0f;
      switch (i % 7) {
        case 0: ph.push_back(make_photon(i, a, 0.0f, b)); break;
        case 1: ph.push_back(make_photon(i, a, -0.0f, b)); break;  // the floor again, signed zero
        case 2: ph.push_back(make_photon(i, 0.0f, a, b)); break;
        case 3: ph.push_back(make_photon(i, 1.0f, a, -b)); break;
        case 4: ph.push_back(make_photon(i, a, b, 1.0f)); break;
        case 5: ph.push_back(make_photon(i, 0.5f, 0.5f, 0.5f)); break;  // one point, many photons
        default: ph.push_back(make_photon(i, a - 0.5f, b * 3.0f, a * b)); break;
      }
    }
    return ph;
  };
  KdTreeBuilder builder;
  std::vector<Photon> tree;
  for (int n : {200000, 4097, 1, 2, 3, 1000, 250000}) {
    const std::vector<Photon> ph = cloud(n);
    std::vector<Photon> want = ph;
    build_photon_kdtree_reference(want);
    check_tree(want, n);
    if (::testing::Test::HasFatalFailure()) return;
    std::vector<Photon> one_thread = ph, portable = ph;
    tbb::task_arena(1).execute([&] { build_photon_kdtree(one_thread); });
    kdtree_build_portable_only(true);
    build_photon_kdtree(portable);
    kdtree_build_portable_only(false);
    builder.build(ph, tree);
    ASSERT_EQ(tree.size(), want.size());
    long long differ = 0, differ_1t = 0, differ_portable = 0;
    for (int i = 0; i < n; ++i) {
      differ += std::memcmp(&tree[i], &want[i], sizeof(Photon)) != 0;
      differ_1t += std::memcmp(&one_thread[i], &want[i], sizeof(Photon)) != 0;
      differ_portable += std::memcmp(&portable[i], &want[i], sizeof(Photon)) != 0;
    }
    EXPECT_EQ(differ, 0) << "nodes of " << n << " differing from the reference (builder reused, all threads)";
    EXPECT_EQ(differ_1t, 0) << "nodes of " << n << " differing from the reference (one thread)";
    EXPECT_EQ(differ_portable, 0) << "nodes of " << n << " differing from the reference (portable code only)";
  }
  check_tree(tree, 250000);
  if (::testing::Test::HasFatalFailure()) return;
  check_queries(tree, rng, 40, 1.0f);
}

TEST(KdTree, RejectsNonFinitePositions) {
  std::vector<Photon> ph = {make_photon(0, 0, 0, 0), make_photon(1, NAN, 0, 0)};
  EXPECT_THROW(build_photon_kdtree(ph), std::invalid_argument);
}

TEST(PhotonNormal, RoundTrip) {
  std::mt19937 rng(test_seed(5));
  std::normal_distribution<float> g;
  std::vector<vec3> dirs = {v3(1, 0, 0), v3(-1, 0, 0), v3(0, 1, 0), v3(0, -1, 0), v3(0, 0, 1), v3(0, 0, -1),
                            v3(1, 1, -1), v3(-1, 1, 0), v3(0, -1, -1)};
  for (int i = 0; i < 200000; ++i) dirs.push_back(v3(g(rng), g(rng), g(rng)));
  double worst = 0.0;
  for (vec3 d : dirs) {
    vec3 n = vnormalize(d);
    int code = photon_nrm_encode(n);
    ASSERT_NE(code, PHOTON_NRM_NONE);
    vec3 m = photon_nrm_decode(code);
    ASSERT_NEAR(vlen(m), 1.0f, 1e-6f);
    double c = std::min(1.0, std::max(-1.0, (double)n.x * m.x + (double)n.y * m.y + (double)n.z * m.z));
    // acos loses precision near 1: use the cross product's length instead.
    vec3 x = vcross(n, m);
    double ang = std::atan2(std::sqrt((double)x.x * x.x + (double)x.y * x.y + (double)x.z * x.z), c);
    worst = std::max(worst, ang);
  }
  // Rounding moves (u, v) by at most h = 1/65535 each; on the octahedron that
  // is a step (h, h, -2h) of length h sqrt(6), perpendicular to p at a face
  // centre, where |p| = 1/sqrt(3) is smallest: an angle of 3 sqrt(2) h =
  // 6.474e-5 rad. Allow float rounding on top.
  EXPECT_LT(worst, 3.0 * std::sqrt(2.0) / 65535.0 * 1.02) << "worst round-trip angle " << worst;
  EXPECT_GT(worst, 0.0) << "quantisation cannot be exact everywhere";
}

TEST(KdTree, PhotonAccept) {
  Photon p = make_photon(0, 0.0f, 0.0f, 0.0f);
  const vec3 x = v3(0.01f, 0.0f, 0.0f);
  p.nrm = photon_nrm_encode(v3(0, 0, 1));
  EXPECT_TRUE(kd_photon_accept(&p, x, v3(0, 0, 1), KD_ACCEPT_COS, Q_BIG));
  EXPECT_FALSE(kd_photon_accept(&p, x, v3(0, 0, -1), KD_ACCEPT_COS, Q_BIG)) << "other side of the surface";
  // 50 and 70 degrees between the normals, either side of the 60 degree cut.
  const float a50 = 50.0f * M_PI_F / 180.0f, a70 = 70.0f * M_PI_F / 180.0f;
  EXPECT_TRUE(kd_photon_accept(&p, x, v3(std::sin(a50), 0, std::cos(a50)), KD_ACCEPT_COS, Q_BIG));
  EXPECT_FALSE(kd_photon_accept(&p, x, v3(std::sin(a70), 0, std::cos(a70)), KD_ACCEPT_COS, Q_BIG));
  // Distance from the tangent plane.
  EXPECT_TRUE(kd_photon_accept(&p, v3(0.3f, 0.0f, 0.009f), v3(0, 0, 1), KD_ACCEPT_COS, 0.01f));
  EXPECT_FALSE(kd_photon_accept(&p, v3(0.0f, 0.0f, 0.011f), v3(0, 0, 1), KD_ACCEPT_COS, 0.01f));
  p.nrm = PHOTON_NRM_NONE;
  EXPECT_FALSE(kd_photon_accept(&p, x, v3(0, 0, -1), -1.0f, Q_BIG)) << "a medium photon has no normal";
}

// Each kernel integrates to 1 over its disc: integral_0^r K(rho^2) 2 pi rho
// d rho by the midpoint rule in double, for several radii; and K = 0 outside.
TEST(DensityKernel, IntegratesToOne) {
  for (int kind : {KD_KERNEL_CONSTANT, KD_KERNEL_CONE, KD_KERNEL_EPANECHNIKOV}) {
    for (float r : {1e-3f, 0.1f, 1.0f, 7.0f}) {
      const float r2 = r * r;
      const int steps = 100000;
      double sum = 0.0;
      for (int s = 0; s < steps; ++s) {
        double rho = (s + 0.5) * r / steps;
        sum += kd_kernel(kind, (float)(rho * rho), r2) * 2.0 * M_PI * rho * (r / (double)steps);
      }
      EXPECT_NEAR(sum, 1.0, 1e-4) << "kind " << kind << " r " << r;
      EXPECT_EQ(kd_kernel(kind, r2, r2), 0.0f);
      EXPECT_EQ(kd_kernel(kind, 1.5f * r2, r2), 0.0f);
      EXPECT_GT(kd_kernel(kind, 0.0f, r2), 0.0f);
    }
  }
  // The specific shapes at the centre: 1, 3 and 2 times the constant.
  EXPECT_FLOAT_EQ(kd_kernel_cone(0.0f, 1.0f), 3.0f / M_PI_F);
  EXPECT_FLOAT_EQ(kd_kernel_epanechnikov(0.0f, 1.0f), 2.0f / M_PI_F);
  EXPECT_FLOAT_EQ(kd_kernel_constant(0.0f, 1.0f), 1.0f / M_PI_F);
}

// Plane furnace: photons uniformly on the square [0,1]^2 of the plane
// z = 0.25, total power Phi, so the irradiance is E = Phi everywhere. A
// second layer 1e-4 below, facing down (the back of a thin wall), must be
// rejected by kd_photon_accept. The fixed-radius estimate sum P K(d2) averaged
// over a grid of queries (each disc inside the square, so its area is exactly
// pi r^2) must give E within 1 %, for every kernel. With 1e6 photons and
// ~310 per disc the statistical error of the average is about 0.1 %.
TEST(KdTree, PlaneFurnace) {
  std::mt19937 rng(test_seed(6));
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const int n = 1000000;
  const float phi = 2.0f;
  const float z = 0.25f;
  std::vector<Photon> ph((size_t)2 * n);
  const int up = photon_nrm_encode(v3(0, 0, 1)), down = photon_nrm_encode(v3(0, 0, -1));
  for (int i = 0; i < 2 * n; ++i) {
    Photon& p = ph[i];
    p = Photon{};
    p.pos[0] = u(rng);
    p.pos[1] = u(rng);
    p.pos[2] = i < n ? z : z - 1e-4f;
    p.power[0] = p.power[1] = p.power[2] = phi / n;
    p.nrm = i < n ? up : down;
  }
  build_photon_kdtree(ph);
  const float r = 0.01f, r2 = r * r;
  const int grid = 100;
  double est[3] = {0, 0, 0}, unfiltered = 0.0;
  int queries = 0;
  for (int a = 0; a < grid; ++a) {
    for (int b = 0; b < grid; ++b) {
      vec3 x = v3(r + (1.0f - 2.0f * r) * (a + 0.5f) / grid, r + (1.0f - 2.0f * r) * (b + 0.5f) / grid, z);
      KdIter it;
      kd_iter_init(&it, x, r2);
      for (int i = kd_iter_next(&it, ph.data(), 2 * n); i >= 0; i = kd_iter_next(&it, ph.data(), 2 * n)) {
        const Photon& p = ph[i];
        // The plane is exact: the in-plane distance is the distance.
        float dx = p.pos[0] - x.x, dy = p.pos[1] - x.y, d2 = dx * dx + dy * dy;
        if (d2 >= r2) continue;
        unfiltered += p.power[0] * kd_kernel_constant(d2, r2);
        if (!kd_photon_accept(&p, x, v3(0, 0, 1), KD_ACCEPT_COS, Q_BIG)) continue;
        for (int kind = 0; kind < 3; ++kind) est[kind] += p.power[0] * kd_kernel(kind, d2, r2);
      }
      ++queries;
    }
  }
  for (int kind = 0; kind < 3; ++kind) {
    double e = est[kind] / queries;
    EXPECT_NEAR(e / phi, 1.0, 0.01) << "kernel " << kind << " estimate " << e << " expected " << phi;
  }
  EXPECT_NEAR(unfiltered / queries / phi, 2.0, 0.02) << "both layers when unfiltered";
}

}  // namespace
}  // namespace quasar
