// Embedded glTF images (host/scene/import_gltf.cpp, Importer::embedded_image;
// texture_io.cpp, decode_image_texture): tests/data/gltf/textured.glb
// (Blender 3.4, scripts/make-gltf.py textured: a PNG on the floor, a JPEG on
// the back wall, both in the binary buffer) loads the same texel buffers as
// tests/data/gltf/textured.gltf, the same scene with the images as files;
// a data: URI image too; a corrupt or non-image embedded image is an error
// naming its glTF place.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scene/import_gltf.h"
#include "scene/scene.h"

namespace {

using nlohmann::json;
using quasar::Scene;
using quasar::SceneError;
namespace fs = std::filesystem;

const std::string kDir = std::string(QUASAR_SOURCE_DIR) + "/tests/data/gltf/";

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string base64(const std::string& s) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < s.size(); i += 3) {
    const unsigned v = (unsigned char)s[i] << 16 | (unsigned char)s[i + 1] << 8 | (unsigned char)s[i + 2];
    out += {k[v >> 18], k[(v >> 12) & 63], k[(v >> 6) & 63], k[v & 63]};
  }
  if (i + 1 == s.size()) {
    const unsigned v = (unsigned char)s[i] << 16;
    out += {k[v >> 18], k[(v >> 12) & 63], '=', '='};
  } else if (i + 2 == s.size()) {
    const unsigned v = (unsigned char)s[i] << 16 | (unsigned char)s[i + 1] << 8;
    out += {k[v >> 18], k[(v >> 12) & 63], k[(v >> 6) & 63], '='};
  }
  return out;
}

// The textured materials of a loaded scene, in name order, with their texels.
struct Textured {
  std::string material;
  int width, height;
  std::vector<float> texels;
};

std::vector<Textured> textured(const Scene& s) {
  std::vector<Textured> out;
  for (size_t i = 0; i < s.materials.size(); ++i) {
    const Material& m = s.materials[i];
    if (m.tex_kind != TEX_IMAGE) continue;
    const TextureInfo& ti = s.tex_info[size_t(m.tex_index)];
    const float* t = s.texels.data() + ti.offset;
    out.push_back({s.material_names[i], ti.width, ti.height, std::vector<float>(t, t + 3 * ti.width * ti.height)});
  }
  std::sort(out.begin(), out.end(), [](const Textured& a, const Textured& b) { return a.material < b.material; });
  return out;
}

void expect_same_textures(const Scene& got, const Scene& want, const std::string& what) {
  const std::vector<Textured> g = textured(got), w = textured(want);
  ASSERT_EQ(g.size(), 2u) << what;
  ASSERT_EQ(w.size(), 2u);
  for (size_t i = 0; i < g.size(); ++i) {
    EXPECT_EQ(g[i].material, w[i].material) << what;
    EXPECT_EQ(g[i].width, w[i].width) << what << " " << g[i].material;
    EXPECT_EQ(g[i].height, w[i].height) << what << " " << g[i].material;
    EXPECT_TRUE(g[i].texels == w[i].texels) << what << " " << g[i].material << ": texels differ";
  }
}

// The SceneError loading `path` raises; its JSON place in *where.
std::string load_error(const std::string& path, std::string* where) {
  try {
    quasar::load_scene(path);
  } catch (const SceneError& e) {
    *where = e.json_path();
    return e.what();
  }
  ADD_FAILURE() << path << " loaded";
  return "";
}

struct TempDir {
  fs::path dir;
  TempDir() {
    dir = fs::temp_directory_path() /
          ("quasar_gltf_tex_" + std::to_string(::getpid()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir);
  }
  ~TempDir() { fs::remove_all(dir); }
  std::string operator/(const std::string& f) const { return (dir / f).string(); }
};

}  // namespace

TEST(GltfTextures, EmbeddedPngAndJpegLoadAsTheirFiles) {
  const Scene glb = quasar::load_scene(kDir + "textured.glb");
  const Scene files = quasar::load_scene(kDir + "textured.gltf");
  expect_same_textures(glb, files, "textured.glb");
  const std::vector<Textured> t = textured(glb);
  EXPECT_EQ(t[0].material, "floor_png");
  EXPECT_EQ(t[0].width, 8);
  EXPECT_EQ(t[1].material, "wall_jpeg");
  EXPECT_EQ(t[1].width, 16);
  // The checker's two colours (sRGB 0.8 0.2 0.1 decoded to linear), not a constant.
  float lo = 1, hi = 0;
  for (size_t i = 0; i < t[0].texels.size(); i += 3) {
    lo = std::min(lo, t[0].texels[i]);
    hi = std::max(hi, t[0].texels[i]);
  }
  EXPECT_NEAR(hi, 0.6038f, 2e-3f);  // sRGB 204/255
  EXPECT_LT(lo, 0.02f);
  for (const std::string& w : glb.warnings) EXPECT_EQ(w.find("image"), std::string::npos) << w;
}

TEST(GltfTextures, DataUriImage) {
  // textured.gltf with the PNG as a data: URI (and the JPEG still a file).
  json g = json::parse(read_bytes(kDir + "textured.gltf"));
  ASSERT_EQ(g["images"][0]["uri"], "checker.png");
  g["images"][0]["uri"] = "data:image/png;base64," + base64(read_bytes(kDir + "checker.png"));
  quasar::GltfImport imp = quasar::import_gltf_from_string(g.dump(), kDir + "data_uri.gltf", kDir);
  ASSERT_EQ(imp.images.size(), 1u);
  const Scene s = quasar::load_scene_from_string(imp.scene.dump(), kDir + "data_uri.gltf", kDir, {}, &imp.images);
  expect_same_textures(s, quasar::load_scene(kDir + "textured.gltf"), "data: URI");
}

TEST(GltfTextures, CorruptEmbeddedImageNamesItsPlace) {
  TempDir tmp;
  // The PNG inside textured.glb with its pixel data overwritten.
  std::string glb = read_bytes(kDir + "textured.glb");
  const std::string png = read_bytes(kDir + "checker.png");
  const size_t at = glb.find(png.substr(0, 16));
  ASSERT_NE(at, std::string::npos);
  const size_t idat = glb.find("IDAT", at);
  ASSERT_NE(idat, std::string::npos);
  for (size_t i = idat + 4; i < idat + 20; ++i) glb[i] = char(0x5a);
  std::ofstream(tmp / "bad.glb", std::ios::binary) << glb;
  std::string where;
  std::string msg = load_error(tmp / "bad.glb", &where);
  EXPECT_EQ(where, "/images/0") << msg;
  EXPECT_NE(msg.find(tmp / "bad.glb"), std::string::npos) << msg;
  EXPECT_NE(msg.find("embedded image (in bufferView 4)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("png image"), std::string::npos) << msg;

  // Not an image at all, in a data: URI.
  json g = json::parse(read_bytes(kDir + "textured.gltf"));
  g["images"][1]["uri"] = "data:image/jpeg;base64," + base64("this is no JPEG");
  g["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(read_bytes(kDir + "textured.bin"));
  g["images"][0]["uri"] = "data:image/png;base64," + base64(read_bytes(kDir + "checker.png"));
  std::ofstream(tmp / "bad.gltf") << g.dump();
  msg = load_error(tmp / "bad.gltf", &where);
  EXPECT_EQ(where, "/images/1") << msg;
  EXPECT_NE(msg.find("embedded image (in a data: URI): not a PNG or JPEG image (15 bytes)"), std::string::npos) << msg;
}

TEST(GltfTextures, EmbeddedKeyOnlyInImportedScenes) {
  const std::string text = R"({"camera": {"position": [0, 1, -3], "look_at": [0, 1, 0]},
    "materials": {"m": {"diffuse": {"texture": {"embedded": 0}}}},
    "objects": [{"shape": "quad", "center": [0, 2, 0], "u": [0.5, 0, 0], "v": [0, 0, 0.5],
                 "emission": {"radiance": [1, 1, 1]}, "material": "m"}]})";
  try {
    quasar::load_scene_from_string(text, "inline.json", "");
    ADD_FAILURE() << "loaded";
  } catch (const SceneError& e) {
    EXPECT_EQ(e.json_path(), "/materials/m/diffuse/texture") << e.what();
    EXPECT_NE(std::string(e.what()).find("this scene has none"), std::string::npos) << e.what();
  }
}
