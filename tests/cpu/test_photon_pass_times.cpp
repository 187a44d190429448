// --stats' photon-pass times (render/job_progress.h, PhotonTimeTotals): the
// first pass of a run, which allocates the host's buffers, apart from the
// sum of the later ones; passes without photons (the path tracer) count in
// neither.
#include <gtest/gtest.h>

#include "render/job_progress.h"

namespace quasar {
namespace {

PassStats photon_pass(double seconds, double order) {
  PassStats st;
  st.photons_emitted = 1000;
  st.seconds = seconds;
  st.photon_trace_s = 0.5 * seconds;
  st.photon_order_s = order;
  return st;
}

TEST(PhotonPassTimes, FirstPassApartFromTheLaterOnes) {
  PhotonTimeTotals t;
  PassStats none;  // a pass that traced no photons
  none.seconds = 9.0;
  t.add(none);
  t.add(photon_pass(5.0, 2.0));
  t.add(photon_pass(3.0, 0.25));
  t.add(none);
  t.add(photon_pass(4.0, 0.5));
  EXPECT_EQ(t.first.passes, 1);
  EXPECT_DOUBLE_EQ(t.first.pass, 5.0);
  EXPECT_DOUBLE_EQ(t.first.order, 2.0);
  EXPECT_EQ(t.later.passes, 2);
  EXPECT_DOUBLE_EQ(t.later.pass, 7.0);
  EXPECT_DOUBLE_EQ(t.later.trace, 3.5);
  EXPECT_DOUBLE_EQ(t.later.order, 0.75);
}

}  // namespace
}  // namespace quasar
