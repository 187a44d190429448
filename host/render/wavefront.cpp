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
  compact_ = cl::Kernel(prog_, "wf_compact");
  local_ = work_group_size(shade_, cl_);
  // The state records' sizes as the device compiler lays them out.
  cl::Kernel sizes(prog_, "wf_sizes");
  cl::Buffer sizes_buf = cl_.buffer("wavefront record sizes", kRecords * sizeof(cl_int));
  sizes.setArg(0, sizes_buf);
  auto& q = cl_.queue();
  q.enqueueNDRangeKernel(sizes, cl::NullRange, cl::NDRange(1), cl::NullRange);
  cl_int sz[kRecords] = {};
  q.enqueueReadBuffer(sizes_buf, CL_TRUE, 0, sizeof sz, sz);
  // The words of one path's record lie a plane apart. A plane of a multiple
  // of 4 KiB would put them all in one cache set (64 K paths: 80 words in
  // one set of an 8-way L1, every store a miss; measured 14x slower
  // generate): the stride is a cache line more than the tile's pixels, so
  // word k of a record lies k lines further along the sets.
  cap_ = (tile_pixels + 15) / 16 * 16 + 16;
  const size_t n = (size_t)tile_pixels;
  for (int r = 0; r < kRecords; ++r)
    records_[r] = cl_.buffer("wavefront path records", (size_t)cap_ * (size_t)sz[r]);
  samples_ = cl_.buffer("wavefront samples begun", n * sizeof(cl_int));
  hit_ = cl_.buffer("wavefront hit results", n * sizeof(cl_int));
  flags_ = cl_.buffer("wavefront path flags", n * sizeof(cl_int));
  for (auto& b : queue_) b = cl_.buffer("wavefront path queue", n * sizeof(cl_int));
  go_ = cl_.buffer("wavefront next-round flags", n * sizeof(cl_int));
  count_ = cl_.buffer("wavefront queue length", sizeof(cl_int));
}

int WavefrontTracer::set_state(cl::Kernel& k, int a) {
  for (auto& b : records_) k.setArg(a++, b);
  k.setArg(a++, samples_);
  k.setArg(a++, hit_);
  k.setArg(a++, flags_);
  k.setArg(a++, (cl_int)cap_);
  return a;
}

int WavefrontTracer::trace(cl::Buffer& params_buf, int tile_count, const cl::Buffer& out, const cl::Buffer& bad,
                           const cl::Buffer& rays) {
  auto& q = cl_.queue();
  auto launch = [&](cl::Kernel& k, int n) {
    q.enqueueNDRangeKernel(k, cl::NullRange, global_size(n, local_), cl::NDRange(local_));
  };
  int a = set_state(generate_, dev_.set_args(generate_, params_buf));
  generate_.setArg(a, queue_[0]);
  launch(generate_, tile_count);
  int n = tile_count, cur = 0, rounds = 0;
  while (n > 0) {
    // Every stage runs over this round's queue; shadow and finish act on the
    // paths shade flagged (path_wavefront.cl).
    for (cl::Kernel* k : {&extend_, &shade_, &shadow_}) {
      a = set_state(*k, dev_.set_args(*k, params_buf));
      k->setArg(a, queue_[cur]);
      k->setArg(a + 1, (cl_int)n);
      launch(*k, n);
    }
    a = set_state(finish_, dev_.set_args(finish_, params_buf));
    finish_.setArg(a, queue_[cur]);
    finish_.setArg(a + 1, (cl_int)n);
    finish_.setArg(a + 2, go_);
    finish_.setArg(a + 3, out);
    finish_.setArg(a + 4, bad);
    finish_.setArg(a + 5, rays);
    launch(finish_, n);
    compact_.setArg(0, queue_[cur]);
    compact_.setArg(1, (cl_int)n);
    compact_.setArg(2, go_);
    compact_.setArg(3, queue_[1 - cur]);
    compact_.setArg(4, count_);
    q.enqueueNDRangeKernel(compact_, cl::NullRange, cl::NDRange(1), cl::NullRange);
    cl_int next = 0;
    q.enqueueReadBuffer(count_, CL_TRUE, 0, sizeof next, &next);
    n = next;
    cur = 1 - cur;
    rounds += 1;
  }
  return rounds;
}

}  // namespace quasar
