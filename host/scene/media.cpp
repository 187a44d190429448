// media.cpp: the "medium" block, the checks on medium boundaries, and the
// point-in-medium test for the camera (media.h).
#include "scene/media.h"

#include <array>
#include <cmath>
#include <cstring>
#include <map>

#include "kernels/shared/intersect.h"

namespace quasar {
namespace {

void set3(float* dst, vec3 v) {
  dst[0] = v.x;
  dst[1] = v.y;
  dst[2] = v.z;
}

using Key = std::array<float, 6>;  // a directed edge by its end points

Key edge_key(const float* a, const float* b) { return {a[0], a[1], a[2], b[0], b[1], b[2]}; }

}  // namespace

Medium parse_medium(const JNode& j) {
  j.allow_keys({"sigma_s", "sigma_a", "g", "phase"});
  Medium m;
  std::memset(&m, 0, sizeof m);
  vec3 ss = j.at("sigma_s").vec(0.0, 1e9);
  vec3 sa = j.has("sigma_a") ? j.at("sigma_a").vec(0.0, 1e9) : v3s(0.0f);
  set3(m.sigma_s, ss);
  set3(m.sigma_a, sa);
  set3(m.sigma_t, vadd(ss, sa));
  if (!(vmaxc(vadd(ss, sa)) > 0.0f)) j.fail("an empty medium: sigma_s + sigma_a is zero in every channel");
  m.g = float(j.number_or("g", 0.0, -1.0, 1.0));
  m.phase = MEDIUM_PHASE_DIFFUSE;
  if (j.has("phase")) {
    JNode p = j.at("phase");
    std::string s = p.string();
    if (s == "quasi_specular") m.phase = MEDIUM_PHASE_QS;
    else if (s != "diffuse") p.fail("expected \"diffuse\" or \"quasi_specular\", got \"" + s + "\"");
  }
  return m;
}

void add_medium_boundary(const JNode& o, const Medium& medium, int first_prim, int count, Scene& scene) {
  const TriShade& sh0 = scene.shade[size_t(first_prim)];
  const Material& mat = scene.materials[size_t(sh0.material)];
  if (mat.spec_kind == SPEC_THIN_DIELECTRIC)
    o.at("material").fail("a thin dielectric cannot bound a medium (light crosses it without entering): use a "
                          "solid dielectric or {\"index_matched\": true}");
  if (mat.spec_kind != SPEC_DIELECTRIC && mat.spec_kind != SPEC_NULL)
    o.at("material").fail("the boundary of a medium must be a dielectric or {\"index_matched\": true}");
  if (sh0.light >= 0) o.at("emission").fail("a medium's boundary cannot emit");
  // Closed: every directed edge has its reverse (exact positions: shapes and
  // transforms compute a shared corner once, so its copies are bit-identical).
  std::map<Key, int> edges;
  double volume = 0.0;
  float lo[3] = {Q_BIG, Q_BIG, Q_BIG}, hi[3] = {-Q_BIG, -Q_BIG, -Q_BIG};
  for (int t = first_prim; t < first_prim + count; ++t) {
    const float* p = &scene.tri_pos[size_t(t) * 9];
    for (int k = 0; k < 3; ++k) {
      edges[edge_key(p + 3 * k, p + 3 * ((k + 1) % 3))] += 1;
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], p[3 * k + a]);
        hi[a] = std::max(hi[a], p[3 * k + a]);
      }
    }
    // Signed volume of the tetrahedron (0, p0, p1, p2), divergence theorem.
    double a[3] = {p[0], p[1], p[2]}, b[3] = {p[3], p[4], p[5]}, c[3] = {p[6], p[7], p[8]};
    volume += (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
               a[2] * (b[0] * c[1] - b[1] * c[0])) / 6.0;
  }
  for (const auto& [k, n] : edges) {
    Key rev = {k[3], k[4], k[5], k[0], k[1], k[2]};
    auto it = edges.find(rev);
    if (it == edges.end() || it->second != n)
      o.fail("a medium needs a closed mesh: the edge (" + fmt_num(k[0]) + ", " + fmt_num(k[1]) + ", " +
             fmt_num(k[2]) + ") - (" + fmt_num(k[3]) + ", " + fmt_num(k[4]) + ", " + fmt_num(k[5]) +
             ") has no opposite edge");
  }
  if (!(volume > 0.0))
    o.fail("a medium's mesh must be wound outward (front sides facing out); its enclosed volume is " +
           fmt_num(volume));
  MediumMesh mm;
  mm.name = o.has("name") ? o.at("name").string() : o.path();
  mm.medium = int(scene.media.size());
  mm.first_prim = first_prim;
  mm.prim_count = count;
  std::memcpy(mm.bmin, lo, sizeof lo);
  std::memcpy(mm.bmax, hi, sizeof hi);
  scene.media.push_back(medium);
  scene.medium_meshes.push_back(mm);
  for (int t = first_prim; t < first_prim + count; ++t) scene.shade[size_t(t)].medium = mm.medium;
}

void check_media(const JNode& root, const Scene& scene) {
  const auto& mm = scene.medium_meshes;
  for (size_t i = 0; i < mm.size(); ++i)
    for (size_t j = i + 1; j < mm.size(); ++j) {
      bool apart = false;
      for (int a = 0; a < 3; ++a) apart = apart || mm[i].bmax[a] < mm[j].bmin[a] || mm[j].bmax[a] < mm[i].bmin[a];
      if (!apart)
        root.at("objects").fail("media \"" + mm[i].name + "\" and \"" + mm[j].name +
                                "\" may nest or touch (their bounding boxes overlap): not supported, every "
                                "medium must have vacuum around it");
    }
  std::vector<char> transparent_sensor(scene.shade.size(), 0);
  for (const SensorMesh& sm : scene.sensors)
    if (sm.transparent)
      for (int t = sm.first_prim; t < sm.first_prim + sm.prim_count; ++t) transparent_sensor[size_t(t)] = 1;
  for (size_t t = 0; t < scene.shade.size(); ++t) {
    const TriShade& s = scene.shade[t];
    if (transparent_sensor[t]) continue;  // index-matched by construction, no medium needed
    if (s.medium < 0 && s.material >= 0 && scene.materials[size_t(s.material)].spec_kind == SPEC_NULL)
      root.at("objects").fail("material \"" + scene.material_names[size_t(s.material)] +
                              "\" is index-matched, but an object using it has no \"medium\"");
  }
}

void check_lights_outside_media(const JNode& root, const Scene& scene) {
  if (scene.medium_meshes.empty()) return;
  for (size_t i = 0; i < scene.lights.size(); ++i) {
    const Light& l = scene.lights[i];
    float p[3] = {l.pos[0], l.pos[1], l.pos[2]};
    if (l.kind == LIGHT_DIRECTIONAL || l.kind == LIGHT_ENVIRONMENT) continue;
    if (l.kind == LIGHT_AREA) {
      const EmitTri& e = scene.emit_tris[size_t(l.first_tri)];
      for (int a = 0; a < 3; ++a) p[a] = e.p0[a] + (e.e1[a] + e.e2[a]) / 3.0f;
    }
    if (medium_at(scene, p) >= 0)
      root.fail("light " + std::to_string(i) + " is inside a medium: emitters must be outside every medium");
  }
}

int medium_at(const Scene& scene, const float p[3]) {
  // Three fixed directions, irrational-looking so that no axis-aligned edge
  // is grazed; a ray through an edge or vertex may be counted wrong, the
  // majority of three is not (unless the point lies on the boundary).
  static const float dirs[3][3] = {{0.5773503f, 0.5773503f, 0.5773503f},
                                   {-0.2672612f, 0.5345225f, -0.8017837f},
                                   {0.8728716f, -0.2182179f, -0.4364358f}};
  for (const MediumMesh& m : scene.medium_meshes) {
    int inside_votes = 0;
    for (const auto& dd : dirs) {
      vec3 o = v3(p[0], p[1], p[2]), d = v3(dd[0], dd[1], dd[2]);
      int crossings = 0;
      for (int t = m.first_prim; t < m.first_prim + m.prim_count; ++t) {
        const float* q = &scene.tri_pos[size_t(t) * 9];
        TriVerts tv;
        std::memset(&tv, 0, sizeof tv);
        std::memcpy(tv.p0, q, 12);
        std::memcpy(tv.p1, q + 3, 12);
        std::memcpy(tv.p2, q + 6, 12);
        float th, u, v;
        crossings += tri_intersect_watertight(o, d, &tv, Q_BIG, &th, &u, &v);
      }
      inside_votes += crossings & 1;
    }
    if (inside_votes >= 2) return m.medium;
  }
  return -1;
}

}  // namespace quasar
