// lights.cpp: lights and their selection (lights.h).
#include "scene/lights.h"

#include <cmath>
#include <cstring>

#include "scene/shapes.h"

namespace quasar {
namespace {

Light blank_light(int kind) {
  Light l;
  std::memset(&l, 0, sizeof l);
  l.kind = kind;
  l.first_tri = 0;
  l.tri_count = 0;
  return l;
}

void set3(float* dst, vec3 v) {
  dst[0] = v.x;
  dst[1] = v.y;
  dst[2] = v.z;
}

// A non-negative colour that is not black.
vec3 emission_value(const JNode& n) {
  vec3 v = n.vec(0.0, 1e30);
  if (!(vmaxc(v) > 0.0f)) n.fail("zero emission: a light must emit in some channel");
  return v;
}

}  // namespace

int add_area_light(Scene& scene, const TriMesh& mesh, const std::vector<uint32_t>& tris, vec3 radiance,
                   int flags) {
  const int index = int(scene.lights.size());
  Light l = blank_light(LIGHT_AREA);
  l.first_tri = int(scene.emit_tris.size());
  l.tri_count = int(tris.size());
  l.flags = flags;
  set3(l.value, radiance);
  double total = 0.0, cx = 0.0, cy = 0.0, cz = 0.0;
  for (uint32_t t : tris) {
    vec3 p0 = mesh.p[mesh.idx[3 * t]], p1 = mesh.p[mesh.idx[3 * t + 1]], p2 = mesh.p[mesh.idx[3 * t + 2]];
    EmitTri e;
    std::memset(&e, 0, sizeof e);
    set3(e.p0, p0);
    set3(e.e1, vsub(p1, p0));
    set3(e.e2, vsub(p2, p0));
    e.light = index;
    e.area = float(triangle_geometry(p0, p1, p2).area);  // finite: add_object checked it
    total += e.area;
    cx += e.area * (p0.x + p1.x + p2.x) / 3.0;
    cy += e.area * (p0.y + p1.y + p2.y) / 3.0;
    cz += e.area * (p0.z + p1.z + p2.z) / 3.0;
    scene.emit_tris.push_back(e);
  }
  double run = 0.0;
  for (int i = 0; i < l.tri_count; ++i) {
    EmitTri& e = scene.emit_tris[size_t(l.first_tri + i)];
    run += e.area;
    e.cdf = i + 1 == l.tri_count ? 1.0f : float(run / total);
  }
  l.area = float(total);
  set3(l.pos, v3(float(cx / total), float(cy / total), float(cz / total)));
  l.power = float(M_PI * total * vlum(radiance) * ((flags & LIGHT_TWO_SIDED) ? 2.0 : 1.0));
  scene.lights.push_back(l);
  return index;
}

void parse_lights(const JNode& lights, Scene& scene) {
  size_t n = lights.array(0, 1u << 16);
  for (size_t i = 0; i < n; ++i) {
    JNode j = lights[i];
    std::string type = j.at("type").string();
    if (type == "point") {
      j.allow_keys({"type", "position", "intensity"});
      Light l = blank_light(LIGHT_POINT);
      set3(l.pos, j.at("position").vec(-1e15, 1e15));
      vec3 intensity = emission_value(j.at("intensity"));
      set3(l.value, intensity);
      l.power = float(4.0 * M_PI * vlum(intensity));
      scene.lights.push_back(l);
    } else if (type == "directional") {
      j.allow_keys({"type", "direction", "irradiance"});
      JNode d = j.at("direction");
      vec3 dir = d.vec();
      if (!(vlen(dir) > 0.0f)) d.fail("direction must not be zero");
      Light l = blank_light(LIGHT_DIRECTIONAL);
      set3(l.pos, vnormalize(dir));
      set3(l.value, emission_value(j.at("irradiance")));
      scene.lights.push_back(l);  // power: finish_lights, once the bounds are known
    } else {
      j.at("type").fail("unknown light type \"" + type + "\" (expected point or directional; emitting objects make area lights)");
    }
  }
}

void finish_lights(Scene& scene) {
  const double r2 = scene.bound_radius * scene.bound_radius;
  double total = 0.0;
  for (Light& l : scene.lights) {
    if (l.kind == LIGHT_DIRECTIONAL) l.power = float(M_PI * r2 * vlum(v3a(l.value)));
    total += l.power;
  }
  double run = 0.0;
  for (size_t i = 0; i < scene.lights.size(); ++i) {
    Light& l = scene.lights[i];
    run += l.power;
    l.select_pdf = float(l.power / total);
    l.select_cdf = i + 1 == scene.lights.size() ? 1.0f : float(run / total);
  }
}

}  // namespace quasar
