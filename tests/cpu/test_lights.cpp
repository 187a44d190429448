// Spot and environment lights (kernels/shared/lights.h, host/scene/lights.cpp)
// on the host build of the shared maths: the spot falloff against Mitsuba 3's
// definition written out here independently, its photon emission against the
// falloff integrated by quadrature (per ring of angle and in total), its
// next-event estimate; the environment's next-event sampling and its photon
// emission against the power a constant environment sends through a small
// ball; and the loader's errors for bad values, each naming its JSON place.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "kernels/shared/lights.h"
#include "scene/lights.h"
#include "scene/scene.h"

using namespace quasar;

namespace {

// Mitsuba 3's spot falloff (src/emitters/spot.cpp), angles in radians:
// 1 within the beam, (cutoff - theta) / (cutoff - beam) up to the cutoff, 0 beyond.
double falloff_ref(double theta, double cutoff, double beam) {
  if (theta >= cutoff) return 0.0;
  if (theta <= beam) return 1.0;
  return (cutoff - theta) / (cutoff - beam);
}

// 2 pi int_a^b f(theta) sin(theta) dtheta by composite Simpson on n
// intervals per smooth piece (the beam and the ramp; the falloff has kinks at
// beam and cutoff, a jump at cutoff when beam == cutoff).
double ring_integral(double a, double b, double cutoff, double beam, int n = 4000) {
  auto simpson = [&](double lo, double hi, bool ramp) {
    if (!(hi > lo)) return 0.0;
    double h = (hi - lo) / n, s = 0;
    for (int i = 0; i <= n; ++i) {
      double t = lo + i * h, w = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
      s += w * (ramp ? (cutoff - t) / (cutoff - beam) : 1.0) * std::sin(t);
    }
    return s * h / 3.0;
  };
  return 2.0 * M_PI * (simpson(a, std::min(b, beam), false) + simpson(std::max(a, beam), std::min(b, cutoff), true));
}

// Fixed seeds, QUASAR_TEST_SEED overrides them (to reproduce a failure or look at another draw).
uint32_t seed_or(uint32_t fallback) {
  const char* s = std::getenv("QUASAR_TEST_SEED");
  return s ? (uint32_t)std::strtoul(s, nullptr, 10) : fallback;
}

struct OneLight {
  Light light;
  RenderParams params;
  SceneView view;
  explicit OneLight(const Light& l, float radius = 1.0f) : light(l) {
    std::memset(&params, 0, sizeof params);
    params.light_count = 1;
    params.scene_radius = radius;
    light.select_pdf = 1.0f;
    std::memset(&view, 0, sizeof view);
    view.lights = &light;
    view.p = &params;
  }
};

Light spot(double cutoff_deg, double beam_deg, vec3 dir, vec3 intensity = v3(2.0f, 1.0f, 0.5f)) {
  Light l;
  std::string problem = make_spot_light(v3(0.5f, -1.0f, 2.0f), dir, intensity, cutoff_deg, beam_deg, &l);
  EXPECT_EQ(problem, "");
  return l;
}

std::string load_error(const std::string& lights) {
  const std::string text =
      R"({"camera": {"position": [0, 1, -3], "look_at": [0, 1, 0]}, "materials": {"m": {"diffuse": [0.5, 0.5, 0.5]}},
          "objects": [{"shape": "quad", "center": [0, 0, 0], "u": [1, 0, 0], "v": [0, 0, 1], "material": "m"}],
          "lights": )" + lights + "}";
  try {
    load_scene_from_string(text, "inline.json", ".");
  } catch (const SceneError& e) {
    return e.json_path() + ": " + e.message();
  }
  ADD_FAILURE() << "no error for " << lights;
  return "";
}

}  // namespace

// The closed form of the host (light power, selection) against quadrature.
TEST(SpotLight, FalloffIntegralClosedForm) {
  for (double c : {1.0, 20.0, 45.0, 90.0})
    for (double bf : {0.0, 0.5, 0.75, 0.999999, 1.0}) {
      double cr = c * M_PI / 180, br = bf * cr;
      double q = ring_integral(0, cr, cr, br, 20000);
      EXPECT_NEAR(spot_falloff_integral(cr, br) / q, 1.0, 1e-7) << "cutoff " << c << " beam " << bf * c;
    }
}

// The kernel's falloff at angles across the beam, the ramp and the cutoff,
// for an axis not aligned with any coordinate.
TEST(SpotLight, FalloffMatchesMitsuba) {
  const vec3 axis = vnormalize(v3(0.3f, -0.8f, 0.5f));
  Light l = spot(30.0, 12.0, axis);
  Frame f = frame_from(axis);
  const double c = 30 * M_PI / 180, b = 12 * M_PI / 180;
  double worst = 0;
  for (int i = 0; i <= 400; ++i) {
    double th = i * (0.7 / 400.0);
    for (double phi : {0.0, 1.3, 4.0}) {
      vec3 wl = v3(float(std::sin(th) * std::cos(phi)), float(std::sin(th) * std::sin(phi)), float(std::cos(th)));
      double got = spot_falloff(&l, vnormalize(frame_to_world(f, wl)));
      worst = std::max(worst, std::fabs(got - falloff_ref(th, c, b)));
    }
  }
  EXPECT_LT(worst, 2e-5) << "largest difference from Mitsuba's falloff";
  // beam == cutoff: a hard edge, no NaN from the infinite ramp slope.
  Light hard = spot(10.0, 10.0, axis);
  EXPECT_EQ(spot_falloff(&hard, axis), 1.0f);
  Frame g = frame_from(axis);
  vec3 inside = frame_to_world(g, v3(std::sin(0.17f), 0, std::cos(0.17f)));
  vec3 outside = frame_to_world(g, v3(std::sin(0.18f), 0, std::cos(0.18f)));
  EXPECT_EQ(spot_falloff(&hard, vnormalize(inside)), 1.0f);
  EXPECT_EQ(spot_falloff(&hard, vnormalize(outside)), 0.0f);
}

// Next-event estimation of a spot: li = I f(theta) / d^2 toward the light.
TEST(SpotLight, NextEventEstimate) {
  const vec3 axis = vnormalize(v3(0.0f, -1.0f, 0.2f));
  OneLight one(spot(25.0, 10.0, axis));
  const Light& l = one.light;
  const double c = 25 * M_PI / 180, b = 10 * M_PI / 180;
  Frame f = frame_from(axis);
  for (double th : {0.0, 0.1, 0.2, 0.3, 0.4, 0.43, 0.5}) {
    double d = 1.7;
    vec3 w = frame_to_world(f, v3(float(std::sin(th)), 0.0f, float(std::cos(th))));
    vec3 p = vadd(v3a(l.pos), vscale(w, float(d)));
    LightSample ls;
    int ok = light_sample(&one.view, p, 0.3f, 0.5f, 0.5f, &ls);
    double want = 2.0 * falloff_ref(th, c, b) / (d * d);
    if (want == 0.0) {
      EXPECT_EQ(ok, 0) << "theta " << th;
      continue;
    }
    ASSERT_EQ(ok, 1) << "theta " << th;
    EXPECT_EQ(ls.delta, 1);
    EXPECT_NEAR(ls.dist, d, 1e-5);
    EXPECT_NEAR(ls.li.x / want, 1.0, 1e-4) << "theta " << th;
    EXPECT_NEAR(ls.li.z / ls.li.x, 0.25, 1e-6);
  }
}

// Photon emission of a spot: uniform in the cone's solid angle, each photon
// weighted by the falloff. Per ring of angle, the emitted flux is
// I 2 pi int f sin dtheta (z-tests with the sample variance), and the total
// is the spot's power.
TEST(SpotLight, PhotonEmissionMatchesFalloff) {
  for (double beam : {0.0, 15.0, 30.0}) {
    const double cutoff = 40.0, c = cutoff * M_PI / 180, b = beam * M_PI / 180;
    const vec3 axis = vnormalize(v3(-0.4f, 0.2f, -0.9f));
    OneLight one(spot(cutoff, beam, axis));
    const int bins = 16, n = 400000;
    std::vector<double> sum(bins, 0.0), sum2(bins, 0.0);
    std::mt19937 rng(seed_or(7));
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    double total = 0, total2 = 0;
    for (int i = 0; i < n; ++i) {
      PhotonStart ps;
      float r[5];
      for (float& x : r) x = std::min(u(rng), 0.99999994f);
      if (!light_emit_photon(&one.view, r[0], r[1], r[2], r[3], r[4], &ps)) continue;
      ASSERT_TRUE(std::isfinite(ps.flux.x) && std::isfinite(ps.flux.y) && std::isfinite(ps.flux.z));
      ASSERT_EQ(vlen(vsub(ps.o, v3a(one.light.pos))), 0.0f);
      ASSERT_NEAR(vlen(ps.d), 1.0, 1e-5);
      double th = std::atan2((double)vlen(vcross(axis, ps.d)), (double)vdot(axis, ps.d));
      ASSERT_LE(th, c + 1e-5);
      int k = std::min(bins - 1, int(th / c * bins));
      sum[k] += ps.flux.x;
      sum2[k] += double(ps.flux.x) * ps.flux.x;
      total += ps.flux.x;
      total2 += double(ps.flux.x) * ps.flux.x;
    }
    double worst = 0;
    for (int k = 0; k < bins; ++k) {
      double want = 2.0 * ring_integral(c * k / bins, c * (k + 1) / bins, c, b);
      double mean = sum[k] / n, se = std::sqrt((sum2[k] / n - mean * mean) / (n - 1.0));
      double z = (mean - want) / std::max(se, 1e-12);
      worst = std::max(worst, std::fabs(z));
      EXPECT_LT(std::fabs(z), 4.0) << "beam " << beam << " ring " << k << ": " << mean << " vs " << want;
    }
    double mean = total / n, se = std::sqrt((total2 / n - mean * mean) / (n - 1.0));
    double power = 2.0 * ring_integral(0, c, c, b, 20000);
    std::printf("spot cutoff %g beam %g: emitted %.5f +- %.5f, falloff integral x I %.5f, worst ring |z| %.2f\n",
                cutoff, beam, mean, se, power, worst);
    EXPECT_LT(std::fabs(mean - power), 4.0 * se + 1e-9 * power);
    EXPECT_NEAR(one.light.power / (power * vlum(v3(2, 1, 0.5f)) / 2.0), 1.0, 1e-5);
  }
}

// Next-event estimation of the environment: a direction uniform on the
// sphere, pdf 1 / 4 pi, li = L / pdf, unobstructed to beyond the bounds.
TEST(EnvironmentLight, NextEventSampling) {
  OneLight one(environment_light(v3(0.5f, 1.0f, 2.0f)), 3.0f);
  std::mt19937 rng(seed_or(3));
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const int n = 200000;
  double mz = 0, mx = 0, mz2 = 0;
  for (int i = 0; i < n; ++i) {
    LightSample ls;
    ASSERT_EQ(light_sample(&one.view, v3(0.1f, 0.2f, 0.3f), u(rng), u(rng), u(rng), &ls), 1);
    ASSERT_EQ(ls.delta, 0);
    ASSERT_NEAR(ls.pdf, 1.0 / (4 * M_PI), 1e-7);
    ASSERT_NEAR(ls.li.y * ls.pdf, 1.0, 1e-6);
    ASSERT_GE(ls.dist, 2.0f * 3.0f);
    mz += ls.wi.z;
    mz2 += double(ls.wi.z) * ls.wi.z;
    mx += ls.wi.x;
  }
  // Uniform on the sphere: E[z] = E[x] = 0, E[z^2] = 1/3 (sd of the means sqrt(1/3n), of z^2 sqrt(4/45n)).
  EXPECT_LT(std::fabs(mz / n), 4.0 * std::sqrt(1.0 / (3.0 * n)));
  EXPECT_LT(std::fabs(mx / n), 4.0 * std::sqrt(1.0 / (3.0 * n)));
  EXPECT_LT(std::fabs(mz2 / n - 1.0 / 3.0), 4.0 * std::sqrt(4.0 / (45.0 * n)));
  EXPECT_EQ(environment_index(&one.view), 0);
  EXPECT_NEAR(environment_pdf(&one.view, 0), 1.0 / (4 * M_PI), 1e-8);
}

// Photon emission of the environment: a ball of radius r anywhere inside the
// scene's bounding sphere receives the power pi r^2 L per unit solid angle
// from every direction, 4 pi^2 r^2 L in all. Photons start outside the
// bounding sphere and travel inward.
TEST(EnvironmentLight, PhotonEmissionPower) {
  const float R = 2.0f;
  OneLight one(environment_light(v3(1.5f, 1.5f, 1.5f)), R);
  one.params.scene_center[0] = 1.0f;
  one.params.scene_center[1] = -2.0f;
  one.params.scene_center[2] = 0.5f;
  const vec3 center = V3(one.params.scene_center);
  std::mt19937 rng(seed_or(5));
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const int n = 400000;
  for (vec3 off : {v3(0, 0, 0), v3(0.9f, -0.6f, 0.3f)}) {
    const vec3 ball = vadd(center, off);
    const double r = 0.5;
    double sum = 0, sum2 = 0;
    for (int i = 0; i < n; ++i) {
      PhotonStart ps;
      ASSERT_EQ(light_emit_photon(&one.view, u(rng), u(rng), u(rng), u(rng), u(rng), &ps), 1);
      vec3 q = vsub(ps.o, center);
      ASSERT_GT(vlen(q), R);
      ASSERT_LT(vdot(q, ps.d), 0.0f);  // upstream of the scene
      vec3 to = vsub(ball, ps.o);
      double along = vdot(to, ps.d);
      double miss2 = vlen2(to) - along * along;
      if (along > 0 && miss2 < r * r) {
        sum += ps.flux.x;
        sum2 += double(ps.flux.x) * ps.flux.x;
      }
    }
    double mean = sum / n, se = std::sqrt((sum2 / n - mean * mean) / (n - 1.0));
    double want = 4.0 * M_PI * M_PI * r * r * 1.5;
    std::printf("environment photons through a ball r=%.1f at offset %.2f: %.4f +- %.4f, expected %.4f\n", r,
                (double)vlen(off), mean, se, want);
    EXPECT_LT(std::fabs(mean - want), 4.0 * se);
  }
}

TEST(EnvironmentLight, LoaderPlacesItLastWithPower) {
  const std::string text =
      R"({"camera": {"position": [0, 1, -3], "look_at": [0, 1, 0]}, "materials": {"m": {"diffuse": [0.5, 0.5, 0.5]}},
          "objects": [{"shape": "box", "min": [-1, 0, -1], "max": [1, 2, 1], "material": "m"}],
          "lights": [{"type": "environment", "radiance": [1, 2, 3]},
                     {"type": "spot", "position": [0, 1.5, 0], "look_at": [0, 0, 0], "intensity": [4, 4, 4]}]})";
  Scene s = load_scene_from_string(text, "inline.json", ".");
  ASSERT_EQ(s.lights.size(), 2u);
  EXPECT_EQ(s.lights[0].kind, LIGHT_SPOT);
  EXPECT_EQ(s.lights[1].kind, LIGHT_ENVIRONMENT);
  const double r2 = 3.0;  // the bounds' half-diagonal, squared
  EXPECT_NEAR(s.lights[1].power / (4 * M_PI * M_PI * r2 * vlum(v3(1, 2, 3))), 1.0, 1e-5);
  // Defaults: cutoff 20 degrees, beam 15, axis toward look_at.
  EXPECT_NEAR(s.lights[0].cutoff, 20 * M_PI / 180, 1e-6);
  EXPECT_NEAR(1.0 / s.lights[0].inv_transition, 5 * M_PI / 180, 1e-6);
  EXPECT_NEAR(s.lights[0].dir[1], -1.0f, 1e-6f);
  EXPECT_EQ(s.features, uint32_t(FEAT_SPOT_LIGHT | FEAT_ENVIRONMENT_LIGHT));
}

TEST(SceneErrors, SpotAndEnvironmentValues) {
  const std::string pos = R"("position": [0, 1, 0], "direction": [0, -1, 0])";
  EXPECT_EQ(load_error(R"([{"type": "spot", )" + pos + R"(, "intensity": [1, -1, 1]}])").substr(0, 19),
            "/lights/0/intensity");
  EXPECT_EQ(load_error(R"([{"type": "spot", )" + pos + R"(, "intensity": [1, 1, 1], "cutoff_angle": 0}])"),
            "/lights/0/cutoff_angle: cutoff_angle 0 outside (0, 90] degrees");
  EXPECT_EQ(load_error(R"([{"type": "spot", )" + pos + R"(, "intensity": [1, 1, 1], "cutoff_angle": 91}])"),
            "/lights/0/cutoff_angle: cutoff_angle 91 outside (0, 90] degrees");
  EXPECT_EQ(load_error(R"([{"type": "spot", )" + pos +
                       R"(, "intensity": [1, 1, 1], "cutoff_angle": 30, "beam_width": 31}])"),
            "/lights/0/beam_width: beam_width 31 outside [0, cutoff_angle = 30] degrees");
  EXPECT_EQ(load_error(R"([{"type": "spot", )" + pos + R"(, "intensity": [1, 1, 1], "beam_width": 20.5}])"),
            "/lights/0/beam_width: beam_width 20.5 outside [0, cutoff_angle = 20] degrees");
  EXPECT_EQ(load_error(R"([{"type": "spot", "position": [0, 1, 0], "intensity": [1, 1, 1]}])"),
            "/lights/0: a spot light needs exactly one of \"direction\" and \"look_at\"");
  EXPECT_EQ(load_error(R"([{"type": "spot", "position": [0, 1, 0], "look_at": [0, 1, 0], "intensity": [1, 1, 1]}])"),
            "/lights/0/look_at: look_at equals position");
  EXPECT_EQ(load_error(R"([{"type": "environment", "radiance": [1, 1, 1]}, {"type": "environment", "radiance": [1, 1, 1]}])"),
            "/lights/1: a second environment light: a scene has at most one");
  EXPECT_EQ(load_error(R"([{"type": "environment", "radiance": [-1, 1, 1]}])").substr(0, 18),
            "/lights/0/radiance");
  EXPECT_EQ(load_error(R"([{"type": "environment", "radiance": [0, 0, 0]}])"),
            "/lights/0/radiance: zero emission: a light must emit in some channel");
}
