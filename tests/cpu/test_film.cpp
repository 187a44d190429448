// The film accumulates in double: 1e9 samples and more lose nothing, and a
// non-finite value is counted and kept out of the image.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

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

}  // namespace quasar
