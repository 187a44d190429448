#line 2 "rng_test.cl"
/* rng_test.cl: streams of the shared generator (Philox, and for odd items
 * the QMC numbers of rng_qmc_start), for the host/device bit-identity test
 * (tests/device/test_rng_device.cpp). */
#include "shared/rng.h"

__kernel void rng_stream(uint seed, uint pass, uint domain, int per_item, __global uint* out_u32,
                         __global float* out_u01) {
  int i = get_global_id(0);
  Rng r = rng_make(seed, pass, (uint)i, domain);
  /* Odd items draw their u01 numbers by QMC, as camera samples do. */
  if (i & 1) rng_qmc_start(&r, (uint)(i >> 1) & 15u, rng_qmc_seed(seed, pass, (uint)i, domain));
  for (int k = 0; k < per_item; ++k) {
    out_u32[i * per_item + k] = rng_u32(&r);
    out_u01[i * per_item + k] = rng_u01(&r);
  }
}
