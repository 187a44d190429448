// features.cpp: the feature mask of a scene (kernels/shared/features.h).
#include "scene/features.h"

#include <stdexcept>

namespace quasar {

uint32_t scene_features(const std::vector<Material>& materials, const std::vector<Light>& lights) {
  uint32_t f = 0;
  for (const Material& m : materials) {
    if (m.tex_kind == TEX_CHECKER) f |= FEAT_CHECKER;
    if (m.tex_kind == TEX_IMAGE) f |= FEAT_TEXTURE_IMAGE;
    if (m.ks[0] > 0.0f || m.ks[1] > 0.0f || m.ks[2] > 0.0f) f |= FEAT_LOBE;
    if (m.spec_kind == SPEC_MIRROR) f |= FEAT_MIRROR;
    if (m.spec_kind == SPEC_DIELECTRIC || m.spec_kind == SPEC_THIN_DIELECTRIC) f |= FEAT_DIELECTRIC;
    if (m.qs_mask != 0) f |= FEAT_QS;
    if (m.mf_kind != MF_NONE) f |= FEAT_MICROFACET;
  }
  for (const Light& l : lights) {
    if (l.kind == LIGHT_POINT) f |= FEAT_POINT_LIGHT;
    if (l.kind == LIGHT_DIRECTIONAL) f |= FEAT_DIRECTIONAL_LIGHT;
    if (l.kind == LIGHT_SPOT) f |= FEAT_SPOT_LIGHT;
    if (l.kind == LIGHT_ENVIRONMENT) f |= FEAT_ENVIRONMENT_LIGHT;
    if (l.kind == LIGHT_SPHERE || l.kind == LIGHT_DISK) f |= FEAT_ANALYTIC;
  }
  return f;
}

namespace {

struct FeatureName {
  uint32_t bit;
  const char* name;
};
const FeatureName kNames[] = {
    {FEAT_CHECKER, "checker"},       {FEAT_TEXTURE_IMAGE, "texture"},         {FEAT_LOBE, "lobe"},
    {FEAT_MIRROR, "mirror"},         {FEAT_DIELECTRIC, "dielectric"},         {FEAT_POINT_LIGHT, "point"},
    {FEAT_DIRECTIONAL_LIGHT, "directional"}, {FEAT_QS, "qs"},                 {FEAT_MEDIA, "media"},
    {FEAT_SENSORS, "sensors"},       {FEAT_MICROFACET, "microfacet"},         {FEAT_SPOT_LIGHT, "spot"},
    {FEAT_ENVIRONMENT_LIGHT, "environment"}, {FEAT_ANALYTIC, "analytic"},
};

}  // namespace

std::string feature_names(uint32_t mask) {
  std::string s;
  for (const auto& n : kNames) {
    if (mask & n.bit) {
      if (!s.empty()) s += '|';
      s += n.name;
    }
  }
  return s.empty() ? "none" : s;
}

uint32_t parse_feature_names(const std::string& list) {
  uint32_t mask = 0;
  size_t at = 0;
  while (at <= list.size()) {
    size_t end = list.find_first_of("|,", at);
    if (end == std::string::npos) end = list.size();
    const std::string word = list.substr(at, end - at);
    at = end + 1;
    if (word.empty() || word == "none") continue;
    bool known = false;
    for (const FeatureName& n : kNames)
      if (word == n.name) {
        mask |= n.bit;
        known = true;
      }
    if (!known) {
      std::string all;
      for (const FeatureName& n : kNames) all += std::string(all.empty() ? "" : ", ") + n.name;
      throw std::invalid_argument("unknown feature '" + word + "' (known: " + all + ")");
    }
  }
  return mask;
}

}  // namespace quasar
