// The block z-test of the render tests (check/block_compare.h): a NaN or Inf
// in either image fails it, it does not drop out; a block whose passes all
// agree reads its float rounding as noise, not as an infinite z.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "check/block_compare.h"

namespace quasar {
namespace {

PassSet constant_passes(float v, int passes) {
  PassSet s;
  s.w = s.h = 8;
  for (int p = 0; p < passes; ++p) s.passes.emplace_back(size_t(8 * 8 * 3), v);
  return s;
}

TEST(BlockCompare, NonFiniteFails) {
  PassSet a = constant_passes(1.0f, 4), b = constant_passes(1.0f, 4);
  for (float bad : {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity()}) {
    PassSet x = a;
    x.passes[2][5] = bad;
    EXPECT_FALSE(compare_blocks(x, b, 4).max_abs_z < 1e30) << bad << " in the image under test";
    EXPECT_FALSE(compare_blocks(a, x, 4).max_abs_z < 1e30) << bad << " in the reference";
  }
}

TEST(BlockCompare, ZeroVarianceReadsRoundingAsNoise) {
  PassSet a = constant_passes(1.0f, 4), b = constant_passes(1.0f + 2e-7f, 4), c = constant_passes(1.01f, 4);
  EXPECT_LT(compare_blocks(a, b, 4).max_abs_z, 1.0);   // an ulp or two apart
  EXPECT_GT(compare_blocks(a, c, 4).max_abs_z, 1e3);   // 1 % apart stays a failure
}

}  // namespace
}  // namespace quasar
