// The slab problem of radiative transfer, measured with illuminance maps
// against published values (issue 6, item 6).
//
// A plane-parallel slab of optical thickness tau = 2, single-scattering albedo
// 0.9, Henyey-Greenstein g = 0.75, index-matched (n = 1: no Fresnel), under a
// collimated, normally incident beam. Diffuse reflectance and total
// transmittance (unscattered exp(-2) = 0.13534 included) from van de Hulst's
// tables, as reproduced by MCML (Wang, Jacques & Zheng 1995, table 2):
//   R_d = 0.09739, T_t = 0.66096.
//
// The beam is the directional light (uniform over the scene, irradiance E);
// the slab is 80 x 80 mean free paths. Two transparent sensors (index-matched
// quads that record the photons crossing them, docs/scene-format.md) lie just
// above and below its central 56 x 56 mfp: by translation invariance the flux
// crossing the upper one upward is R_d E and the flux crossing the lower one
// downward is T_t E, up to the light that the finite slab loses through its
// sides, which needs paths of more than 12 mfp sideways. That margin is
// measured, not guessed: a 8 x 8 mfp patch 6 mfp from the edges read R_d 0.8 %
// low (three seeds, combined z = -3); 56 x 56 mfp at 12 mfp reads within its
// 0.2 % error, and so does its central half. Each value is compared by a
// z-test with its standard error from the pass-to-pass spread (independent
// passes); the seed is fixed (QUASAR_TEST_SEED overrides).
#include <chrono>
#include <cmath>
#include <cstdio>

#include "render_harness.h"

namespace quasar::test {

namespace {

Scene slab_problem(double half_width, double sensor_half) {
  char json[3072];
  std::snprintf(json, sizeof json, R"({
    "camera": {"position": [0, 60, -60], "look_at": [0, 1, 0], "fov": 40, "resolution": [4, 4]},
    "materials": {"boundary": {"index_matched": true}},
    "objects": [
      {"name": "slab", "shape": "box", "min": [%g, 0, %g], "max": [%g, 2, %g], "material": "boundary",
       "medium": {"sigma_s": [0.9, 0.9, 0.9], "sigma_a": [0.1, 0.1, 0.1], "g": 0.75}},
      {"name": "above", "shape": "quad", "center": [0, 2.05, 0], "u": [%g, 0, 0], "v": [0, 0, %g],
       "sensor": {"transparent": true}},
      {"name": "below", "shape": "quad", "center": [0, -0.05, 0], "u": [%g, 0, 0], "v": [0, 0, %g],
       "sensor": {"transparent": true}}
    ],
    "lights": [{"type": "directional", "direction": [0, -1, 0], "irradiance": [1, 1, 1]}]
  })", -half_width, -half_width, half_width, half_width, sensor_half, -sensor_half, sensor_half, -sensor_half);
  return load_scene_from_string(json, "slab_problem.json", ".");
}

struct Reading {
  double value, se;
};

Reading reading(const IlluminanceMaps& im, int sensor, IlluminanceMaps::Side side) {
  return {im.mean_luminance((size_t)sensor, side), im.mean_luminance_stderr((size_t)sensor, side)};
}

// |z| of `r` against `want`; a non-finite reading or error fails.
double z_of(const char* what, Reading r, double want) {
  EXPECT_TRUE(std::isfinite(r.value) && std::isfinite(r.se)) << what;
  EXPECT_GT(r.se, 0.0) << what << ": no spread between passes (a test that cannot fail)";
  double z = (r.value - want) / r.se;
  std::printf("  %-28s %.5f +- %.5f   published %.5f   z %+.2f\n", what, r.value, r.se, want, z);
  return std::fabs(z);
}

}  // namespace

TEST(Slab, ReflectanceAndTransmittanceMatchVanDeHulst) {
  const double kRd = 0.09739, kTt = 0.66096;
  Scene scene = slab_problem(40.0, 28.0);
  ASSERT_EQ(scene.sensors.size(), 2u);
  ASSERT_TRUE(scene.sensors[0].transparent && scene.sensors[1].transparent);
  RenderOptions o;
  o.method = Method::Standard;
  o.bdd = 0;
  o.photons = 250000;
  o.spp_per_pass = 1;
  o.seed = render_seed(2024);
  const int passes = 24;
  auto t0 = std::chrono::steady_clock::now();
  Renderer r(scene, test_context(), o);
  for (int k = 0; k < passes; ++k) r.run_pass();
  double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const IlluminanceMaps* im = r.illuminance();
  ASSERT_NE(im, nullptr);
  ASSERT_EQ(im->passes(), passes);

  // Sensor 0 is above the slab, 1 below; both face up, so light going down
  // arrives on their front and light going up on their back.
  Reading incident = reading(*im, 0, IlluminanceMaps::kFront);
  Reading rd = reading(*im, 0, IlluminanceMaps::kBack);
  Reading tt = reading(*im, 1, IlluminanceMaps::kFront);
  Reading up_below = reading(*im, 1, IlluminanceMaps::kBack);
  std::printf("slab tau 2, albedo 0.9, g 0.75, n 1: %d passes x %lld photons in %.1f s\n", passes, o.photons, secs);
  // Three z-tests; the standard errors come from 24 passes, so |z| follows
  // t(23): P(|t| > 4.5) is ~1.6e-4 each, ~5e-4 for the family.
  EXPECT_LT(z_of("incident irradiance (E = 1)", incident, 1.0), 4.5);
  EXPECT_LT(z_of("diffuse reflectance R_d", rd, kRd), 4.5);
  EXPECT_LT(z_of("total transmittance T_t", tt, kTt), 4.5);
  // Nothing lies below the lower sensor: no light comes back up through it.
  EXPECT_EQ(up_below.value, 0.0);
  // The errors are small enough for the test to mean something (measured: 0.2 % and 0.1 %).
  EXPECT_LT(rd.se, 0.005 * kRd);
  EXPECT_LT(tt.se, 0.003 * kTt);
}

}  // namespace quasar::test
