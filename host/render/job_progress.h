// job_progress.h: what one `quasar render` says on stderr and, with
// `--log json`, on stdout (docs/production.md, "Progress and logs"): the
// header line and --stats before the first pass, the progress line and the
// pass records, the safety-bound warning, and the summary (the error budget
// of render/error_budget.h, the distributed reductions). Rank 0 alone reports.
#pragma once
#include <string>

#include "cl/runtime.h"
#include "render/film_reduce.h"
#include "render/film.h"
#include "render/render_options.h"
#include "render/renderer.h"
#include "scene/scene.h"

namespace quasar {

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

// Where the photon passes' time went (--stats): the first pass apart (it
// allocates the host's buffers and faults their pages in) and the sum over
// the later ones.
struct PhotonPassTimes {
  long long passes = 0;
  double pass = 0, trace = 0, readback = 0, order = 0, build = 0, upload = 0, overlap = 0;
  void add(const PassStats& st) {
    passes += 1;
    pass += st.seconds;
    trace += st.photon_trace_s;
    readback += st.photon_readback_s;
    order += st.photon_order_s;
    build += st.photon_build_s;
    upload += st.photon_upload_s;
    overlap += st.photon_overlap_s;
  }
};
struct PhotonTimeTotals {
  PhotonPassTimes first, later;
  void add(const PassStats& st) {
    if (st.photons_emitted == 0) return;
    (first.passes == 0 ? first : later).add(st);
  }
};

class JobProgress {
 public:
  // `o`: the resolved options (quiet on ranks other than 0);
  // `my_start_samples`: this rank's film samples before the first pass.
  JobProgress(const RenderOptions& o, int width, int height, long long my_start_samples);

  // Before the first pass: what is rendered, on what, resumed from where,
  // the scene's warnings, and with --stats the programs and buffers.
  void header(const Scene& scene, const Renderer& r, const ClContext& cl, const DeviceInfo& dev,
              long long resumed_pass, long long resumed_samples) const;
  // Whether pass() at time t will use a noise estimate.
  bool wants_noise(double t) const;
  // After each pass: counts its photon cuts, warns once about the safety
  // bound, prints the progress line when due and the JSON record.
  void pass(const Film& f, const PassStats& st, double t, double eta_s, double noise_rel_mse);
  // After each reduction of a distributed job: all ranks' samples then, and
  // the reductions so far (the progress line shows them).
  void set_last_reduction(long long spp, long long reductions) {
    global_spp_ = spp;
    reductions_ = reductions;
  }
  // Ends the live line; then, before the files are written, the
  // distributed reductions and dropped samples; after them, the error budget.
  void end() const;
  void run_summary(const Film& film, const ReduceStats& reduce) const;
  void error_summary(const Film& film, bool target_reached) const;

 private:
  RenderOptions o_;
  int width_, height_;
  long long my_start_samples_;
  bool tty_, json_log_;
  double last_print_ = -1.0;
  long long global_spp_ = 0;
  long long reductions_ = 0;
  bool warned_safety_ = false;
  PhotonCutTotals photon_cuts_;
  PhotonTimeTotals photon_times_;
};

}  // namespace quasar
