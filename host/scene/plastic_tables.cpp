// plastic_tables.cpp: the coat tables of plastic materials (plastic_tables.h).
#include "scene/plastic_tables.h"

#include <algorithm>
#include <cmath>

#include "kernels/shared/fresnel.h"
#include "kernels/shared/microfacet.h"

namespace quasar {

double fresnel_diffuse_reflectance_fit(double eta) {
  if (eta < 1.0) return -1.4399 * eta * eta + 0.7099 * eta + 0.6681 + 0.0636 / eta;
  const double x = 1.0 / eta;
  return 0.919317 + x * (-3.4793 + x * (6.75335 + x * (-7.80989 + x * (4.98554 + x * -1.36881))));
}

namespace {

// The mean of f(wi, m) over the visible normals m of wi at cos theta = mu
// (GGX, roughness alpha), by the midpoint rule on an n x n grid of the
// sampler's unit square (microfacet.h).
template <class F>
double visible_normal_mean(double alpha, double mu, int n, F f) {
  const float a = std::max((float)alpha, GGX_ALPHA_MIN);
  const float c = (float)mu;
  const vec3 wi = v3(std::sqrt(std::max(0.0f, (1.0f - c) * (1.0f + c))), 0.0f, c);
  double sum = 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) sum += f(wi, ggx_sample_visible(wi, a, a, (i + 0.5f) / n, (j + 0.5f) / n), a);
  return sum / (double(n) * n);
}

}  // namespace

double rough_reflectance(double alpha, double eta, double mu, int n) {
  // fresnel_dielectric takes the indices of both sides: 1 on wi's, eta beyond
  // (eta < 1: wi inside a coat of index 1 / eta, with total internal reflection).
  return visible_normal_mean(alpha, mu, n, [eta](vec3 wi, vec3 m, float a) {
    vec3 wo = reflect_about(wi, m);
    if (!(wo.z > 0.0f)) return 0.0;
    float ct;
    return (double)fresnel_dielectric(vdot(wi, m), 1.0f, (float)eta, &ct) * ggx_g1(wo, m, a, a);
  });
}

// The coat's directional transmittance from outside at cos mu: the light a
// GGX dielectric interface refracts (1 - F at the visible normal) and lets
// through its masking on the far side, G1(wt, m). Not 1 - rough_reflectance:
// single-scattering GGX loses energy (more at grazing angles and large alpha),
// and Mitsuba 3's roughplastic tables this transmittance, not that complement
// (its eval_transmittance). Measured: with the complement, the white furnace
// of alpha 0.5 read 0.62-0.64 against Mitsuba's 0.54-0.39 (0 to 89 degrees).
double rough_transmittance(double alpha, double eta, double mu, int n) {
  return visible_normal_mean(alpha, mu, n, [eta](vec3 wi, vec3 m, float a) {
    const float ci = vdot(wi, m);
    float ct;
    const double F = fresnel_dielectric(ci, 1.0f, (float)eta, &ct);
    if (!(F < 1.0)) return 0.0;  // total internal reflection (eta < 1)
    // The refracted direction: -wi / eta + (ci / eta - ct) m.
    const float inv = 1.0f / (float)eta;
    vec3 wt = vadd(vscale(wi, -inv), vscale(m, ci * inv - ct));
    if (!(wt.z < 0.0f)) return 0.0;
    return (1.0 - F) * ggx_g1(wt, m, a, a);
  });
}

void rough_plastic_tables(double alpha, double eta, float t[PLASTIC_TABLE_RES], float* fdr_int) {
  double internal = 0.0;
  for (int i = 0; i < PLASTIC_TABLE_RES; ++i) {
    const double mu = std::max(1e-6, double(i) / (PLASTIC_TABLE_RES - 1));
    t[i] = float(rough_transmittance(alpha, eta, mu, 128));
    internal += rough_reflectance(alpha, 1.0 / eta, mu, 128) * mu;
  }
  *fdr_int = float(2.0 * internal / PLASTIC_TABLE_RES);
}

}  // namespace quasar
