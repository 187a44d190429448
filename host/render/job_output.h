// job_output.h: the files one `quasar render` writes (docs/production.md,
// "Files"): checkpoints while it runs, and when it ends the final checkpoint
// (the work itself, first), the image (EXR), its PNG, the layers EXR and the
// illuminance maps, renamed into place together (io/files.h). When the image
// cannot be written the work is kept in a rescue checkpoint (job_files.h).
#pragma once
#include <atomic>
#include <exception>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "photon/illuminance.h"
#include "render/film.h"
#include "render/render_options.h"

namespace quasar {

// The files written for `out`: the PNG beside it and the layers EXR.
std::string png_path_for(const std::string& exr);
std::string layers_path_for(const std::string& exr);

// --checkpoint every --checkpoint-every seconds of the render, written by
// a thread of its own from a copy of the film, so that a slow disk (the
// file and its folder are synced) does not hold up the passes or overrun a
// time budget.
class JobCheckpoints {
 public:
  JobCheckpoints(const RenderOptions& o, const nlohmann::json& header);
  ~JobCheckpoints() { wait(); }
  bool due(double t) const { return t - last_ >= every_; }
  // Marks time t and, when --checkpoint is given, starts writing `f`,
  // unless the previous checkpoint is still being written (then the next
  // one due will be). A checkpoint that cannot be written (disk full) does
  // not stop the render: the previous one is intact and the next attempt
  // may work.
  void save(const Film& f, double t);
  // Waits for the checkpoint in flight (before the final one is written).
  void wait();

 private:
  std::string path_;
  const nlohmann::json& header_;
  double every_, last_ = 0.0;
  std::thread writer_;
  std::atomic<bool> busy_{false};
};

// After the loop, on rank 0: the final checkpoint, then the images of
// `film` (when it has samples). `failed`: the loop stopped on an error (the
// images are "the image so far"). Returns the final checkpoint's failure (to
// be thrown after the caller's summary); throws when the images cannot be
// written and the loop had not failed, saying where the work was rescued.
std::exception_ptr write_job_files(const RenderOptions& o, const nlohmann::json& header, const Film& film,
                                   double seconds, const IlluminanceMaps* illum, bool failed, bool interrupted);

}  // namespace quasar
