/* path_integrator.h: the unbiased reference, a unidirectional path tracer
 * with next-event estimation and multiple importance sampling (Veach's power
 * heuristic) against BSDF sampling. Every photon-map estimator is checked
 * against it (method.md section 7), so it is written plainly.
 *
 * Russian roulette: walk_pt_start's (path_walk.h): no absorption before
 * WALK_RR_DEPTH events and then survival by throughput as Mitsuba 3's path
 * integrator does (WALK_PT_THROUGHPUT_RR; 0 gives the choice of BSDF part by
 * albedo of every other path). Path length: one rule for every integrator,
 * path_depth.h (no depth limit by default). */
#ifndef QUASAR_PATH_INTEGRATOR_H
#define QUASAR_PATH_INTEGRATOR_H
#include "path_walk.h"
#include "camera.h"

/* A shadow ray stops this share of its length short of the sampled light
 * point, so that it does not hit the emitter it aims at. */
#define SHADOW_RAY_SHORTEN 1e-4f

/* Next-event estimation at a surface point, in three steps so that the
 * wavefront tracer (kernels/path_wavefront.cl) can trace the shadow ray in a
 * stage of its own: nee_direct_sample draws the light sample and builds the
 * shadow ray, nee_direct_mis weighs it against BSDF sampling, and
 * nee_direct_value is the estimate given the ray's transmittance.
 *
 * The estimate is f * Li * cos / pdf over the BSDF parts `parts`. The parts
 * in mis_parts take the MIS weight (power heuristic) against BSDF sampling,
 * the walk's choice among all parts (pdf over all parts, as the BSDF-sampled
 * hit of an emitter weighs itself); the other parts of `parts`, whose light
 * no BSDF-sampled ray collects (the photon methods' last vertex, method.md),
 * weight 1. Each direction's weights then sum to one over the two
 * strategies, so each path is counted once. */
typedef struct {
  vec3 o, d;      /* the shadow ray, o offset off the surface */
  float dist;     /* its length */
  int med;        /* the medium it starts in (-1 vacuum) */
  vec3 f_li;      /* f * Li of the parts under MIS (radiance-scaled across a transmission) */
  vec3 f_li_alone; /* f * Li of the parts that weight 1 */
  int alone;      /* some parts weight 1 */
  int mis;        /* some parts are under MIS */
  float cos_l;    /* |cos| at the surface point */
  vec3 wi_l;      /* toward the light, in the surface frame */
  float pdf;      /* the light sample's solid-angle pdf */
  int light;      /* and its light */
  int delta;      /* a delta light: no MIS */
} NeeSample;

/* Draws the light sample at a surface point with BSDF b in local frame f
 * (med: the medium the point is in, -1 vacuum) and counts a shadow ray in
 * *rays. Returns 0 if it carries nothing (then no shadow ray is needed). */
QFN int nee_direct_sample(const SceneView* s, const SurfaceHit* sh, const Bsdf* b, Frame f, vec3 wo_l, int parts,
                          int mis_parts, int med, Rng* rng, int* rays, NeeSample* n) {
  float u0 = rng_u01(rng), u1, u2;
  rng_2d(rng, &u1, &u2);
  LightSample ls;
  if (!light_sample(s, sh->p, u0, u1, u2, &ls)) return 0;
  vec3 wi_l = frame_to_local(f, ls.wi);
  /* Above the surface, or below it through a rough dielectric's lobe; the
   * shading and geometric normals must agree on the side. */
  if (!(wi_l.z > 0.0f) && !(bsdf_rough_dielectric(b) && wi_l.z < 0.0f)) return 0;
  if ((vdot(ls.wi, sh->ng) > 0.0f) != (wi_l.z > 0.0f)) return 0;
  /* Radiance: (eta_o / eta_i)^2 across a transmission (bsdf.h). */
  float scale = bsdf_radiance_scale(b, wo_l, wi_l);
  int shared = parts & mis_parts, alone = parts & ~mis_parts;
  vec3 fv = shared ? vscale(bsdf_eval(b, wo_l, wi_l, shared), scale) : v3s(0.0f);
  vec3 fv_alone = alone ? vscale(bsdf_eval(b, wo_l, wi_l, alone), scale) : v3s(0.0f);
  if (vmaxc(vadd(fv, fv_alone)) <= 0.0f) return 0;
  n->o = spawn_ray_origin(s, sh, ls.wi);
  *rays += 1; /* one shadow ray (through media: one per call, whatever its segments) */
#if QF_MEDIA
  if ((wi_l.z > 0.0f) != (wo_l.z > 0.0f)) med = medium_after(s, sh->prim, ls.wi, med); /* the far side's medium */
#endif
  n->d = ls.wi;
  n->dist = ls.dist * (1.0f - SHADOW_RAY_SHORTEN);
  n->med = med;
  n->f_li = vmul(fv, ls.li);
  n->f_li_alone = vmul(fv_alone, ls.li);
  n->alone = alone != 0;
  n->mis = shared != 0;
  n->cos_l = fabs(wi_l.z);
  n->wi_l = wi_l;
  n->pdf = ls.pdf;
  n->light = ls.light;
  n->delta = ls.delta;
  return 1;
}

/* The MIS weight of the light sample n's MIS parts against BSDF sampling,
 * whose pdf is that of the path's choice among pdf_parts (walk_parts). */
QFN float nee_direct_mis(const SceneView* s, const Bsdf* b, vec3 wo_l, const NeeSample* n, int pdf_parts) {
  QG const Light* l = &s->lights[n->light];
  if (n->mis && !n->delta && !(l->flags & LIGHT_INVISIBLE))
    return mis_power(n->pdf, bsdf_pdf(b, wo_l, n->wi_l, pdf_parts));
  return 1.0f;
}

/* f * Li * tr * cos / pdf with MIS weight w on the MIS parts. */
QFN vec3 nee_direct_value(const NeeSample* n, vec3 tr, float w) {
  if (!n->alone) return vscale(vmul(n->f_li, tr), n->cos_l * w);
  return vscale(vmul(vadd(vscale(n->f_li, w), n->f_li_alone), tr), n->cos_l);
}

/* Next-event estimation at a surface point with BSDF b in local frame f over
 * `parts`, those in mis_parts under MIS (above). med: the medium the point
 * is in (-1 vacuum); with media the shadow ray carries the transmittance
 * through index-matched boundaries (medium.h). */
QFN vec3 nee_direct_parts(const SceneView* s, const SurfaceHit* sh, const Bsdf* b, Frame f, vec3 wo_l, int parts,
                          int mis_parts, int pdf_parts, int med, Rng* rng, int* rays) {
  NeeSample n;
  if (!nee_direct_sample(s, sh, b, f, wo_l, parts, mis_parts, med, rng, rays, &n)) return v3s(0.0f);
  vec3 tr = walk_shadow(s, n.o, n.d, n.dist, n.med);
  if (!(vmaxc(tr) > 0.0f)) return v3s(0.0f);
  return nee_direct_value(&n, tr, nee_direct_mis(s, b, wo_l, &n, pdf_parts));
}


/* Next-event estimation at a volume point x in medium med, the ray arriving
 * along unit direction d: p_g(d . wi) Li Tr / pdf, with the MIS weight
 * against phase-function sampling when use_mis. */
QFN vec3 nee_volume(const SceneView* s, vec3 x, vec3 d, int med, int use_mis, Rng* rng) {
  float u0 = rng_u01(rng), u1, u2;
  rng_2d(rng, &u1, &u2);
  LightSample ls;
  if (!light_sample(s, x, u0, u1, u2, &ls)) return v3s(0.0f);
  float g = s->media[med].g;
  float ph = hg_eval(g, vdot(d, ls.wi));
  if (!(ph > 0.0f)) return v3s(0.0f);
  vec3 tr = shadow_transmittance(s, x, ls.wi, ls.dist * (1.0f - SHADOW_RAY_SHORTEN), med);
  if (!(vmaxc(tr) > 0.0f)) return v3s(0.0f);
  float w = 1.0f;
  QG const Light* l = &s->lights[ls.light];
  if (use_mis && !ls.delta && !(l->flags & LIGHT_INVISIBLE)) w = mis_power(ls.pdf, ph);
  return vscale(vmul(ls.li, tr), ph * w);
}

/* The reflected light of a path tracer path split the way the standard
 * method's camera rules (camera_rules.h with Fs = 0) at BDD p->bdd assign it
 * to layers, so that each photon-method layer has an independent estimate
 * (tests/render/test_photon_methods.cpp): light arriving at a
 * non-purely-specular vertex after nd_before non-specular scatterings, over
 * spec_run purely specular ones from the emitter, is direct (spec_run 0) or
 * caustic (E0) while nd_before <= BDD, else diffuse (Ed). Volume scattering
 * counts as non-specular. */
#define PT_SPLIT_DIRECT 0
#define PT_SPLIT_E0 1
#define PT_SPLIT_ED 2
QFN int pt_split_class(int nd_before, int spec_run, int bdd) {
  if (nd_before > bdd) return PT_SPLIT_ED;
  return spec_run == 0 ? PT_SPLIT_DIRECT : PT_SPLIT_E0;
}

/* The estimators' state of one camera path (private to a work-item in the
 * megakernel, in global memory between the wavefront's stages). */
typedef struct {
  vec3 L, Lemit, Lcut; /* reflected and emitted light, and the meter's (past a user max_depth) */
  vec3 Ls[3];          /* L split by pt_split_class */
  int nd, spec_run;    /* non-specular scatterings so far; purely specular ones since the last */
  float last_pdf;      /* solid-angle pdf of the last non-specular sample (0 after a purely specular one) */
  vec3 last_p;
  int safety;          /* the path reached the safety bound of path_depth.h */
} PtEstimate;

QFN PtEstimate pt_estimate_start(vec3 o) {
  PtEstimate e;
  e.L = v3s(0.0f);
  e.Lemit = v3s(0.0f);
  e.Lcut = v3s(0.0f);
  /* No loops in these three functions: a loop inside a wavefront stage keeps
   * PoCL from vectorising it across work-items (docs/performance.md). */
  e.Ls[0] = e.Ls[1] = e.Ls[2] = v3s(0.0f);
  e.nd = 0;
  e.spec_run = 0;
  e.last_pdf = 0.0f;
  e.last_p = o;
  e.safety = 0;
  return e;
}

/* Light c found from a vertex: the meter's when cut, else L and its layer k. */
QFN void pt_add(PtEstimate* e, int cut, int k, vec3 c) {
  if (cut) {
    e->Lcut = vadd(e->Lcut, c);
  } else {
    e->L = vadd(e->L, c);
    e->Ls[k] = vadd(e->Ls[k], c);
  }
}

/* A next-event estimate whose shadow ray is still to be traced (the
 * wavefront's shade stage leaves it for its shadow stage). */
typedef struct {
  NeeSample n;
  float w;  /* MIS weight */
  vec3 T;   /* the path throughput at the vertex */
  int cut;  /* for pt_add */
  int k;
  int live; /* 1: a shadow ray to trace */
} PtShadow;

/* Adds the deferred estimate sh given its shadow ray's transmittance tr. */
QFN void pt_shadow_resolve(PtEstimate* e, const PtShadow* sh, vec3 tr) {
  vec3 nee = vmaxc(tr) > 0.0f ? nee_direct_value(&sh->n, tr, sh->w) : v3s(0.0f);
  pt_add(e, sh->cut, sh->k, vmul(sh->T, nee));
}

/* The path tracer at the event ev that the walk (path_walk.h) just reached
 * at v: the emission the path meets there (an emitting surface, or the
 * environment when it escapes; MIS against next-event estimation unless
 * every event before was purely specular), next-event estimation at a
 * surface event and, in media, at a volume event (MIS against the phase
 * function), the meter's routing of what the path finds past the cap, and
 * the scattering. Returns 1 if the path goes on (walk_step again), else 0.
 * With defer the surface event's shadow ray is left in *sh (sh->live) for
 * the caller to trace and pt_shadow_resolve, else it is traced here. */
QFN int pt_vertex(const SceneView* s, PtEstimate* e, PathState* w, PathVertex* v, int ev, Rng* rng, int* rays,
                  PtShadow* sh, int defer) {
  sh->live = 0;
  if (v->at == VERTEX_SURFACE && v->sh.light >= 0) {
    vec3 Le = vmul(v->T_in, v->Le);
    if (w->specular) {
      vec3* acc_emit = v->cut_in ? &e->Lcut : &e->Lemit;
      *acc_emit = vadd(*acc_emit, Le);
    } else {
      /* After a purely specular bounce (last_pdf = 0) next-event estimation
       * could not have found this light: the BSDF path takes it all. */
      float wl = e->last_pdf > 0.0f
                     ? mis_power(e->last_pdf, light_pdf(s, v->sh.light, v->sh.prim, e->last_p, v->sh.p, v->sh.ng))
                     : 1.0f;
      pt_add(e, v->cut_in, pt_split_class(e->nd - 1, e->spec_run, s->p->bdd), vscale(Le, wl));
    }
  }
#if QF_ENVIRONMENT_LIGHT
  if (ev == WALK_ESCAPED && environment_index(s) >= 0) {
    /* The environment, the same estimator as an emitter the path meets. */
    int env = environment_index(s);
    vec3 Le = vmul(w->T, v3ga(s->lights[env].value));
    if (w->specular) {
      vec3* acc_emit = w->cut ? &e->Lcut : &e->Lemit;
      *acc_emit = vadd(*acc_emit, Le);
    } else {
      float wl = e->last_pdf > 0.0f ? mis_power(e->last_pdf, environment_pdf(s, env)) : 1.0f;
      vec3* acc = w->cut ? &e->Lcut : &e->L;
      *acc = vadd(*acc, vscale(Le, wl));
    }
  }
#endif
  if (ev == WALK_CROSSED) return 1;
  if (ev != WALK_SURFACE && ev != WALK_VOLUME) {
    e->safety = ev == WALK_SAFETY;
    return 0;
  }
  int k = pt_split_class(e->nd, 0, s->p->bdd); /* the layer of light found from here, unless cut */
  if (ev == WALK_VOLUME) {
    pt_add(e, w->cut, k, vmul(vmul(w->T, v->ff.weight), nee_volume(s, v->p, v->d, w->med, 1, rng)));
    if (!walk_scatter(s, w, v, rng)) return 0;
    e->nd += 1;
    e->spec_run = 0;
    e->last_pdf = hg_eval(s->media[w->med].g, vdot(v->d, w->d));
  } else {
    if (!bsdf_smooth_dielectric(&v->b)) {
      vec3 nee = v3s(0.0f);
      NeeSample n;
      if (nee_direct_sample(s, &v->sh, &v->b, v->f, v->wo_l, PART_NONSPEC, PART_NONSPEC, w->med, rng, rays, &n)) {
        if (defer) {
          sh->n = n;
          sh->w = nee_direct_mis(s, &v->b, v->wo_l, &n, walk_parts(w));
          sh->T = w->T;
          sh->cut = w->cut;
          sh->k = k;
          sh->live = 1;
        } else {
          vec3 tr = walk_shadow(s, n.o, n.d, n.dist, n.med);
          if (vmaxc(tr) > 0.0f) nee = nee_direct_value(&n, tr, nee_direct_mis(s, &v->b, v->wo_l, &n, walk_parts(w)));
        }
      }
      if (!sh->live) pt_add(e, w->cut, k, vmul(w->T, nee));
    }
    if (!walk_scatter(s, w, v, rng)) return 0;
    if (v->bs.part == PART_SPEC) {
      e->spec_run += 1;
    } else {
      e->nd += 1;
      e->spec_run = 0;
    }
    /* MIS needs the pdf of the whole sampling strategy (all parts). */
    e->last_pdf = v->bs.part == PART_SPEC ? 0.0f : bsdf_pdf(&v->b, v->wo_l, v->bs.wi, walk_parts(w));
  }
  e->last_p = v->p;
  return 1;
}

/* One camera path from o along unit d: its estimate, the closest-hit and
 * shadow rays it traced added to *rays. */
QFN PtEstimate path_trace_sample(const SceneView* s, vec3 o, vec3 d, Rng* rng, int* rays) {
  PtEstimate e = pt_estimate_start(o);
  PathState w = walk_pt_start(s, o, d);
  PathVertex v;
  PtShadow sh;
  for (;;) {
    int ev = walk_step(s, &w, &v, rng);
    if (!pt_vertex(s, &e, &w, &v, ev, rng, rays, &sh, 0)) break;
  }
  *rays += w.rays;
  return e;
}

/* The sums of one pixel's samples in a launch: beauty (reflected plus
 * emitted), the directly seen emission, the reflected light split by
 * pt_split_class and the meter's estimate of the light a user max_depth cut
 * (path_depth.h; zero without a cap). Samples that are not finite are
 * dropped and counted (nbad), paths that reached the safety bound counted
 * (nsafety). */
typedef struct {
  vec3 sum, sum_e, sum_cut, sum_s[3];
  int nbad, nsafety;
  int rays; /* closest-hit and shadow rays traced */
} PtPixel;

QFN PtPixel pt_pixel_start(void) {
  PtPixel q;
  q.sum = q.sum_e = q.sum_cut = v3s(0.0f);
  q.sum_s[0] = q.sum_s[1] = q.sum_s[2] = q.sum;
  q.nbad = q.nsafety = q.rays = 0;
  return q;
}

QFN void pt_pixel_add(PtPixel* q, const PtEstimate* e) {
  q->nsafety += e->safety;
  vec3 beauty = vadd(e->L, e->Lemit);
  if (visfinite(beauty) && visfinite(e->Lemit) && visfinite(e->Lcut)) {
    q->sum = vadd(q->sum, beauty);
    q->sum_e = vadd(q->sum_e, e->Lemit);
    q->sum_cut = vadd(q->sum_cut, e->Lcut);
    q->sum_s[0] = vadd(q->sum_s[0], e->Ls[0]);
    q->sum_s[1] = vadd(q->sum_s[1], e->Ls[1]);
    q->sum_s[2] = vadd(q->sum_s[2], e->Ls[2]);
  } else {
    q->nbad += 1;
  }
}

QSTATIC_ASSERT(pt_pixel_write_layers, LAYER_COUNT == 8); /* pt_pixel_write names each layer */
/* Writes the launch's mean of pixel i of the tile (params->spp samples):
 * LAYER_COUNT * 3 floats at out, the counts at bad[2 i], bad[2 i + 1] and rays_out[i]. */
QFN void pt_pixel_write(const PtPixel* q, int spp, QG float* out, QG int* bad, QG int* rays_out, int i) {
  float inv = 1.0f / (float)spp;
  QG float* o = out + (size_t)i * (LAYER_COUNT * 3);
  /* Every layer is written (none by a loop: pt_estimate_start). */
  vstore3(o + 3 * LAYER_EQC, v3s(0.0f));
  vstore3(o + 3 * LAYER_BIAS, v3s(0.0f));
  vstore3(o + 3 * LAYER_BEAUTY, vscale(q->sum, inv));
  vstore3(o + 3 * LAYER_EMIT, vscale(q->sum_e, inv));
  /* The reflected light split as the standard method's layers at params->bdd
   * would hold it (pt_split_class). */
  vstore3(o + 3 * LAYER_DIRECT, vscale(q->sum_s[PT_SPLIT_DIRECT], inv));
  vstore3(o + 3 * LAYER_E0, vscale(q->sum_s[PT_SPLIT_E0], inv));
  vstore3(o + 3 * LAYER_ED, vscale(q->sum_s[PT_SPLIT_ED], inv));
  vstore3(o + 3 * LAYER_CUT, vscale(q->sum_cut, inv));
  bad[2 * i] = q->nbad;
  bad[2 * i + 1] = q->nsafety;
  rays_out[i] = q->rays;
}


#endif
