// The list of checks, running them, and the table check-devices prints.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "check/check.h"

namespace quasar {

uint32_t check_seed(uint32_t fallback) {
  const char* s = std::getenv("QUASAR_TEST_SEED");
  return s ? (uint32_t)std::strtoul(s, nullptr, 10) : fallback;
}

bool is_pocl(const DeviceInfo& dev) {
  auto has = [](const std::string& s, const char* w) { return s.find(w) != std::string::npos; };
  return has(dev.platform_name, "Portable Computing Language") || has(dev.platform_name, "PoCL") ||
         has(dev.platform_version, "PoCL") || has(dev.platform_version, "pocl");
}

const std::vector<DeviceCheck>& device_checks() {
  static const std::vector<DeviceCheck> checks = {
      {"struct layouts", check_layout},
      {"rng streams", check_rng},
      {"bvh hits", [](const DeviceInfo& d, const CheckOptions& o) { return check_bvh(d, o, false); }},
      {"bvh hits fast-math", [](const DeviceInfo& d, const CheckOptions& o) { return check_bvh(d, o, true); }},
      {"kd-tree sets", [](const DeviceInfo& d, const CheckOptions& o) { return check_kdtree(d, o, false); }},
      {"kd-tree sets fast-math", [](const DeviceInfo& d, const CheckOptions& o) { return check_kdtree(d, o, true); }},
      {"float + - * / sqrt", check_float_arithmetic},
      {"shared maths + - *", check_shared_maths},
      {"shared maths / sqrt", check_shared_maths_div_sqrt},
      {"transcendentals", check_transcendentals},
      {"path walk", check_walk},
      {"path-traced image", check_image},
  };
  return checks;
}

CheckResult run_check(const char* name, const DeviceInfo& dev,
                      const std::function<CheckResult(const DeviceInfo&, const CheckOptions&)>& fn,
                      const CheckOptions& opt) {
  auto t0 = std::chrono::steady_clock::now();
  CheckResult r;
  try {
    r = fn(dev, opt);
  } catch (const std::exception& e) {
    r = CheckResult{};
    r.passed = false;
    r.detail = std::string("error: ") + e.what();
  }
  r.name = name;
  r.device = dev.name;
  r.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::vector<CheckResult> run_device_checks(const DeviceInfo& dev, const CheckOptions& opt) {
  std::vector<CheckResult> out;
  for (const DeviceCheck& c : device_checks()) {
    if (!opt.images && std::string(c.name) == "path-traced image") continue;
    out.push_back(run_check(c.name, dev, c.run, opt));
  }
  return out;
}

std::string format_check_table(const std::vector<CheckResult>& results, bool verbose) {
  size_t wn = 5, wd = 6;
  for (const CheckResult& r : results) wn = std::max(wn, r.name.size()), wd = std::max(wd, r.device.size());
  std::string s;
  char line[512];
  std::snprintf(line, sizeof line, "%-*s  %-*s  %-6s  %9s  %s\n", (int)wn, "check", (int)wd, "device", "result",
                "time", "detail");
  s += line;
  s += std::string(wn + wd + 30, '-') + "\n";
  for (const CheckResult& r : results) {
    const char* res = !r.passed ? "FAIL" : (r.skipped ? "skip" : "ok");
    std::snprintf(line, sizeof line, "%-*s  %-*s  %-6s  %7.0f ms  ", (int)wn, r.name.c_str(), (int)wd,
                  r.device.c_str(), res, r.ms);
    s += line + r.detail + "\n";
    if (verbose && !r.log.empty()) s += r.log + (r.log.back() == '\n' ? "" : "\n");
  }
  return s;
}

}  // namespace quasar
