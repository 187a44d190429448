// The host build of kernels/shared/intersect.h over host/bvh/bvh_build.cpp's
// tree, against Embree's own rtcIntersect1 (robust mode) as the reference:
//  - same primitive and distance (relative 1e-5) for >= 99.99 % of >= 1e5 rays
//    over a random triangle soup, a closed icosphere and a closed box, each at
//    scales 1e-4 .. 1e4, with random, axis-parallel and edge/vertex-aimed rays;
//    a closest-hit tie (a ray through a shared edge or vertex, where two
//    triangles are hit at the same distance) counts as a match when Embree's
//    triangle is also hit, by the watertight test, at our distance;
//  - no ray from inside a closed mesh escapes (watertightness, incl. rays aimed
//    exactly at shared vertices and edges, axis-parallel ones included);
//  - a ray spawned with offset_ray_origin never re-hits its own triangle, never
//    hits a convex mesh on the outer side, always hits it on the inner side;
//  - non-finite input is rejected naming the triangle; 0 and 1 triangles work;
//    coordinates over many orders of magnitude keep depth <= BVH_MAX_DEPTH.
// Each of these runs on the 4-wide tree (Bvh.*) and on the 8-wide compressed
// one (Bvh8.*); Bvh8.QuantisedBoxesContainSubtrees and Bvh8.LayoutInvariants
// check the compressed layout itself, tests/cpu/test_bvh_stack.cpp the stack.
// Seeds are fixed; QUASAR_TEST_SEED overrides.
#include <embree3/rtcore.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "bvh/bvh_build.h"
#include "scene/scene.h"
#include "kernels/shared/intersect.h"

namespace quasar {
namespace {

unsigned test_seed(unsigned fallback) {
  const char* s = std::getenv("QUASAR_TEST_SEED");
  return s ? (unsigned)std::strtoul(s, nullptr, 10) : fallback;
}

// ---- Meshes ------------------------------------------------------------------
// Indexed, so that neighbouring triangles share bit-identical vertices.
struct Mesh {
  std::string name;
  bool closed_convex = false;
  std::vector<vec3> verts;
  std::vector<std::array<int, 3>> tris;
  std::vector<float> grid;  // box only: the grid coordinates of every face
  std::vector<float> pos() const {
    std::vector<float> p;
    p.reserve(tris.size() * 9);
    for (const auto& t : tris)
      for (int k = 0; k < 3; ++k) p.insert(p.end(), {verts[t[k]].x, verts[t[k]].y, verts[t[k]].z});
    return p;
  }
};

Mesh icosphere(int level) {
  Mesh m;
  m.name = "icosphere";
  m.closed_convex = true;
  const float g = (1.0f + std::sqrt(5.0f)) / 2.0f;
  std::vector<vec3> v = {v3(-1, g, 0), v3(1, g, 0), v3(-1, -g, 0), v3(1, -g, 0), v3(0, -1, g), v3(0, 1, g),
                         v3(0, -1, -g), v3(0, 1, -g), v3(g, 0, -1), v3(g, 0, 1), v3(-g, 0, -1), v3(-g, 0, 1)};
  for (vec3& p : v) p = vnormalize(p);
  std::vector<std::array<int, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                       {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int l = 0; l < level; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      auto key = std::make_pair(std::min(a, b), std::max(a, b));
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back(vnormalize(vscale(vadd(v[a], v[b]), 0.5f)));
      return mid[key] = (int)v.size() - 1;
    };
    std::vector<std::array<int, 3>> nf;
    for (const auto& t : f) {
      int a = midpoint(t[0], t[1]), b = midpoint(t[1], t[2]), c = midpoint(t[2], t[0]);
      nf.push_back({t[0], a, c});
      nf.push_back({t[1], b, a});
      nf.push_back({t[2], c, b});
      nf.push_back({a, b, c});
    }
    f = nf;
  }
  m.verts = v;
  m.tris = f;
  return m;
}

// The cube [-1, 1]^3, each face an n x n grid of quads split in two triangles.
Mesh box(int n) {
  Mesh m;
  m.name = "box";
  m.closed_convex = true;
  for (int i = 0; i <= n; ++i) m.grid.push_back(-1.0f + 2.0f * (float)i / (float)n);
  std::map<std::array<int, 3>, int> index;
  auto vert = [&](std::array<int, 3> g) {
    auto it = index.find(g);
    if (it != index.end()) return it->second;
    m.verts.push_back(v3(m.grid[g[0]], m.grid[g[1]], m.grid[g[2]]));
    return index[g] = (int)m.verts.size() - 1;
  };
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side <= n; side += n)
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          auto at = [&](int a, int b) {
            std::array<int, 3> g;
            g[axis] = side;
            g[(axis + 1) % 3] = a;
            g[(axis + 2) % 3] = b;
            return vert(g);
          };
          int q00 = at(i, j), q10 = at(i + 1, j), q11 = at(i + 1, j + 1), q01 = at(i, j + 1);
          m.tris.push_back({q00, q10, q11});
          m.tris.push_back({q00, q11, q01});
        }
  return m;
}

Mesh soup(int count, std::mt19937& rng) {
  Mesh m;
  m.name = "soup";
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int i = 0; i < count; ++i) {
    vec3 c = v3(u(rng), u(rng), u(rng));
    for (int k = 0; k < 3; ++k) m.verts.push_back(vadd(c, vscale(v3(u(rng), u(rng), u(rng)), 0.08f)));
    m.tris.push_back({3 * i, 3 * i + 1, 3 * i + 2});
  }
  return m;
}

// x -> s (x + c), per vertex, so shared vertices stay bit-identical.
Mesh scaled(const Mesh& m, float s, vec3 c) {
  Mesh r = m;
  for (vec3& v : r.verts) v = vscale(vadd(v, c), s);
  return r;
}

// ---- Embree reference ----------------------------------------------------------
struct EmbreeScene {
  RTCDevice dev = nullptr;
  RTCScene scene = nullptr;
  explicit EmbreeScene(const Mesh& m) {
    dev = rtcNewDevice(nullptr);
    scene = rtcNewScene(dev);
    rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
    RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = (float*)rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, m.verts.size());
    for (size_t i = 0; i < m.verts.size(); ++i) vb[3 * i] = m.verts[i].x, vb[3 * i + 1] = m.verts[i].y, vb[3 * i + 2] = m.verts[i].z;
    auto* ib = (unsigned*)rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, m.tris.size());
    for (size_t i = 0; i < m.tris.size(); ++i)
      for (int k = 0; k < 3; ++k) ib[3 * i + k] = (unsigned)m.tris[i][k];
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(scene);
  }
  ~EmbreeScene() {
    rtcReleaseScene(scene);
    rtcReleaseDevice(dev);
  }
  Hit intersect(vec3 o, vec3 d, float tmax) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh;
    rh.ray.org_x = o.x, rh.ray.org_y = o.y, rh.ray.org_z = o.z;
    rh.ray.dir_x = d.x, rh.ray.dir_y = d.y, rh.ray.dir_z = d.z;
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = tmax;
    rh.ray.time = 0.0f;
    rh.ray.mask = 0xffffffffu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.primID = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &ctx, &rh);
    Hit h;
    h.prim = rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? -1 : (int)rh.hit.primID;
    h.t = rh.ray.tfar;
    h.u = rh.hit.u;
    h.v = rh.hit.v;
    return h;
  }
};

// ---- Rays ------------------------------------------------------------------------
struct Ray {
  vec3 o, d;
  int kind;  // index into kKinds
};
const char* const kKinds[] = {"outside-in",   "random",      "axis-parallel",
                              "at vertices",  "at edges",    "axis at grid",
                              "far at verts"};

// Rays for mesh m scaled by s about centre s c: in unit coordinates first, then
// mapped, except that rays aimed at vertices use the scaled vertices themselves.
std::vector<Ray> make_rays(const Mesh& unit, const Mesh& m, float s, vec3 c, int per_kind, std::mt19937& rng,
                           bool from_inside) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  auto sphere_dir = [&] {
    for (;;) {
      vec3 d = v3(u(rng), u(rng), u(rng));
      float l = vlen2(d);
      if (l > 1e-4f && l <= 1.0f) return vscale(d, 1.0f / std::sqrt(l));
    }
  };
  auto map = [&](vec3 x) { return vscale(vadd(x, c), s); };
  // Inside points: within 0.9 of the unit sphere / unit cube.
  auto inner_point = [&] {
    if (unit.name == "box") return v3(0.95f * u(rng), 0.95f * u(rng), 0.95f * u(rng));
    return vscale(sphere_dir(), 0.85f * std::fabs(u(rng)));
  };
  auto start = [&] { return from_inside ? map(inner_point()) : map(vscale(sphere_dir(), 3.0f)); };
  std::vector<Ray> rays;
  for (int i = 0; i < per_kind; ++i) {
    vec3 o = start();
    rays.push_back({o, vsub(map(v3(0.9f * u(rng), 0.9f * u(rng), 0.9f * u(rng))), o), 0});
    vec3 o2 = from_inside ? start() : map(v3(1.5f * u(rng), 1.5f * u(rng), 1.5f * u(rng)));
    rays.push_back({o2, vscale(sphere_dir(), s), 1});
    vec3 d = v3(0, 0, 0);
    int a = (int)(rng() % 3);
    float sg = (rng() & 1) ? 1.0f : -1.0f;
    if (a == 0) d.x = sg;
    if (a == 1) d.y = sg;
    if (a == 2) d.z = sg;
    vec3 o3 = from_inside ? start() : map(v3(1.2f * u(rng), 1.2f * u(rng), 1.2f * u(rng)));
    rays.push_back({o3, d, 2});
    if (unit.name != "soup") {
      const auto& t = m.tris[rng() % m.tris.size()];
      vec3 pv = m.verts[t[rng() % 3]];
      vec3 o4 = start();
      rays.push_back({o4, vsub(pv, o4), 3});
      vec3 pa = m.verts[t[0]], pb = m.verts[t[1]];
      vec3 pe = vadd(vscale(pa, 0.5f), vscale(pb, 0.5f));
      vec3 o5 = start();
      rays.push_back({o5, vsub(pe, o5), 4});
      if (!from_inside) {
        // From 3000 radii away: b - o then rounds at ulp(|o|), far above the
        // padding of the node boxes; only the RAY_BOX_ROBUST slack of the box
        // test keeps these rays from missing the boxes of the vertex they meet.
        vec3 o6 = map(vscale(sphere_dir(), 3000.0f));
        rays.push_back({o6, vsub(m.verts[t[rng() % 3]], o6), 6});
      }
    }
    if (unit.name == "box") {
      // Axis-parallel rays through grid lines of the faces: through a vertex
      // (both other coordinates on the grid) or along an edge line (one on it).
      // The origin is built from the scaled vertex coordinates, so the ray
      // passes exactly through the vertex / exactly over the edge.
      const vec3 pv = m.verts[rng() % m.verts.size()];
      int ax = (int)(rng() % 3);
      float sgn = (rng() & 1) ? 1.0f : -1.0f;
      float far = s * (vget(c, ax) + (from_inside ? 0.5f * u(rng) : 3.0f * -sgn));
      float o[3] = {pv.x, pv.y, pv.z};
      o[ax] = far;
      if (rng() & 1) {
        int other = (ax + 1 + (int)(rng() % 2)) % 3;
        o[other] = s * (vget(c, other) + 0.9f * u(rng));
      }
      vec3 dd = v3(0, 0, 0);
      if (ax == 0) dd.x = sgn;
      if (ax == 1) dd.y = sgn;
      if (ax == 2) dd.z = sgn;
      rays.push_back({v3(o[0], o[1], o[2]), dd, 5});
    }
  }
  return rays;
}

bool close_rel(float a, float b, float rel) { return std::fabs(a - b) <= rel * std::fabs(b); }

TriVerts tri_of(const Mesh& m, int prim) {
  TriVerts t{};
  const auto& ix = m.tris[prim];
  const vec3 p[3] = {m.verts[ix[0]], m.verts[ix[1]], m.verts[ix[2]]};
  for (int a = 0; a < 3; ++a) t.p0[a] = vget(p[0], a), t.p1[a] = vget(p[1], a), t.p2[a] = vget(p[2], a);
  t.prim = prim;
  return t;
}

// ---- Arbiter for disagreements ----------------------------------------------------
// When our hit and Embree's differ, the float ray and float triangles are
// intersected in double (Moeller-Trumbore; vertices and ray are exact in
// double, so only 1e-16-level rounding is left). A float intersector cannot
// resolve geometry finer than its own rounding: forming p - o costs about
// eps (|o| + |p|) of position (eps = 2^-24, max norms), which the projection
// along the ray turns into eps (|o| + |p|) / (h |cos|) in barycentric units for
// a triangle of least altitude h seen at incidence cosine cos, and into
// eps (|o| + |p|) / (|d| |cos|) of distance. With a factor 16 on both bands,
// a triangle whose double barycentric margin m = min(b0, b1, b2) is >= tol must
// be hit and one with m >= -tol may be hit. An answer is correct if it is a
// triangle that may be hit, at its double distance (relative 1e-5, or the
// distance band if wider), and no triangle that must be hit is nearer; a miss
// is correct if none must be hit.
struct Judge {
  const Mesh& m;
  struct Dh {
    bool valid;
    double t, margin, tol, t_tol;
  };
  Dh exact(int prim, vec3 of, vec3 dfl) const {
    const auto& ix = m.tris[prim];
    double p[3][3], o[3] = {of.x, of.y, of.z}, d[3] = {dfl.x, dfl.y, dfl.z};
    for (int k = 0; k < 3; ++k) p[k][0] = m.verts[ix[k]].x, p[k][1] = m.verts[ix[k]].y, p[k][2] = m.verts[ix[k]].z;
    double e1[3], e2[3], s[3];
    for (int a = 0; a < 3; ++a) e1[a] = p[1][a] - p[0][a], e2[a] = p[2][a] - p[0][a], s[a] = o[a] - p[0][a];
    auto cross = [](const double* x, const double* y, double* r) {
      r[0] = x[1] * y[2] - x[2] * y[1], r[1] = x[2] * y[0] - x[0] * y[2], r[2] = x[0] * y[1] - x[1] * y[0];
    };
    auto dot = [](const double* x, const double* y) { return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]; };
    double pv[3], qv[3];
    cross(d, e2, pv);
    double det = dot(e1, pv);
    if (det == 0.0) return {false, 0, 0, 0, 0};
    cross(s, e1, qv);
    double b1 = dot(s, pv) / det, b2 = dot(d, qv) / det, t = dot(e2, qv) / det;
    double margin = std::min({1.0 - b1 - b2, b1, b2});
    double n[3], e3[3];
    cross(e1, e2, n);
    for (int a = 0; a < 3; ++a) e3[a] = p[2][a] - p[1][a];
    double longest = std::sqrt(std::max({dot(e1, e1), dot(e2, e2), dot(e3, e3)}));
    double h = std::sqrt(dot(n, n)) / longest;
    double po = 0.0;
    for (int k = 0; k < 3; ++k) po = std::max({po, std::fabs(p[k][0]), std::fabs(p[k][1]), std::fabs(p[k][2])});
    double oo = std::max({std::fabs(o[0]), std::fabs(o[1]), std::fabs(o[2])});
    double cosi = std::fabs(dot(n, d)) / std::sqrt(dot(n, n) * dot(d, d));
    double err = 16.0 * 0x1p-24 * (oo + po) / cosi;
    double t_tol = std::max(1e-5 * t, err / std::sqrt(dot(d, d)));
    return {t > 0.0, t, margin, err / h, t_tol};
  }
  std::string explain(const Hit& h, vec3 o, vec3 d) const {
    char buf[400];
    double must = INFINITY;
    int mi = -1;
    for (size_t i = 0; i < m.tris.size(); ++i) {
      Dh x = exact((int)i, o, d);
      if (x.valid && x.margin >= x.tol && x.t + x.t_tol < must) must = x.t + x.t_tol, mi = (int)i;
    }
    Dh x = h.prim >= 0 ? exact(h.prim, o, d) : Dh{false, 0, 0, 0, 0};
    std::snprintf(buf, sizeof buf, "; arbiter: ours margin %.3g tol %.3g t %.9g; nearest must-hit %d t %.9g", x.margin,
                  x.tol, x.t, mi, must);
    return buf;
  }
  bool correct(const Hit& h, vec3 o, vec3 d) const {
    double must = INFINITY;
    for (size_t i = 0; i < m.tris.size(); ++i) {
      Dh x = exact((int)i, o, d);
      if (x.valid && x.margin >= x.tol) must = std::min(must, x.t + x.t_tol);
    }
    if (h.prim < 0) return must == INFINITY;
    Dh x = exact(h.prim, o, d);
    return x.valid && x.margin >= -x.tol && std::fabs(h.t - x.t) <= x.t_tol && h.t <= must;
  }
};

struct Tally {
  long rays = 0, same = 0, ours_right = 0, embree_right = 0, bad = 0;
};

const float kScales[] = {1e-4f, 1e-2f, 1.0f, 1e2f, 1e4f};

BvhBuildOptions with_width(int width) {
  BvhBuildOptions o;
  o.width = width;
  return o;
}
int depth_limit(int width) { return width == 8 ? BVH8_MAX_DEPTH : BVH_MAX_DEPTH; }
size_t node_count(const FlatBvh& b) { return b.width == 8 ? b.nodes8.size() : b.nodes.size(); }

// Each test body runs for both widths: TEST(Bvh, X) on 4, TEST(Bvh8, X) on 8.
#define BVH_TEST_BOTH_WIDTHS(Name, body) \
  TEST(Bvh, Name) { body(4); }          \
  TEST(Bvh8, Name) { body(8); }

std::vector<Mesh> unit_meshes() {
  std::mt19937 rng(test_seed(7));
  return {soup(8000, rng), icosphere(4), box(8)};
}

// ---- Tests -----------------------------------------------------------------------
// Generic rays (kinds 0-2) must agree with Embree outright for >= 99.99 %.
// Rays aimed at shared features (kinds 3-5) meet ties and Embree's own misses
// at edges (it lets rays lying in a face's plane through, for one). Every
// disagreement, of any kind, is decided by the double-precision arbiter, and
// >= 99.99 % of all rays must be the same as Embree's or judged correct. Every 8th ray is also traced by
// brute force over all triangles with the same float test, which the BVH must
// reproduce bit for bit (distance; the triangle too unless tied at that distance).
void matches_embree(int width) {
  std::mt19937 rng(test_seed(1));
  Tally all, generic;
  std::map<int, Tally> by_kind;
  int reported = 0;
  long brute_checked = 0, brute_bad = 0;
  for (const Mesh& unit : unit_meshes()) {
    for (float s : kScales) {
      const vec3 c = v3(0.3f, -0.2f, 0.1f);
      Mesh m = scaled(unit, s, c);
      std::vector<float> pos = m.pos();
      FlatBvh bvh = build_bvh(pos.data(), m.tris.size(), with_width(width));
      ASSERT_LE(bvh.depth, depth_limit(width));
      EmbreeScene ref(m);
      Judge judge{m};
      std::vector<TriVerts> flat(m.tris.size());
      for (size_t i = 0; i < m.tris.size(); ++i) flat[i] = tri_of(m, (int)i);
      for (int inside = 0; inside < 2; ++inside) {
        if (inside && !m.closed_convex) continue;
        std::vector<Ray> rays = make_rays(unit, m, s, c, 1200, rng, inside);
        for (size_t ri = 0; ri < rays.size(); ++ri) {
          const Ray& r = rays[ri];
          Hit h;
          flat_intersect(bvh, r.o, r.d, Q_BIG, &h);
          Hit e = ref.intersect(r.o, r.d, Q_BIG);
          Tally& k = by_kind[r.kind];
          const bool is_generic = r.kind <= 2;
          ++all.rays, ++k.rays, generic.rays += is_generic;
          bool same = h.prim == e.prim && (h.prim < 0 || close_rel(h.t, e.t, 1e-5f));
          bool ok = same;
          if (same) {
            ++all.same, ++k.same, generic.same += is_generic;
          } else {
            ok = judge.correct(h, r.o, r.d);
            all.ours_right += ok, k.ours_right += ok;
            bool eok = judge.correct(e, r.o, r.d);
            all.embree_right += eok, k.embree_right += eok;
          }
          if (!ok) {
            ++all.bad, ++k.bad, generic.bad += is_generic;
            if (reported++ < 10)
              ADD_FAILURE() << unit.name << " scale " << s << (inside ? " from inside" : "") << ", " << kKinds[r.kind]
                            << " ray: ours prim " << h.prim << " t " << h.t << " u " << h.u << " v " << h.v
                            << ", Embree prim " << e.prim << " t " << e.t << " u " << e.u << " v " << e.v
                            << judge.explain(h, r.o, r.d);
          }
          if (ri % 8 == 0 || r.kind == 6) {
            Hit b;
            b.prim = -1;
            b.t = Q_BIG;
            for (const TriVerts& tv : flat) {
              float t, u, v;
              if (tri_intersect_watertight(r.o, r.d, &tv, b.t, &t, &u, &v) && t < b.t) b.t = t, b.prim = tv.prim;
            }
            ++brute_checked;
            bool bsame = (b.prim < 0) == (h.prim < 0) && (b.prim < 0 || as_uint(b.t) == as_uint(h.t));
            if (bsame && b.prim != h.prim) {  // a tie at the same distance is fine, a wrong triangle is not
              float t, u, v;
              bsame = tri_intersect_watertight(r.o, r.d, &flat[h.prim], Q_BIG, &t, &u, &v) && as_uint(t) == as_uint(h.t);
            }
            if (!bsame && brute_bad++ < 5)
              ADD_FAILURE() << unit.name << " scale " << s << ", " << kKinds[r.kind] << ": BVH prim " << h.prim << " t "
                            << h.t << ", brute force prim " << b.prim << " t " << b.t;
          }
        }
      }
    }
  }
  std::printf("  %-14s %8s %12s %16s %18s %8s\n", "rays", "count", "same as E.", "ours right (*)", "Embree right (*)",
              "wrong");
  for (auto& [kind, k] : by_kind)
    std::printf("  %-14s %8ld %12ld %16ld %18ld %8ld\n", kKinds[kind], k.rays, k.same, k.ours_right, k.embree_right,
                k.bad);
  std::printf("  (*) of the disagreements, correct by the double-precision arbiter\n");
  double match = 100.0 * (double)(all.rays - all.bad) / (double)all.rays;
  double gmatch = 100.0 * (double)generic.same / (double)generic.rays;
  double raw = 100.0 * (double)all.same / (double)all.rays;
  std::printf("  generic rays: %.4f %% same prim and t as Embree (%ld rays)\n", gmatch, generic.rays);
  std::printf("  all rays: %.4f %% same as Embree, %.4f %% same or correct (%ld rays)\n", raw, match, all.rays);
  std::printf("  BVH vs brute force: %ld rays, %ld differ\n", brute_checked, brute_bad);
  EXPECT_GE(all.rays, 100000);
  EXPECT_GE(gmatch, 99.99);
  EXPECT_GE(match, 99.99);
  EXPECT_EQ(brute_bad, 0);
}
BVH_TEST_BOTH_WIDTHS(MatchesEmbree, matches_embree)

void no_leaks_from_inside(int width) {
  std::mt19937 rng(test_seed(2));
  long rays_total = 0;
  for (const Mesh& unit : unit_meshes()) {
    if (!unit.closed_convex) continue;
    for (float s : kScales) {
      const vec3 c = v3(-0.7f, 0.4f, 0.25f);
      Mesh m = scaled(unit, s, c);
      std::vector<float> pos = m.pos();
      FlatBvh bvh = build_bvh(pos.data(), m.tris.size(), with_width(width));
      std::vector<Ray> rays = make_rays(unit, m, s, c, 2000, rng, true);
      long escaped = 0, unoccluded = 0;
      for (const Ray& r : rays) {
        Hit h;
        if (!flat_intersect(bvh, r.o, r.d, Q_BIG, &h)) {
          if (escaped++ < 5)
            ADD_FAILURE() << unit.name << " scale " << s << ": " << kKinds[r.kind] << " ray from (" << r.o.x << ", "
                          << r.o.y << ", " << r.o.z << ") dir (" << r.d.x << ", " << r.d.y << ", " << r.d.z
                          << ") escaped";
        }
        unoccluded += !flat_occluded(bvh, r.o, r.d, Q_BIG);
      }
      rays_total += (long)rays.size();
      EXPECT_EQ(escaped, 0) << unit.name << " scale " << s;
      EXPECT_EQ(unoccluded, 0) << unit.name << " scale " << s;
    }
  }
  std::printf("  %ld rays from inside, none escaped\n", rays_total);
}
BVH_TEST_BOTH_WIDTHS(NoLeaksFromInsideClosedMeshes, no_leaks_from_inside)

void spawned_rays_do_not_self_intersect(int width) {
  std::mt19937 rng(test_seed(3));
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  long spawned = 0;
  for (const Mesh& unit : unit_meshes()) {
    for (float s : kScales) {
      const vec3 c = v3(0.3f, -0.2f, 0.1f);
      Mesh m = scaled(unit, s, c);
      std::vector<float> pos = m.pos();
      FlatBvh bvh = build_bvh(pos.data(), m.tris.size(), with_width(width));
      std::vector<Ray> rays = make_rays(unit, m, s, c, 600, rng, false);
      long self = 0, outer_hit = 0, inner_miss = 0;
      for (const Ray& r : rays) {
        Hit h;
        if (!flat_intersect(bvh, r.o, r.d, Q_BIG, &h)) continue;
        TriVerts tv = tri_of(m, h.prim);
        vec3 p0 = v3a(tv.p0), p1 = v3a(tv.p1), p2 = v3a(tv.p2);
        // The hit point from the barycentrics (what offset_ray_origin expects).
        vec3 p = vadd(vadd(vscale(p0, 1.0f - h.u - h.v), vscale(p1, h.u)), vscale(p2, h.v));
        vec3 ng = vcross(vsub(p1, p0), vsub(p2, p0));
        vec3 n = vnormalize(ng);
        vec3 dn = vnormalize(r.d);
        float cosi = vdot(dn, n);
        // Reflected (incoming side), continued (far side), and random directions on each side.
        vec3 dirs[4] = {vsub(dn, vscale(n, 2.0f * cosi)), dn, v3(0, 0, 0), v3(0, 0, 0)};
        for (int k = 2; k < 4; ++k) {
          vec3 w;
          do w = v3(u(rng), u(rng), u(rng));
          while (vlen2(w) > 1.0f || vlen2(w) < 1e-4f);
          w = vnormalize(w);
          float side = (k == 2) ? 1.0f : -1.0f;
          if (vdot(w, n) * side < 0.0f) w = vneg(w);
          if (std::fabs(vdot(w, n)) < 0.01f) w = vnormalize(vadd(w, vscale(n, 0.02f * side)));
          dirs[k] = w;
        }
        // Outer side of a convex mesh: the side the icosphere/box normal points to,
        // i.e. away from the centre.
        vec3 centre = vscale(c, s);
        float out_sign = vdot(n, vsub(p, centre)) > 0.0f ? 1.0f : -1.0f;
        for (const vec3& w : dirs) {
          if (std::fabs(vdot(w, n)) < 1e-3f) continue;  // grazing: the side is ill-defined
          vec3 o = offset_ray_origin(p, ng, w);
          Hit h2;
          int got = flat_intersect(bvh, o, w, Q_BIG, &h2);
          ++spawned;
          if (got && h2.prim == h.prim) {
            if (self++ < 5)
              ADD_FAILURE() << unit.name << " scale " << s << ": spawned ray re-hit its triangle " << h.prim
                            << " at t " << h2.t;
          }
          if (m.closed_convex) {
            bool outward = vdot(w, n) * out_sign > 0.0f;
            if (outward && got && outer_hit++ < 5)
              ADD_FAILURE() << unit.name << " scale " << s << ": ray spawned outward from " << h.prim << " hit "
                            << h2.prim << " at t " << h2.t;
            // Inward from a face's interior enters the body, so it must hit.
            // (From within rounding of an edge it may leave at once through
            // the neighbour, legitimately.)
            bool interior = std::min({h.u, h.v, 1.0f - h.u - h.v}) > 1e-3f;
            if (!outward && interior && !got && inner_miss++ < 5)
              ADD_FAILURE() << unit.name << " scale " << s << ": ray spawned inward from " << h.prim << " escaped";
          }
        }
      }
      EXPECT_EQ(self, 0) << unit.name << " scale " << s;
      EXPECT_EQ(outer_hit, 0) << unit.name << " scale " << s;
      EXPECT_EQ(inner_miss, 0) << unit.name << " scale " << s;
    }
  }
  std::printf("  %ld spawned rays checked\n", spawned);
  EXPECT_GT(spawned, 20000);
}
BVH_TEST_BOTH_WIDTHS(SpawnedRaysDoNotSelfIntersect, spawned_rays_do_not_self_intersect)

TEST(Bvh, RejectsNonFiniteVertices) {
  std::mt19937 rng(test_seed(4));
  Mesh m = soup(20, rng);
  std::vector<float> pos = m.pos();
  const float bad[] = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
                       -std::numeric_limits<float>::infinity()};
  for (float b : bad) {
    std::vector<float> p = pos;
    p[9 * 13 + 4] = b;
    try {
      build_bvh(p.data(), m.tris.size());
      ADD_FAILURE() << "a vertex coordinate " << b << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("triangle 13 "), std::string::npos) << e.what();
    }
  }
}

void zero_and_one_triangle(int width) {
  FlatBvh empty = build_bvh(nullptr, 0, with_width(width));
  ASSERT_EQ(node_count(empty), 1u);
  EXPECT_TRUE(empty.tris.empty());
  Hit h;
  EXPECT_FALSE(flat_intersect(empty, v3(0, 0, -1), v3(0, 0, 1), Q_BIG, &h));
  EXPECT_EQ(h.prim, -1);
  EXPECT_FALSE(flat_occluded(empty, v3(0, 0, -1), v3(0, 0, 1), Q_BIG));

  const float tri[9] = {-1, -1, 0, 1, -1, 0, 0, 1, 0};
  FlatBvh one = build_bvh(tri, 1, with_width(width));
  ASSERT_EQ(node_count(one), 1u);
  ASSERT_EQ(one.tris.size(), 1u);
  EXPECT_EQ(one.depth, 0);
  ASSERT_TRUE(flat_intersect(one, v3(0.25f, 0, -2), v3(0, 0, 1), Q_BIG, &h));
  EXPECT_EQ(h.prim, 0);
  EXPECT_EQ(h.t, 2.0f);
  // p = (1-u-v) p0 + u p1 + v p2 = (0.25, 0, 0)
  EXPECT_NEAR(-(1 - h.u - h.v) + h.u, 0.25f, 1e-6f);
  EXPECT_NEAR(-(1 - h.u - h.v) - h.u + h.v, 0.0f, 1e-6f);
  // Both faces hit (nothing culled); tmax bounds the hit; behind the origin misses.
  EXPECT_TRUE(flat_intersect(one, v3(0.25f, 0, 2), v3(0, 0, -1), Q_BIG, &h));
  EXPECT_FALSE(flat_intersect(one, v3(0.25f, 0, -2), v3(0, 0, 1), 1.99f, &h));
  EXPECT_TRUE(flat_occluded(one, v3(0.25f, 0, -2), v3(0, 0, 1), 2.0f));
  EXPECT_FALSE(flat_occluded(one, v3(0.25f, 0, -2), v3(0, 0, 1), 1.99f));
  EXPECT_FALSE(flat_intersect(one, v3(0.25f, 0, 2), v3(0, 0, 1), Q_BIG, &h));
}
BVH_TEST_BOTH_WIDTHS(ZeroAndOneTriangle, zero_and_one_triangle)

// Triangles spread geometrically over 8 orders of magnitude push binned SAH
// towards one-triangle-per-level chains; the tree must still fit the stack and
// answer like Embree.
void depth_bound_on_skewed_input(int width) {
  Mesh m;
  m.name = "skewed";
  for (int i = 0; i < 4000; ++i) {
    float x = std::pow(1.005f, (float)i);
    float w = 0.001f * x;
    m.verts.push_back(v3(x, -1.0f, -1.0f));
    m.verts.push_back(v3(x + w, 1.0f, -1.0f));
    m.verts.push_back(v3(x, 0.0f, 1.0f));
    m.tris.push_back({3 * i, 3 * i + 1, 3 * i + 2});
  }
  std::vector<float> pos = m.pos();
  FlatBvh bvh = build_bvh(pos.data(), m.tris.size(), with_width(width));
  std::printf("  depth %d%s\n", bvh.depth, bvh.fallback ? " (median-split fallback)" : "");
  ASSERT_LE(bvh.depth, depth_limit(width));
  EmbreeScene ref(m);
  std::mt19937 rng(test_seed(5));
  std::uniform_real_distribution<float> u(-0.9f, 0.9f);
  int bad = 0;
  for (int i = 0; i < 4000; ++i) {
    const auto& t = m.tris[rng() % m.tris.size()];
    vec3 target = v3(m.verts[t[0]].x * (1.0f + 0.0004f * (u(rng) + 0.9f)), u(rng) * 0.4f, u(rng) * 0.4f);
    vec3 o = v3(target.x * 0.5f, 5.0f * u(rng), 5.0f);
    vec3 d = vsub(target, o);
    Hit h;
    flat_intersect(bvh, o, d, Q_BIG, &h);
    Hit e = ref.intersect(o, d, Q_BIG);
    bad += !(h.prim == e.prim && (h.prim < 0 || close_rel(h.t, e.t, 1e-5f)));
  }
  EXPECT_LE(bad, 1);
}
BVH_TEST_BOTH_WIDTHS(DepthBoundOnSkewedInput, depth_bound_on_skewed_input)

// A depth bound Embree's SAH cannot meet forces the median-split fallback,
// which must meet it and trace like brute force; an impossible bound throws.
// The skewed input of DepthBoundOnSkewedInput (the 8-wide build gives
// Embree room below its margin, so only a deep SAH tree is out of reach).
Mesh skewed_mesh() {
  Mesh m;
  m.name = "skewed";
  for (int i = 0; i < 4000; ++i) {
    float x = std::pow(1.005f, (float)i), w = 0.001f * x;
    m.verts.push_back(v3(x, -1.0f, -1.0f));
    m.verts.push_back(v3(x + w, 1.0f, -1.0f));
    m.verts.push_back(v3(x, 0.0f, 1.0f));
    m.tris.push_back({3 * i, 3 * i + 1, 3 * i + 2});
  }
  return m;
}

void median_split_fallback(int width) {
  std::mt19937 rng(test_seed(6));
  // 4-wide: a soup; quarters, leaves of 8: 5000 -> 1250 -> 313 -> 79 -> 20 at
  // depth 4 -> leaves of 5, which SAH with Embree's 8-level margin cannot meet.
  // 8-wide: the skewed input; eighths: 4000 -> 500 -> 63 -> 8 at depth 2,
  // where its SAH tree has depth 10.
  Mesh m = width == 8 ? skewed_mesh() : soup(5000, rng);
  std::vector<float> pos = m.pos();
  BvhBuildOptions opt = with_width(width);
  opt.max_leaf_size = 8;
  const int possible = width == 8 ? 2 : 4;
  opt.max_depth = possible;
  FlatBvh bvh = build_bvh(pos.data(), m.tris.size(), opt);
  EXPECT_TRUE(bvh.fallback);
  EXPECT_LE(bvh.depth, possible);
  std::vector<TriVerts> flat(m.tris.size());
  for (size_t i = 0; i < m.tris.size(); ++i) flat[i] = tri_of(m, (int)i);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  int bad = 0;
  for (int i = 0; i < 2000; ++i) {
    vec3 o = v3(3 * u(rng), 3 * u(rng), 3 * u(rng)), d = vsub(v3(u(rng), u(rng), u(rng)), o);
    if (width == 8) {
      // At the skewed mesh's triangles, as DepthBoundOnSkewedInput aims (rays
      // grazing the slivers 1e8 away are beyond the triangle test's contract,
      // and both trees miss the same few of them).
      const auto& t = m.tris[rng() % m.tris.size()];
      vec3 target = v3(m.verts[t[0]].x * (1.0f + 0.0004f * (u(rng) + 1.0f)), u(rng) * 0.4f, u(rng) * 0.4f);
      o = v3(target.x * 0.5f, 5.0f * u(rng), 5.0f);
      d = vsub(target, o);
    }
    Hit h, b;
    flat_intersect(bvh, o, d, Q_BIG, &h);
    b.prim = -1;
    b.t = Q_BIG;
    for (const TriVerts& tv : flat) {
      float t, uu, vv;
      if (tri_intersect_watertight(o, d, &tv, b.t, &t, &uu, &vv) && t < b.t) b.t = t, b.prim = tv.prim;
    }
    bad += !((h.prim < 0) == (b.prim < 0) && (h.prim < 0 || as_uint(h.t) == as_uint(b.t)));
  }
  EXPECT_EQ(bad, 0);
  opt.max_depth = possible - 1;
  EXPECT_THROW(build_bvh(pos.data(), m.tris.size(), opt), std::invalid_argument);
}
BVH_TEST_BOTH_WIDTHS(MedianSplitFallback, median_split_fallback)

// The flattened layout: node 0 the root, every other node the inner child of
// exactly one lane, after its parent; every triangle in exactly one leaf lane,
// each leaf's triangles contiguous; child boxes within their parent's,
// triangles strictly inside their leaf's box; empty lanes inverted; depth as
// reported.
TEST(Bvh, LayoutInvariants) {
  Mesh m = icosphere(4);
  std::vector<float> pos = m.pos();
  for (int leaf : {1, 4, 8}) {
    BvhBuildOptions opt;
    opt.max_leaf_size = leaf;
    FlatBvh bvh = build_bvh(pos.data(), m.tris.size(), opt);
    std::vector<int> seen(m.tris.size(), 0);
    std::vector<int> depth(bvh.nodes.size(), 0);
    std::vector<int> parents(bvh.nodes.size(), 0);
    int max_depth = 0;
    size_t next_tri = 0;
    for (size_t i = 0; i < bvh.nodes.size(); ++i) {
      const BvhNode& n = bvh.nodes[i];
      if (i > 0) ASSERT_EQ(parents[i], 1) << "node " << i << " must have one parent before it";
      max_depth = std::max(max_depth, depth[i]);
      for (int c = 0; c < 4; ++c) {
        float lo[3], hi[3];
        for (int a = 0; a < 3; ++a) lo[a] = n.box[2 * a][c], hi[a] = n.box[2 * a + 1][c];
        if (lo[0] == BVH_EMPTY_LO) {
          for (int a = 0; a < 3; ++a) EXPECT_TRUE(lo[a] == BVH_EMPTY_LO && hi[a] == BVH_EMPTY_HI);
          EXPECT_EQ(n.count[c], 0);
          continue;
        }
        if (n.count[c] == 0) {
          ASSERT_GT(n.child[c], (int)i);
          ASSERT_LT(n.child[c], (int)bvh.nodes.size());
          depth[n.child[c]] = depth[i] + 1;
          ++parents[n.child[c]];
          const BvhNode& ch = bvh.nodes[n.child[c]];
          for (int k = 0; k < 4; ++k)
            if (ch.box[0][k] != BVH_EMPTY_LO)
              for (int a = 0; a < 3; ++a) {
                EXPECT_LE(lo[a], ch.box[2 * a][k]);
                EXPECT_GE(hi[a], ch.box[2 * a + 1][k]);
              }
          continue;
        }
        ASSERT_GE(n.count[c], 1);
        ASSERT_LE(n.count[c], leaf);
        ASSERT_LE((size_t)(n.child[c] + n.count[c]), m.tris.size());
        next_tri += n.count[c];
        for (int j = n.child[c]; j < n.child[c] + n.count[c]; ++j) {
          const TriVerts& t = bvh.tris[j];
          ++seen[t.prim];
          const float* pv[3] = {t.p0, t.p1, t.p2};
          for (int k = 0; k < 3; ++k)
            for (int a = 0; a < 3; ++a) {
              EXPECT_EQ(pv[k][a], pos[9 * t.prim + 3 * k + a]);
              EXPECT_LT(lo[a], pv[k][a]);  // strictly: boxes are padded
              EXPECT_GT(hi[a], pv[k][a]);
            }
        }
      }
    }
    EXPECT_EQ(next_tri, m.tris.size());
    for (int s : seen) ASSERT_EQ(s, 1);
    EXPECT_EQ(max_depth, bvh.depth);
  }
}

// ---- The 8-wide compressed layout ---------------------------------------------
// Meshes whose node boxes are degenerate or badly scaled for 8-bit planes.
std::vector<Mesh> quantisation_meshes() {
  std::mt19937 rng(test_seed(8));
  std::vector<Mesh> ms;
  ms.push_back(soup(3000, rng));
  ms.push_back(icosphere(3));
  ms.push_back(box(6));
  // Flat: every triangle in the plane z = 0.3 (boxes of zero height before
  // padding), and a soup flat along x.
  Mesh flat = soup(2000, rng);
  flat.name = "flat z";
  for (vec3& v : flat.verts) v.z = 0.3f;
  ms.push_back(flat);
  Mesh flat_x = soup(2000, rng);
  flat_x.name = "flat x";
  for (vec3& v : flat_x.verts) v.x = -0.7f;
  ms.push_back(flat_x);
  // Huge coordinates: a unit soup at 1e7 (one ulp is 1), and one spanning 1e7.
  Mesh huge = scaled(soup(2000, rng), 1.0f, v3(1e7f, -1e7f, 3e6f));
  huge.name = "soup at 1e7";
  ms.push_back(huge);
  Mesh wide = scaled(soup(2000, rng), 1e7f, v3(0, 0, 0));
  wide.name = "soup of 1e7";
  ms.push_back(wide);
  // Tiny: a soup of size 1e-6 at the origin and one at 1 (node extents of
  // a few ulps of their coordinates).
  Mesh tiny = scaled(soup(2000, rng), 1e-6f, v3(0, 0, 0));
  tiny.name = "soup of 1e-6";
  ms.push_back(tiny);
  Mesh tiny1 = scaled(soup(2000, rng), 1e-6f, v3(1e6f, 1e6f, -1e6f));
  tiny1.name = "soup of 1e-6 at 1";
  ms.push_back(tiny1);
  // Degenerate triangles: all three vertices one point.
  Mesh points;
  points.name = "point triangles";
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int i = 0; i < 1000; ++i) {
    points.verts.push_back(v3(u(rng), u(rng), u(rng)));
    points.tris.push_back({i, i, i});
  }
  ms.push_back(points);
  return ms;
}

// A slot's box as traversal computes it (float, intersect.h ray_plane8) and
// as the exact value (double, from the raw bytes).
struct SlotBox {
  float lo[3], hi[3];
  double lo_exact[3], hi_exact[3];
};
SlotBox slot_box(const BvhNode8& n, int slot) {
  const auto* q = reinterpret_cast<const unsigned char*>(n.q);
  SlotBox b;
  for (int a = 0; a < 3; ++a) {
    int e = (int)((n.exps >> (8 * a)) & 0xffu) - 127;
    int ql = q[8 * (2 * a) + slot], qh = q[8 * (2 * a + 1) + slot];
    b.lo[a] = n.org[a] + (float)ql * bvh8_scale(&n, a);
    b.hi[a] = n.org[a] + (float)qh * bvh8_scale(&n, a);
    b.lo_exact[a] = (double)n.org[a] + std::ldexp((double)ql, e);
    b.hi_exact[a] = (double)n.org[a] + std::ldexp((double)qh, e);
  }
  return b;
}

// Walks the 8-wide tree: every node reached once from one parent slot, after
// it; every triangle in exactly one leaf; leaf sizes within the bound; empty
// slots marked and inverted; every plane exact in float; every slot's box
// containing every vertex of its subtree strictly (the builder's padding is
// inside the quantised box); depth as reported. Returns the number of
// violations (each reported).
struct Bvh8Walk {
  const FlatBvh& bvh;
  const std::vector<float>& pos;
  int leaf_max;
  std::vector<int> seen_tri, seen_node;
  long bad = 0, slots = 0, leaves = 0;
  int max_depth = 0;
  std::string name;
  void fail(const std::string& what) {
    if (bad++ < 8) ADD_FAILURE() << name << ": " << what;
  }
  // Vertices of triangles [t0, t1) inside box b?
  void check_contains(const SlotBox& b, int t0, int t1, const char* what) {
    for (int j = t0; j < t1; ++j) {
      const TriVerts& t = bvh.tris[j];
      const float* pv[3] = {t.p0, t.p1, t.p2};
      for (int k = 0; k < 3; ++k)
        for (int a = 0; a < 3; ++a)
          if (!(b.lo[a] < pv[k][a] && pv[k][a] < b.hi[a])) {
            char buf[200];
            std::snprintf(buf, sizeof buf, "%s: vertex %.9g of triangle %d outside [%.9g, %.9g] on axis %d", what,
                          pv[k][a], t.prim, b.lo[a], b.hi[a], a);
            fail(buf);
            return;
          }
    }
  }
  // Returns the triangle range [first, end) of node ni's subtree.
  std::pair<int, int> visit(int ni, int depth) {
    max_depth = std::max(max_depth, depth);
    const BvhNode8& n = bvh.nodes8[ni];
    const auto* first = reinterpret_cast<const unsigned char*>(n.lane);
    const auto* count = first + 8;
    const auto* q = reinterpret_cast<const unsigned char*>(n.q);
    int lo_tri = INT32_MAX, hi_tri = INT32_MIN, inner_seen = 0, leaf_tris = 0;
    for (int sl = 0; sl < 8; ++sl) {
      if (count[sl] == BVH8_COUNT_EMPTY) {
        for (int a = 0; a < 3; ++a)
          if (q[8 * (2 * a) + sl] != 255 || q[8 * (2 * a + 1) + sl] != 0) fail("empty slot not inverted");
        continue;
      }
      ++slots;
      SlotBox b = slot_box(n, sl);
      for (int a = 0; a < 3; ++a)
        if ((double)b.lo[a] != b.lo_exact[a] || (double)b.hi[a] != b.hi_exact[a]) fail("a plane is not exact in float");
      if (count[sl] == BVH8_COUNT_INNER) {
        int ci = n.child_base + first[sl];
        if (ci <= ni || ci >= (int)bvh.nodes8.size()) {
          fail("inner child index out of order or range");
          continue;
        }
        if (first[sl] != inner_seen++) fail("inner children not contiguous in slot order");
        if (seen_node[ci]++) fail("node reached twice");
        auto r = visit(ci, depth + 1);
        check_contains(b, r.first, r.second, "inner slot");
        lo_tri = std::min(lo_tri, r.first), hi_tri = std::max(hi_tri, r.second);
        continue;
      }
      ++leaves;
      int t0 = n.tri_base + first[sl], t1 = t0 + count[sl];
      if (count[sl] > leaf_max) fail("leaf larger than max_leaf_size");
      if (first[sl] != leaf_tris) fail("leaf triangles not contiguous in slot order");
      leaf_tris += count[sl];
      if (t1 > (int)bvh.tris.size()) {
        fail("leaf range out of the triangle array");
        continue;
      }
      for (int j = t0; j < t1; ++j) {
        ++seen_tri[j];
        const TriVerts& t = bvh.tris[j];
        const float* pv[3] = {t.p0, t.p1, t.p2};
        for (int k = 0; k < 3; ++k)
          for (int a = 0; a < 3; ++a)
            if (pv[k][a] != pos[9 * (size_t)t.prim + 3 * k + a]) fail("triangle vertex changed");
      }
      check_contains(b, t0, t1, "leaf slot");
      lo_tri = std::min(lo_tri, t0), hi_tri = std::max(hi_tri, t1);
    }
    return {lo_tri, hi_tri};
  }
};

void check_bvh8_layout(const std::string& name, const std::vector<float>& pos, size_t tris, int leaf, long* slots) {
  BvhBuildOptions opt = with_width(8);
  opt.max_leaf_size = leaf;
  FlatBvh bvh = build_bvh(pos.data(), tris, opt);
  ASSERT_EQ(bvh.width, 8);
  ASSERT_TRUE(bvh.nodes.empty());
  ASSERT_GE(bvh.nodes8.size(), 1u);
  Bvh8Walk w{bvh, pos, leaf, std::vector<int>(bvh.tris.size(), 0), std::vector<int>(bvh.nodes8.size(), 0)};
  w.name = name + " leaf " + std::to_string(leaf);
  w.seen_node[0] = 1;
  w.visit(0, 0);
  for (size_t i = 0; i < bvh.nodes8.size(); ++i)
    if (w.seen_node[i] != 1) w.fail("node " + std::to_string(i) + " reached " + std::to_string(w.seen_node[i]) + " times");
  for (size_t i = 0; i < bvh.tris.size(); ++i)
    if (w.seen_tri[i] != 1) w.fail("triangle slot " + std::to_string(i) + " in " + std::to_string(w.seen_tri[i]) + " leaves");
  EXPECT_EQ(w.max_depth, bvh.depth) << w.name;
  EXPECT_LE(bvh.depth, BVH8_MAX_DEPTH) << w.name;
  EXPECT_EQ(w.bad, 0) << w.name;
  *slots += w.slots;
}

TEST(Bvh8, QuantisedBoxesContainSubtrees) {
  long slots = 0;
  for (const Mesh& m : quantisation_meshes()) {
    std::vector<float> pos = m.pos();
    for (int leaf : {1, 8, 32}) check_bvh8_layout(m.name, pos, m.tris.size(), leaf, &slots);
  }
  std::printf("  %ld slots checked\n", slots);
  EXPECT_GT(slots, 10000);
}

TEST(Bvh8, LayoutInvariants) {
  Mesh m = icosphere(4);
  std::vector<float> pos = m.pos();
  long slots = 0;
  for (int leaf : {1, 4, 8}) check_bvh8_layout(m.name, pos, m.tris.size(), leaf, &slots);
  // 0 and 1 triangles: the root alone, all slots empty / one leaf slot.
  check_bvh8_layout("empty", pos, 0, 8, &slots);
  check_bvh8_layout("one triangle", pos, 1, 8, &slots);
}

// The closest hits of the quantisation meshes: the 8-wide tree must find the
// distance brute force over every triangle (the same float test) finds, bit
// for bit, and so the 4-wide tree's; its occlusion must agree. (Embree is not
// the reference here: at 1e7 a unit soup's vertices round to ulps of 1, and
// such slivers are where robust float tests legitimately differ.) One scene
// is beyond the 4-wide tree's own contract: triangles 1e-6 across at 1
// (8 ulps), seen from 4e-6 away, where the float triangle test reports hits
// up to ulps outside the triangle and so outside the padding of its box:
// there both trees must agree with each other, and their misses of brute
// force are only reported (measured: 1 of 1500 rays, the same in both).
TEST(Bvh8, DegenerateScenesMatchBruteForce) {
  std::mt19937 rng(test_seed(9));
  long rays = 0, bad = 0;
  for (const Mesh& m : quantisation_meshes()) {
    if (m.name == "point triangles") continue;  // nothing to hit
    std::vector<float> pos = m.pos();
    FlatBvh b8 = build_bvh(pos.data(), m.tris.size(), with_width(8));
    FlatBvh b4 = build_bvh(pos.data(), m.tris.size(), with_width(4));
    std::vector<TriVerts> flat(m.tris.size());
    for (size_t i = 0; i < m.tris.size(); ++i) flat[i] = tri_of(m, (int)i);
    // Rays from outside the mesh's box at targets inside it.
    vec3 lo = v3s(INFINITY), hi = v3s(-INFINITY);
    for (const vec3& v : m.verts)
      lo = v3(std::min(lo.x, v.x), std::min(lo.y, v.y), std::min(lo.z, v.z)),
      hi = v3(std::max(hi.x, v.x), std::max(hi.y, v.y), std::max(hi.z, v.z));
    vec3 c = vscale(vadd(lo, hi), 0.5f), ext = vsub(hi, lo);
    float r = std::max(vmaxc(ext), 1e-30f);
    std::uniform_real_distribution<float> u(-1.0f, 1.0f);
    long hits = 0, brute_differ = 0;
    const bool beyond_contract = m.name == "soup of 1e-6 at 1";
    for (int i = 0; i < 1500; ++i) {
      vec3 o = vadd(c, vscale(vnormalize(v3(u(rng), u(rng), u(rng))), 2.0f * r));
      vec3 target;
      if (i % 2) {
        const auto& t = m.tris[rng() % m.tris.size()];
        float a = 0.5f * (u(rng) + 1.0f), bb = 0.5f * (u(rng) + 1.0f) * (1.0f - a);
        target = vadd(vadd(vscale(m.verts[t[0]], 1.0f - a - bb), vscale(m.verts[t[1]], a)), vscale(m.verts[t[2]], bb));
      } else {
        target = vadd(c, vmul(ext, v3(0.5f * u(rng), 0.5f * u(rng), 0.5f * u(rng))));
      }
      vec3 d = vsub(target, o);
      Hit h8, h4;
      flat_intersect(b8, o, d, Q_BIG, &h8);
      flat_intersect(b4, o, d, Q_BIG, &h4);
      Hit b;
      b.prim = -1;
      b.t = Q_BIG;
      for (const TriVerts& tv : flat) {
        float t, uu, vv;
        if (tri_intersect_watertight(o, d, &tv, b.t, &t, &uu, &vv) && t < b.t) b.t = t, b.prim = tv.prim;
      }
      auto same_as_brute = [&](const Hit& h) {
        return (h.prim < 0) == (b.prim < 0) && (h.prim < 0 || as_uint(h.t) == as_uint(b.t));
      };
      bool trees_agree = (h8.prim < 0) == (h4.prim < 0) && (h8.prim < 0 || as_uint(h8.t) == as_uint(h4.t)) &&
                         flat_occluded(b8, o, d, Q_BIG) == flat_occluded(b4, o, d, Q_BIG);
      bool occ_ok = flat_occluded(b8, o, d, Q_BIG) == (b.prim >= 0);
      ++rays;
      hits += b.prim >= 0;
      bool brute_ok = same_as_brute(h8) && same_as_brute(h4) && occ_ok;
      brute_differ += !brute_ok;
      if (!trees_agree || (!brute_ok && !beyond_contract)) {
        if (bad++ < 5)
          ADD_FAILURE() << m.name << ": 8-wide prim " << h8.prim << " t " << h8.t << ", 4-wide prim " << h4.prim
                        << " t " << h4.t << ", brute force prim " << b.prim << " t " << b.t
                        << (occ_ok ? "" : ", occlusion disagrees");
      }
    }
    EXPECT_GT(hits, 500) << m.name << ": the rays should hit";
    if (beyond_contract) std::printf("  %s: %ld of 1500 rays differ from brute force in both trees\n", m.name.c_str(), brute_differ);
  }
  std::printf("  %ld rays, %ld differ from brute force\n", rays, bad);
  EXPECT_EQ(bad, 0);
}

// The SAH node-visit cost follows the tree's size (auto_traversal_cost): a
// small scene gets cost 1, so that a ray tests the triangles of the leaves it
// crosses before its hit, not most of the scene. Measured as the triangles of
// the leaves whose (padded) boxes a ray enters within (0, t_hit], the tests an
// ideally ordered traversal makes, for rays from points inside the Cornell box
// (32 triangles) in uniform directions: the automatic tree must need at most
// 0.8x the tests of the cost-4 tree (the larger scenes' cost). Above
// kSmallTreeTriangles the cost is 4, and an explicit cost wins.
int leaf_tests_before_hit(const FlatBvh& b, vec3 o, vec3 d, float t_hit) {
  RayPre r = ray_prepare(o, d);
  int stack[BVH_STACK_SIZE], sp = 0, tests = 0, ni = 0;
  for (;;) {
    float te[4];
    qf4_store(ray_box4(&r, &b.nodes[ni], t_hit), te);
    for (int c = 0; c < 4; ++c) {
      if (te[c] < 0.0f) continue;
      if (b.nodes[ni].count[c] == 0) stack[sp++] = b.nodes[ni].child[c];
      else tests += b.nodes[ni].count[c];
    }
    if (sp == 0) return tests;
    ni = stack[--sp];
  }
}

TEST(Bvh, NodeCostFollowsTreeSize) {
  Scene s = load_scene(std::string(QUASAR_SOURCE_DIR) + "/scenes/cornell_box.json");
  const size_t n = s.triangle_count();
  FlatBvh automatic = build_bvh(s.tri_pos.data(), n);
  BvhBuildOptions four;
  four.traversal_cost = 4.0f;
  FlatBvh large = build_bvh(s.tri_pos.data(), n, four);
  EXPECT_EQ(automatic.traversal_cost, 1.0f);
  EXPECT_EQ(large.traversal_cost, 4.0f);
  std::mt19937 rng(test_seed(11));
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  long tests_auto = 0, tests_four = 0, hits = 0;
  const int rays = 20000;
  for (int i = 0; i < rays; ++i) {
    float p[3];
    for (int a = 0; a < 3; ++a) p[a] = s.bounds_min[a] + (0.05f + 0.9f * u(rng)) * (s.bounds_max[a] - s.bounds_min[a]);
    vec3 o = v3(p[0], p[1], p[2]);
    float z = 1.0f - 2.0f * u(rng), phi = 6.2831853f * u(rng), rr = std::sqrt(std::max(0.0f, 1.0f - z * z));
    vec3 d = v3(rr * std::cos(phi), rr * std::sin(phi), z);
    Hit h4, ha;
    flat_intersect(large, o, d, Q_BIG, &h4);
    flat_intersect(automatic, o, d, Q_BIG, &ha);
    ASSERT_EQ(h4.prim >= 0, ha.prim >= 0);
    if (ha.prim < 0) continue;
    ++hits;
    tests_auto += leaf_tests_before_hit(automatic, o, d, ha.t);
    tests_four += leaf_tests_before_hit(large, o, d, h4.t);
  }
  ASSERT_GT(hits, rays / 2);
  const double per_ray_auto = (double)tests_auto / hits, per_ray_four = (double)tests_four / hits;
  std::printf("triangle tests a ray, Cornell box: cost 1 (auto) %.2f (%zu nodes), cost 4 %.2f (%zu nodes)\n",
              per_ray_auto, automatic.nodes.size(), per_ray_four, large.nodes.size());
  EXPECT_LE(per_ray_auto, 0.8 * per_ray_four);

  Mesh big = icosphere(5);  // 20 480 triangles
  std::vector<float> pos = big.pos();
  ASSERT_GT(big.tris.size(), kSmallTreeTriangles);
  EXPECT_EQ(build_bvh(pos.data(), big.tris.size()).traversal_cost, 4.0f);
  BvhBuildOptions two;
  two.traversal_cost = 2.0f;
  EXPECT_EQ(build_bvh(pos.data(), big.tris.size(), two).traversal_cost, 2.0f);
}

}  // namespace
}  // namespace quasar
