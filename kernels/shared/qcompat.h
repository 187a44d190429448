/* qcompat.h: the small dialect that compiles as both OpenCL C 1.2 and C++17.
 *
 * Every file under kernels/shared/ includes this first. It hides the few
 * differences between the two languages (address-space qualifiers, function
 * qualifiers, integer type names, a handful of built-ins) and provides the
 * scalar 3-vector used by all the physics. A struct of three floats is used
 * instead of OpenCL's float3 on purpose: PoCL runs plain scalar code fastest
 * (../shared/notes/platform.md) and the host compiler sees exactly the same
 * arithmetic, which is what lets tests compare host and device bit for bit. */
#ifndef QUASAR_QCOMPAT_H
#define QUASAR_QCOMPAT_H

#ifdef __OPENCL_VERSION__
  /* Bit-level agreement with the host build is tested: no a*b+c -> fma. */
  #pragma OPENCL FP_CONTRACT OFF
  #define QFN static inline __attribute__((always_inline)) /* all inlined: 7-26 % faster on PoCL (docs/performance.md) */
  #define QG __global
  #define QC __constant
  #define QSTATIC_ASSERT(name, cond) typedef char qassert_##name[(cond) ? 1 : -1]
#else
  #include <math.h>
  #include <stdint.h>
  #include <string.h>
  #include <algorithm>
  #define QFN static inline
  #define QG
  #define QC
  #define QSTATIC_ASSERT(name, cond) static_assert(cond, #name)
  typedef unsigned int uint;
  typedef unsigned char uchar;
  QFN float clamp(float x, float lo, float hi) { return x < lo ? lo : (x > hi ? hi : x); }
  QFN int clamp(int x, int lo, int hi) { return x < lo ? lo : (x > hi ? hi : x); }
  QFN uint as_uint(float f) { uint u; memcpy(&u, &f, 4); return u; }
  QFN float as_float(uint u) { float f; memcpy(&f, &u, 4); return f; }
  QFN uint atomic_inc(uint* p) { return (*p)++; }
  using std::min;
  using std::max;
#endif

#ifndef M_PI_F
#define M_PI_F 3.14159265358979323846f
#endif
#define Q_INV_PI 0.318309886183790671538f
#define Q_INV_2PI 0.159154943091895335769f
/* A large finite sentinel instead of INFINITY: -cl-fast-relaxed-math implies
 * finite-only maths, under which INFINITY and 1/0 are unsafe (platform.md). */
#define Q_BIG 1.0e30f

/* Branch-free min/max that never depend on IEEE fmin/fmax NaN rules. */
QFN float qmin(float a, float b) { return a < b ? a : b; }
QFN float qmax(float a, float b) { return a > b ? a : b; }

/* Four float lanes, for testing the four child boxes of a BVH node at once
 * (intersect.h): OpenCL's float4, which PoCL maps to SSE/AVX registers, and
 * a plain array on the host. Only IEEE-exact lane-wise operations, min and
 * max by comparison as qmin/qmax, so both sides agree bit for bit. */
#ifdef __OPENCL_VERSION__
typedef float4 qf4;
QFN qf4 qf4_load(QG const float* p) { return vload4(0, p); }
QFN void qf4_store(qf4 a, float* p) { vstore4(a, 0, p); }
QFN qf4 qf4_splat(float s) { return (float4)(s); }
QFN qf4 qf4_sub(qf4 a, qf4 b) { return a - b; }
QFN qf4 qf4_mul(qf4 a, qf4 b) { return a * b; }
QFN qf4 qf4_min(qf4 a, qf4 b) { return select(b, a, a < b); }
QFN qf4 qf4_max(qf4 a, qf4 b) { return select(b, a, a > b); }
/* Lanes of a where a <= b, else s. */
QFN qf4 qf4_le_else(qf4 a, qf4 b, float s) { return select((float4)(s), a, a <= b); }
#else
typedef struct { float s[4]; } qf4;
QFN qf4 qf4_load(const float* p) { qf4 r; for (int i = 0; i < 4; ++i) r.s[i] = p[i]; return r; }
QFN void qf4_store(qf4 a, float* p) { for (int i = 0; i < 4; ++i) p[i] = a.s[i]; }
QFN qf4 qf4_splat(float s) { qf4 r; for (int i = 0; i < 4; ++i) r.s[i] = s; return r; }
QFN qf4 qf4_sub(qf4 a, qf4 b) { for (int i = 0; i < 4; ++i) a.s[i] -= b.s[i]; return a; }
QFN qf4 qf4_mul(qf4 a, qf4 b) { for (int i = 0; i < 4; ++i) a.s[i] *= b.s[i]; return a; }
QFN qf4 qf4_min(qf4 a, qf4 b) { for (int i = 0; i < 4; ++i) a.s[i] = qmin(a.s[i], b.s[i]); return a; }
QFN qf4 qf4_max(qf4 a, qf4 b) { for (int i = 0; i < 4; ++i) a.s[i] = qmax(a.s[i], b.s[i]); return a; }
QFN qf4 qf4_le_else(qf4 a, qf4 b, float s) { for (int i = 0; i < 4; ++i) a.s[i] = a.s[i] <= b.s[i] ? a.s[i] : s; return a; }
#endif

/* Eight float lanes, for the eight child boxes of a BVH8 node: float8 (one
 * AVX register, two SSE ones) on the device, an array on the host; the same
 * IEEE-exact lane-wise operations as qf4. qf8_bytes converts eight unsigned
 * bytes (the quantised planes) to floats, exactly. */
#ifdef __OPENCL_VERSION__
typedef float8 qf8;
QFN qf8 qf8_bytes(QG const uchar* p) { return convert_float8(vload8(0, p)); }
QFN void qf8_store(qf8 a, float* p) { vstore8(a, 0, p); }
QFN qf8 qf8_splat(float s) { return (float8)(s); }
QFN qf8 qf8_add(qf8 a, qf8 b) { return a + b; }
QFN qf8 qf8_sub(qf8 a, qf8 b) { return a - b; }
QFN qf8 qf8_mul(qf8 a, qf8 b) { return a * b; }
QFN qf8 qf8_min(qf8 a, qf8 b) { return select(b, a, a < b); }
QFN qf8 qf8_max(qf8 a, qf8 b) { return select(b, a, a > b); }
QFN qf8 qf8_le_else(qf8 a, qf8 b, float s) { return select((float8)(s), a, a <= b); }
/* a * b + c where the exact result is a float (so fused or not gives the same bits). */
QFN qf8 qf8_madd_exact(qf8 a, qf8 b, qf8 c) { return fma(a, b, c); }
#else
typedef struct { float s[8]; } qf8;
QFN qf8 qf8_bytes(const uchar* p) { qf8 r; for (int i = 0; i < 8; ++i) r.s[i] = (float)p[i]; return r; }
QFN void qf8_store(qf8 a, float* p) { for (int i = 0; i < 8; ++i) p[i] = a.s[i]; }
QFN qf8 qf8_splat(float s) { qf8 r; for (int i = 0; i < 8; ++i) r.s[i] = s; return r; }
QFN qf8 qf8_add(qf8 a, qf8 b) { for (int i = 0; i < 8; ++i) a.s[i] += b.s[i]; return a; }
QFN qf8 qf8_sub(qf8 a, qf8 b) { for (int i = 0; i < 8; ++i) a.s[i] -= b.s[i]; return a; }
QFN qf8 qf8_mul(qf8 a, qf8 b) { for (int i = 0; i < 8; ++i) a.s[i] *= b.s[i]; return a; }
QFN qf8 qf8_min(qf8 a, qf8 b) { for (int i = 0; i < 8; ++i) a.s[i] = qmin(a.s[i], b.s[i]); return a; }
QFN qf8 qf8_max(qf8 a, qf8 b) { for (int i = 0; i < 8; ++i) a.s[i] = qmax(a.s[i], b.s[i]); return a; }
QFN qf8 qf8_le_else(qf8 a, qf8 b, float s) { for (int i = 0; i < 8; ++i) a.s[i] = a.s[i] <= b.s[i] ? a.s[i] : s; return a; }
QFN qf8 qf8_madd_exact(qf8 a, qf8 b, qf8 c) { return qf8_add(qf8_mul(a, b), c); }
#endif

typedef struct { float x, y, z; } vec3;

QFN vec3 v3(float x, float y, float z) { vec3 r; r.x = x; r.y = y; r.z = z; return r; }
QFN vec3 v3s(float s) { return v3(s, s, s); }
QFN vec3 v3a(const float* a) { return v3(a[0], a[1], a[2]); }
QFN vec3 v3ga(QG const float* a) { return v3(a[0], a[1], a[2]); }
/* From a float[3] in any address space (__constant parameters, say). */
#define V3(a) v3((a)[0], (a)[1], (a)[2])
QFN vec3 vadd(vec3 a, vec3 b) { return v3(a.x + b.x, a.y + b.y, a.z + b.z); }
QFN vec3 vsub(vec3 a, vec3 b) { return v3(a.x - b.x, a.y - b.y, a.z - b.z); }
QFN vec3 vmul(vec3 a, vec3 b) { return v3(a.x * b.x, a.y * b.y, a.z * b.z); }
QFN vec3 vscale(vec3 a, float s) { return v3(a.x * s, a.y * s, a.z * s); }
QFN vec3 vneg(vec3 a) { return v3(-a.x, -a.y, -a.z); }
QFN vec3 vmadd(vec3 a, vec3 b, float s) { return v3(a.x + b.x * s, a.y + b.y * s, a.z + b.z * s); }
QFN float vdot(vec3 a, vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
QFN vec3 vcross(vec3 a, vec3 b) {
  return v3(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
QFN float vlen2(vec3 a) { return vdot(a, a); }
QFN float vlen(vec3 a) { return sqrt(vdot(a, a)); }
QFN vec3 vnormalize(vec3 a) {
  float l2 = vdot(a, a);
  return l2 > 0.0f ? vscale(a, 1.0f / sqrt(l2)) : v3(0.0f, 0.0f, 1.0f);
}
QFN float vmaxc(vec3 a) { return qmax(a.x, qmax(a.y, a.z)); }
QFN vec3 vabs(vec3 a) { return v3(fabs(a.x), fabs(a.y), fabs(a.z)); }
QFN float vlum(vec3 a) { return 0.2126f * a.x + 0.7152f * a.y + 0.0722f * a.z; }
QFN float vget(vec3 a, int i) { return i == 0 ? a.x : (i == 1 ? a.y : a.z); }
QFN int visfinite(vec3 a) {
  /* Exponent bits all ones means Inf or NaN; valid under fast-relaxed-math too. */
  return ((as_uint(a.x) & 0x7f800000u) != 0x7f800000u) && ((as_uint(a.y) & 0x7f800000u) != 0x7f800000u) &&
         ((as_uint(a.z) & 0x7f800000u) != 0x7f800000u);
}
QFN void vstore3(QG float* p, vec3 a) { p[0] = a.x; p[1] = a.y; p[2] = a.z; }

/* An orthonormal basis around a unit normal (Duff et al. 2017, branch-free sign). */
typedef struct { vec3 t, b, n; } Frame;
QFN Frame frame_from(vec3 n) {
  float sign = n.z >= 0.0f ? 1.0f : -1.0f;
  float a = -1.0f / (sign + n.z);
  float b = n.x * n.y * a;
  Frame f;
  f.t = v3(1.0f + sign * n.x * n.x * a, sign * b, -sign * n.x);
  f.b = v3(b, sign + n.y * n.y * a, -n.y);
  f.n = n;
  return f;
}
QFN vec3 frame_to_world(Frame f, vec3 l) {
  return vadd(vadd(vscale(f.t, l.x), vscale(f.b, l.y)), vscale(f.n, l.z));
}
QFN vec3 frame_to_local(Frame f, vec3 w) { return v3(vdot(w, f.t), vdot(w, f.b), vdot(w, f.n)); }

#endif
