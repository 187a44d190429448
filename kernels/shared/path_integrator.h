/* path_integrator.h: the unbiased reference, a unidirectional path tracer
 * with next-event estimation and multiple importance sampling (Veach's power
 * heuristic) against BSDF sampling. Every photon-map estimator is checked
 * against it (method.md section 7), so it is written plainly.
 *
 * Russian roulette: walk_pt_start's (path_walk.h): the choice of BSDF part by
 * albedo like every path or, with WALK_PT_THROUGHPUT_RR, no absorption before
 * WALK_RR_DEPTH events and then survival by throughput as Mitsuba 3's path
 * integrator does. Path length: one rule for every integrator,
 * path_depth.h (no depth limit by default). */
#ifndef QUASAR_PATH_INTEGRATOR_H
#define QUASAR_PATH_INTEGRATOR_H
#include "path_walk.h"

/* A shadow ray stops this share of its length short of the sampled light
 * point, so that it does not hit the emitter it aims at. */
#define SHADOW_RAY_SHORTEN 1e-4f

/* Next-event estimation at a surface point with BSDF b in local frame f,
 * returning f * Li * cos / pdf with the MIS weight against BSDF sampling.
 * med: the medium the point is in (-1 vacuum); with media the shadow ray
 * carries the transmittance through index-matched boundaries (medium.h). */
/* mis_parts: the parts (and PART_NO_ABSORB) of the path's BSDF sampling, for the MIS weight. */
QFN vec3 nee_direct(const SceneView* s, const SurfaceHit* sh, const Bsdf* b, Frame f, vec3 wo_l, int parts,
                    int use_mis, int mis_parts, int med, Rng* rng, int* rays) {
  float u0 = rng_u01(rng), u1 = rng_u01(rng), u2 = rng_u01(rng);
  LightSample ls;
  if (!light_sample(s, sh->p, u0, u1, u2, &ls)) return v3s(0.0f);
  vec3 wi_l = frame_to_local(f, ls.wi);
  /* Above the surface, or below it through a rough dielectric's lobe; the
   * shading and geometric normals must agree on the side. */
  if (!(wi_l.z > 0.0f) && !(bsdf_rough_dielectric(b) && wi_l.z < 0.0f)) return v3s(0.0f);
  if ((vdot(ls.wi, sh->ng) > 0.0f) != (wi_l.z > 0.0f)) return v3s(0.0f);
  /* Radiance: (eta_o / eta_i)^2 across a transmission (bsdf.h). */
  vec3 fv = vscale(bsdf_eval(b, wo_l, wi_l, parts), bsdf_radiance_scale(b, wo_l, wi_l));
  if (vmaxc(fv) <= 0.0f) return v3s(0.0f);
  vec3 o = spawn_ray_origin(s, sh, ls.wi);
  *rays += 1; /* one shadow ray (through media: one per call, whatever its segments) */
#if QF_MEDIA
  if ((wi_l.z > 0.0f) != (wo_l.z > 0.0f)) med = medium_after(s, sh->prim, ls.wi, med); /* the far side's medium */
#endif
  vec3 tr = walk_shadow(s, o, ls.wi, ls.dist * (1.0f - SHADOW_RAY_SHORTEN), med);
  if (!(vmaxc(tr) > 0.0f)) return v3s(0.0f);
  float w = 1.0f;
  QG const Light* l = &s->lights[ls.light];
  if (use_mis && !ls.delta && !(l->flags & LIGHT_INVISIBLE))
    w = mis_power(ls.pdf, bsdf_pdf(b, wo_l, wi_l, mis_parts));
  return vscale(vmul(vmul(fv, ls.li), tr), fabs(wi_l.z) * w);
}

/* Next-event estimation at a volume point x in medium med, the ray arriving
 * along unit direction d: p_g(d . wi) Li Tr / pdf, with the MIS weight
 * against phase-function sampling when use_mis. */
QFN vec3 nee_volume(const SceneView* s, vec3 x, vec3 d, int med, int use_mis, Rng* rng) {
  float u0 = rng_u01(rng), u1 = rng_u01(rng), u2 = rng_u01(rng);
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

/* One camera path. Writes the beauty value, the directly seen emission (a
 * layer of it), the reflected light split as pt_split_class says (split[3],
 * summing to beauty - emitted) and the meter's estimate of the light a user
 * max_depth cut (path_depth.h; zero without a cap). Returns 1 if the path reached the
 * safety bound of path_depth.h (the caller counts it), else 0.
 *
 * The walk (path_walk.h) brings the path from event to event; here are only
 * the estimators: emission the path meets, an emitting surface or the
 * environment when the path escapes (MIS against next-event estimation
 * unless every event before was purely specular), next-event estimation at
 * surface events and, in media, at volume events (MIS against the phase
 * function), and the meter's routing of what the path finds past the cap. */
QFN int path_trace_sample(const SceneView* s, vec3 o, vec3 d, Rng* rng, vec3* beauty, vec3* emitted, vec3* split,
                          vec3* cut_light, int* rays) {
  vec3 L = v3s(0.0f), Lemit = v3s(0.0f), Lcut = v3s(0.0f);
  vec3 Ls[3] = {v3s(0.0f), v3s(0.0f), v3s(0.0f)}; /* L split by pt_split_class */
  int nd = 0, spec_run = 0; /* non-specular scatterings so far; purely specular ones since the last */
  float last_pdf = 0.0f; /* solid-angle pdf of the last non-specular sample (0 after a purely specular one) */
  vec3 last_p = o;
  int safety = 0;
  PathState w = walk_pt_start(s, o, d);
  PathVertex v;
  for (;;) {
    int ev = walk_step(s, &w, &v, rng);
    if (v.at == VERTEX_SURFACE && v.sh.light >= 0) {
      vec3 Le = vmul(v.T_in, v.Le);
      if (w.specular) {
        vec3* acc_emit = v.cut_in ? &Lcut : &Lemit;
        *acc_emit = vadd(*acc_emit, Le);
      } else {
        /* After a purely specular bounce (last_pdf = 0) next-event estimation
         * could not have found this light: the BSDF path takes it all. */
        float wl = last_pdf > 0.0f ? mis_power(last_pdf, light_pdf(s, v.sh.light, v.sh.prim, last_p, v.sh.p, v.sh.ng))
                                   : 1.0f;
        vec3 c = vscale(Le, wl);
        if (v.cut_in) {
          Lcut = vadd(Lcut, c);
        } else {
          L = vadd(L, c);
          int k = pt_split_class(nd - 1, spec_run, s->p->bdd);
          Ls[k] = vadd(Ls[k], c);
        }
      }
    }
#if QF_ENVIRONMENT_LIGHT
    if (ev == WALK_ESCAPED && environment_index(s) >= 0) {
      /* The environment, the same estimator as an emitter the path meets. */
      int env = environment_index(s);
      vec3 Le = vmul(w.T, v3ga(s->lights[env].value));
      if (w.specular) {
        vec3* acc_emit = w.cut ? &Lcut : &Lemit;
        *acc_emit = vadd(*acc_emit, Le);
      } else {
        float wl = last_pdf > 0.0f ? mis_power(last_pdf, environment_pdf(s, env)) : 1.0f;
        vec3* acc = w.cut ? &Lcut : &L;
        *acc = vadd(*acc, vscale(Le, wl));
      }
    }
#endif
    if (ev == WALK_CROSSED) continue;
    if (ev != WALK_SURFACE && ev != WALK_VOLUME) {
      safety = ev == WALK_SAFETY;
      break;
    }
    vec3* acc = w.cut ? &Lcut : &L; /* light found from here on */
    vec3* acc_split = &Ls[pt_split_class(nd, 0, s->p->bdd)]; /* its layer, unless cut */
    if (ev == WALK_VOLUME) {
      vec3 c = vmul(vmul(w.T, v.ff.weight), nee_volume(s, v.p, v.d, w.med, 1, rng));
      *acc = vadd(*acc, c);
      if (!w.cut) *acc_split = vadd(*acc_split, c);
      if (!walk_scatter(s, &w, &v, rng)) break;
      nd += 1;
      spec_run = 0;
      last_pdf = hg_eval(s->media[w.med].g, vdot(v.d, w.d));
    } else {
      if (!bsdf_smooth_dielectric(&v.b)) {
        vec3 c = vmul(w.T, nee_direct(s, &v.sh, &v.b, v.f, v.wo_l, PART_NONSPEC, 1, walk_parts(&w), w.med, rng, rays));
        *acc = vadd(*acc, c);
        if (!w.cut) *acc_split = vadd(*acc_split, c);
      }
      if (!walk_scatter(s, &w, &v, rng)) break;
      if (v.bs.part == PART_SPEC) {
        spec_run += 1;
      } else {
        nd += 1;
        spec_run = 0;
      }
      /* MIS needs the pdf of the whole sampling strategy (all parts). */
      last_pdf = v.bs.part == PART_SPEC ? 0.0f : bsdf_pdf(&v.b, v.wo_l, v.bs.wi, walk_parts(&w));
    }
    last_p = v.p;
  }
  *rays += w.rays;
  *beauty = vadd(L, Lemit);
  *emitted = Lemit;
  for (int k = 0; k < 3; ++k) split[k] = Ls[k];
  *cut_light = Lcut;
  return safety;
}

#endif
