#include "photon/photon_map.h"

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdio>
#include <stdexcept>
#include <string>

#include <unistd.h>

#include "photon/kdtree_build.h"
#include "photon/photon_order.h"

namespace quasar {

namespace {
double seconds_since(std::chrono::steady_clock::time_point& t) {
  auto now = std::chrono::steady_clock::now();
  double s = std::chrono::duration<double>(now - t).count();
  t = now;
  return s;
}
}  // namespace

// Retraces of one pass before an overflowing photon buffer is an error.
constexpr int kMaxOverflowRetries = 3;

// Refuses a photon map the machine cannot hold, once its buffer is created
// and before a pass fills it (a filled buffer would fail mid-render, or the
// system would kill the process): the device's buffers, this one included,
// against the device's memory, and on the host
// the records read back, the tree and the build's scratch against the
// machine's memory; a CPU device's buffers are host memory too.
void PhotonMap::check_memory(long long capacity) const {
  const double mib = 1048576.0;
  const DeviceInfo& d = cl_.info();
  const long long device = capacity * (long long)sizeof(Photon);
  if ((double)cl_.allocated_bytes() > (double)d.global_mem) {
    char m[320];
    std::snprintf(m, sizeof m, "device out of memory: a photon buffer of %lld photons (%.1f MiB) brings the buffers "
                  "allocated to %.1f MiB, more than %s's %.1f MiB (fewer --photons, or --max-stored)",
                  capacity, device / mib, cl_.allocated_bytes() / mib, d.name.c_str(), d.global_mem / mib);
    throw ClError(m);
  }
  const bool cpu = (d.type & CL_DEVICE_TYPE_CPU) != 0;
  // A CPU device's buffers are host memory: the trace buffer, and with the
  // pipeline the tree buffer beside it.
  const long long device_copies = cpu ? (opt_.pipeline ? 2 : 1) : 0;
  const long long per_photon = 2 * (long long)sizeof(Photon) + KdTreeBuilder::bytes_per_photon() +
                               CanonicalOrder::kBytesPerPhoton + device_copies * (long long)sizeof(Photon);
  const double host = (double)capacity * (double)per_photon + (double)opt_.photons * CanonicalOrder::kBytesPerPath;
  const double phys = (double)sysconf(_SC_PHYS_PAGES) * (double)sysconf(_SC_PAGE_SIZE);
  if (phys > 0 && host > phys) {
    char m[400];
    std::snprintf(m, sizeof m, "host out of memory: a photon map of %lld photons needs %.1f MiB (%lld bytes per "
                  "photon: records read back, kd-tree, build scratch%s), this machine has %.1f MiB (fewer --photons, "
                  "or --max-stored)", capacity, host / mib, per_photon,
                  device_copies == 2 ? ", the CPU device's trace and tree buffers" : device_copies ? ", the CPU device's buffer" : "",
                  phys / mib);
    throw ClError(m);
  }
}

// The photon records and, in sensor scenes, the triangle of each; elsewhere
// the kernel gets a NULL pointer it never touches.
void PhotonMap::allocate(long long capacity) {
  char what[96];
  std::snprintf(what, sizeof what, "photon buffer (%lld photons of %zu bytes)", capacity, sizeof(Photon));
  buf_ = cl_.buffer(what, (size_t)capacity * sizeof(Photon));
  if (opt_.sensors) prims_buf_ = cl_.buffer("photon triangles (sensor meshes)", (size_t)capacity * sizeof(cl_int));
  capacity_ = capacity;
}

PhotonMap::PhotonMap(ClContext& cl, const DeviceScene& dev, const std::string& program_options,
                     const PhotonMapOptions& opt, BuildReport* report)
    : cl_(cl), dev_(dev), opt_(opt) {
  prog_ = cl_.build("photon_trace.cl", program_options, report);
  kernel_ = cl::Kernel(prog_, "photon_trace");
  local_size_ = work_group_size(kernel_, cl_);
  allocate(opt_.capacity);
  check_memory(opt_.capacity);
  // Paths are numbered in 32 bits (the launch offset, the canonical order).
  if (opt_.photons > INT_MAX)
    throw ClError("--photons " + std::to_string(opt_.photons) + ": at most " + std::to_string(INT_MAX) +
                  " photons a pass (the photon kernel numbers its paths in 32 bits)");
  counters_ = cl_.buffer("photon counters", PHOTON_STAT_COUNT * sizeof(cl_uint));
  params_ = cl_.buffer("photon pass parameters", sizeof(RenderParams), nullptr, CL_MEM_READ_ONLY);
}

void PhotonMap::fill_params(RenderParams& p) const {
  p.photon_count = (int)photons_.size();
  p.photon_scale = emitted_ > 0 ? (float)(1.0 / (double)emitted_) : 0.0f;
  p.max_photons = (int)capacity_;
  for (int t = 0; t < 4; ++t) p.tag_start[t] = tag_start_[t];
}

PhotonMap::~PhotonMap() {
  // Non-blocking reads of launches in flight still target flight_.counters.
  try {
    if (flight_.pass >= 0) cl_.queue().finish();
  } catch (const cl::Error&) {
  }
}

namespace {
// The counters' start: all zero; after each launch the cut counters start
// again while the deposit counter (index 0) runs on. Static, so that a
// non-blocking write may read it after the call returns.
static_assert(PHOTON_STAT_STORED == 0, "the deposit counter leads the counters");
const cl_uint kZeroCounters[PHOTON_STAT_COUNT] = {};

double device_seconds(const std::vector<cl::Event>& events) {
  double s = 0.0;
  for (const cl::Event& e : events)
    s += 1e-9 * (double)(e.getProfilingInfo<CL_PROFILING_COMMAND_END>() - e.getProfilingInfo<CL_PROFILING_COMMAND_START>());
  return s;
}
}  // namespace

void PhotonMap::launch(RenderParams p, long long pass) {
  auto& q = cl_.queue();
  const long long n = opt_.photons;
  p.photon_scale = (float)(1.0 / (double)n);
  p.max_photons = (int)capacity_;
  flight_.pass = pass;  // from the first enqueue on, the destructor waits
  flight_.params = p;
  flight_.kernels.clear();
  flight_.counters.assign((size_t)((n + kPhotonLaunch - 1) / kPhotonLaunch), {});
  const int karg = dev_.set_args(kernel_, params_);
  q.enqueueWriteBuffer(params_, CL_TRUE, 0, sizeof p, &p);
  kernel_.setArg(karg + 2, buf_);
  kernel_.setArg(karg + 3, counters_);
  if (prims_buf_()) kernel_.setArg(karg + 4, prims_buf_);
  else kernel_.setArg(karg + 4, sizeof(cl_mem), nullptr);  // OpenCL 1.2: a NULL __global pointer
  q.enqueueWriteBuffer(counters_, CL_FALSE, 0, sizeof kZeroCounters, kZeroCounters);
  for (size_t i = 0; i < flight_.counters.size(); ++i) {
    const long long first = (long long)i * kPhotonLaunch;
    if (i > 0)
      q.enqueueWriteBuffer(counters_, CL_FALSE, sizeof(cl_uint), sizeof kZeroCounters - sizeof(cl_uint), kZeroCounters + 1);
    cl_uint cnt = (cl_uint)std::min(kPhotonLaunch, n - first);
    kernel_.setArg(karg, (cl_uint)first);
    kernel_.setArg(karg + 1, cnt);
    cl::Event ev;
    q.enqueueNDRangeKernel(kernel_, cl::NullRange, global_size(cnt, local_size_), cl::NDRange(local_size_), nullptr, &ev);
    flight_.kernels.push_back(ev);
    q.enqueueReadBuffer(counters_, CL_FALSE, 0, sizeof kZeroCounters, flight_.counters[i].data());
  }
  q.flush();
  flight_.launched = std::chrono::steady_clock::now();
}

cl_uint PhotonMap::wait_launches(PhotonPassCounts& c) {
  cl_.queue().finish();
  flight_.pass = -1;
  cl_uint stored = 0;
  c.cut = c.safety = 0;
  c.cut_power = 0.0;
  for (const auto& k : flight_.counters) {
    stored = k[PHOTON_STAT_STORED];
    c.cut += k[PHOTON_STAT_CUT];
    c.cut_power += (double)k[PHOTON_STAT_CUT_POWER] / PHOTON_CUT_POWER_UNITS;
    c.safety += k[PHOTON_STAT_SAFETY];
  }
  c.trace_s += device_seconds(flight_.kernels);
  return stored;
}

void PhotonMap::reserve_tree(long long n) {
  if (n <= tree_capacity_ && tree_buf_()) return;
  const long long cap = n + n / 8 + 1024;  // room for the next passes' spread
  const DeviceInfo& d = cl_.info();
  const double mib = 1048576.0, bytes = (double)cap * sizeof(Photon);
  // allocated_bytes() still counts a tree buffer this replaces: on a regrowth
  // the check is conservative by that much.
  if ((double)cl_.allocated_bytes() + bytes > (double)d.global_mem) {
    char m[360];
    std::snprintf(m, sizeof m, "device out of memory: the photon tree of %lld photons (%.1f MiB) beside the other "
                  "buffers (%.1f MiB) exceeds %s's %.1f MiB (fewer --photons, or --photon-pipeline off, which keeps "
                  "the tree in the trace buffer)", cap, bytes / mib, cl_.allocated_bytes() / mib, d.name.c_str(),
                  d.global_mem / mib);
    throw ClError(m);
  }
  tree_buf_ = cl::Buffer();
  char what[96];
  std::snprintf(what, sizeof what, "photon tree (%lld photons of %zu bytes)", cap, sizeof(Photon));
  tree_buf_ = cl_.buffer(what, (size_t)cap * sizeof(Photon));
  tree_capacity_ = cap;
}

void PhotonMap::order_and_build(long long n, const Deposited& deposited, PhotonPassCounts& c,
                                std::chrono::steady_clock::time_point& t) {
  if (deposited) deposited(photons_, prims_);
  // The records into canonical order (photon_order.h), their ordering fields
  // cleared by the build.
  order_.compute(photons_, n);
  // The faster layout for this BDD (bench/bench_tags, docs/method-notes.md):
  // at BDD 0 every camera vertex needs all components, and one tree holding
  // every tag is walked once (tag_start[0] = -1); at BDD >= 1 the vertices
  // before BDD need E0 and Eqc only, and one tree per component wins: photons
  // grouped by tag (canonical order kept within each group), each group its
  // own left-balanced tree (RenderParams.tag_start).
  const long long stored = (long long)photons_.size();
  if (opt_.bdd == 0) {
    tag_start_[0] = -1;
    tag_start_[1] = tag_start_[2] = 0;
    tag_start_[3] = (int)stored;
  } else {
    order_.group_by_tag(photons_);
    for (int t = 0; t < 4; ++t) tag_start_[t] = order_.tag_start(t);
  }
  order_.gather(photons_, tree_);
  c.order_s = seconds_since(t);
  photons_.resize((size_t)stored);
  if (opt_.bdd == 0) {
    builder_.build(tree_.data(), stored, photons_.data(), PHOTON_TAG_MASK);
  } else {
    for (int t = 0; t < 3; ++t)
      builder_.build(tree_.data() + tag_start_[t], tag_start_[t + 1] - tag_start_[t], photons_.data() + tag_start_[t],
                     PHOTON_TAG_MASK);
  }
  c.build_s = seconds_since(t);
}

PhotonPassCounts PhotonMap::trace(RenderParams p, long long pass, const Deposited& deposited, const RenderParams* next,
                                  long long next_pass) {
  auto& q = cl_.queue();
  const long long n = opt_.photons;
  PhotonPassCounts c;
  auto t = std::chrono::steady_clock::now();
  if (flight_.pass != pass) {
    if (flight_.pass >= 0) wait_launches(c);  // another pass's photons: discarded
    c.trace_s = 0.0;
    launch(p, pass);
  }
  for (int attempt = 0;; ++attempt) {
    const RenderParams launched = flight_.params;
    cl_uint stored = wait_launches(c);
    if (stored <= (cl_uint)capacity_) {
      photons_.resize(stored);
      break;
    }
    // Overflow: grow the buffer and trace the same photons again.
    long long need = (long long)stored + stored / 4 + 1024;
    std::fprintf(stderr, "photon buffer overflow in pass %lld: %u photons deposited, capacity %lld; growing to %lld\n",
                 pass, stored, capacity_, need);
    if (attempt >= kMaxOverflowRetries) throw std::runtime_error("photon buffer keeps overflowing");
    allocate(need);
    check_memory(need);
    launch(launched, pass);
  }
  seconds_since(t);  // the wait for the launches (their device time is c.trace_s)
  if (!photons_.empty()) q.enqueueReadBuffer(buf_, CL_TRUE, 0, photons_.size() * sizeof(Photon), photons_.data());
  prims_.assign(prims_buf_() ? photons_.size() : 0, -1);
  if (!prims_.empty()) q.enqueueReadBuffer(prims_buf_, CL_TRUE, 0, prims_.size() * sizeof(cl_int), prims_.data());
  c.readback_s = seconds_since(t);
  // The trace buffer is free again: the next pass's photons go on the device
  // while the host orders and builds this pass's tree.
  const bool ahead = opt_.pipeline && next && next_pass >= 0;
  if (ahead) launch(*next, next_pass);
  order_and_build(n, deposited, c, t);
  if (ahead) {
    // The host's part since the launch, against the device time of the
    // launches it overlapped (waiting for them: the upload would anyway, in
    // the queue behind them).
    const double host_s = std::chrono::duration<double>(t - flight_.launched).count();
    if (!flight_.kernels.empty()) flight_.kernels.back().wait();
    seconds_since(t);  // the wait: the device was the slower side
    c.overlap_s = std::min(host_s, device_seconds(flight_.kernels));
  }
  const cl::Buffer& dst = opt_.pipeline ? (reserve_tree((long long)photons_.size()), tree_buf_) : buf_;
  if (!photons_.empty()) q.enqueueWriteBuffer(dst, CL_TRUE, 0, photons_.size() * sizeof(Photon), photons_.data());
  c.upload_s = seconds_since(t);
  emitted_ = n;
  c.emitted = n;
  c.stored = (long long)photons_.size();
  return c;
}

}  // namespace quasar
