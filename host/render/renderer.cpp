#include "render/renderer.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

#include "scene/features.h"
#include "scene/media.h"

namespace quasar {

std::atomic<int> g_interrupt_signal{0};

// The first signal asks the loop to stop after the pass in flight; a second
// one takes the default action (the user insists).
static void on_signal(int sig) {
  g_interrupt_signal.store(sig);
  std::signal(sig, SIG_DFL);
}

void install_interrupt_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

const char* method_name(Method m) {
  switch (m) {
    case Method::PathTrace: return "pt";
    case Method::Standard: return "standard";
    case Method::QuasiSpecular: return "qs";
  }
  return "?";
}

PtKernel resolve_pt_kernel(PtKernel k) {
  if (k != PtKernel::Auto) return k;
  const char* env = std::getenv("QUASAR_PT_KERNEL");
  if (env && *env) {
    if (!std::strcmp(env, "mega")) return PtKernel::Mega;
    if (!std::strcmp(env, "wavefront")) return PtKernel::Wavefront;
    throw std::runtime_error(std::string("QUASAR_PT_KERNEL=") + env + ": expected mega or wavefront");
  }
  return kDefaultPtKernel;
}

bool resolve_photon_pipeline(const std::string& request, const DeviceInfo& dev, std::string* reason) {
  if (request == "on" || request == "off") {
    *reason = "--photon-pipeline " + request;
    return request == "on";
  }
  if (request != "auto") throw std::runtime_error("--photon-pipeline " + request + ": expected on, off or auto");
  // The test suite's second run of some photon tests (CMakeLists.txt, "pipeline:").
  const char* env = std::getenv("QUASAR_PHOTON_PIPELINE");
  if (env && *env) {
    if (std::strcmp(env, "on") && std::strcmp(env, "off"))
      throw std::runtime_error(std::string("QUASAR_PHOTON_PIPELINE=") + env + ": expected on or off");
    *reason = std::string("QUASAR_PHOTON_PIPELINE=") + env;
    return !std::strcmp(env, "on");
  }
  // On a CPU device the host's build and the device's tracing share the same
  // cores: 10^7 photons a pass, six passes, the whole render took 6-26 %
  // longer with the pipeline on (docs/performance.md, "Session 14").
  if (dev.type & CL_DEVICE_TYPE_CPU) {
    *reason = "auto: a CPU device, whose cores the build and the tracing share";
    return false;
  }
  *reason = "auto: not a CPU device";
  return true;
}

uint32_t resolve_features_always(const std::string& list) {
  std::string from = "--features-always";
  std::string v = list;
  if (v.empty()) {
    const char* env = std::getenv("QUASAR_FEATURES_ALWAYS");
    if (!env || !*env) return 0;
    v = env;
    from = "QUASAR_FEATURES_ALWAYS";
  }
  uint32_t mask = 0;
  try {
    mask = parse_feature_names(v);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(from + "=" + v + ": " + e.what());
  }
  if (mask & FEAT_SENSORS)
    throw std::runtime_error(from + "=" + v + ": 'sensors' changes the photon records and their buffers; only scenes "
                             "with sensor meshes compile it");
  return mask;
}

Renderer::Renderer(const Scene& scene, ClContext& cl, const RenderOptions& opt)
    : scene_(scene),
      camera_(scene.camera),
      cl_(cl),
      opt_(opt),
      film_(opt.width > 0 ? opt.width : scene.camera.width, opt.height > 0 ? opt.height : scene.camera.height) {
  camera_.width = film_.width;
  camera_.height = film_.height;
  bvh_ = choose_bvh(opt_.bvh.empty() ? "auto" : opt_.bvh, cl.info());
  dev_ = std::make_unique<DeviceScene>(scene, cl, bvh_.width);
  // The scene's features, and those the user compiles into every program
  // (--features-always: scenes that differ only in them share binaries).
  uint32_t feats = dev_->features | resolve_features_always(opt_.features_always);
  aov_features_ = feats;
  // The standard method ignores the quasi-specular split: its code is not compiled.
  if (opt_.method != Method::QuasiSpecular) feats &= ~FEAT_QS;
  // The path tracer's kernels read fewer bits (FEAT_PATH_TRACER_BITS): a scene
  // whose glass becomes a mirror keeps its path-tracing program.
  if (!uses_photons(opt_.method)) feats &= FEAT_PATH_TRACER_BITS;
  std::string options = program_options(feats, opt_.fast_math, bvh_.width);
  BuildReport rep;
  if (uses_photons(opt_.method)) {
    camera_prog_ = cl_.build("camera_trace.cl", options, &rep);
    builds_.push_back(rep);
    camera_kernel_ = cl::Kernel(camera_prog_, "camera_trace");
    PhotonMapOptions po;
    po.photons = opt_.photons;
    po.capacity = photon_buffer_capacity(opt_);
    po.bdd = opt_.bdd;
    po.sensors = !scene.sensors.empty();
    po.pipeline = resolve_photon_pipeline(opt_.photon_pipeline, cl.info(), &photon_pipeline_reason_);
    photon_map_ = std::make_unique<PhotonMap>(cl_, *dev_, options, po, &rep);
    builds_.push_back(rep);
    if (!scene.sensors.empty()) illum_ = std::make_unique<IlluminanceMaps>(scene, *dev_);
  }
  int pixels = film_.width * film_.height;
  tile_pixels_ = std::min(pixels, 1 << 18);
  if (!uses_photons(opt_.method)) {
    PtKernel k = resolve_pt_kernel(opt_.pt_kernel);
    if (k == PtKernel::Wavefront && (feats & FEAT_MEDIA)) {
      k = PtKernel::Mega;
      pt_kernel_note_ = "the scene has media, which the wavefront stages do not trace";
    }
    if (k == PtKernel::Wavefront) {
      wavefront_ = std::make_unique<WavefrontTracer>(cl_, *dev_, options, tile_pixels_, &rep);
      builds_.push_back(rep);
    } else {
      camera_prog_ = cl_.build("path_trace.cl", options, &rep);
      builds_.push_back(rep);
      camera_kernel_ = cl::Kernel(camera_prog_, "path_trace");
    }
    pt_kernel_used_ = k == PtKernel::Wavefront ? "wavefront" : "megakernel";
  }
  if (!wavefront_) local_size_ = work_group_size(camera_kernel_, cl_);
  params_buf_ = cl_.buffer("render parameters", sizeof(RenderParams), nullptr, CL_MEM_READ_ONLY);
  out_buf_ = cl_.buffer("camera output tile", (size_t)tile_pixels_ * LAYER_COUNT * 3 * sizeof(float));
  bad_buf_ = cl_.buffer("bad-sample and safety-bound counts", (size_t)tile_pixels_ * 2 * sizeof(cl_int));
  if (!uses_photons(opt_.method)) rays_buf_ = cl_.buffer("ray counts", (size_t)tile_pixels_ * sizeof(cl_int));
  if (opt_.alpha < 0) opt_.alpha = opt_.radius > 0 ? 1.0 : kDefaultAlpha;
  base_radius_ = opt_.radius > 0 ? opt_.radius
                                 : dev_->radius / (opt_.alpha < 1.0 ? kProgressiveRadiusDivisor : kFixedRadiusDivisor);
  camera_medium_ = medium_at(scene_, camera_.pos);
}

Renderer::~Renderer() = default;

const std::vector<Photon>& Renderer::photons() const {
  static const std::vector<Photon> none;
  return photon_map_ ? photon_map_->photons() : none;
}

double Renderer::radius_for_pass(long long pass) const {
  // Progressive photon mapping with independent passes (Knaus & Zwicker 2011):
  // r_i^2 = r_1^2 * prod_{j=1}^{i-1} (j + alpha) / (j + 1), so that the
  // average over passes converges; alpha = 1 keeps the radius fixed.
  double r2 = base_radius_ * base_radius_;
  for (long long j = 1; j <= pass && opt_.alpha < 1.0; ++j) r2 *= ((double)j + opt_.alpha) / ((double)j + 1.0);
  return std::sqrt(r2);
}

RenderParams Renderer::make_params(long long pass) const {
  RenderParams p{};
  const CameraDesc& c = camera_;
  float fwd[3], right[3], up[3];
  double f[3], u[3] = {c.up[0], c.up[1], c.up[2]}, r[3], n = 0;
  for (int a = 0; a < 3; ++a) f[a] = c.look_at[a] - c.pos[a];
  n = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
  for (double& x : f) x /= n;
  r[0] = f[1] * u[2] - f[2] * u[1];
  r[1] = f[2] * u[0] - f[0] * u[2];
  r[2] = f[0] * u[1] - f[1] * u[0];
  n = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
  for (double& x : r) x /= n;
  double up2[3] = {r[1] * f[2] - r[2] * f[1], r[2] * f[0] - r[0] * f[2], r[0] * f[1] - r[1] * f[0]};
  double th = std::tan(c.fov_deg * M_PI / 360.0), aspect = (double)c.width / c.height;
  for (int a = 0; a < 3; ++a) {
    fwd[a] = (float)f[a];
    right[a] = (float)(r[a] * th * aspect);
    up[a] = (float)(up2[a] * th);
    p.cam_pos[a] = c.pos[a];
    p.cam_dir[a] = fwd[a];
    p.cam_right[a] = right[a];
    p.cam_up[a] = up[a];
    p.scene_center[a] = dev_->center[a];
  }
  p.width = c.width;
  p.height = c.height;
  p.seed = (int)opt_.seed;
  p.pass = (int)pass;
  p.method = opt_.method == Method::PathTrace ? METHOD_PT
             : opt_.method == Method::Standard ? METHOD_STANDARD : METHOD_QS;
  p.bdd = opt_.bdd;
  p.variant = opt_.variant == Variant::Alt ? VARIANT_ALT : VARIANT_MAIN;
  p.max_depth = std::max(0, opt_.max_depth);  // -1 (unset) is resolved by the render job; here none
  p.light_count = (int)scene_.lights.size();
  p.emit_tri_count = (int)scene_.emit_tris.size();
  p.knn = opt_.knn;
  p.radius = (float)radius_for_pass(pass);
  p.scene_radius = dev_->radius;
  p.ray_eps = std::min(1.0f, dev_->radius);
  p.flags = (opt_.photon_direct ? PARAM_PHOTON_DIRECT : 0) | (scene_.sensors.empty() ? 0 : PARAM_SENSORS);
  p.spp = opt_.spp_per_pass;
  p.cut_probe = (float)opt_.cut_probe;
  p.gather_kernel = opt_.gather_kernel;
  if (photon_map_) photon_map_->fill_params(p);
  p.camera_medium = camera_medium_;
  return p;
}

void Renderer::photon_pass(long long pass, long long next_pass, PassStats& st) {
  auto t0 = std::chrono::steady_clock::now();
  PhotonMap::Deposited deposited;
  if (illum_)
    deposited = [&](std::vector<Photon>& ph, const std::vector<int>& prims) {
      illum_->add_pass(ph, prims, opt_.photon_direct);
    };
  RenderParams next{};
  if (next_pass >= 0) next = make_params(next_pass);
  PhotonPassCounts c = photon_map_->trace(make_params(pass), pass, deposited, next_pass >= 0 ? &next : nullptr, next_pass);
  st.photons_emitted = c.emitted;
  st.photons_stored = c.stored;
  st.photons_cut = c.cut;
  st.photons_safety = c.safety;
  st.photon_cut_power = c.cut_power;
  st.photon_trace_s = c.trace_s;
  st.photon_readback_s = c.readback_s;
  st.photon_order_s = c.order_s;
  st.photon_build_s = c.build_s;
  st.photon_upload_s = c.upload_s;
  st.photon_overlap_s = c.overlap_s;
  st.photon_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void Renderer::camera_pass(long long pass, PassStats& st) {
  auto& q = cl_.queue();
  const int pixels = film_.width * film_.height;
  std::vector<float> out((size_t)tile_pixels_ * LAYER_COUNT * 3);
  std::vector<cl_int> bad((size_t)tile_pixels_ * 2);
  if (!wavefront_) {
    int karg = dev_->set_args(camera_kernel_, params_buf_);
    camera_kernel_.setArg(karg, out_buf_);
    camera_kernel_.setArg(karg + 1, bad_buf_);
    if (photon_map_) camera_kernel_.setArg(karg + 2, photon_map_->buffer());
    else camera_kernel_.setArg(karg + 2, rays_buf_);
  }
  std::vector<cl_int> rays(uses_photons(opt_.method) ? 0 : tile_pixels_);
  // The film takes the pass only once every tile has succeeded, so that a
  // device error mid-pass leaves it holding whole passes.
  Film pass_film(film_.width, film_.height);
  for (int first = 0; first < pixels; first += tile_pixels_) {
    RenderParams p = make_params(pass);
    p.tile_offset = first;
    p.tile_count = std::min(tile_pixels_, pixels - first);
    q.enqueueWriteBuffer(params_buf_, CL_TRUE, 0, sizeof p, &p);
    if (wavefront_)
      wavefront_->trace(params_buf_, p.tile_count, out_buf_, bad_buf_, rays_buf_);
    else
      q.enqueueNDRangeKernel(camera_kernel_, cl::NullRange, global_size(p.tile_count, local_size_),
                             cl::NDRange(local_size_));
    q.enqueueReadBuffer(out_buf_, CL_TRUE, 0, (size_t)p.tile_count * LAYER_COUNT * 3 * sizeof(float), out.data());
    q.enqueueReadBuffer(bad_buf_, CL_TRUE, 0, (size_t)p.tile_count * 2 * sizeof(cl_int), bad.data());
    pass_film.add(out.data(), first, p.tile_count, p.spp, bad.data());
    if (!rays.empty()) {
      q.enqueueReadBuffer(rays_buf_, CL_TRUE, 0, (size_t)p.tile_count * sizeof(cl_int), rays.data());
      for (int i = 0; i < p.tile_count; ++i) st.rays += rays[i];
    }
  }
  pass_film.set_pass_moments(opt_.spp_per_pass);
  film_.add_film(pass_film);
  film_.samples += opt_.spp_per_pass;
  film_.passes += 1;
  film_.next_pass = std::max(film_.next_pass, pass + 1);
}

std::vector<float> Renderer::first_hits() {
  cl::Program prog = cl_.build("aov.cl", program_options(aov_features_, false, dev_->bvh_width));
  cl::Kernel k(prog, "first_hit");
  const int pixels = film_.width * film_.height;
  std::vector<float> out((size_t)pixels * 7);
  cl::Buffer buf = cl_.buffer("first-hit output", out.size() * sizeof(float));
  RenderParams p = make_params(0);
  p.tile_offset = 0;
  p.tile_count = pixels;
  cl_.queue().enqueueWriteBuffer(params_buf_, CL_TRUE, 0, sizeof p, &p);
  int karg = dev_->set_args(k, params_buf_);
  k.setArg(karg, buf);
  cl_.queue().enqueueNDRangeKernel(k, cl::NullRange, global_size(pixels, local_size_), cl::NDRange(local_size_));
  cl_.queue().enqueueReadBuffer(buf, CL_TRUE, 0, out.size() * sizeof(float), out.data());
  return out;
}

PassStats Renderer::run_pass(long long index, long long next_index) {
  auto t0 = std::chrono::steady_clock::now();
  PassStats st;
  st.pass = index;
  st.radius = radius_for_pass(st.pass);
  try {
    if (uses_photons(opt_.method)) photon_pass(st.pass, next_index, st);
    camera_pass(st.pass, st);
  } catch (const cl::Error& e) {
    throw_cl("pass " + std::to_string(st.pass) + " on " + cl_.info().name, e);
  }
  st.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return st;
}

}  // namespace quasar
