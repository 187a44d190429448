// json_node.h: typed, validated reads from the scene JSON.
//
// A JNode is a JSON value plus its JSON pointer path ("/objects/3/material")
// and the file it came from, so that every error says where it is:
// "scenes/x.json: /objects/3/material: unknown material "whte"". Every read
// checks the type and the range, numbers must be finite in float (1e999 and
// 1e39 are rejected), and objects are checked for unknown keys.
#ifndef QUASAR_SCENE_JSON_NODE_H
#define QUASAR_SCENE_JSON_NODE_H

#include <initializer_list>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "kernels/shared/qcompat.h"

namespace quasar {

struct ImageTexture;

struct SceneFileCtx {
  std::string file;      // the scene file, as named by the caller (messages)
  std::string base_dir;  // where relative paths in it start ("" = current directory)
  bool confine_paths = false;  // SceneLimits::confine_paths
  // An imported glTF's embedded images, decoded (GltfImport::images): the
  // textures {"embedded": k} refers to; none for a scene file.
  const std::vector<ImageTexture>* embedded_images = nullptr;
};

class JNode {
 public:
  JNode(const nlohmann::json& j, std::string path, const SceneFileCtx& ctx)
      : j_(&j), path_(std::move(path)), ctx_(&ctx) {}

  const nlohmann::json& json() const { return *j_; }
  const std::string& path() const { return path_; }  // "" for the root
  const SceneFileCtx& ctx() const { return *ctx_; }

  [[noreturn]] void fail(const std::string& message) const;

  // Objects.
  void require_object() const;
  void allow_keys(std::initializer_list<const char*> keys) const;  // also requires an object
  bool has(const char* key) const;
  JNode at(const char* key) const;  // fails when missing

  // Arrays.
  bool is_array() const { return j_->is_array(); }
  size_t array(size_t min_size, size_t max_size) const;  // checks, returns the size
  JNode operator[](size_t i) const;

  // Scalars. Ranges are inclusive.
  bool boolean() const;
  std::string string() const;
  double number(double lo, double hi) const;  // finite, representable as float
  int integer(int lo, int hi) const;          // integral value
  vec3 vec(double lo = -1e30, double hi = 1e30) const;  // [x, y, z]
  vec3 color() const { return vec(0.0, 1.0); }       // an albedo, each channel in [0, 1]

  // Optional members with defaults.
  bool boolean_or(const char* key, bool dflt) const { return has(key) ? at(key).boolean() : dflt; }
  double number_or(const char* key, double dflt, double lo, double hi) const {
    return has(key) ? at(key).number(lo, hi) : dflt;
  }
  int integer_or(const char* key, int dflt, int lo, int hi) const {
    return has(key) ? at(key).integer(lo, hi) : dflt;
  }

  std::string type_name() const;  // "a string", "an array", ...

 private:
  const nlohmann::json* j_;
  std::string path_;
  const SceneFileCtx* ctx_;
};

// A JSON pointer token with '~' and '/' escaped (RFC 6901).
std::string json_pointer_token(const std::string& key);

// Shortest form of a number for messages ("0.5", "1e+39").
std::string fmt_num(double x);

// The file named by the string `node` (a mesh or texture path) resolved
// against ctx.base_dir (absolute paths unchanged). Fails at `node` when the
// name is empty, or, with ctx.confine_paths, when the file (symbolic links
// resolved) lies outside the scene's folder.
std::string resolve_scene_file(const JNode& node);

}  // namespace quasar

#endif
