#line 2 "math_test.cl"
/* math_test.cl: float arithmetic, fixed sequences of shared-header maths and
 * the transcendental built-ins on a device, for host/check/check_math.cpp,
 * which compares them with the host (docs/devices.md).
 *
 * The sequences are written once, here, as QFN functions of private arrays:
 * host/check/check_math.cpp includes this file, so g++ compiles the same
 * sequence as the reference; only the __kernel entry points are OpenCL-only.
 * Under FP_CONTRACT OFF (qcompat.h), math_seq_pm (only + - *) must be
 * bit-identical on every device; math_seq_div_sqrt must be bit-identical when
 * built with -cl-fp32-correctly-rounded-divide-sqrt, since then / and sqrt
 * are correctly rounded on both sides, like + - *. */
#include "shared/qcompat.h"
#include "shared/bsdf.h"
#include "shared/hg.h"

/* Inputs per item of both sequences: vectors a, b, c and scalars s, t, u,
 * each component in [-1, 1] (a.z, b.z > 0: directions above a surface). */
#define MATH_SEQ_IN 12
#define MATH_SEQ_PM_OUT 31
#define MATH_SEQ_DS_OUT 17

QFN void math_put3(float* out, int* k, vec3 v) {
  out[(*k)++] = v.x;
  out[(*k)++] = v.y;
  out[(*k)++] = v.z;
}

/* Only additions, subtractions and multiplications. Returns the count written. */
QFN int math_seq_pm(const float* in, float* out) {
  vec3 a = v3(in[0], in[1], in[2]), b = v3(in[3], in[4], in[5]), c = v3(in[6], in[7], in[8]);
  float s = in[9], t = in[10], u = in[11];
  int k = 0;
  math_put3(out, &k, vadd(a, b));
  math_put3(out, &k, vsub(a, b));
  math_put3(out, &k, vmul(a, c));
  math_put3(out, &k, vscale(a, s));
  out[k++] = vdot(a, b);
  math_put3(out, &k, vcross(a, b));
  math_put3(out, &k, vmadd(a, b, s));
  out[k++] = vlum(c);
  Frame f;
  f.t = a;
  f.b = b;
  f.n = c;
  math_put3(out, &k, frame_to_world(f, v3(s, t, u)));
  math_put3(out, &k, frame_to_local(f, v3(s, t, u)));
  out[k++] = lobe_one_minus_cos(a, b);
  Bsdf bs;
  bs.kd = vmul(c, c);
  bs.ks = v3s(0.0f);
  bs.n = 1.0f;
  bs.km = v3s(0.0f);
  bs.spec_kind = SPEC_NONE;
  bs.ior = 1.0f;
  bs.mf_kind = MF_NONE;
  bs.table = 0;
  math_put3(out, &k, bsdf_eval(&bs, a, b, PART_DIFFUSE)); /* kd / pi: a product */
  out[k++] = vdot(vcross(a, b), c) * s - t * u;
  return k;
}

/* Sequences that divide and take square roots (and only that beyond + - *). */
QFN int math_seq_div_sqrt(const float* in, float* out) {
  vec3 a = v3(in[0], in[1], in[2]), b = v3(in[3], in[4], in[5]), c = v3(in[6], in[7], in[8]);
  float s = in[9], t = in[10], u = in[11];
  int k = 0;
  math_put3(out, &k, vnormalize(a));
  Frame f = frame_from(vnormalize(b));
  math_put3(out, &k, f.t);
  math_put3(out, &k, f.b);
  out[k++] = vlen(c);
  float g = 0.99f * s;
  out[k++] = hg_eval(g, t);
  out[k++] = hg_eval_mu(g, 1.0f - u, 1.0f + u);
  float ct = 0.0f;
  out[k++] = fresnel_dielectric(fabs(t), 1.0f, 1.5f, &ct);
  out[k++] = ct;
  out[k++] = fresnel_dielectric(fabs(u), 1.5f, 1.0f, &ct);
  out[k++] = ct;
  Bsdf bs;
  bs.kd = vmul(c, c);
  bs.ks = vmul(a, a);
  bs.n = 10.0f;
  bs.km = v3s(0.0f);
  bs.spec_kind = SPEC_NONE;
  bs.ior = 1.0f;
  bs.mf_kind = MF_NONE;
  bs.table = 0;
  out[k++] = bsdf_select_scale(&bs, PART_NONSPEC);
  return k;
}

/* The transcendental built-ins, one input column per function (pow takes two). */
#define MATH_TR_IN 9
#define MATH_TR_OUT 8

#ifdef __OPENCL_VERSION__
/* out[5i..5i+4] = a+b, a-b, a*b, a/b, sqrt(|a|). */
__kernel void math_elementary(__global const float* a, __global const float* b, int n, __global float* out) {
  int i = (int)get_global_id(0);
  if (i >= n) return;
  float x = a[i], y = b[i];
  out[5 * i + 0] = x + y;
  out[5 * i + 1] = x - y;
  out[5 * i + 2] = x * y;
  out[5 * i + 3] = x / y;
  out[5 * i + 4] = sqrt(fabs(x));
}

__kernel void math_sequences(__global const float* in, int n, __global float* out_pm, __global float* out_ds) {
  int i = (int)get_global_id(0);
  if (i >= n) return;
  float x[MATH_SEQ_IN], y[MATH_SEQ_PM_OUT], z[MATH_SEQ_DS_OUT];
  for (int j = 0; j < MATH_SEQ_IN; ++j) x[j] = in[MATH_SEQ_IN * i + j];
  math_seq_pm(x, y);
  math_seq_div_sqrt(x, z);
  for (int j = 0; j < MATH_SEQ_PM_OUT; ++j) out_pm[MATH_SEQ_PM_OUT * i + j] = y[j];
  for (int j = 0; j < MATH_SEQ_DS_OUT; ++j) out_ds[MATH_SEQ_DS_OUT * i + j] = z[j];
}

/* in: exp, log, sin/cos, pow x, pow y, expm1, log1p, asin arguments;
 * out: exp, log, sin, cos, pow, expm1, log1p, asin. */
__kernel void math_transcendental(__global const float* in, int n, __global float* out) {
  int i = (int)get_global_id(0);
  if (i >= n) return;
  __global const float* x = in + MATH_TR_IN * i;
  __global float* o = out + MATH_TR_OUT * i;
  o[0] = exp(x[0]);
  o[1] = log(x[1]);
  o[2] = sin(x[2]);
  o[3] = cos(x[2]);
  o[4] = pow(x[3], x[4]);
  o[5] = expm1(x[5]);
  o[6] = log1p(x[6]);
  o[7] = asin(x[7]);
}
#endif
