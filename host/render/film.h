// The film: per-pixel sums of every layer in double precision on the host, so
// that 10^9 samples and more accumulate without loss (a float sum stops
// growing once it is 2^24 times the sample). Each pass adds the mean of its
// samples times their count; the image is sum / samples.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "kernels/shared/types.h"

namespace quasar {

// The film's layers: the LAYER_COUNT the camera kernels write, then the
// per-pass second moments the host adds (render/error_budget.h): for each
// pass, the square of its mean, times its samples, so that sum / samples is
// the mean over passes of (pass mean)^2.
constexpr int FILM_BEAUTY_M2 = LAYER_COUNT;    // of LAYER_BEAUTY
constexpr int FILM_BIAS_M2 = LAYER_COUNT + 1;  // of LAYER_BIAS
constexpr int FILM_LAYERS = LAYER_COUNT + 2;

struct Film {
  int width = 0, height = 0;
  std::vector<double> sum;  // width*height*FILM_LAYERS*3
  long long samples = 0;    // samples per pixel accumulated (equal for every pixel)
  long long bad_samples = 0;  // non-finite samples dropped (counted, never written)
  // Camera paths that reached the safety bound (kernels/shared/path_depth.h);
  // summed by MPI reductions, not kept in checkpoints.
  long long safety_paths = 0;
  long long passes = 0;
  // The first pass index no pass in the film has used: passes are numbered
  // (their random numbers and radii depend on the number), and a resumed or
  // distributed render must not reuse one. Equal to `passes` in a
  // single-process render; larger when ranks share the numbers
  // (docs/distributed.md).
  long long next_pass = 0;

  Film() = default;
  Film(int w, int h) : width(w), height(h), sum((size_t)w * h * FILM_LAYERS * 3, 0.0) {}

  // Adds one launch: `mean` holds LAYER_COUNT*3 floats per pixel for pixels
  // [first, first + count), each the mean of `spp` samples; `bad` (may be
  // null) two counts per pixel: non-finite samples dropped, safety-bound paths.
  void add(const float* mean, int first, int count, int spp, const int* bad);

  // For a film that holds exactly one pass of `spp` samples per pixel: sets
  // the second-moment layers from its means (FILM_BEAUTY_M2, FILM_BIAS_M2).
  void set_pass_moments(int spp);

  // Adds another film's sums and bad-sample and safety counts (same size); samples,
  // passes and next_pass are the caller's to count.
  void add_film(const Film& other);

  // The layer as float RGB (width*height*3), sum / samples.
  std::vector<float> layer(int layer) const;
};

}  // namespace quasar
