// The renderer at both BVH widths (--bvh 4 and 8, device/bvh_choice.h): the
// same scene, seed and options rendered through the 4-wide and the 8-wide
// compressed tree. Both trees hold the same primitives and test them with the
// same function (intersect.h, prim_intersect), so a ray finds the same hit
// (t, u, v and primitive bit for bit) unless two primitives tie at the
// closest t, which leaf order decides; a tie sends that one path elsewhere.
// So the images must agree to float rounding nearly everywhere: almost every
// pixel bit for bit, and the image means to 1e-4 (a few diverged paths among
// the 64 x 64 x spp x passes).
#include "render_harness.h"

#include "device/bvh_choice.h"

namespace quasar::test {
namespace {

struct WidthAgreement {
  double identical = 0;   // share of pixel channels equal bit for bit in every pass
  double mean_rel = 0;    // |mean(8) - mean(4)| / mean(4) over the whole image
};

// The renderer built for `opt` holds only the tree opt.bvh names and compiles
// its programs for it (so the comparison below compares two widths).
void expect_renderer_uses(const std::string& scene, RenderOptions opt, int width) {
  const Scene sc = load_scene(scene_path(scene));  // outlives r, which refers to it
  Renderer r(sc, test_context(), opt);
  const FlatBvh& b = r.device_scene().bvh;
  EXPECT_EQ(r.bvh_choice().width, width);
  EXPECT_EQ(b.width, width);
  EXPECT_EQ(b.nodes.empty(), width == 8);
  EXPECT_EQ(b.nodes8.empty(), width == 4);
  ASSERT_FALSE(r.builds().empty());
  for (const BuildReport& rep : r.builds())
    EXPECT_NE(rep.options.find("-DQUASAR_BVH_WIDTH=" + std::to_string(width)), std::string::npos) << rep.options;
}

WidthAgreement compare_widths(const std::string& scene, RenderOptions opt, int passes) {
  opt.bvh = "4";
  expect_renderer_uses(scene, opt, 4);
  opt.bvh = "8";
  expect_renderer_uses(scene, opt, 8);
  opt.bvh = "4";
  PassSet a = render_passes(load_scene(scene_path(scene)), opt, passes, 64, 64);
  opt.bvh = "8";
  PassSet b = render_passes(load_scene(scene_path(scene)), opt, passes, 64, 64);
  expect_finite(a);
  expect_finite(b);
  WidthAgreement w;
  long long same = 0, n = 0;
  double sa = 0, sb = 0;
  for (size_t p = 0; p < a.passes.size() && p < b.passes.size(); ++p)
    for (size_t i = 0; i < a.passes[p].size(); ++i, ++n) {
      same += a.passes[p][i] == b.passes[p][i];
      sa += a.passes[p][i];
      sb += b.passes[p][i];
    }
  EXPECT_EQ(a.passes.size(), (size_t)passes);
  EXPECT_EQ(b.passes.size(), (size_t)passes);
  w.identical = n ? (double)same / n : 0.0;
  w.mean_rel = sa > 0 ? std::fabs(sb - sa) / sa : 1.0;
  std::printf("%-22s %s: %.5f of pixel values identical, means differ by %.2e (relative)\n", scene.c_str(),
              method_name(opt.method), w.identical, w.mean_rel);
  return w;
}

void expect_agree(const WidthAgreement& w) {
  EXPECT_GT(w.identical, 0.99);
  EXPECT_LT(w.mean_rel, 1e-4);
}

// The path tracer at 4 spp a pass.
RenderOptions pt_options(uint32_t seed) {
  RenderOptions o;
  o.method = Method::PathTrace;
  o.seed = render_seed(seed);
  o.spp_per_pass = 4;
  return o;
}

TEST(BvhWidth, PathTracerAgreesAtBothWidths) { expect_agree(compare_widths("cornell_box.json", pt_options(17), 4)); }

// A 5 120-triangle glass icosphere: a tree of several levels at both widths.
TEST(BvhWidth, GlassSphereMeshAgreesAtBothWidths) {
  expect_agree(compare_widths("glass_sphere.json", pt_options(18), 4));
}

TEST(BvhWidth, PhotonMethodAgreesAtBothWidths) {
  RenderOptions o = material_photon_options(Method::QuasiSpecular, 0, 19);
  o.photons = 50000;
  expect_agree(compare_widths("cornell_qs.json", o, 2));
}

TEST(BvhWidth, ChoiceNamesTheWidthAndRefusesOthers) {
  DeviceInfo dev = test_context().info();
  EXPECT_EQ(choose_bvh("4", dev).width, 4);
  EXPECT_EQ(choose_bvh("8", dev).width, 8);
  const BvhChoice a = choose_bvh("auto", dev);
  EXPECT_TRUE(a.width == 4 || a.width == 8);
  EXPECT_NE(a.reason.find("auto"), std::string::npos);
  EXPECT_THROW(choose_bvh("16", dev), std::invalid_argument);
  EXPECT_THROW(program_options(0, false, 2), std::invalid_argument);
  EXPECT_NE(program_options(0, false, 8).find("-DQUASAR_BVH_WIDTH=8"), std::string::npos);
}

}  // namespace
}  // namespace quasar::test

namespace quasar::test {
namespace {

// The scene's render.bvh: 4, 8 (number or string) or "auto", kept as the
// string --bvh takes; anything else is refused naming the key.
TEST(BvhWidth, SceneRenderBlockNamesTheTree) {
  std::ifstream f(scene_path("cornell_box.json"));
  std::stringstream ss;
  ss << f.rdbuf();
  nlohmann::json j = nlohmann::json::parse(ss.str());
  auto load_with = [&](const nlohmann::json& v) {
    nlohmann::json k = j;
    k["render"]["bvh"] = v;
    return load_scene_from_string(k.dump(), "bvh.json", std::string(QUASAR_SOURCE_DIR) + "/scenes/");
  };
  EXPECT_EQ(load_with(8).render_defaults.value("bvh", std::string()), "8");
  EXPECT_EQ(load_with("4").render_defaults.value("bvh", std::string()), "4");
  EXPECT_EQ(load_with("auto").render_defaults.value("bvh", std::string()), "auto");
  for (const nlohmann::json& bad : {nlohmann::json(16), nlohmann::json(5), nlohmann::json("wide"), nlohmann::json(true)}) {
    try {
      load_with(bad);
      ADD_FAILURE() << "render.bvh " << bad.dump() << " was accepted";
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find("/render/bvh"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace quasar::test
