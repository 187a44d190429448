// kernels/walk_test.cl on every OpenCL device against the host build of
// kernels/shared/path_walk.h: camera and photon paths stepped through small
// scenes, every step bit-identical up to the first rounding difference of a
// transcendental built-in (host/check/check_walk.cpp; also run by
// `quasar check-devices`).
#include "check/check.h"
#include "device_harness.h"

namespace quasar {

TEST(WalkDevice, EveryStepMatchesHostUpToTranscendentals) {
  FOR_EACH_DEVICE(d) {
    CheckResult r = run_check("path walk", d, check_walk, CheckOptions{});
    std::printf("  %s on %s: %s\n%s", r.name.c_str(), d.name.c_str(), r.detail.c_str(), r.log.c_str());
    EXPECT_TRUE(r.passed) << r.name << " on " << d.name << ": " << r.detail;
  }
}

}  // namespace quasar
