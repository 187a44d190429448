// kernels/trace_test.cl against the host build of kernels/shared/intersect.h
// over the same host/bvh tree, the 4-wide one and the 8-wide compressed one. Without options the kernels run under
// FP_CONTRACT OFF (qcompat.h): closest hits (prim, and t, u, v bit for bit)
// and occlusion must be identical for every ray. Under -cl-fast-relaxed-math
// the compiler may reassociate and divide through an approximate reciprocal:
// generic rays must keep their triangle and occlusion, and the size of the t,
// u, v differences is reported. The third case holds exact spheres and disks
// (FEAT_ANALYTIC) among triangles in the same leaves. Seeds are fixed;
// QUASAR_TEST_SEED overrides.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <sstream>
#include <vector>

#include "bvh/bvh_build.h"
#include "check/check.h"
#include "kernels/shared/intersect.h"

namespace quasar {
namespace {

struct Case {
  const char* name;
  std::vector<float> pos;   // 9 floats per triangle
  std::vector<float> rays;  // 8 floats per ray: o, tmax, d, pad
  FlatBvh bvh[2];           // width 4, width 8
  // Exact spheres and disks (FEAT_ANALYTIC): the traversal record of each
  // primitive whose kind is not PRIM_TRIANGLE (pos then holds its box).
  std::vector<TriVerts> analytic;
};

void push_ray(std::vector<float>& r, vec3 o, vec3 d, float tmax) {
  r.insert(r.end(), {o.x, o.y, o.z, tmax, d.x, d.y, d.z, 0.0f});
}

// A random soup, and a closed UV sphere with rays at its vertices and from
// inside, plus axis-parallel rays: the code paths of intersect.h (zero
// direction components, ties at shared edges, grazing hits, misses).
std::vector<Case> make_cases(uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  auto sphere_dir = [&] {
    for (;;) {
      vec3 d = v3(u(rng), u(rng), u(rng));
      if (vlen2(d) > 1e-4f && vlen2(d) <= 1.0f) return vnormalize(d);
    }
  };
  std::vector<Case> cases(3);
  cases[0].name = "soup";
  for (int i = 0; i < 30000; ++i) {
    vec3 c = v3(u(rng), u(rng), u(rng));
    for (int k = 0; k < 3; ++k) {
      vec3 p = vadd(c, vscale(v3(u(rng), u(rng), u(rng)), 0.05f));
      cases[0].pos.insert(cases[0].pos.end(), {p.x, p.y, p.z});
    }
  }
  cases[1].name = "uv sphere";
  const int nu = 96, nv = 48;
  std::vector<vec3> verts;
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i < nu; ++i) {
      float th = M_PI_F * (float)j / nv, ph = 2.0f * M_PI_F * (float)i / nu;
      verts.push_back(v3(std::sin(th) * std::cos(ph) + 0.2f, std::sin(th) * std::sin(ph), std::cos(th)));
    }
  auto vid = [&](int i, int j) { return j * nu + (i % nu); };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const int q[4] = {vid(i, j), vid(i + 1, j), vid(i + 1, j + 1), vid(i, j + 1)};
      const int t[2][3] = {{q[0], q[1], q[2]}, {q[0], q[2], q[3]}};
      for (const auto& tri : t)
        for (int k = 0; k < 3; ++k) cases[1].pos.insert(cases[1].pos.end(), {verts[tri[k]].x, verts[tri[k]].y, verts[tri[k]].z});
    }
  // Exact spheres (radii 0.005 .. 0.3) and disks among a few triangles: the
  // analytic tests of the leaves (intersect.h, prim_intersect).
  cases[2].name = "spheres and disks";
  for (int i = 0; i < 1500; ++i) {
    TriVerts t;
    std::memset(&t, 0, sizeof t);
    vec3 c = v3(u(rng), u(rng), u(rng));
    float r = 0.005f + 0.3f * std::fabs(u(rng)) * std::fabs(u(rng));
    vec3 n = sphere_dir();
    t.kind = i % 3 == 2 ? PRIM_DISK : PRIM_SPHERE;
    for (int a = 0; a < 3; ++a) {
      t.p0[a] = vget(c, a);
      t.p1[a] = t.kind == PRIM_DISK ? vget(n, a) : (a == 0 ? r : 0.0f);
      t.p2[a] = t.kind == PRIM_DISK && a == 0 ? r : 0.0f;
    }
    cases[2].pos.insert(cases[2].pos.end(), {c.x, c.y, c.z, c.x - r, c.y - r, c.z - r, c.x + r, c.y + r, c.z + r});
    cases[2].analytic.push_back(t);
  }
  for (int i = 0; i < 3000; ++i) {
    vec3 c = v3(u(rng), u(rng), u(rng));
    for (int k = 0; k < 3; ++k) {
      vec3 p = vadd(c, vscale(v3(u(rng), u(rng), u(rng)), 0.05f));
      cases[2].pos.insert(cases[2].pos.end(), {p.x, p.y, p.z});
    }
    TriVerts t;
    std::memset(&t, 0, sizeof t);
    cases[2].analytic.push_back(t);
  }
  for (Case& c : cases) {
    for (int i = 0; i < 20000; ++i) {
      vec3 o = vscale(sphere_dir(), 3.0f);
      push_ray(c.rays, o, vsub(v3(0.9f * u(rng), 0.9f * u(rng), 0.9f * u(rng)), o), Q_BIG);
      vec3 o2 = v3(1.2f * u(rng), 1.2f * u(rng), 1.2f * u(rng));
      push_ray(c.rays, o2, sphere_dir(), (i % 4 == 0) ? 0.3f : Q_BIG);
      vec3 d = v3(0, 0, 0);
      float sg = (i & 1) ? 1.0f : -1.0f;
      if (i % 3 == 0) d.x = sg;
      if (i % 3 == 1) d.y = sg;
      if (i % 3 == 2) d.z = sg;
      push_ray(c.rays, v3(1.2f * u(rng), 1.2f * u(rng), 1.2f * u(rng)), d, Q_BIG);
      size_t tv = (size_t)(rng() % (c.pos.size() / 3));
      vec3 target = v3a(&c.pos[3 * tv]);
      push_ray(c.rays, o, vsub(target, o), Q_BIG);
    }
    for (int w = 0; w < 2; ++w) {
      BvhBuildOptions opt;
      opt.width = w ? 8 : 4;
      c.bvh[w] = build_bvh(c.pos.data(), c.pos.size() / 9, opt);
      if (c.analytic.empty()) continue;
      for (TriVerts& t : c.bvh[w].tris) {
        const TriVerts& a = c.analytic[(size_t)t.prim];
        if (a.kind == PRIM_TRIANGLE) continue;
        const int prim = t.prim;
        t = a;
        t.prim = prim;
      }
    }
  }
  return cases;
}

// The cases are built once per process (the BVH build is the costly part).
const std::vector<Case>& cases() {
  static const std::vector<Case> c = make_cases(check_seed(21));
  return c;
}

struct DeviceHits {
  std::vector<Hit> hits;
  std::vector<int> occluded;
};

DeviceHits run_device(ClContext& ctx, cl::Program& prog, const Case& c, const FlatBvh& bvh) {
  const int n = (int)(c.rays.size() / 8);
  const bool w8 = bvh.width == 8;
  cl::Buffer nodes = w8 ? ctx.buffer_from("BVH nodes", bvh.nodes8) : ctx.buffer_from("BVH nodes", bvh.nodes);
  cl::Buffer tris = ctx.buffer_from("BVH triangles", bvh.tris);
  cl::Buffer rays = ctx.buffer_from("rays", c.rays);
  cl::Buffer hits = ctx.buffer("hits", sizeof(Hit) * (size_t)n, nullptr, CL_MEM_WRITE_ONLY);
  cl::Buffer occ = ctx.buffer("occlusion", sizeof(int) * (size_t)n, nullptr, CL_MEM_WRITE_ONLY);
  cl::Kernel kc(prog, w8 ? "trace8_closest" : "trace_closest");
  kc.setArg(0, nodes), kc.setArg(1, tris), kc.setArg(2, rays), kc.setArg(3, n), kc.setArg(4, hits);
  cl::Kernel ko(prog, w8 ? "trace8_occluded" : "trace_occluded");
  ko.setArg(0, nodes), ko.setArg(1, tris), ko.setArg(2, rays), ko.setArg(3, n), ko.setArg(4, occ);
  ctx.queue().enqueueNDRangeKernel(kc, cl::NullRange, cl::NDRange((size_t)n));
  ctx.queue().enqueueNDRangeKernel(ko, cl::NullRange, cl::NDRange((size_t)n));
  DeviceHits r;
  r.hits.resize(n);
  r.occluded.resize(n);
  ctx.queue().enqueueReadBuffer(hits, CL_TRUE, 0, sizeof(Hit) * (size_t)n, r.hits.data());
  ctx.queue().enqueueReadBuffer(occ, CL_TRUE, 0, sizeof(int) * (size_t)n, r.occluded.data());
  return r;
}

// How far the device's hits are from the host's, per group of rays.
struct Diff {
  long rays = 0, hits = 0, prim = 0, bits = 0, occ = 0;
  double max_rel_t = 0.0, max_abs_uv = 0.0, max_rel_p = 0.0;
  std::string line(const char* what) const {
    char s[400];
    std::snprintf(s, sizeof s,
                  "    %-17s %6ld rays %6ld hits: %5ld prim differ, %6ld t/u/v not bit-identical (max |dt|/t %.2g,"
                  " |dt||d|/|p| %.2g, |du|,|dv| %.2g), %ld occlusion differ\n",
                  what, rays, hits, prim, bits, max_rel_t, max_rel_p, max_abs_uv, occ);
    return s;
  }
};

}  // namespace

CheckResult check_bvh(const DeviceInfo& dev, const CheckOptions&, bool fast_math) {
  const std::string options = fast_math ? "-cl-fast-relaxed-math" : "";
  const bool exact = !fast_math;
  ClContext ctx(dev);
  cl::Program prog = ctx.build("trace_test.cl", options);
  CheckResult r;
  r.passed = true;
  std::ostringstream first, log;
  first.precision(9);
  long total_rays = 0, total_differ = 0;
  int reported = 0;
  for (const Case& c : cases())
  for (const FlatBvh& bvh : c.bvh) {
    DeviceHits d = run_device(ctx, prog, c, bvh);
    const std::string name = std::string(c.name) + (bvh.width == 8 ? " (8-wide)" : " (4-wide)");
    const int n = (int)(c.rays.size() / 8);
    Diff diff[2];  // [0]: generic rays, [1]: rays aimed exactly at vertices (ties)
    for (int i = 0; i < n; ++i) {
      const float* ray = &c.rays[8 * (size_t)i];
      vec3 o = v3(ray[0], ray[1], ray[2]), dir = v3(ray[4], ray[5], ray[6]);
      Hit h;
      flat_intersect(bvh, o, dir, ray[3], &h);
      int occ = flat_occluded(bvh, o, dir, ray[3]);
      const Hit& g = d.hits[i];
      Diff& k = diff[i % 4 == 3];
      ++k.rays;
      k.hits += h.prim >= 0;
      k.occ += occ != d.occluded[i];
      bool same_bits = g.prim == h.prim && (h.prim < 0 || (as_uint(h.t) == as_uint(g.t) &&
                                                           as_uint(h.u) == as_uint(g.u) && as_uint(h.v) == as_uint(g.v)));
      if (g.prim != h.prim) {
        ++k.prim;
      } else if (!same_bits) {
        ++k.bits;
        double dt = std::fabs((double)g.t - h.t);
        vec3 p = vmadd(o, dir, h.t);
        double scale = std::max(vmaxc(v3(std::fabs(o.x), std::fabs(o.y), std::fabs(o.z))),
                                vmaxc(v3(std::fabs(p.x), std::fabs(p.y), std::fabs(p.z))));
        k.max_rel_t = std::max(k.max_rel_t, dt / h.t);
        k.max_rel_p = std::max(k.max_rel_p, dt * vlen(dir) / scale);
        k.max_abs_uv = std::max({k.max_abs_uv, std::fabs((double)g.u - h.u), std::fabs((double)g.v - h.v)});
      }
      if (exact && (!same_bits || occ != d.occluded[i]) && reported++ < 3)
        first << "; " << name << " ray " << i << ": host prim " << h.prim << " t " << h.t << " u " << h.u << " v "
              << h.v << " occ " << occ << ", device prim " << g.prim << " t " << g.t << " u " << g.u << " v " << g.v
              << " occ " << d.occluded[i];
    }
    log << "   " << name << "\n" << diff[0].line("generic rays") << diff[1].line("rays at vertices");
    for (const Diff& k : diff) {
      total_rays += k.rays;
      if (k.hits <= k.rays / 4) {
        r.passed = false;
        first << "; " << name << ": only " << k.hits << " of " << k.rays << " rays hit (the case tests too little)";
      }
    }
    if (exact) {
      for (const Diff& k : diff) total_differ += k.prim + k.bits + k.occ;
    } else {
      // Reassociation and rcp-based division (about 2e-7 relative on PoCL)
      // move t, u, v by rounding-level amounts, reported above. Generic rays
      // keep their triangle and their occlusion. Rays through a vertex are
      // ties, or graze the silhouette, which those amounts decide either way:
      // only reported.
      total_differ += diff[0].prim + diff[0].occ;
      if (diff[0].prim > diff[0].rays / 10000 || diff[0].occ > diff[0].rays / 10000) {
        r.passed = false;
        first << "; " << name << ": " << diff[0].prim << " generic rays changed triangle, " << diff[0].occ
              << " occlusion (at most " << diff[0].rays / 10000 << " allowed)";
      }
    }
  }
  if (exact && total_differ) r.passed = false;
  r.detail = std::to_string(total_rays) + " rays, " +
             (exact ? std::to_string(total_differ) + " not bit-identical (prim, t, u, v, occlusion)"
                    : std::to_string(total_differ) + " generic rays changed triangle or occlusion") +
             first.str();
  r.log = log.str();
  return r;
}

}  // namespace quasar
