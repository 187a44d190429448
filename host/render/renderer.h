// The render loop: passes of (photon tracing, kd-tree, camera tracing) or of
// path tracing, accumulated in the film, within a sample or time budget.
#pragma once
#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "cl/runtime.h"
#include "device/bvh_choice.h"
#include "device/device_scene.h"
#include "render/film.h"
#include "render/render_options.h"
#include "scene/scene.h"
#include "photon/illuminance.h"
#include "photon/photon_map.h"
#include "render/wavefront.h"

namespace quasar {

struct PassStats {
  long long pass = 0;
  double seconds = 0.0;         // this pass
  double photon_seconds = 0.0;  // photon tracing + tree build
  // Of which (photon/photon_map.h, PhotonPassCounts): the kernel, and the
  // round trip through the host: read-back, canonical order, build, upload.
  double photon_trace_s = 0, photon_readback_s = 0, photon_order_s = 0, photon_build_s = 0, photon_upload_s = 0;
  // Of order and build, the seconds the device traced the next pass's photons
  // meanwhile (PhotonPassCounts::overlap_s).
  double photon_overlap_s = 0;
  long long photons_emitted = 0, photons_stored = 0;
  // Photon paths a user max_depth ended, their power in units of an emitted
  // photon's (kernels/shared/types.h, PHOTON_STAT_*), and paths that reached
  // the safety bound (kernels/shared/path_depth.h).
  long long photons_cut = 0, photons_safety = 0;
  double photon_cut_power = 0.0;
  double radius = 0.0;
  long long rays = 0;           // rays traced by the camera pass (path tracer only; 0 otherwise)
};

class Renderer {
 public:
  Renderer(const Scene& scene, ClContext& cl, const RenderOptions& opt);
  ~Renderer();

  // One pass, numbered `index` (its random numbers and gather radius depend
  // on it; film().next_pass and above are unused); adds its samples to the
  // film. Without an index: the film's next_pass. `next_index` >= 0: the
  // pass expected next, whose photons may be traced during this one (the
  // photon pipeline; a different pass next only costs that trace).
  PassStats run_pass(long long index, long long next_index = -1);
  PassStats run_pass() { return run_pass(film_.next_pass); }

  Film& film() { return film_; }
  const Film& film() const { return film_; }
  const DeviceScene& device_scene() const { return *dev_; }
  const BvhChoice& bvh_choice() const { return bvh_; }
  const std::vector<BuildReport>& builds() const { return builds_; }
  // The illuminance maps of the scene's sensor meshes (null without sensors or photons).
  const IlluminanceMaps* illuminance() const { return illum_.get(); }
  IlluminanceMaps* illuminance() { return illum_.get(); }
  int spp_per_pass() const { return opt_.spp_per_pass; }
  // Later passes take n samples a pixel (the film's moments are weighted by
  // each pass's samples, so passes of unequal size estimate its noise alike).
  void set_spp_per_pass(int n) { opt_.spp_per_pass = n; }
  // The path tracer's kernels in use ("megakernel" or "wavefront", "" for the
  // photon methods) and why, where the request could not be followed.
  const std::string& pt_kernel_used() const { return pt_kernel_used_; }
  const std::string& pt_kernel_note() const { return pt_kernel_note_; }
  // Whether photon passes overlap (the photon pipeline) and why; "" for the path tracer.
  const std::string& photon_pipeline_reason() const { return photon_pipeline_reason_; }
  // First hits through pixel centres: 7 floats per pixel (material index or
  // -1, position, geometric normal), from kernels/aov.cl.
  std::vector<float> first_hits();

  // The photons of the last pass, as the camera kernel sees them (kd-tree
  // order); empty for the path tracer.
  const std::vector<Photon>& photons() const;
  // The photon map (null for the path tracer).
  const PhotonMap* photon_map() const { return photon_map_.get(); }

  // The gather radius of pass `pass` (0-based), with progressive shrinking.
  double radius_for_pass(long long pass) const;

 private:
  void camera_pass(long long pass, PassStats& st);
  void photon_pass(long long pass, long long next_pass, PassStats& st);
  RenderParams make_params(long long pass) const;

  const Scene& scene_;
  CameraDesc camera_;  // the scene's camera with the resolution override applied
  ClContext& cl_;
  RenderOptions opt_;
  BvhChoice bvh_;  // the tree dev_ holds and the programs traverse
  std::unique_ptr<DeviceScene> dev_;
  uint32_t aov_features_ = 0;  // the scene's features and --features-always (first_hits)
  Film film_;
  cl::Program camera_prog_;
  cl::Kernel camera_kernel_;
  cl::Buffer params_buf_, out_buf_, bad_buf_, rays_buf_;
  std::unique_ptr<PhotonMap> photon_map_;   // photon methods only
  std::unique_ptr<IlluminanceMaps> illum_;  // sensor meshes, photon methods only
  std::unique_ptr<WavefrontTracer> wavefront_;  // the path tracer in stages (--pt-kernel wavefront)
  std::string pt_kernel_used_, pt_kernel_note_, photon_pipeline_reason_;
  int tile_pixels_ = 0;
  size_t local_size_ = 64;
  std::vector<BuildReport> builds_;
  double base_radius_ = 0.0;
  int camera_medium_ = -1;  // Scene::media index the camera is in (parity test), -1 none
};

// --photon-pipeline on|off|auto for device `dev`: whether photon passes
// overlap, and why in `reason`. Throws on another request.
bool resolve_photon_pipeline(const std::string& request, const DeviceInfo& dev, std::string* reason);

// Set by SIGINT/SIGTERM: the loop finishes the pass in flight and stops.
extern std::atomic<int> g_interrupt_signal;
void install_interrupt_handlers();

}  // namespace quasar
