// The path-traced reference cache of the render tests (render_harness.h):
// its key must change with everything that changes the image (resolution,
// passes, samples, seed, the layer BDD, the depth cap, fast maths and the
// scene file's contents), and a cached render must be the one asked for.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "render_harness.h"

namespace quasar::test {

TEST(ReferenceCache, KeyCoversEveryInput) {
  ReferenceSpec base;
  base.scene = "cornell_box.json";
  const std::string k0 = reference_key(base);
  struct Change {
    const char* what;
    void (*apply)(ReferenceSpec&);
  };
  const Change changes[] = {
      {"scene", [](ReferenceSpec& r) { r.scene = "glass_sphere.json"; }},
      {"width", [](ReferenceSpec& r) { r.w = 32; }},
      {"height", [](ReferenceSpec& r) { r.h = 32; }},
      {"passes", [](ReferenceSpec& r) { r.passes = 8; }},
      {"spp", [](ReferenceSpec& r) { r.spp = 16; }},
      {"seed", [](ReferenceSpec& r) { r.seed += 1; }},
      {"bdd", [](ReferenceSpec& r) { r.bdd = 1; }},
      {"max_depth", [](ReferenceSpec& r) { r.max_depth = 4; }},
      {"fast_math", [](ReferenceSpec& r) { r.fast_math = true; }},
  };
  for (const Change& c : changes) {
    ReferenceSpec r = base;
    c.apply(r);
    EXPECT_NE(reference_key(r), k0) << "the key ignores " << c.what;
  }
}

// The same file name with other contents is another reference.
TEST(ReferenceCache, KeyFollowsTheSceneFileContents) {
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("quasar_reference_cache_test_" + std::to_string(getpid()) + ".json"))
                               .string();
  auto write = [&](const char* radiance) {
    std::ofstream f(path);
    f << R"({"camera": {"position": [0, 0, 0], "look_at": [0, 0, 1], "fov": 60, "resolution": [8, 8]},
             "materials": {"grey": {"diffuse": [0.5, 0.5, 0.5]}},
             "objects": [{"shape": "quad", "center": [0, 0, 2], "u": [1, 0, 0], "v": [0, 1, 0],
                          "material": "grey", "emission": {"radiance": )"
      << radiance << "}}]}";
  };
  ReferenceSpec r;
  r.scene = path;
  write("[1, 1, 1]");
  const std::string k1 = reference_key(r);
  write("[2, 2, 2]");
  const std::string k2 = reference_key(r);
  std::remove(path.c_str());
  EXPECT_NE(k1, k2) << "the key ignores the scene file's contents";
}

// Through the cache: a second request with another size, pass count, sample
// count or seed gets a render of its own, not the first one.
TEST(ReferenceCache, ReturnsTheRenderAskedFor) {
  ReferenceSpec a;
  a.scene = "cornell_box.json";
  a.w = a.h = 16;
  a.passes = 2;
  a.spp = 1;
  a.seed = 5;
  const Reference& ra = reference_render(a);
  ASSERT_EQ(ra.reflected.w, 16);
  ASSERT_EQ(ra.reflected.passes.size(), 2u);

  ReferenceSpec b = a;
  b.w = b.h = 8;
  const Reference& rb = reference_render(b);
  EXPECT_EQ(rb.reflected.w, 8) << "another resolution returned the cached " << rb.reflected.w << " px render";
  EXPECT_EQ(rb.reflected.h, 8);

  ReferenceSpec c = a;
  c.passes = 3;
  EXPECT_EQ(reference_render(c).reflected.passes.size(), 3u) << "another pass count returned the cached render";

  ReferenceSpec d = a;
  d.spp = 2;
  EXPECT_NE(reference_render(d).reflected.passes[0], ra.reflected.passes[0])
      << "another sample count returned the cached render";

  ReferenceSpec e = a;
  e.seed = 6;
  EXPECT_NE(reference_render(e).reflected.passes[0], ra.reflected.passes[0])
      << "another seed returned the cached render";

  // And the same request is served from the cache (the same object).
  EXPECT_EQ(&reference_render(a), &ra);
}

}  // namespace quasar::test
