/* path_walk.h: the transport every integrator shares, a path through the
 * scene step by step (pbrt-v4's and Mitsuba 3's split between transport and
 * estimation). The path tracer (path_integrator.h), the camera paths of the
 * photon methods (photon_integrator.h) and the photon tracer
 * (photon_tracer.h) keep only their estimators; the walk owns intersection,
 * free flight in media (medium.h), index-matched (null) boundary crossings,
 * orientation, BSDF and phase sampling, the wrong-side test, medium tracking,
 * the depth rule (path_depth.h) and ray offsets.
 *
 * The loop of every integrator reads
 *
 *     PathState w = walk_camera_start(s, o, d);   (or walk_photon_start)
 *     PathVertex v;
 *     for (;;) {
 *       int ev = walk_step(s, &w, &v, rng);        what happened
 *       ... light arriving at v (emission, sensor records) ...
 *       if (ev == WALK_CROSSED) continue;
 *       if (ev != WALK_SURFACE && ev != WALK_VOLUME) break;
 *       ... the estimator at v (next-event estimation, gathers, deposits) ...
 *       if (!walk_scatter(s, &w, &v, rng)) break;  sample the next direction
 *     }
 *
 * Random numbers are drawn in one order by every integrator: two per free
 * flight (channel, distance), one for the truncation meter when a camera path
 * first meets a user max_depth (path_depth.h), then whatever the estimator
 * draws at the vertex, then three for the scattering (walk_scatter: part or
 * volume roulette, two for the direction) and, on a path tracer's camera path
 * that has made WALK_RR_DEPTH or more events after it, one more for the
 * throughput roulette.
 *
 * Two roulettes end paths (the second behind WALK_PT_THROUGHPUT_RR, on by
 * default). Photon paths and the photon methods' camera paths
 * (walk_camera_start) keep method.md's: the BSDF part is chosen by albedo and
 * the path absorbed with the remaining probability (bsdf.h), a volume event
 * survives with min(1, max free-flight weight). The path tracer's camera
 * paths (walk_pt_start) never absorb at a vertex (the part chosen by
 * normalised albedos, PART_NO_ABSORB; a volume event keeps its free-flight
 * weight) and, from WALK_RR_DEPTH events on, survive each scattering with
 * q = min(max channel of T / radiance scale, WALK_RR_QMAX) and are divided by
 * q: Mitsuba 3's path integrator (there from rr_depth 5; its throughput times eta^2 is
 * our T without the (eta_o / eta_i)^2 factors), but for Mitsuba's cap of
 * 0.95 on q. With that cap a path trapped at albedo 1 (figure 2's plate, a
 * furnace) would die at 5 % a bounce and carry 0.95^-k after k bounces, a
 * variance that grows without bound in k; with q <= 1 such a path goes on
 * at weight 1, as under the albedo roulette, and PATH_SAFETY_EVENTS still
 * bounds it. Absorbing a quarter to a half of the paths at their first bounce
 * added variance to all indirect light (docs/performance.md, "Path tracer
 * noise per sample").
 *
 * Camera paths carry radiance (scaled by (eta_o / eta_i)^2 across a
 * refraction). Under the albedo roulette they go on at zero throughput, so
 * that the random sequence of a pixel does not depend on when a path's weight
 * underflows (the throughput roulette ends them: q = 0); photon paths carry
 * power and end once it is zero (nothing they deposit could count). */
#ifndef QUASAR_PATH_WALK_H
#define QUASAR_PATH_WALK_H
#include "surface.h"
#include "lights.h"
#include "rng.h"
#include "path_depth.h"
#include "medium.h"

/* What walk_step found. */
#define WALK_ESCAPED 0  /* the ray left the scene */
#define WALK_ABSORBED 1 /* ended: a photon's power fell to zero, or a surface it cannot scatter from */
#define WALK_VOLUME 2   /* a volume scattering event at v.p in medium w.med */
#define WALK_SURFACE 3  /* a surface event at v.sh, oriented toward the path, BSDF ready */
#define WALK_CROSSED 4  /* an index-matched boundary (or transparent sensor) crossed, no event */
#define WALK_STOPPED 5  /* the path would scatter beyond a user max_depth (path_depth.h) */
#define WALK_SAFETY 6   /* the path reached a safety bound of path_depth.h */

/* The path tracer's throughput roulette (file comment): from this many
 * scattering events on, survival probability at most WALK_RR_QMAX. 5, as
 * Mitsuba's rr_depth: with the QMC camera samples (rng.h, their first
 * RNG_QMC_DIMS numbers cover about three events) it gives the lower relMSE at
 * equal time on both Cornell scenes, three seeds of 15 s each: cornell_box
 * 0.78-0.82x depth 3's, cornell_glossy_ggx 0.91-0.93x (docs/performance.md,
 * "The roulette's start depth with QMC"). Depth 3 was the best worst case of
 * an earlier loaded sweep with independent samples (scripts/bench-roulette.sh,
 * "Throughput roulette on"). */
#define WALK_RR_DEPTH 5
#define WALK_RR_QMAX 1.0f
/* 1 (the default): the path tracer's camera paths use the throughput
 * roulette; 0: the albedo roulette like every other path (kept for
 * scripts/bench-roulette.sh and bench-quiet.sh, which compare the two). */
#ifndef WALK_PT_THROUGHPUT_RR
#define WALK_PT_THROUGHPUT_RR 1
#endif

/* Where a PathVertex is. */
#define VERTEX_NONE 0
#define VERTEX_SURFACE 1
#define VERTEX_VOLUME 2

/* The state a path carries from one step to the next (private to a
 * work-item, never crosses the host boundary). */
typedef struct {
  vec3 o, d;      /* the ray the path follows next (o already offset off any surface) */
  vec3 T;         /* throughput (camera path) or power (photon) */
  int med;        /* the medium the ray is in, -1 vacuum */
  int crossings;  /* null-boundary crossings so far */
  int events;     /* scattering events so far: depth, path_depth.h */
  int cut;        /* camera paths: 1 once past max_depth (the path then feeds the meter) */
  int specular;   /* 1 while every scattering so far sampled a purely specular part */
  int camera;     /* 1 camera path, 0 photon (see the file comment) */
  int rr;         /* 1: throughput roulette (the path tracer's camera paths), 0: by albedo */
  float rscale;   /* product of the (eta_o / eta_i)^2 factors in T (throughput roulette) */
  int steps;      /* walk_step calls (PATH_SAFETY_ITERATIONS) */
  int rays;       /* closest-hit rays traced */
} PathState;

/* What one step met, for the estimator. */
typedef struct {
  int at;          /* VERTEX_NONE (escaped, or the iteration bound), _SURFACE or _VOLUME */
  int null_boundary; /* a surface the path crossed as an index-matched boundary */
  int scatterable; /* a surface oriented toward the path, b, f and wo_l valid */
  vec3 p;          /* the vertex */
  vec3 d;          /* the direction the path arrived along */
  /* Light arriving at the vertex is weighted by T_in and belongs to the
   * meter when cut_in: the throughput and cut of the path before the depth
   * rule was asked about the event here. */
  vec3 T_in;
  int cut_in;
  vec3 Le;         /* radiance the surface emits toward the path (0: no light), taken before
                    * orientation turned a two-sided surface's normals toward the path */
  SurfaceHit sh;
  Bsdf b;
  Frame f;
  vec3 wo_l;       /* toward where the path came from, in f */
  FreeFlight ff;   /* a volume event's free flight: T_in times ff.weight is the throughput after it */
  BsdfSample bs;   /* what walk_scatter sampled at a surface */
} PathVertex;

QFN PathState walk_start(vec3 o, vec3 d, vec3 T, int med, int camera) {
  PathState w;
  w.o = o;
  w.d = d;
  w.T = T;
  w.med = med;
  w.crossings = 0;
  w.events = 0;
  w.cut = 0;
  w.specular = 1;
  w.camera = camera;
  w.rr = 0;
  w.rscale = 1.0f;
  w.steps = 0;
  w.rays = 0;
  return w;
}

/* A camera path from o along unit d, starting in the camera's medium. */
QFN PathState walk_camera_start(const SceneView* s, vec3 o, vec3 d) {
  int med = -1;
#if QF_MEDIA
  med = s->p->camera_medium;
#endif
  (void)s;
  return walk_start(o, d, v3s(1.0f), med, 1);
}

/* A path tracer's camera path: walk_camera_start under the throughput roulette. */
QFN PathState walk_pt_start(const SceneView* s, vec3 o, vec3 d) {
  PathState w = walk_camera_start(s, o, d);
  w.rr = WALK_PT_THROUGHPUT_RR;
  return w;
}

/* A photon leaving an emitter (emitters are outside every medium, the loader checks). */
QFN PathState walk_photon_start(vec3 o, vec3 d, vec3 power) { return walk_start(o, d, power, -1, 0); }

/* The depth rule of path_depth.h for this path: DEPTH_GO, _STOP or _SAFETY. */
QFN int walk_depth(QC const RenderParams* p, PathState* w, Rng* rng) {
  if (w->camera) return camera_depth_step(p, w->events, &w->cut, &w->T, rng);
  return photon_depth_step(p, w->events);
}

QFN int walk_depth_event(int step) {
  if (step == DEPTH_GO) return -1;
  return step == DEPTH_SAFETY ? WALK_SAFETY : WALK_STOPPED;
}

/* The first half of walk_step: the closest hit of the path's next ray, in
 * *h. Returns 1 hit, 0 miss, WALK_EXTEND_SAFETY at the iteration bound (no
 * ray traced). The wavefront tracer (kernels/path_wavefront.cl) runs it as
 * its own stage and walk_after_hit as part of the next. */
#define WALK_EXTEND_SAFETY (-1)
QFN int walk_extend(const SceneView* s, PathState* w, Hit* h) {
  if (w->steps >= PATH_SAFETY_ITERATIONS) return WALK_EXTEND_SAFETY;
  w->steps += 1;
  int hit = bvh_intersect(s->nodes, s->tris, w->o, w->d, Q_BIG, h);
  w->rays += 1;
  return hit;
}

/* The second half of walk_step: what the ray walk_extend traced met (hit
 * its result, h its hit). */
QFN int walk_after_hit(const SceneView* s, PathState* w, PathVertex* v, int hit, Hit h, Rng* rng) {
  QC const RenderParams* p = s->p;
  v->at = VERTEX_NONE;
  v->null_boundary = 0;
  v->scatterable = 0;
  v->d = w->d;
  if (hit == WALK_EXTEND_SAFETY) return WALK_SAFETY;
#if QF_MEDIA
  if (w->med >= 0) {
    QG const Medium* m = &s->media[w->med];
    float uc, ut;
    rng_2d(rng, &uc, &ut);
    v->ff = medium_sample_flight(m, hit ? h.t : Q_BIG, uc, ut);
    if (!v->ff.scattered) {
      w->T = vmul(w->T, v->ff.weight);
      if (!w->camera && !(vmaxc(w->T) > 0.0f)) return WALK_ABSORBED;
    } else {
      if (!w->camera && !(vmaxc(vmul(w->T, v->ff.weight)) > 0.0f)) return WALK_ABSORBED;
      v->at = VERTEX_VOLUME;
      v->T_in = w->T;
      v->cut_in = w->cut;
      int stop = walk_depth_event(walk_depth(p, w, rng));
      if (stop >= 0) return stop;
      v->p = medium_scatter_point(s, w->o, w->d, v->ff.t, hit, &h);
      return WALK_VOLUME;
    }
  }
#endif
  if (!hit) return WALK_ESCAPED;
  v->at = VERTEX_SURFACE;
  v->sh = surface_at(s, w->o, w->d, h);
  v->p = v->sh.p;
  v->T_in = w->T;
  v->cut_in = w->cut;
  vec3 wo = vneg(w->d);
  v->Le = v->sh.light >= 0 ? light_radiance(&s->lights[v->sh.light], v->sh.ng, wo) : v3s(0.0f);
#if QF_MEDIA
  {
    int nb = pass_null_boundary(s, &v->sh, w->d, &w->med, &w->o, &w->crossings);
    v->null_boundary = nb != 0;
    if (nb < 0) return WALK_SAFETY;
    if (nb > 0) return WALK_CROSSED;
  }
#endif
  if (!surface_orient(s, &v->sh, wo)) return WALK_ABSORBED;
  v->b = material_bsdf(s, &v->sh);
  v->f = surface_frame(s, &v->sh);
  v->wo_l = frame_to_local(v->f, wo);
  if (v->b.spec_kind != SPEC_DIELECTRIC && v->wo_l.z <= 0.0f) return WALK_ABSORBED;
  v->scatterable = 1;
  int stop = walk_depth_event(walk_depth(p, w, rng));
  return stop >= 0 ? stop : WALK_SURFACE;
}

/* Advances the path to its next event and says what it was (WALK_*). At a
 * volume event w.T does not yet hold the event's free-flight weight (v.ff);
 * walk_scatter applies it with the phase sample. */
QFN int walk_step(const SceneView* s, PathState* w, PathVertex* v, Rng* rng) {
  Hit h;
  int hit = walk_extend(s, w, &h);
  return walk_after_hit(s, w, v, hit, h, rng);
}

/* The parts a path samples (and whose pdf its MIS weights use): all, chosen
 * by albedo or, under the throughput roulette, by normalised albedo. */
QFN int walk_parts(const PathState* w) { return PART_DIFFUSE | PART_LOBE | PART_SPEC | (w->rr ? PART_NO_ABSORB : 0); }

/* The throughput roulette after a scattering (file comment); returns 0 if the path ends. */
QFN int walk_roulette(PathState* w, Rng* rng) {
  if (!w->rr || w->events < WALK_RR_DEPTH) return 1;
  float q = qmin(vmaxc(w->T) / w->rscale, WALK_RR_QMAX);
  if (!(rng_u01(rng) < q)) return 0;
  w->T = vscale(w->T, 1.0f / q);
  return 1;
}

/* Scatters the path at the event walk_step just returned (WALK_SURFACE or
 * WALK_VOLUME): a BSDF part chosen by albedo (bsdf.h; by normalised albedo
 * under the throughput roulette) or the Henyey-Greenstein phase function
 * (under the albedo roulette with roulette on the free-flight weight,
 * path_depth.h), the new ray, then the throughput roulette if the path is
 * under it. Returns 0 if the path ends here. */
QFN int walk_scatter(const SceneView* s, PathState* w, PathVertex* v, Rng* rng) {
  float u0 = rng_u01(rng), u1, u2;
  rng_2d(rng, &u1, &u2);
  if (v->at == VERTEX_VOLUME) {
    float q = w->rr ? 1.0f : qmin(1.0f, vmaxc(v->ff.weight));
    if (!(u0 < q)) return 0;
    w->T = vscale(vmul(w->T, v->ff.weight), 1.0f / q);
    w->d = hg_sample(s->media[w->med].g, u1, u2, v->d);
    w->o = v->p;
    w->specular = 0;
    w->events += 1;
    return walk_roulette(w, rng);
  }
  if (!bsdf_sample(&v->b, v->wo_l, u0, u1, u2, walk_parts(w), &v->bs)) return 0;
  vec3 wi = frame_to_world(v->f, v->bs.wi);
  /* A sample on the wrong side of the geometric surface (shading normals) is lost. */
  if ((vdot(wi, v->sh.ng) > 0.0f) != (v->bs.wi.z > 0.0f)) return 0;
  w->T = vmul(w->T, v->bs.weight);
  if (w->camera) {
    /* Radiance changes by (eta_o / eta_i)^2 across a refracting boundary. */
    if (v->b.spec_kind == SPEC_DIELECTRIC) {
      float rs = bsdf_radiance_scale(&v->b, v->wo_l, v->bs.wi);
      w->T = vscale(w->T, rs);
      w->rscale *= rs;
    }
  } else if (!(vmaxc(w->T) > 0.0f)) {
    return 0;
  }
  if (v->bs.part != PART_SPEC) w->specular = 0;
  w->events += 1;
#if QF_MEDIA
  w->med = medium_after(s, v->sh.prim, wi, w->med);
#endif
  w->o = spawn_ray_origin(s, &v->sh, wi);
  w->d = wi;
  return walk_roulette(w, rng);
}

/* Transmittance of a shadow ray from o (already offset off any surface)
 * along unit d over dist, starting in medium med: through index-matched
 * boundaries with media (medium.h), else 1 or 0 by occlusion. */
QFN vec3 walk_shadow(const SceneView* s, vec3 o, vec3 d, float dist, int med) {
#if QF_MEDIA
  return shadow_transmittance(s, o, d, dist, med);
#else
  (void)med;
  return bvh_occluded(s->nodes, s->tris, o, d, dist) ? v3s(0.0f) : v3s(1.0f);
#endif
}

#endif
