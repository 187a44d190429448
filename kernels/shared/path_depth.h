/* path_depth.h: how long a path may be, one rule for the path tracer, the
 * photon methods' camera paths and the photon tracer (docs/method-notes.md,
 * "Path length").
 *
 * Depth counts scattering events: every surface event that samples a BSDF
 * (purely specular reflection and refraction included) and every volume
 * scattering. Crossing an index-matched (null) boundary or a transparent
 * sensor is no event.
 *
 * Paths end by Russian roulette, not by depth: at a surface the BSDF part is
 * chosen by albedo (bsdf.h), in a medium the path survives with probability
 * min(1, max channel of the free-flight weight) and is divided by it. Both
 * are unbiased at any albedo, 1 included (the path then ends only when it
 * escapes). The path tracer's camera paths use a throughput roulette
 * instead (WALK_PT_THROUGHPUT_RR, path_walk.h), unbiased in the same way. No
 * depth limit applies by default.
 *
 * Two bounds remain:
 * - max_depth (RenderParams, 0 = none) is the user's explicit cap. A camera
 *   path that would scatter a (max_depth + 1)-th time is cut there. The light
 *   the cap removes is not guessed: with probability cut_probe the cut path
 *   goes on, weighted by 1 / cut_probe, and everything it collects from then
 *   on goes to the cut layer (LAYER_CUT) instead of the image: an unbiased
 *   estimate of what the cap took away (the truncation meter). Photon paths
 *   that hit the cap are counted with their power (PHOTON_STAT_*).
 * - PATH_SAFETY_EVENTS bounds every path whatever the options, so that a
 *   scene that never absorbs (a closed mirror box of albedo 1) cannot hang a
 *   device. A path that reaches it is counted and the count reported; in any
 *   scene that absorbs or lets light escape it is never reached (the plate of
 *   figure 2, albedo 1 inside a dielectric, needs fewer than 2 000 events for
 *   all but an unmeasurable fraction of its paths, method-notes.md). */
#ifndef QUASAR_PATH_DEPTH_H
#define QUASAR_PATH_DEPTH_H
#include "types.h"
#include "rng.h"

#define PATH_SAFETY_EVENTS 65536
/* Null-boundary crossings of one path (each medium entered is left again). */
#define PATH_SAFETY_CROSSINGS (2 * PATH_SAFETY_EVENTS + 2)
/* Loop iterations of one path: each is an event, a crossing or the last. */
#define PATH_SAFETY_ITERATIONS (PATH_SAFETY_EVENTS + PATH_SAFETY_CROSSINGS + 2)

/* What a path may do before its next scattering event. */
#define DEPTH_GO 0     /* scatter as usual */
#define DEPTH_STOP 1   /* cut by max_depth (and not sampled for the meter) */
#define DEPTH_SAFETY 2 /* PATH_SAFETY_EVENTS reached */

/* A camera path that has made `events` scattering events asks whether it may
 * make one more. `cut` is 0 until the cap has been passed, 1 after (the path
 * then feeds the meter); on the first pass of the cap the path survives with
 * probability cut_probe and T is divided by it. A random number is drawn only
 * there, so that renders the cap never touches keep their random sequence. */
QFN int camera_depth_step(QC const RenderParams* p, int events, int* cut, vec3* T, Rng* rng) {
  if (events >= PATH_SAFETY_EVENTS) return DEPTH_SAFETY;
  if (p->max_depth > 0 && events == p->max_depth && !*cut) {
    if (!(rng_u01(rng) < p->cut_probe)) return DEPTH_STOP;
    *cut = 1;
    *T = vscale(*T, 1.0f / p->cut_probe);
  }
  return DEPTH_GO;
}

/* 1 when a photon path that has made `events` scattering events may make one more. */
QFN int photon_depth_step(QC const RenderParams* p, int events) {
  if (events >= PATH_SAFETY_EVENTS) return DEPTH_SAFETY;
  if (p->max_depth > 0 && events >= p->max_depth) return DEPTH_STOP;
  return DEPTH_GO;
}

#endif
