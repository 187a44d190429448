/* surface.h: from a ray hit to what shading needs: position, normals, the
 * material's BSDF at that point (textures evaluated), emission. */
#ifndef QUASAR_SURFACE_H
#define QUASAR_SURFACE_H
#include "scene_view.h"
#include "intersect.h"
#include "bsdf.h"
#include "features.h"

typedef struct {
  vec3 p;      /* hit point */
  float p_err; /* bound on p's distance from the triangle's plane beyond what
                  offset_ray_origin covers (intersect.h, tri_hit_point) */
  vec3 ng;     /* geometric normal, unit, front side of the triangle's winding */
  vec3 ns;     /* shading normal, unit, on the same side as ng */
  float tu, tv; /* texture coordinates (or barycentrics when the mesh has none) */
  int prim;
  int mat;
  int light;   /* emitter index or -1 */
} SurfaceHit;

QFN SurfaceHit surface_at(const SceneView* s, vec3 o, vec3 d, Hit h) {
  SurfaceHit sh;
  QG const TriShade* ts = &s->shade[h.prim];
  sh.prim = h.prim;
  sh.mat = ts->material;
  sh.light = ts->light;
  /* The renderer stores TriShade in BVH leaf order and sets TriVerts.prim to
   * the leaf index (host/render/device_scene.cpp), so h.prim indexes both. */
  QG const TriVerts* tv = &s->tris[h.prim];
  vec3 p0 = v3ga(tv->p0), p1 = v3ga(tv->p1), p2 = v3ga(tv->p2);
  vec3 ng = vnormalize(vcross(vsub(p1, p0), vsub(p2, p0)));
  float w = 1.0f - h.u - h.v;
  /* From the barycentrics, or o + t d where the vertices are far (intersect.h, tri_hit_point). */
  sh.p = tri_hit_point(tv, o, d, h.t, h.u, h.v, &sh.p_err);
  sh.ng = ng;
  sh.ns = ng;
  if (ts->flags & TRI_HAS_NORMALS) {
    vec3 n0 = v3ga(ts->n0), n1 = v3ga(ts->n1), n2 = v3ga(ts->n2);
    vec3 ns = vnormalize(vadd(vadd(vscale(n0, w), vscale(n1, h.u)), vscale(n2, h.v)));
    /* Interpolated normals may point to the other side of the face near
     * silhouettes; keep them on the geometric side. */
    sh.ns = vdot(ns, ng) >= 0.0f ? ns : vneg(ns);
  }
  if (ts->flags & TRI_HAS_UV) {
    sh.tu = w * ts->uv[0] + h.u * ts->uv[2] + h.v * ts->uv[4];
    sh.tv = w * ts->uv[1] + h.u * ts->uv[3] + h.v * ts->uv[5];
  } else {
    sh.tu = h.u;
    sh.tv = h.v;
  }
  return sh;
}

/* The origin of a ray leaving the surface at sh in direction dir. */
QFN vec3 spawn_ray_origin(const SceneView* s, const SurfaceHit* sh, vec3 dir) {
  return offset_ray_origin_err(sh->p, sh->p_err, sh->ng, dir, s->p->ray_eps);
}

/* Diffuse albedo at a point: constant, solid 3D checkerboard, or image texture (nearest texel). */
QFN vec3 material_albedo(const SceneView* s, QG const Material* m, const SurfaceHit* sh) {
  vec3 kd = v3ga(m->kd);
#if QF_CHECKER
  if (m->tex_kind == TEX_CHECKER) {
    float inv = 1.0f / m->tex_scale;
    int cx = (int)floor(sh->p.x * inv), cy = (int)floor(sh->p.y * inv), cz = (int)floor(sh->p.z * inv);
    if (((cx + cy + cz) & 1) != 0) kd = v3ga(m->kd2);
  }
#endif
#if QF_TEXTURE_IMAGE
  if (m->tex_kind == TEX_IMAGE && m->tex_index >= 0) {
    QG const TextureInfo* ti = &s->tex[m->tex_index];
    float fu = sh->tu - floor(sh->tu), fv = sh->tv - floor(sh->tv);
    int x = clamp((int)(fu * (float)ti->width), 0, ti->width - 1);
    int y = clamp((int)((1.0f - fv) * (float)ti->height), 0, ti->height - 1);
    QG const float* t = s->texels + ti->offset + 3 * (y * ti->width + x);
    kd = v3(t[0], t[1], t[2]);
  }
#endif
  return kd;
}

QFN Bsdf material_bsdf(const SceneView* s, const SurfaceHit* sh) {
  QG const Material* m = &s->mats[sh->mat];
  Bsdf b;
  b.kd = material_albedo(s, m, sh);
  b.ks = v3ga(m->ks);
  b.n = m->phong_n;
  b.km = v3ga(m->km);
  b.spec_kind = m->spec_kind;
  b.ior = m->ior;
  return b;
}

/* Flips the normals to the side `wo` (pointing away from the surface) is on,
 * for two-sided materials. Returns 0 if the surface is seen from a back side
 * that does not scatter (one-sided material). Dielectrics keep their normal:
 * the side tells inside from outside. */
QFN int surface_orient(const SceneView* s, SurfaceHit* sh, vec3 wo) {
  QG const Material* m = &s->mats[sh->mat];
  if (m->spec_kind == SPEC_DIELECTRIC) return 1;
  if (vdot(wo, sh->ng) < 0.0f) {
    if (!m->two_sided) return 0;
    sh->ng = vneg(sh->ng);
    sh->ns = vneg(sh->ns);
  }
  return 1;
}

#endif
