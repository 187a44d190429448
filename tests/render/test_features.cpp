// Only what the scene needs: the feature mask decides what each program
// compiles, and storage that a scene does not use is not allocated.
#include <algorithm>
#include <cmath>
#include <cstring>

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
  o.features_always = "none";  // not the test suite's QUASAR_FEATURES_ALWAYS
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
  o.features_always = "none";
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
    o.features_always = "none";
    Renderer r(scene, cl, o);
    char want[64];
    uint32_t mask = m == Method::QuasiSpecular ? scene.features : (scene.features & ~FEAT_QS);
    if (m == Method::PathTrace) mask &= FEAT_PATH_TRACER_BITS;
    std::snprintf(want, sizeof want, "-DQUASAR_FEATURES=0x%xu", mask);
    for (auto& b : r.builds()) EXPECT_NE(b.options.find(want), std::string::npos) << method_name(m) << ": " << b.options;
    // The path tracer allocates no photon storage at all.
    EXPECT_EQ(has_allocation(cl, "photon buffer"), m != Method::PathTrace) << method_name(m);
  }
}

// The path tracer's program reads no bit of the photon methods' rules
// (FEAT_PATH_TRACER_BITS): the Cornell box, the glass sphere (dielectric) and
// the paper's box (lobes, quasi-specular parts) share one binary.
TEST(Features, PathTracerProgramIsSharedAcrossMaterialKinds) {
  std::string first;
  for (const char* name : {"cornell_box.json", "glass_sphere.json", "cornell_qs.json"}) {
    Scene scene = load_scene(scene_path(name));
    ClContext cl(test_context().info());
    RenderOptions o;
    o.method = Method::PathTrace;
    o.features_always = "none";
    o.pt_kernel = PtKernel::Mega;
    Renderer r(scene, cl, o);
    ASSERT_EQ(r.builds().size(), 1u) << name;
    if (first.empty()) first = r.builds()[0].options;
    EXPECT_EQ(r.builds()[0].options, first) << name << " (features " << feature_names(scene.features) << ")";
  }
}

// --features-always compiles code for features the scene does not use and
// nothing else changes: the image is the same bit for bit, for the photon
// methods' two programs and for the path tracer's (the test suite renders
// with QUASAR_FEATURES_ALWAYS set, scripts/test.sh; this is what makes its
// images those a user's specialised programs give).
TEST(Features, AlwaysCompiledFeaturesKeepTheImage) {
  struct Case {
    const char* scene;
    Method method;
    const char* always;
  };
  // The photon methods with the cheap bits and the environment; the path
  // tracer with every bit a list may hold (all but sensors): media, microfacet
  // and analytic code with no medium, microfacet or exact shape in the scene.
  const Case cases[] = {
      {"cornell_qs.json", Method::QuasiSpecular, "checker|texture|lobe|mirror|dielectric|point|directional|spot|environment"},
      {"glass_sphere.json", Method::PathTrace,
       "checker|texture|lobe|mirror|dielectric|point|directional|qs|media|microfacet|spot|environment|analytic"}};
  for (const Case& c : cases) {
    const char* always = c.always;
    Scene scene = load_scene(scene_path(c.scene));
    ASSERT_NE(scene.features | parse_feature_names(always), scene.features) << c.scene;
    std::vector<double> img[2];
    std::string options[2];
    for (int k = 0; k < 2; ++k) {
      ClContext cl(test_context().info());
      RenderOptions o;
      o.method = c.method;
      o.photons = 20000;
      o.spp_per_pass = 2;
      o.seed = 5;
      o.width = o.height = 24;
      o.pt_kernel = PtKernel::Mega;
      o.features_always = k == 0 ? "none" : always;
      Renderer r(scene, cl, o);
      for (int pass = 0; pass < 2; ++pass) r.run_pass(pass);
      for (const BuildReport& b : r.builds()) options[k] += b.options + "; ";
      img[k] = r.film().sum;  // every layer's sums
    }
    EXPECT_NE(options[0], options[1]) << c.scene << ": the same program twice";
    ASSERT_EQ(img[0].size(), img[1].size());
    size_t differ = 0;
    size_t non_finite = 0;
    for (size_t i = 0; i < img[0].size(); ++i) {
      differ += std::memcmp(&img[0][i], &img[1][i], sizeof(double)) != 0;
      non_finite += !std::isfinite(img[0][i]);
    }
    EXPECT_EQ(differ, 0u) << c.scene << " " << method_name(c.method) << ": " << differ << " of " << img[0].size()
                          << " values differ between " << options[0] << " and " << options[1];
    EXPECT_EQ(non_finite, 0u) << c.scene;
    EXPECT_GT(*std::max_element(img[0].begin(), img[0].end()), 0.0) << c.scene << ": a black image";
  }
}

TEST(Features, AlwaysCompiledFeaturesAreChecked) {
  EXPECT_EQ(resolve_features_always("none"), 0u);
  EXPECT_EQ(resolve_features_always("checker|spot"), FEAT_CHECKER | FEAT_SPOT_LIGHT);
  EXPECT_THROW(resolve_features_always("checker|bogus"), std::runtime_error);
  try {
    resolve_features_always("sensors");
    ADD_FAILURE() << "sensors accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("--features-always=sensors"), std::string::npos) << e.what();
  }
}

}  // namespace quasar::test
