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

struct Film {
  int width = 0, height = 0;
  std::vector<double> sum;  // width*height*LAYER_COUNT*3
  long long samples = 0;    // samples per pixel accumulated (equal for every pixel)
  long long bad_samples = 0;  // non-finite samples dropped (counted, never written)
  long long passes = 0;
  // The first pass index no pass in the film has used: passes are numbered
  // (their random numbers and radii depend on the number), and a resumed or
  // distributed render must not reuse one. Equal to `passes` in a
  // single-process render; larger when ranks share the numbers
  // (docs/distributed.md).
  long long next_pass = 0;

  Film() = default;
  Film(int w, int h) : width(w), height(h), sum((size_t)w * h * LAYER_COUNT * 3, 0.0) {}

  // Adds one launch: `mean` holds LAYER_COUNT*3 floats per pixel for pixels
  // [first, first + count), each the mean of `spp` samples.
  void add(const float* mean, int first, int count, int spp, const int* bad);

  // Adds another film's sums and bad-sample count (same size); samples,
  // passes and next_pass are the caller's to count.
  void add_film(const Film& other);

  // The layer as float RGB (width*height*3), sum / samples.
  std::vector<float> layer(int layer) const;
};

}  // namespace quasar
