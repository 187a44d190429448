/* spherical_rectangle.h: sampling a rectangle uniformly in the solid angle it
 * subtends (Urena, Fajardo, King, "An area-preserving parametrization for
 * spherical rectangles", EGSR 2013; as pbrt-v4's SampleSphericalRectangle).
 *
 * One spherical rectangle replaces the two spherical triangles of a quad
 * light (lights.h, LIGHT_QUAD): the whole quad by solid angle instead of a
 * triangle by area and then a spherical triangle. Four interior angles (four
 * asin) per build, one sin/cos pair and square roots per sample. Below
 * SPH_TRI_MIN_SOLID_ANGLE the caller samples by area, as for triangles, and
 * decides from the rectangle and the point alone (sampler and MIS pdf agree). */
#ifndef QUASAR_SPHERICAL_RECTANGLE_H
#define QUASAR_SPHERICAL_RECTANGLE_H
#include "spherical_triangle.h"

/* The largest float below 1: keeps cos and the height's sine off 1 (NaN guards). */
#define SPH_RECT_ONE_MINUS_EPS 0.99999994f

typedef struct {
  vec3 o;                /* the reference point */
  vec3 x, y, z;          /* frame: x along ex, y along ey, z toward the rectangle's plane from o */
  float x0, y0, x1, y1;  /* the rectangle in that frame, at height z0 (< 0 after the flip) */
  float z0;
  float b0, b1;          /* z components of the edge-plane normals n0, n2 */
  float k;               /* 2 pi - g2 - g3 */
  float solid_angle;     /* g0 + g1 + g2 + g3 - 2 pi */
} SphRect;

/* The spherical rectangle of corner c, edges ex, ey (orthogonal) seen from
 * p; returns 0 if degenerate (p in the plane, a zero edge). */
QFN int sph_rect_make(vec3 p, vec3 c, vec3 ex, vec3 ey, SphRect* r) {
  float exl = vlen(ex), eyl = vlen(ey);
  if (!(exl > 0.0f && eyl > 0.0f)) return 0;
  r->o = p;
  r->x = vscale(ex, 1.0f / exl);
  r->y = vscale(ey, 1.0f / eyl);
  r->z = vcross(r->x, r->y);
  vec3 d = vsub(c, p);
  float z0 = vdot(d, r->z);
  if (z0 > 0.0f) {
    r->z = vneg(r->z);
    z0 = -z0;
  }
  if (!(z0 < 0.0f)) return 0;
  r->z0 = z0;
  r->x0 = vdot(d, r->x);
  r->y0 = vdot(d, r->y);
  r->x1 = r->x0 + exl;
  r->y1 = r->y0 + eyl;
  /* Normals of the planes through o and each edge (local frame). */
  vec3 v00 = v3(r->x0, r->y0, z0), v01 = v3(r->x0, r->y1, z0);
  vec3 v10 = v3(r->x1, r->y0, z0), v11 = v3(r->x1, r->y1, z0);
  vec3 n0 = vnormalize(vcross(v00, v10)), n1 = vnormalize(vcross(v10, v11));
  vec3 n2 = vnormalize(vcross(v11, v01)), n3 = vnormalize(vcross(v01, v00));
  float g0 = angle_between(vneg(n0), n1), g1 = angle_between(vneg(n1), n2);
  float g2 = angle_between(vneg(n2), n3), g3 = angle_between(vneg(n3), n0);
  r->b0 = n0.z;
  r->b1 = n2.z;
  r->k = 2.0f * M_PI_F - g2 - g3;
  r->solid_angle = g0 + g1 + g2 + g3 - 2.0f * M_PI_F;
  return r->solid_angle > 0.0f;
}

/* A point on the rectangle, uniform in the solid angle it subtends from o. */
QFN vec3 sph_rect_sample(const SphRect* r, float u, float v) {
  float au = u * r->solid_angle + r->k;
  float fu = (cos(au) * r->b0 - r->b1) / sin(au);
  float cu = 1.0f / sqrt(fu * fu + r->b0 * r->b0);
  cu = clamp(fu < 0.0f ? -cu : cu, -SPH_RECT_ONE_MINUS_EPS, SPH_RECT_ONE_MINUS_EPS);
  float xu = clamp(-(cu * r->z0) / sqrt(qmax(0.0f, 1.0f - cu * cu)), r->x0, r->x1);
  float dd = sqrt(xu * xu + r->z0 * r->z0);
  float h0 = r->y0 / sqrt(dd * dd + r->y0 * r->y0);
  float h1 = r->y1 / sqrt(dd * dd + r->y1 * r->y1);
  float hv = h0 + v * (h1 - h0), hv2 = hv * hv;
  float yv = hv2 < SPH_RECT_ONE_MINUS_EPS ? hv * dd / sqrt(1.0f - hv2) : r->y1;
  yv = clamp(yv, r->y0, r->y1);
  return vadd(r->o, vadd(vscale(r->x, xu), vadd(vscale(r->y, yv), vscale(r->z, r->z0))));
}

#endif
