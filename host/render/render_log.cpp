#include "render/render_log.h"

#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

namespace quasar {

std::string pass_record_json(const PassRecord& r) {
  auto num = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  nlohmann::ordered_json j;
  j["type"] = "pass";
  j["pass"] = r.pass;
  j["spp"] = r.spp;
  j["samples_per_s"] = num(r.samples_per_s);
  j["photons_per_s"] = num(r.photons_per_s);
  j["rays_per_s"] = num(r.rays_per_s);
  j["elapsed_s"] = num(r.elapsed_s);
  j["eta_s"] = num(r.eta_s);
  j["radius"] = num(r.radius);
  j["photons_stored"] = r.photons_stored;
  j["noise_rel_mse"] = r.noise_rel_mse >= 0 ? num(r.noise_rel_mse) : nlohmann::json(nullptr);
  return j.dump();
}

std::string progress_line(const PassRecord& r) {
  char s[256];
  int n = std::snprintf(s, sizeof s, "pass %lld  %lld spp  %.3g samples/s", r.pass, r.spp, r.samples_per_s);
  if (r.photons_per_s > 0 && n > 0 && n < (int)sizeof s)
    n += std::snprintf(s + n, sizeof s - n, "  %.3g photons/s  %lld stored", r.photons_per_s, r.photons_stored);
  if (r.noise_rel_mse >= 0 && n > 0 && n < (int)sizeof s)
    n += std::snprintf(s + n, sizeof s - n, "  noise relMSE %.2e", r.noise_rel_mse);
  if (n > 0 && n < (int)sizeof s) std::snprintf(s + n, sizeof s - n, "  elapsed %.1f s  ETA %.1f s", r.elapsed_s, r.eta_s);
  return s;
}

}  // namespace quasar
