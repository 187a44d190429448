// Only what the scene needs: the feature mask decides what each program
// compiles, and storage that a scene does not use is not allocated.
#include "render_harness.h"

namespace quasar::test {

static bool has_allocation(const ClContext& cl, const std::string& what) {
  for (auto& a : cl.allocations())
    if (a.what.find(what) != std::string::npos) return true;
  return false;
}

TEST(Features, PlainSceneCompilesNothingExtra) {
  Scene scene = load_scene(scene_path("cornell_box.json"));
  EXPECT_EQ(scene.features, 0u) << feature_names(scene.features);
  ClContext cl(test_context().info());
  RenderOptions o;
  o.method = Method::QuasiSpecular;
  o.photons = 1000;
  Renderer r(scene, cl, o);
  ASSERT_FALSE(r.builds().empty());
  for (auto& b : r.builds()) EXPECT_NE(b.options.find("-DQUASAR_FEATURES=0x0u"), std::string::npos) << b.options;
  EXPECT_FALSE(has_allocation(cl, "medi")) << "a scene without media allocates medium storage";
  EXPECT_FALSE(has_allocation(cl, "photon triangles")) << "a scene without sensors allocates photon triangles";
}

// Sensor meshes: the photon program writes each record's triangle (for the
// illuminance maps) into a buffer that only sensor scenes have.
TEST(Features, SensorsOnlyWhereTheSceneHasThem) {
  Scene scene = load_scene(std::string(QUASAR_SOURCE_DIR) + "/tests/data/sensor_dome.json");
  ASSERT_FALSE(scene.sensors.empty());
  EXPECT_TRUE(scene.features & FEAT_SENSORS) << feature_names(scene.features);
  EXPECT_FALSE(load_scene(scene_path("cornell_box.json")).features & FEAT_SENSORS);
  ClContext cl(test_context().info());
  RenderOptions o;
  o.method = Method::Standard;
  o.photons = 1000;
  Renderer r(scene, cl, o);
  char want[64];
  std::snprintf(want, sizeof want, "-DQUASAR_FEATURES=0x%xu", scene.features);
  for (auto& b : r.builds()) EXPECT_NE(b.options.find(want), std::string::npos) << b.options;
  EXPECT_TRUE(has_allocation(cl, "photon triangles"));
}

TEST(Features, QuasiSpecularCodeOnlyForQsMethod) {
  Scene scene = load_scene(scene_path("cornell_qs.json"));
  EXPECT_TRUE(scene.features & FEAT_QS);
  EXPECT_TRUE(scene.features & FEAT_LOBE);
  for (Method m : {Method::Standard, Method::QuasiSpecular, Method::PathTrace}) {
    ClContext cl(test_context().info());
    RenderOptions o;
    o.method = m;
    o.photons = 1000;
    Renderer r(scene, cl, o);
    char want[64];
    uint32_t mask = m == Method::QuasiSpecular ? scene.features : (scene.features & ~FEAT_QS);
    std::snprintf(want, sizeof want, "-DQUASAR_FEATURES=0x%xu", mask);
    for (auto& b : r.builds()) EXPECT_NE(b.options.find(want), std::string::npos) << method_name(m) << ": " << b.options;
    // The path tracer allocates no photon storage at all.
    EXPECT_EQ(has_allocation(cl, "photon buffer"), m != Method::PathTrace) << method_name(m);
  }
}

}  // namespace quasar::test
