#line 2 "camera_trace.cl"
/* camera_trace.cl: camera paths of the standard and quasi-specular photon
 * methods (shared/photon_integrator.h), one work-item per pixel of the tile.
 * Writes per pixel the mean of this launch for every layer; the beauty layer
 * is the sum of layers 1 .. LAYER_SUMMED - 1. Non-finite samples are dropped
 * and counted in bad[2 i], paths that reached the safety bound of
 * shared/path_depth.h in bad[2 i + 1]. */
#include "shared/photon_integrator.h"
#include "shared/camera.h"

__kernel void camera_trace(SCENE_VIEW_ARGS, __global float* out, __global int* bad, __global const Photon* photons) {
  int i = get_global_id(0);
  if (i >= params->tile_count) return;
  SceneView s = SCENE_VIEW_FROM_ARGS();
  int pix = params->tile_offset + i;
  Rng rng = rng_make((uint)params->seed, (uint)params->pass, (uint)pix, RNG_DOMAIN_PHOTON_CAMERA);
  Layers sum;
  for (int l = 0; l < LAYER_COUNT; ++l) sum.v[l] = v3s(0.0f);
  int nbad = 0, nsafety = 0;
  for (int k = 0; k < params->spp; ++k) {
    Layers one;
    for (int l = 0; l < LAYER_COUNT; ++l) one.v[l] = v3s(0.0f);
    vec3 d = camera_sample_dir(params, pix, k, RNG_DOMAIN_PHOTON_CAMERA, &rng);
    nsafety += photon_camera_sample(&s, photons, V3(params->cam_pos), d, &rng, &one);
    int ok = 1;
    for (int l = 1; l < LAYER_COUNT; ++l) ok = ok && visfinite(one.v[l]);
    if (!ok) {
      nbad += 1;
      continue;
    }
    for (int l = 1; l < LAYER_COUNT; ++l) sum.v[l] = vadd(sum.v[l], one.v[l]);
  }
  float inv = 1.0f / (float)params->spp;
  __global float* o = out + (size_t)i * (LAYER_COUNT * 3);
  vec3 beauty = v3s(0.0f);
  for (int l = 1; l < LAYER_COUNT; ++l) {
    vstore3(o + 3 * l, vscale(sum.v[l], inv));
    if (l < LAYER_SUMMED) beauty = vadd(beauty, sum.v[l]);
  }
  vstore3(o + 3 * LAYER_BEAUTY, vscale(beauty, inv));
  bad[2 * i] = nbad;
  bad[2 * i + 1] = nsafety;
}
