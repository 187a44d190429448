#include "render/error_budget.h"

#include <algorithm>
#include <cstdio>

#include "image/compare.h"

namespace quasar {

namespace {

// The variance of the mean of n independent passes from their first two
// moments (each a mean over passes).
double var_of_mean(double m1, double m2, long long n) {
  return n >= 2 ? std::max(0.0, m2 - m1 * m1) / (double)(n - 1) : 0.0;
}

}  // namespace

// bias(r) = k (E(r) - E(r/2)): k = 4/3 where the bias grows as r^2 (smooth
// illumination), k = 2 where it grows as r (edges, corners, shadow
// boundaries, where the disc leaves the surface). Measured on the Cornell
// box (tests/render/test_error_budget.cpp) edges dominate: k = 2, the
// conservative end, is used.
constexpr double kBiasFromHalfRadius = 2.0;

ErrorBudget error_budget(const Film& film, bool photon_bias) {
  ErrorBudget b;
  b.passes = film.passes;
  const size_t pixels = (size_t)film.width * film.height;
  if (film.samples <= 0 || pixels == 0) return b;
  const double inv = 1.0 / (double)film.samples;
  const int stride = FILM_LAYERS * 3;
  double noise = 0.0, bias2 = 0.0, bias_sum = 0.0, mean_sum = 0.0, cut_sum = 0.0;
  long long cut_pixels = 0;
  for (size_t p = 0; p < pixels; ++p) {
    const double* s = film.sum.data() + p * stride;
    double pix = 0.0, pix_cut = 0.0;
    for (int c = 0; c < 3; ++c) {
      double m = s[LAYER_BEAUTY * 3 + c] * inv;
      double v = var_of_mean(m, s[FILM_BEAUTY_M2 * 3 + c] * inv, film.passes);
      // The square of the true value, estimated without the noise m^2 holds
      // (E[m^2] = mu^2 + var): with m^2 itself, a pixel's noise would also
      // inflate its own denominator, and noisy pixels would hide.
      double denom = std::max(0.0, m * m - v) + kRelMseEps;
      noise += v / denom;
      double d = s[LAYER_BIAS * 3 + c] * inv;
      double vd = var_of_mean(d, s[FILM_BIAS_M2 * 3 + c] * inv, film.passes);
      // The bias's square, less the noise of d.
      bias2 += kBiasFromHalfRadius * kBiasFromHalfRadius * (d * d - vd) / denom;
      bias_sum += kBiasFromHalfRadius * d;
      pix += m;
      pix_cut += s[LAYER_CUT * 3 + c] * inv;
    }
    mean_sum += pix;
    cut_sum += pix_cut;
    if (pix_cut > kCutPixelShare * (pix + pix_cut) && pix_cut > 0.0) ++cut_pixels;
  }
  const double n = 3.0 * (double)pixels;
  b.noise_known = film.passes >= 2;
  b.noise_rel_mse = noise / n;
  b.bias_known = photon_bias && film.passes >= 2;
  b.bias_rel_mse = bias2 / n;
  b.bias_relative = mean_sum > 0.0 ? bias_sum / mean_sum : 0.0;
  b.cut_share = mean_sum + cut_sum > 0.0 ? cut_sum / (mean_sum + cut_sum) : 0.0;
  b.cut_pixel_share = (double)cut_pixels / (double)pixels;
  return b;
}

std::vector<float> variance_layer(const Film& film) {
  const size_t pixels = (size_t)film.width * film.height;
  std::vector<float> out(pixels * 3, 0.0f);
  if (film.samples <= 0) return out;
  const double inv = 1.0 / (double)film.samples;
  const int stride = FILM_LAYERS * 3;
  for (size_t p = 0; p < pixels; ++p)
    for (int c = 0; c < 3; ++c) {
      const double* s = film.sum.data() + p * stride;
      out[p * 3 + c] =
          (float)var_of_mean(s[LAYER_BEAUTY * 3 + c] * inv, s[FILM_BEAUTY_M2 * 3 + c] * inv, film.passes);
    }
  return out;
}

std::string noise_text(const ErrorBudget& b) {
  char s[64];
  if (b.noise_known) std::snprintf(s, sizeof s, "noise relMSE %.2e", b.noise_rel_mse);
  else std::snprintf(s, sizeof s, "noise unknown (%lld pass)", b.passes);
  return s;
}

}  // namespace quasar
