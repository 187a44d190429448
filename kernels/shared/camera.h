/* camera.h: pinhole camera rays. cam_right and cam_up are scaled by the host
 * (tan(fov/2) times aspect, and tan(fov/2)) so that pixel centres map to
 * normalised coordinates in [-1, 1]. */
#ifndef QUASAR_CAMERA_H
#define QUASAR_CAMERA_H
#include "types.h"
#include "rng.h"

QFN vec3 camera_ray_dir(QC const RenderParams* p, int px, int py, float jx, float jy) {
  float x = 2.0f * ((float)px + jx) / (float)p->width - 1.0f;
  float y = 1.0f - 2.0f * ((float)py + jy) / (float)p->height;
  vec3 d = vadd(V3(p->cam_dir), vadd(vscale(V3(p->cam_right), x), vscale(V3(p->cam_up), y)));
  return vnormalize(d);
}

/* The camera ray of sample k of pixel pix in this pass: its numbers from
 * here on by QMC (rng.h), scrambled for the domain of the stream, the first
 * pair the position in the pixel. */
QFN vec3 camera_sample_dir(QC const RenderParams* p, int pix, int k, uint domain, Rng* rng) {
  rng_qmc_start(rng, (uint)k, rng_qmc_seed((uint)p->seed, (uint)p->pass, (uint)pix, domain));
  float jx, jy;
  rng_2d(rng, &jx, &jy);
  return camera_ray_dir(p, pix % p->width, pix / p->width, jx, jy);
}

#endif
