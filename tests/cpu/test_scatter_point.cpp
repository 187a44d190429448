// A volume scattering event never lands past the surface its flight was
// heading for (kernels/shared/medium.h, medium_scatter_point). The distance
// to that surface carries the intersection's rounding error, a few ulps of
// the coordinates, so o + t d with t just below it can lie on the far side:
// outside the medium while the path still counts itself inside, which
// rendered stray scattering in vacuum below a dielectric slab
// (tests/render/test_ad_slab.cpp). Here: the bottom face of a slab 80 units
// wide, rays from inside toward it from far off the origin, each flight
// ending at the largest float below the hit distance (the worst case the
// free-flight sampler can return).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "kernels/shared/medium.h"

namespace quasar {

TEST(ScatterPoint, StaysOnTheIncomingSideOfTheSurface) {
  // The face y = 0, wound to face down (outward for a slab above it).
  TriVerts tri{};
  const float p0[3] = {-40, 0, -40}, p1[3] = {40, 0, -40}, p2[3] = {40, 0, 40};
  for (int a = 0; a < 3; ++a) {
    tri.p0[a] = p0[a];
    tri.p1[a] = p1[a];
    tri.p2[a] = p2[a];
  }
  RenderParams params{};
  params.ray_eps = 1.0f;
  SceneView s{};
  s.tris = &tri;
  s.p = &params;

  std::mt19937 gen(7);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  int rays = 0, naive_past = 0, past = 0;
  double max_shift = 0;
  for (int i = 0; i < 200000; ++i) {
    vec3 o = v3(39.0f * u(gen), 1e-3f + 2.0f * u(gen), -39.0f * u(gen));
    vec3 d = vnormalize(v3(2.0f * u(gen) - 1.0f, -0.05f - u(gen), 2.0f * u(gen) - 1.0f));
    float t, bu, bv;
    if (!tri_intersect_watertight(o, d, &tri, 1e30f, &t, &bu, &bv)) continue;
    ++rays;
    Hit h{t, bu, bv, 0};
    float t_flight = std::nextafter(t, 0.0f);
    if (vmadd(o, d, t_flight).y <= 0.0f) ++naive_past;
    vec3 x = medium_scatter_point(&s, o, d, t_flight, 1, &h);
    if (!(x.y > 0.0f)) ++past;
    max_shift = std::fmax(max_shift, vlen(vsub(x, vmadd(o, d, t_flight))));
    // A flight that ends well before the surface is left alone.
    vec3 mid = medium_scatter_point(&s, o, d, 0.5f * t, 1, &h), naive_mid = vmadd(o, d, 0.5f * t);
    ASSERT_TRUE(mid.x == naive_mid.x && mid.y == naive_mid.y && mid.z == naive_mid.z);
  }
  std::printf("%d rays: o + t d past the face for %d, the scatter point for %d; largest shift %.3g\n", rays,
              naive_past, past, max_shift);
  ASSERT_GT(rays, 150000);
  EXPECT_GT(naive_past, 0) << "the case the guard exists for no longer arises: the test cannot fail";
  EXPECT_EQ(past, 0);
  EXPECT_LT(max_shift, 1e-4);
}

}  // namespace quasar
