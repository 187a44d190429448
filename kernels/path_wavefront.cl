#line 2 "path_wavefront.cl"
/* path_wavefront.cl: the path tracer of path_trace.cl in stages (a
 * wavefront, Laine et al. 2013), so that each kernel is a short step the
 * device can run over many paths at once. The host (host/render/wavefront.cpp)
 * loops
 *
 *     wf_generate                      every pixel of the tile starts its first sample
 *     while paths are queued (queue Q of n paths):
 *       wf_extend   over Q             closest hit (walk_extend)
 *       wf_shade    over Q             walk_after_hit, pt_vertex: emission, light
 *                                      sample (its shadow ray deferred), scattering;
 *                                      flags the path as going on, ending, with a shadow ray
 *       wf_shadow   over Q             the flagged shadow rays: walk_shadow, pt_shadow_resolve
 *       wf_finish   over Q             ended samples into the pixel's sums; the next
 *                                      sample's camera ray, or the pixel's output;
 *                                      go[j]: path Q[j] is in the next round
 *       wf_compact  one work-item      the next Q: the paths with go[j], in Q's order,
 *                                      and its length (the host's one read a round);
 *                                      serial over Q: on a GPU it wants a parallel
 *                                      prefix sum (not measured, none was lent)
 *
 * Path state: one buffer per record type (WF_LAYOUT_SOA below: word planes
 * or whole records). No stage appends with an atomic: queues are built by
 * wf_compact in ascending path order.
 *
 * Each path (one per pixel of the tile) draws from its pixel's random stream
 * in the megakernel's order, so the two images agree to the last bit.
 * Media take the megakernel (the host chooses it): their free flights and
 * transmittance shadow rays are not staged here. */
#define QUASAR_PROGRAM_BITS FEAT_PATH_TRACER_BITS /* shared/features.h */
#include "shared/path_integrator.h"

#if QF_MEDIA
#error "path_wavefront.cl has no media: the renderer uses path_trace.cl for scenes with media"
#endif

/* The layout of the path records. WF_LAYOUT_SOA 1: word planes (structure
 * of arrays), word k of path i's record at b[k * cap + i], so that loads and
 * stores are indexed by the work-item and could be widened across work-items
 * (cap: the tile's paths and a cache line of padding, host/render/wavefront.cpp);
 * 0: one record after the other (array of structures), word k at
 * b[i * words + k]. On PoCL no stage is widened either way (the SLP-vectorised
 * vec3 code, docs/performance.md), and the records' scattered words cost the
 * scalar stages more than contiguous records: measured there. */
#ifndef WF_LAYOUT_SOA
#define WF_LAYOUT_SOA 0
#endif
QFN size_t wf_index(int cap, int i, int words, int k) {
  return WF_LAYOUT_SOA ? (size_t)k * cap + i : (size_t)i * words + k;
}

/* wf_load_T / wf_store_T: record T of path i from / to b. Every record is
 * made of 4-byte words (types.h). */
#define WF_RECORD(T)                                                                                       \
  QFN T wf_load_##T(__global const uint* b, int cap, int i) {                                              \
    T v;                                                                                                   \
    uint* w = (uint*)&v;                                                                                   \
    const int words = (int)(sizeof(T) / 4);                                                                \
    _Pragma("unroll") for (int k = 0; k < words; ++k) w[k] = b[wf_index(cap, i, words, k)];                \
    return v;                                                                                              \
  }                                                                                                        \
  QFN void wf_store_##T(__global uint* b, int cap, int i, T v) {                                           \
    const uint* w = (const uint*)&v;                                                                       \
    const int words = (int)(sizeof(T) / 4);                                                                \
    _Pragma("unroll") for (int k = 0; k < words; ++k) b[wf_index(cap, i, words, k)] = w[k];                \
  }
WF_RECORD(Rng)
WF_RECORD(PathState)
WF_RECORD(PtEstimate)
WF_RECORD(PtPixel)
WF_RECORD(Hit)
WF_RECORD(PtShadow)

/* Field f of path i's record of type T in b, as a word. */
#define WF_FIELD(T, b, cap, i, f) \
  (b)[wf_index(cap, i, (int)(sizeof(T) / 4), (int)(__builtin_offsetof(T, f) / 4))]

/* wf_shade's verdict on a path (flags[i]). */
#define WF_GO 1     /* the path goes on: extend it next round */
#define WF_SHADOW 2 /* its shadow ray is in the shadow planes */

/* The state planes every stage receives (the host sets them in this order). */
#define WF_STATE_ARGS                                                                          \
  __global uint *rng_b, __global uint *w_b, __global uint *e_b, __global uint *q_b,            \
      __global uint *h_b, __global uint *sh_b, __global int *k_b, __global int *hit_b,         \
      __global int *flags, int cap

/* Camera sample k of pixel pix (the megakernel's loop body start). */
QFN void wf_start_sample(const SceneView* s, Rng* rng, PathState* w, PtEstimate* e, int pix, int k) {
  vec3 d = camera_sample_dir(s->p, pix, k, RNG_DOMAIN_CAMERA, rng);
  *w = walk_pt_start(s, V3(s->p->cam_pos), d);
  *e = pt_estimate_start(V3(s->p->cam_pos));
}

/* The sizes of the state records, for the host's buffers. */
__kernel void wf_sizes(__global int* out) {
  if (get_global_id(0) != 0) return;
  out[0] = (int)sizeof(Rng);
  out[1] = (int)sizeof(PathState);
  out[2] = (int)sizeof(PtEstimate);
  out[3] = (int)sizeof(PtPixel);
  out[4] = (int)sizeof(Hit);
  out[5] = (int)sizeof(PtShadow);
}

__kernel void wf_generate(SCENE_VIEW_ARGS, WF_STATE_ARGS, __global int* queue) {
  int i = get_global_id(0);
  if (i >= params->tile_count) return;
  SceneView s = SCENE_VIEW_FROM_ARGS();
  int pix = params->tile_offset + i;
  Rng rng = rng_make((uint)params->seed, (uint)params->pass, (uint)pix, RNG_DOMAIN_CAMERA);
  PathState w;
  PtEstimate e;
  wf_start_sample(&s, &rng, &w, &e, pix, 0);
  wf_store_Rng(rng_b, cap, i, rng);
  wf_store_PathState(w_b, cap, i, w);
  wf_store_PtEstimate(e_b, cap, i, e);
  wf_store_PtPixel(q_b, cap, i, pt_pixel_start());
  k_b[i] = 1;
  queue[i] = i;
}

__kernel void wf_extend(SCENE_VIEW_ARGS, WF_STATE_ARGS, __global const int* queue, int n) {
  int j = get_global_id(0);
  if (j >= n) return;
  SceneView s = SCENE_VIEW_FROM_ARGS();
  int id = queue[j];
  PathState w = wf_load_PathState(w_b, cap, id);
  Hit h;
  hit_b[id] = walk_extend(&s, &w, &h);
  wf_store_Hit(h_b, cap, id, h);
  /* walk_extend changes only these two. */
  WF_FIELD(PathState, w_b, cap, id, steps) = (uint)w.steps;
  WF_FIELD(PathState, w_b, cap, id, rays) = (uint)w.rays;
}

__kernel void wf_shade(SCENE_VIEW_ARGS, WF_STATE_ARGS, __global const int* queue, int n) {
  int j = get_global_id(0);
  if (j >= n) return;
  SceneView s = SCENE_VIEW_FROM_ARGS();
  int id = queue[j];
  PathState w = wf_load_PathState(w_b, cap, id);
  PtEstimate e = wf_load_PtEstimate(e_b, cap, id);
  Rng rng = wf_load_Rng(rng_b, cap, id);
  int nrays = (int)WF_FIELD(PtPixel, q_b, cap, id, rays);
  PathVertex v;
  PtShadow sh;
  int ev = walk_after_hit(&s, &w, &v, hit_b[id], wf_load_Hit(h_b, cap, id), &rng);
  int go = pt_vertex(&s, &e, &w, &v, ev, &rng, &nrays, &sh, 1);
  wf_store_PathState(w_b, cap, id, w);
  wf_store_PtEstimate(e_b, cap, id, e);
  wf_store_Rng(rng_b, cap, id, rng);
  WF_FIELD(PtPixel, q_b, cap, id, rays) = (uint)nrays;
  if (sh.live) wf_store_PtShadow(sh_b, cap, id, sh);
  flags[id] = (go ? WF_GO : 0) | (sh.live ? WF_SHADOW : 0);
}

__kernel void wf_shadow(SCENE_VIEW_ARGS, WF_STATE_ARGS, __global const int* queue, int n) {
  int j = get_global_id(0);
  if (j >= n) return;
  int id = queue[j];
  if (!(flags[id] & WF_SHADOW)) return;
  SceneView s = SCENE_VIEW_FROM_ARGS();
  PtShadow sh = wf_load_PtShadow(sh_b, cap, id);
  vec3 tr = walk_shadow(&s, sh.n.o, sh.n.d, sh.n.dist, sh.n.med);
  PtEstimate e = wf_load_PtEstimate(e_b, cap, id);
  pt_shadow_resolve(&e, &sh, tr);
  wf_store_PtEstimate(e_b, cap, id, e);
}

__kernel void wf_finish(SCENE_VIEW_ARGS, WF_STATE_ARGS, __global const int* queue, int n, __global int* go,
                        __global float* out, __global int* bad, __global int* rays_out) {
  int j = get_global_id(0);
  if (j >= n) return;
  int id = queue[j];
  if (flags[id] & WF_GO) {
    go[j] = 1;
    return;
  }
  SceneView s = SCENE_VIEW_FROM_ARGS();
  PtPixel q = wf_load_PtPixel(q_b, cap, id);
  PtEstimate e = wf_load_PtEstimate(e_b, cap, id);
  int k = k_b[id];
  q.rays += (int)WF_FIELD(PathState, w_b, cap, id, rays);
  pt_pixel_add(&q, &e);
  wf_store_PtPixel(q_b, cap, id, q);
  if (k < params->spp) {
    Rng rng = wf_load_Rng(rng_b, cap, id);
    PathState w;
    wf_start_sample(&s, &rng, &w, &e, params->tile_offset + id, k);
    wf_store_Rng(rng_b, cap, id, rng);
    wf_store_PathState(w_b, cap, id, w);
    wf_store_PtEstimate(e_b, cap, id, e);
    k_b[id] = k + 1;
    go[j] = 1;
  } else {
    pt_pixel_write(&q, params->spp, out, bad, rays_out, id);
    go[j] = 0;
  }
}

/* The next round's queue: the paths of queue with go[j], in queue's order;
 * count[0] its length. One work-item: a serial pass over n flags costs
 * about a microsecond per thousand paths, against milliseconds a stage. */
__kernel void wf_compact(__global const int* queue, int n, __global const int* go, __global int* next,
                         __global int* count) {
  if (get_global_id(0) != 0) return;
  int c = 0;
  for (int j = 0; j < n; ++j) {
    if (go[j]) next[c++] = queue[j];
  }
  count[0] = c;
}
