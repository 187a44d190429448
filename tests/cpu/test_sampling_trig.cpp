// sampling.h's sine and cosine without range reduction (sincos_quarter,
// sincos_turn) and the concentric disc map built on them, against double
// precision: every azimuth sampler of the kernels (cosine hemisphere, sphere,
// cone, Phong lobe, Henyey-Greenstein, GGX visible normals, sphere lights)
// takes its sine and cosine from these.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>

#include "kernels/shared/sampling.h"

namespace quasar {
namespace {

float from_bits(uint32_t b) {
  float f;
  std::memcpy(&f, &b, sizeof f);
  return f;
}

// Every float u in [0, 1) with the top 24 bits a rng_u01 draw can take (all
// 2^24 of them), and 1 itself: sin and cos of 2 pi u within 2.5e-7 of the
// double-precision values (OpenCL 1.2's sin and cos allow 4 ulp, 2.4e-7 near
// 1), and s^2 + c^2 within 5e-7 of 1.
TEST(SamplingTrig, TurnMatchesDoublePrecisionOnEveryDraw) {
  double worst_s = 0.0, worst_c = 0.0, worst_norm = 0.0;
  for (uint32_t i = 0; i <= (1u << 24); ++i) {
    const float u = (float)i * (1.0f / 16777216.0f);
    float s, c;
    sincos_turn(u, &s, &c);
    ASSERT_TRUE(std::isfinite(s) && std::isfinite(c)) << "u = " << u;  // std::max would skip a NaN
    const double a = 2.0 * M_PI * (double)u;
    worst_s = std::max(worst_s, std::fabs((double)s - std::sin(a)));
    worst_c = std::max(worst_c, std::fabs((double)c - std::cos(a)));
    worst_norm = std::max(worst_norm, std::fabs((double)s * s + (double)c * c - 1.0));
  }
  std::printf("sincos_turn over 2^24 + 1 draws: |ds| %.3g, |dc| %.3g, |s^2 + c^2 - 1| %.3g\n", worst_s, worst_c,
              worst_norm);
  EXPECT_LT(worst_s, 2.5e-7);
  EXPECT_LT(worst_c, 2.5e-7);
  EXPECT_LT(worst_norm, 5e-7);
  // The quadrants' signs at their boundaries: exact values.
  const float quarter[5][2] = {{0.0f, 1.0f}, {1.0f, 0.0f}, {0.0f, -1.0f}, {-1.0f, 0.0f}, {0.0f, 1.0f}};
  for (int q = 0; q <= 4; ++q) {
    float s, c;
    sincos_turn(0.25f * (float)q, &s, &c);
    EXPECT_EQ(s, quarter[q][0]) << "u = " << 0.25 * q;
    EXPECT_EQ(c, quarter[q][1]) << "u = " << 0.25 * q;
  }
}

// sincos_quarter on every float in [-pi/4, pi/4] of a grid of 2^20, and at the
// smallest arguments (sin x = x exactly, cos x = 1).
TEST(SamplingTrig, QuarterMatchesDoublePrecision) {
  const float lim = 0.25f * (float)M_PI;
  double worst = 0.0;
  for (int i = -(1 << 19); i <= (1 << 19); ++i) {
    const float x = lim * (float)i / (float)(1 << 19);
    float s, c;
    sincos_quarter(x, &s, &c);
    ASSERT_TRUE(std::isfinite(s) && std::isfinite(c)) << "x = " << x;
    worst = std::max({worst, std::fabs((double)s - std::sin((double)x)), std::fabs((double)c - std::cos((double)x))});
  }
  EXPECT_LT(worst, 1.5e-7);
  for (float x : {1e-30f, from_bits(1u), -3e-8f}) {
    float s, c;
    sincos_quarter(x, &s, &c);
    EXPECT_EQ(s, x);
    EXPECT_EQ(c, 1.0f);
  }
}

// The concentric map: the point (r c, r s) is the Shirley-Chiu point computed
// in double precision (angle pi/4 b/a or pi/2 - pi/4 a/b, radius a or b), on
// a 1025 x 1025 grid of the square including its edges, diagonals and centre;
// r in [0, 1], (c, s) a unit vector.
TEST(SamplingTrig, ConcentricDiscMatchesShirleyChiu) {
  double worst = 0.0;
  for (int i = 0; i <= 1024; ++i)
    for (int j = 0; j <= 1024; ++j) {
      const float u0 = std::min((float)i / 1024.0f, 1.0f - 1.0f / 16777216.0f);
      const float u1 = std::min((float)j / 1024.0f, 1.0f - 1.0f / 16777216.0f);
      float r, c, s;
      sample_concentric_disc_polar(u0, u1, &r, &c, &s);
      ASSERT_TRUE(std::isfinite(r) && std::isfinite(c) && std::isfinite(s)) << u0 << ", " << u1;
      ASSERT_GE(r, 0.0f);
      ASSERT_LE(r, 1.0f);
      ASSERT_NEAR((double)c * c + (double)s * s, 1.0, 5e-7);
      const double a = 2.0 * u0 - 1.0, b = 2.0 * u1 - 1.0;
      double x = 0.0, y = 0.0;
      if (a != 0.0 || b != 0.0) {
        const double rr = std::fabs(a) > std::fabs(b) ? a : b;
        const double phi = std::fabs(a) > std::fabs(b) ? M_PI / 4 * (b / a) : M_PI / 2 - M_PI / 4 * (a / b);
        x = rr * std::cos(phi);
        y = rr * std::sin(phi);
      }
      worst = std::max({worst, std::fabs(r * c - x), std::fabs(r * s - y)});
    }
  EXPECT_LT(worst, 3e-7);
}

}  // namespace
}  // namespace quasar
