// The microfacet materials through every integrator, block z-tests against
// the path-traced reference as in test_photon_methods.cpp:
//  - scenes/cornell_microfacet.json: a polished rough gold block (GGX alpha
//    0.05, half-width 3.7 deg: Fs by the global criterion) and a rough
//    plastic block (alpha 0.2, 15 deg: its coat Fd, its base Fd), rendered
//    by the quasi-specular method, where the two lobe classes meet in one
//    image (main variant: the alternative gives the same image here, as no
//    Eqc photon reaches the gold, whose faces do not see each other);
//  - the same box with matte gold (alpha 0.3, 23 deg: Fd) and a smooth
//    plastic (a specular coat over the base), rendered by the standard method.
// (The standard method on the polished gold, its narrow lobe taken as Fd, is
// the case the quasi-specular split is for; at these settings one dark block
// of it was 35 % low, z = -5.9: not a test.)
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "render_harness.h"

namespace quasar::test {

namespace {

// scenes/cornell_microfacet.json, with `materials` (JSON text) replaced.
Scene microfacet_box(const std::string& materials = "") {
  std::ifstream in(scene_path("cornell_microfacet.json"));
  std::stringstream ss;
  ss << in.rdbuf();
  if (materials.empty()) return load_scene_from_string(ss.str(), scene_path("cornell_microfacet.json"), scene_path(""));
  nlohmann::json j = nlohmann::json::parse(ss.str());
  const nlohmann::json m = nlohmann::json::parse(materials);
  for (auto it = m.begin(); it != m.end(); ++it) j["materials"][it.key()] = it.value();
  return load_scene_from_string(j.dump(), scene_path("cornell_microfacet.json"), scene_path(""));
}

}  // namespace

TEST(MicrofacetRender, PolishedGoldFsAndRoughPlasticFdInQuasiSpecular) {
  Scene scene = microfacet_box();
  ASSERT_EQ(material_named(scene, "gold").mf_kind, MF_CONDUCTOR);
  ASSERT_EQ(material_named(scene, "gold").qs_mask, QS_LOBE);  // Fs
  ASSERT_EQ(material_named(scene, "red_plastic").mf_kind, MF_PLASTIC);
  ASSERT_EQ(material_named(scene, "red_plastic").qs_mask, 0);  // coat and base Fd
  EXPECT_TRUE(scene.features & FEAT_MICROFACET);
  const PassSet ref = material_reference(scene, 1001);
  expect_material_render_matches(scene, material_photon_options(Method::QuasiSpecular, 1, 78), ref,
                                 "microfacet box qs bdd 1");
}

TEST(MicrofacetRender, MatteGoldAndSmoothPlasticInStandard) {
  Scene scene = microfacet_box(
      R"({"gold": {"conductor": {"eta": [0.18, 0.42, 1.37], "k": [3.42, 2.35, 1.77], "alpha": 0.3}},
          "red_plastic": {"plastic": {"diffuse": [0.6, 0.05, 0.04], "ior": 1.49}}})");
  ASSERT_EQ(material_named(scene, "gold").qs_mask, 0);  // Fd by the criterion
  ASSERT_EQ(material_named(scene, "red_plastic").spec_kind, SPEC_MIRROR);
  const PassSet ref = material_reference(scene, 1001);
  expect_material_render_matches(scene, material_photon_options(Method::Standard, 1, 78), ref,
                                 "matte gold, smooth plastic standard bdd 1");
}

}  // namespace quasar::test
