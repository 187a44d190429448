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
  // Returns the rounds (extend, shade, shadow, finish, compact; one
  // blocking read of the next queue's length each) it took. Per-stage
  // device times: scripts/kernel-times.sh (the kernels are wf_*).
  int trace(cl::Buffer& params_buf, int tile_count, const cl::Buffer& out, const cl::Buffer& bad,
            const cl::Buffer& rays);

 private:
  ClContext& cl_;
  const DeviceScene& dev_;
  cl::Program prog_;
  // Sets the state planes (path_wavefront.cl, WF_STATE_ARGS) from argument a; returns the next.
  int set_state(cl::Kernel& k, int a);
  cl::Kernel generate_, extend_, shade_, shadow_, finish_, compact_;
  // Word planes of the path records (Rng, PathState, PtEstimate, PtPixel,
  // Hit, PtShadow), then the samples begun, the hit result and the flags.
  static constexpr int kRecords = 6;
  cl::Buffer records_[kRecords], samples_, hit_, flags_;
  cl::Buffer queue_[2], go_, count_;
  int cap_ = 0;
  size_t local_ = 64;
};

}  // namespace quasar
