#include "render/wavefront.h"

#include <utility>

namespace quasar {

WavefrontTracer::WavefrontTracer(ClContext& cl, const DeviceScene& dev, const std::string& options, int tile_pixels,
                                 BuildReport* report)
    : cl_(cl), dev_(dev) {
  prog_ = cl_.build("path_wavefront.cl", options, report);
  generate_ = cl::Kernel(prog_, "wf_generate");
  extend_ = cl::Kernel(prog_, "wf_extend");
  shade_ = cl::Kernel(prog_, "wf_shade");
  shadow_ = cl::Kernel(prog_, "wf_shadow");
  finish_ = cl::Kernel(prog_, "wf_finish");
  local_ = work_group_size(shade_, cl_);
  // The state records' sizes as the device compiler lays them out.
  cl::Kernel sizes(prog_, "wf_sizes");
  cl::Buffer sizes_buf = cl_.buffer("wavefront record sizes", 2 * sizeof(cl_int));
  sizes.setArg(0, sizes_buf);
  auto& q = cl_.queue();
  q.enqueueNDRangeKernel(sizes, cl::NullRange, cl::NDRange(1), cl::NullRange);
  cl_int sz[2] = {0, 0};
  q.enqueueReadBuffer(sizes_buf, CL_TRUE, 0, sizeof sz, sz);
  const size_t n = (size_t)tile_pixels;
  paths_ = cl_.buffer("wavefront path states", n * (size_t)sz[0]);
  shadows_ = cl_.buffer("wavefront shadow rays", n * (size_t)sz[1]);
  for (auto& b : queue_) b = cl_.buffer("wavefront path queue", n * sizeof(cl_int));
  shadow_queue_ = cl_.buffer("wavefront shadow queue", n * sizeof(cl_int));
  ended_ = cl_.buffer("wavefront ended queue", n * sizeof(cl_int));
  counts_ = cl_.buffer("wavefront queue counts", 3 * sizeof(cl_int));
}

int WavefrontTracer::trace(cl::Buffer& params_buf, int tile_count, const cl::Buffer& out, const cl::Buffer& bad,
                           const cl::Buffer& rays) {
  auto& q = cl_.queue();
  auto launch = [&](cl::Kernel& k, int n) {
    q.enqueueNDRangeKernel(k, cl::NullRange, global_size(n, local_), cl::NDRange(local_));
  };
  int a = dev_.set_args(generate_, params_buf);
  generate_.setArg(a, paths_);
  generate_.setArg(a + 1, queue_[0]);
  launch(generate_, tile_count);
  int n = tile_count, cur = 0, rounds = 0;
  // counts: paths queued for the next round, shadow rays, ended samples (path_wavefront.cl, WF_COUNT_*).
  cl_int counts[3];
  while (n > 0) {
    static const cl_int zero[3] = {0, 0, 0};
    q.enqueueWriteBuffer(counts_, CL_FALSE, 0, sizeof zero, zero);
    a = dev_.set_args(extend_, params_buf);
    extend_.setArg(a, paths_);
    extend_.setArg(a + 1, queue_[cur]);
    extend_.setArg(a + 2, (cl_int)n);
    launch(extend_, n);
    a = dev_.set_args(shade_, params_buf);
    shade_.setArg(a, paths_);
    shade_.setArg(a + 1, shadows_);
    shade_.setArg(a + 2, queue_[cur]);
    shade_.setArg(a + 3, (cl_int)n);
    shade_.setArg(a + 4, queue_[1 - cur]);
    shade_.setArg(a + 5, shadow_queue_);
    shade_.setArg(a + 6, ended_);
    shade_.setArg(a + 7, counts_);
    launch(shade_, n);
    q.enqueueReadBuffer(counts_, CL_TRUE, 0, sizeof counts, counts);
    if (counts[1] > 0) {
      a = dev_.set_args(shadow_, params_buf);
      shadow_.setArg(a, paths_);
      shadow_.setArg(a + 1, shadows_);
      shadow_.setArg(a + 2, shadow_queue_);
      shadow_.setArg(a + 3, counts[1]);
      launch(shadow_, counts[1]);
    }
    if (counts[2] > 0) {
      a = dev_.set_args(finish_, params_buf);
      finish_.setArg(a, paths_);
      finish_.setArg(a + 1, ended_);
      finish_.setArg(a + 2, counts[2]);
      finish_.setArg(a + 3, queue_[1 - cur]);
      finish_.setArg(a + 4, counts_);
      finish_.setArg(a + 5, out);
      finish_.setArg(a + 6, bad);
      finish_.setArg(a + 7, rays);
      launch(finish_, counts[2]);
      q.enqueueReadBuffer(counts_, CL_TRUE, 0, sizeof(cl_int), counts);
    }
    n = counts[0];
    cur = 1 - cur;
    rounds += 1;
  }
  return rounds;
}

}  // namespace quasar
