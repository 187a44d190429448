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
  int kind;    /* PRIM_TRIANGLE, PRIM_SPHERE, PRIM_DISK (TriVerts.kind) */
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
  sh.kind = PRIM_TRIANGLE;
#if QF_ANALYTIC
  sh.kind = tv->kind;
  if (tv->kind == PRIM_SPHERE) {
    /* Exact normal (outward: a sphere's front is its outside) and the
     * icosphere's longitude / latitude (shapes.cpp) in the object's axes:
     * x and y in n1 and n2, z = uv[1] (x cross y) (scene_loader.cpp). */
    vec3 n;
    sh.p = sphere_hit_point(tv, o, d, h.t, &n, &sh.p_err);
    sh.ng = n;
    sh.ns = n;
    vec3 ax = v3ga(ts->n1), ay = v3ga(ts->n2), az = vscale(vcross(ax, ay), ts->uv[1]);
    sh.tu = 0.5f + atan2(vdot(n, az), vdot(n, ax)) * Q_INV_2PI;
    sh.tv = 0.5f + asin(clamp(vdot(n, ay), -1.0f, 1.0f)) * Q_INV_PI;
    return sh;
  }
  if (tv->kind == PRIM_DISK) {
    /* Front along the disk's normal; (radius fraction, angle / 2 pi) in the
     * normal's deterministic frame. */
    vec3 n = v3ga(tv->p1);
    sh.p = disk_hit_point(tv, o, d, h.t, &sh.p_err);
    sh.ng = n;
    sh.ns = n;
    Frame f = frame_from(n);
    vec3 pc = vsub(sh.p, v3ga(tv->p0));
    float x = vdot(pc, f.t), y = vdot(pc, f.b);
    sh.tu = sqrt(x * x + y * y) / tv->p2[0];
    float phi = atan2(y, x);
    sh.tv = (phi < 0.0f ? phi + 2.0f * M_PI_F : phi) * Q_INV_2PI;
    return sh;
  }
#endif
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
#if QF_ANALYTIC
  if (sh->kind != PRIM_TRIANGLE) return offset_ray_origin_analytic(sh->p, sh->p_err, sh->ng, dir);
#endif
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
  b.mf_kind = m->mf_kind;
  b.ax = qmax(m->alpha_u, GGX_ALPHA_MIN);
  b.ay = qmax(m->alpha_v, GGX_ALPHA_MIN);
  b.eta = v3ga(m->mf_eta);
  b.k = v3ga(m->mf_k);
  b.fdr = m->mf_fdr;
  b.dsel = m->mf_dsel;
  b.nonlinear = m->mf_nonlinear;
  b.table = 0;
#if QF_MICROFACET
  if (m->mf_kind == MF_PLASTIC && m->mf_table >= 0) b.table = s->texels + m->mf_table;
#endif
  return b;
}

/* The local shading frame, z = ns. An anisotropic microfacet material
 * (alpha_u != alpha_v) on a triangle with texture coordinates takes its
 * tangent t from the triangle's dp/du, projected into the plane of ns (so
 * alpha_u acts along the texture's u direction); every other case, and a
 * degenerate dp/du, the deterministic frame of the normal (frame_from, Duff
 * et al. 2017). Called after surface_orient, so t is the same on both sides
 * and b = n x t follows the side. */
QFN Frame surface_frame(const SceneView* s, const SurfaceHit* sh) {
#if QF_MICROFACET
  QG const Material* m = &s->mats[sh->mat];
  QG const TriShade* ts = &s->shade[sh->prim];
  if (m->mf_kind != MF_NONE && m->alpha_u != m->alpha_v && (ts->flags & TRI_HAS_UV)) {
    QG const TriVerts* tv = &s->tris[sh->prim];
    vec3 p0 = v3ga(tv->p0), e1 = vsub(v3ga(tv->p1), p0), e2 = vsub(v3ga(tv->p2), p0);
    float du1 = ts->uv[2] - ts->uv[0], dv1 = ts->uv[3] - ts->uv[1];
    float du2 = ts->uv[4] - ts->uv[0], dv2 = ts->uv[5] - ts->uv[1];
    float det = du1 * dv2 - du2 * dv1;
    if (det != 0.0f) {
      vec3 dpdu = vscale(vsub(vscale(e1, dv2), vscale(e2, dv1)), 1.0f / det);
      vec3 t = vsub(dpdu, vscale(sh->ns, vdot(dpdu, sh->ns)));
      float l2 = vlen2(t);
      if (l2 > 1e-12f * vlen2(dpdu) && l2 > 0.0f) {
        Frame f;
        f.n = sh->ns;
        f.t = vscale(t, 1.0f / sqrt(l2));
        f.b = vcross(f.n, f.t);
        return f;
      }
    }
  }
#endif
  (void)s;
  return frame_from(sh->ns);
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
