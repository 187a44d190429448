// test_scene.cpp: the scene loader (host/scene): the shipped scenes, light
// power and selection, materials and the quasi-specular split, shapes and
// transforms, meshes, and every class of bad input, whose SceneError must
// name the file and the JSON path (tests/data/scenes/ holds the fixtures).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include <OpenImageIO/imageio.h>

#include "scene/materials.h"
#include "scene/mesh_io.h"
#include "scene/scene.h"

#ifndef QUASAR_SOURCE_DIR
#define QUASAR_SOURCE_DIR "."
#endif

namespace fs = std::filesystem;
using namespace quasar;

namespace {

const std::string kSrc = QUASAR_SOURCE_DIR;
const std::string kData = kSrc + "/tests/data/scenes/";

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The message of the SceneError `path` raises ("" and a test failure if none).
std::string load_error(const std::string& path) {
  try {
    load_scene(path);
  } catch (const SceneError& e) {
    return e.what();
  }
  ADD_FAILURE() << path << " loaded without error";
  return "";
}

// The MeshFileError `path` raises ("" and a test failure if none).
std::string load_error_mesh(const std::string& path) {
  try {
    load_mesh_file(path, fs::path(path).filename().string(), size_t(1) << 16);
  } catch (const MeshFileError& e) {
    return e.what();
  }
  ADD_FAILURE() << path << " loaded without error";
  return "";
}

// A small valid scene around `objects` and `materials` JSON text.
std::string scene_text(const std::string& materials, const std::string& objects, const std::string& extra = "") {
  return R"({"camera": {"position": [0, 1, -3], "look_at": [0, 1, 0]}, "materials": )" + materials +
         R"(, "objects": )" + objects + extra + "}";
}

const char* kLight =
    R"({"shape": "quad", "center": [0, 2, 0], "u": [0.5, 0, 0], "v": [0, 0, 0.5], "emission": {"radiance": [1, 1, 1]}, "material": "m"})";

Scene load_text(const std::string& text, const std::string& base_dir = kData) {
  return load_scene_from_string(text, "inline.json", base_dir);
}

int material_index(const Scene& s, const std::string& name) {
  for (size_t i = 0; i < s.material_names.size(); ++i)
    if (s.material_names[i] == name) return int(i);
  return -1;
}

float tri_y_min(const Scene& s, size_t t) {
  return std::min({s.tri_pos[9 * t + 1], s.tri_pos[9 * t + 4], s.tri_pos[9 * t + 7]});
}

}  // namespace

// ---- The shipped scenes ------------------------------------------------------

TEST(SceneFiles, EveryShippedSceneLoads) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator(kSrc + "/scenes")) {
    if (entry.path().extension() != ".json") continue;
    SCOPED_TRACE(entry.path().string());
    Scene s = load_scene(entry.path().string());
    EXPECT_GT(s.triangle_count(), 0u);
    EXPECT_FALSE(s.lights.empty());
    EXPECT_EQ(s.tri_pos.size(), 9 * s.shade.size());
    double pdf_sum = 0.0;
    for (const Light& l : s.lights) pdf_sum += l.select_pdf;
    EXPECT_NEAR(pdf_sum, 1.0, 1e-6);
    for (const TriShade& t : s.shade) {
      EXPECT_GE(t.material, 0);
      EXPECT_LT(t.material, int(s.materials.size()));
      EXPECT_GT(t.area, 0.0f);
    }
    ++count;
  }
  EXPECT_GE(count, 3);
}

TEST(SceneFiles, CornellBox) {
  Scene s = load_scene(kSrc + "/scenes/cornell_box.json");
  // 5 walls and the light as quads, two blocks of 5 quads each.
  EXPECT_EQ(s.triangle_count(), 5u * 2 + 2 + 2 * 10);
  EXPECT_EQ(s.camera.width, 256);
  EXPECT_EQ(s.camera.height, 256);
  EXPECT_NEAR(s.camera.fov_deg, 39.3f, 1e-5f);
  EXPECT_NEAR(s.camera.pos[2], -0.8f, 1e-6f);
  ASSERT_EQ(s.lights.size(), 1u);
  const Light& l = s.lights[0];
  EXPECT_EQ(l.kind, LIGHT_AREA);
  EXPECT_EQ(l.flags, LIGHT_QUAD);  // one rectangle (one spherical rectangle where LIGHT_SPH_RECT is on)
  EXPECT_EQ(l.tri_count, 2);
  EXPECT_NEAR(l.area, 0.130f * 0.105f, 1e-7f);
  const double lum = 0.2126 * 17 + 0.7152 * 12 + 0.0722 * 4;
  EXPECT_NEAR(l.power, M_PI * 0.130 * 0.105 * lum, 1e-5);
  EXPECT_EQ(l.select_pdf, 1.0f);
  ASSERT_EQ(s.emit_tris.size(), 2u);
  EXPECT_NEAR(s.emit_tris[0].cdf, 0.5f, 1e-6f);
  EXPECT_EQ(s.emit_tris[1].cdf, 1.0f);
  // The light faces down, into the box.
  vec3 n = vcross(v3a(s.emit_tris[0].e1), v3a(s.emit_tris[0].e2));
  EXPECT_LT(n.y, 0.0f);
  int lit = 0;
  for (const TriShade& t : s.shade) lit += t.light == 0;
  EXPECT_EQ(lit, 2);
  EXPECT_NEAR(s.bounds_max[1], 0.5488f, 1e-6f);
  EXPECT_NEAR(s.bounds_min[2], 0.0f, 1e-6f);
  EXPECT_EQ(s.features, 0u);
  EXPECT_EQ(s.render_defaults.value("spp", 0), 64);
}

TEST(SceneFiles, CornellQsInvisibleUpwardLight) {
  Scene s = load_scene(kSrc + "/scenes/cornell_qs.json");
  EXPECT_EQ(s.triangle_count(), 5u * 2 + 2 * 10);  // the light is not in the BVH
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_EQ(s.lights[0].flags, LIGHT_INVISIBLE | LIGHT_QUAD);
  ASSERT_EQ(s.emit_tris.size(), 2u);
  for (const EmitTri& e : s.emit_tris) {
    EXPECT_NEAR(e.p0[1], 0.5468f, 1e-6f);
    EXPECT_GT(vcross(v3a(e.e1), v3a(e.e2)).y, 0.0f);  // front faces the ceiling
  }
  for (size_t t = 0; t < s.triangle_count(); ++t) {
    EXPECT_EQ(s.shade[t].light, -1);
    bool at_light_height = true;
    for (int k = 0; k < 3; ++k) at_light_height = at_light_height && std::fabs(s.tri_pos[9 * t + 3 * k + 1] - 0.5468f) < 1e-5f;
    EXPECT_FALSE(at_light_height) << "triangle " << t << " is the invisible light";
  }
  const Material& wall = s.materials[size_t(material_index(s, "wall"))];
  const Material& block = s.materials[size_t(material_index(s, "block"))];
  EXPECT_EQ(wall.kd[0], 0.5f);
  EXPECT_EQ(wall.qs_mask, 0);
  EXPECT_EQ(block.kd[0], 0.5f);
  EXPECT_EQ(block.kd[1], 0.0f);
  EXPECT_EQ(block.ks[1], 0.25f);
  EXPECT_EQ(block.phong_n, 2000.0f);
  EXPECT_EQ(block.qs_mask, QS_LOBE);  // 1.5 deg < 10 deg: quasi-specular
  EXPECT_EQ(s.features, uint32_t(FEAT_LOBE | FEAT_QS));
}

TEST(SceneFiles, GlassSphere) {
  Scene s = load_scene(kSrc + "/scenes/glass_sphere.json");
  EXPECT_EQ(s.triangle_count(), 5u * 2 + 2 + 10 + 20 * 256);  // icosphere level 4
  const Material& glass = s.materials[size_t(material_index(s, "glass"))];
  EXPECT_EQ(glass.spec_kind, SPEC_DIELECTRIC);
  EXPECT_EQ(glass.ior, 1.5f);
  EXPECT_EQ(s.features, uint32_t(FEAT_DIELECTRIC));
}

TEST(SceneFiles, DocumentedExampleLoads) {
  const std::string doc = read_text(kSrc + "/docs/scene-format.md");
  const size_t start = doc.find("```json\n");
  ASSERT_NE(start, std::string::npos);
  const size_t end = doc.find("```", start + 8);
  ASSERT_NE(end, std::string::npos);
  Scene s = load_text(doc.substr(start + 8, end - start - 8));
  EXPECT_EQ(s.lights.size(), 2u);
  EXPECT_EQ(s.triangle_count(), 2u + 12u + 1280u + 2u);
}

// ---- Lights -----------------------------------------------------------------

TEST(SceneLights, SelectionByPower) {
  Scene s = load_text(scene_text(R"({"m": {"diffuse": [0.5, 0.5, 0.5]}})",
                                 std::string("[{\"shape\": \"box\", \"min\": [-1, 0, -1], \"max\": [1, 2, 1], \"material\": \"m\"},") +
                                     R"({"shape": "quad", "center": [0, 1.9, 0], "u": [0.5, 0, 0], "v": [0, 0, 0.25], "material": "m",
                                         "emission": {"radiance": [2, 2, 2], "two_sided": true}}])",
                                 R"(, "lights": [{"type": "point", "position": [0, 1, 0], "intensity": [1, 1, 1]},
                                                 {"type": "directional", "direction": [0, -2, 0], "irradiance": [3, 3, 3]}])"));
  ASSERT_EQ(s.lights.size(), 3u);
  EXPECT_EQ(s.lights[0].kind, LIGHT_AREA);
  EXPECT_EQ(s.lights[0].flags, LIGHT_TWO_SIDED | LIGHT_QUAD);
  EXPECT_NEAR(s.lights[0].power, M_PI * 0.5 * 2.0 * 2.0, 1e-4);  // pi A L, twice
  EXPECT_NEAR(s.lights[1].power, 4.0 * M_PI, 1e-4);
  const double r2 = 1.0 + 1.0 + 1.0;  // half-diagonal of the [-1,1]x[0,2]x[-1,1] bounds, squared
  EXPECT_NEAR(s.lights[2].power, M_PI * r2 * 3.0, 1e-3);
  EXPECT_NEAR(s.lights[2].pos[1], -1.0f, 1e-6f);  // unit direction of travel
  double total = 0;
  for (const Light& l : s.lights) total += l.power;
  for (const Light& l : s.lights) EXPECT_NEAR(l.select_pdf, l.power / total, 1e-6);
  EXPECT_EQ(s.features, uint32_t(FEAT_POINT_LIGHT | FEAT_DIRECTIONAL_LIGHT));
}

TEST(SceneLights, EmitTriCdfByArea) {
  // A mesh light of two triangles of areas 1 and 3.
  Scene s = load_text(scene_text(R"({"m": {"diffuse": [0.5, 0.5, 0.5]}})",
                                 R"([{"shape": "mesh", "material": "m", "vertices": [[0,0,0],[1,0,0],[0,0,2],[3,0,0],[0,0,-2],[0,0,-4]],
                                      "indices": [[0,2,1],[3,5,4]], "emission": {"radiance": [1, 0, 0]}}])"));
  ASSERT_EQ(s.emit_tris.size(), 2u);
  EXPECT_NEAR(s.emit_tris[0].area, 1.0f, 1e-6f);
  EXPECT_NEAR(s.emit_tris[1].area, 3.0f, 1e-6f);
  EXPECT_NEAR(s.emit_tris[0].cdf, 0.25f, 1e-6f);
  EXPECT_EQ(s.emit_tris[1].cdf, 1.0f);
  EXPECT_NEAR(s.lights[0].area, 4.0f, 1e-6f);
  EXPECT_NEAR(s.lights[0].power, M_PI * 4.0 * 0.2126, 1e-4);
}

// ---- Materials ---------------------------------------------------------------

TEST(SceneMaterials, PartsAndSplit) {
  Scene s = load_text(scene_text(
      R"({"m": {"diffuse": [0.5, 0.5, 0.5]},
          "wide": {"lobe": {"albedo": [0.5, 0.5, 0.5], "exponent": 10}},
          "forced": {"diffuse": [0.2, 0.2, 0.2], "lobe": {"albedo": [0.5, 0.5, 0.5], "exponent": 10},
                     "split": {"diffuse": "Fs", "lobe": "Fs"}},
          "narrow_fd": {"lobe": {"albedo": [0.5, 0.5, 0.5], "exponent": 5000}, "split": {"lobe": "Fd"}},
          "chrome": {"mirror": [0.9, 0.9, 0.9], "two_sided": false},
          "check": {"diffuse": {"checker": {"a": [0.1, 0.2, 0.3], "b": [0.6, 0.5, 0.4], "size": 0.05}}}})",
      std::string("[") + kLight + "]"));
  auto mat = [&](const char* n) { return s.materials[size_t(material_index(s, n))]; };
  EXPECT_EQ(mat("m").qs_mask, 0);
  EXPECT_EQ(mat("wide").qs_mask, 0);  // acos(2^-0.1) = 21 deg > 10 deg
  EXPECT_EQ(mat("forced").qs_mask, QS_DIFFUSE | QS_LOBE);
  EXPECT_EQ(mat("narrow_fd").qs_mask, 0);
  EXPECT_EQ(mat("chrome").spec_kind, SPEC_MIRROR);
  EXPECT_EQ(mat("chrome").km[0], 0.9f);
  EXPECT_EQ(mat("chrome").two_sided, 0);
  EXPECT_EQ(mat("m").two_sided, 1);
  EXPECT_EQ(mat("check").tex_kind, TEX_CHECKER);
  EXPECT_EQ(mat("check").kd2[0], 0.6f);
  EXPECT_EQ(mat("check").tex_scale, 0.05f);
  EXPECT_EQ(s.features, uint32_t(FEAT_LOBE | FEAT_QS | FEAT_MIRROR | FEAT_CHECKER));
  EXPECT_NEAR(lobe_half_angle_deg(2000), 1.5082, 1e-3);
}

TEST(SceneMaterials, GlobalAngleCriterion) {
  Scene s = load_text(scene_text(R"({"m": {"lobe": {"albedo": [0.5, 0.5, 0.5], "exponent": 10}}})",
                                 std::string("[") + kLight + "]", R"(, "split": {"max_lobe_angle_deg": 30})"));
  EXPECT_EQ(s.materials[0].qs_mask, QS_LOBE);
}

// The "conductor" material (microfacet.h): Fresnel given by f0 or eta + i k,
// roughness, the smooth case as a mirror, the split by the GGX lobe width.
TEST(SceneMaterials, Conductor) {
  Scene s = load_text(scene_text(
      R"({"m": {"diffuse": [0.5, 0.5, 0.5]},
          "polished": {"conductor": {"f0": [0.9, 0.6, 0.3], "alpha": 0.05}},
          "matte": {"conductor": {"eta": [0.2, 0.4, 1.4], "k": [3.4, 2.4, 1.8], "alpha": 0.3, "specular": [0.5, 0.5, 0.5]}},
          "forced_fd": {"conductor": {"f0": [1, 1, 1], "alpha": 0.01}, "split": {"conductor": "Fd"}},
          "forced_fs": {"conductor": {"f0": [1, 1, 1], "alpha_u": 0.5, "alpha_v": 0.2}, "split": {"conductor": "Fs"}},
          "smooth": {"conductor": {"eta": [0, 0, 0], "k": [1, 1, 1], "specular": [0.8, 0.8, 0.8]}}})",
      std::string("[") + kLight + "]"));
  auto mat = [&](const char* n) { return s.materials[size_t(material_index(s, n))]; };
  EXPECT_EQ(mat("polished").mf_kind, MF_CONDUCTOR_F0);
  EXPECT_EQ(mat("polished").mf_eta[1], 0.6f);
  EXPECT_EQ(mat("polished").ks[0], 1.0f);  // "specular" defaults to 1
  EXPECT_EQ(mat("polished").alpha_u, 0.05f);
  EXPECT_EQ(mat("polished").alpha_v, 0.05f);
  EXPECT_EQ(mat("polished").qs_mask, QS_LOBE);  // 3.7 deg < 10 deg
  EXPECT_EQ(mat("matte").mf_kind, MF_CONDUCTOR);
  EXPECT_EQ(mat("matte").mf_k[0], 3.4f);
  EXPECT_EQ(mat("matte").ks[2], 0.5f);
  EXPECT_EQ(mat("matte").qs_mask, 0);  // 23 deg
  EXPECT_EQ(mat("forced_fd").qs_mask, 0);
  EXPECT_EQ(mat("forced_fs").qs_mask, QS_LOBE);
  EXPECT_EQ(mat("forced_fs").alpha_u, 0.5f);
  EXPECT_EQ(mat("forced_fs").alpha_v, 0.2f);
  EXPECT_EQ(mat("smooth").spec_kind, SPEC_MIRROR);
  EXPECT_EQ(mat("smooth").km[0], 0.8f);
  EXPECT_EQ(mat("smooth").mf_kind, MF_CONDUCTOR);
  EXPECT_EQ(mat("smooth").qs_mask, 0);
  EXPECT_TRUE(s.features & FEAT_MICROFACET);
  EXPECT_TRUE(s.features & FEAT_MIRROR);
  Scene plain = load_text(scene_text(R"({"m": {"diffuse": [0.5, 0.5, 0.5]}})", std::string("[") + kLight + "]"));
  EXPECT_FALSE(plain.features & FEAT_MICROFACET);
}

// The rough dielectric: "dielectric" with "alpha" (or alpha_u / alpha_v) > 0
// is one GGX lobe (MF_DIELECTRIC) that reflects and transmits, classified by
// the conductor's width criterion or by "split": {"dielectric": ...}.
TEST(SceneMaterials, RoughDielectric) {
  Scene s = load_text(scene_text(
      R"({"m": {"diffuse": [0.5, 0.5, 0.5]},
          "frosted": {"dielectric": {"ior": 1.5, "alpha": 0.3}},
          "polished": {"dielectric": {"ior": 1.33, "alpha": 0.02}},
          "brushed": {"dielectric": {"ior": 1.5, "alpha_u": 0.05, "alpha_v": 0.2}, "split": {"dielectric": "Fs"}},
          "forced_fd": {"dielectric": {"ior": 1.5, "alpha": 0.01}, "split": {"dielectric": "Fd"}},
          "smooth": {"dielectric": {"ior": 1.5}}})",
      std::string("[") + kLight + "]"));
  auto mat = [&](const char* n) { return s.materials[size_t(material_index(s, n))]; };
  EXPECT_EQ(mat("frosted").spec_kind, SPEC_DIELECTRIC);
  EXPECT_EQ(mat("frosted").mf_kind, MF_DIELECTRIC);
  EXPECT_EQ(mat("frosted").ior, 1.5f);
  EXPECT_EQ(mat("frosted").alpha_u, 0.3f);
  EXPECT_EQ(mat("frosted").qs_mask, 0);         // 23 deg: Fd
  EXPECT_EQ(mat("polished").qs_mask, QS_LOBE);  // 1.5 deg < 10 deg: Fs
  EXPECT_EQ(mat("brushed").alpha_v, 0.2f);
  EXPECT_EQ(mat("brushed").qs_mask, QS_LOBE);
  EXPECT_EQ(mat("forced_fd").qs_mask, 0);
  EXPECT_EQ(mat("smooth").mf_kind, MF_NONE);
  EXPECT_EQ(mat("smooth").qs_mask, 0);
  EXPECT_TRUE(s.features & FEAT_MICROFACET);
  EXPECT_TRUE(s.features & FEAT_DIELECTRIC);
  EXPECT_TRUE(s.features & FEAT_QS);
  Scene plain = load_text(scene_text(R"({"m": {"diffuse": [0.5, 0.5, 0.5]}, "g": {"dielectric": {"ior": 1.5}}})",
                                     std::string("[") + kLight + "]"));
  EXPECT_FALSE(plain.features & FEAT_MICROFACET);  // the smooth dielectric needs no microfacet code
}

// A material "c" that must be refused: the JSON pointer the error names and a
// phrase of its message ("" when any message will do).
struct BadMaterial { const char* mat; const char* where; const char* says; };

template <size_t N>
void expect_material_errors(const BadMaterial (&cases)[N]) {
  for (const BadMaterial& b : cases) {
    const std::string text =
        scene_text(std::string(R"({"m": {"diffuse": [0.5, 0.5, 0.5]}, "c": )") + b.mat + "}", std::string("[") + kLight + "]");
    try {
      load_text(text);
      ADD_FAILURE() << b.mat << " loaded";
    } catch (const SceneError& e) {
      EXPECT_EQ(e.json_path(), b.where) << b.mat << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find(b.says), std::string::npos) << e.what();
    }
  }
}

TEST(SceneMaterials, RoughDielectricErrorsNameThePlace) {
  using Bad = BadMaterial;
  const Bad cases[] = {
      {R"({"dielectric": {"ior": 1.5, "alpha": 0.1}, "diffuse": [0.5, 0.5, 0.5]})", "/materials/c/dielectric", "on its own"},
      {R"({"dielectric": {"ior": 1.5, "alpha": 0.1, "alpha_u": 0.1}})", "/materials/c/dielectric/alpha", "not both"},
      {R"({"dielectric": {"ior": 1.5, "alpha_v": 0.1}})", "/materials/c/dielectric/alpha_v", "go together"},
      {R"({"dielectric": {"ior": 1.5, "alpha": 2}})", "/materials/c/dielectric/alpha", ""},
      {R"({"dielectric": {"ior": 1.5}, "split": {"dielectric": "Fs"}})", "/materials/c/split/dielectric", "smooth"},
      {R"({"dielectric": {"ior": 1.5, "alpha": 0.1}, "split": {"dielectric": "Fq"}})", "/materials/c/split/dielectric", "Fq"},
      {R"({"dielectric": {"ior": 1.5, "alpha": 0.1}, "split": {"lobe": "Fs"}})", "/materials/c/split/lobe", "lobe"},
      {R"({"dielectric": {"ior": 1.5, "roughness": 0.1}})", "/materials/c/dielectric/roughness", "roughness"},
      {R"({"dielectric": {"ior": 1.00000001, "alpha": 0.1}})", "/materials/c/dielectric/ior", "exceed 1"},
  };
  expect_material_errors(cases);
}

// ggx_half_angle_deg against a bisection of D(theta / 2) = D(0) / 2 in double.
TEST(SceneMaterials, GgxHalfAngle) {
  for (double a : {1e-3, 0.01, 0.05, 0.2, 0.5, 0.7}) {
    auto d = [&](double th) {  // GGX D at half-vector angle th, up to its constant
      double c2 = std::cos(th) * std::cos(th), t2 = std::tan(th) * std::tan(th);
      return 1.0 / (c2 * c2 * (a * a + t2) * (a * a + t2));
    };
    double lo = 0.0, hi = 0.25 * M_PI;
    for (int i = 0; i < 200; ++i) {
      double mid = 0.5 * (lo + hi);
      (d(mid) > 0.5 * d(0.0) ? lo : hi) = mid;
    }
    EXPECT_NEAR(ggx_half_angle_deg(a), 2.0 * lo * 180.0 / M_PI, 1e-6 * (1.0 + ggx_half_angle_deg(a))) << a;
  }
  EXPECT_EQ(ggx_half_angle_deg(0.8), 90.0);
  EXPECT_EQ(ggx_half_angle_deg(1.0), 90.0);
}

// The "plastic" material: Mitsuba's plastic (alpha 0, the coat a mirror) and
// roughplastic (the coat a GGX lobe), with the coat's tables in the texel buffer.
TEST(SceneMaterials, Plastic) {
  Scene s = load_text(scene_text(
      R"({"m": {"diffuse": [0.5, 0.5, 0.5]},
          "rough": {"plastic": {"diffuse": [0.6, 0.3, 0.0], "ior": 1.5, "alpha": 0.05}},
          "matte": {"plastic": {"alpha": 0.4, "nonlinear": true}, "split": {"coat": "Fs"}},
          "smooth": {"plastic": {"diffuse": [0.2, 0.2, 0.2]}}})",
      std::string("[") + kLight + "]"));
  auto mat = [&](const char* n) { return s.materials[size_t(material_index(s, n))]; };
  const Material r = mat("rough"), t = mat("matte"), sm = mat("smooth");
  EXPECT_EQ(r.mf_kind, MF_PLASTIC);
  EXPECT_EQ(r.spec_kind, SPEC_NONE);
  EXPECT_EQ(r.ior, 1.5f);
  EXPECT_EQ(r.kd[0], 0.6f);
  EXPECT_EQ(r.ks[0], 1.0f);
  EXPECT_NEAR(r.mf_dsel, 0.3f, 1e-6f);  // d_mean: Mitsuba's sampling weight (1 - w) / w
  EXPECT_EQ(r.qs_mask, QS_LOBE);        // the coat at 3.7 deg; the base stays Fd
  ASSERT_GE(r.mf_table, 0);
  ASSERT_LE(size_t(r.mf_table + PLASTIC_TABLE_RES), s.texels.size());
  EXPECT_GT(s.texels[size_t(r.mf_table + PLASTIC_TABLE_RES - 1)], 0.9f);  // t(1) = 1 - 0.04
  EXPECT_GT(r.mf_fdr, 0.5f);
  EXPECT_LT(r.mf_fdr, 0.7f);
  EXPECT_EQ(t.kd[1], 0.5f);  // Mitsuba's default base
  EXPECT_EQ(t.ior, 1.49f);
  EXPECT_EQ(t.mf_nonlinear, 1);
  EXPECT_EQ(t.qs_mask, QS_LOBE);  // forced; by the criterion 0.4 would be Fd
  EXPECT_NE(t.mf_table, r.mf_table);
  EXPECT_EQ(sm.spec_kind, SPEC_MIRROR);
  EXPECT_EQ(sm.km[0], 1.0f);
  EXPECT_EQ(sm.mf_table, -1);
  // The Egan-Hilgeman fit at x = 1 / 1.49: -1.4399 x^2 + 0.7099 x + 0.6681 + 0.0636 / x.
  EXPECT_NEAR(sm.mf_fdr, 0.590731f, 2e-6f);
  EXPECT_TRUE(s.features & FEAT_MICROFACET);
}

TEST(SceneMaterials, PlasticErrorsNameThePlace) {
  using Bad = BadMaterial;
  const Bad cases[] = {
      {R"({"plastic": {}, "diffuse": [0.5, 0.5, 0.5]})", "/materials/c/plastic", "on its own"},
      {R"({"plastic": {"alpha_u": 0.1, "alpha_v": 0.2}})", "/materials/c/plastic/alpha_u", "alpha_u"},
      {R"({"plastic": {"ior": 1.0}})", "/materials/c/plastic/ior", "exceed 1"},
      {R"({"plastic": {"diffuse": [2, 0, 0]}})", "/materials/c/plastic/diffuse/0", ""},
      {R"({"plastic": {}, "split": {"coat": "Fd"}})", "/materials/c/split/coat", "smooth"},
      {R"({"plastic": {"alpha": 0.2}, "split": {"diffuse": "Fs"}})", "/materials/c/split/diffuse", "diffuse"},
      {R"({"plastic": {}, "conductor": {"f0": [1, 1, 1]}})", "/materials/c/conductor", "on its own"},
  };
  expect_material_errors(cases);
}

TEST(SceneMaterials, ConductorErrorsNameThePlace) {
  using Bad = BadMaterial;
  const Bad cases[] = {
      {R"({"conductor": {"f0": [1, 1, 1]}, "diffuse": [0.5, 0.5, 0.5]})", "/materials/c/conductor", "on its own"},
      {R"({"conductor": {"f0": [1, 1, 1], "eta": [1, 1, 1], "k": [1, 1, 1]}})", "/materials/c/conductor", "either"},
      {R"({"conductor": {"eta": [1, 1, 1]}})", "/materials/c/conductor", "go together"},
      {R"({"conductor": {"f0": [1, 1, 1], "alpha": 0.1, "alpha_u": 0.1}})", "/materials/c/conductor/alpha", "not both"},
      {R"({"conductor": {"f0": [1, 1, 1], "alpha_u": 0.1}})", "/materials/c/conductor/alpha_u", "go together"},
      {R"({"conductor": {"f0": [1, 1, 1], "alpha_u": 0.1, "alpha_v": 0}})", "/materials/c/conductor/alpha_u", "smooth"},
      {R"({"conductor": {"f0": [1, 1, 1], "alpha": 1.5}})", "/materials/c/conductor/alpha", ""},
      {R"({"conductor": {"f0": [1.2, 1, 1]}})", "/materials/c/conductor/f0/0", ""},
      {R"({"conductor": {"f0": [1, 1, 1]}, "split": {"conductor": "Fs"}})", "/materials/c/split/conductor", "smooth"},
      {R"({"conductor": {"f0": [1, 1, 1], "alpha": 0.1}, "split": {"lobe": "Fs"}})", "/materials/c/split/lobe", "lobe"},
      {R"({"conductor": {"f0": [1, 1, 1], "roughness": 0.1}})", "/materials/c/conductor/roughness", "roughness"},
  };
  expect_material_errors(cases);
}

TEST(SceneMaterials, ImageTextureIsDecodedFromSrgb) {
  const fs::path dir = fs::temp_directory_path() / ("quasar_tex_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string png = (dir / "t.png").string();
  {
    // 2x1 RGB, 8-bit: left (128, 0, 255), right (255, 255, 255).
    const unsigned char px[6] = {128, 0, 255, 255, 255, 255};
    auto out = OIIO::ImageOutput::create(png);
    ASSERT_TRUE(out);
    OIIO::ImageSpec spec(2, 1, 3, OIIO::TypeDesc::UINT8);
    ASSERT_TRUE(out->open(png, spec));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, px));
    out->close();
  }
  Scene s = load_text(scene_text(R"({"m": {"diffuse": {"texture": "t.png"}}, "n": {"diffuse": {"texture": "t.png"}}})",
                                 std::string("[") + kLight + "]"),
                      dir.string());
  ASSERT_EQ(s.textures.size(), 1u);  // shared by both materials
  ASSERT_EQ(s.tex_info.size(), 1u);
  EXPECT_EQ(s.tex_info[0].width, 2);
  EXPECT_EQ(s.tex_info[0].height, 1);
  EXPECT_EQ(s.tex_info[0].offset, 0);
  ASSERT_EQ(s.texels.size(), 6u);
  EXPECT_NEAR(s.texels[0], 0.2158605f, 1e-4f);  // sRGB 128/255 -> linear
  EXPECT_EQ(s.texels[1], 0.0f);
  EXPECT_NEAR(s.texels[2], 1.0f, 1e-6f);
  EXPECT_EQ(s.materials[0].tex_kind, TEX_IMAGE);
  EXPECT_EQ(s.materials[0].tex_index, 0);
  EXPECT_EQ(s.materials[1].tex_index, 0);
  EXPECT_TRUE(s.features & FEAT_TEXTURE_IMAGE);
  fs::remove_all(dir);
}

// ---- Shapes and transforms ------------------------------------------------------

TEST(SceneShapes, BoxTransformAndOutwardFaces) {
  // Unit cube scaled by (2, 1, 1) with a mirror in z (winding must be fixed),
  // turned 90 deg about y, moved up by 1.
  Scene s = load_text(scene_text(R"({"m": {"diffuse": [0.5, 0.5, 0.5]}})",
                                 std::string("[") + kLight + R"(, {"shape": "box", "min": [-0.5, -0.5, -0.5], "max": [0.5, 0.5, 0.5],
        "material": "m", "transform": {"scale": [2, 1, -1], "rotate": [{"axis": [0, 1, 0], "deg": 90}], "translate": [0, 1, 0]}}])"));
  ASSERT_EQ(s.triangle_count(), 2u + 12u);
  float lo[3] = {1e9f, 1e9f, 1e9f}, hi[3] = {-1e9f, -1e9f, -1e9f};
  for (size_t t = 2; t < s.triangle_count(); ++t) {
    vec3 p0 = v3a(&s.tri_pos[9 * t]), p1 = v3a(&s.tri_pos[9 * t + 3]), p2 = v3a(&s.tri_pos[9 * t + 6]);
    vec3 c = vscale(vadd(vadd(p0, p1), p2), 1.0f / 3.0f);
    vec3 n = vcross(vsub(p1, p0), vsub(p2, p0));
    EXPECT_GT(vdot(n, vsub(c, v3(0, 1, 0))), 0.0f) << "face " << t << " points inward";
    for (int a = 0; a < 3; ++a)
      for (int k = 0; k < 3; ++k) {
        lo[a] = std::min(lo[a], s.tri_pos[9 * t + 3 * k + a]);
        hi[a] = std::max(hi[a], s.tri_pos[9 * t + 3 * k + a]);
      }
  }
  // After the rotation the long (x) axis lies along z.
  EXPECT_NEAR(lo[0], -0.5f, 1e-5f);
  EXPECT_NEAR(hi[0], 0.5f, 1e-5f);
  EXPECT_NEAR(lo[1], 0.5f, 1e-5f);
  EXPECT_NEAR(hi[1], 1.5f, 1e-5f);
  EXPECT_NEAR(lo[2], -1.0f, 1e-5f);
  EXPECT_NEAR(hi[2], 1.0f, 1e-5f);
}

TEST(SceneShapes, SensorWithoutTexResWarnsNothing) {
  Scene s = load_text(scene_text(R"({"m": {"diffuse": [0.5, 0.5, 0.5]}})",
                                 std::string("[") + kLight + R"(, {"shape": "sphere", "center": [1, 2, 3], "radius": 0.5,
                                   "material": "m", "sensor": {"transparent": false}, "name": "ball"}])"));
  ASSERT_EQ(s.sensors.size(), 1u);
  EXPECT_TRUE(s.warnings.empty()) << s.warnings[0];
}

TEST(SceneShapes, IcosphereSmoothOutward) {
  Scene s = load_text(scene_text(R"({"m": {"diffuse": [0.5, 0.5, 0.5]}})",
                                 std::string("[") + kLight + R"(, {"shape": "sphere", "center": [1, 2, 3], "radius": 0.5,
                                   "subdivisions": 2, "material": "m", "sensor": {"tex_res": 16}, "name": "ball"}])"));
  ASSERT_EQ(s.triangle_count(), 2u + 320u);
  ASSERT_EQ(s.sensors.size(), 1u);
  EXPECT_EQ(s.sensors[0].name, "ball");
  EXPECT_EQ(s.sensors[0].first_prim, 2);
  EXPECT_EQ(s.sensors[0].prim_count, 320);
  // tex_res is deprecated (it never had an effect): accepted, with a warning
  // that names it by its JSON pointer.
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("/objects/1/sensor/tex_res"), std::string::npos) << s.warnings[0];
  EXPECT_NE(s.warnings[0].find("deprecated"), std::string::npos) << s.warnings[0];
  const vec3 c = v3(1, 2, 3);
  for (size_t t = 2; t < s.triangle_count(); ++t) {
    const TriShade& sh = s.shade[t];
    EXPECT_EQ(sh.flags, TRI_HAS_NORMALS | TRI_HAS_UV);
    vec3 p0 = v3a(&s.tri_pos[9 * t]), p1 = v3a(&s.tri_pos[9 * t + 3]), p2 = v3a(&s.tri_pos[9 * t + 6]);
    EXPECT_NEAR(vlen(vsub(p0, c)), 0.5f, 1e-5f);
    EXPECT_GT(vdot(vcross(vsub(p1, p0), vsub(p2, p0)), vsub(p0, c)), 0.0f);
    EXPECT_NEAR(vdot(v3a(sh.n0), vscale(vsub(p0, c), 2.0f)), 1.0f, 1e-4f);
  }
}

TEST(SceneShapes, MeshFiles) {
  Scene s = load_scene(kData + "good_meshes.json");
  // good_minimal's two quads, the OBJ quad (2), the PLY quad + triangle (3).
  ASSERT_EQ(s.triangle_count(), 4u + 2u + 3u);
  EXPECT_EQ(s.shade[4].flags, TRI_HAS_UV);  // the OBJ has vt
  EXPECT_NEAR(s.tri_pos[9 * 6 + 2], 1.0f, 1e-6f);  // the PLY is translated by z = 1
}

TEST(SceneShapes, DegenerateTrianglesAreDropped) {
  Scene s = load_text(scene_text(R"({"m": {"diffuse": [0.5, 0.5, 0.5]}})",
                                 std::string("[") + kLight + R"(, {"shape": "mesh", "material": "m",
                                   "vertices": [[0,0,0],[1,0,0],[0,1,0],[2,0,0]], "indices": [[0,1,2],[0,1,3]]}])"));
  EXPECT_EQ(s.triangle_count(), 3u);
}

// ---- Mesh readers: hostile PLY and OBJ files (tests/data/fuzz_regressions) ---

namespace {

// Writes `bytes` to a scratch file named `name` and loads it as a mesh; returns
// the MeshFileError's message, or "" when the mesh loaded (its triangle count
// in *tris).
std::string mesh_error(const std::string& name, const std::string& bytes, size_t* tris = nullptr) {
  const fs::path p = fs::temp_directory_path() / ("quasar-test-scene-" + std::to_string(::getpid()) + "-" + name);
  {
    std::ofstream out(p, std::ios::binary);
    out << bytes;
  }
  std::string msg;
  try {
    TriMesh m = load_mesh_file(p.string(), name, size_t(1) << 16);
    if (tris) *tris = m.triangles();
  } catch (const MeshFileError& e) {
    msg = e.what();
  }
  fs::remove(p);
  return msg;
}

const char* kPlyTriHeader =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n";

std::string le32(uint32_t v) { return std::string{char(v), char(v >> 8), char(v >> 16), char(v >> 24)}; }
std::string lef(float f) {
  uint32_t v;
  std::memcpy(&v, &f, 4);
  return le32(v);
}

}  // namespace

TEST(SceneMeshFiles, PlyWithoutEndHeaderIsRefusedNotHung) {
  const std::string msg = load_error_mesh(kSrc + "/tests/data/fuzz_regressions/ply-no-end-header.ply");
  EXPECT_NE(msg.find("ply-no-end-header.ply:9: unknown header line \"end_hea\""), std::string::npos) << msg;
}

TEST(SceneMeshFiles, PlyHeaderIsChecked) {
  size_t tris = 0;
  ASSERT_EQ(mesh_error("ok.ply", std::string(kPlyTriHeader) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", &tris), "");
  EXPECT_EQ(tris, 1u);
  // Ordinary comments are fine.
  std::string crlf = "ply\nformat ascii 1.0\ncomment made by hand\nelement vertex 3\nproperty float x\n"
                     "comment between properties\nproperty float y\nproperty float z\nelement face 1\n"
                     "property list uchar int vertex_indices\ncomment faces\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  EXPECT_EQ(mesh_error("comments.ply", crlf, &tris), "");
  EXPECT_EQ(tris, 1u);
  // Assimp 5.2 misreads \r\n line ends (no triangles), in the header or the
  // data, so they are refused.
  std::string crlf_data = crlf;
  crlf_data.replace(crlf_data.find("1 0 0\n"), 6, "1 0 0\r\n");
  EXPECT_NE(mesh_error("crlf.ply", crlf_data).find("control character 0x0d at byte"), std::string::npos);
  std::string crlf_header = crlf;
  crlf_header.replace(crlf_header.find("element vertex 3\n"), 17, "element vertex 3\r\n");
  EXPECT_NE(mesh_error("crlf.ply", crlf_header).find("crlf.ply:4: control character 0x0d"), std::string::npos);

  struct Bad {
    std::string text, expect;
  };
  const std::string body = "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  auto with = [&](const std::string& from, const std::string& to) {
    std::string h = kPlyTriHeader;
    h.replace(h.find(from), from.size(), to);
    return h + body;
  };
  const Bad bad[] = {
      {with("format ascii 1.0", "format ascii 2.0"), "bad.ply:2: expected \"format ascii 1.0\""},
      {with("element vertex 3", "element vertex 4000000000"), "declares 4000000000 instances"},
      {with("element vertex 3", "element vertex 99999999999"), "is not an integer in [0, 2^32)"},
      {with("property float y", "property float  y"), "bad.ply:5: header fields must be separated by single spaces"},
      {with("property float y", "property quad y"), "unknown property type \"quad\""},
      {with("property list uchar int", "property list float int"), "is not an integer type"},
      {with("element face 1", "element vertex 1"), "element \"vertex\" declared twice"},
      {with("element face 1", "comment vertex 8\nelement face 1"), ""},  // inside a property list: fine
      {with("format ascii 1.0", "format ascii 1.0\ncomment 12 things"), "must not begin with a number"},
      {with("element face 1\n", "element face 1\ncomment x\n"), "bad.ply:8: comment right after an element line"},
      {with("property float z\n", "property float z\nobj_info x\n"), "obj_info after the first element"},
      {with("end_header", "end_header_"), "unknown header line"},
      {with("property float z", "property float z\x01"), "control character 0x01"},
      {std::string(kPlyTriHeader) + "0 0 0\n1 0 0\n0 1 0\n", "element \"face\" declares 1 instances"},
      {std::string(kPlyTriHeader) + "0 0 0\n1 0 0\n0 1 0\n4294967295 0 1 2\n", "too few values on the line"},
      {std::string(kPlyTriHeader) + "0 0 0\n1 0 0\n0 1.5 0\n3 0 1.5 2\n", "\"1.5\" is not a int value"},
      {std::string(kPlyTriHeader) + "0 0 0\n1 0 0\n0 123456789012345678901 0\n3 0 1 2\n", "is not a float value"},
      {std::string(kPlyTriHeader) + "0 0 0\n1 0 0\r0 1 0\n3 0 1 2\n", "control character 0x0d"},
      {std::string(kPlyTriHeader) + "0 0 0\n\n1 0 0\n0 1 0\n3 0 1 2    \n", "too few values"},
  };
  for (const Bad& b : bad) {
    const std::string msg = mesh_error("bad.ply", b.text);
    if (b.expect.empty()) {
      EXPECT_TRUE(msg.empty() || msg.find("PLY header") == std::string::npos) << msg;
    } else {
      EXPECT_NE(msg.find(b.expect), std::string::npos) << "got: " << msg << "\nfor:\n" << b.text;
    }
  }
  // A header longer than 64 KiB.
  std::string longh = "ply\nformat ascii 1.0\n";
  while (longh.size() < 70000) longh += "comment padding padding padding padding padding\n";
  EXPECT_NE(mesh_error("long.ply", longh + (kPlyTriHeader + 21) + body).find("no end_header line in the first 64 KiB"),
            std::string::npos);
}

TEST(SceneMeshFiles, PlyBinaryDataIsChecked) {
  const std::string head =
      "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  std::string verts;
  const float p[9] = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  for (float f : p) verts += lef(f);
  const std::string face = std::string(1, char(3)) + le32(0) + le32(1) + le32(2);
  size_t tris = 0;
  ASSERT_EQ(mesh_error("ok.ply", head + verts + face, &tris), "");
  EXPECT_EQ(tris, 1u);
  EXPECT_NE(mesh_error("short.ply", head + verts + face.substr(0, 9)).find("more than the rest of the file holds"),
            std::string::npos);
  std::string big = head;
  big.replace(big.find("uchar int"), 9, "uint int");
  EXPECT_NE(mesh_error("big.ply", big + verts + le32(0x7fffffff) + le32(0) + le32(1) + le32(2))
                .find("a list of 2147483647 values, more than the rest of the file holds"),
            std::string::npos);
  std::string neg = head;
  neg.replace(neg.find("uchar int"), 9, "char int");
  EXPECT_NE(mesh_error("neg.ply", neg + verts + std::string(1, char(-1)) + le32(0)).find("negative list length"),
            std::string::npos);
  std::string crlf = head;
  crlf.replace(crlf.find("end_header\n"), 11, "end_header\r\n");
  EXPECT_NE(mesh_error("crlf.ply", crlf + verts + face).find("control character 0x0d"), std::string::npos);
  EXPECT_NE(mesh_error("trunc.ply", head + verts.substr(0, 30)).find("declares 3 instances"), std::string::npos);
}

TEST(SceneMeshFiles, ObjSkinWeightsAreIgnored) {
  // tests/data/fuzz_regressions/obj-vw-inf-joint.obj: the vw line is dropped.
  size_t tris = 0;
  const std::string reg = read_text(kSrc + "/tests/data/fuzz_regressions/obj-vw-inf-joint.obj");
  ASSERT_FALSE(reg.empty());
  EXPECT_EQ(mesh_error("vw.obj", reg, &tris), "");
  EXPECT_EQ(tris, 1u);
  EXPECT_EQ(mesh_error("vw2.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n\tvw 0 -1e39 nan 2147483648 0.5\nf 1 2 3\n", &tris), "");
}

TEST(SceneMeshFiles, ObjNumbersAreCheckedAsTinyobjloaderReadsThem) {
  // A lone \r ends a line for tinyobjloader, so the second "line" is a vertex.
  EXPECT_NE(mesh_error("cr.obj", "# c\rv 1e39 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").find("cr.obj:2: vertex 1 (1-based)"),
            std::string::npos);
  // strtod reads 0e500 as 0; tinyobjloader as 0 * inf = NaN.
  EXPECT_NE(mesh_error("e500.obj", "v 0e500 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").find("vertex 1 (1-based) is not finite"),
            std::string::npos);
  // Tokens are split at spaces and tabs only, as tinyobjloader splits them.
  EXPECT_NE(mesh_error("vt.obj", "v 1\v2 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").find("is not a number"), std::string::npos);
}

// ---- Bad input: each gives a SceneError naming the file and the JSON path ------

struct BadCase {
  const char* file;
  const char* path;  // expected in the message after "FILE: "
  const char* text;  // also expected
};

class SceneBadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(SceneBadInput, NamesFileAndPath) {
  const BadCase& c = GetParam();
  const std::string file = kData + c.file;
  const std::string msg = load_error(file);
  EXPECT_EQ(msg.rfind(file, 0), 0u) << msg;  // starts with the file
  EXPECT_NE(msg.find(c.path), std::string::npos) << msg;
  EXPECT_NE(msg.find(c.text), std::string::npos) << msg;
}

INSTANTIATE_TEST_SUITE_P(
    Fixtures, SceneBadInput,
    ::testing::Values(
        BadCase{"syntax_error.json", "syntax_error.json:4:5: ", "JSON syntax error"},
        BadCase{"inf_number.json", "inf_number.json:3:", "overflow"},
        BadCase{"unknown_key.json", ": /camera/fov_deg: ", "unknown key \"fov_deg\""},
        BadCase{"wrong_type.json", ": /camera/fov: ", "expected a number, got a string"},
        BadCase{"unknown_material.json", ": /objects/0/material: ", "unknown material \"whte\""},
        BadCase{"missing_mesh.json", ": /objects/0/file: ", "no_such_mesh.obj: cannot open"},
        BadCase{"nan_vertex_obj.json", ": /objects/0/file: ", "nan_vertex.obj:3: vertex 2 (1-based)"},
        BadCase{"nan_vertex_ply.json", ": /objects/0/file: ", "nan_vertex.ply: vertex 1 (0-based) is not finite"},
        BadCase{"bad_face_obj.json", ": /objects/0/file: ", "bad_face.obj: face 2 (1-based): vertex index 4 out of range"},
        BadCase{"bad_face_ply.json", ": /objects/0/file: ", "bad_face.ply: face 1 (0-based): vertex index 7 out of range"},
        BadCase{"bad_index.json", ": /objects/0/indices/1/2: ", "vertex index 3 out of range"},
        BadCase{"float_overflow.json", ": /objects/0/center/1: ", "not a finite float"},
        BadCase{"empty_scene.json", ": /objects: ", "empty scene"},
        BadCase{"zero_area_emitter.json", ": /objects/1: ", "zero-area emitter"},
        BadCase{"no_light.json", ": /: ", "no light"},
        BadCase{"albedo_range.json", ": /materials/white/diffuse/1: ", "out of range [0, 1]"},
        BadCase{"albedo_sum.json", ": /materials/white: ", "albedo sum 1.1 > 1 in channel G"},
        BadCase{"bad_exponent.json", ": /materials/white/lobe/exponent: ", "out of range [1, 1000000]"},
        BadCase{"bad_ior.json", ": /materials/white/dielectric/ior: ", "out of range"},
        BadCase{"dielectric_mixed.json", ": /materials/white/dielectric: ", "on its own"},
        BadCase{"thin_rough.json", ": /materials/white/dielectric/alpha: ", "a thin dielectric is smooth"},
        BadCase{"bad_shape.json", ": /objects/0/shape: ", "unknown shape \"cone\""},
        BadCase{"bad_light_type.json", ": /lights/0/type: ", "unknown light type \"laser\""},
        BadCase{"too_many_subdivisions.json", ": /objects/0/subdivisions: ", "out of range [0, 6]"},
        BadCase{"huge_resolution.json", ": /camera/resolution/0: ", "out of range [1, 16384]"},
        BadCase{"negative_radiance.json", ": /objects/1/emission/radiance/1: ", "out of range"},
        BadCase{"bad_split.json", ": /materials/white/split/diffuse: ", "expected \"Fd\" or \"Fs\""},
        BadCase{"does_not_exist.json", "does_not_exist.json: ", "cannot open scene file"}),
    [](const ::testing::TestParamInfo<BadCase>& info) {
      std::string n = info.param.file;
      for (char& ch : n)
        if (!std::isalnum((unsigned char)ch)) ch = '_';
      return n;
    });

TEST(SceneErrors, ErrorFieldsAndLineColumn) {
  try {
    load_scene(kData + "syntax_error.json");
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_EQ(e.line(), 4);
    EXPECT_EQ(e.column(), 5);
    EXPECT_EQ(e.json_path(), "");
  }
  try {
    load_scene(kData + "unknown_material.json");
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_EQ(e.json_path(), "/objects/0/material");
    EXPECT_EQ(e.file(), kData + "unknown_material.json");
    EXPECT_EQ(e.line(), 0);
  }
}

TEST(SceneErrors, TriangleLimit) {
  SceneLimits limits;
  limits.max_triangles = 100;
  const std::string text = scene_text(R"({"m": {"diffuse": [0.5, 0.5, 0.5]}})",
                                      std::string("[") + kLight + R"(, {"shape": "sphere", "radius": 1, "subdivisions": 2, "material": "m"}])");
  try {
    load_scene_from_string(text, "limit.json", "", limits);
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("limit.json: /objects/1"), std::string::npos) << e.what();
  }
}

TEST(SceneErrors, DeepRenderBlockIsRefused) {
  // Copying a JSON tree recurses; a deep "render" block must not overflow the stack.
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  const std::string text = scene_text(R"({"m": {"diffuse": [0.5, 0.5, 0.5]}})", std::string("[") + kLight + "]",
                                      R"(, "render": {"x": )" + deep + "}");
  try {
    load_text(text);
    FAIL();
  } catch (const SceneError& e) {
    EXPECT_EQ(e.json_path(), "/render");
  }
}

// Truncations and random byte edits of a real scene either load or raise a
// SceneError: nothing else escapes (the fuzzer will push much harder).
TEST(SceneErrors, MutatedInputNeverEscapes) {
  const std::string text = read_text(kSrc + "/scenes/cornell_box.json");
  ASSERT_FALSE(text.empty());
  std::mt19937 rng(12345);
  const char kBytes[] = "{}[]\",:0123456789.-e \ntruefalsnl\\";
  int errors = 0;
  for (int i = 0; i < 400; ++i) {
    std::string t = text;
    if (i % 4 == 0) {
      t.resize(rng() % t.size());
    } else {
      for (int k = 0; k < 1 + i % 3; ++k) t[rng() % t.size()] = kBytes[rng() % (sizeof kBytes - 1)];
    }
    try {
      load_scene_from_string(t, "mutated.json", kSrc + "/scenes");
    } catch (const SceneError& e) {
      ++errors;
      EXPECT_EQ(std::string(e.what()).rfind("mutated.json", 0), 0u) << e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "mutation " << i << " escaped as " << e.what();
    }
  }
  EXPECT_GT(errors, 100);
}
