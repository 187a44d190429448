// shapes.cpp: object geometry and transforms (shapes.h).
#include "scene/shapes.h"

#include <cmath>
#include <cstring>
#include <map>

#include "scene/scene.h"

namespace quasar {
namespace {

// Keys every object may have, whatever its shape (scene_loader.cpp reads them).
#define COMMON_KEYS "shape", "material", "transform", "emission", "sensor", "name", "medium"

// Coordinates are bounded so that areas and bounds stay finite in float.
constexpr double kMaxCoord = 1e15;

void push_tri(TriMesh& m, uint32_t a, uint32_t b, uint32_t c) {
  m.idx.push_back(a);
  m.idx.push_back(b);
  m.idx.push_back(c);
}

TriMesh quad_from(vec3 p0, vec3 p1, vec3 p2, vec3 p3) {
  TriMesh m;
  m.p = {p0, p1, p2, p3};
  m.uv = {0, 0, 1, 0, 1, 1, 0, 1};
  push_tri(m, 0, 1, 2);
  push_tri(m, 0, 2, 3);
  return m;
}

TriMesh build_quad(const JNode& o) {
  o.allow_keys({COMMON_KEYS, "vertices", "center", "u", "v"});
  TriMesh m;
  if (o.has("vertices")) {
    if (o.has("center") || o.has("u") || o.has("v")) o.fail("a quad has either \"vertices\" or \"center\", \"u\", \"v\"");
    JNode vs = o.at("vertices");
    vs.array(4, 4);
    m = quad_from(vs[0].vec(-kMaxCoord, kMaxCoord), vs[1].vec(-kMaxCoord, kMaxCoord), vs[2].vec(-kMaxCoord, kMaxCoord),
                  vs[3].vec(-kMaxCoord, kMaxCoord));
  } else {
    vec3 c = o.at("center").vec(-kMaxCoord, kMaxCoord);
    vec3 u = o.at("u").vec(-kMaxCoord, kMaxCoord);
    vec3 v = o.at("v").vec(-kMaxCoord, kMaxCoord);
    m = quad_from(vsub(vsub(c, u), v), vsub(vadd(c, u), v), vadd(vadd(c, u), v), vadd(vsub(c, u), v));
  }
  if (!(triangle_geometry(m.p[0], m.p[1], m.p[2]).area + triangle_geometry(m.p[0], m.p[2], m.p[3]).area > 0.0))
    o.fail("degenerate quad (zero area)");
  return m;
}

TriMesh build_box(const JNode& o) {
  o.allow_keys({COMMON_KEYS, "min", "max"});
  vec3 lo = o.at("min").vec(-kMaxCoord, kMaxCoord), hi = o.at("max").vec(-kMaxCoord, kMaxCoord);
  if (!(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z)) o.at("max").fail("box \"max\" must exceed \"min\" on every axis");
  auto corner = [&](int i) { return v3(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z); };
  // Faces as corner bit patterns, counter-clockwise seen from outside.
  static const int kFaces[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  TriMesh m;
  for (const auto& f : kFaces) {
    uint32_t b = uint32_t(m.p.size());
    for (int k = 0; k < 4; ++k) m.p.push_back(corner(f[k]));
    const float uv[8] = {0, 0, 1, 0, 1, 1, 0, 1};
    m.uv.insert(m.uv.end(), uv, uv + 8);
    push_tri(m, b, b + 1, b + 2);
    push_tri(m, b, b + 2, b + 3);
  }
  return m;
}

// An icosahedron refined `levels` times, each triangle split in four, the new
// vertices pushed onto the unit sphere; smooth normals are the positions.
TriMesh build_sphere(const JNode& o, size_t max_triangles) {
  o.allow_keys({COMMON_KEYS, "center", "radius", "subdivisions", "exact"});
  vec3 c = o.has("center") ? o.at("center").vec(-kMaxCoord, kMaxCoord) : v3s(0.0f);
  float r = float(o.at("radius").number(1e-9, kMaxCoord));
  int levels = o.integer_or("subdivisions", 3, 0, kMaxSphereSubdivisions);
  if ((size_t(20) << (2 * levels)) > max_triangles) o.at("subdivisions").fail("too many triangles for the scene's limit");
  const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
  std::vector<vec3> p = {v3(-1, t, 0), v3(1, t, 0), v3(-1, -t, 0), v3(1, -t, 0), v3(0, -1, t), v3(0, 1, t),
                         v3(0, -1, -t), v3(0, 1, -t), v3(t, 0, -1), v3(t, 0, 1), v3(-t, 0, -1), v3(-t, 0, 1)};
  for (vec3& q : p) q = vnormalize(q);
  std::vector<uint32_t> idx = {0, 11, 5, 0, 5,  1,  0, 1, 7, 0, 7,  10, 0, 10, 11, 1, 5, 9, 5, 11,
                               4, 11, 10, 2, 10, 7, 6, 7, 1, 8, 3, 9,  4, 3,  4,  2, 3, 2, 6, 3,
                               6, 8,  3, 8, 9,  4, 9, 5, 2, 4, 11, 6,  2, 10, 8,  6, 7, 9, 8, 1};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
    auto midpoint = [&](uint32_t a, uint32_t b) {
      auto key = std::make_pair(std::min(a, b), std::max(a, b));
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      p.push_back(vnormalize(vadd(p[a], p[b])));
      return mid[key] = uint32_t(p.size() - 1);
    };
    std::vector<uint32_t> next;
    next.reserve(idx.size() * 4);
    for (size_t i = 0; i < idx.size(); i += 3) {
      uint32_t a = idx[i], b = idx[i + 1], cc = idx[i + 2];
      uint32_t ab = midpoint(a, b), bc = midpoint(b, cc), ca = midpoint(cc, a);
      uint32_t tri[12] = {a, ab, ca, b, bc, ab, cc, ca, bc, ab, bc, ca};
      next.insert(next.end(), tri, tri + 12);
    }
    idx.swap(next);
  }
  TriMesh m;
  m.idx = idx;
  for (const vec3& d : p) {
    m.p.push_back(vmadd(c, d, r));
    m.n.push_back(d);
    // Longitude / latitude; the seam at u = 0 | 1 is not split.
    m.uv.push_back(0.5f + std::atan2(d.z, d.x) * Q_INV_2PI);
    m.uv.push_back(0.5f + std::asin(clamp(d.y, -1.0f, 1.0f)) * Q_INV_PI);
  }
  return m;
}

TriMesh build_inline_mesh(const JNode& o, size_t max_triangles) {
  JNode vs = o.at("vertices");
  size_t nv = vs.array(3, max_triangles * 3);
  JNode is = o.at("indices");
  size_t nt = is.array(1, max_triangles);
  TriMesh m;
  m.p.reserve(nv);
  for (size_t i = 0; i < nv; ++i) m.p.push_back(vs[i].vec(-kMaxCoord, kMaxCoord));
  if (o.has("normals")) {
    JNode ns = o.at("normals");
    ns.array(nv, nv);
    for (size_t i = 0; i < nv; ++i) m.n.push_back(ns[i].vec(-kMaxCoord, kMaxCoord));
  }
  if (o.has("uvs")) {
    JNode us = o.at("uvs");
    us.array(nv, nv);
    for (size_t i = 0; i < nv; ++i) {
      us[i].array(2, 2);
      m.uv.push_back(float(us[i][0].number(-kMaxCoord, kMaxCoord)));
      m.uv.push_back(float(us[i][1].number(-kMaxCoord, kMaxCoord)));
    }
  }
  for (size_t t = 0; t < nt; ++t) {
    is[t].array(3, 3);
    for (int k = 0; k < 3; ++k) {
      JNode ik = is[t][k];
      if (!ik.json().is_number()) ik.fail("expected a vertex index, got " + ik.type_name());
      double x = ik.json().get<double>();
      if (!(x >= 0.0 && x < double(nv)) || x != std::floor(x))
        ik.fail("vertex index " + fmt_num(x) + " out of range (" + std::to_string(nv) + " vertices)");
      m.idx.push_back(uint32_t(x));
    }
  }
  return m;
}

TriMesh build_mesh(const JNode& o, size_t max_triangles) {
  o.allow_keys({COMMON_KEYS, "file", "vertices", "indices", "normals", "uvs"});
  if (!o.has("file")) return build_inline_mesh(o, max_triangles);
  if (o.has("vertices") || o.has("indices") || o.has("normals") || o.has("uvs"))
    o.fail("a mesh has either \"file\" or inline \"vertices\" and \"indices\"");
  JNode f = o.at("file");
  const std::string path = resolve_scene_file(f);
  try {
    return load_mesh_file(path, f.string(), max_triangles);
  } catch (const MeshFileError& e) {
    f.fail(e.what());
  }
}

}  // namespace

Transform parse_transform(const JNode& object) {
  Transform xf;
  vec3 s = v3s(1.0f);
  float r[3][3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  xf.t = v3s(0.0f);
  if (object.has("transform")) {
    JNode t = object.at("transform");
    t.allow_keys({"scale", "rotate", "translate"});
    if (t.has("scale")) {
      JNode sn = t.at("scale");
      s = sn.is_array() ? sn.vec(-1e12, 1e12) : v3s(float(sn.number(-1e12, 1e12)));
      if (!(std::fabs(s.x) >= 1e-12f && std::fabs(s.y) >= 1e-12f && std::fabs(s.z) >= 1e-12f))
        sn.fail("scale must not be zero");
    }
    if (t.has("rotate")) {
      JNode rs = t.at("rotate");
      size_t n = rs.array(0, 64);
      for (size_t i = 0; i < n; ++i) {
        JNode ri = rs[i];
        ri.allow_keys({"axis", "deg"});
        vec3 a = ri.at("axis").vec();
        if (!(vlen(a) > 0.0f)) ri.at("axis").fail("rotation axis must not be zero");
        a = vnormalize(a);
        double ang = ri.at("deg").number(-1e6, 1e6) * M_PI / 180.0;
        float c = float(std::cos(ang)), sn = float(std::sin(ang)), k = 1.0f - c;
        // Rodrigues' rotation matrix, then q = Q r (this rotation after the previous ones).
        float q[3][3] = {{c + a.x * a.x * k, a.x * a.y * k - a.z * sn, a.x * a.z * k + a.y * sn},
                         {a.y * a.x * k + a.z * sn, c + a.y * a.y * k, a.y * a.z * k - a.x * sn},
                         {a.z * a.x * k - a.y * sn, a.z * a.y * k + a.x * sn, c + a.z * a.z * k}};
        float out[3][3];
        for (int row = 0; row < 3; ++row)
          for (int col = 0; col < 3; ++col) out[row][col] = q[row][0] * r[0][col] + q[row][1] * r[1][col] + q[row][2] * r[2][col];
        std::memcpy(r, out, sizeof r);
      }
    }
    if (t.has("translate")) xf.t = t.at("translate").vec(-kMaxCoord, kMaxCoord);
  }
  const float sv[3] = {s.x, s.y, s.z};
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 3; ++col) {
      xf.m[row][col] = r[row][col] * sv[col];
      xf.nm[row][col] = r[row][col] / sv[col];
    }
  xf.flips = s.x * s.y * s.z < 0.0f;
  return xf;
}

TriangleGeometry triangle_geometry(vec3 p0, vec3 p1, vec3 p2) {
  TriangleGeometry g;
  if (!visfinite(p0) || !visfinite(p1) || !visfinite(p2)) return g;
  const double e1[3] = {double(p1.x) - p0.x, double(p1.y) - p0.y, double(p1.z) - p0.z};
  const double e2[3] = {double(p2.x) - p0.x, double(p2.y) - p0.y, double(p2.z) - p0.z};
  const double c[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
  const double len = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
  if (!(len > 0.0) || !std::isfinite(len)) return g;
  g.area = 0.5 * len;
  g.normal = v3(float(c[0] / len), float(c[1] / len), float(c[2] / len));
  return g;
}

void apply_transform(TriMesh& mesh, const Transform& xf) {
  auto mul = [](const float m[3][3], vec3 v) {
    return v3(m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z, m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
              m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z);
  };
  for (vec3& p : mesh.p) p = vadd(mul(xf.m, p), xf.t);
  for (vec3& n : mesh.n) {
    vec3 t = mul(xf.nm, n);
    n = vlen2(t) > 0.0f ? vnormalize(t) : v3s(0.0f);  // a zero normal stays zero: flat shading
  }
  if (xf.flips)
    for (size_t i = 0; i < mesh.idx.size(); i += 3) std::swap(mesh.idx[i + 1], mesh.idx[i + 2]);
}

TriMesh build_shape(const JNode& object, size_t max_triangles) {
  std::string shape = object.at("shape").string();
  if (shape == "quad") return build_quad(object);
  if (shape == "box") return build_box(object);
  if (shape == "sphere") return build_sphere(object, max_triangles);
  if (shape == "mesh") return build_mesh(object, max_triangles);
  if (shape == "disk") object.fail("internal: a disk is an analytic shape (build_analytic_shape)");
  object.at("shape").fail("unknown shape \"" + shape + "\" (expected quad, box, sphere, disk or mesh)");
}

bool build_analytic_shape(const JNode& o, const Transform& xf, AnalyticShape* out) {
  const std::string shape = o.at("shape").string();
  AnalyticShape a;
  if (shape == "sphere") {
    o.allow_keys({COMMON_KEYS, "center", "radius", "subdivisions", "exact"});
    if (!o.boolean_or("exact", false)) return false;
    if (o.has("subdivisions")) o.at("subdivisions").fail("an exact sphere has no subdivisions (\"exact\": true)");
    a.kind = PRIM_SPHERE;
  } else if (shape == "disk") {
    o.allow_keys({COMMON_KEYS, "center", "normal", "radius"});
    a.kind = PRIM_DISK;
    if (o.has("normal")) {
      JNode n = o.at("normal");
      a.normal = n.vec();
      if (!(vlen(a.normal) > 0.0f)) n.fail("normal must not be zero");
      a.normal = vnormalize(a.normal);
    }
  } else {
    return false;
  }
  vec3 c = o.has("center") ? o.at("center").vec(-kMaxCoord, kMaxCoord) : v3s(0.0f);
  double r = o.at("radius").number(1e-9, kMaxCoord);
  // The transform must keep a sphere a sphere and a circle a circle: the
  // columns of R S orthogonal and of one length s, which scales the radius.
  double len[3];
  for (int j = 0; j < 3; ++j) {
    len[j] = 0.0;
    for (int i = 0; i < 3; ++i) len[j] += double(xf.m[i][j]) * xf.m[i][j];
    len[j] = std::sqrt(len[j]);
  }
  const double sc = len[0];
  bool similar = sc > 0.0 && std::fabs(len[1] - sc) <= 1e-5 * sc && std::fabs(len[2] - sc) <= 1e-5 * sc;
  for (int j = 0; j < 3 && similar; ++j)
    for (int k = j + 1; k < 3; ++k) {
      double d = 0.0;
      for (int i = 0; i < 3; ++i) d += double(xf.m[i][j]) * xf.m[i][k];
      similar = similar && std::fabs(d) <= 1e-5 * sc * sc;
    }
  if (!similar)
    (o.has("transform") ? o.at("transform") : o)
        .fail("an exact " + shape + " takes only rotations, a uniform scale and a translation");
  auto mul = [](const float m[3][3], vec3 v) {
    return v3(m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z, m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z,
              m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z);
  };
  a.center = vadd(mul(xf.m, c), xf.t);
  a.radius = float(r * sc);
  if (!(a.radius > 0.0f) || !std::isfinite(a.radius)) o.at("radius").fail("radius after the transform is not a positive float");
  // A mirroring transform keeps the disk's front along the transformed normal.
  vec3 n = mul(xf.nm, a.normal);
  a.normal = vnormalize(n);
  a.axis_x = vnormalize(mul(xf.m, v3(1, 0, 0)));
  a.axis_y = vnormalize(mul(xf.m, v3(0, 1, 0)));
  a.handed = xf.flips ? -1.0f : 1.0f;
  *out = a;
  return true;
}

}  // namespace quasar
