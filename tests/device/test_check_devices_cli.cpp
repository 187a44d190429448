// `quasar check-devices` itself, as a user runs it: the binary in
// QUASAR_BINARY_DIR runs every check on a device, prints the table and
// exits 0. Its own logic is in host/check/ (tested above, check by check);
// this test covers the command line, the table and the exit status.
#include <cstdio>
#include <string>

#include "device_harness.h"

namespace quasar {

// `env`: variable assignments for the command ("" for none).
static int run_binary(const std::string& args, std::string* out, const std::string& env = "") {
  std::string cmd = std::string("cd '") + QUASAR_SOURCE_DIR + "' && " + env + (env.empty() ? "" : " ") + "'" +
                    QUASAR_BINARY_DIR + "/quasar' " + args + " 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return -1;
  char buf[4096];
  while (size_t n = fread(buf, 1, sizeof buf, p)) out->append(buf, n);
  int st = pclose(p);
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

// PoCL's two CPU drivers: with PoCL the only OpenCL platform (CI), the
// whole-image check would compare PoCL with itself under another seed. With
// POCL_DEVICES="basic pthread" PoCL lists a `basic` and a `pthread` device;
// every check runs on the pthread device (the slow basic one only renders
// the reference image), whose image is compared with the basic device's.
constexpr const char* kTwoPoclDevices = "POCL_DEVICES='basic pthread'";

TEST(CheckDevicesCommand, RunsEveryCheckAndPasses) {
  std::string out;
  int rc = run_binary("check-devices --device pthread --spp 32", &out, kTwoPoclDevices);
  std::printf("%s", out.c_str());
  EXPECT_EQ(rc, 0) << out;
  for (const char* name : {"struct layouts", "rng streams", "bvh hits", "kd-tree sets", "float + - * / sqrt",
                           "shared maths + - *", "shared maths / sqrt", "transcendentals", "path-traced image"})
    EXPECT_NE(out.find(name), std::string::npos) << "the table lacks " << name;
  EXPECT_EQ(out.find("FAIL"), std::string::npos);
  EXPECT_EQ(out.find("ITSELF"), std::string::npos) << "the device's image was compared with itself";
  EXPECT_NE(out.find("vs PoCL basic"), std::string::npos) << "the image was not compared with PoCL's basic device";
}

TEST(CheckDevicesCommand, UnknownDeviceFails) {
  std::string out;
  EXPECT_NE(run_binary("check-devices --device no-such-device-xyz", &out), 0) << out;
}

}  // namespace quasar
