/* volume_gather.h: in-scattered radiance from volume photons (method.md
 * section 5), the 3D counterpart of the surface gather.
 *
 * Volume photons are deposited at volume scattering events with the power
 * they carry after the free-flight weight (medium.h), so sigma_s is in it:
 * the expected deposited power per unit volume and solid angle is
 * sigma_s L(x, w'). The in-scattered radiance (the source term of the
 * transport equation) toward wo is then estimated over the ball of radius r:
 *
 *     L_s(x, wo) = sigma_s int p_g(w', wo) L(x, w') dw'
 *               ~= sum_p p_g(-wi_p . wo) Phi_p / (4/3 pi r^3),
 *
 * wi_p pointing back where photon p came from (so -wi_p is its propagation
 * direction), wo the direction toward the viewer. A camera vertex that
 * sampled its free flight multiplies this by Tr / p(t) (FreeFlight.tr_pdf),
 * not by the weight that already holds sigma_s. Only photons without a
 * surface normal (PHOTON_NRM_NONE) are volume photons. Fixed radius only: a
 * k-nearest query would mix in surface photons. tests/cpu/test_volume_gather.cpp
 * checks the normalisation on a uniform isotropic photon cloud.
 *
 * Boundary correction. Near the surface of a medium the ball sticks out of
 * it, where no photon can be, and dividing by the whole ball's volume
 * underestimates L_s, by up to half at the surface: a camera ray entering a
 * dense medium (mean free path << r) has its first vertex within a mean free
 * path of the surface, so this bias was the largest error of the photon
 * methods on the plate of figure 2 (both about 45 % dark under the plate at
 * the default radius). The camera path knows the plane of the last surface it
 * left inside the medium (its boundary or a wall within it); at depth h below
 * that plane only the ball's part below it can hold photons, so the estimate
 * is divided by that part's volume instead (volume_ball_inside_fraction).
 * Exact for a plane boundary; a curved one or a second face within r (an edge,
 * a plate thinner than 2 r) is not corrected. */
#ifndef QUASAR_VOLUME_GATHER_H
#define QUASAR_VOLUME_GATHER_H
#include "kdtree.h"
#include "hg.h"

/* The fraction of a ball of radius r whose centre is at depth h below a
 * plane that lies on the plane's inner side: 1 for h >= r, 1/2 at h = 0
 * (h < 0, a centre rounded just outside, is taken as 0). A cap of height
 * c = r - h has volume pi c^2 (3 r - c) / 3. */
QFN float volume_ball_inside_fraction(float h, float r) {
  if (!(h < r)) return 1.0f;
  float c = r - qmax(h, 0.0f);
  float x = c / r;
  return 1.0f - 0.25f * x * x * (3.0f - x);
}

/* Per tag (TAG_E0, TAG_EQC, TAG_ED) into acc[0..2]; take[tag] = 0 skips it.
 * acc_half (may be 0): the same estimate over the ball of radius r / 2, from
 * the same walk (the bias indicator of photon_integrator.h). */
QFN void volume_gather2(QG const Photon* ph, int count, vec3 x, vec3 wo, float g, float r, const int* take,
                        vec3* acc, vec3* acc_half) {
  acc[0] = v3s(0.0f);
  acc[1] = v3s(0.0f);
  acc[2] = v3s(0.0f);
  if (acc_half) {
    acc_half[0] = v3s(0.0f);
    acc_half[1] = v3s(0.0f);
    acc_half[2] = v3s(0.0f);
  }
  if (count <= 0 || !(r > 0.0f) || (take[0] | take[1] | take[2]) == 0) return;
  float inv_v = 3.0f / (4.0f * M_PI_F * r * r * r);
  float r2_half = 0.25f * r * r;
  KdIter it;
  kd_iter_init(&it, x, r * r);
  int j;
  while ((j = kd_iter_next(&it, ph, count)) >= 0) {
    QG const Photon* q = &ph[j];
    if (q->nrm != PHOTON_NRM_NONE) continue;
    int tag = q->tag;
    if (tag < 0 || tag > 2 || !take[tag]) continue;
    float pg = hg_eval(g, -vdot(v3ga(q->wi), wo));
    vec3 c = vscale(v3ga(q->power), pg * inv_v);
    acc[tag] = vadd(acc[tag], c);
    /* The half-radius ball has 1/8 of the volume. */
    if (acc_half && kd_dist2(q, x) < r2_half) acc_half[tag] = vadd(acc_half[tag], vscale(c, 8.0f));
  }
}

QFN void volume_gather(QG const Photon* ph, int count, vec3 x, vec3 wo, float g, float r, const int* take,
                       vec3* acc) {
  volume_gather2(ph, count, x, wo, g, r, take, acc, 0);
}

#endif
