// The shared generator on the host: uniformity, independence of streams, range.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <set>
#include <vector>

#include "kernels/shared/rng.h"

TEST(Rng, UniformMeanAndVariance) {
  Rng r = rng_make(42u, 0u, 0u, RNG_DOMAIN_TEST);
  const int n = 1 << 20;
  double s = 0, s2 = 0;
  for (int i = 0; i < n; ++i) {
    double u = rng_u01(&r);
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    s += u;
    s2 += u * u;
  }
  double mean = s / n, var = s2 / n - mean * mean;
  // z-tests: sd of the mean is sqrt(1/12 / n); of the variance about sqrt(1/180 / n).
  EXPECT_LT(std::fabs(mean - 0.5) / std::sqrt(1.0 / 12.0 / n), 4.0);
  EXPECT_LT(std::fabs(var - 1.0 / 12.0) / std::sqrt(1.0 / 180.0 / n), 4.0);
}

TEST(Rng, StreamsDiffer) {
  std::set<uint32_t> firsts;
  for (uint32_t idx = 0; idx < 1000; ++idx)
    for (uint32_t dom : {RNG_DOMAIN_CAMERA, RNG_DOMAIN_PHOTON}) {
      Rng r = rng_make(1u, 0u, idx, dom);
      firsts.insert(rng_u32(&r));
    }
  EXPECT_EQ(firsts.size(), 2000u);  // 2000 draws of 32 bits: a collision has probability ~5e-4
}

// ---- Quasi-Monte Carlo camera samples (rng_qmc_start) ----------------------

namespace {

// Dimension `dim` of sample k of a pass under scramble `seed`, as the path
// tracer draws it (1D draws, dimension after dimension).
std::vector<float> qmc_draws(uint32_t seed, uint32_t k, int dims) {
  Rng r = rng_make(7u, 0u, 0u, RNG_DOMAIN_CAMERA);
  rng_qmc_start(&r, k, seed);
  std::vector<float> v;
  for (int d = 0; d < dims; ++d) v.push_back(rng_u01(&r));
  return v;
}

// The Sobol second dimension by its definition (directions v_0 = 2^31,
// v_{j+1} = v_j ^ v_j >> 1), for the bit-parallel form's check.
uint32_t sobol_dim1_by_directions(uint32_t i) {
  uint32_t v = 0x80000000u, r = 0;
  for (int j = 0; j < 16; ++j, v ^= v >> 1)
    if ((i >> j) & 1u) r ^= v;
  return r;
}

}  // namespace

TEST(RngQmc, SobolSecondDimensionMatchesItsDirections) {
  for (uint32_t i = 0; i < 65536; ++i)
    ASSERT_EQ(rng_reverse_bits(rng_sobol_dim1_reversed(i)), sobol_dim1_by_directions(i)) << "index " << i;
}

// The 2^m samples of a pass are a (0, m, 2)-net in every dimension pair: for
// every split of m into a + b, each of the 2^a x 2^b boxes holds one sample.
// (With the pairs' index shuffles and scrambles, for many pixels' seeds.)
TEST(RngQmc, EachDimensionPairOfAPassIsANet) {
  const int dims = RNG_QMC_DIMS;
  ASSERT_GE(dims, 2);
  for (int m : {2, 4, 6}) {
    const int n = 1 << m;
    for (uint32_t px = 0; px < 50; ++px) {
      const uint32_t seed = rng_qmc_seed(3u, 1u, px, RNG_DOMAIN_CAMERA);
      std::vector<std::vector<float>> s;
      for (int k = 0; k < n; ++k) s.push_back(qmc_draws(seed, (uint32_t)k, dims));
      for (int d = 0; d + 1 < dims; d += 2)
        for (int a = 0; a <= m; ++a) {
          std::vector<int> count((size_t)n, 0);
          for (int k = 0; k < n; ++k) {
            const int x = (int)(s[k][d] * (1 << a)), y = (int)(s[k][d + 1] * (1 << (m - a)));
            ++count[(size_t)(x * (1 << (m - a)) + y)];
          }
          for (int c : count) ASSERT_EQ(c, 1) << "m " << m << " pixel " << px << " dims " << d << "," << d + 1 << " a " << a;
        }
    }
  }
}

// Each sample is uniform in [0, 1)^d over the scrambles (the estimate is
// unbiased): over many pixels' seeds, sample by sample, each dimension's
// mean and variance, and the mean of (2 u_0)(2 u_2) (two pairs: 1 if they
// are independent).
TEST(RngQmc, SamplesAreUniformOverScrambles) {
  const int dims = RNG_QMC_DIMS, seeds = 20000;
  for (uint32_t k : {0u, 1u, 5u, 15u}) {
    std::vector<double> s((size_t)dims, 0.0), s2((size_t)dims, 0.0);
    double prod_pairs = 0, prod_pairs2 = 0;
    for (int i = 0; i < seeds; ++i) {
      const std::vector<float> v = qmc_draws(rng_qmc_seed(11u, (uint32_t)i, 9u, RNG_DOMAIN_CAMERA), k, dims);
      for (int d = 0; d < dims; ++d) {
        ASSERT_GE(v[d], 0.0f);
        ASSERT_LT(v[d], 1.0f);
        s[d] += v[d];
        s2[d] += (double)v[d] * v[d];
      }
      const double p = 4.0 * v[0] * v[2];
      prod_pairs += p;
      prod_pairs2 += p * p;
    }
    for (int d = 0; d < dims; ++d) {
      const double mean = s[d] / seeds, var = s2[d] / seeds - mean * mean;
      EXPECT_LT(std::fabs(mean - 0.5) / std::sqrt(1.0 / 12.0 / seeds), 4.5) << "k " << k << " dim " << d;
      EXPECT_LT(std::fabs(var - 1.0 / 12.0) / std::sqrt(1.0 / 180.0 / seeds), 4.5) << "k " << k << " dim " << d;
    }
    const double pm = prod_pairs / seeds, psd = std::sqrt((prod_pairs2 / seeds - pm * pm) / seeds);
    EXPECT_LT(std::fabs(pm - 1.0) / psd, 4.5) << "k " << k;
  }
}

// What it is for: the 16-sample estimate of a smooth 2D integral (x y over
// the unit square, 1/4) by one pass's first dimension pair has far less
// variance over scrambles than 16 independent Philox samples' (which is
// (1/9 - 1/16) / 16); unbiased within 4.5 standard errors.
TEST(RngQmc, APassEstimatesASmoothIntegralWithLessVariance) {
  const int reps = 20000, n = 16;
  double s = 0, s2 = 0;
  for (int i = 0; i < reps; ++i) {
    const uint32_t seed = rng_qmc_seed(5u, (uint32_t)i, 2u, RNG_DOMAIN_CAMERA);
    double est = 0;
    for (int k = 0; k < n; ++k) {
      const std::vector<float> v = qmc_draws(seed, (uint32_t)k, 2);
      est += (double)v[0] * v[1];
    }
    est /= n;
    s += est;
    s2 += est * est;
  }
  const double mean = s / reps, var = s2 / reps - mean * mean;
  const double var_mc = (1.0 / 9.0 - 1.0 / 16.0) / n;
  std::printf("  x y by 16 QMC samples: variance %.3g (independent samples: %.3g, ratio %.3g)\n", var, var_mc, var / var_mc);
  EXPECT_LT(std::fabs(mean - 0.25) / std::sqrt(var / reps), 4.5);
  EXPECT_LT(var, 0.1 * var_mc);
}

// The photon methods' camera paths and the path tracer's at the same seed,
// pass and pixel draw unrelated QMC numbers (a comparison of the two is not
// of correlated noise): over many pixels, the correlation of the two
// domains' first numbers is within 4.5 standard errors of 0 (it is 1 for
// one shared scramble), and no two scrambles are equal.
TEST(RngQmc, DomainsScrambleApart) {
  const int pixels = 20000;
  double s = 0, s2 = 0;
  int same = 0;
  for (int i = 0; i < pixels; ++i) {
    const uint32_t a = rng_qmc_seed(7u, 3u, (uint32_t)i, RNG_DOMAIN_CAMERA);
    const uint32_t b = rng_qmc_seed(7u, 3u, (uint32_t)i, RNG_DOMAIN_PHOTON_CAMERA);
    same += a == b;
    const double p = 12.0 * (qmc_draws(a, 0u, 1)[0] - 0.5) * (qmc_draws(b, 0u, 1)[0] - 0.5);
    s += p;
    s2 += p * p;
  }
  const double mean = s / pixels, sd = std::sqrt((s2 / pixels - mean * mean) / pixels);
  EXPECT_EQ(same, 0);
  EXPECT_LT(std::fabs(mean) / sd, 4.5) << "correlation " << mean;
}

// A stream that never starts QMC draws Philox alone, and rng_2d is two
// rng_u01 then (the photon tracer's streams).
TEST(RngQmc, WithoutQmcTheStreamIsPhilox) {
  Rng a = rng_make(9u, 2u, 77u, RNG_DOMAIN_CAMERA), b = a;
  for (int i = 0; i < 100; ++i) {
    float x, y;
    rng_2d(&a, &x, &y);
    EXPECT_EQ(x, rng_u01(&b));
    EXPECT_EQ(y, rng_u01(&b));
  }
}
