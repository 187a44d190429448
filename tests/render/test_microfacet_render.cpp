// The microfacet materials through every integrator: the glossy Cornell box
// (scenes/cornell_glossy.json) with its blocks turned into a rough gold
// conductor (GGX, alpha 0.05: half-width 3.7 deg, quasi-specular by the
// global 10 deg criterion), rendered by the path tracer, the standard method
// and the quasi-specular method with the conductor's lobe classified Fs (by
// the criterion) and Fd (by the material's split override). Block z-tests
// against the path-traced reference, as test_photon_methods.cpp does.
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "render_harness.h"

namespace quasar::test {

namespace {

// cornell_glossy.json with material "block" replaced by `block` (JSON text).
Scene glossy_box_with(const std::string& block) {
  std::ifstream in(scene_path("cornell_glossy.json"));
  std::stringstream ss;
  ss << in.rdbuf();
  nlohmann::json j = nlohmann::json::parse(ss.str());
  j["materials"]["block"] = nlohmann::json::parse(block);
  return load_scene_from_string(j.dump(), scene_path("cornell_conductor.json"), scene_path(""));
}

const char* kGold = R"({"conductor": {"eta": [0.18, 0.42, 1.37], "k": [3.42, 2.35, 1.77], "alpha": 0.05})";
const char* kGoldFd =
    R"({"conductor": {"eta": [0.18, 0.42, 1.37], "k": [3.42, 2.35, 1.77], "alpha": 0.05}, "split": {"conductor": "Fd"}})";
const char* kPlastic = R"({"plastic": {"diffuse": [0.5, 0.1, 0.05], "ior": 1.5, "alpha": 0.05}})";
const char* kPlasticFd = R"({"plastic": {"diffuse": [0.5, 0.1, 0.05], "ior": 1.5, "alpha": 0.05}, "split": {"coat": "Fd"}})";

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
void expect_matches(const PassSet& got, const PassSet& ref, const char* what) {
  expect_finite(got);
  BlockComparison c = compare_blocks(got, ref, 8);
  std::printf("%-34s relMSE %.2e (noise %.2e)  max|z| %.2f over %d blocks  mean ratio %.4f\n  largest:%s\n", what,
              c.rel_mse, c.noise_rel_mse, c.max_abs_z, c.blocks, c.mean_ratio, c.worst.c_str());
  EXPECT_LT(c.max_abs_z, z_bound(c.blocks)) << what;
  EXPECT_LT(c.rel_mse, 1.5 * c.noise_rel_mse + 3e-4) << what;
  EXPECT_NEAR(c.mean_ratio, 1.0, 0.02) << what;
}

}  // namespace

// The path-traced reference, then the standard method and the quasi-specular
// method with the lobe Fs (scene fs) and Fd (scene fd), at BDD 1.
static void agree_across_methods(const Scene& fs, const Scene& fd, int kind, const char* name) {
  size_t block = 0;
  while (block < fs.material_names.size() && fs.material_names[block] != "block") ++block;
  ASSERT_LT(block, fs.materials.size());
  ASSERT_EQ(fs.materials[block].mf_kind, kind);
  ASSERT_EQ(fs.materials[block].qs_mask, QS_LOBE);  // Fs by the criterion
  ASSERT_EQ(fd.materials[block].qs_mask, 0);        // Fd by the override
  EXPECT_TRUE(fs.features & FEAT_MICROFACET);

  RenderOptions pt;
  pt.method = Method::PathTrace;
  pt.seed = render_seed(1001);
  pt.spp_per_pass = 64;
  const PassSet ref = render_passes(fs, pt, 16, 64, 64, kReflected);
  expect_finite(ref);

  struct Case { const Scene* scene; Method m; const char* what; };
  const Case cases[] = {{&fs, Method::Standard, "standard bdd 1"},
                        {&fs, Method::QuasiSpecular, "qs (lobe Fs) bdd 1"},
                        {&fd, Method::QuasiSpecular, "qs (lobe Fd) bdd 1"}};
  for (const Case& cs : cases) {
    PassSet s = render_passes(*cs.scene, photon_options(cs.m, 1), 16, 64, 64, kReflected);
    expect_matches(s, ref, (std::string(name) + " " + cs.what).c_str());
  }
}

TEST(MicrofacetRender, RoughConductorAgreesAcrossMethods) {
  agree_across_methods(glossy_box_with(kGold), glossy_box_with(kGoldFd), MF_CONDUCTOR, "gold");
}

TEST(MicrofacetRender, RoughPlasticAgreesAcrossMethods) {
  agree_across_methods(glossy_box_with(kPlastic), glossy_box_with(kPlasticFd), MF_PLASTIC, "roughplastic");
}

}  // namespace quasar::test
