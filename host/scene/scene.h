// scene.h: the scene model the loader produces and the renderer uploads.
//
// A scene file (JSON, docs/scene-format.md) becomes flat arrays of the structs
// in kernels/shared/types.h: triangles visible to rays (tri_pos + shade, same
// order), materials, lights with their selection CDF, the triangles of area
// lights (emit_tris, which also holds invisible emitters that are not in
// tri_pos), image textures in one flat texel buffer, and the feature mask.
// Units: metres, radiance W/(sr m^2), intensity W/sr, irradiance W/m^2.
#ifndef QUASAR_SCENE_SCENE_H
#define QUASAR_SCENE_SCENE_H

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "kernels/shared/types.h"
#include "scene/features.h"

namespace quasar {

struct CameraDesc {
  float pos[3];
  float look_at[3];
  float up[3];
  float fov_deg;  // vertical field of view; the image's right is (look_at - pos) x up
  int width, height;
};

// Linear RGB, 3 floats per texel, row-major, row 0 = the image's top row
// (v = 1; kernels/shared/surface.h reads row (1 - v) * height).
struct ImageTexture {
  std::string path;  // resolved path of the file
  int width = 0, height = 0;
  std::vector<float> rgb;
};

// An object flagged "sensor": its triangles are tri_pos[first_prim, first_prim + prim_count).
struct SensorMesh {
  std::string name;
  int first_prim = 0, prim_count = 0;
  // Transparent: every ray crosses it unchanged (the built-in index-matched
  // material); it records the photons crossing it, by the side they come from.
  bool transparent = false;
};

// An object with a "medium": its boundary triangles are tri_pos[first_prim,
// first_prim + prim_count), a closed mesh wound outward (host/scene/media.cpp).
struct MediumMesh {
  std::string name;
  int medium = -1;  // index into Scene::media
  int first_prim = 0, prim_count = 0;
  float bmin[3], bmax[3];
};

struct Scene {
  std::string path;  // the file it came from (the virtual path for load_scene_from_string)
  CameraDesc camera{};
  std::vector<float> tri_pos;    // 9 floats per triangle visible to rays: p0, p1, p2
  std::vector<TriShade> shade;   // one per triangle of tri_pos, same order
  std::vector<Material> materials;
  std::vector<std::string> material_names;  // same order as materials
  std::vector<Light> lights;     // area lights (object order) first, then "lights" entries
  std::vector<EmitTri> emit_tris;  // triangles of every area light, invisible ones included
  std::vector<ImageTexture> textures;
  std::vector<TextureInfo> tex_info;  // one per texture, windows into texels
  std::vector<float> texels;          // all textures' rgb, concatenated
  std::vector<SensorMesh> sensors;
  std::vector<Medium> media;             // one per object with a "medium", object order
  std::vector<MediumMesh> medium_meshes;  // same order as media
  float bounds_min[3], bounds_max[3];  // all triangles (emitters included) and point lights
  // The bounding sphere of that box, the one scene radius of the whole program:
  // photon emission of directional lights, the default gather radius, ray epsilons.
  float bound_center[3];
  double bound_radius = 0.0;
  uint32_t features = 0;               // FEAT_* bits (kernels/shared/features.h)
  nlohmann::json render_defaults = nlohmann::json::object();  // the "render" block, as written
  std::vector<std::string> warnings;   // found at load time, for the user (quasar render prints them)

  size_t triangle_count() const { return shade.size(); }
};

// Every loader error. what() is "FILE: /JSON/PATH: message", or
// "FILE:LINE:COLUMN: message" for JSON syntax errors.
class SceneError : public std::runtime_error {
 public:
  SceneError(const std::string& file, const std::string& json_path, const std::string& message,
             int line = 0, int column = 0);
  const std::string& file() const { return file_; }
  const std::string& json_path() const { return json_path_; }  // "" when none applies
  const std::string& message() const { return message_; }
  int line() const { return line_; }  // 0 when unknown
  int column() const { return column_; }

 private:
  std::string file_, json_path_, message_;
  int line_, column_;
};

// Bounds on what a scene may make the loader allocate (fuzzing, hostile input).
struct SceneLimits {
  size_t max_triangles = size_t(1) << 24;  // visible + emitting triangles, all objects
  size_t max_texels = size_t(1) << 26;     // all image textures together, in pixels
  // Mesh and texture files must lie inside the scene file's folder (symbolic
  // links resolved): for render services given scenes they do not trust
  // (`quasar render --confine-paths`).
  bool confine_paths = false;
  // Imported scenes (glTF): the camera to use by name, "" = the first (`quasar render --camera`).
  std::string camera;
  // Mitsuba scenes: values of their $NAME parameters, overriding <default>
  // (`quasar render -D NAME=VALUE`); refused for the other formats.
  std::map<std::string, std::string> defines;
};

// The most pixels of an image: the scene's "resolution" and --width x --height.
constexpr size_t kMaxImagePixels = size_t(1) << 26;

Scene load_scene(const std::string& path, const SceneLimits& limits = {});
// The text of a scene file (any format) and its folder ("" or ending in
// '/'), for the loaders; throws SceneError naming the file when it is not a
// readable regular file.
std::string read_scene_file(const std::string& path, std::string* base_dir);
// embedded_images: an imported glTF's decoded images (GltfImport::images),
// which its textures name as {"embedded": k}.
Scene load_scene_from_string(const std::string& json_text, const std::string& virtual_path,
                             const std::string& base_dir, const SceneLimits& limits = {},
                             const std::vector<ImageTexture>* embedded_images = nullptr);

}  // namespace quasar

#endif
