/* photon_tracer.h: forward photon paths (method.md section 4).
 *
 * A photon leaves a light with tag E0. At every non-purely-specular surface
 * event it is first deposited in the map of its current tag, then scattered
 * by the BSDF part chosen by albedo (Russian roulette, bsdf.h):
 *   purely specular  tag unchanged
 *   quasi-specular   tag becomes Eqc unless it is already Ed
 *   truly diffuse    tag becomes Ed
 * In the standard method no part is quasi-specular (qs_mask ignored), so any
 * non-specular scattering makes the tag Ed. Direct light is taken by
 * next-event estimation on the camera side, so a photon that comes straight
 * from the emitter is not deposited (E0 then holds caustics only), unless
 * PARAM_PHOTON_DIRECT asks for direct light from photons.
 *
 * Media (QF_MEDIA): in a medium the photon samples a free flight (medium.h);
 * at a volume scattering event it is deposited as a volume photon (normal
 * PHOTON_NRM_NONE, power after the free-flight weight, volume_gather.h) under
 * the same rule, then scattered by the HG phase function: a truly diffuse
 * event (tag Ed) unless the medium is quasi-specular in the quasi-specular
 * method (tag Eqc unless Ed). Index-matched boundaries are crossed without an
 * event. Emitters are outside every medium (the loader checks).
 *
 * Path length (path_depth.h): photons end by Russian roulette. A photon that
 * would scatter beyond a user max_depth, or that reaches the safety bound, is
 * still deposited where it arrived, then counted with its power in the
 * kernel's counters (PHOTON_STAT_*), which the host reports. */
#ifndef QUASAR_PHOTON_TRACER_H
#define QUASAR_PHOTON_TRACER_H
#include "surface.h"
#include "lights.h"
#include "rng.h"
#include "photon_nrm.h"
#include "path_depth.h"
#if QF_MEDIA
#include "medium.h"
#endif

/* The quasi-specular parts of a material for method `method` (0 = none). */
QFN int material_fs_parts(const SceneView* s, int mat, int method) {
#if QF_QS
  if (method == METHOD_QS) return s->mats[mat].qs_mask & PART_NONSPEC;
#endif
  return 0;
}

QFN int photon_next_tag(int tag, int part, int fs_parts) {
  if (part == PART_SPEC) return tag;
  if (part & fs_parts) return tag == TAG_ED ? TAG_ED : TAG_EQC;
  return TAG_ED;
}

/* Writes one photon record through `counter`: a deposit in the photon map or
 * a sensor record. Deposits arrive in any order (atomic counter); the path
 * index in flags and the event number above the tag let the host restore one
 * canonical order, so a render is deterministic for a given seed
 * (host/photon/photon_order.cpp clears both before the tree build). */
QFN void photon_write(QG Photon* out, QG uint* counter, int max_photons, vec3 pos, int tag, int events, vec3 power,
                      uint index, vec3 wi, int nrm) {
  uint slot = atomic_inc(&counter[PHOTON_STAT_STORED]);
  if (slot >= (uint)max_photons) return;
  QG Photon* ph = &out[slot];
  vstore3(ph->pos, pos);
  ph->tag = tag | (events << PHOTON_EVENT_SHIFT);
  vstore3(ph->power, power);
  ph->flags = (int)index;
  vstore3(ph->wi, wi);
  ph->nrm = nrm;
}

/* Counts a photon path that `step` (DEPTH_STOP or DEPTH_SAFETY) ended with
 * `power` left of the `emitted`. */
QFN void photon_count_cut(QG uint* counter, int step, vec3 power, vec3 emitted) {
  if (step == DEPTH_SAFETY) {
    atomic_inc(&counter[PHOTON_STAT_SAFETY]);
    return;
  }
  atomic_inc(&counter[PHOTON_STAT_CUT]);
  float e = vmaxc(emitted);
  float ratio = e > 0.0f ? qmin(vmaxc(power) / e, (float)PHOTON_CUT_POWER_CLAMP) : 0.0f;
  atomic_add(&counter[PHOTON_STAT_CUT_POWER], (uint)(ratio * PHOTON_CUT_POWER_UNITS + 0.5f));
}

/* Traces photon `index` of pass `pass` and deposits it through `counter`
 * (counter[PHOTON_STAT_STORED]; the others count cut paths). Photons beyond
 * max_photons are not written but still counted, so the host sees the
 * overflow and never drops photons silently. */
QFN void trace_photon(const SceneView* s, uint index, QG Photon* out, QG uint* counter) {
  QC const RenderParams* p = s->p;
  Rng rng = rng_make((uint)p->seed, (uint)p->pass, index, RNG_DOMAIN_PHOTON);
  PhotonStart ps;
  float u0 = rng_u01(&rng), u1 = rng_u01(&rng), u2 = rng_u01(&rng), u3 = rng_u01(&rng), u4 = rng_u01(&rng);
  if (!light_emit_photon(s, u0, u1, u2, u3, u4, &ps)) return;
  vec3 power = vscale(ps.flux, p->photon_scale);
  const vec3 emitted = power;
  vec3 o = ps.o, d = ps.d;
  if (vlen2(ps.n) > 0.0f) o = offset_ray_origin_scaled(o, ps.n, d, p->ray_eps);
  int tag = TAG_E0;
  int events = 0; /* scattering events so far, of any kind */
  int deposit_direct = (p->flags & PARAM_PHOTON_DIRECT) != 0;
#if QF_MEDIA
  int med = -1, crossings = 0;
#endif
  for (int it = 0; it < PATH_SAFETY_ITERATIONS; ++it) {
    Hit h;
    int hit = bvh_intersect(s->nodes, s->tris, o, d, Q_BIG, &h);
#if QF_MEDIA
    if (med >= 0) {
      QG const Medium* m = &s->media[med];
      float uc = rng_u01(&rng), ut = rng_u01(&rng);
      FreeFlight ff = medium_sample_flight(m, hit ? h.t : Q_BIG, uc, ut);
      power = vmul(power, ff.weight);
      if (!(vmaxc(power) > 0.0f)) break;
      if (ff.scattered) {
        int step = photon_depth_step(p, events);
        if (step != DEPTH_GO) {
          photon_count_cut(counter, step, power, emitted);
          break;
        }
        vec3 x = medium_scatter_point(s, o, d, ff.t, hit, &h);
        if (events > 0 || deposit_direct)
          photon_write(out, counter, p->max_photons, x, tag, events, power, index, vneg(d), PHOTON_NRM_NONE);
        float v0 = rng_u01(&rng), v1 = rng_u01(&rng), v2 = rng_u01(&rng);
        float q = qmin(1.0f, vmaxc(ff.weight));
        if (!(v0 < q)) break;
        power = vscale(power, 1.0f / q);
        tag = medium_is_fs(m, p->method) ? (tag == TAG_ED ? TAG_ED : TAG_EQC) : TAG_ED;
        events += 1;
        d = hg_sample(m->g, v1, v2, d);
        o = x;
        continue;
      }
    }
#endif
    if (!hit) break;
    SurfaceHit sh = surface_at(s, o, d, h);
#if QF_MEDIA
    {
      /* A transparent sensor is an index-matched surface: it records the
       * photon crossing it (the host sorts crossings by side and keeps them
       * out of the photon map, host/photon/illuminance.cpp). */
      if ((p->flags & PARAM_SENSORS) && (s->shade[h.prim].flags & TRI_SENSOR) &&
          s->mats[sh.mat].spec_kind == SPEC_NULL)
        photon_write(out, counter, p->max_photons, sh.p, tag, events, power, index, vneg(d),
                     photon_nrm_encode(sh.ng));
      int nb = pass_null_boundary(s, &sh, d, &med, &o, &crossings);
      if (nb < 0) {
        photon_count_cut(counter, DEPTH_SAFETY, power, emitted);
        break;
      }
      if (nb > 0) continue;
    }
#endif
    vec3 wo = vneg(d); /* toward where the photon came from */
    if (!surface_orient(s, &sh, wo)) break;
    Bsdf b = material_bsdf(s, &sh);
    Frame f = frame_from(sh.ns);
    vec3 wo_l = frame_to_local(f, wo);
    if (b.spec_kind != SPEC_DIELECTRIC && wo_l.z <= 0.0f) break;
    int nonspec = b.spec_kind != SPEC_DIELECTRIC &&
                  (bsdf_part_albedo(&b, PART_DIFFUSE) > 0.0f || bsdf_part_albedo(&b, PART_LOBE) > 0.0f);
    /* Sensor triangles record every photon, direct ones included, whatever
     * their material: the host takes their irradiance and drops from the
     * photon map what the map must not hold (host/photon/illuminance.cpp). */
    int sensor = (p->flags & PARAM_SENSORS) && (s->shade[h.prim].flags & TRI_SENSOR);
    if ((nonspec && (events > 0 || deposit_direct)) || sensor)
      photon_write(out, counter, p->max_photons, sh.p, tag, events, power, index, wo, photon_nrm_encode(sh.ng));
    {
      int step = photon_depth_step(p, events);
      if (step != DEPTH_GO) {
        photon_count_cut(counter, step, power, emitted);
        break;
      }
    }
    BsdfSample bs;
    float v0 = rng_u01(&rng), v1 = rng_u01(&rng), v2 = rng_u01(&rng);
    if (!bsdf_sample(&b, wo_l, v0, v1, v2, PART_DIFFUSE | PART_LOBE | PART_SPEC, &bs)) break;
    vec3 wi = frame_to_world(f, bs.wi);
    if ((vdot(wi, sh.ng) > 0.0f) != (bs.wi.z > 0.0f)) break;
    power = vmul(power, bs.weight);
    if (!(vmaxc(power) > 0.0f)) break;
    tag = photon_next_tag(tag, bs.part, material_fs_parts(s, sh.mat, p->method));
    events += 1;
#if QF_MEDIA
    med = medium_after(s, sh.prim, wi, med);
#endif
    o = spawn_ray_origin(s, &sh, wi);
    d = wi;
  }
}

#endif
