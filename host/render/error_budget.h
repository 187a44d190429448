// How far a render is from the truth, as far as the render itself can tell
// (docs/production.md, "Error budget"):
//
// - noise: passes are independent, so the pass-to-pass spread of each
//   pixel's mean gives the variance of the image's mean,
//   var = (mean over passes of m^2 - mean^2) / (passes - 1), and the
//   estimated relMSE is mean over pixels and channels of
//   var / (max(0, mean^2 - var) + kRelMseEps), the formula `quasar compare`
//   applies against a reference, var / (ref^2 + kRelMseEps), with ref^2
//   estimated from the image (so the two read on one scale);
// - photon bias (standard and qs, fixed radius): every gather is also taken
//   at half the radius from the same photons (LAYER_BIAS = E(r) - E(r/2));
//   with a bias of c r^2, bias(r) = 4/3 (E(r) - E(r/2)), with c r (edges)
//   2 (E(r) - E(r/2)); the factor 2 is used (error_budget.cpp). Reported as the
//   relative bias of the image's mean and as a relMSE with the layer's own
//   noise subtracted (it may then read below zero: no bias measurable);
// - truncation: with a user max_depth, the share of light the cap removed
//   (LAYER_CUT, kernels/shared/path_depth.h) over the image, and the share
//   of pixels where it exceeds kCutPixelShare of their value.
#pragma once
#include <string>
#include <vector>

#include "render/film.h"

namespace quasar {

constexpr double kCutPixelShare = 0.01;

struct ErrorBudget {
  long long passes = 0;
  bool noise_known = false;  // at least 2 passes
  double noise_rel_mse = 0.0;
  bool bias_known = false;  // photon method, fixed radius, at least 2 passes
  double bias_rel_mse = 0.0;     // noise subtracted
  double bias_relative = 0.0;    // estimated bias of the image mean / image mean
  double cut_share = 0.0;        // light cut / (image + light cut), over the image
  double cut_pixel_share = 0.0;  // pixels whose cut exceeds kCutPixelShare of their value
};

// `photon_bias`: the film's LAYER_BIAS holds the half-radius differences.
ErrorBudget error_budget(const Film& film, bool photon_bias);

// Per pixel and channel, the estimated variance of the image's mean (0 with
// fewer than 2 passes).
std::vector<float> variance_layer(const Film& film);

// "noise relMSE 1.2e-03" (or "noise unknown (1 pass)").
std::string noise_text(const ErrorBudget& b);

}  // namespace quasar
