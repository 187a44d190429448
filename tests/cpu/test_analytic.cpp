// Exact spheres and disks (FEAT_ANALYTIC; kernels/shared/intersect.h
// "Analytic primitives", surface.h, lights.h) on the host build of the shared
// maths: ray/sphere and ray/disk hits against a double-precision reference
// computed from the same float inputs (random, grazing and surface-spawned
// rays, radii 1e-4 .. 1e6, centres at 0 and near 1e5), no self-intersection
// of spawned rays, no root at ~0 taken from an origin on the surface without
// an offset (only the roots' error bounds keep it out), the BVH's leaves
// dispatching on the record's kind, the sphere light's cone sampling (pdf, a
// chi-square of its directions, the irradiance inside and outside), disk
// lights, photon emission, and the loader's keys and errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "bvh/bvh_build.h"
#include "chi2.h"
#include "d3.h"
#include "device/device_scene.h"
#include "kernels/shared/intersect.h"
#include "kernels/shared/lights.h"
#include "kernels/shared/surface.h"
#include "scene/scene.h"

using namespace quasar;

namespace {

using namespace d3;

TriVerts sphere_rec(vec3 c, float r) {
  TriVerts t;
  std::memset(&t, 0, sizeof t);
  t.p0[0] = c.x, t.p0[1] = c.y, t.p0[2] = c.z;
  t.p1[0] = r;
  t.kind = PRIM_SPHERE;
  return t;
}
TriVerts disk_rec(vec3 c, vec3 n, float r) {
  TriVerts t;
  std::memset(&t, 0, sizeof t);
  t.p0[0] = c.x, t.p0[1] = c.y, t.p0[2] = c.z;
  t.p1[0] = n.x, t.p1[1] = n.y, t.p1[2] = n.z;
  t.p2[0] = r;
  t.kind = PRIM_DISK;
  return t;
}

// Roots of |o + t d - c|^2 = r^2 in double from the float inputs; false if the
// line misses. rel_gap: (r - l) / r, l the line's distance from the centre.
bool ref_roots(vec3 of, vec3 df, vec3 cf, float rf, double* t0, double* t1, double* rel_gap) {
  D3 oc = dd(of) - dd(cf), d = dd(df);
  double r = rf, a = dot(d, d);
  double l = len(cross(oc, d)) / std::sqrt(a);
  *rel_gap = (r - l) / r;
  if (l > r) return false;
  double b = dot(oc, d), c = dot(oc, oc) - r * r;
  double disc = std::sqrt(a * (r - l) * (r + l));
  double q = b < 0 ? disc - b : -(b + disc);
  double ta = q / a, tb = c / q;
  *t0 = std::min(ta, tb), *t1 = std::max(ta, tb);
  return true;
}

vec3 random_unit(std::mt19937& g) {
  std::normal_distribution<float> n;
  for (;;) {
    vec3 v = v3(n(g), n(g), n(g));
    if (vlen2(v) > 1e-6f) return vnormalize(v);
  }
}

struct SphereCase {
  vec3 c;
  float r;
};
std::vector<SphereCase> sphere_cases() {
  std::vector<SphereCase> cs;
  for (float r : {1e-4f, 1e-2f, 1.0f, 1e2f, 1e4f, 1e6f}) cs.push_back({v3(0, 0, 0), r});
  // Far from the origin: float resolves 2^-23 |c| there, so radii below 1 are
  // a few ulps of their own centre (the loader warns about such objects).
  for (float r : {1.0f, 1e2f, 1e4f, 1e6f}) cs.push_back({v3(1e5f, -7.3e4f, 3.1e4f), r});
  cs.push_back({v3(0.25f, 1.5f, -0.75f), 0.3f});
  return cs;
}

// A point on the sphere where a random ray from outside (2 .. 12 r away)
// hits it, with its normal and error bound; false if the ray missed.
bool random_hit_point(std::mt19937& g, std::uniform_real_distribution<float>& u01, const SphereCase& sc,
                      const TriVerts& rec, vec3* p, vec3* n, float* err) {
  vec3 o = vmadd(sc.c, random_unit(g), sc.r * (2.0f + 10.0f * u01(g)));
  vec3 d = vnormalize(vsub(vmadd(sc.c, random_unit(g), 0.9f * sc.r * u01(g)), o));
  float t;
  if (!sphere_intersect(o, d, &rec, Q_BIG, &t)) return false;
  *p = sphere_hit_point(&rec, o, d, t, n, err);
  return true;
}

// Unit directions at cos c from n, out of the sphere and mirrored into it
// (the same local direction wl, its z negated).
vec3 out_and_in(std::uniform_real_distribution<float>& u01, std::mt19937& g, vec3 n, float c, vec3* in, vec3* wl) {
  Frame f = frame_from(n);
  float s = std::sqrt(std::max(0.0f, 1.0f - c * c)), phi = 6.2831853f * u01(g);
  *wl = v3(s * std::cos(phi), s * std::sin(phi), c);
  *in = frame_to_world(f, v3(wl->x, wl->y, -wl->z));
  return frame_to_world(f, *wl);
}

}  // namespace

// Random rays from outside, aimed near the sphere (hits and misses, grazing
// ones included): the float roots lie within their own error bounds of the
// double roots, hit or miss agrees away from tangency, and the refined hit
// point lies on the sphere within its stated error.
TEST(AnalyticSphere, MatchesDoubleReference) {
  std::mt19937 g(chi2::seed(17));
  std::uniform_real_distribution<float> u01(0.0f, 1.0f);
  for (const SphereCase& sc : sphere_cases()) {
    TriVerts rec = sphere_rec(sc.c, sc.r);
    int hits = 0, compared = 0, grazing = 0;
    double worst_rel = 0.0, worst_over_bound = 0.0, worst_point = 0.0;
    for (int i = 0; i < 20000; ++i) {
      float dist = sc.r * (1.05f + 200.0f * u01(g) * u01(g));
      vec3 o = vmadd(sc.c, random_unit(g), dist);
      // Aim at a point within 1.2 r of the centre; every 8th ray at the rim.
      float aim_r = (i % 8 == 0) ? sc.r * (1.0f + (u01(g) - 0.5f) * 2e-3f) : 1.2f * sc.r * u01(g);
      vec3 target = vmadd(sc.c, random_unit(g), aim_r);
      vec3 d = vnormalize(vsub(target, o));
      if (i % 3 == 0) d = vscale(d, 0.5f + 3.0f * u01(g));  // unnormalised directions too
      double t0, t1, gap;
      bool ref_hit = ref_roots(o, d, sc.c, sc.r, &t0, &t1, &gap);
      float ft0, fe0, ft1, fe1;
      int side;
      int got = sphere_roots(o, d, sc.c, sc.r, &ft0, &fe0, &ft1, &fe1, &side);
      EXPECT_EQ(side, 1) << "origin outside by 5 % of r";
      if (std::fabs(gap) < 1e-4) {  // within rounding of tangent: either answer
        ++grazing;
        continue;
      }
      ASSERT_EQ(got, ref_hit ? 1 : 0) << "r " << sc.r << " ray " << i << " gap " << gap;
      if (!ref_hit) continue;
      ++compared;
      EXPECT_LE(std::fabs(ft0 - t0), fe0) << "near root outside its bound, r " << sc.r << " ray " << i;
      EXPECT_LE(std::fabs(ft1 - t1), fe1) << "far root outside its bound, r " << sc.r << " ray " << i;
      worst_over_bound = std::max(worst_over_bound, std::fabs(ft0 - t0) / fe0);
      double scale = len(dd(o) - dd(sc.c)) / std::sqrt(dot(dd(d), dd(d))) + sc.r;
      worst_rel = std::max(worst_rel, std::fabs(ft0 - t0) / scale);
      float th;
      if (t1 < 0) {  // the sphere is behind the origin
        EXPECT_FALSE(sphere_intersect(o, d, &rec, Q_BIG, &th));
        continue;
      }
      ASSERT_TRUE(sphere_intersect(o, d, &rec, Q_BIG, &th))
          << "r " << sc.r << " ray " << i << ": roots " << ft0 << " +- " << fe0 << ", " << ft1 << " +- " << fe1;
      EXPECT_EQ(th, ft0);
      ++hits;
      vec3 n;
      float err;
      vec3 p = sphere_hit_point(&rec, o, d, th, &n, &err);
      double off = std::fabs(len(dd(p) - dd(sc.c)) - sc.r);
      EXPECT_LE(off, err) << "hit point off the sphere beyond its bound, r " << sc.r;
      worst_point = std::max(worst_point, off / sc.r);
      EXPECT_NEAR(vlen(n), 1.0f, 1e-6f);
    }
    std::printf("  sphere r %g at |c| %g: %d hits, %d compared, %d grazing skipped; worst |dt| %.3g of |oc| + r, "
                "%.3g of its bound; worst point offset %.3g r\n",
                sc.r, vlen(sc.c), hits, compared, grazing, worst_rel, worst_over_bound, worst_point);
    EXPECT_LT(worst_rel, 2e-6) << "r " << sc.r;
    EXPECT_GT(hits, 5000);
  }
}

// Rays spawned from hit points (the renderer's spawn: the hit point's error
// bound, offset_ray_origin_analytic) never find their own sphere at ~0: outward rays
// (reflection) miss it, inward rays (refraction) reach the far side at the
// double-precision chord length within its error bound; directions down to
// 1e-3 of grazing.
TEST(AnalyticSphere, SpawnedRaysDoNotSelfIntersect) {
  std::mt19937 g(chi2::seed(29));
  std::uniform_real_distribution<float> u01(0.0f, 1.0f);
  for (const SphereCase& sc : sphere_cases()) {
    TriVerts rec = sphere_rec(sc.c, sc.r);
    int self = 0, lost = 0, tried = 0;
    double worst_chord = 0.0;
    for (int i = 0; i < 20000; ++i) {
      vec3 p, n, wl, in;
      float err;
      if (!random_hit_point(g, u01, sc, rec, &p, &n, &err)) continue;
      // cos from the normal: uniform, and every 4th ray within 1e-3 .. 1e-2 of grazing.
      float c = (i % 4 == 0) ? 1e-3f + 9e-3f * u01(g) : u01(g);
      vec3 out = out_and_in(u01, g, n, c, &in, &wl);
      for (int side = 0; side < 2; ++side) {
        vec3 w = side ? in : out;
        vec3 so = offset_ray_origin_analytic(p, err, n, w);
        ++tried;
        float th;
        int hit = sphere_intersect(so, w, &rec, Q_BIG, &th);
        double t0, t1, gap;
        bool ref = ref_roots(so, w, sc.c, sc.r, &t0, &t1, &gap);
        if (side == 0) {
          // The origin is outside (the offset is conservative) and moves away.
          EXPECT_GT(len(dd(so) - dd(sc.c)), double(sc.r)) << "spawned outward origin inside, r " << sc.r;
          if (hit) ++self;
          continue;
        }
        EXPECT_LT(len(dd(so) - dd(sc.c)), double(sc.r)) << "spawned inward origin outside, r " << sc.r;
        if (!hit || !ref) {
          ++lost;
          continue;
        }
        if (th < 1e-3 * t1) ++self;
        // The far root within its error bound (which grows as 1 / cos near grazing: conditioning).
        float ft0, fe0, ft1, fe1;
        int side2;
        ASSERT_TRUE(sphere_roots(so, w, sc.c, sc.r, &ft0, &fe0, &ft1, &fe1, &side2));
        EXPECT_EQ(side2, -1) << "spawned inward origin not certainly inside, r " << sc.r;
        EXPECT_LE(std::fabs(th - t1), fe1) << "r " << sc.r;
        worst_chord = std::max(worst_chord, std::fabs(th - t1) * wl.z / double(sc.r));
      }
    }
    std::printf("  spawned from r %g at |c| %g: %d rays, %d self-hits, %d inward rays lost (grazing), worst far-root "
                "error %.3g r / cos\n",
                sc.r, vlen(sc.c), tried, self, lost, worst_chord);
    EXPECT_EQ(self, 0) << "r " << sc.r;
    EXPECT_EQ(lost, 0) << "r " << sc.r;
    EXPECT_LT(worst_chord, 1e-6) << "r " << sc.r;
  }
}

// Rays that start on the sphere within rounding, with no spawn offset (a ray
// leaving another surface that touches the sphere, or a hit point reused as
// an origin): one root lies at ~0 and its computed value has either sign, so
// only the error-bound test (t > e, sphere_intersect) keeps it out. Outward
// rays must miss; inward rays must reach the far side at the double
// chord, never the root at ~0. Large and far spheres have the largest
// absolute rounding of t (ulps of |oc| and of |c|).
TEST(AnalyticSphere, RootAtZeroOfAnUnoffsetOriginIsNotTaken) {
  std::mt19937 g(chi2::seed(37));
  std::uniform_real_distribution<float> u01(0.0f, 1.0f);
  int total = 0;
  for (const SphereCase& sc : sphere_cases()) {
    TriVerts rec = sphere_rec(sc.c, sc.r);
    int self = 0, lost = 0, tried = 0;
    for (int i = 0; i < 20000; ++i) {
      vec3 p, n, wl, in;
      float err;
      if (!random_hit_point(g, u01, sc, rec, &p, &n, &err)) continue;
      float c = 0.01f + 0.99f * u01(g); /* away from grazing: the far root is then well conditioned */
      vec3 out = out_and_in(u01, g, n, c, &in, &wl);
      // Only origins on the surface within the rounding of cc (side 0): one
      // off it by more (the float grid near a far centre) is really outside
      // or inside, and a root at a small distance is then a true hit.
      float ft0, fe0, ft1, fe1;
      int side;
      if (!sphere_roots(p, in, sc.c, sc.r, &ft0, &fe0, &ft1, &fe1, &side) || side != 0) continue;
      ++tried;
      float th;
      if (sphere_intersect(p, out, &rec, Q_BIG, &th)) ++self;
      if (!sphere_intersect(p, in, &rec, Q_BIG, &th)) {
        ++lost;
        continue;
      }
      double t0, t1, gap;
      if (!ref_roots(p, in, sc.c, sc.r, &t0, &t1, &gap)) {
        ++lost;
        continue;
      }
      if (th < 0.5 * t1) ++self;  // the far root is 2 r cos away, ~0 is not it
    }
    std::printf("  unoffset origins on r %g at |c| %g: %d ray pairs, %d roots at ~0 taken, %d inward rays lost\n",
                sc.r, vlen(sc.c), tried, self, lost);
    total += tried;
    EXPECT_EQ(self, 0) << "r " << sc.r;
    EXPECT_EQ(lost, 0) << "r " << sc.r;
  }
  EXPECT_GT(total, 50000) << "too few origins within rounding of the surface to test";
}

// Disks: the plane distance and the radius test against double, hit points on
// the plane within their bound, spawned rays miss their own disk.
TEST(AnalyticDisk, MatchesDoubleReferenceAndSpawnsCleanly) {
  std::mt19937 g(chi2::seed(31));
  std::uniform_real_distribution<float> u01(0.0f, 1.0f);
  for (float r : {1e-4f, 1.0f, 1e4f, 1e6f})
    for (vec3 c : {v3(0, 0, 0), v3(1e5f, -7.3e4f, 3.1e4f)}) {
      if (r < 1.0f && vlen(c) > 0.0f) continue;
      vec3 nrm = random_unit(g);
      TriVerts rec = disk_rec(c, nrm, r);
      int hits = 0, self = 0;
      for (int i = 0; i < 20000; ++i) {
        vec3 o = vmadd(c, random_unit(g), r * (0.5f + 20.0f * u01(g)));
        vec3 d = vnormalize(vsub(vmadd(c, random_unit(g), 1.3f * r * u01(g)), o));
        D3 oc = dd(o) - dd(c), n = dd(nrm), dv = dd(d);
        double dn = dot(dv, n);
        double tr = -dot(oc, n) / dn;
        D3 pr = oc + dv * tr;
        double rho = len(pr - n * dot(pr, n));
        bool ref = tr > 0 && rho <= r;
        if (std::fabs(rho - r) < 1e-4 * r || std::fabs(dn) < 1e-3) continue;
        float t;
        int hit = disk_intersect(o, d, &rec, Q_BIG, &t);
        ASSERT_EQ(hit, ref ? 1 : 0) << "disk r " << r << " ray " << i;
        if (!hit) continue;
        ++hits;
        EXPECT_NEAR(t, tr, 2e-6 * (len(oc) + r) / std::fabs(dn));
        float err;
        vec3 p = disk_hit_point(&rec, o, d, t, &err);
        EXPECT_LE(std::fabs(dot(dd(p) - dd(c), n)), err + 1e-30);
        for (float sgn : {1.0f, -1.0f}) {
          vec3 w = vnormalize(vadd(vscale(nrm, sgn * (0.001f + u01(g))), vscale(random_unit(g), 0.5f)));
          if (vdot(w, nrm) * sgn <= 0.0f) continue;
          vec3 so = offset_ray_origin_analytic(p, err, nrm, w);
          float th;
          if (disk_intersect(so, w, &rec, Q_BIG, &th)) ++self;
        }
      }
      std::printf("  disk r %g at |c| %g: %d hits, %d self-hits\n", r, vlen(c), hits, self);
      EXPECT_GT(hits, 2000);
      EXPECT_EQ(self, 0);
    }
}

namespace {

// A scene of exact spheres and disks and a few triangles, loaded, its BVH
// built and its records written as DeviceScene does.
struct MixedScene {
  Scene scene;
  FlatBvh bvh;
  std::vector<TriShade> shade;
  MixedScene() {
    std::string objs;
    std::mt19937 g(5);
    std::uniform_real_distribution<float> u(-4.0f, 4.0f), ur(0.05f, 0.6f);
    for (int i = 0; i < 60; ++i) {
      char buf[256];
      if (i % 3 == 2)
        std::snprintf(buf, sizeof buf,
                      R"({"shape": "disk", "center": [%g, %g, %g], "normal": [%g, %g, %g], "radius": %g, "material": "m"},)",
                      u(g), u(g), u(g), u(g), u(g), u(g) + 9.0f, ur(g));
      else
        std::snprintf(buf, sizeof buf,
                      R"({"shape": "sphere", "exact": true, "center": [%g, %g, %g], "radius": %g, "material": "m"},)",
                      u(g), u(g), u(g), ur(g));
      objs += buf;
    }
    const std::string text =
        R"({"camera": {"position": [0, 1, -12], "look_at": [0, 0, 0]}, "materials": {"m": {"diffuse": [0.5, 0.5, 0.5]}},
            "objects": [)" + objs +
        R"({"shape": "box", "min": [-5, -6, -5], "max": [5, -5, 5], "material": "m"},
            {"shape": "sphere", "center": [3, 3, 3], "radius": 0.5, "subdivisions": 2, "material": "m",
             "emission": {"radiance": [1, 1, 1]}}]})";
    scene = load_scene_from_string(text, "mixed.json", ".");
    bvh = build_bvh(scene.tri_pos.data(), scene.triangle_count());
    shade.resize(bvh.tris.size());
    for (size_t i = 0; i < bvh.tris.size(); ++i) {
      shade[i] = scene.shade[bvh.tris[i].prim];
      set_analytic_record(shade[i], &bvh.tris[i]);
    }
  }
};

}  // namespace

// The leaves test spheres, disks and triangles by the record's kind: closest
// hits and occlusion agree with a brute-force loop over the same records.
TEST(AnalyticBvh, LeavesDispatchOnKind) {
  MixedScene ms;
  EXPECT_TRUE(ms.scene.features & FEAT_ANALYTIC);
  int spheres = 0, disks = 0;
  for (const TriVerts& t : ms.bvh.tris) spheres += t.kind == PRIM_SPHERE, disks += t.kind == PRIM_DISK;
  EXPECT_EQ(spheres, 40);
  EXPECT_EQ(disks, 20);
  std::mt19937 g(chi2::seed(41));
  std::uniform_real_distribution<float> u(-6.0f, 6.0f);
  int kinds_hit[3] = {0, 0, 0};
  for (int i = 0; i < 4000; ++i) {
    vec3 o = v3(u(g), u(g), u(g)), d = random_unit(g);
    Hit h;
    int got = bvh_intersect(ms.bvh.nodes.data(), ms.bvh.tris.data(), o, d, Q_BIG, &h);
    RayPre r = ray_prepare(o, d);
    float best = Q_BIG;
    int best_i = -1;
    for (size_t k = 0; k < ms.bvh.tris.size(); ++k) {
      float t, uu, vv;
      if (prim_intersect(&r, o, d, &ms.bvh.tris[k], best, &t, &uu, &vv)) best = t, best_i = int(k);
    }
    ASSERT_EQ(got, best_i >= 0 ? 1 : 0) << "ray " << i;
    int occ = bvh_occluded(ms.bvh.nodes.data(), ms.bvh.tris.data(), o, d, Q_BIG);
    EXPECT_EQ(occ, got);
    if (!got) continue;
    EXPECT_EQ(h.t, best) << "ray " << i;
    EXPECT_EQ(h.prim, ms.bvh.tris[best_i].prim) << "ray " << i;  // prim: the scene index (not renumbered here)
    kinds_hit[ms.bvh.tris[best_i].kind] += 1;
  }
  std::printf("  closest hits: %d triangles, %d spheres, %d disks\n", kinds_hit[0], kinds_hit[1], kinds_hit[2]);
  EXPECT_GT(kinds_hit[PRIM_SPHERE], 100);
  EXPECT_GT(kinds_hit[PRIM_DISK], 20);
}

namespace {

Light sphere_light(vec3 c, float r, vec3 L, int flags = 0) {
  Light l;
  std::memset(&l, 0, sizeof l);
  l.kind = LIGHT_SPHERE;
  l.flags = flags;
  l.value[0] = L.x, l.value[1] = L.y, l.value[2] = L.z;
  l.pos[0] = c.x, l.pos[1] = c.y, l.pos[2] = c.z;
  l.radius = r;
  l.area = float(4.0 * M_PI * double(r) * r);
  l.select_pdf = 1.0f;
  return l;
}

struct OneLight {
  Light light;
  RenderParams params;
  SceneView view;
  explicit OneLight(const Light& l) : light(l) {
    std::memset(&params, 0, sizeof params);
    params.light_count = 1;
    params.scene_radius = 10.0f;
    std::memset(&view, 0, sizeof view);
    view.lights = &light;
    view.p = &params;
  }
};

}  // namespace

// Cone sampling from outside: every direction lies in the cone and reaches
// the sampled point on the sphere's near side, the pdf is 1 / (2 pi (1 - cos
// theta_max)) and equals light_pdf's for the same point, and the directions
// are uniform in the cone (chi-square on (1 - cos theta) / (1 - cos theta_max)
// and phi / 2 pi), near (d = 1.5 r) and far (d = 3000 r, theta_max 0.02 deg).
TEST(SphereLight, ConeSamplingPdfAndChiSquare) {
  for (double dist_r : {1.5, 3000.0}) {
    const float r = 0.37f;
    const vec3 c = v3(0.3f, 2.0f, -1.0f);
    OneLight one(sphere_light(c, r, v3(1, 1, 1)));
    const vec3 p = vsub(c, vscale(vnormalize(v3(0.2f, 1.0f, 0.3f)), float(dist_r * r)));
    const D3 axis = (dd(c) - dd(p)) * (1.0 / len(dd(c) - dd(p)));
    const double sin2max = double(r) * r / dot(dd(c) - dd(p), dd(c) - dd(p));
    const double om = sin2max / (1.0 + std::sqrt(1.0 - sin2max));
    Frame f = frame_from(v3(float(axis.x), float(axis.y), float(axis.z)));
    std::mt19937 g(chi2::seed(dist_r > 2 ? 61 : 67));
    std::uniform_real_distribution<float> u01(0.0f, 1.0f);
    chi2::Grid grid(10, 20, 0.0, 1.0, 0.0, 1.0);
    const int n = 200000;
    double worst_pdf = 0.0, worst_on = 0.0;
    for (int i = 0; i < n; ++i) {
      LightSample ls;
      int ok = light_sample(&one.view, p, u01(g) * 0.999f, u01(g), u01(g), &ls);
      ASSERT_TRUE(ok);
      ASSERT_TRUE(std::isfinite(ls.pdf) && std::isfinite(ls.li.x));
      D3 w = dd(ls.wi);
      double s2 = dot(cross(w, axis), cross(w, axis)) / dot(w, w);
      double cw = dot(w, axis) / len(w);
      double x = s2 / (1.0 + cw) / om;  // (1 - cos theta) / (1 - cos theta_max)
      double phi = std::atan2(dot(w, dd(f.b)), dot(w, dd(f.t)));
      if (phi < 0) phi += 2 * M_PI;
      // x from the float direction: good to ulps of wi relative to theta_max (1e-3 far away).
      grid.add(1, std::min(x, 1.0), phi / (2 * M_PI));
      ASSERT_LE(x, 1.0 + 1e-3) << "direction outside the cone";
      ASSERT_GT(cw, 0.0);
      worst_pdf = std::max(worst_pdf, std::fabs(ls.pdf * 2 * M_PI * om - 1.0));
      // The sampled point is on the sphere, facing p.
      D3 y = dd(p) + w * ls.dist;
      worst_on = std::max(worst_on, std::fabs(len(y - dd(c)) - r) / r);
      vec3 yf = vmadd(p, ls.wi, ls.dist);
      vec3 ny = vnormalize(vsub(yf, c));
      float lp = light_pdf(&one.view, 0, 0, p, yf, ny);
      ASSERT_NEAR(lp / ls.pdf, 1.0f, 1e-5f);
    }
    std::printf("  cone at d = %g r: worst |pdf 2 pi (1 - cos max) - 1| %.3g, worst point off the sphere %.3g r\n", dist_r,
                worst_pdf, worst_on);
    EXPECT_LT(worst_pdf, 1e-5);
    EXPECT_LT(worst_on, dist_r > 2 ? 2e-3 : 1e-5);
    chi2::Result res = grid.run([](double, double) { return 1.0; }, 4, dist_r > 2 ? "sphere cone far" : "sphere cone near");
    EXPECT_TRUE(res.error.empty()) << res.error;
    EXPECT_GT(res.p, chi2::sidak_level());
  }
}

// Irradiance by next-event estimation against closed forms: outside, a
// surface facing a sphere of radiance L gets pi L sin^2 theta_max; inside a
// two-sided sphere any surface gets pi L (and a one-sided one gives none).
TEST(SphereLight, IrradianceOutsideAndInside) {
  const float r = 0.5f;
  const vec3 c = v3(1.0f, -2.0f, 0.5f);
  std::mt19937 g(chi2::seed(71));
  std::uniform_real_distribution<float> u01(0.0f, 1.0f);
  struct Case {
    vec3 p, n;
    int flags;
    double expect;
    const char* name;
  };
  const vec3 out_p = vadd(c, v3(0.0f, 0.0f, -1.3f));
  const double s2 = double(r) * r / (1.3 * 1.3);
  const Case cases[] = {
      {out_p, v3(0, 0, 1), 0, M_PI * s2, "outside, facing"},
      {vadd(c, v3(0.1f, -0.2f, 0.05f)), vnormalize(v3(0.3f, 1.0f, -0.2f)), LIGHT_TWO_SIDED, M_PI, "inside, two-sided"},
      {vadd(c, v3(0.1f, -0.2f, 0.05f)), vnormalize(v3(0.3f, 1.0f, -0.2f)), 0, 0.0, "inside, one-sided"},
  };
  for (const Case& k : cases) {
    OneLight one(sphere_light(c, r, v3(1, 1, 1), k.flags));
    const int n = 200000;
    double sum = 0, sum2 = 0;
    for (int i = 0; i < n; ++i) {
      LightSample ls;
      double e = 0;
      if (light_sample(&one.view, k.p, u01(g) * 0.999f, u01(g), u01(g), &ls)) {
        e = ls.li.x * std::max(0.0f, vdot(ls.wi, k.n));
        EXPECT_TRUE(std::isfinite(e));
        if (ls.pdf > 0 && vdot(ls.wi, k.n) > 0) {
          vec3 y = vmadd(k.p, ls.wi, ls.dist);
          float lp = light_pdf(&one.view, 0, 0, k.p, y, vnormalize(vsub(y, c)));
          EXPECT_NEAR(lp / ls.pdf, 1.0f, 2e-3f) << k.name;
        }
      }
      sum += e, sum2 += e * e;
    }
    double mean = sum / n, sd = std::sqrt(std::max(0.0, sum2 / n - mean * mean) / n);
    std::printf("  %s: E = %.5f +- %.5f, expected %.5f\n", k.name, mean, sd, k.expect);
    if (k.expect == 0.0) EXPECT_EQ(mean, 0.0);
    else EXPECT_LT(std::fabs(mean - k.expect), 4.0 * sd + 1e-12) << k.name;
  }
}

// Photons leave a sphere light uniformly by area with a cosine distribution
// about the outward normal, total flux pi A L: the mean flux, the share of
// starts on one hemisphere, the mean cosine 2/3 (z-tests), every start on the
// sphere and leaving outward.
TEST(SphereLight, PhotonEmissionUniformAreaCosine) {
  const float r = 0.8f;
  const vec3 c = v3(-1.0f, 3.0f, 2.0f);
  OneLight one(sphere_light(c, r, v3(2.0f, 1.0f, 0.5f)));
  std::mt19937 g(chi2::seed(83));
  std::uniform_real_distribution<float> u01(0.0f, 1.0f);
  const int n = 200000;
  double flux = 0, up = 0, cs = 0, cs2 = 0;
  for (int i = 0; i < n; ++i) {
    PhotonStart ps;
    ASSERT_TRUE(light_emit_photon(&one.view, u01(g) * 0.999f, u01(g), u01(g), u01(g), u01(g), &ps));
    vec3 nrm = vnormalize(vsub(ps.o, c));
    ASSERT_NEAR(vlen(vsub(ps.o, c)), r, 1e-5f * r);
    ASSERT_GT(vdot(nrm, ps.n), 0.999f);
    float co = vdot(ps.d, nrm);
    ASSERT_GT(co, 0.0f);
    flux += ps.flux.x;
    up += nrm.y > 0.0f;
    cs += co, cs2 += co * co;
  }
  const double expect = M_PI * 4.0 * M_PI * r * r * 2.0;
  EXPECT_NEAR(flux / n / expect, 1.0, 1e-5);  // every photon carries the same flux
  EXPECT_LT(std::fabs(up / n - 0.5), 4.0 * std::sqrt(0.25 / n));
  double mc = cs / n, sd = std::sqrt((cs2 / n - mc * mc) / n);
  EXPECT_LT(std::fabs(mc - 2.0 / 3.0), 4.0 * sd) << "mean cosine " << mc;
}

// Disk lights by area: irradiance at a point on the axis facing the disk is
// pi L R^2 / (R^2 + h^2); the back side gives nothing (one-sided).
TEST(DiskLight, IrradianceOnAxis) {
  Light l;
  std::memset(&l, 0, sizeof l);
  l.kind = LIGHT_DISK;
  const float R = 0.6f, h = 0.9f;
  const vec3 c = v3(0.5f, 1.0f, -0.2f), n = vnormalize(v3(0.2f, -1.0f, 0.1f));
  l.value[0] = l.value[1] = l.value[2] = 1.0f;
  l.pos[0] = c.x, l.pos[1] = c.y, l.pos[2] = c.z;
  l.dir[0] = n.x, l.dir[1] = n.y, l.dir[2] = n.z;
  l.radius = R;
  l.area = float(M_PI * R * R);
  l.select_pdf = 1.0f;
  OneLight one(l);
  std::mt19937 g(chi2::seed(89));
  std::uniform_real_distribution<float> u01(0.0f, 1.0f);
  for (float side : {1.0f, -1.0f}) {
    vec3 p = vmadd(c, n, side * h);
    vec3 pn = vscale(n, -side);
    const int cnt = 200000;
    double sum = 0, sum2 = 0;
    for (int i = 0; i < cnt; ++i) {
      LightSample ls;
      double e = 0;
      if (light_sample(&one.view, p, u01(g) * 0.999f, u01(g), u01(g), &ls)) e = ls.li.x * std::max(0.0f, vdot(ls.wi, pn));
      sum += e, sum2 += e * e;
    }
    double mean = sum / cnt, sd = std::sqrt(std::max(0.0, sum2 / cnt - mean * mean) / cnt);
    double expect = side > 0 ? M_PI * R * R / (R * R + h * h) : 0.0;
    std::printf("  disk, %s: E = %.5f +- %.5f, expected %.5f\n", side > 0 ? "front" : "back", mean, sd, expect);
    if (expect == 0.0) EXPECT_EQ(mean, 0.0);
    else EXPECT_LT(std::fabs(mean - expect), 4.0 * sd);
  }
}

namespace {
std::string load_error(const std::string& object) {
  const std::string text =
      R"({"camera": {"position": [0, 1, -3], "look_at": [0, 1, 0]}, "materials": {"m": {"diffuse": [0.5, 0.5, 0.5]}},
          "objects": [)" + object + R"(], "lights": [{"type": "point", "position": [0, 2, 0], "intensity": [1, 1, 1]}]})";
  try {
    load_scene_from_string(text, "inline.json", ".");
  } catch (const SceneError& e) {
    return e.json_path() + ": " + e.message();
  }
  ADD_FAILURE() << "no error for " << object;
  return "";
}
}  // namespace

// The loader: one primitive per exact sphere or disk, their lights, the
// feature bit only where used, and errors naming the JSON place.
TEST(AnalyticScene, LoaderKeysAndErrors) {
  const std::string head =
      R"({"camera": {"position": [0, 1, -3], "look_at": [0, 1, 0]}, "materials": {"m": {"diffuse": [0.5, 0.5, 0.5]}},
          "objects": [)";
  Scene s = load_scene_from_string(
      head + R"({"shape": "sphere", "exact": true, "center": [0, 1, 0], "radius": 0.5, "material": "m",
                 "transform": {"scale": 2, "translate": [1, 0, 0]}, "emission": {"radiance": [3, 3, 3]}},
                {"shape": "disk", "center": [0, 0, 0], "normal": [0, 1, 0], "radius": 2, "material": "m"}]})",
      "inline.json", ".");
  ASSERT_EQ(s.triangle_count(), 2u);
  EXPECT_TRUE(s.features & FEAT_ANALYTIC);
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_EQ(s.lights[0].kind, LIGHT_SPHERE);
  EXPECT_FLOAT_EQ(s.lights[0].radius, 1.0f);
  EXPECT_FLOAT_EQ(s.lights[0].pos[0], 1.0f);
  EXPECT_FLOAT_EQ(s.lights[0].pos[1], 2.0f);
  EXPECT_NEAR(s.lights[0].power, M_PI * 4 * M_PI * 3.0, 1e-3);
  EXPECT_EQ(s.shade[0].flags, TRI_SPHERE);
  EXPECT_EQ(s.shade[1].flags, TRI_DISK);
  Scene tri = load_scene_from_string(
      head + R"({"shape": "sphere", "center": [0, 1, 0], "radius": 0.5, "material": "m",
                 "emission": {"radiance": [3, 3, 3]}}]})",
      "inline.json", ".");
  EXPECT_EQ(tri.features & FEAT_ANALYTIC, 0u) << "the icosphere is the default";
  EXPECT_EQ(tri.triangle_count(), 1280u);

  EXPECT_EQ(load_error(R"({"shape": "sphere", "exact": true, "radius": 1, "subdivisions": 2, "material": "m"})"),
            "/objects/0/subdivisions: an exact sphere has no subdivisions (\"exact\": true)");
  EXPECT_EQ(load_error(R"({"shape": "sphere", "exact": true, "radius": 1, "material": "m", "sensor": true})"),
            "/objects/0/sensor: an exact sphere cannot be a sensor (an illuminance map holds one value per "
            "triangle): set \"exact\": false");
  EXPECT_EQ(load_error(R"({"shape": "sphere", "exact": true, "radius": 1, "material": "m",
                           "transform": {"scale": [1, 2, 1]}})"),
            "/objects/0/transform: an exact sphere takes only rotations, a uniform scale and a translation");
  EXPECT_EQ(load_error(R"({"shape": "disk", "radius": 1, "normal": [0, 0, 0], "material": "m"})"),
            "/objects/0/normal: normal must not be zero");
  EXPECT_NE(load_error(R"({"shape": "disk", "radius": 1, "material": "m", "subdivisions": 1})")
                .find("unknown key \"subdivisions\""),
            std::string::npos);
}

namespace quasar {
namespace {

// Texture coordinates of a point of a unit sphere at the origin's icosphere
// of level 6 under `xf`: those of the mesh vertex nearest to world point w.
void nearest_vertex_uv(const Scene& s, vec3 w, float* u, float* v) {
  double best = 1e30;
  for (size_t t = 0; t < s.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k) {
      const float* p = &s.tri_pos[t * 9 + 3 * k];
      const double d = (p[0] - w.x) * (p[0] - w.x) + (p[1] - w.y) * (p[1] - w.y) + (p[2] - w.z) * (p[2] - w.z);
      if (d < best) best = d, *u = s.shade[t].uv[2 * k], *v = s.shade[t].uv[2 * k + 1];
    }
}

}  // namespace

// An exact sphere's texture coordinates follow its object's axes as the
// icosphere's do: under a rotation, and under a rotation with a mirroring
// scale, the exact sphere's (u, v) at a point equals the icosphere's at its
// nearest vertex (level 6: within 0.006 away from the poles and the seam).
// In world longitude / latitude (as before) the two cases read 0.47 and 0.58.
TEST(AnalyticSphere, TextureCoordinatesFollowTheTransform) {
  for (const char* xf : {R"({"rotate": [{"axis": [1, 2, 0.5], "deg": 70}, {"axis": [0, 0, 1], "deg": -35}],
                            "translate": [0.3, -0.2, 0.1]})",
                         R"({"scale": [-1.5, -1.5, -1.5], "rotate": [{"axis": [0, 1, 1], "deg": 120}]})"}) {
    auto scene = [&](bool exact) {
      return load_scene_from_string(
          std::string(R"({"camera": {"position": [0, 0, -5], "look_at": [0, 0, 0]},
                         "materials": {"m": {"diffuse": [0.5, 0.5, 0.5]}},
                         "objects": [{"shape": "sphere", "radius": 1, "material": "m", )") +
              (exact ? R"("exact": true, )" : R"("subdivisions": 6, )") + R"("transform": )" + xf +
              R"(}], "lights": [{"type": "point", "position": [0, 4, 0], "intensity": [1, 1, 1]}]})",
          "uv.json", ".");
    };
    const Scene ex = scene(true), ico = scene(false);
    ASSERT_EQ(ex.triangle_count(), 1u);
    ASSERT_EQ(ex.shade[0].flags, TRI_SPHERE);
    TriVerts tv;
    std::memset(&tv, 0, sizeof tv);
    set_analytic_record(ex.shade[0], &tv);
    RenderParams params;
    std::memset(&params, 0, sizeof params);
    params.scene_radius = 10.0f;
    SceneView view;
    std::memset(&view, 0, sizeof view);
    view.shade = &ex.shade[0];
    view.tris = &tv;
    view.p = &params;
    const vec3 c = v3ga(ex.shade[0].n0);
    const float r = ex.shade[0].uv[0];
    std::mt19937 g(chi2::seed(77));
    int compared = 0;
    double worst = 0;
    for (int i = 0; i < 400; ++i) {
      const vec3 n = random_unit(g);
      const vec3 o = vadd(c, vscale(n, 3.0f * r));
      Hit h;
      h.prim = 0;
      h.t = 2.0f * r;
      h.u = h.v = 0.0f;
      const SurfaceHit sh = surface_at(&view, o, vneg(n), h);
      float u = 0, v = 0;
      nearest_vertex_uv(ico, vadd(c, vscale(n, r)), &u, &v);
      if (v < 0.1f || v > 0.9f) continue;  // near a pole u is ill-defined
      double du = std::fabs(sh.tu - u);
      du = std::min(du, 1.0 - du);  // across the seam
      worst = std::max({worst, du, (double)std::fabs(sh.tv - v)});
      ++compared;
    }
    EXPECT_GT(compared, 300);
    EXPECT_LT(worst, 0.006) << xf;
    std::printf("  transform %.40s...: largest |delta uv| %.4f over %d points\n", xf, worst, compared);
  }
}

}  // namespace quasar
