// Everything a user chooses for one render, as parsed by `quasar render`.
#pragma once
#include <cstdint>
#include <map>
#include <string>

namespace quasar {

enum class Method { PathTrace, Standard, QuasiSpecular };
enum class Variant { Main, Alt };
// The path tracer's kernels (--pt-kernel): one megakernel (kernels/path_trace.cl)
// or the wavefront stages (kernels/path_wavefront.cl); Auto: the environment's
// QUASAR_PT_KERNEL (mega or wavefront; the test suite runs the path tracer's
// tests through both), else kDefaultPtKernel.
enum class PtKernel { Auto, Mega, Wavefront };

const char* method_name(Method m);

// The one place that says which methods trace photons (a photon pass before
// each camera pass, photon buffers, layers per component, the bias indicator).
inline bool uses_photons(Method m) { return m == Method::Standard || m == Method::QuasiSpecular; }

// Consistent photon estimates by default: the radius shrinks from
// scene radius / kProgressiveRadiusDivisor with alpha kDefaultAlpha, so that
// "render longer" always means "closer to the truth" (docs/choosing-settings.md:
// measured against fixed radii by scripts/tradeoff.sh). A fixed radius
// (--alpha 1 without --radius) is scene radius / kFixedRadiusDivisor.
constexpr double kDefaultAlpha = 0.7;
constexpr double kProgressiveRadiusDivisor = 50.0;
constexpr double kFixedRadiusDivisor = 100.0;

// The photon buffer's default capacity per emitted photon (--max-stored
// unset): room for a few deposits per path; an overflow grows the buffer and
// traces the pass again (photon/photon_map.h), so this only sizes the first try.
constexpr long long kPhotonsStoredPerEmitted = 4;

// The path tracer's kernels where neither --pt-kernel nor QUASAR_PT_KERNEL
// chooses (docs/performance.md, "Wavefront path tracer": measured on PoCL).
constexpr PtKernel kDefaultPtKernel = PtKernel::Mega;
PtKernel resolve_pt_kernel(PtKernel k);  // Auto -> QUASAR_PT_KERNEL or kDefaultPtKernel (renderer.cpp)

// Features compiled into every program besides the scene's own
// (--features-always, else QUASAR_FEATURES_ALWAYS, else none; names as
// feature_names prints them, e.g. "checker|point|spot"): scenes that differ
// only in them then share one binary, which saves cold builds over a batch of
// scenes (the test suite sets the cheap bits, docs/performance.md). The image
// is the same bit for bit (Features.AlwaysCompiledFeaturesKeepTheImage);
// "sensors" is refused (it changes the photon records). Throws
// std::runtime_error naming the flag or variable on a bad list (renderer.cpp).
uint32_t resolve_features_always(const std::string& list);

struct RenderOptions {
  std::string scene;
  Method method = Method::PathTrace;
  Variant variant = Variant::Main;
  PtKernel pt_kernel = PtKernel::Auto;
  int bdd = 0;                  // backward diffuse depth N (method.md eq. 5)
  int spp = 0;                  // total samples per pixel (0 = from --time or the scene's default)
  double time_s = 0.0;          // wall-clock budget (0 = use spp)
  int spp_per_pass = 1;         // camera samples per pixel per pass (0: the default of resolve_options)
  // Set by resolve_options where --time chose the path tracer's default pass:
  // the largest the pass may grow to once the first pass's length is known
  // (render_job.h, grown_spp_per_pass); 0: the pass stays spp_per_pass.
  int spp_per_pass_max = 0;
  long long photons = 200000;   // photons emitted per pass
  long long max_stored = 0;     // photon buffer capacity (0 = kPhotonsStoredPerEmitted x photons)
  uint32_t seed = 1;
  std::string device;           // index or name substring, "" = default
  std::string out = "out/render.exr";
  int knn = 0;                  // k nearest (0 = fixed radius)
  double radius = 0.0;          // gather radius in scene units (0 = default, Renderer::Renderer)
  int gather_kernel = 0;        // KD_KERNEL_* of kernels/shared/kdtree.h
  // Progressive radius shrinking (Knaus-Zwicker); 1 = off; -1 = unset: off
  // when the user fixes the radius, else kDefaultAlpha (Renderer::Renderer).
  double alpha = -1.0;
  // User cap on scattering events per path (kernels/shared/path_depth.h):
  // -1 = unset (the scene's "render" block, else none), 0 = none, N = cap.
  int max_depth = -1;
  double cut_probe = 0.25;      // share of capped camera paths continued for the truncation meter
  double target_error = 0.0;    // stop once the estimated relMSE (noise) is at most this (0 = off)
  int width = 0, height = 0;    // override the scene camera's resolution (0 = keep)
  bool photon_direct = false;   // direct light from photons instead of next-event estimation
  // Photon passes overlap (photon/photon_map.h): the next pass's photons are
  // traced while the host builds this pass's tree (--photon-pipeline):
  // "on", "off", or "auto" (Renderer::Renderer: on where the device is not
  // the host's CPU).
  std::string photon_pipeline = "auto";
  bool fast_math = false;       // -cl-fast-relaxed-math
  std::string features_always;  // resolve_features_always: "" = QUASAR_FEATURES_ALWAYS, "none" = none
  // The BVH the kernels traverse: "4", "8" or "auto" (device/bvh_choice.h);
  // "" = the scene's render.bvh, else auto.
  std::string bvh;
  bool stats = false;
  bool quiet = false;
  bool png = true;
  std::string log;              // "json": one JSON record per pass on stdout
  std::string checkpoint;       // write the accumulation state here
  double checkpoint_every = 30.0;
  std::string resume;           // continue from this checkpoint
  std::string layers;           // multilayer EXR path ("" = <out>.layers.exr for photon methods)
  bool confine_paths = false;   // mesh and texture files only inside the scene's folder (SceneLimits)
  std::string camera;           // imported scenes (glTF): the camera by name, "" = the first (SceneLimits)
  std::map<std::string, std::string> defines;  // Mitsuba scenes: $NAME values, -D NAME=VALUE (SceneLimits)
};

// The photon buffer capacity the options ask for.
inline long long photon_buffer_capacity(const RenderOptions& o) {
  return o.max_stored > 0 ? o.max_stored : kPhotonsStoredPerEmitted * o.photons;
}

}  // namespace quasar
