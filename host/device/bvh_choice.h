// bvh_choice.h: which BVH (4-wide or 8-wide compressed) a render uses on a
// device: `quasar render --bvh 4|8|auto`, the scene's render.bvh, auto by default.
#pragma once
#include <string>

#include "cl/runtime.h"

namespace quasar {

struct BvhChoice {
  int width = 4;            // 4 or 8: the tree DeviceScene builds, the programs' QUASAR_BVH_WIDTH
  std::string reason;       // why, for the log and --stats ("--bvh 8", "auto: CPU device ...")
};

// request: "4", "8" or "auto"; anything else throws std::invalid_argument.
// auto picks by device type from the render A/B measured in docs/bvh.md
// ("Which layout the renderer uses").
BvhChoice choose_bvh(const std::string& request, const DeviceInfo& dev);

}  // namespace quasar
