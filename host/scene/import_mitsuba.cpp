// import_mitsuba.cpp: Mitsuba 3 XML to a Quasar scene document (import_mitsuba.h).
//
// Three steps: parse the XML with pugixml and substitute the $parameters;
// read every plugin element into a Plugin (its typed properties, its nested
// and referenced plugins, its line); convert the sensor, the integrator, the
// shapes (with their BSDFs, area emitters and interior media) and the other
// emitters to JSON. A Plugin records which properties and children the
// conversion read; whatever is left is reported as ignored, with its line.
#include "scene/import_mitsuba.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <fstream>
#include <set>
#include <sstream>

#include <pugixml.hpp>

#include "io/files.h"
#include "scene/json_node.h"
#include "scene/mesh_io.h"
#include "scene/scene.h"

namespace quasar {
namespace {

using json = nlohmann::json;

// ---- Small double-precision geometry ---------------------------------------

struct D3 {
  double x = 0, y = 0, z = 0;
};
D3 d3(double x, double y, double z) { return D3{x, y, z}; }
D3 operator+(D3 a, D3 b) { return d3(a.x + b.x, a.y + b.y, a.z + b.z); }
D3 operator-(D3 a, D3 b) { return d3(a.x - b.x, a.y - b.y, a.z - b.z); }
D3 operator*(D3 a, double s) { return d3(a.x * s, a.y * s, a.z * s); }
double dot(D3 a, D3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
D3 cross(D3 a, D3 b) { return d3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x); }
double length(D3 a) { return std::sqrt(dot(a, a)); }
D3 normalized(D3 a) {
  double l = length(a);
  return l > 0 ? a * (1.0 / l) : a;
}
json to_json(D3 a) { return json::array({a.x, a.y, a.z}); }

// A 4x4 affine matrix, row-major, acting on column vectors (Mitsuba's convention).
struct M4 {
  double m[4][4] = {{1, 0, 0, 0}, {0, 1, 0, 0}, {0, 0, 1, 0}, {0, 0, 0, 1}};
};
M4 mul(const M4& a, const M4& b) {
  M4 r;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      r.m[i][j] = 0;
      for (int k = 0; k < 4; ++k) r.m[i][j] += a.m[i][k] * b.m[k][j];
    }
  return r;
}
D3 xform_point(const M4& a, D3 p) {
  return d3(a.m[0][0] * p.x + a.m[0][1] * p.y + a.m[0][2] * p.z + a.m[0][3],
            a.m[1][0] * p.x + a.m[1][1] * p.y + a.m[1][2] * p.z + a.m[1][3],
            a.m[2][0] * p.x + a.m[2][1] * p.y + a.m[2][2] * p.z + a.m[2][3]);
}
D3 xform_vector(const M4& a, D3 v) {
  return d3(a.m[0][0] * v.x + a.m[0][1] * v.y + a.m[0][2] * v.z, a.m[1][0] * v.x + a.m[1][1] * v.y + a.m[1][2] * v.z,
            a.m[2][0] * v.x + a.m[2][1] * v.y + a.m[2][2] * v.z);
}
double det3(const M4& a) {
  const auto& m = a.m;
  return m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
         m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
}
// The normal matrix (inverse transpose of the 3x3 part) up to the factor det:
// the cofactor matrix, which maps normals the same way once normalised.
M4 cofactor3(const M4& a) {
  const auto& m = a.m;
  M4 c;
  c.m[0][0] = m[1][1] * m[2][2] - m[1][2] * m[2][1];
  c.m[0][1] = m[1][2] * m[2][0] - m[1][0] * m[2][2];
  c.m[0][2] = m[1][0] * m[2][1] - m[1][1] * m[2][0];
  c.m[1][0] = m[0][2] * m[2][1] - m[0][1] * m[2][2];
  c.m[1][1] = m[0][0] * m[2][2] - m[0][2] * m[2][0];
  c.m[1][2] = m[0][1] * m[2][0] - m[0][0] * m[2][1];
  c.m[2][0] = m[0][1] * m[1][2] - m[0][2] * m[1][1];
  c.m[2][1] = m[0][2] * m[1][0] - m[0][0] * m[1][2];
  c.m[2][2] = m[0][0] * m[1][1] - m[0][1] * m[1][0];
  return c;
}
M4 rotation(D3 axis, double deg) {
  D3 a = normalized(axis);
  double ang = deg * M_PI / 180.0, c = std::cos(ang), s = std::sin(ang), k = 1 - c;
  M4 r;
  double q[3][3] = {{c + a.x * a.x * k, a.x * a.y * k - a.z * s, a.x * a.z * k + a.y * s},
                    {a.y * a.x * k + a.z * s, c + a.y * a.y * k, a.y * a.z * k - a.x * s},
                    {a.z * a.x * k - a.y * s, a.z * a.y * k + a.x * s, c + a.z * a.z * k}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) r.m[i][j] = q[i][j];
  return r;
}

// ---- Tables ------------------------------------------------------------------

// Named indices of refraction, from Mitsuba 3's documentation (the dielectric
// plugin's table; Mitsuba's defaults: int_ior "bk7", ext_ior "air").
const std::map<std::string, double>& named_iors() {
  static const std::map<std::string, double> t = {
      {"vacuum", 1.0},        {"helium", 1.00004},       {"hydrogen", 1.00013},  {"air", 1.000277},
      {"carbon dioxide", 1.00045}, {"water", 1.3330},    {"acetone", 1.36},      {"ethanol", 1.361},
      {"carbon tetrachloride", 1.461}, {"glycerol", 1.4729}, {"benzene", 1.501}, {"silicone oil", 1.52045},
      {"bromine", 1.661},     {"water ice", 1.31},       {"fused quartz", 1.458}, {"pyrex", 1.470},
      {"acrylic glass", 1.49}, {"polypropylene", 1.49},  {"bk7", 1.5046},        {"sodium chloride", 1.544},
      {"amber", 1.55},        {"pet", 1.5750},           {"diamond", 2.419}};
  return t;
}

// Complex indices of refraction of Mitsuba's named conductors, as Mitsuba
// 3.9.1's RGB variants use them: its spectral eta/k data converted to RGB by
// Mitsuba itself (mi.traverse of a `conductor` with `material` = name in
// scalar_rgb: `scripts/mitsuba-refs.sh --conductor-table --variant scalar_rgb`).
struct ConductorIor {
  double eta[3], k[3];
};
const std::map<std::string, ConductorIor>& named_conductors() {
  static const std::map<std::string, ConductorIor> t = {
      {"Au", {{0.143036, 0.375307, 1.44205}, {3.983, 2.38556, 1.60336}}},
      {"Ag", {{0.155276, 0.116728, 0.138388}, {4.82835, 3.12222, 2.1469}}},
      {"Cu", {{0.201005, 0.92375, 1.10222}, {3.91326, 2.45305, 2.14209}}},
      {"Al", {{1.6575, 0.880405, 0.521244}, {9.22381, 6.2695, 4.837}}}};
  return t;
}

// Segments of the triangle fan that stands for a Mitsuba disk: the polygon's
// area is (n / 2pi) sin(2pi / n) of the disk's, 1 - 4e-4 at 128.
constexpr int kDiskSegments = 128;
// Subdivisions of the icosphere that stands for a Mitsuba sphere (20480 triangles).
constexpr int kSphereSubdivisions = 5;

// ---- The plugin tree ---------------------------------------------------------

struct Loc {
  int line = 0, column = 0;
};

struct Plugin;

struct Prop {
  std::string kind;  // float, integer, boolean, string, rgb, spectrum, point, vector, transform
  pugi::xml_node node;
  Loc loc;
  M4 xf;  // kind == "transform"
  bool used = false;
};

struct Child {
  std::string name;  // the element's name attribute ("" when none)
  Plugin* plugin = nullptr;
  Loc loc;
  bool used = false;
};

struct Plugin {
  std::string tag, type, id;
  Loc loc;
  std::map<std::string, Prop> props;
  std::vector<Child> children;
  std::string what() const {  // for messages: "bsdf \"roughplastic\"" (id added when set)
    return tag + " \"" + type + "\"" + (id.empty() ? "" : " (id \"" + id + "\")");
  }
};

const std::set<std::string>& plugin_tags() {
  static const std::set<std::string> t = {"bsdf",    "shape",   "emitter", "sensor", "film",   "sampler",
                                          "integrator", "medium", "phase", "texture", "rfilter", "volume"};
  return t;
}
const std::set<std::string>& property_tags() {
  static const std::set<std::string> t = {"float", "integer", "boolean", "string", "rgb",
                                          "spectrum", "point", "vector", "transform"};
  return t;
}

class Importer {
 public:
  Importer(const std::string& file, const std::string& base_dir, const MitsubaImportOptions& opt)
      : file_(file), base_dir_(base_dir), opt_(opt), ctx_{file, base_dir, opt.confine_paths} {}

  MitsubaImport run(const std::string& text);

 private:
  // Locations and messages.
  void index_lines(const std::string& text);
  Loc loc_of(ptrdiff_t offset) const;
  Loc loc_of(const pugi::xml_node& n) const { return loc_of(n.offset_debug()); }
  [[noreturn]] void fail(Loc at, const std::string& message) const {
    throw SceneError(file_, "", message, std::max(at.line, 1), std::max(at.column, 1));
  }
  void warn(Loc at, const std::string& message) {
    warnings_.push_back("line " + std::to_string(at.line) + ": " + message);
  }

  // Parsing.
  void substitute_parameters(pugi::xml_node scene);
  Plugin* read_plugin(const pugi::xml_node& n);
  void read_property(Plugin& p, const pugi::xml_node& n);
  M4 read_transform(const pugi::xml_node& n);
  std::vector<double> numbers(const pugi::xml_node& n, const char* attr, size_t min_count, size_t max_count) const;
  double number_attr(const pugi::xml_node& n, const char* attr) const;
  D3 xyz(const pugi::xml_node& n, const char* value_attr, double dflt, bool allow_scalar) const;
  void resolve_references();

  // Typed property reads: each marks the property used.
  Prop* prop(Plugin& p, const std::string& name);
  bool has(Plugin& p, const std::string& name) { return p.props.count(name) != 0; }
  double get_float(Plugin& p, const std::string& name, double dflt);
  int get_int(Plugin& p, const std::string& name, int dflt);
  bool get_bool(Plugin& p, const std::string& name, bool dflt);
  std::string get_string(Plugin& p, const std::string& name, const std::string& dflt);
  D3 get_color(Plugin& p, const std::string& name, D3 dflt);
  D3 get_point(Plugin& p, const std::string& name, D3 dflt);
  M4 get_transform(Plugin& p, const std::string& name);
  double get_ior(Plugin& p, const std::string& name, const std::string& dflt);
  // The child plugin of `tag` (and `name`, when given); marks it used.
  Plugin* child(Plugin& p, const std::string& tag, const std::string& name = "");
  std::vector<Plugin*> children(Plugin& p, const std::string& tag);
  // Reports every property and child the conversion did not read.
  void finish(Plugin& p);

  // Conversion.
  json diffuse_reflectance(Plugin& b, const std::string& name, D3 dflt);
  void roughness(Plugin& b, json& out, bool anisotropic);
  std::string material_of(Plugin& bsdf);
  json convert_bsdf(Plugin& b, bool two_sided);
  TriMesh shape_mesh(Plugin& s, const M4& to_world, json* sphere);
  void convert_shape(Plugin& s);
  json convert_medium(Plugin& m);
  void convert_emitter(Plugin& e);
  void convert_sensor(Plugin& s);
  void convert_integrator(Plugin& i);
  std::string unique_name(const std::string& want);

  std::string file_, base_dir_;
  MitsubaImportOptions opt_;
  SceneFileCtx ctx_;
  std::vector<size_t> line_starts_;
  const char* text_ = nullptr;
  std::deque<Plugin> plugins_;
  std::map<std::string, Plugin*> by_id_;
  std::vector<Plugin*> top_;

  json out_ = json::object();
  std::vector<std::string> warnings_;
  std::vector<std::pair<std::string, int>> origins_;
  std::map<const Plugin*, std::string> material_names_;
  std::set<std::string> used_names_;
  size_t triangles_ = 0;
};

void Importer::index_lines(const std::string& text) {
  line_starts_ = {0};
  for (size_t i = 0; i < text.size(); ++i)
    if (text[i] == '\n') line_starts_.push_back(i + 1);
}

Loc Importer::loc_of(ptrdiff_t offset) const {
  Loc l;
  if (offset < 0) return l;
  auto it = std::upper_bound(line_starts_.begin(), line_starts_.end(), size_t(offset));
  l.line = int(it - line_starts_.begin());
  l.column = int(size_t(offset) - line_starts_[l.line - 1]) + 1;
  // offset_debug points at the element's name: step back over '<'.
  if (l.column > 1) --l.column;
  return l;
}

// Mitsuba replaces "$name" in every attribute value by the parameter's value
// (<default name= value=> in the scene, overridden from the caller).
void Importer::substitute_parameters(pugi::xml_node scene) {
  std::map<std::string, std::string> params;
  for (pugi::xml_node d : scene.children("default")) {
    if (!d.attribute("name") || !d.attribute("value")) fail(loc_of(d), "<default> needs \"name\" and \"value\"");
    params[d.attribute("name").value()] = d.attribute("value").value();
  }
  for (const auto& kv : opt_.defines) params[kv.first] = kv.second;
  std::set<std::string> used;
  std::vector<pugi::xml_node> stack = {scene};
  while (!stack.empty()) {
    pugi::xml_node n = stack.back();
    stack.pop_back();
    for (pugi::xml_attribute a : n.attributes()) {
      std::string v = a.value();
      if (v.find('$') == std::string::npos) continue;
      std::string r;
      for (size_t i = 0; i < v.size();) {
        if (v[i] != '$') {
          r += v[i++];
          continue;
        }
        size_t j = i + 1;
        while (j < v.size() && (std::isalnum((unsigned char)v[j]) || v[j] == '_')) ++j;
        std::string key = v.substr(i + 1, j - i - 1);
        auto it = params.find(key);
        if (key.empty() || it == params.end())
          fail(loc_of(n), "attribute " + std::string(a.name()) + "=\"" + v + "\": undefined parameter \"$" + key +
                              "\" (give it a <default> or define it on the command line)");
        r += it->second;
        used.insert(key);
        i = j;
      }
      a.set_value(r.c_str());
    }
    for (pugi::xml_node c : n.children())
      if (c.type() == pugi::node_element) stack.push_back(c);
  }
  // A value given for a parameter the scene never uses is most likely a typo.
  for (const auto& kv : opt_.defines)
    if (!used.count(kv.first))
      warnings_.push_back("-D " + kv.first + "=" + kv.second + ": the scene uses no $" + kv.first + " (ignored)");
}

double Importer::number_attr(const pugi::xml_node& n, const char* attr) const {
  std::vector<double> v = numbers(n, attr, 1, 1);
  return v[0];
}

// The numbers of attribute `attr`, separated by commas and/or white space.
std::vector<double> Importer::numbers(const pugi::xml_node& n, const char* attr, size_t min_count,
                                      size_t max_count) const {
  pugi::xml_attribute a = n.attribute(attr);
  if (!a) fail(loc_of(n), "<" + std::string(n.name()) + "> needs the attribute \"" + attr + "\"");
  std::string s = a.value();
  for (char& c : s)
    if (c == ',') c = ' ';
  std::istringstream in(s);
  std::vector<double> out;
  std::string tok;
  while (in >> tok) {
    char* end = nullptr;
    double x = std::strtod(tok.c_str(), &end);
    if (end == tok.c_str() || *end != '\0' || !std::isfinite(x) || std::fabs(x) > 3.4e38)
      fail(loc_of(n), "<" + std::string(n.name()) + "> " + attr + "=\"" + a.value() + "\": \"" + tok +
                          "\" is not a finite number");
    out.push_back(x);
  }
  if (out.size() < min_count || out.size() > max_count) {
    std::string want = min_count == max_count ? std::to_string(min_count)
                                              : std::to_string(min_count) + " to " + std::to_string(max_count);
    fail(loc_of(n), "<" + std::string(n.name()) + "> " + attr + "=\"" + a.value() + "\": expected " + want +
                        " numbers, got " + std::to_string(out.size()));
  }
  return out;
}

// x, y, z attributes (missing ones `dflt`), or a value of 3 numbers (or 1,
// repeated, when allow_scalar).
D3 Importer::xyz(const pugi::xml_node& n, const char* value_attr, double dflt, bool allow_scalar) const {
  if (value_attr && n.attribute(value_attr)) {
    if (n.attribute("x") || n.attribute("y") || n.attribute("z"))
      fail(loc_of(n), "<" + std::string(n.name()) + "> has both \"" + value_attr + "\" and x/y/z");
    std::vector<double> v = numbers(n, value_attr, allow_scalar ? 1 : 3, 3);
    if (v.size() == 1) return d3(v[0], v[0], v[0]);
    if (v.size() != 3) fail(loc_of(n), "<" + std::string(n.name()) + "> expects 1 or 3 numbers");
    return d3(v[0], v[1], v[2]);
  }
  D3 r = d3(dflt, dflt, dflt);
  if (n.attribute("x")) r.x = number_attr(n, "x");
  if (n.attribute("y")) r.y = number_attr(n, "y");
  if (n.attribute("z")) r.z = number_attr(n, "z");
  return r;
}

// <transform>: its operations in order, each applied after the previous ones.
M4 Importer::read_transform(const pugi::xml_node& n) {
  M4 acc;
  for (pugi::xml_node op : n.children()) {
    if (op.type() != pugi::node_element) continue;
    const std::string t = op.name();
    M4 m;
    if (t == "translate") {
      D3 v = xyz(op, "value", 0.0, false);
      m.m[0][3] = v.x;
      m.m[1][3] = v.y;
      m.m[2][3] = v.z;
    } else if (t == "scale") {
      D3 v = xyz(op, "value", 1.0, true);
      if (v.x == 0 || v.y == 0 || v.z == 0) fail(loc_of(op), "<scale>: a scale factor is zero");
      m.m[0][0] = v.x;
      m.m[1][1] = v.y;
      m.m[2][2] = v.z;
    } else if (t == "rotate") {
      D3 axis = xyz(op, "value", 0.0, false);
      if (!(length(axis) > 0)) fail(loc_of(op), "<rotate>: the axis is zero (give x, y, z or value)");
      m = rotation(axis, number_attr(op, "angle"));
    } else if (t == "matrix") {
      std::vector<double> v = numbers(op, "value", 9, 16);
      if (v.size() == 16) {
        for (int i = 0; i < 4; ++i)
          for (int j = 0; j < 4; ++j) m.m[i][j] = v[i * 4 + j];
        if (v[12] != 0 || v[13] != 0 || v[14] != 0 || v[15] != 1)
          fail(loc_of(op), "<matrix>: the last row must be 0 0 0 1 (projective transforms are not supported)");
      } else if (v.size() == 9) {
        for (int i = 0; i < 3; ++i)
          for (int j = 0; j < 3; ++j) m.m[i][j] = v[i * 3 + j];
      } else {
        fail(loc_of(op), "<matrix>: expected 9 or 16 numbers, got " + std::to_string(v.size()));
      }
      if (!(std::fabs(det3(m)) > 0)) fail(loc_of(op), "<matrix> is singular");
    } else if (t == "lookat") {
      std::vector<double> o = numbers(op, "origin", 3, 3), g = numbers(op, "target", 3, 3);
      if (!op.attribute("up")) fail(loc_of(op), "<lookat> needs \"up\"");
      std::vector<double> u = numbers(op, "up", 3, 3);
      D3 origin = d3(o[0], o[1], o[2]), dir = normalized(d3(g[0], g[1], g[2]) - origin), up = d3(u[0], u[1], u[2]);
      if (!(length(dir) > 0)) fail(loc_of(op), "<lookat>: target equals origin");
      D3 left = cross(normalized(up), dir);
      if (!(length(left) > 1e-9)) fail(loc_of(op), "<lookat>: up is zero or parallel to the view direction");
      left = normalized(left);
      D3 new_up = cross(dir, left);
      const D3 cols[4] = {left, new_up, dir, origin};
      for (int j = 0; j < 4; ++j) {
        m.m[0][j] = cols[j].x;
        m.m[1][j] = cols[j].y;
        m.m[2][j] = cols[j].z;
      }
    } else {
      fail(loc_of(op), "unknown transform operation <" + t + "> (translate, rotate, scale, matrix, lookat)");
    }
    acc = mul(m, acc);
  }
  return acc;
}

void Importer::read_property(Plugin& p, const pugi::xml_node& n) {
  const std::string tag = n.name();
  const std::string name = n.attribute("name").value();
  if (name.empty()) fail(loc_of(n), "<" + tag + "> needs a \"name\"");
  if (p.props.count(name)) fail(loc_of(n), p.what() + ": property \"" + name + "\" given twice");
  Prop pr;
  pr.kind = tag;
  pr.node = n;
  pr.loc = loc_of(n);
  if (tag == "transform") pr.xf = read_transform(n);
  p.props[name] = pr;
}

Plugin* Importer::read_plugin(const pugi::xml_node& n) {
  plugins_.emplace_back();
  Plugin& p = plugins_.back();
  p.tag = n.name();
  p.type = n.attribute("type").value();
  p.id = n.attribute("id").value();
  p.loc = loc_of(n);
  if (p.type.empty()) fail(p.loc, "<" + p.tag + "> needs a \"type\"");
  if (!p.id.empty()) {
    if (by_id_.count(p.id)) fail(p.loc, "id \"" + p.id + "\" is defined twice (first at line " +
                                            std::to_string(by_id_[p.id]->loc.line) + ")");
    by_id_[p.id] = &p;
  }
  for (pugi::xml_node c : n.children()) {
    if (c.type() != pugi::node_element) continue;
    const std::string tag = c.name();
    if (property_tags().count(tag)) {
      read_property(p, c);
    } else if (plugin_tags().count(tag)) {
      Child ch;
      ch.name = c.attribute("name").value();
      ch.loc = loc_of(c);
      ch.plugin = read_plugin(c);
      p.children.push_back(ch);
    } else if (tag == "ref") {
      Child ch;
      ch.name = c.attribute("name").value();
      ch.loc = loc_of(c);
      // Resolved once every plugin is read (an id may be defined later in the file).
      plugins_.emplace_back();
      Plugin& stub = plugins_.back();
      stub.tag = "ref";
      stub.id = c.attribute("id").value();
      stub.loc = ch.loc;
      if (stub.id.empty()) fail(ch.loc, "<ref> needs an \"id\"");
      ch.plugin = &stub;
      p.children.push_back(ch);
    } else if (tag == "include") {
      fail(loc_of(c), "<include> is not supported: merge the included file into this one");
    } else {
      fail(loc_of(c), "unknown element <" + tag + "> in " + p.what());
    }
  }
  return &p;
}

void Importer::resolve_references() {
  for (Plugin& p : plugins_)
    for (Child& c : p.children) {
      if (c.plugin->tag != "ref") continue;
      auto it = by_id_.find(c.plugin->id);
      if (it == by_id_.end()) fail(c.loc, "<ref id=\"" + c.plugin->id + "\">: no element has this id");
      c.plugin = it->second;
    }
}

// ---- Property access -------------------------------------------------------------

Prop* Importer::prop(Plugin& p, const std::string& name) {
  auto it = p.props.find(name);
  if (it == p.props.end()) return nullptr;
  it->second.used = true;
  return &it->second;
}

double Importer::get_float(Plugin& p, const std::string& name, double dflt) {
  Prop* pr = prop(p, name);
  if (!pr) return dflt;
  if (pr->kind != "float" && pr->kind != "integer")
    fail(pr->loc, p.what() + ": \"" + name + "\" must be a <float>, not <" + pr->kind + ">");
  return number_attr(pr->node, "value");
}

int Importer::get_int(Plugin& p, const std::string& name, int dflt) {
  Prop* pr = prop(p, name);
  if (!pr) return dflt;
  if (pr->kind != "integer") fail(pr->loc, p.what() + ": \"" + name + "\" must be an <integer>, not <" + pr->kind + ">");
  double x = number_attr(pr->node, "value");
  if (x != std::floor(x) || std::fabs(x) > 2e9) fail(pr->loc, p.what() + ": \"" + name + "\" is not an integer");
  return int(x);
}

bool Importer::get_bool(Plugin& p, const std::string& name, bool dflt) {
  Prop* pr = prop(p, name);
  if (!pr) return dflt;
  if (pr->kind != "boolean") fail(pr->loc, p.what() + ": \"" + name + "\" must be a <boolean>, not <" + pr->kind + ">");
  std::string v = pr->node.attribute("value").value();
  if (v == "true") return true;
  if (v == "false") return false;
  fail(pr->loc, p.what() + ": \"" + name + "\" = \"" + v + "\": expected true or false");
}

std::string Importer::get_string(Plugin& p, const std::string& name, const std::string& dflt) {
  Prop* pr = prop(p, name);
  if (!pr) return dflt;
  if (pr->kind != "string") fail(pr->loc, p.what() + ": \"" + name + "\" must be a <string>, not <" + pr->kind + ">");
  return pr->node.attribute("value").value();
}

// An RGB value: <rgb value="r, g, b"> (or one number), <spectrum value="v">
// (a constant), or <float>. Spectra given by wavelengths are refused.
D3 Importer::get_color(Plugin& p, const std::string& name, D3 dflt) {
  for (Child& c : p.children)
    if (c.name == name && c.plugin->tag == "texture")
      fail(c.loc, p.what() + ": a texture for \"" + name + "\" is not supported here (only a constant colour)");
  Prop* pr = prop(p, name);
  if (!pr) return dflt;
  if (pr->kind == "rgb") return xyz(pr->node, "value", 0.0, true);
  if (pr->kind == "float") {
    double v = number_attr(pr->node, "value");
    return d3(v, v, v);
  }
  if (pr->kind == "spectrum") {
    if (pr->node.attribute("filename"))
      fail(pr->loc, p.what() + ": \"" + name + "\": spectra from files are not supported (give <rgb>)");
    std::string v = pr->node.attribute("value").value();
    if (v.find(':') != std::string::npos)
      fail(pr->loc, p.what() + ": \"" + name + "\": spectra by wavelength are not supported (give <rgb>)");
    double x = number_attr(pr->node, "value");
    return d3(x, x, x);
  }
  fail(pr->loc, p.what() + ": \"" + name + "\" must be <rgb>, <spectrum> or <float>, not <" + pr->kind + ">");
}

D3 Importer::get_point(Plugin& p, const std::string& name, D3 dflt) {
  Prop* pr = prop(p, name);
  if (!pr) return dflt;
  if (pr->kind != "point" && pr->kind != "vector")
    fail(pr->loc, p.what() + ": \"" + name + "\" must be a <point> or <vector>, not <" + pr->kind + ">");
  return xyz(pr->node, "value", 0.0, false);
}

M4 Importer::get_transform(Plugin& p, const std::string& name) {
  Prop* pr = prop(p, name);
  if (!pr) return M4{};
  if (pr->kind != "transform")
    fail(pr->loc, p.what() + ": \"" + name + "\" must be a <transform>, not <" + pr->kind + ">");
  return pr->xf;
}

// An index of refraction: a number or one of Mitsuba's names.
double Importer::get_ior(Plugin& p, const std::string& name, const std::string& dflt) {
  Prop* pr = prop(p, name);
  std::string v = dflt;
  Loc at = p.loc;
  if (pr) {
    at = pr->loc;
    if (pr->kind == "float") return number_attr(pr->node, "value");
    if (pr->kind != "string") fail(pr->loc, p.what() + ": \"" + name + "\" must be a <float> or a <string>");
    v = pr->node.attribute("value").value();
  }
  auto it = named_iors().find(v);
  if (it == named_iors().end()) {
    std::string known;
    for (const auto& kv : named_iors()) known += (known.empty() ? "" : ", ") + kv.first;
    fail(at, p.what() + ": unknown index of refraction \"" + v + "\" (a number, or one of: " + known + ")");
  }
  return it->second;
}

Plugin* Importer::child(Plugin& p, const std::string& tag, const std::string& name) {
  Child* found = nullptr;
  for (Child& c : p.children)
    if (c.plugin->tag == tag && (name.empty() || c.name == name)) {
      if (found) fail(c.loc, p.what() + ": more than one <" + tag + ">" + (name.empty() ? "" : " \"" + name + "\""));
      found = &c;
    }
  if (!found) return nullptr;
  found->used = true;
  return found->plugin;
}

std::vector<Plugin*> Importer::children(Plugin& p, const std::string& tag) {
  std::vector<Plugin*> r;
  for (Child& c : p.children)
    if (c.plugin->tag == tag) {
      c.used = true;
      r.push_back(c.plugin);
    }
  return r;
}

void Importer::finish(Plugin& p) {
  for (auto& kv : p.props)
    if (!kv.second.used) warn(kv.second.loc, p.what() + ": property \"" + kv.first + "\" is not converted (ignored)");
  for (Child& c : p.children)
    if (!c.used)
      warn(c.loc, p.what() + ": nested <" + c.plugin->tag + "> \"" + c.plugin->type + "\" is not converted (ignored)");
}

std::string Importer::unique_name(const std::string& want) {
  std::string name = want;
  for (int k = 2; used_names_.count(name); ++k) name = want + "_" + std::to_string(k);
  used_names_.insert(name);
  return name;
}

// ---- BSDFs -------------------------------------------------------------------------

// A diffuse colour: a constant or a bitmap texture (Quasar's "texture" diffuse:
// nearest texel, wrapping).
json Importer::diffuse_reflectance(Plugin& b, const std::string& name, D3 dflt) {
  for (Child& c : b.children) {
    if (c.name != name || c.plugin->tag != "texture") continue;
    c.used = true;
    Plugin& t = *c.plugin;
    if (t.type != "bitmap") fail(t.loc, t.what() + ": only \"bitmap\" textures are supported");
    std::string file = get_string(t, "filename", "");
    if (file.empty()) fail(t.loc, t.what() + " needs a \"filename\"");
    std::string filter = get_string(t, "filter_type", "bilinear");
    if (filter != "nearest")
      warn(t.loc, t.what() + ": filter_type \"" + filter + "\": Quasar looks textures up by the nearest texel");
    std::string wrap = get_string(t, "wrap_mode", "repeat");
    if (wrap != "repeat") warn(t.loc, t.what() + ": wrap_mode \"" + wrap + "\": Quasar's textures repeat");
    if (has(t, "raw")) {
      bool raw = get_bool(t, "raw", false);
      if (raw) warn(t.loc, t.what() + ": raw = true: Quasar decodes 8- and 16-bit images from sRGB all the same");
    }
    finish(t);
    return json{{"texture", file}};
  }
  return to_json(get_color(b, name, dflt));
}

// Mitsuba's alpha (or alpha_u, alpha_v) and distribution; Quasar's microfacets are GGX.
void Importer::roughness(Plugin& b, json& out, bool anisotropic) {
  std::string dist = get_string(b, "distribution", "beckmann");
  if (dist != "ggx" && dist != "beckmann") fail(b.loc, b.what() + ": unknown distribution \"" + dist + "\"");
  if (dist == "beckmann")
    warn(b.loc, b.what() + ": distribution \"beckmann\"" + (has(b, "distribution") ? "" : " (Mitsuba's default)") +
                    " is rendered as GGX with the same alpha");
  get_bool(b, "sample_visible", true);  // a sampling choice: the same expectation
  for (const char* key : {"alpha", "alpha_u", "alpha_v"})
    for (Child& c : b.children)
      if (c.name == key && c.plugin->tag == "texture") fail(c.loc, b.what() + ": textured roughness is not supported");
  if (anisotropic && (has(b, "alpha_u") || has(b, "alpha_v"))) {
    if (has(b, "alpha")) fail(b.loc, b.what() + ": give either \"alpha\" or \"alpha_u\" and \"alpha_v\"");
    out["alpha_u"] = get_float(b, "alpha_u", 0.1);
    out["alpha_v"] = get_float(b, "alpha_v", 0.1);
  } else {
    out["alpha"] = get_float(b, "alpha", 0.1);
  }
}

// The Quasar material for the BSDF `b` (one per BSDF, shared by every shape that uses it).
std::string Importer::material_of(Plugin& bsdf) {
  auto it = material_names_.find(&bsdf);
  if (it != material_names_.end()) return it->second;
  json m = convert_bsdf(bsdf, false);
  std::string name = unique_name(bsdf.id.empty() ? bsdf.type + "_line" + std::to_string(bsdf.loc.line) : bsdf.id);
  out_["materials"][name] = m;
  origins_.push_back({"/materials/" + json_pointer_token(name), bsdf.loc.line});
  material_names_[&bsdf] = name;
  return name;
}

json Importer::convert_bsdf(Plugin& b, bool two_sided) {
  const std::string& t = b.type;
  json m = json::object();
  // Every Mitsuba BSDF but the dielectrics scatters on its front side only;
  // `twosided` makes it scatter on both.
  auto sidedness = [&] {
    if (!two_sided) m["two_sided"] = false;
  };
  auto no_specular_tint = [&](const char* key) {
    if (!has(b, key)) return;
    D3 s = get_color(b, key, d3(1, 1, 1));
    if (s.x != 1 || s.y != 1 || s.z != 1)
      fail(prop(b, key)->loc, b.what() + ": \"" + key + "\" other than 1 is not supported");
  };
  if (t == "twosided") {
    std::vector<Plugin*> inner = children(b, "bsdf");
    if (inner.size() != 1)
      fail(b.loc, b.what() + ": exactly one nested BSDF is supported (a different back side is not)");
    if (inner[0]->type == "twosided" || inner[0]->type == "null" || inner[0]->type.find("dielectric") != std::string::npos)
      fail(inner[0]->loc, b.what() + ": \"" + inner[0]->type + "\" cannot be made two-sided");
    m = convert_bsdf(*inner[0], true);
  } else if (t == "diffuse") {
    m["diffuse"] = diffuse_reflectance(b, "reflectance", d3(0.5, 0.5, 0.5));
    sidedness();
  } else if (t == "dielectric" || t == "roughdielectric" || t == "thindielectric") {
    double ior = get_ior(b, "int_ior", "bk7") / get_ior(b, "ext_ior", "air");
    json d = {{"ior", ior}};
    if (t == "roughdielectric") roughness(b, d, true);
    if (t == "thindielectric") d["thin"] = true;
    if (!(ior > 1.0) && t == "thindielectric")
      fail(b.loc, b.what() + ": int_ior / ext_ior = " + fmt_num(ior) + " <= 1: Quasar's thin sheet is denser than "
                      "what surrounds it");
    if (!(ior > 1.0))
      fail(b.loc, b.what() + ": int_ior / ext_ior = " + fmt_num(ior) +
                      " <= 1: Quasar's dielectric is denser inside (against the normal); flip the shape's normals "
                      "and swap the indices");
    no_specular_tint("specular_reflectance");
    no_specular_tint("specular_transmittance");
    m["dielectric"] = d;
  } else if (t == "conductor" || t == "roughconductor") {
    json c = json::object();
    std::string material = get_string(b, "material", "none");
    bool mirror = false;
    if (has(b, "eta") || has(b, "k")) {
      if (has(b, "material")) fail(b.loc, b.what() + ": give either \"material\" or \"eta\" and \"k\"");
      c["eta"] = to_json(get_color(b, "eta", d3(0, 0, 0)));
      c["k"] = to_json(get_color(b, "k", d3(1, 1, 1)));
    } else if (material == "none") {
      mirror = true;  // Mitsuba's default: eta 0, k 1, a perfect reflector
    } else {
      auto it = named_conductors().find(material);
      if (it == named_conductors().end()) {
        std::string known;
        for (const auto& kv : named_conductors()) known += (known.empty() ? "" : ", ") + kv.first;
        fail(prop(b, "material")->loc,
             b.what() + ": material \"" + material + "\" is not in Quasar's table (" + known +
                 ", none; or give eta and k)");
      }
      const ConductorIor& ci = it->second;
      c["eta"] = {ci.eta[0], ci.eta[1], ci.eta[2]};
      c["k"] = {ci.k[0], ci.k[1], ci.k[2]};
    }
    D3 spec = get_color(b, "specular_reflectance", d3(1, 1, 1));
    if (t == "conductor" && mirror) {
      m["mirror"] = to_json(spec);  // a perfect reflector times the tint: Quasar's mirror
    } else {
      if (mirror) c["f0"] = json::array({1.0, 1.0, 1.0});
      if (spec.x != 1 || spec.y != 1 || spec.z != 1) c["specular"] = to_json(spec);
      if (t == "roughconductor") roughness(b, c, true);
      else c["alpha"] = 0.0;
      m["conductor"] = c;
    }
    sidedness();
  } else if (t == "plastic" || t == "roughplastic") {
    json p = json::object();
    p["diffuse"] = to_json(get_color(b, "diffuse_reflectance", d3(0.5, 0.5, 0.5)));
    p["ior"] = get_ior(b, "int_ior", "polypropylene") / get_ior(b, "ext_ior", "air");
    if (!(p["ior"].get<double>() > 1.0)) fail(b.loc, b.what() + ": int_ior / ext_ior must exceed 1");
    if (t == "roughplastic") roughness(b, p, false);
    else p["alpha"] = 0.0;
    p["nonlinear"] = get_bool(b, "nonlinear", false);
    no_specular_tint("specular_reflectance");
    m["plastic"] = p;
    sidedness();
  } else if (t == "null") {
    fail(b.loc, b.what() + ": a null BSDF is only supported on a shape with an interior medium (a medium's "
                           "index-matched boundary) or an area emitter (an invisible light)");
  } else {
    fail(b.loc, b.what() +
                    " is not supported (BSDFs: diffuse, dielectric, roughdielectric, thindielectric, conductor, "
                    "roughconductor, plastic, roughplastic, twosided, null)");
  }
  finish(b);
  return m;
}

// ---- Shapes ------------------------------------------------------------------------

// Angle-weighted vertex normals from the faces (Mitsuba's, for a mesh read without normals).
void vertex_normals(TriMesh& m) {
  std::vector<D3> acc(m.p.size());
  for (size_t i = 0; i < m.idx.size(); i += 3) {
    D3 p[3];
    for (int k = 0; k < 3; ++k) p[k] = d3(m.p[m.idx[i + k]].x, m.p[m.idx[i + k]].y, m.p[m.idx[i + k]].z);
    D3 n = normalized(cross(p[1] - p[0], p[2] - p[0]));
    if (!(length(n) > 0)) continue;
    for (int k = 0; k < 3; ++k) {
      D3 e1 = normalized(p[(k + 1) % 3] - p[k]), e2 = normalized(p[(k + 2) % 3] - p[k]);
      double angle = std::acos(std::max(-1.0, std::min(1.0, dot(e1, e2))));
      acc[m.idx[i + k]] = acc[m.idx[i + k]] + n * angle;
    }
  }
  m.n.clear();
  for (const D3& a : acc) {
    D3 n = normalized(a);
    m.n.push_back(v3(float(n.x), float(n.y), float(n.z)));
  }
}

TriMesh Importer::shape_mesh(Plugin& s, const M4& to_world, json* sphere) {
  TriMesh m;
  const std::string& t = s.type;
  // Mitsuba's analytic shapes (rectangle, disk) keep their front side under a
  // mirroring to_world (their normal goes by the inverse transpose); meshes
  // take theirs from the transformed winding.
  bool keep_front = false;
  auto quad = [&](D3 a, D3 b, D3 c, D3 d) {
    uint32_t base = uint32_t(m.p.size());
    for (D3 p : {a, b, c, d}) m.p.push_back(v3(float(p.x), float(p.y), float(p.z)));
    const float uv[8] = {0, 0, 1, 0, 1, 1, 0, 1};
    m.uv.insert(m.uv.end(), uv, uv + 8);
    m.idx.insert(m.idx.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
  };
  if (t == "rectangle") {
    quad(d3(-1, -1, 0), d3(1, -1, 0), d3(1, 1, 0), d3(-1, 1, 0));
    keep_front = true;
  } else if (t == "cube") {
    // Mitsuba's cube of [-1, 1]^3 (src/shapes/cube.cpp): each face's corners
    // in its order, counter-clockwise seen from outside, with uv (0, 1),
    // (1, 1), (1, 0), (0, 0) and triangles (0 1 2) (3 0 2). The
    // parametrisation matters beyond textures: an anisotropic roughness
    // follows dp/du.
    const double faces[6][4][3] = {
        {{1, -1, -1}, {1, -1, 1}, {-1, -1, 1}, {-1, -1, -1}}, {{1, 1, -1}, {-1, 1, -1}, {-1, 1, 1}, {1, 1, 1}},
        {{1, -1, -1}, {1, 1, -1}, {1, 1, 1}, {1, -1, 1}},     {{1, -1, 1}, {1, 1, 1}, {-1, 1, 1}, {-1, -1, 1}},
        {{-1, -1, 1}, {-1, 1, 1}, {-1, 1, -1}, {-1, -1, -1}}, {{1, 1, -1}, {1, -1, -1}, {-1, -1, -1}, {-1, 1, -1}}};
    const float corner_uv[8] = {0, 1, 1, 1, 1, 0, 0, 0};
    for (const auto& f : faces) {
      uint32_t base = uint32_t(m.p.size());
      for (const auto& c : f) m.p.push_back(v3(float(c[0]), float(c[1]), float(c[2])));
      m.uv.insert(m.uv.end(), corner_uv, corner_uv + 8);
      m.idx.insert(m.idx.end(), {base, base + 1, base + 2, base + 3, base, base + 2});
    }
  } else if (t == "disk") {
    // An exact disk (FEAT_ANALYTIC) when to_world keeps it a circle (its
    // first two columns orthogonal and of one length), else a fan.
    D3 c0 = d3(to_world.m[0][0], to_world.m[1][0], to_world.m[2][0]);
    D3 c1 = d3(to_world.m[0][1], to_world.m[1][1], to_world.m[2][1]);
    const double l0 = length(c0), l1 = length(c1);
    if (l0 > 0 && std::fabs(l0 - l1) <= 1e-6 * l0 && std::fabs(dot(c0, c1)) <= 1e-6 * l0 * l0) {
      D3 n = normalized(xform_vector(cofactor3(to_world), d3(0, 0, 1)));
      if (get_bool(s, "flip_normals", false)) n = d3(-n.x, -n.y, -n.z);
      (*sphere)["shape"] = "disk";
      (*sphere)["center"] = to_json(xform_point(to_world, d3(0, 0, 0)));
      (*sphere)["normal"] = to_json(n);
      (*sphere)["radius"] = l0;
      return m;
    }
    m.p.push_back(v3(0, 0, 0));
    m.uv.insert(m.uv.end(), {0.0f, 0.0f});
    for (int i = 0; i < kDiskSegments; ++i) {
      double a = 2 * M_PI * i / kDiskSegments;
      m.p.push_back(v3(float(std::cos(a)), float(std::sin(a)), 0));
      m.uv.insert(m.uv.end(), {1.0f, float(double(i) / kDiskSegments)});  // Mitsuba's (r, phi / 2pi)
      uint32_t next = uint32_t(1 + (i + 1) % kDiskSegments);
      m.idx.insert(m.idx.end(), {0u, uint32_t(1 + i), next});
    }
    keep_front = true;
  } else if (t == "sphere") {
    // Quasar's icosphere: its centre and radius in world space (the to_world
    // must be a similarity, which maps a sphere to a sphere).
    D3 c = get_point(s, "center", d3(0, 0, 0));
    double r = get_float(s, "radius", 1.0);
    if (!(r > 0)) fail(s.loc, s.what() + ": radius must be positive");
    D3 cols[3] = {d3(to_world.m[0][0], to_world.m[1][0], to_world.m[2][0]),
                  d3(to_world.m[0][1], to_world.m[1][1], to_world.m[2][1]),
                  d3(to_world.m[0][2], to_world.m[1][2], to_world.m[2][2])};
    double l0 = length(cols[0]), l1 = length(cols[1]), l2 = length(cols[2]);
    const double tol = 1e-6 * std::max({l0, l1, l2});
    if (std::fabs(l0 - l1) > tol || std::fabs(l0 - l2) > tol || std::fabs(dot(cols[0], cols[1])) > tol * l0 ||
        std::fabs(dot(cols[0], cols[2])) > tol * l0 || std::fabs(dot(cols[1], cols[2])) > tol * l0)
      fail(s.loc, s.what() + ": to_world is not a similarity (an ellipsoid): not supported for a sphere");
    (*sphere)["shape"] = "sphere";
    (*sphere)["center"] = to_json(xform_point(to_world, c));
    (*sphere)["radius"] = r * l0;
    // Exact (FEAT_ANALYTIC), as Mitsuba's; convert_shape falls back to an
    // icosphere where an exact sphere cannot go (an interior medium).
    (*sphere)["exact"] = true;
    return m;
  } else if (t == "obj" || t == "ply") {
    Prop* f = prop(s, "filename");
    if (!f || f->kind != "string") fail(s.loc, s.what() + " needs a <string name=\"filename\">");
    json name = f->node.attribute("value").value();
    const std::string shown = name.get<std::string>();
    std::string path;
    try {
      path = resolve_scene_file(JNode(name, "", ctx_));
      const size_t left = opt_.max_triangles > triangles_ ? opt_.max_triangles - triangles_ : 0;
      m = load_mesh_file(path, shown, left);
    } catch (const SceneError& e) {
      fail(f->loc, s.what() + ": " + e.message());
    } catch (const MeshFileError& e) {
      fail(f->loc, s.what() + ": " + e.what());
    }
    // Mitsuba's v runs down the image (v = 0 is the top row) and it flips
    // OBJ texture coordinates by default (flip_tex_coords); Quasar's v = 0 is
    // the bottom row, as in OBJ. So Quasar's v is the file's when Mitsuba
    // flips, and 1 - the file's when it does not (a PLY by default).
    bool flip_tc = get_bool(s, "flip_tex_coords", t == "obj");
    if (!m.uv.empty() && !flip_tc)
      for (size_t i = 1; i < m.uv.size(); i += 2) m.uv[i] = 1.0f - m.uv[i];
    if (get_bool(s, "face_normals", false)) m.n.clear();
    else if (m.n.empty()) vertex_normals(m);
  } else {
    fail(s.loc, s.what() + " is not supported (shapes: obj, ply, rectangle, cube, disk, sphere)");
  }
  // Rectangle, cube and disk: Mitsuba's v = 0 is the image's top row
  // (measured with Mitsuba 3.9.1: a rectangle's v = (y + 1) / 2 shows the
  // bottom row at y = +1), Quasar's the bottom row.
  if (t != "obj" && t != "ply")
    for (size_t i = 1; i < m.uv.size(); i += 2) m.uv[i] = 1.0f - m.uv[i];

  // Bake to_world (double precision).
  const M4 nm = cofactor3(to_world);
  for (vec3& p : m.p) {
    D3 q = xform_point(to_world, d3(p.x, p.y, p.z));
    p = v3(float(q.x), float(q.y), float(q.z));
  }
  for (vec3& n : m.n) {
    D3 q = normalized(xform_vector(nm, d3(n.x, n.y, n.z)));
    n = v3(float(q.x), float(q.y), float(q.z));
  }
  if (keep_front && det3(to_world) < 0)
    for (size_t i = 0; i < m.idx.size(); i += 3) std::swap(m.idx[i + 1], m.idx[i + 2]);
  if (get_bool(s, "flip_normals", false)) {
    for (size_t i = 0; i < m.idx.size(); i += 3) std::swap(m.idx[i + 1], m.idx[i + 2]);
    for (vec3& n : m.n) n = v3(-n.x, -n.y, -n.z);
  }
  return m;
}

json Importer::convert_medium(Plugin& md) {
  if (md.type != "homogeneous")
    fail(md.loc, md.what() + " is not supported (media: homogeneous)");
  for (Child& c : md.children)
    if (c.plugin->tag == "volume") fail(c.loc, md.what() + ": a <volume> (a varying medium) is not supported");
  double scale = get_float(md, "scale", 1.0);
  D3 ss, sa;
  if (has(md, "sigma_s") || has(md, "sigma_a")) {
    if (has(md, "sigma_t") || has(md, "albedo"))
      fail(md.loc, md.what() + ": give either sigma_t and albedo or sigma_s and sigma_a");
    ss = get_color(md, "sigma_s", d3(0, 0, 0)) * scale;
    sa = get_color(md, "sigma_a", d3(0, 0, 0)) * scale;
  } else {
    D3 st = get_color(md, "sigma_t", d3(1, 1, 1)), al = get_color(md, "albedo", d3(0.75, 0.75, 0.75));
    ss = d3(st.x * al.x, st.y * al.y, st.z * al.z) * scale;
    sa = d3(st.x * (1 - al.x), st.y * (1 - al.y), st.z * (1 - al.z)) * scale;
  }
  get_bool(md, "sample_emitters", true);  // a sampling choice
  json j = {{"sigma_s", to_json(ss)}, {"sigma_a", to_json(sa)}};
  Plugin* ph = child(md, "phase");
  double g = 0.0;
  if (ph) {
    if (ph->type == "hg") g = get_float(*ph, "g", 0.8);
    else if (ph->type != "isotropic")
      fail(ph->loc, ph->what() + ": phase function \"" + ph->type + "\" is not supported (isotropic, hg)");
    finish(*ph);
  }
  j["g"] = g;
  finish(md);
  return j;
}

void Importer::convert_shape(Plugin& s) {
  const size_t index = out_["objects"].size();
  json o = json::object();
  o["name"] = s.id.empty() ? s.type + "_line" + std::to_string(s.loc.line) : s.id;
  const M4 to_world = get_transform(s, "to_world");
  json sphere;
  TriMesh m = shape_mesh(s, to_world, &sphere);
  if (!sphere.is_null()) {
    o.update(sphere);
  } else {
    triangles_ += m.triangles();
    if (triangles_ > opt_.max_triangles) fail(s.loc, s.what() + ": more triangles than the scene's limit");
    json vs = json::array(), is = json::array(), ns = json::array(), uvs = json::array();
    for (const vec3& p : m.p) vs.push_back({p.x, p.y, p.z});
    for (size_t i = 0; i < m.idx.size(); i += 3) is.push_back({m.idx[i], m.idx[i + 1], m.idx[i + 2]});
    for (const vec3& n : m.n) ns.push_back({n.x, n.y, n.z});
    for (size_t i = 0; i + 1 < m.uv.size(); i += 2) uvs.push_back({m.uv[i], m.uv[i + 1]});
    o["shape"] = "mesh";
    o["vertices"] = vs;
    o["indices"] = is;
    if (!m.n.empty()) o["normals"] = ns;
    if (!m.uv.empty()) o["uvs"] = uvs;
  }

  Plugin* bsdf = child(s, "bsdf");
  Plugin* emitter = child(s, "emitter");
  Plugin* interior = child(s, "medium", "interior");
  if (Plugin* ext = child(s, "medium", "exterior"))
    fail(ext->loc, s.what() + ": an exterior medium is not supported (Quasar has vacuum around every medium)");
  for (Child& c : s.children)
    if (c.plugin->tag == "medium" && c.name != "interior" && c.name != "exterior")
      fail(c.loc, s.what() + ": a medium must be named \"interior\" (or \"exterior\")");

  if (interior && o.value("exact", false)) {
    // A medium's boundary is a closed triangle mesh (media.cpp).
    o.erase("exact");
    o["subdivisions"] = kSphereSubdivisions;
    triangles_ += size_t(20) << (2 * kSphereSubdivisions);
    if (triangles_ > opt_.max_triangles) fail(s.loc, s.what() + ": more triangles than the scene's limit");
    warn(s.loc, s.what() + ": a sphere holding a medium becomes an icosphere of " +
                    std::to_string(20 << (2 * kSphereSubdivisions)) + " triangles (smooth normals)");
  }

  if (emitter) {
    if (emitter->type != "area")
      fail(emitter->loc, emitter->what() + ": only an \"area\" emitter can be attached to a shape");
    o["emission"] = {{"radiance", to_json(get_color(*emitter, "radiance", d3(1, 1, 1)))}};
    finish(*emitter);
  }
  if (interior) o["medium"] = convert_medium(*interior);

  if (bsdf && bsdf->type == "null") {
    if (interior) {
      const std::string name = "(index matched)";
      if (!out_["materials"].contains(name)) out_["materials"][name] = {{"index_matched", true}};
      used_names_.insert(name);
      o["material"] = name;
    } else if (emitter) {
      o["emission"]["invisible"] = true;
    } else {
      warn(s.loc, s.what() + " has a null BSDF and neither an emitter nor a medium: it is invisible; skipped");
      finish(*bsdf);
      finish(s);
      return;
    }
    finish(*bsdf);
  } else if (bsdf) {
    o["material"] = material_of(*bsdf);
  } else {
    // Mitsuba's default BSDF: a one-sided diffuse of reflectance 0.5.
    const std::string name = "(mitsuba default diffuse)";
    if (!out_["materials"].contains(name))
      out_["materials"][name] = {{"diffuse", {0.5, 0.5, 0.5}}, {"two_sided", false}};
    used_names_.insert(name);
    o["material"] = name;
  }
  finish(s);
  out_["objects"].push_back(o);
  origins_.push_back({"/objects/" + std::to_string(index), s.loc.line});
}

// ---- Emitters, sensor, integrator --------------------------------------------------

void Importer::convert_emitter(Plugin& e) {
  const size_t index = out_["lights"].size();
  json l = json::object();
  if (e.type == "point") {
    M4 xf = get_transform(e, "to_world");
    D3 pos = get_point(e, "position", d3(0, 0, 0));
    l = {{"type", "point"}, {"position", to_json(xform_point(xf, pos))},
         {"intensity", to_json(get_color(e, "intensity", d3(1, 1, 1)))}};
  } else if (e.type == "directional") {
    M4 xf = get_transform(e, "to_world");
    D3 dir = has(e, "direction") ? get_point(e, "direction", d3(0, 0, 1)) : xform_vector(xf, d3(0, 0, 1));
    if (!(length(dir) > 0)) fail(e.loc, e.what() + ": zero direction");
    l = {{"type", "directional"}, {"direction", to_json(normalized(dir))},
         {"irradiance", to_json(get_color(e, "irradiance", d3(1, 1, 1)))}};
  } else if (e.type == "spot") {
    M4 xf = get_transform(e, "to_world");
    for (Child& c : e.children)
      if (c.plugin->tag == "texture") fail(c.loc, e.what() + ": a projected texture is not supported");
    double cutoff = get_float(e, "cutoff_angle", 20.0);
    double beam = get_float(e, "beam_width", cutoff * 3.0 / 4.0);
    l = {{"type", "spot"}, {"position", to_json(xform_point(xf, d3(0, 0, 0)))},
         {"direction", to_json(normalized(xform_vector(xf, d3(0, 0, 1))))},
         {"intensity", to_json(get_color(e, "intensity", d3(1, 1, 1)))}, {"cutoff_angle", cutoff},
         {"beam_width", beam}};
  } else if (e.type == "constant") {
    l = {{"type", "environment"}, {"radiance", to_json(get_color(e, "radiance", d3(1, 1, 1)))}};
  } else if (e.type == "area") {
    fail(e.loc, e.what() + ": an area emitter must be nested in a shape");
  } else {
    fail(e.loc, e.what() + " is not supported (emitters: area, point, directional, spot, constant)");
  }
  finish(e);
  out_["lights"].push_back(l);
  origins_.push_back({"/lights/" + std::to_string(index), e.loc.line});
}

void Importer::convert_sensor(Plugin& s) {
  if (s.type == "thinlens") {
    warn(s.loc, s.what() + ": rendered as a pinhole camera (no depth of field)");
    get_float(s, "aperture_radius", 0);
    get_float(s, "focus_distance", 0);
  } else if (s.type != "perspective") {
    fail(s.loc, s.what() + " is not supported (sensors: perspective, thinlens as a pinhole)");
  }
  const M4 xf = get_transform(s, "to_world");
  if (det3(xf) < 0) fail(s.loc, s.what() + ": to_world mirrors the image: not supported");
  D3 pos = xform_point(xf, d3(0, 0, 0)), dir = normalized(xform_vector(xf, d3(0, 0, 1)));
  D3 up = normalized(xform_vector(xf, d3(0, 1, 0)));
  // Film first: the field of view's axis needs the aspect ratio.
  int w = 768, h = 576;
  if (Plugin* film = child(s, "film")) {
    if (film->type != "hdrfilm" && film->type != "specfilm")
      fail(film->loc, film->what() + ": film \"" + film->type + "\" is not supported (hdrfilm)");
    w = get_int(*film, "width", 768);
    h = get_int(*film, "height", 576);
    for (const char* k : {"file_format", "pixel_format", "component_format"}) get_string(*film, k, "");
    Plugin* rf = child(*film, "rfilter");
    if (!rf || rf->type != "box")
      warn(rf ? rf->loc : film->loc, film->what() + ": reconstruction filter \"" + (rf ? rf->type : "gaussian") +
                                         "\"" + (rf ? "" : " (Mitsuba's default)") +
                                         ": Quasar averages samples over each pixel (a box filter)");
    if (rf) finish(*rf);
    finish(*film);
  }
  if (w < 1 || h < 1 || w > 16384 || h > 16384) fail(s.loc, s.what() + ": film size out of range [1, 16384]");
  // Mitsuba's field of view is along fov_axis (default x); Quasar's is vertical.
  double tan_half;
  std::string axis = get_string(s, "fov_axis", "x");
  if (has(s, "fov")) {
    if (has(s, "focal_length")) fail(s.loc, s.what() + ": give either fov or focal_length");
    double fov = get_float(s, "fov", 0);
    if (!(fov > 0 && fov < 180)) fail(prop(s, "fov")->loc, s.what() + ": fov must lie in (0, 180) degrees");
    tan_half = std::tan(fov * M_PI / 360.0);
  } else {
    // A 35 mm equivalent focal length: the field of view across the 36 x 24 mm diagonal.
    std::string f = get_string(s, "focal_length", "50mm");
    char* end = nullptr;
    double mm = std::strtod(f.c_str(), &end);
    if (end == f.c_str() || std::string(end) != "mm" || !(mm > 0))
      fail(prop(s, "focal_length") ? prop(s, "focal_length")->loc : s.loc,
           s.what() + ": focal_length \"" + f + "\": expected millimetres, e.g. \"50mm\"");
    tan_half = std::sqrt(36.0 * 36.0 + 24.0 * 24.0) / (2.0 * mm);
    axis = "diagonal";
  }
  const double aspect = double(w) / h;
  if (axis == "smaller") axis = w < h ? "x" : "y";
  if (axis == "larger") axis = w > h ? "x" : "y";
  double tan_v;
  if (axis == "y") tan_v = tan_half;
  else if (axis == "x") tan_v = tan_half / aspect;
  else if (axis == "diagonal") tan_v = tan_half / std::sqrt(1.0 + aspect * aspect);
  else fail(prop(s, "fov_axis")->loc, s.what() + ": fov_axis \"" + axis + "\" (x, y, diagonal, smaller, larger)");
  double fov_v = 2.0 * std::atan(tan_v) * 180.0 / M_PI;
  for (const char* clip : {"near_clip", "far_clip"})
    if (has(s, clip)) {
      get_float(s, clip, 0);
      warn(prop(s, clip)->loc, s.what() + ": " + clip + " is ignored (Quasar does not clip)");
    }
  for (const char* k : {"principal_point_offset_x", "principal_point_offset_y"})
    if (get_float(s, k, 0.0) != 0.0) fail(prop(s, k)->loc, s.what() + ": a principal point offset is not supported");
  out_["camera"] = {{"position", to_json(pos)}, {"look_at", to_json(pos + dir)}, {"up", to_json(up)},
                    {"fov", fov_v}, {"resolution", {w, h}}};
  if (Plugin* sm = child(s, "sampler")) {
    static const std::set<std::string> kSamplers = {"independent", "stratified", "multijitter", "orthogonal",
                                                    "ldsampler"};
    if (!kSamplers.count(sm->type)) fail(sm->loc, sm->what() + ": unknown sampler");
    if (sm->type != "independent")
      warn(sm->loc, sm->what() + ": Quasar draws its own sample pattern (the sample count is kept)");
    int spp = get_int(*sm, "sample_count", 4);
    if (spp < 1) fail(sm->loc, sm->what() + ": sample_count must be at least 1");
    out_["render"]["spp"] = spp;
    finish(*sm);  // a seed or jitter setting is reported as ignored
  }
  if (Plugin* md = child(s, "medium"))
    warn(md->loc, s.what() + ": the sensor's medium is not needed: Quasar finds the medium around the camera itself");
  finish(s);
}

void Importer::convert_integrator(Plugin& i) {
  static const std::set<std::string> kPath = {"path", "volpath", "volpathmis"};
  if (!kPath.count(i.type))
    warn(i.loc, i.what() + ": Quasar renders with its own method (quasar render --method); only max_depth is read");
  // Mitsuba's max_depth counts path segments (1: emitters seen directly, 2:
  // direct light, -1: no limit); Quasar's counts scattering events, one less.
  int depth = get_int(i, "max_depth", -1);
  if (depth == 0 || depth == 1 || depth < -1)
    fail(prop(i, "max_depth")->loc, i.what() + ": max_depth " + std::to_string(depth) +
                                        " is not supported (-1, or at least 2: Quasar counts scattering events, "
                                        "Mitsuba's max_depth - 1)");
  if (depth >= 2) out_["render"]["max_depth"] = depth - 1;
  get_int(i, "rr_depth", 5);  // Russian roulette: the same expectation
  if (get_bool(i, "hide_emitters", false))
    fail(prop(i, "hide_emitters")->loc, i.what() + ": hide_emitters is not supported");
  finish(i);
}

MitsubaImport Importer::run(const std::string& text) {
  index_lines(text);
  pugi::xml_document doc;
  pugi::xml_parse_result res = doc.load_buffer(text.data(), text.size(), pugi::parse_default, pugi::encoding_utf8);
  if (!res) fail(loc_of(res.offset), std::string("XML syntax error: ") + res.description());
  pugi::xml_node scene = doc.child("scene");
  if (!scene) fail(Loc{1, 1}, "no <scene> element: not a Mitsuba scene");
  for (pugi::xml_node n : doc.children())
    if (n.type() == pugi::node_element && n != scene) fail(loc_of(n), "a second top-level element <" + std::string(n.name()) + ">");
  const std::string version = scene.attribute("version").value();
  if (version.empty()) fail(loc_of(scene), "<scene> needs a \"version\" (e.g. \"3.0.0\")");
  const int major = std::atoi(version.c_str());
  if (major < 2 || major > 3)
    fail(loc_of(scene), "scene version \"" + version + "\": only Mitsuba 2 and 3 scenes (version 2.x or 3.x) are supported");
  substitute_parameters(scene);

  for (pugi::xml_node c : scene.children()) {
    if (c.type() != pugi::node_element) continue;
    const std::string tag = c.name();
    if (tag == "default") continue;
    if (tag == "include") fail(loc_of(c), "<include> is not supported: merge the included file into this one");
    if (tag == "ref") fail(loc_of(c), "a <ref> at the top level of the scene is not supported");
    if (!plugin_tags().count(tag)) fail(loc_of(c), "unknown element <" + tag + "> in <scene>");
    top_.push_back(read_plugin(c));
  }
  resolve_references();

  out_["description"] = "Imported from the Mitsuba " + version + " scene " + file_ + " by quasar";
  out_["materials"] = json::object();
  out_["objects"] = json::array();
  out_["lights"] = json::array();
  out_["render"] = json::object();
  Plugin* sensor = nullptr;
  for (Plugin* p : top_) {
    if (p->tag == "sensor") {
      if (sensor) warn(p->loc, p->what() + ": a second sensor: only the first (line " +
                                   std::to_string(sensor->loc.line) + ") is used");
      else sensor = p;
    }
  }
  if (!sensor) fail(loc_of(scene), "the scene has no <sensor>");
  convert_sensor(*sensor);
  bool integrator = false;
  for (Plugin* p : top_) {
    if (p->tag == "integrator") {
      if (integrator) fail(p->loc, "a second <integrator>");
      integrator = true;
      convert_integrator(*p);
    } else if (p->tag == "shape") {
      convert_shape(*p);
    } else if (p->tag == "emitter") {
      convert_emitter(*p);
    }
  }
  // Top-level definitions (BSDFs, textures, media with an id) are used by
  // reference; any other top-level element, or a definition never used, is reported.
  for (Plugin* p : top_) {
    if (p->tag == "sensor" || p->tag == "integrator" || p->tag == "shape" || p->tag == "emitter") continue;
    bool referenced = false;
    for (const Plugin& q : plugins_)
      for (const Child& c : q.children) referenced = referenced || c.plugin == p;
    if (!referenced) warn(p->loc, p->what() + " is never used (ignored)");
  }
  // Quasar never counts an index-matched crossing as a scattering event;
  // Mitsuba's `path` integrator counts a null BSDF's pass-through as a bounce.
  if (out_["render"].contains("max_depth") && out_["materials"].contains("(index matched)"))
    for (Plugin* p : top_)
      if (p->tag == "integrator")
        warn(p->loc, p->what() + ": max_depth with null boundaries: Quasar does not count their crossings as "
                                 "scattering events, Mitsuba's path integrator does; the caps may differ");
  if (out_["lights"].empty()) out_.erase("lights");
  if (out_["render"].empty()) out_.erase("render");

  MitsubaImport r;
  r.scene = std::move(out_);
  r.warnings = std::move(warnings_);
  r.origins = std::move(origins_);
  return r;
}

}  // namespace

bool is_mitsuba_path(const std::string& path) {
  if (path.size() < 4) return false;
  std::string ext = path.substr(path.size() - 4);
  for (char& c : ext) c = char(std::tolower((unsigned char)c));
  return ext == ".xml";
}

MitsubaImport import_mitsuba_string(const std::string& xml_text, const std::string& virtual_path,
                                    const std::string& base_dir, const MitsubaImportOptions& opt) {
  Importer im(virtual_path, base_dir, opt);
  return im.run(xml_text);
}

MitsubaImport import_mitsuba_file(const std::string& path, const MitsubaImportOptions& opt) {
  std::string base;
  std::string text = read_scene_file(path, &base);
  return import_mitsuba_string(text, path, base, opt);
}

Scene load_mitsuba_scene(const std::string& path, const SceneLimits& limits,
                         const std::map<std::string, std::string>& defines) {
  MitsubaImportOptions opt;
  opt.defines = defines;
  opt.max_triangles = limits.max_triangles;
  opt.confine_paths = limits.confine_paths;
  MitsubaImport im = import_mitsuba_file(path, opt);
  size_t slash = path.find_last_of('/');
  std::string base = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  Scene scene;
  try {
    // Invalid UTF-8 from the XML (names, file names) is replaced, never thrown.
    scene = load_scene_from_string(im.scene.dump(-1, ' ', false, json::error_handler_t::replace), path, base, limits);
  } catch (const SceneError& e) {
    // Name the XML line of the object or material the loader refused.
    const std::string& ptr = e.json_path();
    for (const auto& o : im.origins)
      if (ptr == o.first || ptr.compare(0, o.first.size() + 1, o.first + "/") == 0)
        throw SceneError(path, "", e.message() + " (converted to " + ptr + ")", o.second, 1);
    throw SceneError(path, "", e.message() + (ptr.empty() ? "" : " (in the converted scene at " + ptr + ")"));
  }
  scene.warnings.insert(scene.warnings.begin(), im.warnings.begin(), im.warnings.end());
  return scene;
}

}  // namespace quasar
