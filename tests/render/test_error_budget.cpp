// What a render says about its own error (render/error_budget.h,
// kernels/shared/path_depth.h), checked against what is measured:
//
// - the truncation meter: with no cap paths end by Russian roulette and the
//   cut layer is exactly zero; with a cap of 64 scattering events on the
//   plate of figure 2 (lit by a large panel, for less noise) the capped
//   image plus the meter's cut layer equals the uncapped image (z-test),
//   while the capped image alone is far darker (the meter is what closes the
//   gap, so the test fails without it);
// - the noise estimate: on the Cornell box, the relMSE the render predicts
//   from its pass-to-pass spread is within a factor 1.5 of the relMSE
//   measured against a long independent reference, at three budgets;
// - the photon bias indicator: a gather radius 25x the default on the Cornell
//   box darkens the corners and edges; the indicator's estimate of the
//   image's relative bias has the sign and size (factor 2) of the bias
//   measured against the path tracer;
// - `quasar render --target-error E` stops at the first pass whose estimate
//   is at most E (after 8 passes), and says so; the scene's "render" block
//   is applied (max_depth) and an unknown key in it is refused.
// Seeds fixed (QUASAR_TEST_SEED overrides). Bounds set before the runs.
#include <cmath>
#include <cstdio>

#include <fstream>

#include "image/compare.h"
#include "render/error_budget.h"
#include "plate_scene.h"
#include "render_harness.h"
#include "tests/subprocess.h"

namespace quasar::test {

namespace {

// scenes/plate_hg.json (plate_scene.h) with its small lamp replaced by a
// 0.2 m panel facing down 0.12 m above the plate: the same long paths in the
// plate (albedo 1, inside a dielectric), a tenth of the noise.
Scene panel_plate() {
  return plate_test_scene(
      R"({"position": [0, 0.16, -0.2], "look_at": [0, 0, 0.01], "fov": 35, "resolution": [48, 32]})",
      R"({"shape": "quad", "center": [0, 0.12, 0], "u": [0.1, 0, 0], "v": [0, 0, 0.1], "material": "lamp",
          "emission": {"radiance": [1, 1, 1]}})",
      "panel_plate.json");
}

// Mean over the window [x0, x1) x [y0, y1) of one pass image (all channels).
double window_mean(const std::vector<double>& img, int w, int x0, int x1, int y0, int y1) {
  double s = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x)
      for (int c = 0; c < 3; ++c) s += img[((size_t)y * w + x) * 3 + c];
  return s / (3.0 * (x1 - x0) * (y1 - y0));
}

struct Stat {
  double mean, se;
};

// Mean and standard error over passes of f(pass index).
template <class F>
Stat over_passes(int n, F f) {
  double s = 0, s2 = 0;
  for (int i = 0; i < n; ++i) {
    double v = f(i);
    s += v;
    s2 += v * v;
  }
  double m = s / n;
  return {m, std::sqrt(std::max(0.0, s2 / n - m * m) / (n - 1))};
}

double z_of(Stat a, Stat b) { return (a.mean - b.mean) / std::sqrt(a.se * a.se + b.se * b.se); }

}  // namespace

TEST(ErrorBudget, TruncationMeterClosesTheGapOfACap) {
  const int W = 48, H = 32, passes = 24;
  // The plate's middle (it covers columns ~8-40, rows ~8-28 at this size).
  const int x0 = 14, x1 = 34, y0 = 10, y1 = 24;
  RenderOptions o;
  o.method = Method::PathTrace;
  o.spp_per_pass = 8;
  o.seed = render_seed(5100);
  std::vector<PassSet> unc, cap;
  render_passes(panel_plate(), o, passes, W, H, LAYER_BEAUTY, &unc);
  o.max_depth = 64;
  o.seed = render_seed(5200);
  render_passes(panel_plate(), o, passes, W, H, LAYER_BEAUTY, &cap);
  expect_finite(unc[LAYER_BEAUTY]);
  expect_finite(cap[LAYER_BEAUTY]);
  expect_finite(cap[LAYER_CUT]);

  // Without a cap nothing is cut: the layer is zero to the bit.
  double unc_cut = 0;
  for (auto& p : unc[LAYER_CUT].passes)
    for (double v : p) unc_cut += std::fabs(v);
  EXPECT_EQ(unc_cut, 0.0) << "no cap: the meter must read zero";

  auto win = [&](const PassSet& s, int i) { return window_mean(s.passes[i], W, x0, x1, y0, y1); };
  Stat u = over_passes(passes, [&](int i) { return win(unc[LAYER_BEAUTY], i); });
  Stat c = over_passes(passes, [&](int i) { return win(cap[LAYER_BEAUTY], i); });
  Stat cut = over_passes(passes, [&](int i) { return win(cap[LAYER_CUT], i); });
  Stat closed = over_passes(passes, [&](int i) { return win(cap[LAYER_BEAUTY], i) + win(cap[LAYER_CUT], i); });
  std::printf("plate middle: uncapped %.5f +- %.5f, cap 64 %.5f +- %.5f, meter %.5f +- %.5f, cap + meter %.5f +- %.5f\n",
              u.mean, u.se, c.mean, c.se, cut.mean, cut.se, closed.mean, closed.se);
  std::printf("cut share: measured %.3f, meter %.3f\n", (u.mean - c.mean) / u.mean, cut.mean / closed.mean);
  EXPECT_GT(std::fabs(z_of(c, u)), 8.0) << "the cap should remove a measurable part of the light";
  EXPECT_LT(std::fabs(z_of(closed, u)), 4.0) << "capped image + cut layer should equal the uncapped image";
}

TEST(ErrorBudget, NoiseEstimateMatchesMeasuredError) {
  const int W = 40, H = 40;
  Scene scene = load_scene(scene_path("cornell_box.json"));
  scene.camera.width = W;
  scene.camera.height = H;
  // The reference: 4096 spp of another seed.
  RenderOptions ro;
  ro.method = Method::PathTrace;
  ro.spp_per_pass = 64;
  ro.seed = render_seed(5300);
  const int ref_spp = 4096;
  Renderer ref(scene, test_context(), ro);
  for (int k = 0; k < ref_spp / ro.spp_per_pass; ++k) ref.run_pass();
  std::vector<float> ref_img = ref.film().layer(LAYER_BEAUTY);

  RenderOptions o;
  o.method = Method::PathTrace;
  o.spp_per_pass = 1;
  o.seed = render_seed(5400);
  Renderer r(scene, test_context(), o);
  int done = 0;
  for (int spp : {16, 64, 256}) {
    for (; done < spp; ++done) r.run_pass();
    ErrorBudget b = error_budget(r.film(), false);
    ASSERT_TRUE(b.noise_known);
    ImageStats st = compare_images(r.film().layer(LAYER_BEAUTY), ref_img, W, H, nullptr);
    // Against a reference of ref_spp samples the measured relMSE also holds
    // the reference's variance, spp / ref_spp of the image's (same per-sample variance).
    double predicted = b.noise_rel_mse * (1.0 + (double)spp / ref_spp);
    double ratio = st.rel_mse / predicted;
    std::printf("%d spp: estimated noise relMSE %.3e (with the reference's %.3e), measured %.3e, ratio %.3f\n", spp,
                b.noise_rel_mse, predicted, st.rel_mse, ratio);
    ASSERT_TRUE(std::isfinite(ratio));
    EXPECT_GT(ratio, 1.0 / 1.5) << spp << " spp";
    EXPECT_LT(ratio, 1.5) << spp << " spp";
  }
}

TEST(ErrorBudget, PhotonBiasIndicatorHasTheSignAndSizeOfTheBias) {
  const int W = 32, H = 32;
  Scene scene = load_scene(scene_path("cornell_box.json"));
  scene.camera.width = W;
  scene.camera.height = H;
  auto image_mean = [](const Film& f) {
    double s = 0;
    for (float v : f.layer(LAYER_BEAUTY)) s += v;
    return s / ((double)f.width * f.height * 3);
  };
  auto pass_means = [&](Renderer& r, int passes) {
    std::vector<double> m;
    double prev = 0;
    for (int k = 0; k < passes; ++k) {
      r.run_pass();
      double now = image_mean(r.film()) * r.film().passes;
      m.push_back(now - prev);
      prev = now;
    }
    return m;
  };
  auto stat = [](const std::vector<double>& v) { return over_passes((int)v.size(), [&](int i) { return v[i]; }); };
  RenderOptions pt;
  pt.method = Method::PathTrace;
  pt.spp_per_pass = 64;
  pt.seed = render_seed(5500);
  Renderer ref(scene, test_context(), pt);
  Stat truth = stat(pass_means(ref, 32));
  RenderOptions st;
  st.method = Method::Standard;
  st.bdd = 0;
  st.photons = 50000;
  st.spp_per_pass = 4;
  st.radius = 0.12;  // 25 x the default radius: a visible bias (dark corners and edges)
  st.seed = render_seed(5600);
  Renderer r(scene, test_context(), st);
  Stat est = stat(pass_means(r, 32));
  ErrorBudget b = error_budget(r.film(), true);
  ASSERT_TRUE(b.bias_known);
  double measured = (est.mean - truth.mean) / truth.mean;
  std::printf("radius 0.12: measured bias %+.4f (z %.1f), indicator %+.4f, bias relMSE %.3e, noise relMSE %.3e\n",
              measured, z_of(est, truth), b.bias_relative, b.bias_rel_mse, b.noise_rel_mse);
  ASSERT_GT(std::fabs(z_of(est, truth)), 4.0) << "the radius should bias the image measurably";
  EXPECT_GT(b.bias_relative / measured, 0.5);
  EXPECT_LT(b.bias_relative / measured, 2.0);
}

TEST(ErrorBudget, TargetErrorStopsAtTheFirstPassThatReachesIt) {
  Workdir w("quasar_budget_");
  const double target = 3e-3;
  Proc p = run(w, render_args(w, w / "t.exr", {"--spp", "100000", "--target-error", "0.003", "--log", "json"}));
  ASSERT_EQ(p.rc, 0) << p.err;
  std::vector<double> noise;
  std::istringstream lines(p.out);
  for (std::string line; std::getline(lines, line);) {
    auto j = nlohmann::json::parse(line);
    noise.push_back(j["noise_rel_mse"].is_number() ? j["noise_rel_mse"].get<double>() : -1.0);
  }
  ASSERT_GE(noise.size(), 9u) << p.out;
  EXPECT_LT(noise.size(), 100000u);
  EXPECT_LE(noise.back(), target) << "stopped before reaching the target";
  EXPECT_GT(noise[noise.size() - 2], target) << "went on after reaching the target";
  EXPECT_NE(p.err.find("target error 0.003 reached"), std::string::npos) << p.err;
  EXPECT_NE(p.err.find("error budget: noise relMSE"), std::string::npos) << p.err;
  std::printf("--target-error %.3g: stopped after %zu passes at %.3e\n", target, noise.size(), noise.back());
}

TEST(ErrorBudget, SceneRenderBlockIsAppliedOrRefused) {
  Workdir w("quasar_budget_");
  nlohmann::json s = nlohmann::json::parse(read_text(w.scene));
  s["render"] = {{"spp", 2}, {"max_depth", 3}};
  std::ofstream(w / "capped.json") << s.dump();
  Proc p = run(w, {"render", w / "capped.json", "--out", w / "c.exr"});
  ASSERT_EQ(p.rc, 0) << p.err;
  EXPECT_NE(p.err.find("max_depth 3"), std::string::npos) << p.err;
  EXPECT_NE(p.err.find("(2 spp"), std::string::npos) << p.err;
  EXPECT_NE(p.err.find("error budget: max_depth 3 cut an estimated"), std::string::npos) << p.err;
  // The command line wins over the block.
  Proc q = run(w, {"render", w / "capped.json", "--out", w / "d.exr", "--max-depth", "0"});
  ASSERT_EQ(q.rc, 0) << q.err;
  EXPECT_EQ(q.err.find("max_depth"), std::string::npos) << q.err;
  s["render"] = {{"spp", 2}, {"max_dept", 3}};
  std::ofstream(w / "typo.json") << s.dump();
  Proc t = run(w, {"render", w / "typo.json", "--out", w / "e.exr"});
  EXPECT_EQ(t.rc, 2) << t.err;
  EXPECT_NE(t.err.find("/render/max_dept"), std::string::npos) << t.err;
  EXPECT_NE(t.err.find("unknown key"), std::string::npos) << t.err;
}

}  // namespace quasar::test
