#line 2 "path_wavefront.cl"
/* path_wavefront.cl: the path tracer of path_trace.cl in stages (a
 * wavefront, Laine et al. 2013), so that each kernel is a short step the
 * device can run over many paths at once. The host (host/render/wavefront.cpp)
 * loops
 *
 *     wf_generate                      every pixel of the tile starts its first sample
 *     while paths are queued:
 *       wf_extend   over the queue     closest hit (walk_extend)
 *       wf_shade    over the queue     walk_after_hit, pt_vertex: emission, light
 *                                      sample (its shadow ray deferred), scattering;
 *                                      queues the path again, its shadow ray, or its end
 *       wf_shadow   over shadow rays   walk_shadow (occlusion), pt_shadow_resolve
 *       wf_finish   over ended paths   the sample into the pixel's sums; the next
 *                                      sample's camera ray, or the pixel's output
 *
 * Each path (one per pixel of the tile) draws from its pixel's random stream
 * in the megakernel's order, so the two images agree to the last bit; the
 * order of paths in a queue (integer atomics) changes nothing in them.
 * Media take the megakernel (the host chooses it): their free flights and
 * transmittance shadow rays are not staged here. */
#include "shared/path_integrator.h"

#if QF_MEDIA
#error "path_wavefront.cl has no media: the renderer uses path_trace.cl for scenes with media"
#endif

/* One path's state between stages. */
typedef struct {
  Rng rng;
  PathState w;
  PtEstimate e;
  PtPixel q;   /* the pixel's sums over this launch's finished samples */
  int k;       /* samples of this launch begun */
  int hit;     /* walk_extend's result, h its hit */
  Hit h;
} WfPath;

/* The queue counters the stages append to (integer atomics). */
#define WF_COUNT_NEXT 0   /* paths to extend in the next round */
#define WF_COUNT_SHADOW 1 /* shadow rays */
#define WF_COUNT_END 2    /* paths whose sample ended */
#define WF_COUNTS 3

/* The next camera sample of pixel pix (the megakernel's loop body start). */
QFN void wf_start_sample(const SceneView* s, WfPath* P, int pix) {
  vec3 d = pt_camera_dir(s->p, pix, &P->rng);
  P->w = walk_pt_start(s, V3(s->p->cam_pos), d);
  P->e = pt_estimate_start(V3(s->p->cam_pos));
}

/* The sizes of the state records, for the host's buffers. */
__kernel void wf_sizes(__global int* out) {
  if (get_global_id(0) != 0) return;
  out[0] = (int)sizeof(WfPath);
  out[1] = (int)sizeof(PtShadow);
}

__kernel void wf_generate(SCENE_VIEW_ARGS, __global WfPath* paths, __global int* queue) {
  int i = get_global_id(0);
  if (i >= params->tile_count) return;
  SceneView s = SCENE_VIEW_FROM_ARGS();
  int pix = params->tile_offset + i;
  WfPath P;
  P.rng = rng_make((uint)params->seed, (uint)params->pass, (uint)pix, RNG_DOMAIN_CAMERA);
  P.q = pt_pixel_start();
  P.k = 1;
  wf_start_sample(&s, &P, pix);
  paths[i] = P;
  queue[i] = i;
}

__kernel void wf_extend(SCENE_VIEW_ARGS, __global WfPath* paths, __global const int* queue, int n) {
  int j = get_global_id(0);
  if (j >= n) return;
  SceneView s = SCENE_VIEW_FROM_ARGS();
  __global WfPath* P = &paths[queue[j]];
  PathState w = P->w;
  Hit h;
  P->hit = walk_extend(&s, &w, &h);
  P->h = h;
  P->w.steps = w.steps;
  P->w.rays = w.rays;
}

__kernel void wf_shade(SCENE_VIEW_ARGS, __global WfPath* paths, __global PtShadow* shadows,
                       __global const int* queue, int n, __global int* next, __global int* shadow_queue,
                       __global int* ended, volatile __global int* counts) {
  int j = get_global_id(0);
  if (j >= n) return;
  SceneView s = SCENE_VIEW_FROM_ARGS();
  int id = queue[j];
  __global WfPath* P = &paths[id];
  PathState w = P->w;
  PtEstimate e = P->e;
  Rng rng = P->rng;
  int rays = P->q.rays;
  PathVertex v;
  PtShadow sh;
  int ev = walk_after_hit(&s, &w, &v, P->hit, P->h, &rng);
  int go = pt_vertex(&s, &e, &w, &v, ev, &rng, &rays, &sh, 1);
  P->w = w;
  P->e = e;
  P->rng = rng;
  P->q.rays = rays;
  if (sh.live) {
    shadows[id] = sh;
    shadow_queue[atomic_inc(&counts[WF_COUNT_SHADOW])] = id;
  }
  if (go) next[atomic_inc(&counts[WF_COUNT_NEXT])] = id;
  else ended[atomic_inc(&counts[WF_COUNT_END])] = id;
}

__kernel void wf_shadow(SCENE_VIEW_ARGS, __global WfPath* paths, __global const PtShadow* shadows,
                        __global const int* queue, int n) {
  int j = get_global_id(0);
  if (j >= n) return;
  SceneView s = SCENE_VIEW_FROM_ARGS();
  int id = queue[j];
  PtShadow sh = shadows[id];
  vec3 tr = walk_shadow(&s, sh.n.o, sh.n.d, sh.n.dist, sh.n.med);
  PtEstimate e = paths[id].e;
  pt_shadow_resolve(&e, &sh, tr);
  paths[id].e = e;
}

__kernel void wf_finish(SCENE_VIEW_ARGS, __global WfPath* paths, __global const int* queue, int n,
                        __global int* next, volatile __global int* counts, __global float* out, __global int* bad,
                        __global int* rays_out) {
  int j = get_global_id(0);
  if (j >= n) return;
  SceneView s = SCENE_VIEW_FROM_ARGS();
  int id = queue[j];
  WfPath P = paths[id];
  P.q.rays += P.w.rays;
  pt_pixel_add(&P.q, &P.e);
  if (P.k < params->spp) {
    P.k += 1;
    wf_start_sample(&s, &P, params->tile_offset + id);
    next[atomic_inc(&counts[WF_COUNT_NEXT])] = id;
  } else {
    pt_pixel_write(&P.q, params->spp, out, bad, rays_out, id);
  }
  paths[id] = P;
}
