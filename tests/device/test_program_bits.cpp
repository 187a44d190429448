// A program reads only the feature bits it declares (QUASAR_PROGRAM_BITS,
// kernels/shared/features.h): the host builds it with the scene's mask ANDed
// with those bits, so a QF_ macro of any other bit must not compile, in a
// preprocessor condition or in code. The path tracer's kernels declare
// FEAT_PATH_TRACER_BITS, which leaves out the mirror bit used here.
#include <string>

#include "cl/kernel_sources.h"
#include "device_harness.h"

namespace quasar::test {

static bool program_builds(ClContext& cl, const std::string& body, std::string* log) {
  const std::string src = "#define QUASAR_PROGRAM_BITS FEAT_PATH_TRACER_BITS\n" +
                          expand_kernel_source("shared/features.h") + "\n" + body;
  cl::Program p(cl.context(), src);
  try {
    p.build("-DQUASAR_FEATURES=0x3dffu");
    return true;
  } catch (const cl::BuildError& e) {
    for (const auto& entry : e.getBuildLog()) *log += entry.second;
    return false;
  }
}

TEST(ProgramBits, AProgramCannotReadABitOutsideItsOwn) {
  FOR_EACH_DEVICE(dev) {
    ClContext cl(dev);
    struct Case {
      const char* body;
      bool builds;
    };
    const Case cases[] = {
        {"#if QF_CHECKER\n#endif\n__kernel void k(__global int* o) { o[0] = 1; }", true},
        {"__kernel void k(__global int* o) { if (QF_CHECKER) o[0] = 1; }", true},
        {"#if QF_MIRROR\n#endif\n__kernel void k(__global int* o) { o[0] = 1; }", false},
        {"__kernel void k(__global int* o) { if (QF_MIRROR) o[0] = 1; }", false},
    };
    for (const Case& c : cases) {
      std::string log;
      EXPECT_EQ(program_builds(cl, c.body, &log), c.builds) << dev.name << ": " << c.body << "\n" << log;
      if (!c.builds) EXPECT_NE(log.find("QF_MIRROR_is_not_a_bit_of_this_program"), std::string::npos) << log;
    }
  }
}

}  // namespace quasar::test
