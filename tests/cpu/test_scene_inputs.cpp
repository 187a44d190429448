// test_scene_inputs.cpp: scene inputs that are not what they claim (issue 14,
// items 4 to 6): paths naming a folder, a device or a FIFO; duplicate JSON
// keys; mesh and texture paths outside the scene's folder under
// SceneLimits::confine_paths; an OBJ face index that overflows an int; and
// triangles too large for float arithmetic (areas and normals in double).
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "scene/mesh_io.h"
#include "scene/scene.h"

namespace fs = std::filesystem;
using namespace quasar;

namespace {

// A scratch folder per test, removed when the test passes.
struct Scratch {
  fs::path dir;
  Scratch() {
    dir = fs::temp_directory_path() /
          ("quasar_inputs_" + std::to_string(::getpid()) + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Scratch() {
    if (!::testing::Test::HasFailure()) fs::remove_all(dir);
  }
  std::string write(const std::string& name, const std::string& text) const {
    fs::create_directories((dir / name).parent_path());
    std::ofstream(dir / name) << text;
    return (dir / name).string();
  }
};

const char* kTriangleObj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

// A scene of one light and `objects` (JSON text of further objects), with an
// optional "materials" body.
std::string scene_text(const std::string& objects, const std::string& materials = R"("m": {"diffuse": [0.5, 0.5, 0.5]})") {
  return R"({"camera": {"position": [0, 0, 5], "look_at": [0, 0, 0]},
  "materials": {)" + materials + R"(},
  "objects": [{"shape": "quad", "center": [0, 0, 0], "u": [1, 0, 0], "v": [0, 1, 0], "material": "m"})" +
         (objects.empty() ? "" : ", " + objects) + R"(],
  "lights": [{"type": "point", "position": [0, 0, 3], "intensity": [1, 1, 1]}]})";
}

std::string load_error(const std::string& path, SceneLimits limits = {}) {
  try {
    load_scene(path, limits);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "(loaded)";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST(SceneInputs, FolderDeviceAndFifoAreRefusedBeforeReading) {
  Scratch s;
  fs::create_directories(s.dir / "folder.obj");
  ASSERT_EQ(::mkfifo((s.dir / "pipe.obj").c_str(), 0644), 0);
  ASSERT_EQ(::mkfifo((s.dir / "pipe.png").c_str(), 0644), 0);
  fs::create_symlink("/dev/zero", s.dir / "zero.obj");
  fs::create_symlink("/dev/zero", s.dir / "zero.png");
  auto mesh_scene = [&](const std::string& file) {
    return s.write("mesh_" + file + ".json", scene_text(R"({"shape": "mesh", "file": ")" + file + R"(", "material": "m"})"));
  };
  auto texture_scene = [&](const std::string& file) {
    return s.write("tex_" + file + ".json", scene_text("", R"("m": {"diffuse": {"texture": ")" + file + R"("}})"));
  };
  // Each of these blocked or spun forever before the check (a FIFO blocks in
  // open, /dev/zero is read without end).
  std::string e = load_error(mesh_scene("folder.obj"));
  EXPECT_TRUE(contains(e, "/objects/1/file: folder.obj: is a folder, not a file")) << e;
  e = load_error(mesh_scene("pipe.obj"));
  EXPECT_TRUE(contains(e, "/objects/1/file: pipe.obj: is a device, a FIFO or a socket, not a file")) << e;
  e = load_error(mesh_scene("zero.obj"));
  EXPECT_TRUE(contains(e, "zero.obj: is a device, a FIFO or a socket, not a file")) << e;
  e = load_error(texture_scene("zero.png"));
  EXPECT_TRUE(contains(e, "/materials/m/diffuse/texture: image")) << e;
  EXPECT_TRUE(contains(e, "zero.png\" is a device, a FIFO or a socket, not a file")) << e;
  e = load_error(texture_scene("pipe.png"));
  EXPECT_TRUE(contains(e, "pipe.png\" is a device, a FIFO or a socket, not a file")) << e;
  // The scene itself given as a folder.
  e = load_error(s.dir.string());
  EXPECT_TRUE(contains(e, "the scene is a folder, not a file")) << e;
  // A good mesh still loads (the checks can pass).
  s.write("good.obj", kTriangleObj);
  EXPECT_EQ(load_error(mesh_scene("good.obj")), "(loaded)");
}

TEST(SceneInputs, DuplicateKeysAreErrors) {
  Scratch s;
  std::string text = scene_text(R"({"shape": "quad", "center": [0, 0, -1], "u": [1, 0, 0], "v": [0, 1, 0],
                                    "material": "m", "material": "m"})");
  std::string e = load_error(s.write("dup_object.json", text));
  EXPECT_TRUE(contains(e, ": /objects/1: duplicate key \"material\"")) << e;
  // At the root, and inside an array of objects after a scalar array.
  e = load_error(s.write("dup_root.json", R"({"description": "a", "description": "b",)" + scene_text("").substr(1)));
  EXPECT_TRUE(contains(e, ": /: duplicate key \"description\"")) << e;
  e = load_error(s.write("dup_material.json", scene_text("", R"("m": {"diffuse": [1, 1, 1], "diffuse": [0.5, 0.5, 0.5]})")));
  EXPECT_TRUE(contains(e, ": /materials/m: duplicate key \"diffuse\"")) << e;
  // The same key in two different objects is fine.
  EXPECT_EQ(load_error(s.write("ok.json", scene_text(""))), "(loaded)");
}

TEST(SceneInputs, ConfinePathsRefusesFilesOutsideTheSceneFolder) {
  Scratch s;
  s.write("outside.obj", kTriangleObj);
  s.write("scenes/inside.obj", kTriangleObj);
  fs::create_symlink(s.dir / "outside.obj", s.dir / "scenes" / "link.obj");
  auto scene = [&](const std::string& file) {
    return s.write("scenes/" + fs::path(file).filename().string() + ".json",
                   scene_text(R"({"shape": "mesh", "file": ")" + file + R"(", "material": "m"})"));
  };
  SceneLimits confined;
  confined.confine_paths = true;
  const std::string up = scene("../outside.obj"), abs = scene((s.dir / "outside.obj").string()),
                    link = scene("link.obj"), in = scene("inside.obj");
  EXPECT_EQ(load_error(up), "(loaded)");  // allowed without the setting
  for (const std::string& p : {up, abs, link}) {
    std::string e = load_error(p, confined);
    EXPECT_TRUE(contains(e, "/objects/1/file: ")) << e;
    EXPECT_TRUE(contains(e, "is outside the scene's folder")) << e;
  }
  EXPECT_EQ(load_error(in, confined), "(loaded)");
}

TEST(SceneInputs, ObjFaceIndexOverflowPrintsTheFilesNumber) {
  Scratch s;
  std::string obj = s.write("big.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4294967298\n");
  try {
    load_mesh_file(obj, "big.obj", 1000);
    FAIL() << "loaded";
  } catch (const MeshFileError& e) {
    // 4294967298 wrapped to 2 in tinyobjloader's int: the file's number is shown.
    EXPECT_TRUE(contains(e.what(), "big.obj:4: face 1 (1-based): vertex index 4294967298 out of range")) << e.what();
  }
  obj = s.write("big_vt.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/99999999999999999999 3/1\n");
  try {
    load_mesh_file(obj, "big_vt.obj", 1000);
    FAIL() << "loaded";
  } catch (const MeshFileError& e) {
    EXPECT_TRUE(contains(e.what(), "texture coordinate index 99999999999999999999 out of range")) << e.what();
  }
}

TEST(SceneInputs, HugeTrianglesKeepTheirAreaAndNormal) {
  Scratch s;
  // A 1e10 m triangle (dropped as non-finite area in float) and a quad of
  // half-size 5e9 m.
  std::string text = scene_text(R"({"shape": "mesh", "vertices": [[0, 0, -1], [1e10, 0, -1], [0, 1e10, -1]],
      "indices": [[0, 1, 2]], "material": "m"},
      {"shape": "quad", "center": [0, 0, -2], "u": [5e9, 0, 0], "v": [0, 5e9, 0], "material": "m"})");
  Scene sc = load_scene(s.write("huge.json", text));
  ASSERT_EQ(sc.shade.size(), 2u + 1u + 2u);
  const TriShade& t = sc.shade[2];
  EXPECT_NEAR(t.area / 5e19, 1.0, 1e-6);
  EXPECT_NEAR(t.n0[2], 1.0, 1e-6);
  for (size_t k = 3; k < 5; ++k) EXPECT_NEAR(sc.shade[k].area / 5e19, 1.0, 1e-6) << k;
}

// Where float32 cannot resolve a scene, it is said at load time. A ground
// quad of half-size 1e7 m or 1e9 m under a 1 m sphere is resolved (flat along
// y: tests/render/test_extremes.cpp, Extremes.HugeGroundPlaneKeepsTheShadow):
// nothing is said. The same quad tilted by 0.1 places its plane near the
// sphere only to ulps of 1e7, and a 1 m sphere at x = 1e7 is itself resolved
// to about 1 m: both are said. The 1e2 m quad, and every shipped scene, say nothing.
TEST(SceneInputs, SceneBeyondFloatPrecisionIsSaidAtLoadTime) {
  Scratch s;
  auto ground = [&](const std::string& name, const std::string& u, const std::string& centre) {
    return load_scene(s.write("ground" + name + ".json", R"({
      "camera": {"position": [0, 3, -4], "look_at": [0, 0.5, 0]},
      "materials": {"grey": {"diffuse": [0.5, 0.5, 0.5]}},
      "objects": [{"shape": "quad", "center": [0, 0, 0], "u": [)" + u + R"(], "v": [0, 0, 1e7], "material": "grey"},
                  {"shape": "sphere", "center": [)" + centre + R"(], "radius": 1, "material": "grey"}],
      "lights": [{"type": "point", "position": [0.5, 6, 0.3], "intensity": [20, 20, 20]}]})"));
  };
  EXPECT_TRUE(ground("1e7", "1e7, 0, 0", "0, 1, 0").warnings.empty());
  EXPECT_TRUE(ground("1e9", "1e9, 0, 0", "0, 1, 0").warnings.empty());
  EXPECT_TRUE(ground("1e2", "1e2, 0, 0", "0, 1, 0").warnings.empty());
  Scene tilted = ground("tilted", "1e7, 1e6, 0", "0, 1, 0");
  ASSERT_EQ(tilted.warnings.size(), 1u);
  EXPECT_TRUE(contains(tilted.warnings[0], "/objects/1 is 2 across, but /objects/0 reaches coordinate 1e+07 with "
                                           "triangles not flat along an axis")) << tilted.warnings[0];
  EXPECT_TRUE(contains(tilted.warnings[0], "float32 resolves about 1.192093")) << tilted.warnings[0];
  Scene away = ground("away", "1e7, 0, 0", "1e7, 1, 0");
  ASSERT_EQ(away.warnings.size(), 1u);
  EXPECT_TRUE(contains(away.warnings[0], "/objects/1 is 2 across at coordinate 1e+07")) << away.warnings[0];
  for (const auto& f : fs::directory_iterator(std::string(QUASAR_SOURCE_DIR) + "/scenes"))
    if (f.path().extension() == ".json") {
      Scene sc = load_scene(f.path().string());
      EXPECT_TRUE(sc.warnings.empty()) << f.path() << ": " << sc.warnings[0];
    }
}
