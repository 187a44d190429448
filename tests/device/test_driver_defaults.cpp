// Driver settings quasar chooses before the first OpenCL call (host/cl/runtime.cpp,
// docs/performance.md "Cold builds"): PoCL keeps the generic work-group function
// it built for the program cache, unless the user chose otherwise.
#include <cstdlib>
#include <string>

#include "device_harness.h"

namespace quasar {

TEST(DriverDefaults, PoclUsesTheGenericWorkGroupFunction) {
  ::unsetenv("POCL_WORK_GROUP_SPECIALIZATION");
  list_devices();
  const char* v = std::getenv("POCL_WORK_GROUP_SPECIALIZATION");
  ASSERT_NE(v, nullptr);
  EXPECT_EQ(std::string(v), "0");
}

TEST(DriverDefaults, TheUsersSettingIsKept) {
  ::setenv("POCL_WORK_GROUP_SPECIALIZATION", "1", 1);
  list_devices();
  EXPECT_EQ(std::string(std::getenv("POCL_WORK_GROUP_SPECIALIZATION")), "1");
}

}  // namespace quasar
