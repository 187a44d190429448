#include "render/render_job.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>

#include "cl/runtime.h"
#include "dist/comm.h"
#include "dist/film_reduce.h"
#include "image/image_io.h"
#include "io/files.h"
#include "kernels/shared/path_depth.h"
#include "render/checkpoint.h"
#include "render/error_budget.h"
#include "render/job_files.h"
#include "render/render_log.h"
#include "render/renderer.h"
#include "scene/scene.h"

namespace quasar {

std::string png_path_for(const std::string& exr) {
  auto dot = exr.rfind('.');
  auto slash = exr.rfind('/');
  std::string stem = (dot != std::string::npos && (slash == std::string::npos || dot > slash)) ? exr.substr(0, dot) : exr;
  return stem + ".png";
}

std::string layers_path_for(const std::string& exr) {
  std::string png = png_path_for(exr);
  return png.substr(0, png.size() - 4) + ".layers.exr";
}

static bool uses_photon_maps(Method m) { return m == Method::Standard || m == Method::QuasiSpecular; }

// The image, its PNG, and the layers file, into `files`, renamed together
// by the caller (io/files.h). The layers: for the photon methods the
// components (emit, direct, E0, Eqc, Ed: they sum to the image) and the
// bias indicator (render/error_budget.h); for every method the variance of
// the image's mean, and with a user max_depth the light it cut.
static void write_outputs(const RenderOptions& opt, const Film& film, OutputSet& files) {
  static const char* names[LAYER_SUMMED] = {"", "emit", "direct", "E0", "Eqc", "Ed"};
  std::vector<float> beauty = film.layer(LAYER_BEAUTY);
  write_exr(opt.out, film.width, film.height, {{"", &beauty}}, &files);
  if (opt.png) write_png(png_path_for(opt.out), film.width, film.height, beauty, 1.0f, &files);
  const bool photons = uses_photon_maps(opt.method);
  std::vector<std::vector<float>> ls(LAYER_COUNT);
  std::vector<ImageLayer> layers;
  for (int l = 0; l < LAYER_SUMMED && photons; ++l) {
    ls[l] = film.layer(l);
    layers.push_back({names[l], &ls[l]});
  }
  std::vector<float> var = variance_layer(film);
  layers.push_back({"variance", &var});
  if (photons && opt.knn == 0) {
    ls[LAYER_BIAS] = film.layer(LAYER_BIAS);
    layers.push_back({"bias_half_radius", &ls[LAYER_BIAS]});
  }
  if (opt.max_depth > 0) {
    ls[LAYER_CUT] = film.layer(LAYER_CUT);
    layers.push_back({"cut", &ls[LAYER_CUT]});
  }
  write_exr(opt.layers.empty() ? layers_path_for(opt.out) : opt.layers, film.width, film.height, layers, &files);
}

// The options with the scene's "render" block applied where the command
// line left a value unset (the loader refuses unknown keys).
static RenderOptions resolve_options(const RenderOptions& opt, const Scene& scene) {
  RenderOptions o = opt;
  if (o.max_depth < 0) o.max_depth = scene.render_defaults.value("max_depth", 0);
  if (o.spp <= 0 && o.time_s <= 0 && o.target_error <= 0) o.spp = scene.render_defaults.value("spp", 16);
  return o;
}

// Photon paths over the whole render (Renderer's PassStats, summed).
struct PhotonCutTotals {
  double emitted = 0, cut = 0, cut_power = 0;
  long long safety = 0;
  void add(const PassStats& st) {
    emitted += (double)st.photons_emitted;
    cut += (double)st.photons_cut;
    cut_power += st.photon_cut_power;
    safety += st.photons_safety;
  }
};

// Passes before --target-error trusts the noise estimate (a variance from
// fewer passes is itself too noisy to stop on).
constexpr long long kTargetErrorMinPasses = 8;

// The summary of what the render can say about its own error
// (render/error_budget.h): noise, photon bias, and what a user max_depth cut.
static void print_error_budget(const RenderOptions& o, const Film& film, const PhotonCutTotals& pc) {
  const bool photons = uses_photon_maps(o.method);
  ErrorBudget b = error_budget(film, photons && o.knn == 0);
  std::fprintf(stderr, "error budget: %s", noise_text(b).c_str());
  if (b.noise_known) std::fprintf(stderr, " (rms relative error %.2g %%)", 100.0 * std::sqrt(b.noise_rel_mse));
  std::fprintf(stderr, " over %lld passes\n", b.passes);
  if (b.bias_known)
    std::fprintf(stderr, "error budget: photon gather bias ~ %+.2g %% of the image mean, bias relMSE ~ %.2e "
                 "(from gathers at r and r/2, noise subtracted; below 0: not measurable)\n",
                 100.0 * b.bias_relative, b.bias_rel_mse);
  else if (photons && o.knn > 0)
    std::fprintf(stderr, "error budget: no photon bias indicator with --knn (fixed radius only)\n");
  if (o.max_depth > 0) {
    std::fprintf(stderr, "error budget: max_depth %d cut an estimated %.3g %% of the light in %.3g %% of the pixels "
                 "(meter: %.0f %% of the cut camera paths continued; layer \"cut\")\n",
                 o.max_depth, 100.0 * b.cut_share, 100.0 * b.cut_pixel_share, 100.0 * o.cut_probe);
    if (photons && pc.emitted > 0)
      std::fprintf(stderr, "error budget: max_depth %d ended %.3g %% of the photon paths, carrying %.3g %% of the "
                   "emitted power\n", o.max_depth, 100.0 * pc.cut / pc.emitted, 100.0 * pc.cut_power / pc.emitted);
  }
  if (film.safety_paths > 0 || pc.safety > 0)
    std::fprintf(stderr, "warning: %lld camera paths and %lld photon paths reached the safety bound of %d scattering "
                 "events (a scene that never absorbs?); the light beyond it is missing\n",
                 film.safety_paths, pc.safety, PATH_SAFETY_EVENTS);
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
  if (dist && opt.target_error > 0)
    throw std::runtime_error("--target-error is not supported under mpirun yet (each rank sees only its own passes "
                             "between reductions); give --time or --spp");
  const int ranks = Comm::size(), rank = Comm::rank();
  Setup setup;
  set_up_everywhere(opt, setup);
  const int width = setup.width, height = setup.height;
  const Scene& scene = *setup.scene;
  Renderer& r = *setup.r;
  ClContext& cl = *setup.cl;
  const DeviceInfo& dev = setup.dev;
  install_interrupt_handlers();
  if (root && !opt.resume.empty()) r.film() = std::move(setup.resumed.film);

  RenderOptions o = setup.opt;
  o.quiet = opt.quiet || !root;  // rank 0 alone reports
  const long long target_spp = o.spp;  // 0: until the time budget or --target-error
  const bool tty = isatty(2) && !o.quiet;
  const bool json_log = o.log == "json" && root;
  const bool photons = o.method == Method::Standard || o.method == Method::QuasiSpecular;
  // The pass numbers: resumed renders start after the checkpoint's, and
  // rank k takes base + k, base + k + K, ... (docs/distributed.md).
  long long resume_info[2] = {r.film().samples, r.film().next_pass};
  Comm::broadcast(resume_info, 2);
  const long long start_samples = resume_info[0], base_pass = resume_info[1];
  const long long my_start_samples = r.film().samples;
  long long my_passes = -1;  // -1: until the time budget
  if (target_spp > 0) {
    const long long total = std::max<long long>(0, (target_spp - start_samples + o.spp_per_pass - 1) / o.spp_per_pass);
    my_passes = total > rank ? (total - rank + ranks - 1) / ranks : 0;
  }
  if (!o.quiet) {
    std::fprintf(stderr, "quasar: %s, %d x %d, %zu triangles, method %s", opt.scene.c_str(), width, height,
                 scene.triangle_count(), method_name(o.method));
    if (o.method != Method::PathTrace) std::fprintf(stderr, " bdd %d", o.bdd);
    if (o.max_depth > 0) std::fprintf(stderr, ", max_depth %d (a cap: the meter reports what it cuts)", o.max_depth);
    std::fprintf(stderr, ", device %s", dev.name.c_str());
    if (dist) std::fprintf(stderr, " (rank 0 of %d)", ranks);
    std::fprintf(stderr, "\n");
  }
  if (root)
    for (const std::string& w : scene.warnings) std::fprintf(stderr, "warning: %s: %s\n", opt.scene.c_str(), w.c_str());
  if (!opt.resume.empty() && !o.quiet)
    std::fprintf(stderr, "resuming %s at pass %lld (%lld spp)\n", opt.resume.c_str(), (long long)base_pass,
                 (long long)start_samples);
  if (o.stats && root) {  // rank 0 alone reports (docs/distributed.md)
    std::fprintf(stderr, "stats: features 0x%x (%s)\n", r.device_scene().features,
                 feature_names(r.device_scene().features).c_str());
    for (auto& b : r.builds())
      std::fprintf(stderr, "stats: program options \"%s\": %s in %.1f ms\n", b.options.c_str(),
                   b.from_cache ? "from cache" : "compiled", b.ms);
    for (auto& a : cl.allocations())
      std::fprintf(stderr, "stats: buffer %-40s %12zu bytes\n", a.what.c_str(), a.bytes);
    std::fprintf(stderr, "stats: device memory allocated %.2f MiB\n", cl.allocated_bytes() / 1048576.0);
  }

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

  JobResult res;
  res.device_name = dev.name;
  const long long fail_pass = test_fail_pass();
  if (dist) Comm::barrier();  // the time budget starts on every rank together
  double render_t0 = elapsed();
  double last_print = -1.0, last_pass = 0.0, last_checkpoint = 0.0, last_reduce = 0.0;
  long long global_spp = start_samples;  // at the last reduction
  bool finish = false;                   // rank 0 said so (ranks other than 0)
  bool reached_target = false;           // --target-error met (rank 0)
  bool warned_safety = false;
  PhotonCutTotals photon_cuts;
  std::exception_ptr failure;
  auto save_checkpoint = [&](const Film& f) {
    // A checkpoint that cannot be written (disk full) does not stop the
    // render; the previous one is intact and the next attempt may work.
    try {
      write_checkpoint(o.checkpoint, setup.header, f);
    } catch (const CheckpointError& e) {
      std::fprintf(stderr, "\nwarning: %s\n", e.what());
    }
  };
  // Relies on Renderer::run_pass leaving the film untouched when it throws,
  // so that the image written below is the sum of whole passes.
  try {
    for (long long k = 0;; ++k) {
      double t = elapsed() - render_t0;
      if (dist && !root) {
        for (Control c; (c = Comm::poll_control()) != Control::None;) {
          if (c == Control::Reduce) reduce_all();
          if (c == Control::Finish) finish = true;
        }
      }
      if (my_passes >= 0 && k >= my_passes) break;
      if (my_passes < 0 && root && o.time_s > 0 && (t >= o.time_s || (last_pass > 0 && t + 0.5 * last_pass >= o.time_s)))
        break;
      if (o.target_error > 0 && reached_target) break;
      if (my_passes < 0 && finish) break;
      if (g_interrupt_signal.load()) break;
      if (dist && root && t - last_reduce >= o.checkpoint_every) {
        Comm::send_control(Control::Reduce);
        Film g = reduce_all();
        global_spp = g.samples;
        if (!o.checkpoint.empty()) save_checkpoint(g);
        last_reduce = t;
      }
      if (r.film().passes == fail_pass)
        throw ClError("pass " + std::to_string(fail_pass) + ": simulated device failure (QUASAR_TEST_FAIL_PASS)");
      PassStats st = r.run_pass(base_pass + rank + k * ranks);
      photon_cuts.add(st);
      // Said at once, not only in the summary: every such path cost
      // PATH_SAFETY_EVENTS events, and the render may crawl.
      if (!warned_safety && (r.film().safety_paths > 0 || photon_cuts.safety > 0) && !o.quiet) {
        std::fprintf(stderr, "%swarning: paths reach the safety bound of %d scattering events (%lld camera, %lld "
                     "photon paths in pass %lld): the scene may never absorb; consider --max-depth\n",
                     tty ? "\n" : "", PATH_SAFETY_EVENTS, r.film().safety_paths, photon_cuts.safety,
                     r.film().passes);
        warned_safety = true;
      }
      last_pass = st.seconds;
      t = elapsed() - render_t0;
      const Film& f = r.film();
      const long long run_samples = f.samples - my_start_samples;
      PassRecord rec;
      rec.pass = f.passes;
      rec.spp = f.samples;
      rec.samples_per_s = run_samples * (double)width * height / std::max(t, 1e-9);
      rec.photons_per_s = st.photon_seconds > 0 ? st.photons_emitted / st.photon_seconds : 0.0;
      rec.rays_per_s = st.seconds > 0 ? st.rays / (st.seconds - st.photon_seconds) : 0.0;
      rec.elapsed_s = t;
      rec.eta_s = my_passes >= 0 ? t / (double)(k + 1) * (double)(my_passes - k - 1) : std::max(0.0, o.time_s - t);
      rec.radius = photons ? st.radius : 0.0;
      rec.photons_stored = st.photons_stored;
      const bool print_now = !o.quiet && (tty || t - last_print >= 2.0 || last_print < 0);
      if (print_now || json_log || o.target_error > 0) {
        ErrorBudget eb = error_budget(f, false);
        rec.noise_rel_mse = eb.noise_known ? eb.noise_rel_mse : -1.0;
        reached_target = eb.noise_known && f.passes >= kTargetErrorMinPasses && eb.noise_rel_mse <= o.target_error;
      }
      if (json_log) {
        std::printf("%s\n", pass_record_json(rec).c_str());
        std::fflush(stdout);
      }
      if (print_now) {
        std::string line = progress_line(rec);
        if (dist) {
          line += " | rank 0 of " + std::to_string(ranks);
          if (reduce_stats.reductions > 0) line += "; all ranks " + std::to_string(global_spp) + " spp at the last reduction";
        }
        std::fprintf(stderr, "%s%s%s", tty ? "\r" : "", line.c_str(), tty ? "   " : "\n");
        last_print = t;
      }
      if (!dist && !o.checkpoint.empty() && t - last_checkpoint >= o.checkpoint_every) {
        save_checkpoint(f);
        last_checkpoint = t;
      }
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
  if (dist) {
    // Rank 0 tells every rank to finish; the others attend the reductions
    // rank 0 still asks for until then, and all meet in the last one.
    if (root) Comm::send_control(Control::Finish);
    while (!root && !finish) {
      Control c = Comm::wait_control();
      if (c == Control::Reduce) reduce_all();
      if (c == Control::Finish) finish = true;
    }
  }
  if (tty) std::fprintf(stderr, "\n");
  res.seconds = elapsed() - render_t0;
  res.interrupted = g_interrupt_signal.load() != 0;
  res.film = dist ? reduce_all() : r.film();
  if (!root) return res;
  if (dist && !o.quiet)
    std::fprintf(stderr, "distributed: %d ranks, %lld reductions of %.2f MiB per rank: %.2f ms each reducing "
                 "(%.3f ms/MiB), %.2f ms each waiting for the slowest rank\n",
                 ranks, reduce_stats.reductions, reduce_stats.bytes / 1048576.0,
                 1e3 * reduce_stats.reduce_seconds / std::max<long long>(reduce_stats.reductions, 1),
                 1e3 * reduce_stats.reduce_seconds / std::max<long long>(reduce_stats.reductions, 1) /
                     std::max(reduce_stats.bytes / 1048576.0, 1e-12),
                 1e3 * reduce_stats.wait_seconds / std::max<long long>(reduce_stats.reductions, 1));
  if (res.film.bad_samples > 0)
    std::fprintf(stderr, "warning: %lld non-finite samples were dropped (counted as zero)\n", res.film.bad_samples);
  // Whatever stopped the loop, the passes done are kept: the checkpoint
  // first (the work itself), then the images.
  std::exception_ptr checkpoint_failure;  // reported after the images, which come first
  if (!o.checkpoint.empty() && res.film.passes > 0) {
    try {
      write_checkpoint(o.checkpoint, setup.header, res.film);
      if (!o.quiet || failure)
        std::fprintf(stderr, "checkpoint %s (pass %lld)\n", o.checkpoint.c_str(), (long long)res.film.passes);
    } catch (const CheckpointError& e) {
      std::fprintf(stderr, "warning: %s\n", e.what());
      checkpoint_failure = std::current_exception();
    }
  }
  try {
    if (res.film.samples > 0) {
      OutputSet files;
      write_outputs(o, res.film, files);
      const IlluminanceMaps* im = r.illuminance();
      const std::string png = png_path_for(o.out), stem = png.substr(0, png.size() - 4);
      if (im) im->write(stem, &files);
      files.commit();
      if (im)
        for (size_t i = 0; i < im->sensors().size(); ++i)
          std::fprintf(stderr, "illuminance map %s.%s.illuminance.csv: mean %.6g W/m^2\n", stem.c_str(),
                       im->sensors()[i].name.c_str(), im->mean_luminance(i));
      if (!o.quiet || failure)
        std::fprintf(stderr, "wrote %s (%lld spp in %.2f s)%s\n", o.out.c_str(), (long long)res.film.samples,
                     res.seconds, failure ? ", the image so far" : "");
    } else if (failure || res.interrupted) {
      std::fprintf(stderr, "no pass completed: no image written\n");
    }
    if (res.film.samples > 0 && (!o.quiet || o.stats)) print_error_budget(o, res.film, photon_cuts);
    if (o.target_error > 0 && !o.quiet)
      std::fprintf(stderr, "target error %.3g %s\n", o.target_error,
                   reached_target ? "reached" : "not reached within the budget");
  } catch (const std::exception& e) {
    const std::string kept = write_rescue_checkpoint(o, setup.header, res.film);
    const std::string where =
        kept.empty() ? "no checkpoint could be written either: the render is lost"
                     : "the render (" + std::to_string(res.film.samples) + " spp) is kept in checkpoint " + kept +
                           "; the same command with --resume " + kept + " --spp " + std::to_string(res.film.samples) +
                           " writes the image without rendering again";
    if (!failure) throw std::runtime_error(std::string(e.what()) + "; " + where);
    std::fprintf(stderr, "error: could not save the image so far: %s; %s\n", e.what(), where.c_str());
  }
  if (failure) std::rethrow_exception(failure);
  if (checkpoint_failure) std::rethrow_exception(checkpoint_failure);
  return res;
}

}  // namespace quasar
