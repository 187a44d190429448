// The film accumulates in double: 1e9 samples and more lose nothing, and a
// non-finite value is counted and kept out of the image; its pass moments
// estimate the noise of passes of unequal size.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "image/compare.h"
#include "render/error_budget.h"
#include "render/film.h"

namespace quasar {

TEST(Film, BillionSamplesWithoutLoss) {
  Film f(1, 1);
  std::vector<float> mean(LAYER_COUNT * 3, 0.1f);
  const int spp = 1 << 20;
  const int launches = 1000;  // 1.05e9 samples
  for (int i = 0; i < launches; ++i) {
    f.add(mean.data(), 0, 1, spp, nullptr);
    f.samples += spp;
  }
  std::vector<float> img = f.layer(LAYER_BEAUTY);
  // The exact mean is the float 0.1f; double sums of 1000 terms of 0.1f * 2^20
  // (each exact in double) are exact, so the result is 0.1f to the last bit.
  EXPECT_EQ(img[0], 0.1f);
  // A float accumulator would have stalled: 0.1 * 2^20 * 1000 = 1.05e8 exceeds
  // 2^24 by far, so float additions of 1.05e5 lose their low bits.
  float fsum = 0.0f;
  for (int i = 0; i < launches; ++i) fsum += 0.1f * spp;
  EXPECT_NE(fsum / ((float)spp * launches), 0.1f) << "the float reference should show the loss this guards against";
}

TEST(Film, NonFiniteIsCountedNotWritten) {
  Film f(2, 1);
  std::vector<float> mean(2 * LAYER_COUNT * 3, 1.0f);
  mean[0] = std::numeric_limits<float>::quiet_NaN();
  mean[LAYER_COUNT * 3 + 1] = std::numeric_limits<float>::infinity();
  int bad[4] = {3, 1, 0, 0};  // per pixel: non-finite samples dropped, safety-bound paths
  f.add(mean.data(), 0, 2, 1, bad);
  f.samples += 1;
  EXPECT_EQ(f.bad_samples, 3 + 2);  // 3 dropped in the kernel, 2 non-finite means here
  EXPECT_EQ(f.safety_paths, 1);
  for (float v : f.layer(LAYER_BEAUTY)) EXPECT_TRUE(std::isfinite(v));
}

// With --time the path tracer's pass grows after the first (render_job.h,
// grown_spp_per_pass), so a film holds passes of 16 and of 64 samples. The
// moments are weighted by each pass's samples, so the error budget's
// variance of the mean is still sigma^2 / N: pass means drawn with variance
// sigma^2 / n_k, as the renderer adds them (set_pass_moments, add_film),
// against that value. The same film with the first pass's moments taken at
// the later size (the renderer's size at the wrong time) is far off.
TEST(Film, UnequalPassesKeepTheNoiseEstimate) {
  const int w = 64, h = 64;
  const std::vector<int> sizes = {16, 64, 64, 64, 64, 64, 64, 64};
  // A relMSE of about 1e-4, so that the noise of the budget's denominator (its
  // relative variance 4 relMSE) biases the ratio by 0.04 % only.
  const double mu = 10.0, sigma2 = 4.0;  // per-sample variance
  auto render = [&](bool wrong_first_moments) {
    std::mt19937 rng(20261224);
    Film film(w, h);
    for (size_t k = 0; k < sizes.size(); ++k) {
      const int n = sizes[k];
      std::normal_distribution<double> pass_mean(mu, std::sqrt(sigma2 / n));
      Film pass(w, h);
      std::vector<float> mean((size_t)w * h * LAYER_COUNT * 3, 0.0f);
      for (int p = 0; p < w * h; ++p)
        for (int c = 0; c < 3; ++c) mean[((size_t)p * LAYER_COUNT + LAYER_BEAUTY) * 3 + c] = (float)pass_mean(rng);
      pass.add(mean.data(), 0, w * h, n, nullptr);
      pass.set_pass_moments(wrong_first_moments && k == 0 ? sizes[1] : n);
      film.add_film(pass);
      film.samples += n;
      film.passes += 1;
    }
    return error_budget(film, false);
  };
  long long total = 0;
  for (int n : sizes) total += n;
  const double want = sigma2 / (double)total / (mu * mu + kRelMseEps);  // relMSE of the mean
  ErrorBudget b = render(false);
  ASSERT_TRUE(b.noise_known);
  ASSERT_TRUE(std::isfinite(b.noise_rel_mse));
  std::printf("noise relMSE %.5g against sigma^2 / N / mu^2 = %.5g\n", b.noise_rel_mse, want);
  // 12 288 estimates of 7 degrees of freedom each: a relative standard error of about 0.5 %.
  EXPECT_NEAR(b.noise_rel_mse / want, 1.0, 0.03);
  ErrorBudget wrong = render(true);
  EXPECT_GT(std::fabs(wrong.noise_rel_mse / want - 1.0), 0.2) << "the check cannot see a wrong weighting";
}

}  // namespace quasar
