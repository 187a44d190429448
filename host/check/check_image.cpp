// The whole-image check: the path tracer renders --scene on the device and on
// the reference device (the first PoCL device other than the one checked;
// with another seed, so the two estimates are independent), and the images
// are compared block by block with z-scores from the pass-to-pass variance
// (check/block_compare.h), at the family-wise level 1e-3 of z_bound. When the
// device is the only PoCL device (or there is no PoCL), it is compared with
// itself under another seed, and the detail says so: that checks the
// statistics, not the device (POCL_DEVICES="basic pthread" gives PoCL two).
#include <cstdio>
#include <fstream>
#include <map>

#include "check/block_compare.h"
#include "check/check.h"
#include "render/film.h"
#include "scene/scene.h"

namespace quasar {

namespace {

std::string resolve_scene(const std::string& path) {
  if (std::ifstream(path).good()) return path;
  std::string in_source = std::string(QUASAR_SOURCE_DIR) + "/" + path;
  if (std::ifstream(in_source).good()) return in_source;
  return path;  // load_scene reports the missing file
}

struct ImageRun {
  PassSet set;
  long long bad = 0;
};

ImageRun render(const DeviceInfo& dev, const CheckOptions& opt, uint32_t seed, int passes) {
  RenderOptions ro;
  ro.method = Method::PathTrace;
  ro.seed = seed;
  ro.spp_per_pass = opt.spp / passes;
  ro.device = std::to_string(dev.index);
  ClContext ctx(dev);
  ImageRun r;
  r.set = render_pass_set(load_scene(resolve_scene(opt.scene)), ctx, ro, passes, opt.width, opt.height,
                          kLayerReflected, nullptr, &r.bad);
  return r;
}

}  // namespace

CheckResult check_image(const DeviceInfo& dev, const CheckOptions& opt) {
  CheckResult r;
  if (opt.spp < 2) {
    r.detail = "--spp must be at least 2: the z-test needs two passes";
    return r;
  }
  const int passes = std::min(16, opt.spp);
  const uint32_t seed = check_seed(opt.seed), ref_seed = seed + 1000;
  std::vector<DeviceInfo> devs = opt.all_devices.empty() ? list_devices() : opt.all_devices;
  // The reference: the first PoCL device other than this one (with PoCL the
  // only platform, POCL_DEVICES="basic pthread" gives two, compiled by
  // different drivers), else PoCL itself.
  const DeviceInfo* ref = nullptr;
  for (const DeviceInfo& d : devs)
    if (is_pocl(d) && (!ref || ref->index == dev.index)) ref = &d;
  const DeviceInfo& ref_dev = ref ? *ref : dev;
  const bool self = ref_dev.index == dev.index;

  ImageRun a = render(dev, opt, seed, passes);
  char key[600];
  std::snprintf(key, sizeof key, "%d|%s|%dx%d|%d|%u", ref_dev.index, opt.scene.c_str(), opt.width, opt.height,
                opt.spp, ref_seed);
  ImageRun b;
  PassSet* cached = nullptr;
  if (opt.image_cache) {
    auto it = opt.image_cache->renders.find(key);
    if (it != opt.image_cache->renders.end()) cached = &it->second;
  }
  if (cached) {
    b.set = *cached;
  } else {
    b = render(ref_dev, opt, ref_seed, passes);
    if (opt.image_cache && b.bad == 0) opt.image_cache->renders[key] = b.set;
  }
  const long long nonfinite = count_non_finite(a.set) + count_non_finite(b.set);
  BlockComparison c = compare_blocks(a.set, b.set, 8);
  const double bound = z_bound(c.blocks);
  r.passed = a.bad == 0 && b.bad == 0 && nonfinite == 0 && c.blocks > 0 && c.max_abs_z < bound;
  char s[600];
  std::snprintf(s, sizeof s, "%s %dx%d, %d spp in %d passes, seed %u vs %s seed %u: %d blocks of 8x8, max |z| %.2f "
                "(bound %.2f), mean ratio %.4f, relMSE %.2g (noise %.2g)",
                opt.scene.c_str(), opt.width, opt.height, opt.spp, passes, seed,
                self ? (ref ? "ITSELF (PoCL is the only reference)" : "ITSELF (no PoCL device present)")
                     : ("PoCL " + ref_dev.name).c_str(),
                ref_seed, c.blocks, c.max_abs_z, bound, c.mean_ratio, c.rel_mse, c.noise_rel_mse);
  r.detail = s;
  if (a.bad || b.bad || nonfinite)
    r.detail += "; non-finite samples: " + std::to_string(a.bad) + " device, " + std::to_string(b.bad) +
                " reference, " + std::to_string(nonfinite) + " NaN/Inf pixels";
  if (!r.passed) r.detail += "; worst blocks" + c.worst;
  r.log = "    device render " + std::to_string(a.set.seconds) + " s, reference " + std::to_string(b.set.seconds) +
          " s" + (cached ? " (cached)" : "") + "\n";
  return r;
}

}  // namespace quasar
