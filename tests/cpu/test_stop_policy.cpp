// StopPolicy::expects_pass_after (render/stop_policy.h): the photon pipeline
// traces the next pass's photons during a pass only when that pass is
// expected to run. With --spp that is exact; with --time it mirrors
// stop_before's rule (a pass that would end more than half a pass past the
// budget is not started) once a pass's length is known; a pending signal
// says no.
#include <gtest/gtest.h>

#include "render/renderer.h"
#include "render/stop_policy.h"

namespace quasar {
namespace {

TEST(StopPolicy, ExpectsThePassAfterBySamples) {
  RenderOptions o;
  o.spp = 8;
  o.spp_per_pass = 2;  // 4 passes
  StopPolicy p(o, 0);
  for (long long k = 0; k < 4; ++k) {
    EXPECT_FALSE(p.stop_before(k, 0.0, [] {})) << k;
    EXPECT_EQ(p.expects_pass_after(k, 0.0), k < 3) << k;
  }
  EXPECT_TRUE(p.stop_before(4, 0.0, [] {}));
  // A resumed render with 4 of the 8 samples done has 2 passes left.
  StopPolicy resumed(o, 4);
  EXPECT_TRUE(resumed.expects_pass_after(0, 0.0));
  EXPECT_FALSE(resumed.expects_pass_after(1, 0.0));
}

TEST(StopPolicy, ExpectsThePassAfterByTime) {
  RenderOptions o;
  o.time_s = 10.0;
  StopPolicy p(o, 0);
  EXPECT_FALSE(p.expects_pass_after(0, 0.0)) << "the first pass's length is not known yet";
  p.after_pass(2.0, 1, -1.0);
  // Pass 1 starting at 2 s ends near 4 s; pass 2 would then start (4 + 1 < 10).
  EXPECT_TRUE(p.expects_pass_after(1, 2.0));
  EXPECT_FALSE(p.stop_before(1, 2.0, [] {}));
  // Pass 3 starting at 7.1 s ends near 9.1 s, where stop_before refuses pass 4 (9.1 + 1 >= 10);
  // starting at 6.9 s it ends near 8.9 s, and pass 4 runs (8.9 + 1 < 10).
  EXPECT_FALSE(p.expects_pass_after(3, 7.1));
  EXPECT_TRUE(p.stop_before(4, 9.1, [] {}));
  EXPECT_TRUE(p.expects_pass_after(3, 6.9));
  EXPECT_FALSE(p.stop_before(4, 8.9, [] {}));
  // A signal pending: the loop stops after the pass in flight.
  g_interrupt_signal.store(2);
  EXPECT_FALSE(p.expects_pass_after(1, 2.0));
  g_interrupt_signal.store(0);
}

}  // namespace
}  // namespace quasar
