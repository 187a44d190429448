/* medium.h: homogeneous participating media (method.md section 5), the part
 * every integrator shares: free-flight sampling, transmittance, crossing a
 * medium boundary, and shadow rays through index-matched boundaries.
 * Compiled in every program; the walk (path_walk.h) calls it only under
 * #if QF_MEDIA, so a scene without media never reaches it.
 *
 * Medium tracking. A ray is in medium `med` (a Medium index) or in vacuum
 * (-1). Media do not nest or touch (the loader rejects it), so the outside of
 * every medium is vacuum, and the medium after a boundary triangle of medium
 * m (TriShade.medium = m, its geometric normal ng facing out) depends only on
 * the side the new direction goes to: inside (dot(dir, ng) < 0) is m. A
 * triangle that is no medium boundary (medium -1) leaves `med` unchanged: a
 * surface inside a medium reflects back into it.
 *
 * Free flight, chromatic media: the distance is sampled from one channel c
 * picked uniformly, t ~ sigma_t[c] exp(-sigma_t[c] t), and weighted by the
 * average ("one-sample spectral MIS", balance heuristic over the channels)
 * pdf, p(t) = 1/3 sum_c sigma_t[c] exp(-sigma_t[c] t), so that
 *   scattering at t < t_surf:  weight sigma_s Tr(t) / p(t),
 *   reaching the surface:      weight Tr(t_surf) / P(t >= t_surf),
 *                               P = 1/3 sum_c exp(-sigma_t[c] t_surf),
 * with Tr(t) = exp(-sigma_t t) per channel. For a grey medium both weights
 * reduce to the albedo sigma_s / sigma_t and to 1. */
#ifndef QUASAR_MEDIUM_H
#define QUASAR_MEDIUM_H
#include "scene_view.h"
#include "intersect.h"
#include "surface.h"
#include "hg.h"
#include "path_depth.h"

/* Bound on the boundary crossings of one shadow ray; a ray that needs more
 * (a very concave index-matched mesh) is taken as blocked. */
#define MEDIUM_SHADOW_CROSSINGS 16

QFN vec3 medium_transmittance(QG const Medium* m, float t) {
  return v3(exp(-m->sigma_t[0] * t), exp(-m->sigma_t[1] * t), exp(-m->sigma_t[2] * t));
}

typedef struct {
  float t;       /* distance of the scattering event (valid when scattered) */
  int scattered; /* 1: a scattering event before t_surf; 0: the ray reaches t_surf */
  vec3 weight;   /* the throughput factor of the file comment */
  vec3 tr_pdf;   /* Tr(t) / p(t) of a scattering event: weight without sigma_s */
} FreeFlight;

/* t_surf: distance to the next surface along the ray (Q_BIG when none). */
QFN FreeFlight medium_sample_flight(QG const Medium* m, float t_surf, float u_ch, float u_t) {
  FreeFlight ff;
  int c = min((int)(u_ch * 3.0f), 2);
  float st = m->sigma_t[c];
  /* 1 - u_t is in [2^-24, 1]: the log is finite. */
  float t = st > 0.0f ? -log(1.0f - u_t) / st : Q_BIG;
  if (t < t_surf) {
    vec3 tr = medium_transmittance(m, t);
    float pdf = (m->sigma_t[0] * tr.x + m->sigma_t[1] * tr.y + m->sigma_t[2] * tr.z) * (1.0f / 3.0f);
    ff.t = t;
    ff.scattered = 1;
    ff.tr_pdf = pdf > 0.0f ? vscale(tr, 1.0f / pdf) : v3s(0.0f);
    ff.weight = vmul(V3(m->sigma_s), ff.tr_pdf);
    return ff;
  }
  vec3 tr = medium_transmittance(m, t_surf);
  float P = (tr.x + tr.y + tr.z) * (1.0f / 3.0f);
  ff.t = t_surf;
  ff.scattered = 0;
  ff.weight = P > 0.0f ? vscale(tr, 1.0f / P) : v3s(0.0f);
  ff.tr_pdf = ff.weight;
  return ff;
}

/* The point of a volume scattering event at distance t < h->t along the ray
 * (o, d), hit: whether the ray meets a surface (h). The distance h->t to that
 * surface carries the rounding error of the intersection, a few ulps of the
 * coordinates (about 4e-6 at 40 units from the origin), so a flight ending
 * within that band can put o + t d just past the surface: for a medium's
 * boundary, outside the medium while the path still counts itself inside,
 * and it would then scatter on in vacuum, where nothing bounds its flights
 * (the slab tests, tests/render/test_ad_slab.cpp, saw such walks below a
 * dielectric slab). A point no farther from the surface's plane than the
 * robust spawn point on the incoming side (intersect.h, offset_ray_origin)
 * moves to that spawn point: a shift of a few hundred ulps, inside the band
 * the intersection cannot resolve anyway. */
QFN vec3 medium_scatter_point(const SceneView* s, vec3 o, vec3 d, float t, int hit, const Hit* h) {
  vec3 x = vmadd(o, d, t);
  if (!hit) return x;
  QG const TriVerts* tv = &s->tris[h->prim];
  vec3 p0 = v3ga(tv->p0), p1 = v3ga(tv->p1), p2 = v3ga(tv->p2);
  vec3 ng = vcross(vsub(p1, p0), vsub(p2, p0));
  if (vdot(ng, d) > 0.0f) ng = vneg(ng); /* facing the incoming side */
  float err;
  vec3 p = tri_hit_point(tv, o, d, h->t, h->u, h->v, &err);
  vec3 in = offset_ray_origin_err(p, err, ng, vneg(d), s->p->ray_eps);
  return vdot(vsub(x, p0), ng) < vdot(vsub(in, p0), ng) ? in : x;
}

/* 1 if volume scattering in medium m is quasi-specular (Fs) for `method`:
 * only in the quasi-specular method, and only for a "quasi_specular" phase. */
QFN int medium_is_fs(QG const Medium* m, int method) {
  return method == METHOD_QS && m->phase == MEDIUM_PHASE_QS;
}

/* The medium a ray with direction dir is in after meeting triangle prim
 * (geometric normal ng, either orientation is fine: it is re-derived), coming
 * from medium med. */
QFN int medium_after(const SceneView* s, int prim, vec3 dir, int med) {
  int m = s->shade[prim].medium;
  if (m < 0) return med;
  QG const TriVerts* tv = &s->tris[prim];
  vec3 p0 = v3ga(tv->p0);
  vec3 ng = vcross(vsub(v3ga(tv->p1), p0), vsub(v3ga(tv->p2), p0)); /* outward (loader) */
  return vdot(dir, ng) < 0.0f ? m : -1;
}

/* An index-matched boundary is no scattering event: the ray goes on, in the
 * medium on the other side. Returns 0 if sh is not such a boundary, 1 if the
 * ray crossed it (the caller continues without counting an event), -1 once a
 * path has crossed more than PATH_SAFETY_CROSSINGS of them (path_depth.h; the
 * caller stops and counts the path as one that reached the safety bound). */
QFN int pass_null_boundary(const SceneView* s, const SurfaceHit* sh, vec3 d, int* med, vec3* o, int* crossings) {
  if (s->mats[sh->mat].spec_kind != SPEC_NULL) return 0;
  *med = medium_after(s, sh->prim, d, *med);
  *o = spawn_ray_origin(s, sh, d);
  *crossings += 1;
  return *crossings > PATH_SAFETY_CROSSINGS ? -1 : 1;
}

/* Transmittance along a shadow ray from o (already offset off any surface)
 * in direction d over distance dist, starting in medium med: index-matched
 * boundaries are crossed (multiplying exp(-sigma_t length) of each medium
 * segment), any other surface blocks (a dielectric boundary included: its
 * refraction cannot be followed by a straight shadow ray). */
QFN vec3 shadow_transmittance(const SceneView* s, vec3 o, vec3 d, float dist, int med) {
  vec3 tr = v3s(1.0f);
  for (int k = 0; k < MEDIUM_SHADOW_CROSSINGS; ++k) {
    Hit h;
    if (!bvh_intersect(s->nodes, s->tris, o, d, dist, &h)) {
      if (med >= 0) tr = vmul(tr, medium_transmittance(&s->media[med], dist));
      return tr;
    }
    if (s->mats[s->shade[h.prim].material].spec_kind != SPEC_NULL) return v3s(0.0f);
    if (med >= 0) tr = vmul(tr, medium_transmittance(&s->media[med], h.t));
    med = medium_after(s, h.prim, d, med);
    /* The boundary point as surface_at finds it (intersect.h, tri_hit_point). */
    QG const TriVerts* tv = &s->tris[h.prim];
    vec3 p0 = v3ga(tv->p0), p1 = v3ga(tv->p1), p2 = v3ga(tv->p2);
    float err;
    vec3 p = tri_hit_point(tv, o, d, h.t, h.u, h.v, &err);
    vec3 ng = vcross(vsub(p1, p0), vsub(p2, p0));
    vec3 on = offset_ray_origin_err(p, err, ng, d, 1.0f);
    dist -= vlen(vsub(on, o));
    o = on;
    if (!(dist > 0.0f)) return tr;
  }
  return v3s(0.0f);
}

#endif
