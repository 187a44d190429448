// scene_loader.cpp: a scene file to a Scene (scene.h, docs/scene-format.md).
//
// The order: camera, the global "split" criterion, materials, objects (each:
// shape, transform, material, emission -> visible triangles and/or an area
// light), the "lights" block, bounds, light selection, feature mask.
#include <algorithm>
#include <cctype>
#include <cfloat>
#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

#include "io/files.h"
#include "kernels/shared/path_depth.h"
#include "scene/import_gltf.h"
#include "scene/import_mitsuba.h"
#include "scene/import_gltf.h"
#include "scene/lights.h"
#include "scene/materials.h"
#include "scene/media.h"
#include "scene/scene.h"
#include "scene/shapes.h"

namespace quasar {
namespace {

std::string compose(const std::string& file, const std::string& json_path, const std::string& message, int line,
                    int column) {
  if (line > 0) return file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + message;
  if (!json_path.empty()) return file + ": " + json_path + ": " + message;
  return file + ": " + message;
}

void set3(float* dst, vec3 v) {
  dst[0] = v.x;
  dst[1] = v.y;
  dst[2] = v.z;
}

// Line and column (1-based) of the 0-based byte `offset` of `text`.
void line_column(const std::string& text, size_t offset, int* line, int* column) {
  offset = std::min(offset, text.size());
  int l = 1;
  size_t line_start = 0;
  for (size_t i = 0; i < offset; ++i)
    if (text[i] == '\n') {
      ++l;
      line_start = i + 1;
    }
  *line = l;
  *column = int(offset - line_start) + 1;
}

// nlohmann's parse_error.byte is the 1-based position of the last character
// read, the end of the offending token: step back to the token's start.
size_t token_start(const std::string& text, size_t byte) {
  size_t i = std::min(byte > 0 ? byte - 1 : 0, text.size());
  if (i >= text.size()) return i;
  if (text[i] == '"') {
    size_t j = i;
    while (j > 0) {
      --j;
      if (text[j] == '"' && (j == 0 || text[j - 1] != '\\')) return j;
    }
    return i;
  }
  auto word = [](char c) { return std::isalnum((unsigned char)c) || c == '.' || c == '+' || c == '-'; };
  while (i > 0 && word(text[i]) && word(text[i - 1])) --i;
  return i;
}

// Finds the first key repeated in one object while nlohmann parses (it would
// keep the last silently, and a typo'd override must never pass): a stack of
// the open objects and arrays, each with the keys seen and its JSON pointer.
class DuplicateKeyFinder {
 public:
  using json = nlohmann::json;
  bool operator()(int, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        open_.push_back({event == json::parse_event_t::object_start, child_path(), "", 0, {}});
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        open_.pop_back();
        break;
      case json::parse_event_t::key: {
        Open& o = open_.back();
        o.key = parsed.get<std::string>();
        if (!o.keys.insert(o.key).second && message_.empty()) {
          path_ = o.path.empty() ? "/" : o.path;
          message_ = "duplicate key \"" + o.key + "\" (each key may appear once in an object)";
        }
        break;
      }
      case json::parse_event_t::value:
        if (!open_.empty() && !open_.back().object) ++open_.back().count;
        break;
    }
    return true;
  }
  const std::string& message() const { return message_; }
  const std::string& path() const { return path_; }

 private:
  struct Open {
    bool object;
    std::string path, key;  // key: the last key read (objects)
    size_t count;           // elements so far (arrays)
    std::set<std::string> keys;
  };
  // The pointer of a value starting now: its parent's plus its key or index.
  std::string child_path() {
    if (open_.empty()) return "";
    Open& p = open_.back();
    return p.path + "/" + (p.object ? json_pointer_token(p.key) : std::to_string(p.count++));
  }
  std::vector<Open> open_;
  std::string message_, path_;
};

nlohmann::json parse_json(const std::string& text, const std::string& file) {
  try {
    DuplicateKeyFinder duplicates;
    nlohmann::json j = nlohmann::json::parse(text, std::ref(duplicates));
    if (!duplicates.message().empty()) throw SceneError(file, duplicates.path(), duplicates.message());
    return j;
  } catch (const nlohmann::json::parse_error& e) {
    int line, column;
    line_column(text, token_start(text, e.byte), &line, &column);
    std::string detail = e.what();
    size_t colon = detail.find(": ", detail.find("parse error"));
    if (colon != std::string::npos) detail = detail.substr(colon + 2);
    throw SceneError(file, "", "JSON syntax error: " + detail, line, column);
  } catch (const nlohmann::json::exception& e) {
    // "number overflow parsing '1e999'" has no position: find the literal.
    std::string detail = e.what();
    size_t q0 = detail.find('\''), q1 = detail.rfind('\'');
    int line = 0, column = 0;
    if (q0 != std::string::npos && q1 > q0 + 1) {
      size_t at = text.find(detail.substr(q0 + 1, q1 - q0 - 1));
      if (at != std::string::npos) line_column(text, at, &line, &column);
    }
    size_t close = detail.find("] ");
    if (close != std::string::npos) detail = detail.substr(close + 2);
    throw SceneError(file, "", "JSON error: " + detail, line, column);
  }
}

CameraDesc parse_camera(const JNode& c) {
  c.allow_keys({"position", "look_at", "up", "fov", "resolution"});
  CameraDesc cam{};
  vec3 pos = c.at("position").vec(-1e15, 1e15), at = c.at("look_at").vec(-1e15, 1e15);
  vec3 up = c.has("up") ? c.at("up").vec() : v3(0, 1, 0);
  vec3 dir = vsub(at, pos);
  if (!(vlen(dir) > 0.0f)) c.at("look_at").fail("look_at equals position");
  if (!(vlen(vcross(vnormalize(dir), vnormalize(up))) > 1e-4f))
    (c.has("up") ? c.at("up") : c).fail("up is zero or parallel to the view direction");
  set3(cam.pos, pos);
  set3(cam.look_at, at);
  set3(cam.up, up);
  cam.fov_deg = float(c.number_or("fov", 40.0, 0.01, 179.0));
  cam.width = cam.height = 256;
  if (c.has("resolution")) {
    JNode r = c.at("resolution");
    r.array(2, 2);
    cam.width = r[0].integer(1, 16384);
    cam.height = r[1].integer(1, 16384);
    if (size_t(cam.width) * size_t(cam.height) > kMaxImagePixels) r.fail("more than 2^26 pixels");
  }
  return cam;
}

// The object's emission block, or radiance 0 when it has none.
struct Emission {
  bool on = false;
  vec3 radiance = {0, 0, 0};
  bool two_sided = false, invisible = false;
};

Emission parse_emission(const JNode& o) {
  Emission em;
  if (!o.has("emission")) return em;
  JNode e = o.at("emission");
  e.allow_keys({"radiance", "two_sided", "invisible"});
  JNode r = e.at("radiance");
  em.radiance = r.vec(0.0, 1e12);
  if (!(vlum(em.radiance) > 0.0f)) r.fail("zero emission: an emitter must emit in some channel");
  em.two_sided = e.boolean_or("two_sided", false);
  em.invisible = e.boolean_or("invisible", false);
  em.on = true;
  return em;
}

// An exact sphere or a disk: one primitive (intersect.h, "Analytic
// primitives"). Its tri_pos entry is the centre and the corners of its box
// (rounded outward), which is all the BVH builder reads; host/device/
// device_scene.cpp writes the traversal record from the TriShade.
void add_analytic_object(const JNode& o, const AnalyticShape& an, Scene& scene) {
  const Emission em = parse_emission(o);
  const std::string what = an.kind == PRIM_SPHERE ? "an exact sphere" : "a disk";
  if (o.has("sensor")) o.at("sensor").fail(what + " cannot be a sensor (an illuminance map holds one value per triangle)" +
                                           (an.kind == PRIM_SPHERE ? ": set \"exact\": false" : ""));
  if (o.has("medium")) o.at("medium").fail(what + " cannot hold a medium" +
                                           std::string(an.kind == PRIM_SPHERE ? ": set \"exact\": false" : ""));
  int material = -1;
  if (o.has("material")) material = find_material(scene, o.at("material"));
  else if (!em.invisible) o.fail("missing key \"material\"");
  const double r = an.radius;
  const double area = (an.kind == PRIM_SPHERE ? 4.0 : 1.0) * M_PI * r * r;
  if (!(area > 0.0) || area > double(FLT_MAX)) o.at("radius").fail("area " + fmt_num(area) + " is zero or overflows a float");
  const int prim = em.invisible ? -1 : int(scene.shade.size());
  int light = -1;
  if (em.on)
    light = add_analytic_light(scene, an, em.radiance,
                               (em.two_sided ? LIGHT_TWO_SIDED : 0) | (em.invisible ? LIGHT_INVISIBLE : 0), prim);
  if (em.invisible) return;
  TriShade sh;
  std::memset(&sh, 0, sizeof sh);
  sh.material = material;
  sh.light = light;
  sh.medium = -1;
  sh.area = float(area);
  sh.flags = an.kind == PRIM_SPHERE ? TRI_SPHERE : TRI_DISK;
  set3(sh.n0, an.center);
  sh.uv[0] = an.radius;
  if (an.kind == PRIM_SPHERE) {  // the object's axes, for its texture coordinates (surface.h)
    set3(sh.n1, an.axis_x);
    set3(sh.n2, an.axis_y);
    sh.uv[1] = an.handed;
  } else {
    set3(sh.n1, an.normal);
    set3(sh.n2, an.normal);
  }
  scene.shade.push_back(sh);
  // The box: a sphere's c +- r, a disk's c +- r sqrt(1 - n_a^2) on each axis.
  const float* c = sh.n0;
  float lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    double na = vget(an.normal, a);
    double ext = an.kind == PRIM_SPHERE ? r : r * std::sqrt(std::max(0.0, 1.0 - na * na));
    ext = ext * (1.0 + 1e-6) + 1e-30;
    lo[a] = std::nextafter(float(double(c[a]) - ext), -FLT_MAX);
    hi[a] = std::nextafter(float(double(c[a]) + ext), FLT_MAX);
  }
  const float rec[9] = {c[0], c[1], c[2], lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]};
  scene.tri_pos.insert(scene.tri_pos.end(), rec, rec + 9);
}

void add_object(const JNode& o, size_t index, Scene& scene, const SceneLimits& limits) {
  o.require_object();
  {
    AnalyticShape an;
    if (build_analytic_shape(o, parse_transform(o), &an)) return add_analytic_object(o, an, scene);
  }
  const size_t used = scene.shade.size() + scene.emit_tris.size();
  TriMesh mesh = build_shape(o, limits.max_triangles > used ? limits.max_triangles - used : 0);
  if (mesh.triangles() + used > limits.max_triangles)
    o.fail("the scene has more than " + std::to_string(limits.max_triangles) + " triangles");
  apply_transform(mesh, parse_transform(o));
  const Emission em = parse_emission(o);

  std::string name = o.has("name") ? o.at("name").string() : "object" + std::to_string(index);
  bool sensor = false, transparent = false;
  if (o.has("sensor")) {
    JNode s = o.at("sensor");
    if (s.json().is_object()) {
      s.allow_keys({"tex_res", "transparent"});
      sensor = true;
      // Deprecated: it never had an effect (an illuminance map holds one value
      // per triangle, host/photon/illuminance.h). Still accepted, so that older
      // scenes load, with a warning that names it.
      if (s.has("tex_res"))
        scene.warnings.push_back(s.at("tex_res").path() +
                                 ": \"tex_res\" is deprecated and ignored: an illuminance map holds one value per "
                                 "triangle (subdivide the mesh for a finer map)");
      transparent = s.boolean_or("transparent", false);
    } else {
      sensor = s.boolean();
    }
    if (sensor && em.invisible) s.fail("an invisible emitter cannot be a sensor");
    if (transparent && em.on) s.fail("a transparent sensor cannot emit");
  }

  int material = -1;
  if (transparent) {
    // Every ray crosses a transparent sensor unchanged: it takes the built-in
    // index-matched material (a null interface, kernels/shared/medium.h).
    if (o.has("material"))
      o.at("material").fail("a transparent sensor has no material: light crosses it unchanged");
    material = transparent_sensor_material(scene);
  } else if (o.has("material")) {
    material = find_material(scene, o.at("material"));
  } else if (!em.invisible) {
    o.fail("missing key \"material\"");
  }

  // Triangles of zero (or non-finite) area are dropped: they cannot be hit and
  // would divide by zero in the kernels.
  std::vector<uint32_t> keep;
  std::vector<vec3> ng(mesh.triangles());
  std::vector<float> area(mesh.triangles());
  for (size_t t = 0; t < mesh.triangles(); ++t) {
    const TriangleGeometry g =
        triangle_geometry(mesh.p[mesh.idx[3 * t]], mesh.p[mesh.idx[3 * t + 1]], mesh.p[mesh.idx[3 * t + 2]]);
    if (!(g.area > 0.0)) continue;
    if (g.area > double(FLT_MAX)) o.fail("triangle " + std::to_string(t) + ": area " + fmt_num(g.area) + " overflows a float");
    ng[t] = g.normal;
    area[t] = float(g.area);
    keep.push_back(uint32_t(t));
  }
  if (keep.empty())
    o.fail(em.on ? "zero-area emitter: no triangle of nonzero area" : "the shape has no triangle of nonzero area");

  int light = -1;
  if (em.on)
    light = add_area_light(scene, mesh, keep, em.radiance,
                           (em.two_sided ? LIGHT_TWO_SIDED : 0) | (em.invisible ? LIGHT_INVISIBLE : 0));
  if (em.invisible) {  // emits, but rays pass through: not in tri_pos
    if (o.has("medium")) o.at("medium").fail("an invisible emitter cannot hold a medium");
    return;
  }

  if (sensor) {
    SensorMesh s;
    s.name = name;
    s.first_prim = int(scene.shade.size());
    s.prim_count = int(keep.size());
    s.transparent = transparent;
    scene.sensors.push_back(s);
  }
  const bool has_n = !mesh.n.empty(), has_uv = !mesh.uv.empty();
  for (uint32_t t : keep) {
    const uint32_t* vi = &mesh.idx[3 * size_t(t)];
    TriShade sh;
    std::memset(&sh, 0, sizeof sh);
    sh.material = material;
    sh.light = light;
    sh.medium = -1;
    sh.area = area[t];
    bool smooth = has_n;
    for (int k = 0; k < 3; ++k) smooth = smooth && vlen2(mesh.n[vi[k]]) > 0.25f;
    float* ns[3] = {sh.n0, sh.n1, sh.n2};
    for (int k = 0; k < 3; ++k) set3(ns[k], smooth ? mesh.n[vi[k]] : ng[t]);
    if (smooth) sh.flags |= TRI_HAS_NORMALS;
    if (has_uv) {
      sh.flags |= TRI_HAS_UV;
      for (int k = 0; k < 3; ++k) {
        sh.uv[2 * k] = mesh.uv[2 * vi[k]];
        sh.uv[2 * k + 1] = mesh.uv[2 * vi[k] + 1];
      }
    }
    for (int k = 0; k < 3; ++k) {
      const vec3& p = mesh.p[vi[k]];
      scene.tri_pos.push_back(p.x);
      scene.tri_pos.push_back(p.y);
      scene.tri_pos.push_back(p.z);
    }
    scene.shade.push_back(sh);
  }
  if (o.has("medium")) {
    if (sensor) o.at("sensor").fail("a medium's boundary cannot be a sensor");
    Medium med = parse_medium(o.at("medium"));
    const int count = int(keep.size());
    add_medium_boundary(o, med, int(scene.shade.size()) - count, count, scene);
  }
}

// The size of an object's visible triangles, the largest coordinate it
// reaches, and the largest its tilted triangles reach: those not flat along a
// coordinate axis (not all three vertices with the same x, y or z).
struct ObjectExtent {
  std::string path;
  double size = 0.0, reach = 0.0;  // largest side of its bounding box; largest |coordinate|
  double tilted_reach = 0.0;
};

ObjectExtent object_extent(const std::vector<float>& tri_pos, size_t first, const std::string& path) {
  ObjectExtent e{path};
  if (first >= tri_pos.size()) return e;  // an invisible emitter
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (size_t t = first; t + 9 <= tri_pos.size(); t += 9) {
    const float* p = &tri_pos[t];
    double tri_reach = 0.0;
    for (int i = 0; i < 9; ++i) {
      lo[i % 3] = std::min(lo[i % 3], double(p[i]));
      hi[i % 3] = std::max(hi[i % 3], double(p[i]));
      tri_reach = std::max(tri_reach, std::fabs(double(p[i])));
    }
    e.reach = std::max(e.reach, tri_reach);
    bool flat = false;
    for (int a = 0; a < 3; ++a) flat = flat || (p[a] == p[3 + a] && p[a] == p[6 + a]);
    if (!flat) e.tilted_reach = std::max(e.tilted_reach, tri_reach);
  }
  e.size = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  return e;
}

// The kernels intersect and offset rays in float. Hit points on an object
// whose coordinates reach R are good to a few ulps of R (2^-23 R), and a ray
// leaving one moves its origin by up to 256 ulps of the hit point: an object
// smaller than 2^-16 R (128 ulps of R) has its shadows and contacts decided by
// rounding. Near a small object, a far-reaching triangle is resolved as well
// as the small object's own coordinates allow when it is flat along an axis
// (a ground quad of half-size 1e7 m or 1e9 m under a 1 m sphere: the distance
// along a ray comes from that axis alone, and the hit point from o + t d:
// intersect.h, tri_intersect_pre and tri_hit_point); a tilted one still places
// its plane near the small object only to ulps of its own far coordinates
// (issue 14, item 4). Said at load time, not rendered silently.
void warn_about_float_precision(const std::vector<ObjectExtent>& extents, Scene& scene) {
  const ObjectExtent* small = nullptr;
  for (const ObjectExtent& e : extents)
    if (e.size > 0.0 && (!small || e.size < small->size)) small = &e;
  if (!small) return;
  const ObjectExtent* far = nullptr;  // the object whose tilted triangles reach farthest
  for (const ObjectExtent& e : extents)
    if (&e != small && e.size > 0.0 && (!far || e.tilted_reach > far->tilted_reach)) far = &e;
  const double own = std::ldexp(small->reach, -16), beside = far ? std::ldexp(far->tilted_reach, -16) : 0.0;
  if (!(small->size < std::max(own, beside))) return;
  if (own >= beside) {
    scene.warnings.push_back(small->path + " is " + fmt_num(small->size) + " across at coordinate " +
                             fmt_num(small->reach) + ", where float32 resolves about " +
                             fmt_num(std::ldexp(small->reach, -23)) +
                             ": its shadows and contacts may be decided by rounding (move the scene nearer the "
                             "origin)");
    return;
  }
  scene.warnings.push_back(small->path + " is " + fmt_num(small->size) + " across, but " + far->path +
                           " reaches coordinate " + fmt_num(far->tilted_reach) +
                           " with triangles not flat along an axis, where float32 resolves about " +
                           fmt_num(std::ldexp(far->tilted_reach, -23)) +
                           ": where they meet, shadows and contacts may be decided by rounding (split the large "
                           "object into smaller pieces near the small one, or make them flat along an axis)");
}

constexpr int kMaxRenderDepth = 32;

// Nesting depth of a JSON value (a scalar is 0), without recursion.
int json_depth(const nlohmann::json& j) {
  std::vector<std::pair<const nlohmann::json*, int>> stack = {{&j, 0}};
  int deepest = 0;
  while (!stack.empty()) {
    auto [v, d] = stack.back();
    stack.pop_back();
    if (!v->is_structured()) continue;
    deepest = std::max(deepest, d + 1);
    if (deepest > kMaxRenderDepth) return deepest;
    for (const auto& child : *v) stack.push_back({&child, d + 1});
  }
  return deepest;
}

void compute_bounds(Scene& scene) {
  float lo[3] = {Q_BIG, Q_BIG, Q_BIG}, hi[3] = {-Q_BIG, -Q_BIG, -Q_BIG};
  auto grow = [&](vec3 p) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = qmin(lo[a], vget(p, a));
      hi[a] = qmax(hi[a], vget(p, a));
    }
  };
  for (size_t i = 0; i < scene.tri_pos.size(); i += 3) grow(v3a(&scene.tri_pos[i]));
  for (const EmitTri& e : scene.emit_tris) {
    vec3 p0 = v3a(e.p0);
    grow(p0);
    grow(vadd(p0, v3a(e.e1)));
    grow(vadd(p0, v3a(e.e2)));
  }
  for (const Light& l : scene.lights) {
    if (l.kind == LIGHT_POINT || l.kind == LIGHT_SPOT) grow(v3a(l.pos));
    if (l.kind == LIGHT_SPHERE || l.kind == LIGHT_DISK) {  // invisible ones are not in tri_pos
      grow(vsub(v3a(l.pos), v3s(l.radius)));
      grow(vadd(v3a(l.pos), v3s(l.radius)));
    }
  }
  std::memcpy(scene.bounds_min, lo, sizeof lo);
  std::memcpy(scene.bounds_max, hi, sizeof hi);
  double r2 = 0.0;
  for (int a = 0; a < 3; ++a) {
    scene.bound_center[a] = 0.5f * (lo[a] + hi[a]);
    double h = 0.5 * (double(hi[a]) - double(lo[a]));
    r2 += h * h;
  }
  scene.bound_radius = std::sqrt(r2);
}

// An imported glTF file: its Quasar document loaded like a scene file; an
// error in it is reported at the glTF place it came from.
Scene load_imported_gltf(const std::string& path, const SceneLimits& limits);

}  // namespace

SceneError::SceneError(const std::string& file, const std::string& json_path, const std::string& message, int line,
                       int column)
    : std::runtime_error(compose(file, json_path, message, line, column)),
      file_(file),
      json_path_(json_path),
      message_(message),
      line_(line),
      column_(column) {}

Scene load_scene_from_string(const std::string& json_text, const std::string& virtual_path,
                             const std::string& base_dir, const SceneLimits& limits,
                             const std::vector<ImageTexture>* embedded_images) {
  const SceneFileCtx ctx{virtual_path, base_dir, limits.confine_paths, embedded_images};
  nlohmann::json root_json = parse_json(json_text, virtual_path);
  const JNode root(root_json, "", ctx);
  root.allow_keys({"description", "camera", "split", "materials", "objects", "lights", "render"});
  if (root.has("description")) root.at("description").string();

  Scene scene;
  scene.path = virtual_path;
  scene.camera = parse_camera(root.at("camera"));

  double max_lobe_angle = 10.0;
  if (root.has("split")) {
    JNode s = root.at("split");
    s.allow_keys({"max_lobe_angle_deg"});
    max_lobe_angle = s.number_or("max_lobe_angle_deg", 10.0, 0.0, 90.0);
  }
  if (root.has("materials")) parse_materials(root.at("materials"), max_lobe_angle, scene, limits);

  JNode objects = root.at("objects");
  size_t n = objects.array(0, size_t(1) << 20);
  if (n == 0) objects.fail("empty scene: no objects");
  std::vector<ObjectExtent> extents;
  for (size_t i = 0; i < n; ++i) {
    const size_t first = scene.tri_pos.size();
    add_object(objects[i], i, scene, limits);
    extents.push_back(object_extent(scene.tri_pos, first, objects[i].path()));
  }
  warn_about_float_precision(extents, scene);
  if (scene.shade.empty()) objects.fail("empty scene: no object is visible to rays");

  if (root.has("lights")) parse_lights(root.at("lights"), scene);
  if (scene.lights.empty())
    root.fail("no light: give an object an \"emission\" or add a point, spot, directional or environment light to \"lights\"");

  check_media(root, scene);
  check_lights_outside_media(root, scene);
  compute_bounds(scene);
  finish_lights(scene);
  for (size_t i = 0; i < scene.lights.size(); ++i)
    if (!(scene.lights[i].power > 0.0f) || !std::isfinite(scene.lights[i].power))
      root.fail("light " + std::to_string(i) + ": power " + fmt_num(scene.lights[i].power) +
                " is zero or overflows a float");

  if (root.has("render")) {
    JNode r = root.at("render");
    r.require_object();
    // Copying (and most uses of) a JSON tree recurse: bound its depth first.
    if (json_depth(r.json()) > kMaxRenderDepth)
      r.fail("nested deeper than " + std::to_string(kMaxRenderDepth) + " levels");
    // Every key is applied by `quasar render` (a command-line option wins):
    // an unknown one is refused, never ignored.
    r.allow_keys({"spp", "spp_per_pass", "max_depth", "bvh"});
    if (r.has("spp")) r.at("spp").integer(1, 1 << 30);
    if (r.has("spp_per_pass")) r.at("spp_per_pass").integer(1, 4096);
    if (r.has("max_depth")) r.at("max_depth").integer(0, PATH_SAFETY_EVENTS);
    std::string bvh;  // 4, 8 (numbers or strings) or "auto", kept as the string --bvh takes
    if (r.has("bvh")) {
      JNode b = r.at("bvh");
      bvh = b.json().is_number() ? std::to_string(b.integer(4, 8)) : b.string();
      if (bvh != "4" && bvh != "8" && bvh != "auto") b.fail("is " + b.json().dump() + ": expected 4, 8 or \"auto\"");
    }
    scene.render_defaults = std::move(root_json["render"]);
    if (!bvh.empty()) scene.render_defaults["bvh"] = bvh;
  }
  scene.features = scene_features(scene.materials, scene.lights);
  for (const TriShade& sh : scene.shade)
    if (sh.flags & (TRI_SPHERE | TRI_DISK)) scene.features |= FEAT_ANALYTIC;
  // Index-matched crossings are media code: a transparent sensor needs it too.
  bool transparent_sensors = false;
  for (const SensorMesh& sm : scene.sensors) transparent_sensors = transparent_sensors || sm.transparent;
  if (!scene.media.empty() || transparent_sensors) scene.features |= FEAT_MEDIA;
  if (!scene.sensors.empty()) scene.features |= FEAT_SENSORS;
  return scene;
}

Scene load_scene(const std::string& path, const SceneLimits& limits) {
  if (is_mitsuba_path(path)) return load_mitsuba_scene(path, limits, limits.defines);
  const std::string problem = input_file_problem(path);
  if (!problem.empty()) throw SceneError(path, "", "the scene " + problem);
  if (!limits.defines.empty())
    throw SceneError(path, "", "-D " + limits.defines.begin()->first +
                                   "=...: values for $NAME parameters apply to Mitsuba scenes (.xml) only; a JSON or "
                                   "glTF scene has none (edit the file)");
  if (is_gltf_path(path)) return load_imported_gltf(path, limits);
  if (!limits.camera.empty()) throw SceneError(path, "", "--camera NAME applies to imported scenes (.gltf, .glb) only");
  std::string base;
  std::string text = read_scene_file(path, &base);
  return load_scene_from_string(text, path, base, limits);
}

std::string read_scene_file(const std::string& path, std::string* base_dir) {
  const std::string problem = input_file_problem(path);
  if (!problem.empty()) throw SceneError(path, "", "the scene " + problem);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path, "", "cannot open scene file");
  std::ostringstream ss;
  ss << in.rdbuf();
  size_t slash = path.find_last_of('/');
  *base_dir = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  return ss.str();
}

namespace {

Scene load_imported_gltf(const std::string& path, const SceneLimits& limits) {
  GltfImportOptions opt;
  opt.camera = limits.camera;
  opt.max_triangles = limits.max_triangles;
  opt.confine_paths = limits.confine_paths;
  opt.max_texels = limits.max_texels;
  GltfImport imp = import_gltf(path, opt);
  size_t slash = path.find_last_of('/');
  std::string base = slash == std::string::npos ? "" : path.substr(0, slash + 1);
  Scene scene;
  try {
    scene = load_scene_from_string(imp.scene.dump(), path, base, limits, &imp.images);
  } catch (const SceneError& e) {
    const std::string from = gltf_origin(imp, e.json_path());
    if (from.empty()) throw;
    throw SceneError(path, from, e.message() + " (in the imported scene's " + e.json_path() + ")");
  }
  scene.warnings.insert(scene.warnings.begin(), imp.warnings.begin(), imp.warnings.end());
  return scene;
}

}  // namespace

}  // namespace quasar
