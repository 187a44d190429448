// The plate of figure 2 (scenes/plate_hg.json: 3 mm of dense HG medium,
// sigma_s 7.5 /mm, g 0.9, albedo 1, behind a dielectric boundary of IOR 1.5,
// 0.1 mm above a checkerboard sheet) for render tests, with the camera and
// the lamp of the test: the path tracer cannot do next-event estimation
// through the dielectric, so only paths that leave the plate and hit the lamp
// count, and tests use larger lamps than the scene's to afford a reference.
#pragma once
#include <string>

#include "scene/scene.h"

namespace quasar::test {

// `camera`: the scene's "camera" object; `lamp`: one entry of "objects" with
// material "lamp" and an emission.
inline Scene plate_test_scene(const std::string& camera, const std::string& lamp, const std::string& name) {
  const std::string json = R"({"camera": )" + camera + R"(,
    "materials": {
      "paper": {"diffuse": {"checker": {"a": [0.8, 0.8, 0.8], "b": [0.08, 0.08, 0.08], "size": 0.01}}},
      "plate": {"dielectric": {"ior": 1.5}},
      "lamp": {}
    },
    "objects": [
      {"shape": "quad", "center": [0, 0, 0], "u": [0.15, 0, 0], "v": [0, 0, -0.15], "material": "paper"},
      {"shape": "box", "min": [-0.04, 0.0001, -0.04], "max": [0.04, 0.0031, 0.04], "material": "plate",
       "medium": {"sigma_s": [7500, 7500, 7500], "sigma_a": [0, 0, 0], "g": 0.9, "phase": "quasi_specular"}},
      )" + lamp + R"(
    ]
  })";
  return load_scene_from_string(json, name, ".");
}

}  // namespace quasar::test
