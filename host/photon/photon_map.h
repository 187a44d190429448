// photon_map.h: one pass's photon map on the device. Traces the pass's photons
// (kernels/photon_trace.cl) in launches of kPhotonLaunch, grows the buffer and
// traces them again when it overflows (never dropping photons, which would
// bias the estimate), puts them in canonical order and lays the kd-tree out
// for the backward diffuse depth (one tree, or one per component), and
// uploads it for the camera pass. Takes the flattened scene (device/), not
// the render loop: data flows photon map -> camera pass.
//
// Passes overlap (the pipeline): once a pass's records are read back, the
// next pass's photons can be traced on the device (into the trace buffer)
// while the host orders this pass's records and builds its tree, which goes
// into a buffer of its own for the camera pass. Each pass's photons depend
// on its parameters alone, so the images are those of passes run one after
// the other, bit for bit.
#pragma once
#include <array>
#include <chrono>
#include <functional>
#include <vector>

#include "cl/runtime.h"
#include "device/device_scene.h"
#include "photon/kdtree_build.h"
#include "photon/photon_order.h"
#include "kernels/shared/types.h"

namespace quasar {

// Photons per kernel launch: keeps each launch short (watchdogs, interrupt
// latency) and the per-launch counters of cut paths within a uint
// (kernels/shared/types.h, PHOTON_STAT_*).
constexpr long long kPhotonLaunch = 1 << 22;

struct PhotonMapOptions {
  long long photons = 0;   // emitted per pass
  long long capacity = 0;  // initial buffer capacity in photons (photon_buffer_capacity, render_options.h)
  int bdd = 0;             // backward diffuse depth: chooses the tree layout
  // The scene has sensor meshes (FEAT_SENSORS): the kernel also writes the
  // triangle of each photon record (a BVH leaf index, -1 in a volume).
  bool sensors = false;
  // The pipeline (above): the tree in a buffer of its own, so that the next
  // pass's photons can be traced meanwhile. Off: the tree goes back into the
  // trace buffer (less device memory; passes one after the other).
  bool pipeline = true;
};

struct PhotonPassCounts {
  long long emitted = 0, stored = 0;
  // Seconds of this pass: tracing (the launches' device time from profiling
  // events, retraces included), the read-back of the records, the host's
  // canonical order (and the `deposited` callback), the kd-tree build, the
  // upload. `overlap_s`: of order and build, the seconds the device spent
  // tracing the next pass meanwhile (the pipeline; 0 without it), bounded
  // by the host's time from that launch to the end of the build (the host's wait for
  // that trace before the upload is in none of these).
  double trace_s = 0, readback_s = 0, order_s = 0, build_s = 0, upload_s = 0;
  double overlap_s = 0;
  // Paths a user max_depth ended, their power in units of an emitted
  // photon's, and paths that reached the safety bound (kernels/shared/path_depth.h).
  long long cut = 0, safety = 0;
  double cut_power = 0.0;
};

class PhotonMap {
 public:
  // Builds photon_trace.cl with `program_options` (the scene's feature mask).
  PhotonMap(ClContext& cl, const DeviceScene& dev, const std::string& program_options, const PhotonMapOptions& opt,
            BuildReport* report);

  ~PhotonMap();

  // Traces one pass with `params` (the render's, for this pass), and leaves
  // its tree in buffer(). `deposited`, when set, sees the photons as the
  // kernel stored them, before they are reordered, with their triangles
  // (sensor scenes; else empty), and may remove some (the illuminance maps
  // take those only the sensors need). With `next` (the parameters of the
  // pass expected after this one, `next_pass`), that pass's photons are
  // launched once this pass's are read back, and the trace() of next_pass
  // takes them; a trace() of another pass discards them (waiting for them).
  using Deposited = std::function<void(std::vector<Photon>&, const std::vector<int>&)>;
  PhotonPassCounts trace(RenderParams params, long long pass, const Deposited& deposited,
                         const RenderParams* next = nullptr, long long next_pass = -1);

  // What the camera kernel needs to find the tree: the photon count, the
  // scale of a photon's power, the per-component tree starts.
  void fill_params(RenderParams& p) const;

  // The tree of the last pass traced (the camera kernel's photon argument).
  const cl::Buffer& buffer() const { return opt_.pipeline ? tree_buf_ : buf_; }
  const std::vector<Photon>& photons() const { return photons_; }
  long long capacity() const { return capacity_; }
  bool pipelined() const { return opt_.pipeline; }
  // Host memory the tree build keeps between passes (kdtree_build.h).
  long long build_scratch_bytes() const { return builder_.scratch_bytes() + (long long)(tree_.capacity() * sizeof(Photon)); }

 private:
  void allocate(long long capacity);
  void check_memory(long long capacity) const;
  // Enqueues every launch of pass `pass` and returns at once.
  void launch(RenderParams p, long long pass);
  // Waits for the launches in flight: their counters into `c`, their device
  // time added to c.trace_s; returns the photons deposited.
  cl_uint wait_launches(PhotonPassCounts& c);
  // The records read back into canonical order and their tree (photons_),
  // the seconds into c.order_s and c.build_s, timed from t.
  void order_and_build(long long n, const Deposited& deposited, PhotonPassCounts& c,
                       std::chrono::steady_clock::time_point& t);
  // The tree buffer holds at least `n` photons.
  void reserve_tree(long long n);

  ClContext& cl_;
  const DeviceScene& dev_;
  PhotonMapOptions opt_;
  cl::Program prog_;
  cl::Kernel kernel_;
  cl::Buffer buf_, counters_, params_;  // the trace's records, its counters and parameters
  cl::Buffer tree_buf_;                // the last pass's tree (read by the camera pass)
  long long tree_capacity_ = 0;
  cl::Buffer prims_buf_;            // sensor scenes only
  std::vector<int> prims_;          // read back for `deposited`
  long long capacity_ = 0;
  size_t local_size_ = 64;
  std::vector<Photon> photons_;     // the last pass's, in tree order
  std::vector<Photon> tree_;        // the build's output, swapped with photons_ (storage kept)
  KdTreeBuilder builder_;
  CanonicalOrder order_;            // of the records read back (photon_order.h)
  long long emitted_ = 0;           // by the last pass
  int tag_start_[4] = {0, 0, 0, 0};  // per-component trees in photons_ (RenderParams.tag_start)
  // The launches in flight: their pass (-1: none), parameters, kernel events
  // and the counters each launch reads back (non-blocking, so they stay put).
  struct InFlight {
    long long pass = -1;
    RenderParams params{};
    std::vector<cl::Event> kernels;
    std::vector<std::array<cl_uint, PHOTON_STAT_COUNT>> counters;
    std::chrono::steady_clock::time_point launched;
  } flight_;
};

}  // namespace quasar
