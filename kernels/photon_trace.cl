#line 2 "photon_trace.cl"
/* photon_trace.cl: one work-item per emitted photon (shared/photon_tracer.h).
 * prims: each record's triangle, written only in a program built with
 * sensors (QF_SENSORS); otherwise NULL. */
#include "shared/photon_tracer.h"

__kernel void photon_trace(SCENE_VIEW_ARGS, uint first_index, uint count, __global Photon* out,
                           __global uint* counter, __global int* prims) {
  uint i = (uint)get_global_id(0);
  if (i >= count) return;
  SceneView s = SCENE_VIEW_FROM_ARGS();
  trace_photon(&s, first_index + i, out, prims, counter);
}
