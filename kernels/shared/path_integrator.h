/* path_integrator.h: the unbiased reference, a unidirectional path tracer
 * with next-event estimation and multiple importance sampling (Veach's power
 * heuristic) against BSDF sampling. Every photon-map estimator is checked
 * against it (method.md section 7), so it is written plainly.
 *
 * Russian roulette is the choice of BSDF part by albedo (bsdf.h): a path is
 * absorbed with probability 1 - sum of part albedos, so throughput weights stay
 * near one and no separate throughput roulette is needed. Path length: one
 * rule for every integrator, path_depth.h (no depth limit by default). */
#ifndef QUASAR_PATH_INTEGRATOR_H
#define QUASAR_PATH_INTEGRATOR_H
#include "surface.h"
#include "lights.h"
#include "rng.h"
#include "path_depth.h"
#if QF_MEDIA
#include "medium.h"
#endif

/* Next-event estimation at a surface point with BSDF b in local frame f,
 * returning f * Li * cos / pdf with the MIS weight against BSDF sampling.
 * med: the medium the point is in (-1 vacuum); with media the shadow ray
 * carries the transmittance through index-matched boundaries (medium.h). */
QFN vec3 nee_direct(const SceneView* s, const SurfaceHit* sh, const Bsdf* b, Frame f, vec3 wo_l, int parts,
                    int use_mis, int med, Rng* rng, int* rays) {
  float u0 = rng_u01(rng), u1 = rng_u01(rng), u2 = rng_u01(rng);
  LightSample ls;
  if (!light_sample(s, sh->p, u0, u1, u2, &ls)) return v3s(0.0f);
  vec3 wi_l = frame_to_local(f, ls.wi);
  if (wi_l.z <= 0.0f || vdot(ls.wi, sh->ng) <= 0.0f) return v3s(0.0f);
  vec3 fv = bsdf_eval(b, wo_l, wi_l, parts);
  if (vmaxc(fv) <= 0.0f) return v3s(0.0f);
  vec3 o = spawn_ray_origin(s, sh, ls.wi);
  vec3 tr = v3s(1.0f);
  *rays += 1; /* one shadow ray (through media: one per call, whatever its segments) */
#if QF_MEDIA
  tr = shadow_transmittance(s, o, ls.wi, ls.dist * (1.0f - 1e-4f), med);
  if (!(vmaxc(tr) > 0.0f)) return v3s(0.0f);
#else
  if (bvh_occluded(s->nodes, s->tris, o, ls.wi, ls.dist * (1.0f - 1e-4f))) return v3s(0.0f);
#endif
  float w = 1.0f;
  QG const Light* l = &s->lights[ls.light];
  if (use_mis && !ls.delta && !(l->flags & LIGHT_INVISIBLE))
    w = mis_power(ls.pdf, bsdf_pdf(b, wo_l, wi_l, PART_DIFFUSE | PART_LOBE | PART_SPEC));
  return vscale(vmul(vmul(fv, ls.li), tr), wi_l.z * w);
}

#if QF_MEDIA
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
  vec3 tr = shadow_transmittance(s, x, ls.wi, ls.dist * (1.0f - 1e-4f), med);
  if (!(vmaxc(tr) > 0.0f)) return v3s(0.0f);
  float w = 1.0f;
  QG const Light* l = &s->lights[ls.light];
  if (use_mis && !ls.delta && !(l->flags & LIGHT_INVISIBLE)) w = mis_power(ls.pdf, ph);
  return vscale(vmul(ls.li, tr), ph * w);
}
#endif

/* One camera path. Writes the beauty value, the directly seen emission (a
 * layer of it) and the meter's estimate of the light a user max_depth cut
 * (path_depth.h; zero without a cap). Returns 1 if the path reached the
 * safety bound of path_depth.h (the caller counts it), else 0.
 *
 * With media (QF_MEDIA) the path tracks the medium it is in, samples a free
 * flight in it (medium.h) before every surface, and at a volume scattering
 * event does next-event estimation (MIS against the phase function) and
 * samples the Henyey-Greenstein phase function; a volume event is a
 * scattering event of path_depth.h. Index-matched boundaries are crossed
 * without an event. */
QFN int path_trace_sample(const SceneView* s, vec3 o, vec3 d, Rng* rng, vec3* beauty, vec3* emitted, vec3* cut_light,
                          int* rays) {
  vec3 L = v3s(0.0f), Lemit = v3s(0.0f), Lcut = v3s(0.0f);
  vec3* acc = &L;         /* where light found goes: L, or Lcut once past the cap */
  vec3* acc_emit = &Lemit;
  vec3 T = v3s(1.0f);
  int specular_chain = 1; /* every event so far purely specular */
  float last_pdf = 0.0f;  /* solid-angle pdf of the last non-specular BSDF sample */
  vec3 last_p = o;
  int med = -1; /* the medium the ray is in, -1 vacuum */
  int events = 0, cut = 0, safety = 0;
#if QF_MEDIA
  med = s->p->camera_medium;
  int crossings = 0;
#endif
  for (int it = 0; it < PATH_SAFETY_ITERATIONS; ++it) {
    Hit h;
    int hit = bvh_intersect(s->nodes, s->tris, o, d, Q_BIG, &h);
    *rays += 1;
#if QF_MEDIA
    if (med >= 0) {
      QG const Medium* m = &s->media[med];
      float uc = rng_u01(rng), ut = rng_u01(rng);
      FreeFlight ff = medium_sample_flight(m, hit ? h.t : Q_BIG, uc, ut);
      T = vmul(T, ff.weight);
      if (ff.scattered) {
        int step = camera_depth_step(s->p, events, &cut, &T, rng);
        if (step != DEPTH_GO) {
          safety = step == DEPTH_SAFETY;
          break;
        }
        if (cut) acc = acc_emit = &Lcut;
        vec3 x = medium_scatter_point(s, o, d, ff.t, hit, &h);
        *acc = vadd(*acc, vmul(T, nee_volume(s, x, d, med, 1, rng)));
        float u0 = rng_u01(rng), u1 = rng_u01(rng), u2 = rng_u01(rng);
        /* Russian roulette on the throughput a volume event leaves (the
         * surface events have theirs in the choice of BSDF part). */
        float q = qmin(1.0f, vmaxc(ff.weight));
        if (!(u0 < q)) break;
        T = vscale(T, 1.0f / q);
        vec3 wi = hg_sample(m->g, u1, u2, d);
        last_pdf = hg_eval(m->g, vdot(d, wi));
        last_p = x;
        specular_chain = 0;
        events += 1;
        o = x;
        d = wi;
        continue;
      }
    }
#endif
    if (!hit) break;
    SurfaceHit sh = surface_at(s, o, d, h);
    vec3 wo = vneg(d);
    if (sh.light >= 0) {
      vec3 Le = light_radiance(&s->lights[sh.light], sh.ng, wo);
      if (specular_chain) {
        *acc_emit = vadd(*acc_emit, vmul(T, Le));
      } else {
        /* After a purely specular bounce (last_pdf = 0) next-event estimation
         * could not have found this light: the BSDF path takes it all. */
        float w = last_pdf > 0.0f ? mis_power(last_pdf, light_pdf(s, sh.light, sh.prim, last_p, sh.p, sh.ng)) : 1.0f;
        *acc = vadd(*acc, vscale(vmul(T, Le), w));
      }
    }
#if QF_MEDIA
    {
      int nb = pass_null_boundary(s, &sh, d, &med, &o, &crossings);
      if (nb < 0) {
        safety = 1;
        break;
      }
      if (nb > 0) continue;
    }
#endif
    int step = camera_depth_step(s->p, events, &cut, &T, rng);
    if (step != DEPTH_GO) {
      safety = step == DEPTH_SAFETY;
      break;
    }
    if (cut) acc = acc_emit = &Lcut;
    if (!surface_orient(s, &sh, wo)) break;
    Bsdf b = material_bsdf(s, &sh);
    Frame f = frame_from(sh.ns);
    vec3 wo_l = frame_to_local(f, wo);
    if (b.spec_kind != SPEC_DIELECTRIC && wo_l.z <= 0.0f) break;
    if (b.spec_kind != SPEC_DIELECTRIC)
      *acc = vadd(*acc, vmul(T, nee_direct(s, &sh, &b, f, wo_l, PART_NONSPEC, 1, med, rng, rays)));
    float u0 = rng_u01(rng), u1 = rng_u01(rng), u2 = rng_u01(rng);
    BsdfSample bs;
    if (!bsdf_sample(&b, wo_l, u0, u1, u2, PART_DIFFUSE | PART_LOBE | PART_SPEC, &bs)) break;
    vec3 wi = frame_to_world(f, bs.wi);
    /* A sample on the wrong side of the geometric surface (shading normals) is lost. */
    if ((vdot(wi, sh.ng) > 0.0f) != (bs.wi.z > 0.0f)) break;
    T = vmul(T, bs.weight);
    /* Radiance changes by (eta_o / eta_i)^2 across a refracting boundary. */
    if (b.spec_kind == SPEC_DIELECTRIC) T = vscale(T, bsdf_radiance_scale(&b, wo_l, bs.wi));
    if (bs.part == PART_SPEC) {
      last_pdf = 0.0f;
    } else {
      specular_chain = 0;
      /* MIS needs the pdf of the whole sampling strategy (all parts). */
      last_pdf = bsdf_pdf(&b, wo_l, bs.wi, PART_DIFFUSE | PART_LOBE | PART_SPEC);
    }
    last_p = sh.p;
    events += 1;
#if QF_MEDIA
    med = medium_after(s, sh.prim, wi, med);
#endif
    o = spawn_ray_origin(s, &sh, wi);
    d = wi;
  }
  (void)med;
  *beauty = vadd(L, Lemit);
  *emitted = Lemit;
  *cut_light = Lcut;
  return safety;
}

#endif
