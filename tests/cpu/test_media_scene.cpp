// The "medium" block of the scene format (host/scene/media.cpp): parsing,
// the boundary checks, and the point-in-medium test for the camera.
#include <gtest/gtest.h>

#include <string>

#include "scene/media.h"
#include "scene/scene.h"

namespace quasar {
namespace {

std::string scene_with(const std::string& materials, const std::string& objects) {
  return R"({"camera": {"position": [0, 0, -3], "look_at": [0, 0, 0]},
             "materials": {"white": {"diffuse": [0.5, 0.5, 0.5]}, "glass": {"dielectric": {"ior": 1.5}},
                           "null": {"index_matched": true})" + materials + R"(},
             "objects": [{"shape": "quad", "center": [0, 3, 0], "u": [1, 0, 0], "v": [0, 0, 1], "material": "white",
                          "emission": {"radiance": [1, 1, 1]}})" + objects + "]}";
}

Scene load(const std::string& text) { return load_scene_from_string(text, "m.json", "."); }

std::string error_of(const std::string& text) {
  try {
    load(text);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(MediaScene, ParsesMediumAndMarksBoundary) {
  Scene s = load(scene_with("", R"(, {"shape": "box", "min": [-1, -1, -1], "max": [1, 1, 1], "material": "glass",
      "medium": {"sigma_s": [1, 2, 3], "sigma_a": [0.5, 0, 0], "g": 0.9, "phase": "quasi_specular"}},
      {"shape": "sphere", "center": [5, 0, 0], "radius": 1, "material": "null", "medium": {"sigma_s": [1, 1, 1]}})"));
  ASSERT_EQ(s.media.size(), 2u);
  EXPECT_TRUE(s.features & FEAT_MEDIA);
  EXPECT_TRUE(s.features & FEAT_DIELECTRIC);
  const Medium& m = s.media[0];
  EXPECT_FLOAT_EQ(m.sigma_t[0], 1.5f);
  EXPECT_FLOAT_EQ(m.sigma_t[2], 3.0f);
  EXPECT_FLOAT_EQ(m.g, 0.9f);
  EXPECT_EQ(m.phase, MEDIUM_PHASE_QS);
  EXPECT_EQ(s.media[1].phase, MEDIUM_PHASE_DIFFUSE);
  EXPECT_FLOAT_EQ(s.media[1].g, 0.0f);
  // The emitter's two triangles are no boundary, the box's 12 are medium 0.
  int n0 = 0, n1 = 0, none = 0;
  for (const TriShade& t : s.shade) (t.medium == 0 ? n0 : t.medium == 1 ? n1 : none) += 1;
  EXPECT_EQ(n0, 12);
  EXPECT_EQ(n1, 20 * 64);
  EXPECT_EQ(none, 2);
  float inside[3] = {0.2f, 0.1f, -0.3f}, in_sphere[3] = {5.5f, 0.2f, 0.1f}, outside[3] = {0, 0, -3};
  EXPECT_EQ(medium_at(s, inside), 0);
  EXPECT_EQ(medium_at(s, in_sphere), 1);
  EXPECT_EQ(medium_at(s, outside), -1);
}

TEST(MediaScene, NoMediumNoFeature) {
  Scene s = load(scene_with("", R"(, {"shape": "box", "min": [-1, -1, -1], "max": [1, 1, 1], "material": "glass"})"));
  EXPECT_TRUE(s.media.empty());
  EXPECT_FALSE(s.features & FEAT_MEDIA);
  for (const TriShade& t : s.shade) EXPECT_EQ(t.medium, -1);
}

// A transparent sensor takes the built-in index-matched material, needs no
// medium, and switches on the media code (its index-matched crossings).
TEST(MediaScene, TransparentSensor) {
  Scene s = load(scene_with("", R"(, {"shape": "quad", "name": "plane", "center": [0, 0, 0], "u": [1, 0, 0],
                                     "v": [0, 0, 1], "sensor": {"transparent": true}})"));
  ASSERT_EQ(s.sensors.size(), 1u);
  EXPECT_TRUE(s.sensors[0].transparent);
  EXPECT_EQ(s.sensors[0].name, "plane");
  EXPECT_TRUE(s.features & FEAT_MEDIA);
  EXPECT_TRUE(s.media.empty());
  for (int t = s.sensors[0].first_prim; t < s.sensors[0].first_prim + s.sensors[0].prim_count; ++t) {
    EXPECT_EQ(s.materials[size_t(s.shade[size_t(t)].material)].spec_kind, SPEC_NULL);
    EXPECT_EQ(s.shade[size_t(t)].medium, -1);
  }
  // An opaque sensor keeps its own material and adds no feature.
  Scene o = load(scene_with("", R"(, {"shape": "quad", "center": [0, 0, 0], "u": [1, 0, 0], "v": [0, 0, 1],
                                     "material": "white", "sensor": true})"));
  ASSERT_EQ(o.sensors.size(), 1u);
  EXPECT_FALSE(o.sensors[0].transparent);
  EXPECT_FALSE(o.features & FEAT_MEDIA);

  std::string e = error_of(scene_with("", R"(, {"shape": "quad", "center": [0, 0, 0], "u": [1, 0, 0],
      "v": [0, 0, 1], "material": "white", "sensor": {"transparent": true}})"));
  EXPECT_NE(e.find("a transparent sensor has no material"), std::string::npos) << e;
  e = error_of(scene_with("", R"(, {"shape": "quad", "center": [0, 0, 0], "u": [1, 0, 0], "v": [0, 0, 1],
      "sensor": {"transparent": true}, "emission": {"radiance": [1, 1, 1]}})"));
  EXPECT_NE(e.find("a transparent sensor cannot emit"), std::string::npos) << e;
  e = error_of(scene_with("", R"(, {"shape": "quad", "center": [0, 0, 0], "u": [1, 0, 0], "v": [0, 0, 1],
      "sensor": {"transparent": 1}})"));
  EXPECT_NE(e.find("transparent"), std::string::npos) << e;
}

TEST(MediaScene, Errors) {
  struct Case {
    std::string objects, want;
  } cases[] = {
      {R"(, {"shape": "quad", "center": [0, 0, 0], "u": [1, 0, 0], "v": [0, 1, 0], "material": "null",
           "medium": {"sigma_s": [1, 1, 1]}})", "closed mesh"},
      {R"(, {"shape": "mesh", "vertices": [[0,0,0],[1,0,0],[0,1,0],[0,0,1]],
           "indices": [[0,1,2],[0,3,1],[0,2,3],[1,3,2]], "material": "null", "medium": {"sigma_s": [1, 1, 1]}})",
       "wound outward"},
      {R"(, {"shape": "box", "min": [-1, -1, -1], "max": [1, 1, 1], "material": "white",
           "medium": {"sigma_s": [1, 1, 1]}})", "dielectric or {\"index_matched\": true}"},
      {R"(, {"shape": "box", "min": [-1, -1, -1], "max": [1, 1, 1], "material": "null"})", "has no \"medium\""},
      {R"(, {"shape": "box", "min": [-1, -1, -1], "max": [1, 1, 1], "material": "null", "medium": {"sigma_s": [1, 1, 1]}},
          {"shape": "box", "min": [-0.5, -0.5, -0.5], "max": [0.5, 0.5, 0.5], "material": "glass",
           "medium": {"sigma_s": [1, 1, 1]}})", "nest or touch"},
      {R"(, {"shape": "box", "min": [-1, -1, -1], "max": [1, 1, 1], "material": "null",
           "medium": {"sigma_s": [0, 0, 0]}})", "empty medium"},
      {R"(, {"shape": "box", "min": [-1, -1, -1], "max": [1, 1, 1], "material": "null",
           "medium": {"sigma_s": [1, 1, 1], "phase": "glossy"}})", "\"quasi_specular\""},
      {R"(, {"shape": "box", "min": [-1, -1, -1], "max": [1, 1, 1], "material": "null",
           "medium": {"sigma_s": [1, 1, 1], "g": 1.5}})", "out of range"},
      {R"(, {"shape": "box", "min": [-1, -1, -1], "max": [1, 1, 1], "material": "null",
           "medium": {"sigma_s": [1, 1, 1], "sigma_x": 1}})", "sigma_x"},
  };
  for (const Case& c : cases) {
    std::string e = error_of(scene_with("", c.objects));
    EXPECT_NE(e.find(c.want), std::string::npos) << "expected \"" << c.want << "\", got \"" << e << "\"";
    EXPECT_NE(e.find("/objects"), std::string::npos) << e;
  }
  std::string e = error_of(scene_with(R"(, "bad": {"index_matched": true, "diffuse": [0.5, 0.5, 0.5]})", ""));
  EXPECT_NE(e.find("a material on its own"), std::string::npos) << e;
}

}  // namespace quasar
