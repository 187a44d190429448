// materials.h: the "materials" block: each material a sum of parts (diffuse,
// lobe, mirror; or a dielectric alone), validated for energy conservation,
// with the quasi-specular split (method.md eq. 6) resolved into qs_mask.
#ifndef QUASAR_SCENE_MATERIALS_H
#define QUASAR_SCENE_MATERIALS_H

#include <string>

#include "scene/json_node.h"
#include "scene/scene.h"

namespace quasar {

// Half-width angle (degrees) of the energy-normalised Phong lobe cos^n:
// where it falls to half its peak, acos(2^(-1/n)).
double lobe_half_angle_deg(double exponent);

// Half-width angle (degrees) of a GGX reflection lobe of roughness alpha at
// normal incidence: where f cos falls to half its peak (materials.cpp; 90 for
// alpha >= 0.74). The split's criterion for microfacet lobes.
double ggx_half_angle_deg(double alpha);

// Fills scene.materials, material_names and the textures they use.
// max_lobe_angle_deg: the global criterion of the top-level "split" block.
void parse_materials(const JNode& materials, double max_lobe_angle_deg, Scene& scene, const SceneLimits& limits);

// The index of the material named by `name_node` (a string), or a SceneError.
int find_material(const Scene& scene, const JNode& name_node);

// The index of the built-in material of transparent sensors (index-matched:
// a null interface every ray crosses unchanged), added on first use under the
// name "(transparent sensor)", which no JSON material can take.
int transparent_sensor_material(Scene& scene);

// An image file as linear RGB in [0, 1], row 0 the top row. Integer formats
// are decoded from sRGB unless the file says it is linear; float formats are
// taken as linear. Throws std::runtime_error with a plain message.
ImageTexture load_image_texture(const std::string& path, size_t max_texels);
// The same from an encoded PNG or JPEG in memory (glTF's embedded images);
// `name` becomes the texture's path (its identity, for messages).
ImageTexture decode_image_texture(const unsigned char* data, size_t size, const std::string& name, size_t max_texels);

}  // namespace quasar

#endif
