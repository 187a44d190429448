#include "render/render_job.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <functional>
#include <memory>

#include "cl/runtime.h"
#include "dist/comm.h"
#include "render/film_reduce.h"
#include "render/checkpoint.h"
#include "render/error_budget.h"
#include "render/job_files.h"
#include "render/job_output.h"
#include "render/job_progress.h"
#include "render/renderer.h"
#include "render/stop_policy.h"
#include "scene/scene.h"

namespace quasar {

// The camera samples of a pass where neither --spp-per-pass nor the scene's
// "render" block gives them. The path tracer's samples of a pass are
// quasi-Monte Carlo (kernels/shared/rng.h), and a larger net of a pass gives
// less noise per sample (docs/performance.md, "Samples a pass": on both
// Cornell boxes at 256 x 256, 20 s, relMSE x spp falls 8-10 % each time the
// pass doubles from 16 to 128): with --spp up to kMaxPassSpp, at most an
// eighth of --spp (the error budget's noise estimate needs passes: the scene
// default of 16 spp renders 8 passes of 2) and a divisor of it, so that the
// render takes exactly the samples asked for; with --time or
// --target-error, where the number of passes is not known, up to
// kMaxOpenPassSpp (passes of 16 leave a short budget its passes; with --time
// the pass grows after the first, grown_spp_per_pass). Fewer where a
// pass would exceed kPassSamples samples (a pass of a large image stays
// seconds long here, for progress, --time and an interrupt). The photon
// methods take one.
int default_spp_per_pass(const RenderOptions& o, long long pixels) {
  if (o.method != Method::PathTrace) return 1;
  constexpr long long kPassSamples = 1LL << 22;
  constexpr int kMaxPassSpp = 64, kMaxOpenPassSpp = 16;
  const int cap = o.spp > 0 ? kMaxPassSpp : kMaxOpenPassSpp;
  int n = (int)std::clamp<long long>(kPassSamples / std::max(pixels, 1LL), 1, cap);
  if (o.spp > 0) {
    n = std::max(1, std::min(n, o.spp / 8));
    while (o.spp % n != 0) --n;
  }
  return n;
}

int grown_spp_per_pass(int spp, double pass_s, double left_s, int max_spp) {
  if (spp <= 0 || !(pass_s > 0.0)) return spp;
  int n = spp;
  while (2 * n <= max_spp && left_s >= 8.0 * pass_s * (2.0 * n / spp)) n *= 2;
  return n;
}

// The options with the scene's "render" block applied where the command
// line left a value unset (the loader refuses unknown keys).
static RenderOptions resolve_options(const RenderOptions& opt, const Scene& scene) {
  RenderOptions o = opt;
  if (o.max_depth < 0) o.max_depth = scene.render_defaults.value("max_depth", 0);
  if (o.spp <= 0 && o.time_s <= 0 && o.target_error <= 0) o.spp = scene.render_defaults.value("spp", 16);
  if (o.bvh.empty()) o.bvh = scene.render_defaults.value("bvh", std::string("auto"));
  if (o.spp_per_pass <= 0) {
    const int w = o.width > 0 ? o.width : scene.camera.width, h = o.height > 0 ? o.height : scene.camera.height;
    o.spp_per_pass = scene.render_defaults.value("spp_per_pass", default_spp_per_pass(o, (long long)w * h));
    // --time alone (not --target-error): the pass may grow after the first
    // to what --spp would allow (grown_spp_per_pass); under mpirun each rank
    // by its own first pass (the film's moments are weighted by each pass's
    // samples, so ranks with passes of other sizes reduce alike).
    if (!scene.render_defaults.contains("spp_per_pass") && o.method == Method::PathTrace && o.time_s > 0 &&
        o.target_error <= 0) {
      RenderOptions with_spp = o;
      with_spp.spp = 1 << 30;
      o.spp_per_pass_max = default_spp_per_pass(with_spp, (long long)w * h);
    }
  }
  return o;
}

namespace {

// QUASAR_TEST_FAIL_PASS=k makes pass k (0-based) fail as a device error
// would: the tests use it to check that an error mid-render writes the image
// so far and the checkpoint, then fails (docs/production.md).
long long test_fail_pass() {
  const char* s = std::getenv("QUASAR_TEST_FAIL_PASS");
  return (s && *s) ? std::atoll(s) : -1;
}

std::string join_lines(const std::vector<std::string>& v) {
  std::string s;
  for (auto& x : v) s += "\n  " + x;
  return s;
}

}  // namespace

bool adopt_checkpoint_pass_size(const RenderOptions& given, const Scene& scene, const Checkpoint& ck,
                                RenderOptions& o) {
  if (given.spp_per_pass > 0 || scene.render_defaults.contains("spp_per_pass")) return false;
  const int n = ck.header.value("spp_per_pass", 0);
  if (n <= 0 || n == o.spp_per_pass) return false;
  // With --spp the passes left must make up the samples exactly (else the
  // mismatch names the --spp-per-pass that continues the checkpoint anyway).
  if (o.spp > 0 && (o.spp <= ck.film.samples || (o.spp - ck.film.samples) % n != 0)) return false;
  o.spp_per_pass = n;
  if (o.spp_per_pass_max > 0) o.spp_per_pass_max = std::max(o.spp_per_pass_max, n);
  return true;
}

namespace {

// Everything a rank builds before its first pass. The scene outlives the
// renderer that refers to it.
struct Setup {
  std::unique_ptr<Scene> scene;
  RenderOptions opt;  // with the scene's "render" block applied (resolve_options)
  int width = 0, height = 0;
  nlohmann::json header;  // checkpoint header (rank 0, with --checkpoint or --resume)
  Checkpoint resumed;     // rank 0, with --resume
  DeviceInfo dev;
  std::unique_ptr<ClContext> cl;
  std::unique_ptr<Renderer> r;
};

void set_up(const RenderOptions& opt_in, Setup& s) {
  if (Comm::root()) check_output_files(opt_in);  // rank 0 writes every file
  SceneLimits limits;
  limits.confine_paths = opt_in.confine_paths;
  limits.camera = opt_in.camera;
  limits.defines = opt_in.defines;
  s.scene = std::make_unique<Scene>(load_scene(opt_in.scene, limits));
  s.opt = resolve_options(opt_in, *s.scene);
  const RenderOptions& opt = s.opt;
  // The film's resolution: the scene camera's unless --width/--height override it (as in Renderer).
  s.width = opt.width > 0 ? opt.width : s.scene->camera.width;
  s.height = opt.height > 0 ? opt.height : s.scene->camera.height;
  check_film_fits(opt, s.width, s.height);
  // Checkpoint header (also for a rescue checkpoint) and resume check before
  // the (slow) kernel builds; only rank 0 reads and writes checkpoints.
  if (Comm::root()) s.header = checkpoint_header(opt, s.width, s.height);
  if (Comm::root() && !opt.resume.empty()) {
    s.resumed = read_checkpoint(opt.resume);
    const int default_pass = s.opt.spp_per_pass;
    if (adopt_checkpoint_pass_size(opt_in, *s.scene, s.resumed, s.opt)) {
      s.header = checkpoint_header(s.opt, s.width, s.height);
      if (!opt_in.quiet)
        std::fprintf(stderr, "note: resuming with the checkpoint's %d samples a pass (this render's default: %d)\n",
                     s.opt.spp_per_pass, default_pass);
    }
    std::vector<std::string> diff = checkpoint_mismatches(s.resumed.header, s.header);
    if (!diff.empty())
      throw CheckpointError(opt.resume + ": the checkpoint is of a different render; differences:" + join_lines(diff));
    if (s.resumed.film.width != s.width || s.resumed.film.height != s.height)
      throw CheckpointError(opt.resume + ": film is " + std::to_string(s.resumed.film.width) + " x " +
                            std::to_string(s.resumed.film.height) + ", the scene renders " + std::to_string(s.width) +
                            " x " + std::to_string(s.height));
    if (s.resumed.header.value("scene", std::string()) != opt.scene)
      std::fprintf(stderr, "note: checkpoint was made from %s (same contents as %s)\n",
                   s.resumed.header.value("scene", std::string()).c_str(), opt.scene.c_str());
  }
  s.dev = select_device(opt.device, Comm::local_rank());
  s.cl = std::make_unique<ClContext>(s.dev);
  s.r = std::make_unique<Renderer>(*s.scene, *s.cl, opt);
}

std::string describe_rank(int rank) {
  return "rank " + std::to_string(rank) + " of " + std::to_string(Comm::size());
}

// set_up on every rank. One rank's failure (a device it cannot open, a
// scene it cannot read) stops every rank before the first pass: rank 0
// names each failing rank, its node and its error.
void set_up_everywhere(const RenderOptions& opt, Setup& s) {
  if (!Comm::distributed()) {
    set_up(opt, s);
    return;
  }
  std::string mine;
  std::exception_ptr error;
  try {
    set_up(opt, s);
  } catch (const std::exception& e) {
    mine = describe_rank(Comm::rank()) + " (" + Comm::node_name() + "): " + e.what();
    error = std::current_exception();
  }
  std::vector<std::string> all = Comm::all_gather(mine);
  std::string lines;
  for (auto& m : all)
    if (!m.empty()) lines += "\n  " + m;
  if (lines.empty()) return;
  if (!Comm::root()) throw RankStopped("stopped: " + lines);
  throw std::runtime_error("the distributed render stopped before its first pass:" + lines);
}

}  // namespace

JobResult run_render_job(const RenderOptions& opt) {
  auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  const bool dist = Comm::distributed(), root = Comm::root();
  const int ranks = Comm::size(), rank = Comm::rank();
  check_stop_options(opt);
  Setup setup;
  set_up_everywhere(opt, setup);
  Renderer& r = *setup.r;
  install_interrupt_handlers();
  if (root && !opt.resume.empty()) r.film() = std::move(setup.resumed.film);

  // Rank 0 may have taken the checkpoint's pass size (adopt_checkpoint_pass_size):
  // every rank renders passes of that size.
  long long pass_size = setup.opt.spp_per_pass;
  Comm::broadcast(&pass_size, 1);
  if (pass_size != setup.opt.spp_per_pass) {
    setup.opt.spp_per_pass = (int)pass_size;
    r.set_spp_per_pass((int)pass_size);
  }
  RenderOptions o = setup.opt;
  o.quiet = opt.quiet || !root;  // rank 0 alone reports
  // The pass numbers: resumed renders start after the checkpoint's, and
  // rank k takes base + k, base + k + K, ... (docs/distributed.md).
  long long resume_info[2] = {r.film().samples, r.film().next_pass};
  Comm::broadcast(resume_info, 2);
  const long long start_samples = resume_info[0], base_pass = resume_info[1];
  StopPolicy stop(o, start_samples);
  JobProgress progress(o, setup.width, setup.height, r.film().samples);
  progress.header(*setup.scene, r, *setup.cl, setup.dev, base_pass, start_samples);
  JobCheckpoints checkpoints(o, setup.header);

  // The whole job's film: rank 0's own in a single process, the reduction
  // of every rank's in a distributed one.
  ReduceStats reduce_stats;
  IlluminanceMaps* illum = r.illuminance();
  auto reduce_all = [&]() {
    std::vector<double> im, im_sum;
    if (illum) im = illum->sums();
    Film f = reduce_film(r.film(), &reduce_stats, illum ? &im : nullptr, &im_sum);
    if (root && illum) illum->set_sums(im_sum);  // rank 0's maps now hold every rank's photons
    return f;
  };
  const std::function<void()> attend_reduce = [&] { reduce_all(); };

  JobResult res;
  res.device_name = setup.dev.name;
  const long long fail_pass = test_fail_pass();
  if (dist) Comm::barrier();  // the time budget starts on every rank together
  const double render_t0 = elapsed();
  std::exception_ptr failure;
  // Relies on Renderer::run_pass leaving the film untouched when it throws,
  // so that the image written below is the sum of whole passes.
  try {
    for (long long k = 0;; ++k) {
      double t = elapsed() - render_t0;
      if (stop.stop_before(k, t, attend_reduce)) break;
      if (dist && root && checkpoints.due(t)) {
        Comm::send_control(Control::Reduce);
        Film g = reduce_all();
        progress.set_last_reduction(g.samples, reduce_stats.reductions);
        checkpoints.save(g, t);
      }
      if (r.film().passes == fail_pass)
        throw ClError("pass " + std::to_string(fail_pass) + ": simulated device failure (QUASAR_TEST_FAIL_PASS)");
      const long long next = stop.expects_pass_after(k, t) ? base_pass + rank + (k + 1) * ranks : -1;
      PassStats st = r.run_pass(base_pass + rank + k * ranks, next);
      t = elapsed() - render_t0;
      double noise = -1.0;
      if (progress.wants_noise(t) || stop.wants_noise()) {
        ErrorBudget eb = error_budget(r.film(), false);
        if (eb.noise_known) noise = eb.noise_rel_mse;
      }
      stop.after_pass(st.seconds, r.film().passes, noise);
      if (k == 0 && o.spp_per_pass_max > r.spp_per_pass())
        r.set_spp_per_pass(grown_spp_per_pass(r.spp_per_pass(), st.seconds, o.time_s - t, o.spp_per_pass_max));
      progress.pass(r.film(), st, t, stop.eta(k, t), noise);
      if (!dist && checkpoints.due(t)) checkpoints.save(r.film(), t);
    }
  } catch (...) {
    failure = std::current_exception();
  }
  if (failure && dist) {
    // The other ranks wait in collectives this rank will not join: the job
    // ends here; the last checkpoint is what survives (docs/distributed.md).
    try {
      std::rethrow_exception(failure);
    } catch (const std::exception& e) {
      Comm::abort(std::string(e.what()) + " (the job stops; resume from the last checkpoint)", 1);
    }
  }
  stop.finish(attend_reduce);
  progress.end();
  res.seconds = elapsed() - render_t0;
  res.interrupted = g_interrupt_signal.load() != 0;
  res.film = dist ? reduce_all() : r.film();
  if (!root) return res;
  progress.run_summary(res.film, reduce_stats);
  checkpoints.wait();
  std::exception_ptr checkpoint_failure =
      write_job_files(o, setup.header, res.film, res.seconds, r.illuminance(), failure != nullptr, res.interrupted);
  progress.error_summary(res.film, stop.reached_target());
  if (failure) std::rethrow_exception(failure);
  if (checkpoint_failure) std::rethrow_exception(checkpoint_failure);
  return res;
}

}  // namespace quasar
