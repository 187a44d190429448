#include "device/bvh_choice.h"

#include <stdexcept>

namespace quasar {

BvhChoice choose_bvh(const std::string& request, const DeviceInfo& dev) {
  BvhChoice c;
  if (request == "4" || request == "8") {
    c.width = request == "8" ? 8 : 4;
    c.reason = "--bvh " + request;
    return c;
  }
  if (request != "auto") throw std::invalid_argument("--bvh " + request + ": expected 4, 8 or auto");
  // Render A/B, docs/bvh.md "Which layout the renderer uses" (PoCL 3.1, CPU).
  if (dev.type & CL_DEVICE_TYPE_CPU) {
    c.width = 4;
    c.reason = "auto: CPU device";
  } else {
    c.width = 8;
    c.reason = "auto: not a CPU device, the compressed nodes (half the node bytes) were designed for GPUs; not measured";
  }
  return c;
}

}  // namespace quasar
