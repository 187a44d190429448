// test_gltf_import.cpp: the glTF 2.0 importer (host/scene/import_gltf.cpp):
// the Quasar document it makes from small hand-written glTF files (node
// transforms, winding, primitives, materials, lights, cameras, errors at the
// glTF place) and from the Blender 3.4 export tests/data/gltf/room.glb, whose
// values are known from scripts/make-gltf.py and room_twin.json.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "scene/import_gltf.h"
#include "scene/scene.h"

namespace fs = std::filesystem;
using json = nlohmann::json;
using namespace quasar;

namespace {

const fs::path kData = fs::path(QUASAR_SOURCE_DIR) / "tests/data/gltf";

std::string base64(const std::vector<unsigned char>& b) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < b.size(); i += 3) {
    unsigned v = unsigned(b[i]) << 16 | (i + 1 < b.size() ? unsigned(b[i + 1]) << 8 : 0u) |
                 (i + 2 < b.size() ? unsigned(b[i + 2]) : 0u);
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += i + 1 < b.size() ? t[(v >> 6) & 63] : '=';
    out += i + 2 < b.size() ? t[v & 63] : '=';
  }
  return out;
}

template <class T>
void put(std::vector<unsigned char>& b, const std::vector<T>& v) {
  const size_t at = b.size();
  b.resize(at + v.size() * sizeof(T));
  std::memcpy(b.data() + at, v.data(), v.size() * sizeof(T));
}

// A unit square in z = 0 (facing +z): positions, normals, uvs, ushort indices;
// one node, one mesh, one material (white, metallic 0, Specular 0: Lambert).
json square_gltf() {
  std::vector<unsigned char> b;
  put<float>(b, {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0});
  put<float>(b, {0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1});
  put<float>(b, {0, 0, 1, 0, 1, 1, 0, 1});
  put<uint16_t>(b, {0, 1, 2, 0, 2, 3});
  b.resize(b.size() + 2);  // 4-byte alignment
  json g;
  g["asset"] = {{"version", "2.0"}};
  g["buffers"] = {{{"byteLength", b.size()}, {"uri", "data:application/octet-stream;base64," + base64(b)}}};
  g["bufferViews"] = {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 48}},
                      {{"buffer", 0}, {"byteOffset", 48}, {"byteLength", 48}},
                      {{"buffer", 0}, {"byteOffset", 96}, {"byteLength", 32}},
                      {{"buffer", 0}, {"byteOffset", 128}, {"byteLength", 12}}};
  g["accessors"] = {
      {{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}, {"min", {0, 0, 0}}, {"max", {1, 1, 0}}},
      {{"bufferView", 1}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}},
      {{"bufferView", 2}, {"componentType", 5126}, {"count", 4}, {"type", "VEC2"}},
      {{"bufferView", 3}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}}};
  g["meshes"] = {{{"primitives",
                   {{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}, {"TEXCOORD_0", 2}}}, {"indices", 3}, {"material", 0}}}}}};
  g["materials"] = {{{"name", "white"},
                     {"pbrMetallicRoughness", {{"baseColorFactor", {0.7, 0.6, 0.5, 1}}, {"metallicFactor", 0}}},
                     {"extensions", {{"KHR_materials_specular", {{"specularFactor", 0}}}}}}};
  g["nodes"] = {{{"mesh", 0}, {"name", "square"}}};
  g["scenes"] = {{{"nodes", {0}}}};
  g["scene"] = 0;
  return g;
}

GltfImport import_doc(const json& g, const GltfImportOptions& opt = {}) {
  return import_gltf_from_string(g.dump(), "test.gltf", "", opt);
}

// The SceneError message of importing `g`, "" if none.
std::string import_error(const json& g, const GltfImportOptions& opt = {}) {
  try {
    import_doc(g, opt);
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

bool has_warning(const GltfImport& imp, const std::string& part) {
  for (const std::string& w : imp.warnings)
    if (w.find(part) != std::string::npos) return true;
  return false;
}

void expect_vec(const json& v, double x, double y, double z, double tol = 1e-6) {
  ASSERT_EQ(v.size(), 3u) << v;
  EXPECT_NEAR(v[0].get<double>(), x, tol) << v;
  EXPECT_NEAR(v[1].get<double>(), y, tol) << v;
  EXPECT_NEAR(v[2].get<double>(), z, tol) << v;
}

// The normal of triangle t of object o from its positions (right hand).
std::array<double, 3> face_normal(const json& o, size_t t) {
  const json& i = o["indices"][t];
  auto p = [&](int k) {
    const json& v = o["vertices"][i[k].get<size_t>()];
    return std::array<double, 3>{v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
  };
  auto a = p(0), b = p(1), c = p(2);
  double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  return {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
}

}  // namespace

TEST(GltfImport, SquareGeometryNormalsUvs) {
  GltfImport imp = import_doc(square_gltf());
  const json& o = imp.scene["objects"][0];
  EXPECT_EQ(o["shape"], "mesh");
  EXPECT_EQ(o["name"], "square");
  ASSERT_EQ(o["vertices"].size(), 4u);
  ASSERT_EQ(o["indices"].size(), 2u);
  expect_vec(o["vertices"][2], 1, 1, 0);
  expect_vec(o["normals"][0], 0, 0, 1);
  // glTF's v runs down the image; Quasar's up.
  EXPECT_DOUBLE_EQ(o["uvs"][0][1].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(o["uvs"][2][1].get<double>(), 0.0);
  EXPECT_EQ(o["material"], "white");
  EXPECT_EQ(imp.scene["materials"]["white"], json::parse(R"({"diffuse": [0.7, 0.6, 0.5], "two_sided": false})"));
  EXPECT_GT(face_normal(o, 0)[2], 0);
  // No camera in the file: one is made, and said.
  EXPECT_TRUE(imp.scene.contains("camera"));
  EXPECT_TRUE(has_warning(imp, "no camera"));
}

TEST(GltfImport, HierarchyComposesMatrixAndTrs) {
  json g = square_gltf();
  // Parent: a column-major matrix translating by (10, 0, 0) and scaling x by 2.
  // Child: TRS with a 90 degree rotation about +z, then translation (0, 0, 5).
  const double s = std::sqrt(0.5);
  g["nodes"] = {{{"name", "parent"}, {"matrix", {2, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 10, 0, 0, 1}}, {"children", {1}}},
                {{"name", "child"}, {"mesh", 0}, {"rotation", {0, 0, s, s}}, {"translation", {0, 0, 5}}}};
  GltfImport imp = import_doc(g);
  const json& o = imp.scene["objects"][0];
  // (1, 0, 0): rotated to (0, 1, 0), +(0, 0, 5), then x * 2 + 10.
  expect_vec(o["vertices"][1], 10, 1, 5);
  // (1, 1, 0) -> (-1, 1, 0) -> (-1, 1, 5) -> (8, 1, 5).
  expect_vec(o["vertices"][2], 8, 1, 5);
  expect_vec(o["normals"][0], 0, 0, 1);
}

TEST(GltfImport, NormalsUseTheInverseTranspose) {
  json g = square_gltf();
  // A parent scaling x by 4 over a child turned 45 degrees about +y: the
  // normal (0, 0, 1) becomes (s, 0, s) then, by the inverse transpose,
  // ~ (s / 4, 0, s); the transform itself would give (4 s, 0, s), not
  // perpendicular to the square.
  const double s8 = std::sin(M_PI / 8), c8 = std::cos(M_PI / 8);
  g["nodes"] = {{{"name", "parent"}, {"scale", {4, 1, 1}}, {"children", {1}}},
                {{"name", "child"}, {"mesh", 0}, {"rotation", {0, s8, 0, c8}}}};
  GltfImport imp = import_doc(g);
  const json& o = imp.scene["objects"][0];
  const double l = std::sqrt(1.0 / 16 + 1);
  expect_vec(o["normals"][0], 0.25 / l, 0, 1 / l);
  const double s = std::sqrt(0.5);
  expect_vec(o["vertices"][1], 4 * s, 0, -s);
}

TEST(GltfImport, MirroringTransformKeepsTheFrontSide) {
  json g = square_gltf();
  g["nodes"][0]["scale"] = {-1, 1, 1};
  GltfImport imp = import_doc(g);
  const json& o = imp.scene["objects"][0];
  // The mirrored square still faces +z (its normals and its winding agree).
  expect_vec(o["normals"][0], 0, 0, 1);
  EXPECT_GT(face_normal(o, 0)[2], 0);
  EXPECT_GT(face_normal(o, 1)[2], 0);
}

TEST(GltfImport, NonIndexedAndOtherModes) {
  json g = square_gltf();
  json prim = g["meshes"][0]["primitives"][0];
  prim.erase("indices");  // four vertices, not a multiple of 3
  g["meshes"][0]["primitives"] = {prim};
  EXPECT_NE(import_error(g).find("/meshes/0/primitives/0: 4 indices are not a multiple of 3"), std::string::npos)
      << import_error(g);
  g["accessors"][0]["count"] = 3;
  g["accessors"][1]["count"] = 3;
  g["accessors"][2]["count"] = 3;
  GltfImport imp = import_doc(g);
  EXPECT_EQ(imp.scene["objects"][0]["indices"], json::parse("[[0, 1, 2]]"));
  // A LINES primitive is skipped with a warning naming it; the triangles stay.
  json lines = prim;
  lines["mode"] = 1;
  g["meshes"][0]["primitives"].push_back(lines);
  imp = import_doc(g);
  EXPECT_EQ(imp.scene["objects"].size(), 1u);
  EXPECT_TRUE(has_warning(imp, "TRIANGLES mode skipped (/meshes/0/primitives/1/mode)")) << imp.warnings[0];
}

TEST(GltfImport, BadDataIsRefusedAtItsPlace) {
  json g = square_gltf();
  g["accessors"][3]["count"] = 9;  // reads past its bufferView
  EXPECT_NE(import_error(g).find("test.gltf: /accessors/3: reads 18 bytes of a bufferView of 12"), std::string::npos)
      << import_error(g);
  g = square_gltf();
  g["accessors"][0]["count"] = 3;  // index 3 now out of range
  g["accessors"][1]["count"] = 3;
  g["accessors"][2]["count"] = 3;
  EXPECT_NE(import_error(g).find("/meshes/0/primitives/0/indices: index 3 (element 5) is out of range"),
            std::string::npos)
      << import_error(g);
  g = square_gltf();
  g["extensionsRequired"] = {"KHR_draco_mesh_compression"};
  g["extensionsUsed"] = {"KHR_draco_mesh_compression"};
  EXPECT_NE(import_error(g).find("/extensionsRequired/0: required extension KHR_draco_mesh_compression"),
            std::string::npos)
      << import_error(g);
  g = square_gltf();
  g["nodes"][0]["children"] = {0};  // a cycle
  EXPECT_NE(import_error(g).find("/nodes/0: the node is reached twice"), std::string::npos) << import_error(g);
  std::string msg;
  try {
    import_gltf_from_string("{\"asset\": {\"version\": \"2.0\"}, ", "test.gltf", "");
  } catch (const SceneError& e) {
    msg = e.what();
  }
  EXPECT_NE(msg.find("test.gltf: cannot read the glTF file: "), std::string::npos) << msg;
}

TEST(GltfImport, MetallicRoughnessMaterials) {
  json g = square_gltf();
  g["materials"][0] = {{"name", "m"}, {"doubleSided", true},
                       {"pbrMetallicRoughness", {{"baseColorFactor", {0.9, 0.6, 0.3, 1}}, {"metallicFactor", 1}, {"roughnessFactor", 0.5}}}};
  EXPECT_EQ(import_doc(g).scene["materials"]["m"],
            json::parse(R"({"conductor": {"f0": [0.9, 0.6, 0.3], "alpha": 0.25}})"));
  g["materials"][0]["pbrMetallicRoughness"]["metallicFactor"] = 0;
  g["materials"][0]["extensions"] = {{"KHR_materials_ior", {{"ior", 1.4}}}};
  EXPECT_EQ(import_doc(g).scene["materials"]["m"],
            json::parse(R"({"plastic": {"diffuse": [0.9, 0.6, 0.3], "ior": 1.4, "alpha": 0.25, "nonlinear": false}})"));
  // In between: rounded, and said.
  g["materials"][0]["pbrMetallicRoughness"]["metallicFactor"] = 0.7;
  GltfImport imp = import_doc(g);
  EXPECT_TRUE(imp.scene["materials"]["m"].contains("conductor"));
  EXPECT_TRUE(has_warning(imp, "metallicFactor between 0 and 1 rounded"));
  // A roughness texture has no Quasar equivalent: the factor is used, and said.
  g["materials"][0]["pbrMetallicRoughness"]["metallicFactor"] = 0;
  g["materials"][0]["pbrMetallicRoughness"]["metallicRoughnessTexture"] = {{"index", 0}};
  g["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
  g["textures"] = {{{"source", 0}}};
  g["images"] = {{{"uri", "my%20wood.png"}}};
  imp = import_doc(g);
  EXPECT_EQ(imp.scene["materials"]["m"]["plastic"]["diffuse"], json::parse(R"({"texture": "my wood.png"})"));
  EXPECT_TRUE(has_warning(imp, "metallic-roughness textures ignored (the factors used) (/materials/0/pbrMetallicRoughness/metallicRoughnessTexture)"));
  EXPECT_TRUE(has_warning(imp, "baseColorFactor multiplying a base colour texture ignored"));
  // Default material (none given): glTF's white metal of roughness 1.
  g = square_gltf();
  g["meshes"][0]["primitives"][0].erase("material");
  imp = import_doc(g);
  EXPECT_EQ(imp.scene["materials"]["(glTF default material)"],
            json::parse(R"({"conductor": {"f0": [1, 1, 1], "alpha": 1}, "two_sided": false})"));
}

TEST(GltfImport, TransmissionVolumeAndEmission) {
  json g = square_gltf();
  g["materials"][0] = {
      {"name", "glass"},
      {"pbrMetallicRoughness", {{"metallicFactor", 0}, {"roughnessFactor", 0.2}}},
      {"extensions",
       {{"KHR_materials_transmission", {{"transmissionFactor", 1}}},
        {"KHR_materials_ior", {{"ior", 1.33}}},
        {"KHR_materials_volume",
         {{"thicknessFactor", 0.1}, {"attenuationColor", {0.5, 1.0, 0.25}}, {"attenuationDistance", 2.0}}}}}};
  GltfImport imp = import_doc(g);
  EXPECT_EQ(imp.scene["materials"]["glass"], json::parse(R"({"dielectric": {"ior": 1.33, "alpha": 0.04000000000000001}})"));
  const json& med = imp.scene["objects"][0]["medium"];
  expect_vec(med["sigma_s"], 0, 0, 0);
  expect_vec(med["sigma_a"], std::log(2.0) / 2, 0, std::log(4.0) / 2, 1e-12);
  // A volume of thicknessFactor 0 (its default) is thin-walled in glTF: a
  // thin dielectric, smooth (the roughness is dropped, and said), no medium.
  g["materials"][0]["extensions"]["KHR_materials_volume"].erase("thicknessFactor");
  imp = import_doc(g);
  EXPECT_EQ(imp.scene["materials"]["glass"], json::parse(R"({"dielectric": {"ior": 1.33, "thin": true}})"));
  EXPECT_FALSE(imp.scene["objects"][0].contains("medium"));
  EXPECT_TRUE(has_warning(imp, "roughness of thin-walled transmission ignored (a smooth thin dielectric) "
                               "(/materials/0/pbrMetallicRoughness/roughnessFactor)"));
  // Without the volume extension too; and said, for Blender users who meant solid glass.
  g["materials"][0]["extensions"].erase("KHR_materials_volume");
  g["materials"][0]["pbrMetallicRoughness"]["roughnessFactor"] = 0;
  imp = import_doc(g);
  EXPECT_EQ(imp.scene["materials"]["glass"], json::parse(R"({"dielectric": {"ior": 1.33, "thin": true}})"));
  EXPECT_FALSE(imp.scene["objects"][0].contains("medium"));
  EXPECT_TRUE(has_warning(imp, "imported as a thin dielectric"));
  EXPECT_FALSE(has_warning(imp, "roughness of thin-walled"));
  // Emission: emissiveFactor x emissiveStrength, W/(sr m^2); two-sided when the material is.
  g = square_gltf();
  g["materials"][0]["emissiveFactor"] = {1.0, 0.5, 0.25};
  g["materials"][0]["doubleSided"] = true;
  g["materials"][0]["extensions"]["KHR_materials_emissive_strength"] = {{"emissiveStrength", 8}};
  imp = import_doc(g);
  EXPECT_EQ(imp.scene["objects"][0]["emission"], json::parse(R"({"radiance": [8.0, 4.0, 2.0], "two_sided": true})"));
  // Unknown material extensions are listed, not dropped silently.
  g["materials"][0]["extensions"]["KHR_materials_clearcoat"] = {{"clearcoatFactor", 1}};
  imp = import_doc(g);
  EXPECT_TRUE(has_warning(imp, "material extension KHR_materials_clearcoat ignored (/materials/0/extensions/KHR_materials_clearcoat)"));
}

TEST(GltfImport, PunctualLights) {
  json g = square_gltf();
  const double s = std::sqrt(0.5);
  g["extensionsUsed"] = {"KHR_lights_punctual"};
  g["extensions"]["KHR_lights_punctual"]["lights"] = {
      {{"type", "point"}, {"intensity", 683.0}, {"color", {1.0, 0.5, 0.0}}},
      {{"type", "spot"}, {"intensity", 1366.0}, {"spot", {{"innerConeAngle", 0.2}, {"outerConeAngle", 0.5}}}},
      {{"type", "directional"}, {"intensity", 6830.0}}};
  // The spot and the sun point down: -z rotated by -90 degrees about x is -y.
  g["nodes"].push_back({{"translation", {1, 2, 3}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  g["nodes"].push_back({{"translation", {0, 4, 0}}, {"rotation", {-s, 0, 0, s}}, {"extensions", {{"KHR_lights_punctual", {{"light", 1}}}}}});
  g["nodes"].push_back({{"rotation", {-s, 0, 0, s}}, {"extensions", {{"KHR_lights_punctual", {{"light", 2}}}}}});
  g["scenes"][0]["nodes"] = {0, 1, 2, 3};
  GltfImport imp = import_doc(g);
  const json& l = imp.scene["lights"];
  ASSERT_EQ(l.size(), 3u);
  EXPECT_EQ(l[0]["type"], "point");
  expect_vec(l[0]["position"], 1, 2, 3);
  expect_vec(l[0]["intensity"], 1.0, 0.5, 0.0);  // candela / 683 = W/sr
  EXPECT_EQ(l[1]["type"], "spot");
  expect_vec(l[1]["position"], 0, 4, 0);
  expect_vec(l[1]["direction"], 0, -1, 0);
  expect_vec(l[1]["intensity"], 2, 2, 2);
  EXPECT_NEAR(l[1]["cutoff_angle"].get<double>(), 0.5 * 180 / M_PI, 1e-9);
  EXPECT_NEAR(l[1]["beam_width"].get<double>(), 0.2 * 180 / M_PI, 1e-9);
  EXPECT_EQ(l[2]["type"], "directional");
  expect_vec(l[2]["direction"], 0, -1, 0);
  expect_vec(l[2]["irradiance"], 10, 10, 10);  // lux / 683 = W/m^2
  g["nodes"][1]["extensions"]["KHR_lights_punctual"]["light"] = 7;
  EXPECT_NE(import_error(g).find("/nodes/1/extensions/KHR_lights_punctual/light: light 7 does not exist"),
            std::string::npos);
}

TEST(GltfImport, CamerasFirstOrByName) {
  json g = square_gltf();
  const double s = std::sqrt(0.5);
  g["cameras"] = {{{"type", "perspective"}, {"name", "wide"}, {"perspective", {{"yfov", M_PI / 2}, {"aspectRatio", 2.0}, {"znear", 0.1}}}},
                  {{"type", "perspective"}, {"name", "tele"}, {"perspective", {{"yfov", M_PI / 9}, {"znear", 0.1}}}}};
  g["nodes"].push_back({{"name", "front"}, {"camera", 0}, {"translation", {0, 0, 5}}});
  // Turned 90 degrees about +y: looks along -x.
  g["nodes"].push_back({{"name", "side"}, {"camera", 1}, {"translation", {5, 0, 0}}, {"rotation", {0, s, 0, s}}});
  g["scenes"][0]["nodes"] = {0, 1, 2};
  GltfImport imp = import_doc(g);
  const json& c = imp.scene["camera"];
  expect_vec(c["position"], 0, 0, 5);
  expect_vec(c["look_at"], 0, 0, 4);
  expect_vec(c["up"], 0, 1, 0);
  EXPECT_NEAR(c["fov"].get<double>(), 90, 1e-9);
  EXPECT_EQ(c["resolution"], json::parse("[512, 256]"));
  EXPECT_TRUE(has_warning(imp, "cameras after the first unused"));
  GltfImportOptions opt;
  opt.camera = "side";
  imp = import_doc(g, opt);
  expect_vec(imp.scene["camera"]["position"], 5, 0, 0);
  expect_vec(imp.scene["camera"]["look_at"], 4, 0, 0);
  EXPECT_NEAR(imp.scene["camera"]["fov"].get<double>(), 20, 1e-9);
  opt.camera = "tele";  // the camera's own name works too
  EXPECT_NO_THROW(import_doc(g, opt));
  opt.camera = "nope";
  EXPECT_NE(import_error(g, opt).find("no camera named \"nope\" (camera nodes: \"front\", \"side\")"), std::string::npos)
      << import_error(g, opt);
  g["cameras"][0] = {{"type", "orthographic"}, {"orthographic", {{"xmag", 1}, {"ymag", 1}, {"zfar", 10}, {"znear", 0.1}}}};
  EXPECT_NE(import_error(g).find("/cameras/0/type: only perspective cameras"), std::string::npos) << import_error(g);
}

// The Blender 3.4 export: every value the script set comes back in Quasar's units and axes.
TEST(GltfImport, BlenderRoomExport) {
  GltfImport glb = import_gltf((kData / "room.glb").string());
  GltfImport sep = import_gltf((kData / "room.gltf").string());
  glb.scene.erase("description");
  sep.scene.erase("description");
  EXPECT_EQ(glb.scene, sep.scene) << "the .glb and the .gltf + .bin exports differ";
  const json& s = glb.scene;
  EXPECT_EQ(s["objects"].size(), 9u);
  EXPECT_EQ(s["materials"]["red"], json::parse(R"({"diffuse": [0.6000000238418579, 0.10000000149011612, 0.10000000149011612]})"));
  json lamp;
  for (const json& o : s["objects"])
    if (o["name"] == "lamp") lamp = o;
  ASSERT_FALSE(lamp.is_null());
  EXPECT_EQ(lamp["emission"], json::parse(R"({"radiance": [5.0, 5.0, 5.0], "two_sided": true})"));
  ASSERT_EQ(s["lights"].size(), 1u);
  expect_vec(s["lights"][0]["position"], 1, 2.2, 0.5);  // Blender (1, -0.5, 2.2), +z up
  expect_vec(s["lights"][0]["intensity"], 100 / (4 * M_PI), 100 / (4 * M_PI), 100 / (4 * M_PI), 1e-5);  // 100 W
  expect_vec(s["camera"]["position"], 0, 1.4, 1.9);
  const double a = 85 * M_PI / 180;
  expect_vec(s["camera"]["look_at"], 0, 1.4 - std::cos(a), 1.9 - std::sin(a));
  expect_vec(s["camera"]["up"], 0, std::sin(a), -std::cos(a));
  EXPECT_NEAR(s["camera"]["fov"].get<double>(), 60, 1e-5);
  EXPECT_TRUE(glb.warnings.empty()) << glb.warnings[0];
  // And the loader takes it.
  Scene scene = load_scene((kData / "room.glb").string());
  EXPECT_EQ(scene.camera.width, 256);
  EXPECT_EQ(scene.lights.size(), 2u);  // the lamp panel and the point light
}

TEST(GltfImport, LoaderErrorsPointIntoTheGltf) {
  // A medium needs a closed mesh: the loader's error names the primitive.
  std::string path = (fs::temp_directory_path() / ("quasar_gltf_" + std::to_string(::getpid()) + ".gltf")).string();
  json g = square_gltf();
  g["materials"][0]["pbrMetallicRoughness"]["roughnessFactor"] = 0;  // a smooth dielectric loads today
  g["materials"][0]["extensions"] = {{"KHR_materials_transmission", {{"transmissionFactor", 1}}},
                                     {"KHR_materials_volume",
                                      {{"thicknessFactor", 1}, {"attenuationColor", {0.5, 0.5, 0.5}}, {"attenuationDistance", 1}}}};
  g["extensions"]["KHR_lights_punctual"]["lights"] = {{{"type", "point"}, {"intensity", 683.0}}};
  g["nodes"].push_back({{"translation", {0, 0, 2}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  g["scenes"][0]["nodes"] = {0, 1};
  std::ofstream(path) << g.dump();
  std::string msg;
  try {
    load_scene(path);
  } catch (const SceneError& e) {
    msg = e.what();
  }
  fs::remove(path);
  EXPECT_NE(msg.find(path + ": /nodes/0/mesh -> /meshes/0/primitives/0: "), std::string::npos) << msg;
  EXPECT_NE(msg.find("(in the imported scene's /objects/0"), std::string::npos) << msg;
  // --camera on a JSON scene is refused.
  SceneLimits limits;
  limits.camera = "x";
  EXPECT_THROW(load_scene((kData / "room_twin.json").string(), limits), SceneError);
}

TEST(GltfImport, BufferFilesAreGuardedAndTrianglesBounded) {
  const fs::path dir = fs::temp_directory_path() / ("quasar_gltf_confine_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "scene");
  // The square's buffer as a file beside the scene's folder, not inside it.
  json g = square_gltf();
  const std::string uri = g["buffers"][0]["uri"];
  std::vector<unsigned char> bytes;
  {
    // Decode the data: URI back to bytes.
    const std::string b64 = uri.substr(uri.find(',') + 1);
    std::string t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    unsigned v = 0;
    int bits = 0;
    for (char c : b64) {
      if (c == '=') break;
      v = (v << 6) | unsigned(t.find(c));
      bits += 6;
      if (bits >= 8) {
        bits -= 8;
        bytes.push_back((unsigned char)((v >> bits) & 255));
      }
    }
  }
  std::ofstream(dir / "outside.bin", std::ios::binary).write((const char*)bytes.data(), std::streamsize(bytes.size()));
  g["buffers"][0]["uri"] = "../outside.bin";
  const std::string path = (dir / "scene" / "s.gltf").string();
  std::ofstream(path) << g.dump();
  EXPECT_NO_THROW(import_gltf(path));
  GltfImportOptions opt;
  opt.confine_paths = true;
  std::string msg;
  try {
    import_gltf(path, opt);
  } catch (const SceneError& e) {
    msg = e.what();
  }
  EXPECT_NE(msg.find("refused under --confine-paths"), std::string::npos) << msg;
  // A folder where a buffer should be is refused, not read.
  fs::create_directories(dir / "scene" / "folder.bin");
  g["buffers"][0]["uri"] = "folder.bin";
  std::ofstream(path) << g.dump();
  msg.clear();
  try {
    import_gltf(path);
  } catch (const SceneError& e) {
    msg = e.what();
  }
  EXPECT_NE(msg.find("is a folder"), std::string::npos) << msg;
  // The triangle bound applies before the document is built.
  opt = {};
  opt.max_triangles = 1;
  EXPECT_NE(import_error(square_gltf(), opt).find("/meshes/0/primitives/0: the scene has more than 1 triangles"),
            std::string::npos)
      << import_error(square_gltf(), opt);
  fs::remove_all(dir);
}

// scenes/gltf_materials.glb (Blender 3.4): the new materials it shows.
TEST(GltfImport, BlenderMaterialsScene) {
  GltfImport imp = import_gltf(std::string(QUASAR_SOURCE_DIR) + "/scenes/gltf_materials.glb");
  const json& m = imp.scene["materials"];
  ASSERT_TRUE(m.contains("gold") && m.contains("red_plastic") && m.contains("glass")) << m;
  const json& gold = m["gold"]["conductor"];
  expect_vec(gold["f0"], 1.0, 0.78, 0.34);
  EXPECT_NEAR(gold["alpha"].get<double>(), 0.35 * 0.35, 1e-6);
  const json& plastic = m["red_plastic"]["plastic"];
  expect_vec(plastic["diffuse"], 0.6, 0.05, 0.05);
  EXPECT_NEAR(plastic["alpha"].get<double>(), 0.4 * 0.4, 1e-6);
  EXPECT_EQ(plastic["ior"], 1.5);
  // Solid: Blender's glTF Material Output gives it KHR_materials_volume's thicknessFactor 0.9.
  EXPECT_EQ(m["glass"], json::parse(R"({"dielectric": {"ior": 1.5}})"));
  EXPECT_FALSE(has_warning(imp, "thin"));
  EXPECT_EQ(m["white"], json::parse(R"({"diffuse": [0.699999988079071, 0.699999988079071, 0.699999988079071]})"));
}
