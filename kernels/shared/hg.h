/* hg.h: the Henyey-Greenstein phase function p_g (method.md section 5).
 *
 *     p_g(mu) = (1 - g^2) / (4 pi (1 + g^2 - 2 g mu)^(3/2))   per steradian,
 *
 * mu = cos(theta) between the propagation direction of the incoming ray and
 * the scattered direction, so g > 0 scatters forward; the mean cosine is g.
 * Every function is valid for all g in [-1, 1], exactly +-1 and tiny |g|
 * included, and none divides by g.
 *
 * Float32 numerics (../shared/notes/platform.md): the textbook inversion
 *     mu = (1 + g^2 - ((1 - g^2) / (1 - g + 2 g xi))^2) / (2 g)
 * cancels catastrophically for |g| near 1 (at g = 0.999 it misses the lobe
 * by seven lobe widths) and divides by g. Instead, with t = 1 - g + 2 g xi,
 *     1 - mu = 2 (1-g)^2 (1-xi) (1 + g xi) / t^2,
 *     1 + mu = 2 (1+g)^2 xi (1 - g + g xi) / t^2,
 * products of positive factors, each accurate to a few ulp; sin(theta) is
 * then sqrt((1-mu)(1+mu)). Likewise the pdf's denominator is written
 * (1-g)^2 + 2 g (1-mu), a sum of two non-negative terms for g >= 0; for
 * g < 0 the mirror identity p_g(mu) = p_{-g}(-mu) is used, so the sum is
 * always of non-negative terms. tests/cpu/test_hg.cpp checks the sampler
 * against this pdf (chi-square), its integral, mean cosine and the cdf round
 * trip at g = +-0.999. */
#ifndef QUASAR_HG_H
#define QUASAR_HG_H
#include "qcompat.h"
#include "sampling.h"

/* The pdf from both 1 - mu and 1 + mu, for callers that have them accurately
 * (the sampler does): at g = 0.999 the lobe is 5e-7 wide in 1 - mu, which a
 * float mu near 1 resolves only to 6e-8. At |g| = 1 the phase function is a
 * delta; its single singular point (denominator 0) returns 0. */
QFN float hg_eval_mu(float g, float one_minus_mu, float one_plus_mu) {
  float ga = g;
  float om = one_minus_mu;
  if (g < 0.0f) { /* p_g(mu) = p_{-g}(-mu) */
    ga = -g;
    om = one_plus_mu;
  }
  float a = 1.0f - ga;
  float d = a * a + 2.0f * ga * om; /* = 1 + g^2 - 2 g mu, two terms >= 0 */
  if (!(d > 0.0f)) return 0.0f;
  return 0.25f * Q_INV_PI * (a * (1.0f + ga)) / (d * sqrt(d));
}

/* p_g(mu) per steradian. */
QFN float hg_eval(float g, float cos_theta) {
  float mu = clamp(cos_theta, -1.0f, 1.0f);
  return hg_eval_mu(g, 1.0f - mu, 1.0f + mu);
}

typedef struct {
  float mu;           /* cos(theta) */
  float one_minus_mu; /* 1 - mu, accurate near mu = 1 */
  float one_plus_mu;  /* 1 + mu, accurate near mu = -1 */
} HgMu;

/* Invert the cdf: mu(xi) with hg_cdf(g, mu(xi)) = xi, xi in [0, 1], by the
 * well-conditioned forms in the file comment. mu increases with xi: xi = 0
 * gives mu = -1.
 *
 * The forms are products of non-negative terms only for g >= 0: with g < 0,
 * t = 1 - g + 2 g xi and 1 + g xi both cancel as xi -> 1 (at g = -0.999,
 * xi = 0.9999, t = 1.2e-3 is the difference of two numbers near 2, off by
 * 1e-4 relative). So g < 0 uses the mirror identity of the distribution,
 * mu_g(xi) = -mu_{-g}(1 - xi): 1 - mu and 1 + mu trade places. 1 - xi is exact
 * for xi >= 1/2 and within an ulp of a number >= 1/2 below it.
 *
 * The only 0/0 is g = 1, xi = 0 (t = 0): the forward delta, returned as
 * mu = 1. Rounding may push a factor a hair past 2; clamped. */
QFN HgMu hg_sample_mu(float g, float xi) {
  HgMu m;
  float h = g < 0.0f ? -g : g;
  float x = g < 0.0f ? 1.0f - xi : xi;
  float a = 1.0f - h, b = 1.0f + h;
  float t = a + 2.0f * h * x;
  float om, op;
  if (!(t > 0.0f)) {
    om = 0.0f;
    op = 2.0f;
  } else {
    float inv_t2 = 1.0f / (t * t);
    om = clamp(2.0f * a * a * (1.0f - x) * (1.0f + h * x) * inv_t2, 0.0f, 2.0f);
    op = clamp(2.0f * b * b * x * (a + h * x) * inv_t2, 0.0f, 2.0f);
  }
  m.one_minus_mu = g < 0.0f ? op : om;
  m.one_plus_mu = g < 0.0f ? om : op;
  /* mu from whichever of the two is smaller: that one carries its digits. */
  m.mu = m.one_minus_mu < m.one_plus_mu ? 1.0f - m.one_minus_mu : m.one_plus_mu - 1.0f;
  return m;
}

/* A scattered unit direction about `dir`, the unit propagation direction of
 * the incoming ray: cos(dir, result) = mu ~ p_g, azimuth 2 pi xi1. */
QFN vec3 hg_sample(float g, float xi0, float xi1, vec3 dir) {
  HgMu m = hg_sample_mu(g, xi0);
  float sn = sqrt(m.one_minus_mu * m.one_plus_mu);
  float sp, cp;
  sincos_turn(xi1, &sp, &cp);
  Frame f = frame_from(dir);
  return frame_to_world(f, v3(sn * cp, sn * sp, m.mu));
}

/* The cdf in mu, P(cos <= mu), for tests and for inverting by hand:
 *     C(mu) = (1-g^2)/(2g) (D(mu)^-1/2 - (1+g)^-1),  D = 1 + g^2 - 2 g mu,
 * rewritten with (1+g)^2 - D = 2 g (1+mu) so that g cancels:
 *     C(mu) = (1-g)(1+mu) / (sqrt(D) (1 + g + sqrt(D))),
 * with D formed from 1 - mu for g >= 0 and from 1 + mu for g < 0 (two
 * non-negative terms either way). At |g| = 1 it is the step of the delta:
 * 0 below the end point, 1 at it. Like hg_eval_mu, this form takes both
 * 1 - mu and 1 + mu: near |g| = 1 the cdf moves by 1 across one ulp of mu. */
QFN float hg_cdf_mu(float g, float one_minus_mu, float one_plus_mu) {
  if (!(one_minus_mu > 0.0f)) return 1.0f;
  if (!(one_plus_mu > 0.0f)) return 0.0f;
  float d;
  if (g >= 0.0f) {
    float a = 1.0f - g;
    d = a * a + 2.0f * g * one_minus_mu;
  } else {
    float b = 1.0f + g;
    d = b * b - 2.0f * g * one_plus_mu;
  }
  float sd = sqrt(d);
  return clamp((1.0f - g) * one_plus_mu / (sd * (1.0f + g + sd)), 0.0f, 1.0f);
}

QFN float hg_cdf(float g, float mu) {
  float m = clamp(mu, -1.0f, 1.0f);
  return hg_cdf_mu(g, 1.0f - m, 1.0f + m);
}

#endif
