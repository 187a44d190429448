// The wavefront path tracer (kernels/path_wavefront.cl) against the
// megakernel (kernels/path_trace.cl): the same seed must give the same image.
//
// The bound. Each path draws from its pixel's random stream in the
// megakernel's order and runs the same functions (path_walk.h,
// path_integrator.h) in the same order, with FP_CONTRACT off and no fast
// maths, and adds its estimates in the same order; only the device compiler's
// choices differ between the two programs (inlining, and vector code where it
// vectorises a stage). IEEE arithmetic then gives equal bits, except where a
// built-in transcendental (sqrt is exact; sin, cos, asin, log are not) is
// compiled to a different routine and rounds differently in the last place:
// such a difference can flip a roulette or BSDF-part decision and send one
// sample of a pixel down another path. So the test asks for equal pixels,
// all layers, in all but kMaxDivergedShare of them, and for the rays traced
// and the dropped and safety-bound counts to be equal.
#include <cmath>

#include "render_harness.h"

namespace quasar::test {

// At 64 x 64 pixels, 16 samples each: 4 pixels.
constexpr double kMaxDivergedShare = 1e-3;

struct KernelRun {
  std::vector<double> sum;  // film sums, every layer
  long long rays = 0, bad = 0, safety = 0;
  std::string used;
};

static KernelRun run_with(const std::string& scene_name, PtKernel k, int passes, int spp, int w) {
  Scene scene = load_scene(scene_path(scene_name));
  scene.camera.width = w;
  scene.camera.height = w;
  RenderOptions o;
  o.method = Method::PathTrace;
  o.pt_kernel = k;
  o.seed = render_seed(77);
  o.spp_per_pass = spp;
  Renderer r(scene, test_context(), o);
  KernelRun out;
  for (int p = 0; p < passes; ++p) out.rays += r.run_pass().rays;
  out.sum = r.film().sum;
  out.bad = r.film().bad_samples;
  out.safety = r.film().safety_paths;
  out.used = r.pt_kernel_used();
  return out;
}

static void expect_same_image(const std::string& scene_name) {
  const int w = 64;
  KernelRun mega = run_with(scene_name, PtKernel::Mega, 2, 8, w);
  KernelRun wave = run_with(scene_name, PtKernel::Wavefront, 2, 8, w);
  EXPECT_EQ(mega.used, "megakernel");
  EXPECT_EQ(wave.used, "wavefront");
  ASSERT_EQ(mega.sum.size(), wave.sum.size());
  const size_t stride = FILM_LAYERS * 3, pixels = (size_t)w * w;
  long long differ = 0, non_finite = 0;
  double worst = 0;
  for (size_t p = 0; p < pixels; ++p) {
    bool same = true;
    for (size_t c = 0; c < stride; ++c) {
      double a = mega.sum[p * stride + c], b = wave.sum[p * stride + c];
      non_finite += !std::isfinite(a) + !std::isfinite(b);
      if (a != b) {
        same = false;
        worst = std::max(worst, std::fabs(a - b) / (std::fabs(a) + 1e-3));
      }
    }
    differ += !same;
  }
  std::printf("%s: %lld of %zu pixels differ (worst relative %.3g), rays %lld / %lld\n", scene_name.c_str(), differ,
              pixels, worst, mega.rays, wave.rays);
  EXPECT_EQ(non_finite, 0);
  EXPECT_LE((double)differ, kMaxDivergedShare * pixels) << scene_name;
  EXPECT_EQ(mega.bad, wave.bad);
  EXPECT_EQ(mega.safety, wave.safety);
  if (differ == 0) EXPECT_EQ(mega.rays, wave.rays);
}

TEST(PathWavefront, CornellBoxMatchesMegakernel) { expect_same_image("cornell_box.json"); }
TEST(PathWavefront, CornellGlossyMatchesMegakernel) { expect_same_image("cornell_glossy.json"); }
TEST(PathWavefront, GlassSphereMatchesMegakernel) { expect_same_image("glass_sphere.json"); }

// Scenes with media take the megakernel, and say so.
TEST(PathWavefront, MediaFallBackToMegakernel) {
  Scene scene = load_scene(scene_path("plate_hg.json"));
  scene.camera.width = 8;
  scene.camera.height = 8;
  RenderOptions o;
  o.method = Method::PathTrace;
  o.pt_kernel = PtKernel::Wavefront;
  Renderer r(scene, test_context(), o);
  EXPECT_EQ(r.pt_kernel_used(), "megakernel");
  EXPECT_NE(r.pt_kernel_note().find("media"), std::string::npos) << r.pt_kernel_note();
}

}  // namespace quasar::test
