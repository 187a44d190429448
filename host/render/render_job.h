// One `quasar render` from start to files: scene, device, renderer, the pass
// loop under an spp or time budget with progress, `--log json`, checkpoints and
// `--resume`, interrupt, and the outputs (docs/production.md).
#pragma once
#include <stdexcept>
#include <string>

#include "render/checkpoint.h"
#include "render/film.h"
#include "render/job_output.h"
#include "render/render_options.h"
#include "scene/scene.h"

namespace quasar {

struct JobResult {
  Film film;
  double seconds = 0.0;
  bool interrupted = false;
  std::string device_name;
};

// Runs the render and writes opt.out (EXR), its PNG and, for the photon
// methods, the layers EXR. Throws on any error (SceneError, ClError,
// CheckpointError, ...); an error after the first pass first writes the image
// of the passes done (and the checkpoint), then propagates.
// In a distributed render (docs/distributed.md) every rank calls it; rank 0
// writes the files and returns the whole job's film, the others their own.
JobResult run_render_job(const RenderOptions& opt);

// The camera samples per pixel of a pass when neither --spp-per-pass nor the
// scene's render block gives them, for a film of `pixels` pixels.
int default_spp_per_pass(const RenderOptions& opt, long long pixels);

// With --time the number of passes is not known before the first one, so
// the path tracer's default pass starts at 16; after it, the pass of
// `spp` samples having taken `pass_s` seconds with `left_s` of the budget
// left, the pass doubles while the budget still holds at least 8 of the
// larger passes (the error budget's passes), up to `max_spp`. Returns the
// new samples a pass (spp where nothing fits).
int grown_spp_per_pass(int spp, double pass_s, double left_s, int max_spp);

// A resume where neither --spp-per-pass (`given`) nor the scene's render
// block names the pass size continues the checkpoint's passes: the default
// follows --spp, so resuming a 256-spp render to 1024 spp would otherwise
// differ in the pass size alone and be refused. Sets o.spp_per_pass to the
// checkpoint's and returns true where that size differs from o's and, with
// --spp, the samples left are whole passes of it.
bool adopt_checkpoint_pass_size(const RenderOptions& given, const Scene& scene, const Checkpoint& ck,
                                RenderOptions& o);

// Thrown on ranks other than 0 when another rank's error stopped the run
// before its first pass: rank 0 reports the error; the others exit with
// status 1 and say nothing.
class RankStopped : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace quasar
