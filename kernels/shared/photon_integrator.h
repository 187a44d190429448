/* photon_integrator.h: camera paths of the standard method (method.md eq. 5)
 * and of the quasi-specular method (eq. 13 main, eq. 15 alternative), one
 * code path: the rule table of camera_rules.h decides, at each
 * non-purely-specular vertex, which illumination component is convolved with
 * which part of the BSDF. In the standard method the quasi-specular set is
 * empty, so Fd is the whole non-specular BSDF.
 *
 * Emission reached by the camera ray (an emitting surface, or the environment
 * when the ray escapes) is added only when every event before it was purely
 * specular (the walk's `specular` flag: an event, not a vertex, so the lamp
 * seen in the mirror part of a diffuse-and-mirror surface counts); all other
 * light from emitters arrives through E0 at a vertex.
 *
 * E0's direct part (unless photons carry it, --photon-direct) is estimated at
 * a vertex by two strategies under MIS (power heuristic, as the path tracer):
 * next-event estimation over the parts E0's rule selects, and the scattering
 * the walk samples there: an emitter (or the environment) the next ray
 * reaches, after a sampled part that E0's rule selects, adds its share to the
 * direct layer. Light reached after a part the rule leaves out belongs to
 * other components at other vertices (photons), so it adds nothing, and the
 * next-event estimate of each direction and part weighs itself with the
 * complement of the share the sampled ray would take: each path is counted
 * once. At the path's last vertex (its Fd scattering would exceed BDD) the
 * sampled ray is traced once more for the emitter it reaches
 * (PHOTON_MIS_LAST_RAY; docs/method-notes.md gives the figures that chose it).
 *
 * Media (QF_MEDIA, method.md section 5): the camera path samples free flights
 * (medium.h); a volume scattering event is a vertex with F = p_g, truly
 * diffuse (Fd) or, for a quasi-specular medium in the quasi-specular method,
 * quasi-specular as a whole (Fs). The same rule table applies: E0 by
 * next-event estimation through transmittance plus caustic volume photons,
 * Eqc and Ed from volume photons (volume_gather.h). A quasi-specular volume
 * event does not increase nd; in the main variant a later Fs volume vertex
 * gathers nothing (the rules give Fd only), so only the first volume vertex
 * is ever used, while the alternative variant gathers E0 at every volume
 * vertex before the first Fd scattering (path_depth.h bounds the chain). Each volume
 * gather is corrected for the part of its ball beyond the plane of the last
 * surface the path left inside the medium (volume_gather.h). */
#ifndef QUASAR_PHOTON_INTEGRATOR_H
#define QUASAR_PHOTON_INTEGRATOR_H
#include "path_integrator.h"
#include "photon_tracer.h"
#include "camera_rules.h"
#include "kdtree.h"
#include "volume_gather.h"

typedef struct {
  vec3 v[LAYER_COUNT];
} Layers;

/* One photon's contribution: its tag selects the BSDF parts it is convolved
 * with (0 = not gathered here); k is the density-estimation kernel value,
 * k_half the same kernel over half the radius (0 outside it). */
QFN void gather_one(QG const Photon* q, const SurfaceHit* sh, const Bsdf* b, Frame f, vec3 wo_l, int parts_e0,
                    int parts_eqc, int parts_ed, float k, float k_half, float plane, vec3* acc, vec3* acc_half) {
  if (!kd_photon_accept(q, sh->p, sh->ng, KD_ACCEPT_COS, plane)) return;
  int parts = q->tag == TAG_E0 ? parts_e0 : (q->tag == TAG_EQC ? parts_eqc : parts_ed);
  if (!parts) return;
  /* A photon from either side of a rough dielectric; radiance takes the
   * (eta_o / eta_i)^2 of a transmission (bsdf.h). */
  vec3 wi_l = frame_to_local(f, v3ga(q->wi));
  vec3 fv = vmul(vscale(bsdf_eval(b, wo_l, wi_l, parts), bsdf_radiance_scale(b, wo_l, wi_l)), v3ga(q->power));
  acc[q->tag] = vadd(acc[q->tag], vscale(fv, k));
  *acc_half = vadd(*acc_half, vscale(fv, k_half));
}

/* The bias indicator (LAYER_BIAS): density estimation with radius r is
 * biased by about c r^2 (the curvature of the illumination over the disc or
 * ball), so the same estimate at r / 2, taken from the same photons, differs
 * from it by about (3/4) c r^2: E(r) - E(r/2) is measured per vertex and the
 * host turns it into a bias estimate of the image (4/3 of it, noise
 * subtracted; render/error_budget.cpp). Fixed radius only (--knn: 0). */

/* Radiance toward wo from the photons around sh, per tag, each convolved with
 * the BSDF parts its rule selects (parts_e0/eqc/ed; 0 = skip the tag). */
QFN void gather_photons(const SceneView* s, QG const Photon* ph, const SurfaceHit* sh, const Bsdf* b, Frame f,
                        vec3 wo_l, int parts_e0, int parts_eqc, int parts_ed, vec3 T, Layers* out) {
  QC const RenderParams* p = s->p;
  if (p->photon_count <= 0 || (parts_e0 | parts_eqc | parts_ed) == 0) return;
  vec3 acc[3];
  acc[0] = v3s(0.0f);
  acc[1] = v3s(0.0f);
  acc[2] = v3s(0.0f);
  vec3 acc_half = v3s(0.0f); /* every tag together, radius r / 2 */
  float r2 = p->radius * p->radius;
  /* Photons farther than the radius from the tangent plane belong to other surfaces. */
  float plane = p->radius;
  /* Each component has its own tree and only the trees a rule needs are
   * walked; or (tag_start[0] < 0, chosen by the host at BDD 0, where every
   * vertex needs all three) one tree holds every tag and is walked once. */
  int single = p->tag_start[0] < 0;
  for (int tag = 0; tag < (single ? 1 : 3); ++tag) {
    int parts = tag == TAG_E0 ? parts_e0 : (tag == TAG_EQC ? parts_eqc : parts_ed);
    int first = single ? 0 : p->tag_start[tag];
    int count = single ? p->photon_count : p->tag_start[tag + 1] - first;
    if (single) parts = parts_e0 | parts_eqc | parts_ed;
    if (!parts || count <= 0) continue;
    QG const Photon* tree = ph + first;
    if (p->knn > 0) {
      /* k nearest photons of this component: each component's density is
       * estimated on its own. */
      int idx[KD_KNN_MAX];
      float d2[KD_KNN_MAX];
      int n = kd_knn(tree, count, sh->p, r2, p->knn, idx, d2);
      float kr2 = 0.0f;
      for (int j = 0; j < n; ++j) kr2 = qmax(kr2, d2[j]);
      /* kr2: the k-th photon's d2, so that it gets weight zero (the
       * (k - 1) / (pi r^2) estimate, kdtree.h). With fewer than k photons in
       * the radius, the radius itself is the area. */
      if (n < p->knn) kr2 = r2;
      if (!(kr2 > 0.0f)) continue;
      vec3 unused = v3s(0.0f);
      for (int j = 0; j < n; ++j)
        gather_one(&tree[idx[j]], sh, b, f, wo_l, parts_e0, parts_eqc, parts_ed,
                   kd_kernel(p->gather_kernel, d2[j], kr2), 0.0f, plane, acc, &unused);
    } else {
      KdIter it;
      kd_iter_init(&it, sh->p, r2);
      int j;
      while ((j = kd_iter_next(&it, tree, count)) >= 0) {
        float d2 = kd_dist2(&tree[j], sh->p);
        gather_one(&tree[j], sh, b, f, wo_l, parts_e0, parts_eqc, parts_ed, kd_kernel(p->gather_kernel, d2, r2),
                   kd_kernel(p->gather_kernel, d2, 0.25f * r2), plane, acc, &acc_half);
      }
    }
  }
  out->v[LAYER_E0] = vadd(out->v[LAYER_E0], vmul(T, acc[TAG_E0]));
  out->v[LAYER_EQC] = vadd(out->v[LAYER_EQC], vmul(T, acc[TAG_EQC]));
  out->v[LAYER_ED] = vadd(out->v[LAYER_ED], vmul(T, acc[TAG_ED]));
  if (p->knn == 0)
    out->v[LAYER_BIAS] = vadd(out->v[LAYER_BIAS], vmul(T, vsub(vadd(vadd(acc[0], acc[1]), acc[2]), acc_half)));
}

/* After a surface event that sends the path along `d` into medium `med`
 * (or vacuum, -1): the surface's plane, its normal turned away from d, is the
 * boundary the next volume gathers are corrected against (volume_gather.h). */
QFN void camera_plane_after(const SurfaceHit* sh, vec3 d, int med, int* has_plane, vec3* plane_p, vec3* plane_n) {
  *has_plane = med >= 0;
  *plane_p = sh->p;
  *plane_n = vdot(sh->ng, d) > 0.0f ? vneg(sh->ng) : sh->ng;
}

/* The one part of a phase function, for rule_parts at volume events. */
#define PHASE_PART 1

/* 1: at the last vertex the sampled scattering is traced one ray further for
 * the emitter it reaches, so E0's direct part is under MIS there too; 0: the
 * path stops there and next-event estimation takes the direct light alone
 * (weight 1) for the parts whose scattering would end the path. */
#ifndef PHOTON_MIS_LAST_RAY
#define PHOTON_MIS_LAST_RAY 1
#endif

/* The camera rules at a volume event of the walk (method.md section 5): the
 * phase function is all Fd or all Fs; E0 by next-event estimation (unless
 * photons carry direct light; under MIS against phase sampling when mis) and
 * the volume photons of each tag the rule selects. T: the path's throughput
 * before the event's free-flight weight. Returns 1 if it estimated E0's
 * direct part by next-event estimation. */
QFN int camera_volume_vertex(const SceneView* s, QG const Photon* ph, const PathVertex* v, vec3 T, int med,
                             VertexRule rule, int is_fs, int mis, int has_plane, vec3 plane_p, vec3 plane_n, Rng* rng,
                             Layers* dst) {
  QC const RenderParams* p = s->p;
  QG const Medium* m = &s->media[med];
  vec3 x = v->p, wo = vneg(v->d);
  /* The phase function is one part, all Fd or all Fs: rule_parts then says
   * whether the rule takes it. */
  int fd = is_fs ? 0 : PHASE_PART, fs = is_fs ? PHASE_PART : 0;
  int take[3];
  take[TAG_E0] = rule_parts(rule.e0, fd, fs) != 0;
  take[TAG_EQC] = rule_parts(rule.eqc, fd, fs) != 0;
  take[TAG_ED] = rule_parts(rule.ed, fd, fs) != 0;
  vec3 Tv = vmul(T, v->ff.tr_pdf); /* for the photon estimate, which holds sigma_s */
  int nee = take[TAG_E0] && !(p->flags & PARAM_PHOTON_DIRECT);
  if (nee)
    dst->v[LAYER_DIRECT] =
        vadd(dst->v[LAYER_DIRECT], vmul(vmul(T, v->ff.weight), nee_volume(s, x, v->d, med, mis, rng)));
  vec3 acc[3], acc_h[3]; /* acc_h: the same gathers at radius r / 2 */
  if (p->tag_start[0] < 0) {
    volume_gather2(ph, p->photon_count, x, wo, m->g, p->radius, take, acc, acc_h); /* one tree, all tags */
  } else {
    for (int tag = 0; tag < 3; ++tag) {
      acc[tag] = acc_h[tag] = v3s(0.0f);
      if (!take[tag]) continue;
      int only[3];
      only[0] = tag == 0;
      only[1] = tag == 1;
      only[2] = tag == 2;
      vec3 one[3], one_half[3];
      volume_gather2(ph + p->tag_start[tag], p->tag_start[tag + 1] - p->tag_start[tag], x, wo, m->g, p->radius,
                     only, one, one_half);
      acc[tag] = one[tag];
      acc_h[tag] = one_half[tag];
    }
  }
  vec3 Tv_half = Tv;
  if (has_plane) {
    float h = vdot(vsub(plane_p, x), plane_n);
    Tv = vscale(Tv, 1.0f / volume_ball_inside_fraction(h, p->radius));
    Tv_half = vscale(Tv_half, 1.0f / volume_ball_inside_fraction(h, 0.5f * p->radius));
  }
  dst->v[LAYER_E0] = vadd(dst->v[LAYER_E0], vmul(Tv, acc[TAG_E0]));
  dst->v[LAYER_EQC] = vadd(dst->v[LAYER_EQC], vmul(Tv, acc[TAG_EQC]));
  dst->v[LAYER_ED] = vadd(dst->v[LAYER_ED], vmul(Tv, acc[TAG_ED]));
  dst->v[LAYER_BIAS] = vadd(dst->v[LAYER_BIAS], vsub(vmul(Tv, vadd(vadd(acc[0], acc[1]), acc[2])),
                                                     vmul(Tv_half, vadd(vadd(acc_h[0], acc_h[1]), acc_h[2]))));
  return nee;
}

/* One camera path of the photon methods; adds its layers into *out. Light
 * the path finds after a user max_depth cut it (path_depth.h) goes to
 * out->v[LAYER_CUT] instead. Returns 1 if the path reached the safety bound.
 * The walk (path_walk.h) brings the path from event to event; here are the
 * camera rules (camera_rules.h), the gathers, and the diffuse counter nd:
 * an Fd scattering spends one unit of BDD and the path ends past BDD. */
QFN int photon_camera_sample(const SceneView* s, QG const Photon* ph, vec3 o, vec3 d, Rng* rng, Layers* out) {
  QC const RenderParams* p = s->p;
  Layers past_cap; /* what the path finds once past the cap */
  for (int l = 0; l < LAYER_COUNT; ++l) past_cap.v[l] = v3s(0.0f);
  int safety = 0;
  int nd = 0;    /* truly diffuse scatterings so far */
  int first = 1; /* no non-purely-specular vertex visited yet (so every event before was purely specular) */
  int photon_direct = (p->flags & PARAM_PHOTON_DIRECT) != 0;
  int rays = 0; /* counted by nee_direct; not reported for the photon methods */
  /* The last surface the path left into a medium: a point of its plane and
   * the unit normal facing away from the medium (no plane yet: has_plane 0). */
  int has_plane = 0;
  vec3 plane_p = v3s(0.0f), plane_n = v3s(0.0f);
  /* MIS of E0's direct part: the solid-angle pdf of the scattering just
   * sampled (all parts, as nee_direct_mis weighs) when an emitter the ray
   * reaches is direct light of the last vertex's E0, else 0; mis_p that vertex. */
  float mis_pdf = 0.0f;
  vec3 mis_p = o;
  int last_ray = 0; /* 1: the path has ended, its last sampled ray only looks for an emitter */
  PathState w = walk_camera_start(s, o, d);
  PathVertex v;
  for (;;) {
    int ev = walk_step(s, &w, &v, rng);
    /* Emission after purely specular events only (w.specular): a mirror part
     * sampled at a diffuse-and-mirror vertex is such an event, though the
     * vertex has cleared `first` (method.md section 3); after a vertex, the
     * sampled ray's MIS share of the vertex's direct light. */
    if (v.at == VERTEX_SURFACE && v.sh.light >= 0) {
      Layers* dst_in = v.cut_in ? &past_cap : out;
      if (w.specular) {
        dst_in->v[LAYER_EMIT] = vadd(dst_in->v[LAYER_EMIT], vmul(v.T_in, v.Le));
      } else if (mis_pdf > 0.0f) {
        float wb = mis_power(mis_pdf, light_pdf(s, v.sh.light, v.sh.prim, mis_p, v.sh.p, v.sh.ng));
        dst_in->v[LAYER_DIRECT] = vadd(dst_in->v[LAYER_DIRECT], vscale(vmul(v.T_in, v.Le), wb));
      }
    }
#if QF_ENVIRONMENT_LIGHT
    /* The environment is an emitter like the others: seen directly or
     * through purely specular events only; after a vertex its light arrives
     * by E0 (next-event estimation with the sampled ray's MIS share, or
     * environment photons). */
    if (ev == WALK_ESCAPED && environment_index(s) >= 0 && (w.specular || mis_pdf > 0.0f)) {
      int env = environment_index(s);
      Layers* dst_in = w.cut ? &past_cap : out;
      vec3 Le = vmul(w.T, v3ga(s->lights[env].value));
      if (w.specular)
        dst_in->v[LAYER_EMIT] = vadd(dst_in->v[LAYER_EMIT], Le);
      else
        dst_in->v[LAYER_DIRECT] =
            vadd(dst_in->v[LAYER_DIRECT], vscale(Le, mis_power(mis_pdf, environment_pdf(s, env))));
    }
#endif
    if (last_ray && ev != WALK_CROSSED) break;
    if (ev == WALK_CROSSED) {
      /* A medium's boundary; not a transparent sensor within a medium. */
      if (s->shade[v.sh.prim].medium >= 0) camera_plane_after(&v.sh, w.d, w.med, &has_plane, &plane_p, &plane_n);
      continue;
    }
    if (ev != WALK_SURFACE && ev != WALK_VOLUME) {
      safety = ev == WALK_SAFETY;
      break;
    }
    Layers* dst = w.cut ? &past_cap : out;
    mis_pdf = 0.0f;
    mis_p = v.p;
    if (ev == WALK_VOLUME) {
      int is_fs = medium_is_fs(&s->media[w.med], p->method);
      /* The phase sample is followed (at the last vertex, one ray further). */
      int mis = PHOTON_MIS_LAST_RAY || is_fs || nd < p->bdd;
      int nee = camera_volume_vertex(s, ph, &v, w.T, w.med, camera_rule(p->variant, p->bdd, first, nd), is_fs, mis,
                                     has_plane, plane_p, plane_n, rng, dst);
      first = 0;
      if (!walk_scatter(s, &w, &v, rng)) break;
      if (nee && mis) mis_pdf = hg_eval(s->media[w.med].g, vdot(v.d, w.d));
      if (!is_fs) {
        nd += 1;
        if (nd > p->bdd) {
          if (!(mis_pdf > 0.0f)) break;
          last_ray = 1;
        }
      }
      continue;
    }
    int fs_parts = 0, fd_parts = 0;
    int mis_parts = 0; /* the parts whose sampled ray takes an MIS share of the direct light */
    if (!bsdf_smooth_dielectric(&v.b)) {
      int present = (bsdf_part_albedo(&v.b, PART_DIFFUSE) > 0.0f ? PART_DIFFUSE : 0) |
                    (bsdf_part_albedo(&v.b, PART_LOBE) > 0.0f ? PART_LOBE : 0);
      fs_parts = material_fs_parts(s, v.sh.mat, p->method) & present;
      fd_parts = present & ~fs_parts;
    }
    if (fs_parts | fd_parts) {
      VertexRule rule = camera_rule(p->variant, p->bdd, first, nd);
      int parts_e0 = rule_parts(rule.e0, fd_parts, fs_parts);
      if (parts_e0 && !photon_direct) {
        /* The parts whose sampled ray is followed: all of them, or (no last
         * ray) those whose scattering does not end the path. */
        mis_parts = parts_e0 & (PHOTON_MIS_LAST_RAY || nd < p->bdd ? (fs_parts | fd_parts) : fs_parts);
        dst->v[LAYER_DIRECT] =
            vadd(dst->v[LAYER_DIRECT],
                 vmul(w.T, nee_direct_parts(s, &v.sh, &v.b, v.f, v.wo_l, parts_e0, mis_parts, walk_parts(&w), w.med, rng, &rays)));
      }
      gather_photons(s, ph, &v.sh, &v.b, v.f, v.wo_l, parts_e0, rule_parts(rule.eqc, fd_parts, fs_parts),
                     rule_parts(rule.ed, fd_parts, fs_parts), w.T, dst);
      first = 0;
    }
    /* Scatter: S, Fs or Fd chosen by albedo; Fd spends one unit of BDD. */
    if (!walk_scatter(s, &w, &v, rng)) break;
    if (v.bs.part & mis_parts) mis_pdf = bsdf_pdf(&v.b, v.wo_l, v.bs.wi, walk_parts(&w));
    if (v.bs.part != PART_SPEC && !(v.bs.part & fs_parts)) {
      nd += 1;
      if (nd > p->bdd) {
        if (!(mis_pdf > 0.0f)) break;
        last_ray = 1; /* traced for its emitter only */
      }
    }
    camera_plane_after(&v.sh, w.d, w.med, &has_plane, &plane_p, &plane_n);
  }
  for (int l = 1; l < LAYER_SUMMED; ++l) out->v[LAYER_CUT] = vadd(out->v[LAYER_CUT], past_cap.v[l]);
  return safety;
}

#endif
