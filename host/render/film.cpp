#include "render/film.h"

#include <cmath>

namespace quasar {

void Film::add(const float* mean, int first, int count, int spp, const int* bad) {
  const int in_stride = LAYER_COUNT * 3, stride = FILM_LAYERS * 3;
  for (int i = 0; i < count; ++i) {
    const float* m = mean + (size_t)i * in_stride;
    double* s = sum.data() + (size_t)(first + i) * stride;
    if (bad) {
      bad_samples += bad[2 * i];
      safety_paths += bad[2 * i + 1];
    }
    for (int c = 0; c < in_stride; ++c) {
      // The kernel already dropped non-finite samples; a non-finite mean here
      // would be a kernel bug: count it and keep it out of the image.
      if (!std::isfinite(m[c])) {
        ++bad_samples;
        continue;
      }
      s[c] += (double)m[c] * (double)spp;
    }
  }
}

void Film::add_film(const Film& other) {
  for (size_t i = 0; i < sum.size(); ++i) sum[i] += other.sum[i];
  bad_samples += other.bad_samples;
  safety_paths += other.safety_paths;
}

void Film::set_pass_moments(int spp) {
  const int stride = FILM_LAYERS * 3;
  for (size_t p = 0; p < (size_t)width * height; ++p) {
    double* s = sum.data() + p * stride;
    for (int c = 0; c < 3; ++c) {
      double b = s[LAYER_BEAUTY * 3 + c] / spp, d = s[LAYER_BIAS * 3 + c] / spp;
      s[FILM_BEAUTY_M2 * 3 + c] = b * b * spp;
      s[FILM_BIAS_M2 * 3 + c] = d * d * spp;
    }
  }
}

std::vector<float> Film::layer(int layer) const {
  std::vector<float> out((size_t)width * height * 3, 0.0f);
  if (samples <= 0) return out;
  const double inv = 1.0 / (double)samples;
  for (size_t p = 0; p < (size_t)width * height; ++p)
    for (int c = 0; c < 3; ++c) out[p * 3 + c] = (float)(sum[p * FILM_LAYERS * 3 + layer * 3 + c] * inv);
  return out;
}

}  // namespace quasar
