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
#include "path_walk.h"
#include "photon_nrm.h"

/* The quasi-specular parts of a material for method `method` (0 = none):
 * qs_mask's QS_* bits are the PART_* bits of the same parts. */
QSTATIC_ASSERT(qs_bits_are_parts, QS_DIFFUSE == PART_DIFFUSE && QS_LOBE == PART_LOBE);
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
 * (host/photon/photon_order.cpp clears both before the tree build). With
 * sensors in the scene (QF_SENSORS), prim_out[slot] gets the triangle the
 * record lies on (leaf index, as SurfaceHit.prim) or -1 for a volume photon,
 * from which the host's illuminance maps take the sensor triangle
 * (host/photon/illuminance.cpp); without sensors prim_out is never written. */
QFN void photon_write(QG Photon* out, QG int* prim_out, QG uint* counter, int max_photons, vec3 pos, int tag,
                      int events, vec3 power, uint index, vec3 wi, int nrm, int prim) {
  uint slot = atomic_inc(&counter[PHOTON_STAT_STORED]);
  if (slot >= (uint)max_photons) return;
  QG Photon* ph = &out[slot];
  vstore3(ph->pos, pos);
  ph->tag = tag | (events << PHOTON_EVENT_SHIFT);
  vstore3(ph->power, power);
  ph->flags = (int)index;
  vstore3(ph->wi, wi);
  ph->nrm = nrm;
#if QF_SENSORS
  prim_out[slot] = prim;
#endif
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
  if (!(ratio >= 0.0f)) ratio = 0.0f; /* NaN power: a float-to-uint cast of NaN is undefined */
  atomic_add(&counter[PHOTON_STAT_CUT_POWER], (uint)(ratio * PHOTON_CUT_POWER_UNITS + 0.5f));
}

/* Traces photon `index` of pass `pass` and deposits it through `counter`
 * (counter[PHOTON_STAT_STORED]; the others count cut paths), each record's
 * triangle in prim_out (photon_write). Photons beyond
 * max_photons are not written but still counted, so the host sees the
 * overflow and never drops photons silently. The walk (path_walk.h) brings
 * the photon from event to event; here are the tags, deposits and counters. */
QFN void trace_photon(const SceneView* s, uint index, QG Photon* out, QG int* prim_out, QG uint* counter) {
  QC const RenderParams* p = s->p;
  Rng rng = rng_make((uint)p->seed, (uint)p->pass, index, RNG_DOMAIN_PHOTON);
  PhotonStart ps;
  float u0 = rng_u01(&rng), u1 = rng_u01(&rng), u2 = rng_u01(&rng), u3 = rng_u01(&rng), u4 = rng_u01(&rng);
  if (!light_emit_photon(s, u0, u1, u2, u3, u4, &ps)) return;
  const vec3 emitted = vscale(ps.flux, p->photon_scale);
  vec3 o = ps.o;
  if (vlen2(ps.n) > 0.0f) o = offset_ray_origin_scaled(o, ps.n, ps.d, p->ray_eps);
  int tag = TAG_E0;
  int deposit_direct = (p->flags & PARAM_PHOTON_DIRECT) != 0;
  int sensors = QF_SENSORS && (p->flags & PARAM_SENSORS) != 0;
  PathState w = walk_photon_start(o, ps.d, emitted);
  PathVertex v;
  for (;;) {
    int ev = walk_step(s, &w, &v, &rng);
    int sensor = sensors && v.at == VERTEX_SURFACE && (s->shade[v.sh.prim].flags & TRI_SENSOR);
    /* A transparent sensor is an index-matched surface: it records the
     * photon crossing it (the host sorts crossings by side and keeps them
     * out of the photon map, host/photon/illuminance.cpp). */
    if (sensor && v.null_boundary)
      photon_write(out, prim_out, counter, p->max_photons, v.p, tag, w.events, w.T, index, vneg(v.d),
                   photon_nrm_encode(v.sh.ng), v.sh.prim);
    if (v.at == VERTEX_SURFACE && v.scatterable) {
      int nonspec = !bsdf_smooth_dielectric(&v.b) &&
                    (bsdf_part_albedo(&v.b, PART_DIFFUSE) > 0.0f || bsdf_part_albedo(&v.b, PART_LOBE) > 0.0f);
      /* Sensor triangles record every photon, direct ones included, whatever
       * their material: the host takes their irradiance and drops from the
       * photon map what the map must not hold (host/photon/illuminance.cpp).
       * A photon the depth rule stops here is still deposited. */
      if ((nonspec && (w.events > 0 || deposit_direct)) || sensor)
        photon_write(out, prim_out, counter, p->max_photons, v.p, tag, w.events, w.T, index, vneg(v.d),
                     photon_nrm_encode(v.sh.ng), v.sh.prim);
    }
    if (ev == WALK_CROSSED) continue;
    if (ev == WALK_STOPPED || ev == WALK_SAFETY) {
      photon_count_cut(counter, ev == WALK_STOPPED ? DEPTH_STOP : DEPTH_SAFETY,
                       v.at == VERTEX_VOLUME ? vmul(w.T, v.ff.weight) : w.T, emitted);
      break;
    }
    if (ev == WALK_VOLUME) {
      if (w.events > 0 || deposit_direct)
        photon_write(out, prim_out, counter, p->max_photons, v.p, tag, w.events, vmul(w.T, v.ff.weight), index,
                     vneg(v.d), PHOTON_NRM_NONE, -1);
      if (!walk_scatter(s, &w, &v, &rng)) break;
      tag = medium_is_fs(&s->media[w.med], p->method) ? (tag == TAG_ED ? TAG_ED : TAG_EQC) : TAG_ED;
      continue;
    }
    if (ev != WALK_SURFACE || !walk_scatter(s, &w, &v, &rng)) break;
    tag = photon_next_tag(tag, v.bs.part, material_fs_parts(s, v.sh.mat, p->method));
  }
}

#endif
