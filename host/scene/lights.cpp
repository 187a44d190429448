// lights.cpp: lights and their selection (lights.h).
#include "scene/lights.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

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

// Two triangles p0 p1 p2 and p0 p2 p3 of one rectangle (how quads are split):
// p2 = p1 + p3 - p0 and (p1 - p0) . (p3 - p0) = 0, up to float rounding.
bool is_rectangle(const std::vector<EmitTri>& emit, int first, int count) {
  if (count != 2) return false;
  const EmitTri &a = emit[size_t(first)], &b = emit[size_t(first + 1)];
  vec3 ex = v3(a.e1[0], a.e1[1], a.e1[2]), diag = v3(a.e2[0], a.e2[1], a.e2[2]);
  vec3 ey = v3(b.e2[0], b.e2[1], b.e2[2]);
  const float tol = 1e-5f * (vlen2(ex) + vlen2(ey));
  bool shared = a.p0[0] == b.p0[0] && a.p0[1] == b.p0[1] && a.p0[2] == b.p0[2] && b.e1[0] == a.e2[0] &&
                b.e1[1] == a.e2[1] && b.e1[2] == a.e2[2];
  return shared && vlen2(vsub(diag, vadd(ex, ey))) <= tol && std::fabs(vdot(ex, ey)) <= tol;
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

std::string make_spot_light(vec3 position, vec3 direction, vec3 intensity, double cutoff_deg, double beam_deg,
                            Light* out) {
  if (!(vlen(direction) > 0.0f) || !std::isfinite(vlen(direction))) return "direction must be finite and not zero";
  const bool non_negative = intensity.x >= 0.0f && intensity.y >= 0.0f && intensity.z >= 0.0f;
  if (!non_negative || !(vmaxc(intensity) > 0.0f) || !std::isfinite(vmaxc(intensity)))
    return "intensity must be finite, >= 0 and not black";
  if (!(cutoff_deg > 0.0 && cutoff_deg <= 90.0)) return "cutoff_angle " + fmt_num(cutoff_deg) + " outside (0, 90] degrees";
  if (!(beam_deg >= 0.0 && beam_deg <= cutoff_deg))
    return "beam_width " + fmt_num(beam_deg) + " outside [0, cutoff_angle = " + fmt_num(cutoff_deg) + "] degrees";
  const double c = cutoff_deg * M_PI / 180.0, b = beam_deg * M_PI / 180.0;
  Light l = blank_light(LIGHT_SPOT);
  set3(l.pos, position);
  set3(l.dir, vnormalize(direction));
  set3(l.value, intensity);
  l.cutoff = float(c);
  l.cos_cutoff = float(std::cos(c));
  l.inv_transition = c - b > 1e-30 ? float(std::min(1.0 / (c - b), 1e30)) : 1e30f;
  l.power = float(spot_falloff_integral(c, b) * vlum(intensity));
  *out = l;
  return "";
}

double spot_falloff_integral(double cutoff, double beam) {
  // 2 pi [ int_0^b sin + int_b^c (c - t) / (c - b) sin t dt ]; the second
  // integral is cos b - (sin c - sin b) / (c - b), so the sum is
  // 1 - (sin c - sin b) / (c - b), which tends to 1 - cos c as b -> c.
  const double w = cutoff - beam;
  if (w < 1e-6) return 2.0 * M_PI * (1.0 - std::cos(cutoff) - 0.5 * w * std::sin(cutoff));
  return 2.0 * M_PI * (1.0 - (std::sin(cutoff) - std::sin(beam)) / w);
}

Light environment_light(vec3 radiance) {
  Light l = blank_light(LIGHT_ENVIRONMENT);
  set3(l.value, radiance);
  return l;  // power: finish_lights, once the bounds are known
}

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
  if (is_rectangle(scene.emit_tris, l.first_tri, l.tri_count)) l.flags |= LIGHT_QUAD;
  set3(l.pos, v3(float(cx / total), float(cy / total), float(cz / total)));
  l.power = float(M_PI * total * vlum(radiance) * ((flags & LIGHT_TWO_SIDED) ? 2.0 : 1.0));
  scene.lights.push_back(l);
  return index;
}

int add_analytic_light(Scene& scene, const AnalyticShape& shape, vec3 radiance, int flags, int prim) {
  const int index = int(scene.lights.size());
  Light l = blank_light(shape.kind == PRIM_SPHERE ? LIGHT_SPHERE : LIGHT_DISK);
  l.flags = flags;
  set3(l.value, radiance);
  set3(l.pos, shape.center);
  set3(l.dir, shape.normal);
  l.radius = shape.radius;
  l.prim = prim;
  const double r = shape.radius;
  const double area = (shape.kind == PRIM_SPHERE ? 4.0 : 1.0) * M_PI * r * r;
  l.area = float(area);
  l.power = float(M_PI * area * vlum(radiance) * ((flags & LIGHT_TWO_SIDED) ? 2.0 : 1.0));
  scene.lights.push_back(l);
  return index;
}

void parse_lights(const JNode& lights, Scene& scene) {
  size_t n = lights.array(0, 1u << 16);
  bool have_environment = false;
  Light environment;
  for (size_t i = 0; i < n; ++i) {
    JNode j = lights[i];
    std::string type = j.at("type").string();
    if (type == "spot") {
      j.allow_keys({"type", "position", "direction", "look_at", "intensity", "cutoff_angle", "beam_width"});
      vec3 pos = j.at("position").vec(-1e15, 1e15);
      vec3 dir;
      if (j.has("direction") == j.has("look_at")) j.fail("a spot light needs exactly one of \"direction\" and \"look_at\"");
      if (j.has("direction")) {
        dir = j.at("direction").vec();
        if (!(vlen(dir) > 0.0f)) j.at("direction").fail("direction must not be zero");
      } else {
        dir = vsub(j.at("look_at").vec(-1e15, 1e15), pos);
        if (!(vlen(dir) > 0.0f)) j.at("look_at").fail("look_at equals position");
      }
      vec3 intensity = emission_value(j.at("intensity"));
      double cutoff = 20.0;
      if (j.has("cutoff_angle")) {
        cutoff = j.at("cutoff_angle").number(-1e30, 1e30);
        if (!(cutoff > 0.0 && cutoff <= 90.0))
          j.at("cutoff_angle").fail("cutoff_angle " + fmt_num(cutoff) + " outside (0, 90] degrees");
      }
      double beam = 0.75 * cutoff;
      if (j.has("beam_width")) {
        beam = j.at("beam_width").number(-1e30, 1e30);
        if (!(beam >= 0.0 && beam <= cutoff))
          j.at("beam_width").fail("beam_width " + fmt_num(beam) + " outside [0, cutoff_angle = " + fmt_num(cutoff) +
                                  "] degrees");
      }
      Light l;
      std::string problem = make_spot_light(pos, dir, intensity, cutoff, beam, &l);
      if (!problem.empty()) j.fail(problem);
      scene.lights.push_back(l);
    } else if (type == "environment") {
      j.allow_keys({"type", "radiance"});
      if (have_environment) j.fail("a second environment light: a scene has at most one");
      have_environment = true;
      environment = environment_light(emission_value(j.at("radiance")));
    } else if (type == "point") {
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
      j.at("type").fail("unknown light type \"" + type +
                        "\" (expected point, spot, directional or environment; emitting objects make area lights)");
    }
  }
  // The kernels find the environment as the last light (lights.h).
  if (have_environment) scene.lights.push_back(environment);
}

void build_alias_table(const std::vector<double>& weight, std::vector<float>& keep, std::vector<int>& alias) {
  // Vose's method: slots scaled to mean 1; a slot under 1 is topped up from one over 1.
  const size_t n = weight.size();
  keep.assign(n, 1.0f);
  alias.resize(n);
  double total = 0.0;
  for (double w : weight) total += w;
  std::vector<double> scaled(n);
  std::vector<size_t> small, large;
  for (size_t i = 0; i < n; ++i) {
    alias[i] = int(i);
    scaled[i] = total > 0.0 ? weight[i] * double(n) / total : 1.0;
    (scaled[i] < 1.0 ? small : large).push_back(i);
  }
  while (!small.empty() && !large.empty()) {
    size_t s = small.back(), g = large.back();
    small.pop_back();
    keep[s] = float(scaled[s]);
    alias[s] = int(g);
    scaled[g] -= 1.0 - scaled[s];
    if (scaled[g] < 1.0) {
      large.pop_back();
      small.push_back(g);
    }
  }
  // What is left is 1 up to rounding: kept whole.
}

void finish_lights(Scene& scene) {
  const double r2 = scene.bound_radius * scene.bound_radius;
  double total = 0.0;
  for (size_t i = 0; i < scene.lights.size(); ++i) {
    Light& l = scene.lights[i];
    if (l.kind == LIGHT_DIRECTIONAL) l.power = float(M_PI * r2 * vlum(v3a(l.value)));
    // Into the bounding sphere: irradiance pi L over its area 4 pi R^2.
    if (l.kind == LIGHT_ENVIRONMENT) l.power = float(4.0 * M_PI * M_PI * r2 * vlum(v3a(l.value)));
    if (l.kind == LIGHT_ENVIRONMENT && i + 1 != scene.lights.size())
      throw std::logic_error("finish_lights: the environment light must be the last light (lights.h)");
    total += l.power;
  }
  for (Light& l : scene.lights) l.select_pdf = float(l.power / total);
  std::vector<double> power(scene.lights.size());
  for (size_t i = 0; i < power.size(); ++i) power[i] = scene.lights[i].power;
  std::vector<float> keep;
  std::vector<int> alias;
  build_alias_table(power, keep, alias);
  for (size_t i = 0; i < power.size(); ++i) {
    scene.lights[i].alias_q = keep[i];
    scene.lights[i].alias = alias[i];
  }
}

}  // namespace quasar
