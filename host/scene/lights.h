// lights.h: area lights from emitting objects, point and directional lights
// from the "lights" block, their power and the selection CDF.
//
// Power (luminance-weighted, W) is what light selection is proportional to:
//   area:        pi * A * lum(L_e), doubled when two-sided
//   point:       4 pi * lum(I)
//   directional: pi * R^2 * lum(E), R the radius of the scene's bounding
//                sphere (the disc photons start from covers the scene)
//   spot:        lum(I) * spot_falloff_integral(cutoff, beam)
//   environment: 4 pi^2 R^2 lum(L), the power entering the bounding sphere
#ifndef QUASAR_SCENE_LIGHTS_H
#define QUASAR_SCENE_LIGHTS_H

#include <string>
#include <vector>

#include "scene/json_node.h"
#include "scene/mesh_io.h"
#include "scene/scene.h"
#include "scene/shapes.h"

namespace quasar {

// Appends the light of an emitting object and its triangles `tris` (indices
// into mesh, world space, nonzero area) to scene.emit_tris, with the area
// CDF. Returns the light's index.
int add_area_light(Scene& scene, const TriMesh& mesh, const std::vector<uint32_t>& tris, vec3 radiance,
                   int flags);

// Appends the light of an exact sphere or disk (LIGHT_SPHERE, LIGHT_DISK;
// power pi A lum(L_e), doubled when two-sided, as an area light's). `prim`:
// its index in scene.shade, -1 when invisible. Returns the light's index.
int add_analytic_light(Scene& scene, const AnalyticShape& shape, vec3 radiance, int flags, int prim);

// A spot light (Mitsuba 3's `spot`: intensity I on the axis, falloff 1
// within beam_deg of the axis, linear in the angle down to 0 at cutoff_deg).
// Returns "" and sets *out, or says what is wrong (for importers, which name
// the place themselves): cutoff in (0, 90], beam in [0, cutoff], I >= 0 not
// black, direction not zero.
std::string make_spot_light(vec3 position, vec3 direction, vec3 intensity, double cutoff_deg, double beam_deg,
                            Light* out);

// The solid-angle integral of the spot falloff (angles in radians):
// 2 pi (1 - (sin c - sin b) / (c - b)); a spot's power is lum(I) times it.
double spot_falloff_integral(double cutoff, double beam);

// A constant environment of radiance L (Mitsuba 3's `constant`). It must be
// the last light of the scene and the only one (parse_lights sees to it).
Light environment_light(vec3 radiance);

// The "lights" block: point, spot, directional and environment lights.
void parse_lights(const JNode& lights, Scene& scene);

// Once the bounds are known: directional power, then select_pdf of every
// light (proportional to power) and the alias table the kernels sample from
// (Light.alias_q, Light.alias).
void finish_lights(Scene& scene);

// Vose's alias table of `weight` (not all zero): slot i keeps i with
// probability keep[i], else gives alias[i]; slot chosen uniformly, so i is
// chosen with probability weight[i] / sum (lights.h, light_select).
void build_alias_table(const std::vector<double>& weight, std::vector<float>& keep, std::vector<int>& alias);

}  // namespace quasar

#endif
