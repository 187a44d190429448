/* microfacet.h: the GGX (Trowbridge-Reitz) microfacet distribution, its
 * Smith shadowing-masking and its visible-normal sampling, isotropic or
 * anisotropic (alpha_x along the frame's t, alpha_y along b).
 *
 *   D(m)     = 1 / (pi ax ay ((mx/ax)^2 + (my/ay)^2 + mz^2)^2)   (mz > 0)
 *   G1(v, m) = 2 |vz| / (|vz| + sqrt(vz^2 + ax^2 vx^2 + ay^2 vy^2)),
 *              0 where v sees the back of m (v.m and vz of unlike sign)
 *   G(wo, wi, m) = G1(wo, m) G1(wi, m)
 * The masking-shadowing product is Smith's separable form, which is what
 * Mitsuba 3 uses (MicrofacetDistribution::G in
 * include/mitsuba/render/microfacet.h), so that scenes imported from Mitsuba
 * match it; the height-correlated form 1 / (1 + L(wo) + L(wi)) differs from it
 * by a few per cent at alpha near 1. G1 is written without tan^2 so that it is
 * 0, not NaN, at vz = 0.
 *
 * Sampling: the distribution of visible normals D_v(m) = G1(v, m) max(0, v.m)
 * D(m) / vz, by Heitz's exact routine ("Sampling the GGX Distribution of
 * Visible Normals", JCGT 2018): stretch v, sample the projected hemisphere,
 * unstretch. Its density is ggx_pdf_visible. Roughness is clamped to
 * GGX_ALPHA_MIN (Mitsuba clamps to 1e-4 too); alpha = 0 is a smooth surface,
 * handled by the specular parts of bsdf.h, never here. */
#ifndef QUASAR_MICROFACET_H
#define QUASAR_MICROFACET_H
#include "qcompat.h"
#include "sampling.h"

#define GGX_ALPHA_MIN 1e-4f

QFN float ggx_d(vec3 m, float ax, float ay) {
  if (!(m.z > 0.0f)) return 0.0f;
  float x = m.x / ax, y = m.y / ay;
  float t = x * x + y * y + m.z * m.z;
  return 1.0f / (M_PI_F * ax * ay * t * t);
}

QFN float ggx_g1(vec3 v, vec3 m, float ax, float ay) {
  if (vdot(v, m) * v.z <= 0.0f) return 0.0f;
  float z = fabs(v.z);
  float xy = ax * ax * v.x * v.x + ay * ay * v.y * v.y;
  return 2.0f * z / (z + sqrt(z * z + xy));
}

/* Density of ggx_sample_visible's m for view v (v.z > 0). */
QFN float ggx_pdf_visible(vec3 v, vec3 m, float ax, float ay) {
  if (!(v.z > 0.0f)) return 0.0f;
  return ggx_g1(v, m, ax, ay) * qmax(0.0f, vdot(v, m)) * ggx_d(m, ax, ay) / v.z;
}

/* A visible normal for view v (v.z > 0) from u1, u2 in [0, 1). */
QFN vec3 ggx_sample_visible(vec3 v, float ax, float ay, float u1, float u2) {
  vec3 vh = vnormalize(v3(ax * v.x, ay * v.y, v.z));
  float len2 = vh.x * vh.x + vh.y * vh.y;
  vec3 t1 = len2 > 0.0f ? vscale(v3(-vh.y, vh.x, 0.0f), 1.0f / sqrt(len2)) : v3(1.0f, 0.0f, 0.0f);
  vec3 t2 = vcross(vh, t1);
  float r = sqrt(u1), sp, cp;
  sincos_turn(u2, &sp, &cp);
  float p1 = r * cp, p2 = r * sp;
  float s = 0.5f * (1.0f + vh.z);
  p2 = (1.0f - s) * sqrt(qmax(0.0f, (1.0f - p1) * (1.0f + p1))) + s * p2;
  float pz = sqrt(qmax(0.0f, 1.0f - p1 * p1 - p2 * p2));
  vec3 nh = vadd(vadd(vscale(t1, p1), vscale(t2, p2)), vscale(vh, pz));
  return vnormalize(v3(ax * nh.x, ay * nh.y, qmax(1e-30f, nh.z)));
}

/* wi = the mirror image of wo about m. */
QFN vec3 reflect_about(vec3 wo, vec3 m) { return vsub(vscale(m, 2.0f * vdot(wo, m)), wo); }

#endif
