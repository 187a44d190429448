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

const Material& material(const Scene& s, const char* name) {
  for (size_t i = 0; i < s.material_names.size(); ++i)
    if (s.material_names[i] == name) return s.materials[i];
  ADD_FAILURE() << "no material " << name;
  return s.materials[0];
}

PassSet reference(const Scene& scene) {
  RenderOptions pt;
  pt.method = Method::PathTrace;
  pt.seed = render_seed(1001);
  pt.spp_per_pass = 64;
  PassSet ref = render_passes(scene, pt, 16, 64, 64, kReflected);
  expect_finite(ref);
  return ref;
}

RenderOptions photon_options(Method m, int bdd) {
  RenderOptions o;
  o.method = m;
  o.bdd = bdd;
  o.photons = 200000;
  o.seed = render_seed(78);
  o.spp_per_pass = 4;
  o.radius = 0.0024;  // as test_photon_methods.cpp: the bias stays below the noise of 8x8 blocks
  return o;
}

// As test_photon_methods.cpp's expect_matches_reference.
void expect_matches(const PassSet& got, const PassSet& ref, const std::string& what) {
  expect_finite(got);
  BlockComparison c = compare_blocks(got, ref, 8);
  std::printf("%-40s relMSE %.2e (noise %.2e)  max|z| %.2f over %d blocks  mean ratio %.4f\n  largest:%s\n",
              what.c_str(), c.rel_mse, c.noise_rel_mse, c.max_abs_z, c.blocks, c.mean_ratio, c.worst.c_str());
  EXPECT_LT(c.max_abs_z, z_bound(c.blocks)) << what;
  EXPECT_LT(c.rel_mse, 1.5 * c.noise_rel_mse + 3e-4) << what;
  EXPECT_NEAR(c.mean_ratio, 1.0, 0.02) << what;
}

}  // namespace

TEST(MicrofacetRender, PolishedGoldFsAndRoughPlasticFdInQuasiSpecular) {
  Scene scene = microfacet_box();
  ASSERT_EQ(material(scene, "gold").mf_kind, MF_CONDUCTOR);
  ASSERT_EQ(material(scene, "gold").qs_mask, QS_LOBE);  // Fs
  ASSERT_EQ(material(scene, "red_plastic").mf_kind, MF_PLASTIC);
  ASSERT_EQ(material(scene, "red_plastic").qs_mask, 0);  // coat and base Fd
  EXPECT_TRUE(scene.features & FEAT_MICROFACET);
  const PassSet ref = reference(scene);
  expect_matches(render_passes(scene, photon_options(Method::QuasiSpecular, 1), 16, 64, 64, kReflected), ref,
                 "microfacet box qs bdd 1");
}

TEST(MicrofacetRender, MatteGoldAndSmoothPlasticInStandard) {
  Scene scene = microfacet_box(
      R"({"gold": {"conductor": {"eta": [0.18, 0.42, 1.37], "k": [3.42, 2.35, 1.77], "alpha": 0.3}},
          "red_plastic": {"plastic": {"diffuse": [0.6, 0.05, 0.04], "ior": 1.49}}})");
  ASSERT_EQ(material(scene, "gold").qs_mask, 0);  // Fd by the criterion
  ASSERT_EQ(material(scene, "red_plastic").spec_kind, SPEC_MIRROR);
  const PassSet ref = reference(scene);
  expect_matches(render_passes(scene, photon_options(Method::Standard, 1), 16, 64, 64, kReflected), ref,
                 "matte gold, smooth plastic standard bdd 1");
}

}  // namespace quasar::test
