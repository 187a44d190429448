// json_node.cpp: typed, validated reads from the scene JSON (json_node.h).
#include "scene/json_node.h"

#include <cfloat>
#include <cmath>
#include <cstdio>

#include "io/files.h"
#include "scene/scene.h"

namespace quasar {

std::string json_pointer_token(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~') out += "~0";
    else if (c == '/') out += "~1";
    else out += c;
  }
  return out;
}

std::string fmt_num(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.7g", x);
  return buf;
}

std::string resolve_scene_file(const JNode& node) {
  const std::string name = node.string();
  if (name.empty()) node.fail("empty file name");
  const SceneFileCtx& ctx = node.ctx();
  std::string path = name;
  if (name[0] != '/' && !ctx.base_dir.empty())
    path = ctx.base_dir + (ctx.base_dir.back() == '/' ? "" : "/") + name;
  if (ctx.confine_paths && !path_is_inside(path, ctx.base_dir))
    node.fail("\"" + name + "\" is outside the scene's folder (" + (ctx.base_dir.empty() ? "." : ctx.base_dir) +
              "), refused under --confine-paths");
  return path;
}

void JNode::fail(const std::string& message) const {
  throw SceneError(ctx_->file, path_.empty() ? "/" : path_, message);
}

std::string JNode::type_name() const {
  switch (j_->type()) {
    case nlohmann::json::value_t::null: return "null";
    case nlohmann::json::value_t::object: return "an object";
    case nlohmann::json::value_t::array: return "an array";
    case nlohmann::json::value_t::string: return "a string";
    case nlohmann::json::value_t::boolean: return "a boolean";
    case nlohmann::json::value_t::number_integer:
    case nlohmann::json::value_t::number_unsigned:
    case nlohmann::json::value_t::number_float: return "a number";
    default: return "an unsupported value";
  }
}

void JNode::require_object() const {
  if (!j_->is_object()) fail("expected an object, got " + type_name());
}

void JNode::allow_keys(std::initializer_list<const char*> keys) const {
  require_object();
  for (auto it = j_->begin(); it != j_->end(); ++it) {
    bool known = false;
    for (const char* k : keys) known = known || it.key() == k;
    if (!known) {
      std::string list;
      for (const char* k : keys) list += std::string(list.empty() ? "" : ", ") + k;
      JNode(it.value(), path_ + "/" + json_pointer_token(it.key()), *ctx_)
          .fail("unknown key \"" + it.key() + "\" (expected one of: " + list + ")");
    }
  }
}

bool JNode::has(const char* key) const { return j_->is_object() && j_->contains(key); }

JNode JNode::at(const char* key) const {
  require_object();
  auto it = j_->find(key);
  if (it == j_->end()) fail(std::string("missing key \"") + key + "\"");
  return JNode(*it, path_ + "/" + json_pointer_token(key), *ctx_);
}

size_t JNode::array(size_t min_size, size_t max_size) const {
  if (!j_->is_array()) fail("expected an array, got " + type_name());
  size_t n = j_->size();
  if (n < min_size || n > max_size) {
    if (min_size == max_size)
      fail("expected an array of " + std::to_string(min_size) + " elements, got " + std::to_string(n));
    fail("expected an array of " + std::to_string(min_size) + " to " + std::to_string(max_size) +
         " elements, got " + std::to_string(n));
  }
  return n;
}

JNode JNode::operator[](size_t i) const { return JNode((*j_)[i], path_ + "/" + std::to_string(i), *ctx_); }

bool JNode::boolean() const {
  if (!j_->is_boolean()) fail("expected true or false, got " + type_name());
  return j_->get<bool>();
}

std::string JNode::string() const {
  if (!j_->is_string()) fail("expected a string, got " + type_name());
  return j_->get<std::string>();
}

double JNode::number(double lo, double hi) const {
  if (!j_->is_number()) fail("expected a number, got " + type_name());
  double x = j_->get<double>();
  // JSON cannot spell NaN, but 1e999 parses to infinity and 1e39 overflows a float.
  if (!std::isfinite(x) || std::fabs(x) > double(FLT_MAX)) fail("number out of range (not a finite float)");
  if (x < lo || x > hi) fail("value " + fmt_num(x) + " out of range [" + fmt_num(lo) + ", " + fmt_num(hi) + "]");
  return x;
}

int JNode::integer(int lo, int hi) const {
  if (!j_->is_number()) fail("expected an integer, got " + type_name());
  double x = j_->get<double>();
  if (!std::isfinite(x) || x != std::floor(x)) fail("expected an integer, got " + fmt_num(x));
  if (x < lo || x > hi) fail("value " + fmt_num(x) + " out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return int(x);
}

vec3 JNode::vec(double lo, double hi) const {
  array(3, 3);
  return v3(float((*this)[0].number(lo, hi)), float((*this)[1].number(lo, hi)), float((*this)[2].number(lo, hi)));
}

}  // namespace quasar
