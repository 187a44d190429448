/* lights.h: choosing a light, sampling a point on it for next-event
 * estimation, the pdf of reaching it by BSDF sampling (for MIS), and
 * emitting photons. Light selection is proportional to power (Light.power,
 * luminance-weighted; select_pdf and the alias table filled by the host).
 *
 * Kinds (types.h): area (emitting triangles), point, directional, spot
 * (QF_SPOT_LIGHT: a point light times Mitsuba 3's falloff; photons uniform
 * in the cone, weighted by the falloff) and one constant environment
 * (QF_ENVIRONMENT_LIGHT: the radiance of every escaping ray, sampled
 * uniformly on the sphere; photons from a disc outside the scene). */
#ifndef QUASAR_LIGHTS_H
#define QUASAR_LIGHTS_H
#include "scene_view.h"
#include "sampling.h"
#include "features.h"
#include "spherical_triangle.h"
#include "spherical_rectangle.h"

/* Light-sampling thresholds and lengths. */
/* The floor on a selection pdf when the selection number is rescaled for reuse. */
#define LIGHT_SELECT_PDF_MIN 1e-30f
/* The largest rng_u01 (1 - 2^-24): a reused number is clamped below 1. */
#define LIGHT_U01_MAX 0.99999994f
/* A point this close to an emitter triangle's plane, relative to the
 * triangle's size sqrt(area), gets nothing from it (degenerate spherical
 * triangle). */
#define LIGHT_PLANE_EPS 1e-5f
/* Area sampling: an emitter seen this close to edge-on (|cos| below) gives
 * no sample and no pdf (d^2 / cos would overflow). */
#define LIGHT_COS_MIN 1e-7f
/* Directional lights, in scene radii R: photons start on a disc of radius R
 * centred LIGHT_DIR_DISC_DISTANCE R upstream of the scene centre (outside the
 * bounding sphere), and a shadow ray toward the light is LIGHT_DIR_SHADOW_LENGTH R
 * long, enough to leave the bounding sphere from any point in it. The host's
 * power for selection (host/scene/lights.cpp, finish_lights) is the flux
 * through that disc, E pi R^2. */
/* Next-event estimation on area lights (docs/performance.md, "Light
 * sampling"): an emitter triangle (or a LIGHT_QUAD rectangle) whose solid
 * angle seen from p is below LIGHT_AREA_BELOW_SR by an upper bound
 * (light_by_solid_angle) is sampled by area (no trigonometry), otherwise by
 * its spherical triangle (rectangle). 0: always by solid angle (down to
 * SPH_TRI_MIN_SOLID_ANGLE, before 2026-12-23); 1e30: always by area.
 * 0.3 sr measured best of 0, 0.1, 0.3 and 1e30 over cornell_box (all by
 * area there) and near_light (scripts/bench-nee.sh). */
#ifndef LIGHT_AREA_BELOW_SR
#define LIGHT_AREA_BELOW_SR 0.3f
#endif
/* 1: a LIGHT_QUAD light is one spherical rectangle; 0: two spherical triangles.
 * On since 2026-12-24: on cornell_qs (qs BDD 0, the test's settings, eight
 * seeds) the image mean with the rectangle is 0.998x that with triangles
 * (z -0.39; direct layer 0.997x, z -0.38) and the pixels' variance 0.28x:
 * 0.26x on the eight pixels over the lamp (9/10 of it), 0.51x on the rest
 * (docs/performance.md, "The spherical rectangle on"). */
#ifndef LIGHT_SPH_RECT
#define LIGHT_SPH_RECT 1
#endif
#define LIGHT_DIR_DISC_DISTANCE 2.0f
#define LIGHT_DIR_SHADOW_LENGTH 4.0f

/* A light in proportion to its power, O(1): slot floor(u n) of the host's
 * alias table (Vose) keeps its light with probability alias_q, else gives
 * its alias. *rest is u's unused part, uniform in [0, 1) and independent of
 * the choice (for the triangle of an area light). */
QFN int light_select(const SceneView* s, float u, float* pdf, float* rest) {
  int n = s->p->light_count;
  float un = u * (float)n;
  int slot = (int)un < n - 1 ? (int)un : n - 1;
  float f = clamp(un - (float)slot, 0.0f, LIGHT_U01_MAX);
  float q = s->lights[slot].alias_q;
  int keep = f < q;
  int li = keep ? slot : s->lights[slot].alias;
  *rest = clamp(keep ? f / q : (f - q) / qmax(1.0f - q, LIGHT_SELECT_PDF_MIN), 0.0f, LIGHT_U01_MAX);
  *pdf = s->lights[li].select_pdf;
  return li;
}

/* A triangle of area light `l`, chosen in proportion to its area. */
QFN int light_pick_triangle(const SceneView* s, QG const Light* l, float u) {
  int lo = l->first_tri, hi = l->first_tri + l->tri_count - 1;
  while (lo < hi) {
    int mid = (lo + hi) / 2;
    if (s->emit[mid].cdf > u) hi = mid; else lo = mid + 1;
  }
  return lo;
}

QFN vec3 emit_tri_normal(QG const EmitTri* e) { return vnormalize(vcross(v3ga(e->e1), v3ga(e->e2))); }

/* Radiance leaving an area light toward direction `wo` (unit, away from the light). */
QFN vec3 light_radiance(QG const Light* l, vec3 ng, vec3 wo) {
  float c = vdot(ng, wo);
  if (c > 0.0f || (l->flags & LIGHT_TWO_SIDED)) return v3ga(l->value);
  return v3s(0.0f);
}

/* The spot falloff of Mitsuba 3's `spot` emitter (src/emitters/spot.cpp):
 * 1 within the beam width, falling linearly in the angle theta from the axis
 * to 0 at the cutoff angle, 0 beyond. `w` is the unit direction from the
 * light toward the lit point. theta from atan2 of the sine and cosine: acos
 * near 1 loses half the digits of a narrow cone. */
QFN float spot_falloff(QG const Light* l, vec3 w) {
  vec3 axis = v3ga(l->dir);
  float c = vdot(axis, w);
  if (!(c > l->cos_cutoff)) return 0.0f;
  float theta = atan2(vlen(vcross(axis, w)), c);
  return clamp((l->cutoff - theta) * l->inv_transition, 0.0f, 1.0f);
}

/* 1 - cos(cutoff) without cancellation (sampling.h's cone convention). */
QFN float spot_one_minus_cos(QG const Light* l) {
  float h = sin(0.5f * l->cutoff);
  return 2.0f * h * h;
}

/* The environment light (LIGHT_ENVIRONMENT), always the last light, or -1. */
QFN int environment_index(const SceneView* s) {
#if QF_ENVIRONMENT_LIGHT
  int n = s->p->light_count;
  if (n > 0 && s->lights[n - 1].kind == LIGHT_ENVIRONMENT) return n - 1;
#endif
  (void)s;
  return -1;
}

/* The solid-angle pdf with which light_sample picks direction wi toward the
 * environment: light selection times uniform on the sphere (any wi). */
QFN float environment_pdf(const SceneView* s, int env) { return s->lights[env].select_pdf * PDF_UNIFORM_SPHERE; }

/* Area sampling, one rule for triangles, disks and the inside of a sphere: a
 * point y uniform over an emitter of area `area` (normal ny at y) is reached
 * from p with the solid-angle pdf d^2 / (area |cos|), 0 when the emitter is
 * seen this close to edge-on (|cos| < LIGHT_COS_MIN). */
QFN float light_area_pdf_cos(float d2, float cos_l, float area) {
  cos_l = fabs(cos_l);
  if (cos_l < LIGHT_COS_MIN) return 0.0f;
  return d2 / (area * cos_l);
}

/* The pdf above for point y (normal ny) seen from p: for MIS. */
QFN float light_area_pdf(vec3 p, vec3 y, vec3 ny, float area) {
  vec3 d = vsub(y, p);
  return light_area_pdf_cos(vlen2(d), vdot(ny, vnormalize(d)), area);
}

/* The sampler's side: the unit direction *wi and distance *dist from p to
 * the sampled point y (normal ny) and the pdf above; 0 when y gives nothing
 * (y = p, the back of a one-sided emitter, edge-on). */
QFN float light_area_toward(vec3 p, vec3 y, vec3 ny, float area, int two_sided, vec3* wi, float* dist) {
  vec3 d = vsub(y, p);
  float d2 = vlen2(d);
  *dist = 0.0f;
  if (!(d2 > 0.0f)) return 0.0f;
  *dist = sqrt(d2);
  *wi = vscale(d, 1.0f / *dist);
  float cos_l = vdot(ny, vneg(*wi));
  if (!two_sided && cos_l <= 0.0f) return 0.0f;
  return light_area_pdf_cos(d2, cos_l, area);
}

#if QF_ANALYTIC
/* Sphere lights (LIGHT_SPHERE) seen from a point outside: uniform in the cone
 * of directions the sphere subtends (pbrt-v4, Sphere::Sample(ctx, u); book
 * 6.2.4), pdf 1 / (2 pi (1 - cos theta_max)). 1 - cos theta_max is formed as
 * sin^2 / (1 + cos) (no cancellation for a small or far sphere: a lamp of 1 mm
 * at 10 m has sin^2 theta_max = 1e-8, which 1 - cos in float rounds to 0).
 * From inside (or on) the sphere: uniform by area, pdf d^2 / (A |cos|).
 * Both the sampler and sphere_light_pdf tell the cases apart by |p - c|^2 <=
 * r^2 on the same point. */
QFN float sphere_cone_one_minus_cos(float sin2) { return sin2 / (1.0f + sqrt(qmax(0.0f, 1.0f - sin2))); }

/* A direction in the cone toward sphere light l from p (outside it), the
 * point it reaches on the sphere, and 1 - cos theta_max. */
QFN vec3 sphere_cone_sample(QG const Light* l, vec3 p, float u1, float u2, float* dist, float* om_out) {
  vec3 c = V3(l->pos);
  float r = l->radius;
  vec3 wc = vsub(c, p);
  float dc2 = vlen2(wc), dc = sqrt(dc2);
  float sin2max = qmin(1.0f, r * r / dc2), sinmax = sqrt(sin2max);
  float om = sphere_cone_one_minus_cos(sin2max);
  /* theta uniform in cos: 1 - cos theta = u om; sin^2 theta = u om (2 - u om). */
  float omt = u1 * om;
  float cos_t = 1.0f - omt, sin2t = omt * (2.0f - omt);
  /* The angle alpha at the centre between -axis and the point's normal
   * (pbrt-v4's cosAlpha; law of sines in the triangle p, c, point). */
  float ratio = qmin(1.0f, sin2t / sin2max);
  float cos_a = sin2t / sinmax + cos_t * sqrt(qmax(0.0f, 1.0f - ratio));
  cos_a = clamp(cos_a, -1.0f, 1.0f);
  float sin_a = sqrt(qmax(0.0f, 1.0f - cos_a * cos_a));
  float sp, cp;
  sincos_turn(u2, &sp, &cp);
  Frame f = frame_from(vscale(wc, 1.0f / dc));
  /* Normal at the sampled point: -axis tilted by alpha. */
  vec3 nl = vadd(vscale(f.n, -cos_a), vadd(vscale(f.t, sin_a * cp), vscale(f.b, sin_a * sp)));
  vec3 y = vmadd(c, nl, r);
  vec3 dv = vsub(y, p);
  float dl = vlen(dv);
  *dist = dl;
  *om_out = om;
  return vscale(dv, 1.0f / dl);
}

/* The solid-angle pdf (without light selection) of reaching point y (normal
 * ny) of sphere light l from p. */
QFN float sphere_light_pdf(QG const Light* l, vec3 p, vec3 y, vec3 ny) {
  vec3 wc = vsub(V3(l->pos), p);
  float dc2 = vlen2(wc), r2 = l->radius * l->radius;
  if (dc2 > r2) return Q_INV_2PI / sphere_cone_one_minus_cos(r2 / dc2);
  return light_area_pdf(p, y, ny, l->area);
}

/* Area pdf (solid angle) of disk light l at y from p: d^2 / (A |cos|). */
QFN float disk_light_pdf(QG const Light* l, vec3 p, vec3 y) { return light_area_pdf(p, y, V3(l->dir), l->area); }
#endif

/* The rule above: does p see the emitter (centre c, unit normal n, area,
 * every point within rho of c) under enough solid angle to sample it by
 * solid angle? The solid angle is bounded above: each point y of the emitter
 * is at least d_min = |c - p| - rho from p and its cosine toward p is
 * h / |y - p| <= h / d_min (h: p's height above the plane), so
 * Omega <= area h / d_min^3; p within rho of c: by solid angle. (area |cos| / d^2
 * at the centre alone is no bound: from 2 mm above cornell_qs's lamp it says
 * 0.01-0.2 sr where the lamp fills 5-6 sr, and area sampling there gives a
 * 1 / d^2 tail that broke QuasiSpecular.ModifiedCornellBox; h11.) */
QFN int light_by_solid_angle(vec3 p, vec3 c, vec3 n, float area, float rho) {
  vec3 d = vsub(c, p);
  float d_min = vlen(d) - rho;
  if (!(d_min > 0.0f)) return 1;
  return fabs(vdot(d, n)) * area >= LIGHT_AREA_BELOW_SR * d_min * d_min * d_min;
}

/* The bounding radius about its centroid of the triangle p0, p0 + e1, p0 + e2. */
QFN float tri_bound_radius(vec3 e1, vec3 e2) {
  float a = vlen2(vadd(e1, e2)), b = vlen2(vsub(vscale(e1, 2.0f), e2)), c = vlen2(vsub(vscale(e2, 2.0f), e1));
  return sqrt(qmax(a, qmax(b, c))) * (1.0f / 3.0f);
}

/* The quad of a LIGHT_QUAD light: corner *c, edges *ex, *ey, unit normal (returned). */
QFN vec3 light_quad(const SceneView* s, QG const Light* l, vec3* c, vec3* ex, vec3* ey) {
  QG const EmitTri* e = &s->emit[l->first_tri];
  *c = v3ga(e->p0);
  *ex = v3ga(e->e1);
  *ey = v3ga(s->emit[l->first_tri + 1].e2);
  return emit_tri_normal(e);
}

/* The spherical rectangle of quad light l seen from p, when it is sampled so
 * (the rule, then SPH_TRI_MIN_SOLID_ANGLE); 0: by area. */
QFN int light_quad_rect(const SceneView* s, QG const Light* l, vec3 p, SphRect* r) {
  vec3 c, ex, ey;
  vec3 n = light_quad(s, l, &c, &ex, &ey);
  vec3 half_diag = vscale(vadd(ex, ey), 0.5f);
  if (!light_by_solid_angle(p, vadd(c, half_diag), n, l->area, vlen(half_diag))) return 0;
  return sph_rect_make(p, c, ex, ey, r) && r->solid_angle > SPH_TRI_MIN_SOLID_ANGLE;
}

typedef struct {
  vec3 wi;     /* unit direction from the shading point to the light */
  float dist;  /* distance to the sampled point (shadow ray length) */
  vec3 li;     /* incident radiance divided by the pdf (solid angle for area lights) */
  float pdf;   /* solid-angle pdf of this sample, 0 for delta lights */
  int delta;   /* point, spot or directional light: no BSDF strategy can hit it */
  int light;
} LightSample;

/* A light sample toward wi at distance dist of solid-angle pdf `pdf` (light selection included). */
QFN int light_sample_set(LightSample* ls, QG const Light* l, vec3 wi, float dist, float pdf) {
  ls->wi = wi;
  ls->dist = dist;
  ls->pdf = pdf;
  ls->li = vscale(v3ga(l->value), 1.0f / pdf);
  return 1;
}

/* Next-event estimation: a light point seen from `p`. Returns 0 when the
 * sample carries no light (back side of a one-sided emitter, degenerate). */
QFN int light_sample(const SceneView* s, vec3 p, float u0, float u1, float u2, LightSample* ls) {
  if (s->p->light_count <= 0) return 0;
  float sel_pdf, ut;
  int li = light_select(s, u0, &sel_pdf, &ut);
  QG const Light* l = &s->lights[li];
  ls->light = li;
  ls->delta = 0;
#if QF_POINT_LIGHT
  if (l->kind == LIGHT_POINT) {
    vec3 d = vsub(v3ga(l->pos), p);
    float d2 = vlen2(d);
    if (!(d2 > 0.0f)) return 0;
    ls->dist = sqrt(d2);
    ls->wi = vscale(d, 1.0f / ls->dist);
    ls->li = vscale(v3ga(l->value), 1.0f / (d2 * sel_pdf));
    ls->pdf = 0.0f;
    ls->delta = 1;
    return 1;
  }
#endif
#if QF_DIRECTIONAL_LIGHT
  if (l->kind == LIGHT_DIRECTIONAL) {
    ls->wi = vneg(v3ga(l->pos));
    ls->dist = LIGHT_DIR_SHADOW_LENGTH * s->p->scene_radius;
    ls->li = vscale(v3ga(l->value), 1.0f / sel_pdf);
    ls->pdf = 0.0f;
    ls->delta = 1;
    return 1;
  }
#endif
#if QF_SPOT_LIGHT
  if (l->kind == LIGHT_SPOT) {
    vec3 d = vsub(v3ga(l->pos), p);
    float d2 = vlen2(d);
    if (!(d2 > 0.0f)) return 0;
    ls->dist = sqrt(d2);
    ls->wi = vscale(d, 1.0f / ls->dist);
    float fall = spot_falloff(l, vneg(ls->wi));
    if (!(fall > 0.0f)) return 0;
    ls->li = vscale(v3ga(l->value), fall / (d2 * sel_pdf));
    ls->pdf = 0.0f;
    ls->delta = 1;
    return 1;
  }
#endif
#if QF_ENVIRONMENT_LIGHT
  if (l->kind == LIGHT_ENVIRONMENT) {
    /* Uniform on the sphere of directions (any normal: surfaces, both sides,
     * volume points); MIS with the BSDF or phase sampling does the rest. The
     * shadow ray leaves the scene's bounding sphere (the point is inside it). */
    ls->wi = sample_uniform_sphere(u1, u2);
    ls->dist = 4.0f * s->p->scene_radius;
    ls->pdf = sel_pdf * PDF_UNIFORM_SPHERE;
    ls->li = vscale(v3ga(l->value), 1.0f / ls->pdf);
    return 1;
  }
#endif
#if QF_ANALYTIC
  if (l->kind == LIGHT_SPHERE || l->kind == LIGHT_DISK) {
    vec3 c = V3(l->pos);
    vec3 wi, nl;
    float dist, pdf;
    if (l->kind == LIGHT_SPHERE && vlen2(vsub(c, p)) > l->radius * l->radius) {
      /* Outside: the cone; every direction in it reaches the front. */
      float om;
      wi = sphere_cone_sample(l, p, u1, u2, &dist, &om);
      pdf = sel_pdf * Q_INV_2PI / om;
    } else {
      /* Inside a sphere (its back side), or a disk: uniform by area. */
      vec3 y;
      if (l->kind == LIGHT_SPHERE) {
        nl = sample_uniform_sphere(u1, u2);
        y = vmadd(c, nl, l->radius);
      } else {
        nl = V3(l->dir);
        Frame f = frame_from(nl);
        vec3 dd = sample_concentric_disc(u1, u2);
        y = vadd(c, vadd(vscale(f.t, dd.x * l->radius), vscale(f.b, dd.y * l->radius)));
      }
      pdf = sel_pdf * light_area_toward(p, y, nl, l->area, l->flags & LIGHT_TWO_SIDED, &wi, &dist);
    }
    if (!(pdf > 0.0f) || !(dist > 0.0f)) return 0;
    return light_sample_set(ls, l, wi, dist, pdf);
  }
#endif
#if LIGHT_SPH_RECT
  if (l->flags & LIGHT_QUAD) {
    /* One rectangle: by its solid angle, or uniformly by area. */
    vec3 c, ex, ey;
    vec3 nl = light_quad(s, l, &c, &ex, &ey);
    if (fabs(vdot(vsub(p, c), nl)) <= LIGHT_PLANE_EPS * sqrt(l->area)) return 0;
    SphRect sr;
    vec3 wi;
    float dist, pdf;
    if (light_quad_rect(s, l, p, &sr)) {
      vec3 d = vsub(sph_rect_sample(&sr, u1, u2), p);
      dist = vlen(d);
      if (!(dist > 0.0f)) return 0;
      wi = vscale(d, 1.0f / dist);
      if (!(l->flags & LIGHT_TWO_SIDED) && vdot(nl, wi) >= 0.0f) return 0;
      pdf = sel_pdf / sr.solid_angle;
    } else {
      vec3 y = vadd(c, vadd(vscale(ex, u1), vscale(ey, u2)));
      pdf = sel_pdf * light_area_toward(p, y, nl, l->area, l->flags & LIGHT_TWO_SIDED, &wi, &dist);
      if (!(pdf > 0.0f)) return 0;
    }
    return light_sample_set(ls, l, wi, dist, pdf);
  }
#endif
  /* Area light: uniform in area over the light (triangle by area, then uniform
   * in the triangle), so pdf_area = 1 / A_light; pdf_solid = pdf_area d^2 / cos_l. */
  /* u0 was used for the light; its remainder ut chooses the triangle. */
  int ti = light_pick_triangle(s, l, ut);
  QG const EmitTri* e = &s->emit[ti];
  vec3 p0 = v3ga(e->p0), e1 = v3ga(e->e1), e2 = v3ga(e->e2);
  vec3 nl = emit_tri_normal(e);
  /* Triangle by area (P = area_i / A), then in it uniformly by solid angle
   * when it subtends enough of it, else uniformly by area (pdf_area = 1/area_i). */
  /* A point in (or within rounding of) the triangle's plane, such as a point
   * on the emitter itself, receives nothing from it; its spherical triangle is
   * degenerate (a great circle) and must not be sampled. */
  if (fabs(vdot(vsub(p, p0), nl)) <= LIGHT_PLANE_EPS * sqrt(e->area)) return 0;
  SphTri st;
  vec3 wi;
  float dist, pdf;
  if (light_by_solid_angle(p, vadd(p0, vscale(vadd(e1, e2), 1.0f / 3.0f)), nl, e->area, tri_bound_radius(e1, e2)) &&
      sph_tri_make(p, p0, vadd(p0, e1), vadd(p0, e2), &st) && sph_tri_use_solid_angle(&st)) {
    wi = sph_tri_sample(&st, u1, u2);
    dist = ray_plane_distance(p, wi, p0, nl);
    if (!(dist > 0.0f)) return 0;
    float cos_l = vdot(nl, vneg(wi));
    if (!(l->flags & LIGHT_TWO_SIDED) && cos_l <= 0.0f) return 0;
    pdf = sel_pdf * (e->area / l->area) / st.solid_angle;
  } else {
    vec3 bary = sample_triangle(u1, u2);
    vec3 y = vadd(p0, vadd(vscale(e1, bary.y), vscale(e2, bary.z)));
    pdf = sel_pdf * light_area_toward(p, y, nl, l->area, l->flags & LIGHT_TWO_SIDED, &wi, &dist);
    if (!(pdf > 0.0f)) return 0;
  }
  return light_sample_set(ls, l, wi, dist, pdf);
}

/* The solid-angle pdf with which light_sample would have produced the hit
 * point y on triangle `prim` (leaf index; vertices p0..p2, area from
 * TriShade) of area light `li`, seen from p: for MIS weights of BSDF samples
 * that hit an emitter. Mirrors the choice between solid-angle and area
 * sampling made in light_sample. */
QFN float light_pdf(const SceneView* s, int li, int prim, vec3 p, vec3 y, vec3 ny) {
  QG const Light* l = &s->lights[li];
#if QF_ANALYTIC
  if (l->kind == LIGHT_SPHERE) return l->select_pdf * sphere_light_pdf(l, p, y, ny);
  if (l->kind == LIGHT_DISK) return l->select_pdf * disk_light_pdf(l, p, y);
#endif
#if LIGHT_SPH_RECT
  if (l->flags & LIGHT_QUAD) {
    SphRect sr;
    if (light_quad_rect(s, l, p, &sr)) return l->select_pdf / sr.solid_angle;
    return l->select_pdf * light_area_pdf(p, y, ny, l->area);
  }
#endif
  QG const TriVerts* tv = &s->tris[prim];
  float tri_area = s->shade[prim].area;
  vec3 t0 = v3ga(tv->p0), t1 = v3ga(tv->p1), t2 = v3ga(tv->p2);
  SphTri st;
  if (light_by_solid_angle(p, vscale(vadd(t0, vadd(t1, t2)), 1.0f / 3.0f), ny, tri_area,
                           tri_bound_radius(vsub(t1, t0), vsub(t2, t0))) &&
      sph_tri_make(p, t0, t1, t2, &st) && sph_tri_use_solid_angle(&st))
    return l->select_pdf * (tri_area / l->area) / st.solid_angle;
  return l->select_pdf * light_area_pdf(p, y, ny, l->area);
}

/* A photon leaving a light: origin, unit direction, and flux (per channel),
 * to be multiplied by photon_scale (1 / photons emitted). */
typedef struct {
  vec3 o;
  vec3 d;
  vec3 flux;
  vec3 n; /* emitter normal at o (zero for point, spot, directional, environment) */
} PhotonStart;

QFN int light_emit_photon(const SceneView* s, float u0, float u1, float u2, float u3, float u4, PhotonStart* ps) {
  if (s->p->light_count <= 0) return 0;
  float sel_pdf, ut;
  int li = light_select(s, u0, &sel_pdf, &ut);
  QG const Light* l = &s->lights[li];
  vec3 value = v3ga(l->value);
  ps->n = v3s(0.0f);
#if QF_POINT_LIGHT
  if (l->kind == LIGHT_POINT) {
    ps->o = v3ga(l->pos);
    ps->d = sample_uniform_sphere(u1, u2);
    ps->flux = vscale(value, 4.0f * M_PI_F / sel_pdf); /* Phi = 4 pi I */
    return 1;
  }
#endif
#if QF_DIRECTIONAL_LIGHT
  if (l->kind == LIGHT_DIRECTIONAL) {
    /* A disc of the scene's bounding radius, perpendicular to the light,
     * upstream of the scene: every photon that can reach the scene starts on it. */
    vec3 dir = v3ga(l->pos);
    Frame f = frame_from(dir);
    float R = s->p->scene_radius;
    vec3 disc = sample_concentric_disc(u1, u2);
    vec3 c = vmadd(V3(s->p->scene_center), dir, -LIGHT_DIR_DISC_DISTANCE * R);
    ps->o = vadd(c, vadd(vscale(f.t, disc.x * R), vscale(f.b, disc.y * R)));
    ps->d = dir;
    ps->flux = vscale(value, M_PI_F * R * R / sel_pdf); /* Phi = E pi R^2 */
    return 1;
  }
#endif
#if QF_SPOT_LIGHT
  if (l->kind == LIGHT_SPOT) {
    /* Uniform in the cone's solid angle, each photon weighted by the falloff
     * (as Mitsuba 3's sample_ray): flux = I f(theta) / pdf, pdf = 1 / (2 pi (1 - cos cutoff)). */
    float om = spot_one_minus_cos(l);
    vec3 dl = sample_uniform_cone(u1, u2, om);
    ps->o = v3ga(l->pos);
    ps->d = vnormalize(frame_to_world(frame_from(v3ga(l->dir)), dl));
    float fall = spot_falloff(l, ps->d);
    ps->flux = vscale(value, fall / (pdf_uniform_cone(om) * sel_pdf));
    return fall > 0.0f;
  }
#endif
#if QF_ENVIRONMENT_LIGHT
  if (l->kind == LIGHT_ENVIRONMENT) {
    /* A direction uniform on the sphere (pdf 1 / 4 pi), then a point uniform
     * on a disc of the scene's bounding radius R perpendicular to it,
     * upstream of the scene (pdf 1 / pi R^2): every photon the environment
     * sends into the bounding sphere along that direction starts on it.
     * Flux = L / (pdf_dir pdf_area) = 4 pi * pi R^2 * L, the environment's
     * power into the sphere (irradiance pi L over its area 4 pi R^2). */
    vec3 dir = sample_uniform_sphere(u1, u2);
    Frame f = frame_from(dir);
    float R = s->p->scene_radius;
    vec3 disc = sample_concentric_disc(u3, u4);
    vec3 c = vmadd(V3(s->p->scene_center), dir, -2.0f * R);
    ps->o = vadd(c, vadd(vscale(f.t, disc.x * R), vscale(f.b, disc.y * R)));
    ps->d = dir;
    ps->flux = vscale(value, 4.0f * M_PI_F * M_PI_F * R * R / sel_pdf);
    return 1;
  }
#endif
  vec3 n;
#if QF_ANALYTIC
  if (l->kind == LIGHT_SPHERE) {
    /* Uniform by area on the sphere, as on the icosphere lamp it replaces. */
    n = sample_uniform_sphere(u1, u2);
    ps->o = vmadd(V3(l->pos), n, l->radius);
  } else if (l->kind == LIGHT_DISK) {
    n = V3(l->dir);
    Frame f = frame_from(n);
    vec3 dd = sample_concentric_disc(u1, u2);
    ps->o = vadd(V3(l->pos), vadd(vscale(f.t, dd.x * l->radius), vscale(f.b, dd.y * l->radius)));
  } else
#endif
  {
    QG const EmitTri* e = &s->emit[light_pick_triangle(s, l, ut)];
    vec3 bary = sample_triangle(u1, u2);
    ps->o = vadd(v3ga(e->p0), vadd(vscale(v3ga(e->e1), bary.y), vscale(v3ga(e->e2), bary.z)));
    n = emit_tri_normal(e);
  }
  float side = 1.0f;
  float scale = M_PI_F * l->area / sel_pdf; /* Phi = pi A Le for a Lambertian emitter */
  if (l->flags & LIGHT_TWO_SIDED) {
    /* Pick a side with probability 1/2 (u3 reused after the split). */
    if (u3 < 0.5f) { side = -1.0f; u3 = u3 * 2.0f; } else { u3 = (u3 - 0.5f) * 2.0f; }
    scale *= 2.0f;
  }
  n = vscale(n, side);
  ps->n = n;
  ps->d = frame_to_world(frame_from(n), sample_cosine_hemisphere(u3, u4));
  ps->flux = vscale(value, scale);
  return 1;
}

#endif
