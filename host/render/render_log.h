// What a render reports while it runs (docs/production.md, "Progress and
// logs"): the progress line on stderr (a live `\r` line on a terminal, one
// plain line every 2 s otherwise) and, with `--log json`, one JSON record per
// pass on stdout.
#pragma once
#include <string>

namespace quasar {

struct PassRecord {
  long long pass = 0;            // passes done, this one included (1-based)
  long long spp = 0;             // samples per pixel accumulated so far
  double samples_per_s = 0.0;    // camera samples (pixels x spp) per second, this run
  double rays_per_s = 0.0;       // rays per second of the camera pass (path tracer; 0 otherwise)
  double photons_per_s = 0.0;    // photons emitted per second of photon tracing, this pass (0: no photons)
  double elapsed_s = 0.0;        // seconds since this run's first pass began
  double eta_s = 0.0;            // seconds to the spp or time budget
  double radius = 0.0;           // gather radius of this pass (0 for path tracing)
  long long photons_stored = 0;  // photons in this pass's map
  double noise_rel_mse = -1.0;   // estimated relMSE of the image so far (render/error_budget.h); -1 unknown
};

// One line of JSON, no newline:
// {"type":"pass","pass":..,"spp":..,"samples_per_s":..,"photons_per_s":..,
//  "elapsed_s":..,"eta_s":..,"radius":..,"photons_stored":..,"noise_rel_mse":.. (null: unknown)}
std::string pass_record_json(const PassRecord& r);

// The progress line, without the leading "\r" or trailing newline.
std::string progress_line(const PassRecord& r);

}  // namespace quasar
