// Cross-device consistency checks: every kernel-level comparison of a device
// against the host build of the shared headers, as plain functions returning
// a CheckResult, so that `quasar check-devices` and the gtest wrappers in
// tests/device run the same code (docs/devices.md lists what each checks and
// why its tolerance is what it is).
#pragma once
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "check/block_compare.h"
#include "cl/runtime.h"

namespace quasar {

struct CheckResult {
  std::string name, device;
  bool passed = false;
  bool skipped = false;  // not applicable to this device (says why in detail); counts as passed
  std::string detail;    // one line: what was compared and, on failure, the first differences
  std::string log;       // more lines (per-case statistics), printed by --verbose and by the tests
  double ms = 0.0;
};

// Reference renders of the whole-image check, kept for every device of a run.
struct ImageReferenceCache {
  std::map<std::string, PassSet> renders;  // key: device index, scene, size, spp, seed
};

struct CheckOptions {
  std::string scene = "scenes/cornell_box.json";  // for the whole-image comparison
  int spp = 64;                                   // samples per pixel of each image
  int width = 64, height = 64;
  uint32_t seed = 1;         // fixed; QUASAR_TEST_SEED overrides (check_seed)
  bool images = true;        // include the whole-image comparison
  // The devices the image of each device is compared with: the first PoCL
  // device among them is the reference (itself with another seed if it is the only one).
  std::vector<DeviceInfo> all_devices;
  std::shared_ptr<ImageReferenceCache> image_cache;
};

// `fallback`, or QUASAR_TEST_SEED when set (to reproduce a failure with another seed).
uint32_t check_seed(uint32_t fallback);

// The individual checks (one file each under host/check/).
CheckResult check_layout(const DeviceInfo& dev, const CheckOptions& opt);
CheckResult check_rng(const DeviceInfo& dev, const CheckOptions& opt);
CheckResult check_bvh(const DeviceInfo& dev, const CheckOptions& opt, bool fast_math);
CheckResult check_kdtree(const DeviceInfo& dev, const CheckOptions& opt, bool fast_math);
CheckResult check_float_arithmetic(const DeviceInfo& dev, const CheckOptions& opt);
CheckResult check_shared_maths(const DeviceInfo& dev, const CheckOptions& opt);
CheckResult check_shared_maths_div_sqrt(const DeviceInfo& dev, const CheckOptions& opt);
CheckResult check_transcendentals(const DeviceInfo& dev, const CheckOptions& opt);
CheckResult check_walk(const DeviceInfo& dev, const CheckOptions& opt);
CheckResult check_image(const DeviceInfo& dev, const CheckOptions& opt);

struct DeviceCheck {
  const char* name;
  std::function<CheckResult(const DeviceInfo&, const CheckOptions&)> run;
};
// Every check, in the order check-devices runs them.
const std::vector<DeviceCheck>& device_checks();

// Runs every check on `dev`; an exception inside a check (a build error, say)
// becomes a failed result carrying its message.
std::vector<CheckResult> run_device_checks(const DeviceInfo& dev, const CheckOptions& opt);

// Runs one check, timing it and turning an exception into a failure.
CheckResult run_check(const char* name, const DeviceInfo& dev,
                      const std::function<CheckResult(const DeviceInfo&, const CheckOptions&)>& fn,
                      const CheckOptions& opt);

// The table printed by check-devices: check, device, result, time, detail.
std::string format_check_table(const std::vector<CheckResult>& results, bool verbose);

// True when the device belongs to PoCL (the reference implementation).
bool is_pocl(const DeviceInfo& dev);

}  // namespace quasar
