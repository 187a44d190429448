// import_gltf.h: a glTF 2.0 file (.gltf or .glb, read with tinygltf) to a
// Quasar scene document (docs/scene-format.md, "glTF import"), which the
// scene loader then checks and loads like any scene file.
#pragma once
#include <nlohmann/json.hpp>

#include <string>
#include <utility>
#include <vector>

#include "scene/scene.h"

namespace quasar {

struct GltfImportOptions {
  std::string camera;  // the camera node's or the camera's name; "" = the first camera met in the node tree
  size_t max_triangles = size_t(1) << 24;  // SceneLimits::max_triangles, checked before the document is built
  bool confine_paths = false;              // SceneLimits::confine_paths: buffers only inside the file's folder
  size_t max_texels = size_t(1) << 26;     // SceneLimits::max_texels, for each embedded image decoded
};

struct GltfImport {
  nlohmann::json scene;               // the Quasar scene document
  std::vector<std::string> warnings;  // what was approximated or left out (at most one line each kind)
  // Where each part of `scene` came from: (Quasar JSON pointer, glTF JSON pointer),
  // e.g. ("/objects/3", "/nodes/5/mesh -> /meshes/2/primitives/0"), for messages.
  std::vector<std::pair<std::string, std::string>> origins;
  // The embedded images (bufferView or data: URI) the scene uses, decoded;
  // `scene` names them as {"texture": {"embedded": k}} (k an index here).
  std::vector<ImageTexture> images;
};

// True for a path ending in .gltf or .glb (any case).
bool is_gltf_path(const std::string& path);

// Reads `path`; throws SceneError naming the file and the glTF JSON place.
GltfImport import_gltf(const std::string& path, const GltfImportOptions& opt = {});

// The same from text (a .gltf document; buffers as data: URIs or files in `base_dir`).
GltfImport import_gltf_from_string(const std::string& text, const std::string& virtual_path,
                                   const std::string& base_dir, const GltfImportOptions& opt = {});

// The glTF pointer that `quasar_pointer` (a place in GltfImport::scene)
// came from, with the rest of the Quasar pointer; "" when unknown.
std::string gltf_origin(const GltfImport& imp, const std::string& quasar_pointer);

}  // namespace quasar
