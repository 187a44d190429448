// features.h (host): the scene's feature mask. The bits are defined once in
// kernels/shared/features.h, shared with the device programs, which are built
// with -DQUASAR_FEATURES=<mask> (style.md pattern 3).
#ifndef QUASAR_SCENE_FEATURES_H
#define QUASAR_SCENE_FEATURES_H

#include <cstdint>
#include <string>
#include <vector>

#include "kernels/shared/features.h"
#include "kernels/shared/types.h"

namespace quasar {

// The features the given materials and lights need. Area lights need no bit;
// FEAT_MEDIA is set by the loader when an object has a "medium" (or is a
// transparent sensor), FEAT_SENSORS when an object is a sensor.
uint32_t scene_features(const std::vector<Material>& materials, const std::vector<Light>& lights);

// "checker|lobe|qs" (or "none"), for logs and cache-key descriptions.
std::string feature_names(uint32_t mask);

// The inverse of feature_names: "checker|lobe" ('|' or ',' between names,
// "none" or "" for 0). Throws std::invalid_argument naming an unknown name
// and listing the known ones.
uint32_t parse_feature_names(const std::string& list);

}  // namespace quasar

#endif
