/* fresnel.h: Fresnel reflectance of smooth boundaries for unpolarised light.
 *
 *   fresnel_dielectric  two real indices (Born and Wolf; pbrt-v3 eq. 8.2);
 *   fresnel_conductor   a conductor of complex relative index eta + i k,
 *                       seen from a dielectric (Born and Wolf 14.4; the form
 *                       of pbrt-v3's FrConductor and Mitsuba's
 *                       fresnel_conductor);
 *   fresnel_schlick     Schlick's approximation from the normal-incidence
 *                       reflectance f0 (glTF's metals; a "conductor" given by
 *                       "f0" in the scene file).
 * cos arguments are |cos| of the angle of incidence; sin^2 is formed as
 * (1 - c)(1 + c), accurate at grazing incidence. Every function returns a
 * value in [0, 1] for any finite input (tests/cpu/test_microfacet.cpp). */
#ifndef QUASAR_FRESNEL_H
#define QUASAR_FRESNEL_H
#include "qcompat.h"

/* Exact reflectance of a dielectric boundary: cos_i = |cos| of the incident
 * angle on the side with index eta_i, the other side eta_t. Returns 1 on total
 * internal reflection and writes cos_t = |cos| of the refracted angle (0 on
 * TIR). */
QFN float fresnel_dielectric(float cos_i, float eta_i, float eta_t, float* cos_t) {
  float c = clamp(cos_i, 0.0f, 1.0f);
  float eta = eta_i / eta_t;
  float sin2_t = eta * eta * ((1.0f - c) * (1.0f + c));
  if (sin2_t >= 1.0f) {
    *cos_t = 0.0f;
    return 1.0f;
  }
  float ct = sqrt(1.0f - sin2_t);
  *cos_t = ct;
  float rs = (eta_i * c - eta_t * ct) / (eta_i * c + eta_t * ct);
  float rp = (eta_t * c - eta_i * ct) / (eta_t * c + eta_i * ct);
  return 0.5f * (rs * rs + rp * rp);
}

/* Exact reflectance of a conductor, relative index eta + i k (k >= 0), for
 * one wavelength: with a^2 + b^2 = sqrt((eta^2 - k^2 - sin^2)^2 + 4 eta^2 k^2)
 * and a = sqrt((a^2 + b^2 + eta^2 - k^2 - sin^2) / 2),
 *   Rs = (a^2+b^2 + cos^2 - 2 a cos) / (a^2+b^2 + cos^2 + 2 a cos),
 *   Rp = Rs (cos^2 (a^2+b^2) + sin^4 - 2 a cos sin^2)
 *          / (cos^2 (a^2+b^2) + sin^4 + 2 a cos sin^2),
 * R = (Rs + Rp) / 2. k = 0 gives the dielectric value (eta > 1). */
QFN float fresnel_conductor1(float cos_i, float eta, float k) {
  float c = clamp(cos_i, 0.0f, 1.0f);
  float c2 = c * c, s2 = (1.0f - c) * (1.0f + c);
  float t0 = eta * eta - k * k - s2;
  float a2b2 = sqrt(qmax(0.0f, t0 * t0 + 4.0f * eta * eta * k * k));
  float a = sqrt(qmax(0.0f, 0.5f * (a2b2 + t0)));
  float t1 = a2b2 + c2, t2 = 2.0f * a * c;
  float rs = t1 + t2 > 0.0f ? (t1 - t2) / (t1 + t2) : 1.0f;
  float t3 = c2 * a2b2 + s2 * s2, t4 = t2 * s2;
  float rp = t3 + t4 > 0.0f ? rs * (t3 - t4) / (t3 + t4) : rs;
  return clamp(0.5f * (rs + rp), 0.0f, 1.0f);
}

QFN vec3 fresnel_conductor(float cos_i, vec3 eta, vec3 k) {
  return v3(fresnel_conductor1(cos_i, eta.x, k.x), fresnel_conductor1(cos_i, eta.y, k.y),
            fresnel_conductor1(cos_i, eta.z, k.z));
}

/* Schlick: F = f0 + (1 - f0) (1 - cos)^5. */
QFN vec3 fresnel_schlick(float cos_i, vec3 f0) {
  float m = 1.0f - clamp(cos_i, 0.0f, 1.0f);
  float m2 = m * m, m5 = m2 * m2 * m;
  return vadd(f0, vscale(vsub(v3s(1.0f), f0), m5));
}

#endif
