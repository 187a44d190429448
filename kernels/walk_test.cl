#line 2 "walk_test.cl"
/* walk_test.cl: single paths stepped by the walk of shared/path_walk.h,
 * every step written, for host/check/check_walk.cpp, which steps the same
 * paths with the host build of path_walk.h and compares every record bit
 * for bit. No estimator runs: the walk alone, a camera path or a photon path
 * (the two differ in depth rule, radiance scaling and zero-power ending).
 * host/check/check_walk.cpp includes this file, so g++ compiles the same
 * probe; only the __kernel entry point is OpenCL-only. */
#include "shared/path_walk.h"

/* One record per step, floats: the event (WALK_*, or -1 for no step), the
 * vertex kind (VERTEX_*) + 4 x the scattering succeeded + 8 x cut, the
 * medium, the event count, the vertex p (0 when none), then the path's ray
 * o, d and throughput T after the step. Small integers are exact in float. */
#define WALK_REC_FLOATS 16
#define WALK_PROBE_STEPS 40
/* A ray of the probe's input: o, camera (1) or photon (0), d, unused. */
#define WALK_RAY_FLOATS 8

QFN void walk_probe_put3(QG float* r, int at, vec3 a) {
  r[at] = a.x;
  r[at + 1] = a.y;
  r[at + 2] = a.z;
}

/* Steps path `index` from (o, d) with its own random stream and writes
 * WALK_PROBE_STEPS records to out. kind: 0 photon, 1 camera path (the photon
 * methods', albedo roulette), 2 the path tracer's (throughput roulette). */
QFN void walk_probe(const SceneView* s, vec3 o, vec3 d, int kind, uint index, QG float* out) {
  Rng rng = rng_make((uint)s->p->seed, (uint)s->p->pass, index, RNG_DOMAIN_CAMERA);
  PathState w = kind == 2 ? walk_pt_start(s, o, d) : kind ? walk_camera_start(s, o, d) : walk_photon_start(o, d, v3s(1.0f));
  PathVertex v;
  int going = 1;
  for (int k = 0; k < WALK_PROBE_STEPS; ++k) {
    QG float* r = out + k * WALK_REC_FLOATS;
    for (int j = 0; j < WALK_REC_FLOATS; ++j) r[j] = 0.0f;
    if (!going) {
      r[0] = -1.0f;
      continue;
    }
    int ev = walk_step(s, &w, &v, &rng);
    int scattered = 0;
    if (ev == WALK_SURFACE || ev == WALK_VOLUME) scattered = walk_scatter(s, &w, &v, &rng);
    going = ev == WALK_CROSSED || scattered;
    r[0] = (float)ev;
    r[1] = (float)(v.at + 4 * scattered + 8 * w.cut);
    r[2] = (float)w.med;
    r[3] = (float)w.events;
    if (ev == WALK_VOLUME || v.at == VERTEX_SURFACE) walk_probe_put3(r, 4, v.p);
    walk_probe_put3(r, 7, w.o);
    walk_probe_put3(r, 10, w.d);
    walk_probe_put3(r, 13, w.T);
  }
}

#ifdef __OPENCL_VERSION__
__kernel void walk_probe_paths(SCENE_VIEW_ARGS, __global const float* rays, int n, __global float* out) {
  int i = (int)get_global_id(0);
  if (i >= n) return;
  SceneView s = SCENE_VIEW_FROM_ARGS();
  __global const float* r = rays + WALK_RAY_FLOATS * i;
  walk_probe(&s, v3(r[0], r[1], r[2]), v3(r[4], r[5], r[6]), (int)r[3], (uint)i,
             out + (size_t)i * WALK_PROBE_STEPS * WALK_REC_FLOATS);
}
#endif
