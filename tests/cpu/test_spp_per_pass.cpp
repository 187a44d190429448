// The camera samples of a pass when the user gives none (render_job.h,
// default_spp_per_pass): the path tracer takes up to 64 with --spp and up to
// 16 with --time (its QMC samples of a pass stratify, the more the better),
// fewer for a film where a pass would exceed 2^22 samples, at most an eighth
// of --spp (the error budget needs passes) and a divisor of it (the render
// takes exactly the samples asked for); the photon methods take one.
#include <gtest/gtest.h>

#include "render/render_job.h"

namespace quasar {
namespace {

RenderOptions opts(Method m, int spp) {
  RenderOptions o;
  o.method = m;
  o.spp = spp;
  return o;
}

TEST(SppPerPass, PathTracerDefault) {
  const long long cornell = 256 * 256;
  EXPECT_EQ(default_spp_per_pass(opts(Method::PathTrace, 1024), cornell), 64);
  EXPECT_EQ(default_spp_per_pass(opts(Method::PathTrace, 512), cornell), 64);
  EXPECT_EQ(default_spp_per_pass(opts(Method::PathTrace, 256), cornell), 32);  // 8 passes
  EXPECT_EQ(default_spp_per_pass(opts(Method::PathTrace, 0), cornell), 16);  // --time: passes not known
  EXPECT_EQ(default_spp_per_pass(opts(Method::PathTrace, 4096), 64 * 64), 64);
  EXPECT_EQ(default_spp_per_pass(opts(Method::PathTrace, 16), cornell), 2);  // the scene default: 8 passes
  EXPECT_EQ(default_spp_per_pass(opts(Method::PathTrace, 100), cornell), 10);
  EXPECT_EQ(default_spp_per_pass(opts(Method::PathTrace, 97), cornell), 1);  // a prime: every pass one sample
  EXPECT_EQ(default_spp_per_pass(opts(Method::PathTrace, 4), cornell), 1);
  // Large films: a pass stays at most 2^22 samples.
  EXPECT_EQ(default_spp_per_pass(opts(Method::PathTrace, 0), 1024 * 1024), 4);
  EXPECT_EQ(default_spp_per_pass(opts(Method::PathTrace, 0), 1920 * 1080), 2);
  EXPECT_EQ(default_spp_per_pass(opts(Method::PathTrace, 0), 8192 * 8192), 1);
  EXPECT_EQ(default_spp_per_pass(opts(Method::PathTrace, 4096), 512 * 512), 16);
  EXPECT_EQ(default_spp_per_pass(opts(Method::PathTrace, 4096), 1920 * 1080), 2);
  for (int spp : {1, 2, 3, 16, 24, 100, 1000, 4096})
    for (long long px : {64LL * 64, 256LL * 256, 1920LL * 1080}) {
      const int n = default_spp_per_pass(opts(Method::PathTrace, spp), px);
      EXPECT_GE(n, 1);
      EXPECT_EQ(spp % n, 0) << spp << " spp, " << px << " pixels";
      EXPECT_LE((long long)n * px, std::max(px, 1LL << 22));
      if (spp >= 8) EXPECT_GE(spp / n, 8) << spp << " spp";
    }
}

// With --time the pass doubles after the first while the budget left holds
// eight of the larger passes, up to the cap.
TEST(SppPerPass, TimeBudgetGrowsThePass) {
  EXPECT_EQ(grown_spp_per_pass(16, 1.0, 100.0, 64), 64);  // 8 passes of 64 take 32 s
  EXPECT_EQ(grown_spp_per_pass(16, 1.0, 31.9, 64), 32);   // of 32 they take 16 s
  EXPECT_EQ(grown_spp_per_pass(16, 1.0, 15.9, 64), 16);
  EXPECT_EQ(grown_spp_per_pass(16, 1.0, 1e9, 32), 32);    // the film's cap
  EXPECT_EQ(grown_spp_per_pass(16, 1.0, 1e9, 16), 16);
  EXPECT_EQ(grown_spp_per_pass(16, 0.0, 100.0, 64), 16);  // no length measured
  EXPECT_EQ(grown_spp_per_pass(4, 0.5, 100.0, 64), 64);
}

TEST(SppPerPass, PhotonMethodsTakeOne) {
  for (Method m : {Method::Standard, Method::QuasiSpecular})
    for (int spp : {0, 16, 1024}) EXPECT_EQ(default_spp_per_pass(opts(m, spp), 256 * 256), 1);
}

}  // namespace
}  // namespace quasar
