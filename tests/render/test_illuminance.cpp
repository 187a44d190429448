// Illuminance maps: a black sensor sphere (no interreflection: a sensor
// records all the light it receives) around a point light receives, triangle
// by triangle, the irradiance I cos(theta) / d^2 integrated over the
// triangle (I * solid angle / area), and in total exactly the light's power.
#include <cmath>

#include "render_harness.h"

namespace quasar::test {

TEST(Illuminance, SensorSphereAroundPointLight) {
  Scene scene = load_scene(std::string(QUASAR_SOURCE_DIR) + "/tests/data/sensor_dome.json");
  ASSERT_EQ(scene.sensors.size(), 1u);
  ClContext& cl = test_context();
  RenderOptions o;
  o.method = Method::Standard;
  o.photons = 400000;
  o.seed = render_seed(31);
  Renderer r(scene, cl, o);
  const int passes = 4;
  for (int k = 0; k < passes; ++k) r.run_pass();
  const IlluminanceMaps* im = r.illuminance();
  ASSERT_NE(im, nullptr);
  auto rows = im->rows(0);
  ASSERT_EQ((int)rows.size(), scene.sensors[0].prim_count);
  const double I = 3.0;
  const vec3 L = v3(0.3f, -0.2f, 0.1f);
  double total = 0, worst_z = 0;
  for (auto& row : rows) {
    int t = scene.sensors[0].first_prim + row.triangle;
    const float* q = &scene.tri_pos[(size_t)t * 9];
    // Expected: I * solid angle of the triangle seen from the light / area.
    vec3 a = vsub(v3a(q), L), b = vsub(v3a(q + 3), L), c = vsub(v3a(q + 6), L);
    double la = vlen(a), lb = vlen(b), lc = vlen(c);
    double num = std::fabs((double)vdot(a, vcross(b, c)));
    double den = la * lb * lc + vdot(a, b) * lc + vdot(a, c) * lb + vdot(b, c) * la;
    double omega = 2.0 * std::atan2(num, den);
    if (omega < 0) omega += 2 * M_PI;
    double expect = I * omega / row.area;
    // Photons per triangle follow a binomial law: relative sd 1/sqrt(count).
    double count = o.photons * passes * omega / (4 * M_PI);
    double z = (row.e[1] / expect - 1.0) * std::sqrt(count);
    worst_z = std::max(worst_z, std::fabs(z));
    EXPECT_LT(std::fabs(z), 5.0) << "triangle " << row.triangle;
    total += row.e[1] * row.area;
  }
  std::printf("sensor dome: %zu triangles, worst |z| %.2f, total flux %.6f (expected %.6f)\n", rows.size(), worst_z,
              total, 4 * M_PI * I);
  // Every photon ends on the dome at its first hit: the total is exact up to float rounding.
  EXPECT_NEAR(total / (4 * M_PI * I), 1.0, 1e-4);
}

}  // namespace quasar::test
