// The path tracer in stages (kernels/path_wavefront.cl): path state in
// device buffers, one kernel per stage, the host looping the stages until
// every path of the tile has finished its samples. Same images as the
// megakernel (kernels/path_trace.cl) for the same seed.
#pragma once
#include <string>

#include "cl/runtime.h"
#include "device/device_scene.h"

namespace quasar {

class WavefrontTracer {
 public:
  // Builds the stage kernels with `options` (the path tracer's program
  // options) and buffers for tiles of up to tile_pixels paths.
  WavefrontTracer(ClContext& cl, const DeviceScene& dev, const std::string& options, int tile_pixels,
                  BuildReport* report);

  // Traces one tile: `params` (already on the device in params_buf) names
  // the tile; writes out, bad and rays as kernels/path_trace.cl does.
  // Returns the rounds (extend, shade, shadow, finish) it took. Per-stage
  // device times: scripts/kernel-times.sh (the kernels are wf_*).
  int trace(cl::Buffer& params_buf, int tile_count, const cl::Buffer& out, const cl::Buffer& bad,
            const cl::Buffer& rays);

 private:
  ClContext& cl_;
  const DeviceScene& dev_;
  cl::Program prog_;
  cl::Kernel generate_, extend_, shade_, shadow_, finish_;
  cl::Buffer paths_, shadows_, queue_[2], shadow_queue_, ended_, counts_;
  size_t local_ = 64;
};

}  // namespace quasar
