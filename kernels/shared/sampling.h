/* sampling.h: warping functions from the unit square to directions and points.
 *
 * Each warp maps uniform numbers u0, u1 in [0, 1) (rng_u01 gives at most
 * 1 - 2^-24) to a distribution whose density is stated beside it, in the
 * measure named there. Compiled as C++17 by the host and as OpenCL C 1.2 by
 * every device program (qcompat.h); tests/cpu/test_bsdf.cpp checks the
 * cosine warp with a chi-square test through the Lambert BSDF.
 *
 * Numerical theme, shared with bsdf.h and hg.h: a sine is never formed as
 * sqrt(1 - cos^2) from a cosine near +-1, which cannot resolve angles below
 * about 3.5e-4 rad in float32 (../shared/notes/platform.md). Where the
 * quantity 1 - cos is available it is kept, and sin = sqrt((1-c)(1+c)). */
#ifndef QUASAR_SAMPLING_H
#define QUASAR_SAMPLING_H
#include "qcompat.h"

/* sin x and cos x for |x| <= pi / 4: Taylor series to degree 9 and 10 (the
 * terms left out are below 2e-9 there), so a few ulp of rounding, with no
 * range reduction (OpenCL's sin and cos call one whatever the argument: a
 * twentieth of the path tracer's time on PoCL). Only + and *: the same bits on
 * the host and on every device with contraction off. */
QFN void sincos_quarter(float x, float* s, float* c) {
  float x2 = x * x;
  *s = x * (1.0f + x2 * (-1.0f / 6.0f + x2 * (1.0f / 120.0f + x2 * (-1.0f / 5040.0f + x2 * (1.0f / 362880.0f)))));
  *c = 1.0f + x2 * (-0.5f + x2 * (1.0f / 24.0f + x2 * (-1.0f / 720.0f + x2 * (1.0f / 40320.0f + x2 * (-1.0f / 3628800.0f)))));
}

/* sin and cos of 2 pi u for u in [0, 1] (an azimuth in turns). The quadrant
 * comes from u exactly: 4 u is exact, q = the nearest integer, and f = 4 u - q
 * in [-1/2, 1/2] is exact (Sterbenz), so the angle is q pi/2 + f pi/2 with
 * |f pi/2| <= pi/4. */
QFN void sincos_turn(float u, float* s, float* c) {
  float q = floor(4.0f * u + 0.5f);
  float sx, cx;
  sincos_quarter((4.0f * u - q) * (0.5f * M_PI_F), &sx, &cx);
  int k = (int)q & 3;
  *s = k == 0 ? sx : (k == 1 ? cx : (k == 2 ? -sx : -cx));
  *c = k == 0 ? cx : (k == 1 ? -sx : (k == 2 ? -cx : sx));
}

/* Concentric map of the square onto the unit disc (Shirley and Chiu 1997):
 * radius r in [0, 1) and the direction (c, s) of the point, which is
 * (r c, r s). Uniform in area, pdf 1/pi. The angle, pi/4 (b / a) or
 * pi/2 - pi/4 (a / b), is within pi/4 of an axis, so its sine and cosine
 * come from sincos_quarter (a negative radius is the point seen through the
 * origin: both signs flip). The polar form lets the cosine warp below use
 * 1 - r^2 = (1-r)(1+r) without the rounding of x^2 + y^2. */
QFN void sample_concentric_disc_polar(float u0, float u1, float* r, float* c, float* s) {
  float a = 2.0f * u0 - 1.0f;
  float b = 2.0f * u1 - 1.0f;
  if (a == 0.0f && b == 0.0f) {
    *r = 0.0f;
    *c = 1.0f;
    *s = 0.0f;
    return;
  }
  float sx, cx;
  if (fabs(a) > fabs(b)) {
    sincos_quarter((0.25f * M_PI_F) * (b / a), &sx, &cx);
    float sg = a < 0.0f ? -1.0f : 1.0f;
    *r = fabs(a);
    *c = sg * cx;
    *s = sg * sx;
  } else {
    sincos_quarter((0.25f * M_PI_F) * (a / b), &sx, &cx);
    float sg = b < 0.0f ? -1.0f : 1.0f;
    *r = fabs(b);
    *c = sg * sx;
    *s = sg * cx;
  }
}

/* A point (x, y, 0) on the unit disc, pdf 1/pi per unit area. */
QFN vec3 sample_concentric_disc(float u0, float u1) {
  float r, c, s;
  sample_concentric_disc_polar(u0, u1, &r, &c, &s);
  return v3(r * c, r * s, 0.0f);
}

/* Cosine-weighted hemisphere around +z (Malley's method: lift the disc).
 * pdf = cos(theta) / pi per steradian. z = sqrt((1-r)(1+r)) rather than
 * sqrt(1 - x^2 - y^2): at the rim r = 1 - 2^-24 it stays positive. */
QFN vec3 sample_cosine_hemisphere(float u0, float u1) {
  float r, c, s;
  sample_concentric_disc_polar(u0, u1, &r, &c, &s);
  float z = sqrt(qmax(0.0f, (1.0f - r) * (1.0f + r)));
  return v3(r * c, r * s, z);
}
QFN float pdf_cosine_hemisphere(float cos_theta) { return cos_theta > 0.0f ? cos_theta * Q_INV_PI : 0.0f; }

/* Uniform on the unit sphere, pdf 1/(4 pi). z = 1 - 2 u0, and the radius of
 * the circle of latitude is sqrt((1-z)(1+z)) = 2 sqrt(u0 (1 - u0)), exact in
 * form near both poles. */
QFN vec3 sample_uniform_sphere(float u0, float u1) {
  float z = 1.0f - 2.0f * u0;
  float r = 2.0f * sqrt(qmax(0.0f, u0 * (1.0f - u0)));
  float sp, cp;
  sincos_turn(u1, &sp, &cp);
  return v3(r * cp, r * sp, z);
}
#define PDF_UNIFORM_SPHERE (0.25f * Q_INV_PI)

/* Uniform in the cone of directions within theta_max of +z. The cone is given
 * by one_minus_cos_max = 1 - cos(theta_max) in (0, 2], not by cos(theta_max):
 * a small, distant light subtends a cone whose 1 - cos is below float
 * resolution near 1 (caller computes it as 2 sin^2(theta_max / 2), or
 * r^2 / (d^2 (1 + cos)) for a sphere of radius r at distance d).
 * pdf = 1 / (2 pi one_minus_cos_max) per steradian. */
QFN vec3 sample_uniform_cone(float u0, float u1, float one_minus_cos_max) {
  float om = u0 * one_minus_cos_max; /* 1 - cos(theta), uniform */
  float z = 1.0f - om;
  float s = sqrt(qmax(0.0f, om * (2.0f - om)));
  float sp, cp;
  sincos_turn(u1, &sp, &cp);
  return v3(s * cp, s * sp, z);
}
QFN float pdf_uniform_cone(float one_minus_cos_max) { return Q_INV_2PI / one_minus_cos_max; }

/* Uniform point on a triangle, as barycentrics (b0, b1, b2) with b0 + b1 + b2 = 1
 * (the point is b0 p0 + b1 p1 + b2 p2): the low-distortion square-to-triangle
 * map of Heitz (2019), which needs no square root. pdf = 1 / area. */
QFN vec3 sample_triangle(float u0, float u1) {
  float b0, b1;
  if (u1 > u0) {
    b0 = 0.5f * u0;
    b1 = u1 - b0;
  } else {
    b1 = 0.5f * u1;
    b0 = u0 - b1;
  }
  return v3(b0, b1, 1.0f - b0 - b1);
}

/* Veach's power heuristic with beta = 2 (thesis eq. 9.13), one sample from each
 * strategy: w_a = pa^2 / (pa^2 + pb^2). Written as a ratio of the smaller pdf to
 * the larger so that large pdfs (a narrow lobe's 1e5 per steradian, squared) do
 * not overflow, and so that pa = pb = 0 gives 0 rather than 0/0. */
QFN float mis_power(float pa, float pb) {
  if (!(pa > 0.0f)) return 0.0f;
  if (!(pb > 0.0f)) return 1.0f;
  if (pa >= pb) {
    float q = pb / pa;
    return 1.0f / (1.0f + q * q);
  }
  float q = pa / pb;
  return q * q / (1.0f + q * q);
}

#endif
