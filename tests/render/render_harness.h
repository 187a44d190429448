// Whole-render tests: render a scene pass by pass through the library (no
// files), keep every pass's beauty image, and compare estimators
// statistically: block means with per-block z-scores from the pass-to-pass
// variance, and relMSE against a reference with the noise part estimated
// from the same passes (check/block_compare.h). Any NaN or Inf fails.
#pragma once
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "check/block_compare.h"
#include "image/image_io.h"
#include "cl/runtime.h"
#include "render/renderer.h"
#include "scene/scene.h"

namespace quasar::test {

inline uint32_t render_seed(uint32_t fallback) {
  const char* s = std::getenv("QUASAR_TEST_SEED");
  return s ? (uint32_t)std::strtoul(s, nullptr, 10) : fallback;
}

inline std::string scene_path(const std::string& name) { return std::string(QUASAR_SOURCE_DIR) + "/scenes/" + name; }

inline ClContext& test_context() {
  static ClContext ctx(select_device(std::getenv("QUASAR_TEST_DEVICE") ? std::getenv("QUASAR_TEST_DEVICE") : ""));
  return ctx;
}

// The reflected light only (check/block_compare.h).
constexpr int kReflected = kLayerReflected;

// Renders `passes` passes of `scene` at w x h and returns them, for `layer`
// (a LAYER_* or kReflected).
inline PassSet render_passes(Scene scene, const RenderOptions& opt, int passes, int w, int h,
                             int layer = LAYER_BEAUTY, std::vector<PassSet>* all_layers = nullptr) {
  long long bad = 0;
  PassSet out = render_pass_set(std::move(scene), test_context(), opt, passes, w, h, layer, all_layers, &bad);
  EXPECT_EQ(bad, 0) << "non-finite samples were produced";
  return out;
}

inline void expect_finite(const PassSet& s) { EXPECT_EQ(count_non_finite(s), 0) << "NaN or Inf in a rendered image"; }

// ---- The material render tests (microfacet, rough and thin dielectric) -----

// The material called `name` in `s` (a test failure if there is none).
inline const Material& material_named(const Scene& s, const char* name) {
  for (size_t i = 0; i < s.material_names.size(); ++i)
    if (s.material_names[i] == name) return s.materials[i];
  ADD_FAILURE() << "no material " << name;
  return s.materials[0];
}

// The path-traced reference of a material test: 16 passes of 64 spp at
// 64 x 64, reflected light only.
inline PassSet material_reference(const Scene& scene, uint32_t seed) {
  RenderOptions pt;
  pt.method = Method::PathTrace;
  pt.seed = render_seed(seed);
  pt.spp_per_pass = 64;
  PassSet ref = render_passes(scene, pt, 16, 64, 64, kReflected);
  expect_finite(ref);
  return ref;
}

// The photon settings of a material test: 200 000 photons and 4 spp a pass,
// radius 2.4 mm (as test_photon_methods.cpp: the bias stays below the noise of
// 8 x 8 blocks).
inline RenderOptions material_photon_options(Method m, int bdd, uint32_t seed) {
  RenderOptions o;
  o.method = m;
  o.bdd = bdd;
  o.photons = 200000;
  o.seed = render_seed(seed);
  o.spp_per_pass = 4;
  o.radius = 0.0024;
  return o;
}

// `passes` passes of `opt` at 64 x 64, reflected light, against `ref` by 8 x 8
// blocks: max |z| within the bound, relMSE within 1.5 times the noise's plus
// 3e-4, the image mean within 2 % (as test_photon_methods.cpp's
// expect_matches_reference).
inline void expect_material_render_matches(const Scene& scene, const RenderOptions& opt, const PassSet& ref,
                                           const std::string& what, int passes = 16) {
  const PassSet got = render_passes(scene, opt, passes, 64, 64, kReflected);
  expect_finite(got);
  BlockComparison c = compare_blocks(got, ref, 8);
  std::printf("%-40s relMSE %.2e (noise %.2e)  max|z| %.2f over %d blocks  mean ratio %.4f\n  largest:%s\n",
              what.c_str(), c.rel_mse, c.noise_rel_mse, c.max_abs_z, c.blocks, c.mean_ratio, c.worst.c_str());
  EXPECT_LT(c.max_abs_z, z_bound(c.blocks)) << what;
  EXPECT_LT(c.rel_mse, 1.5 * c.noise_rel_mse + 3e-4) << what;
  EXPECT_NEAR(c.mean_ratio, 1.0, 0.02) << what;
}

// ---- Path-traced references, rendered once per test binary ------------------

// Everything that changes a reference render. The cache key is built from
// all of it (reference_key), the scene file's contents included, so that a
// test asking for another resolution, pass count, sample count, seed or depth
// cap never gets an image rendered for somebody else.
struct ReferenceSpec {
  std::string scene;  // file name under scenes/, or an absolute path
  int w = 64, h = 64;
  int passes = 16;
  int spp = 64;  // samples per pixel per pass
  uint32_t seed = 1000;
  int bdd = 0;         // the path tracer's layer classification (LAYER_DIRECT / E0 / ED) follows this BDD
  int max_depth = -1;  // RenderOptions::max_depth
  bool fast_math = false;
};

// FNV-1a over the file's bytes ("missing" when it cannot be read: the render
// then fails with load_scene's message).
inline std::string file_digest(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return "missing";
  std::ostringstream ss;
  ss << f.rdbuf();
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : ss.str()) h = (h ^ c) * 1099511628211ull;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%016llx", (unsigned long long)h);
  return buf;
}

inline std::string reference_scene_path(const ReferenceSpec& r) {
  return !r.scene.empty() && r.scene[0] == '/' ? r.scene : scene_path(r.scene);
}

inline std::string reference_key(const ReferenceSpec& r) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "|%dx%d|passes %d|spp %d|seed %u|bdd %d|max_depth %d|fast_math %d|", r.w, r.h,
                r.passes, r.spp, r.seed, r.bdd, r.max_depth, (int)r.fast_math);
  return r.scene + buf + file_digest(reference_scene_path(r));
}

inline RenderOptions reference_options(const ReferenceSpec& r) {
  RenderOptions opt;
  opt.method = Method::PathTrace;
  opt.seed = r.seed;
  opt.spp_per_pass = r.spp;
  opt.bdd = r.bdd;
  opt.max_depth = r.max_depth;
  opt.fast_math = r.fast_math;
  return opt;
}

// A reference render: the reflected light (kReflected) and every layer.
struct Reference {
  PassSet reflected;
  std::vector<PassSet> layers;
};

inline const Reference& reference_render(const ReferenceSpec& spec) {
  static std::map<std::string, Reference> cache;
  const std::string key = reference_key(spec);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  Reference r;
  r.reflected = render_passes(load_scene(reference_scene_path(spec)), reference_options(spec), spec.passes, spec.w,
                              spec.h, kReflected, &r.layers);
  expect_finite(r.reflected);
  return cache[key] = std::move(r);
}

// PassSet, block_means, compare_blocks and z_bound live in check/block_compare.h
// (namespace quasar), shared with `quasar check-devices`.

// The batches of a Mitsuba reference EXR (batch<k>.R/G/B) as the passes of a PassSet.
inline PassSet mitsuba_batches(const std::string& path) {
  LoadedImage img = read_image(path);
  PassSet s;
  s.w = img.width;
  s.h = img.height;
  for (int b = 0;; ++b) {
    const std::string layer = "batch" + std::to_string(b);
    bool present = false;
    for (const std::string& c : img.channel_names) present = present || c == layer + ".R";
    if (!present) break;
    std::vector<float> rgb = image_layer(img, layer);
    s.passes.emplace_back(rgb.begin(), rgb.end());
  }
  EXPECT_EQ(count_non_finite(s), 0) << path << ": NaN or Inf in the reference";
  return s;
}

}  // namespace quasar::test
