#line 2 "path_trace.cl"
/* path_trace.cl: the reference path tracer (shared/path_integrator.h), one
 * work-item per pixel of the tile, params->spp samples each. Writes the mean
 * of this launch per pixel and layer; samples that are not finite are dropped
 * and counted in bad[2 i], paths that reached the safety bound of
 * shared/path_depth.h in bad[2 i + 1]. */
#include "shared/path_integrator.h"
#include "shared/camera.h"

__kernel void path_trace(SCENE_VIEW_ARGS, __global float* out, __global int* bad, __global int* rays_out) {
  int i = get_global_id(0);
  if (i >= params->tile_count) return;
  SceneView s = SCENE_VIEW_FROM_ARGS();
  int pix = params->tile_offset + i;
  int px = pix % params->width, py = pix / params->width;
  Rng rng = rng_make((uint)params->seed, (uint)params->pass, (uint)pix, RNG_DOMAIN_CAMERA);
  vec3 sum = v3s(0.0f), sum_e = v3s(0.0f), sum_cut = v3s(0.0f);
  vec3 sum_s[3] = {v3s(0.0f), v3s(0.0f), v3s(0.0f)};
  int nbad = 0, nsafety = 0;
  int rays = 0; /* closest-hit and shadow rays traced by this work-item */
  for (int k = 0; k < params->spp; ++k) {
    /* Two statements: the order of a call's arguments is unspecified. */
    float jx = rng_u01(&rng);
    float jy = rng_u01(&rng);
    vec3 d = camera_ray_dir(params, px, py, jx, jy);
    vec3 beauty, emitted, cut, split[3];
    nsafety += path_trace_sample(&s, V3(params->cam_pos), d, &rng, &beauty, &emitted, split, &cut, &rays);
    if (visfinite(beauty) && visfinite(emitted) && visfinite(cut)) {
      sum = vadd(sum, beauty);
      sum_e = vadd(sum_e, emitted);
      sum_cut = vadd(sum_cut, cut);
      for (int k = 0; k < 3; ++k) sum_s[k] = vadd(sum_s[k], split[k]);
    } else {
      nbad += 1;
    }
  }
  float inv = 1.0f / (float)params->spp;
  __global float* o = out + (size_t)i * (LAYER_COUNT * 3);
  for (int c = 0; c < LAYER_COUNT * 3; ++c) o[c] = 0.0f;
  vstore3(o + 3 * LAYER_BEAUTY, vscale(sum, inv));
  vstore3(o + 3 * LAYER_EMIT, vscale(sum_e, inv));
  /* The reflected light split as the standard method's layers at params->bdd
   * would hold it (shared/path_integrator.h, pt_split_class). */
  vstore3(o + 3 * LAYER_DIRECT, vscale(sum_s[PT_SPLIT_DIRECT], inv));
  vstore3(o + 3 * LAYER_E0, vscale(sum_s[PT_SPLIT_E0], inv));
  vstore3(o + 3 * LAYER_ED, vscale(sum_s[PT_SPLIT_ED], inv));
  vstore3(o + 3 * LAYER_CUT, vscale(sum_cut, inv));
  bad[2 * i] = nbad;
  bad[2 * i + 1] = nsafety;
  rays_out[i] = rays;
}
