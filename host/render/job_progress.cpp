#include "render/job_progress.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "dist/comm.h"
#include "kernels/shared/path_depth.h"
#include "render/error_budget.h"
#include "render/render_log.h"
#include "scene/features.h"

namespace quasar {

// Seconds between progress lines when stderr is not a terminal.
constexpr double kLogLineEvery = 2.0;

JobProgress::JobProgress(const RenderOptions& o, int width, int height, long long my_start_samples)
    : o_(o), width_(width), height_(height), my_start_samples_(my_start_samples) {
  tty_ = isatty(2) && !o_.quiet;
  json_log_ = o_.log == "json" && Comm::root();
}

void JobProgress::header(const Scene& scene, const Renderer& r, const ClContext& cl, const DeviceInfo& dev,
                         long long resumed_pass, long long resumed_samples) const {
  if (!o_.quiet) {
    std::fprintf(stderr, "quasar: %s, %d x %d, %zu triangles, method %s", o_.scene.c_str(), width_, height_,
                 scene.triangle_count(), method_name(o_.method));
    if (o_.method != Method::PathTrace) std::fprintf(stderr, " bdd %d", o_.bdd);
    if (o_.max_depth > 0) std::fprintf(stderr, ", max_depth %d (a cap: the meter reports what it cuts)", o_.max_depth);
    if (!r.pt_kernel_used().empty()) std::fprintf(stderr, ", pt kernel %s", r.pt_kernel_used().c_str());
    std::fprintf(stderr, ", device %s, BVH %d-wide (%s)", dev.name.c_str(), r.bvh_choice().width,
                 r.bvh_choice().reason.c_str());
    if (Comm::distributed()) std::fprintf(stderr, " (rank 0 of %d)", Comm::size());
    std::fprintf(stderr, "\n");
  }
  if (!Comm::root()) return;
  for (const std::string& w : scene.warnings) std::fprintf(stderr, "warning: %s: %s\n", o_.scene.c_str(), w.c_str());
  if (!o_.resume.empty() && !o_.quiet)
    std::fprintf(stderr, "resuming %s at pass %lld (%lld spp)\n", o_.resume.c_str(), resumed_pass, resumed_samples);
  if (o_.stats) {
    std::fprintf(stderr, "stats: features 0x%x (%s)\n", r.device_scene().features,
                 feature_names(r.device_scene().features).c_str());
    const FlatBvh& bvh = r.device_scene().bvh;
    std::fprintf(stderr, "stats: BVH %d-wide (%s): %zu nodes of %zu bytes, depth %d, %zu primitives, SAH node cost %g\n", bvh.width,
                 r.bvh_choice().reason.c_str(), bvh.width == 8 ? bvh.nodes8.size() : bvh.nodes.size(),
                 bvh.width == 8 ? sizeof(BvhNode8) : sizeof(BvhNode), bvh.depth, bvh.tris.size(), bvh.traversal_cost);
    if (!r.pt_kernel_used().empty())
      std::fprintf(stderr, "stats: path tracer kernels: %s%s%s\n", r.pt_kernel_used().c_str(),
                   r.pt_kernel_note().empty() ? "" : " (", r.pt_kernel_note().empty() ? "" : (r.pt_kernel_note() + ")").c_str());
    for (auto& b : r.builds())
      std::fprintf(stderr, "stats: program options \"%s\": %s in %.1f ms\n", b.options.c_str(),
                   b.from_cache ? "from cache" : "compiled", b.ms);
    for (auto& a : cl.allocations()) std::fprintf(stderr, "stats: buffer %-40s %12zu bytes\n", a.what.c_str(), a.bytes);
    std::fprintf(stderr, "stats: device memory allocated %.2f MiB\n", cl.allocated_bytes() / 1048576.0);
    if (const PhotonMap* pm = r.photon_map()) {
      std::fprintf(stderr, "stats: photon pipeline %s (%s)\n", pm->pipelined() ? "on" : "off",
                   r.photon_pipeline_reason().c_str());
      std::fprintf(stderr, "stats: photon map: %zu bytes per photon record, %zu bytes per kd node (the tree is the "
                   "record array, no child links); device buffer %lld photons (%.2f MiB)%s; host build scratch "
                   "%lld bytes per photon (kd build %lld, canonical order %lld, the ordered records %zu) and %lld per "
                   "emitted path, kept between passes\n",
                   sizeof(Photon), sizeof(Photon), pm->capacity(), pm->capacity() * (double)sizeof(Photon) / 1048576.0,
                   pm->pipelined() ? ", the tree in a buffer of the stored photons beside it (--photon-pipeline on)" : "",
                   KdTreeBuilder::bytes_per_photon() + CanonicalOrder::kBytesPerPhoton + (long long)sizeof(Photon),
                   KdTreeBuilder::bytes_per_photon(), CanonicalOrder::kBytesPerPhoton, sizeof(Photon),
                   CanonicalOrder::kBytesPerPath);
    }
  }
}

bool JobProgress::wants_noise(double t) const {
  const bool print_now = !o_.quiet && (tty_ || t - last_print_ >= kLogLineEvery || last_print_ < 0);
  return print_now || json_log_;
}

void JobProgress::pass(const Film& f, const PassStats& st, double t, double eta_s, double noise_rel_mse) {
  photon_cuts_.add(st);
  photon_times_.add(st);
  // Said at once, not only in the summary: every such path cost
  // PATH_SAFETY_EVENTS events, and the render may crawl.
  if (!warned_safety_ && (f.safety_paths > 0 || photon_cuts_.safety > 0) && !o_.quiet) {
    std::fprintf(stderr, "%swarning: paths reach the safety bound of %d scattering events (%lld camera, %lld "
                 "photon paths in pass %lld): the scene may never absorb; consider --max-depth\n",
                 tty_ ? "\n" : "", PATH_SAFETY_EVENTS, f.safety_paths, photon_cuts_.safety, f.passes);
    warned_safety_ = true;
  }
  const bool print_now = !o_.quiet && (tty_ || t - last_print_ >= kLogLineEvery || last_print_ < 0);
  if (!print_now && !json_log_) return;
  PassRecord rec;
  rec.pass = f.passes;
  rec.spp = f.samples;
  rec.samples_per_s = (f.samples - my_start_samples_) * (double)width_ * height_ / std::max(t, 1e-9);
  rec.photons_per_s = st.photon_seconds > 0 ? st.photons_emitted / st.photon_seconds : 0.0;
  rec.rays_per_s = st.seconds > 0 ? st.rays / (st.seconds - st.photon_seconds) : 0.0;
  rec.elapsed_s = t;
  rec.eta_s = eta_s;
  rec.radius = uses_photons(o_.method) ? st.radius : 0.0;
  rec.photons_stored = st.photons_stored;
  rec.noise_rel_mse = noise_rel_mse;
  if (json_log_) {
    std::printf("%s\n", pass_record_json(rec).c_str());
    std::fflush(stdout);
  }
  if (print_now) {
    std::string line = progress_line(rec);
    if (Comm::distributed()) {
      line += " | rank 0 of " + std::to_string(Comm::size());
      if (reductions_ > 0) line += "; all ranks " + std::to_string(global_spp_) + " spp at the last reduction";
    }
    std::fprintf(stderr, "%s%s%s", tty_ ? "\r" : "", line.c_str(), tty_ ? "   " : "\n");
    last_print_ = t;
  }
}

void JobProgress::end() const {
  if (tty_) std::fprintf(stderr, "\n");
}

// What the render can say about its own error (render/error_budget.h):
// noise, photon bias, and what a user max_depth cut.
static void print_error_budget(const RenderOptions& o, const Film& film, const PhotonCutTotals& pc) {
  const bool photons = uses_photons(o.method);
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

void JobProgress::run_summary(const Film& film, const ReduceStats& reduce) const {
  if (Comm::distributed() && !o_.quiet) {
    const double n = (double)std::max<long long>(reduce.reductions, 1), mib = reduce.bytes / 1048576.0;
    std::fprintf(stderr, "distributed: %d ranks, %lld reductions of %.2f MiB per rank: %.2f ms each reducing "
                 "(%.3f ms/MiB), %.2f ms each waiting for the slowest rank\n",
                 Comm::size(), reduce.reductions, mib, 1e3 * reduce.reduce_seconds / n,
                 1e3 * reduce.reduce_seconds / n / std::max(mib, 1e-12), 1e3 * reduce.wait_seconds / n);
  }
  if (film.bad_samples > 0)
    std::fprintf(stderr, "warning: %lld non-finite samples were dropped (counted as zero)\n", film.bad_samples);
}

void JobProgress::error_summary(const Film& film, bool target_reached) const {
  const PhotonTimeTotals& pt = photon_times_;
  if (o_.stats && Comm::root()) {
    // One line for the first pass, one for the mean of the later ones
    // (the steady state of a long render).
    auto line = [](const std::string& what, const PhotonPassTimes& t) {
      if (t.passes == 0 || t.pass <= 0) return;
      const double n = (double)t.passes, trip = t.readback + t.order + t.build + t.upload;
      auto pc = [&](double x) { return 100.0 * x / t.pass; };
      std::fprintf(stderr, "stats: %s: %.3f s a pass, trace %.3f s (%.1f %%), host round trip "
                   "%.3f s (%.1f %%: read-back %.3f s, order %.3f s, kd build %.3f s, upload %.3f s); "
                   "%.3f s of it while the device traced the next pass, %.3f s (%.1f %%) with nothing on the device\n",
                   what.c_str(), t.pass / n, t.trace / n, pc(t.trace), trip / n, pc(trip), t.readback / n,
                   t.order / n, t.build / n, t.upload / n, t.overlap / n, (trip - t.overlap) / n,
                   pc(trip - t.overlap));
    };
    line("photon pass 1 of this run (it allocates the buffers)", pt.first);
    line("photon passes 2-" + std::to_string(1 + pt.later.passes) + " of this run, mean", pt.later);
  }
  if (film.samples > 0 && (!o_.quiet || o_.stats)) print_error_budget(o_, film, photon_cuts_);
  if (o_.target_error > 0 && !o_.quiet)
    std::fprintf(stderr, "target error %.3g %s\n", o_.target_error,
                 target_reached ? "reached" : "not reached within the budget");
}

}  // namespace quasar
