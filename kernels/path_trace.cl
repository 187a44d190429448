#line 2 "path_trace.cl"
/* path_trace.cl: the reference path tracer (shared/path_integrator.h) as one
 * megakernel, one work-item per pixel of the tile, params->spp samples each.
 * Writes the mean of this launch per pixel and layer; samples that are not
 * finite are dropped and counted in bad[2 i], paths that reached the safety
 * bound of shared/path_depth.h in bad[2 i + 1]. kernels/path_wavefront.cl is
 * the same tracer in stages. */
#define QUASAR_PROGRAM_BITS FEAT_PATH_TRACER_BITS /* shared/features.h */
#include "shared/path_integrator.h"

__kernel void path_trace(SCENE_VIEW_ARGS, __global float* out, __global int* bad, __global int* rays_out) {
  int i = get_global_id(0);
  if (i >= params->tile_count) return;
  SceneView s = SCENE_VIEW_FROM_ARGS();
  int pix = params->tile_offset + i;
  Rng rng = rng_make((uint)params->seed, (uint)params->pass, (uint)pix, RNG_DOMAIN_CAMERA);
  PtPixel q = pt_pixel_start();
  for (int k = 0; k < params->spp; ++k) {
    vec3 d = camera_sample_dir(params, pix, k, RNG_DOMAIN_CAMERA, &rng);
    PtEstimate e = path_trace_sample(&s, V3(params->cam_pos), d, &rng, &q.rays);
    pt_pixel_add(&q, &e);
  }
  pt_pixel_write(&q, params->spp, out, bad, rays_out, i);
}
