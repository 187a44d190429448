/* kdtree.h: queries over the photon kd-tree, and the density-estimation kernels.
 *
 * The tree is the photon array itself (host/photon/kdtree_build.h): a
 * left-balanced implicit kd-tree, node i has children 2i+1 and 2i+2 (when
 * < count) and splits on axis `flags & PHOTON_AXIS_MASK` at its own position. Every photon in
 * the left subtree has coordinate <= the split value on that axis, every one in
 * the right subtree >= it (equal values may be on either side).
 *
 * Exactness. A photon q on the far side of a split plane at signed distance
 * `diff` from the query has |q - x| >= |diff| on that axis, and float
 * subtraction, squaring and adding non-negative terms are all monotone, so the
 * computed kd_dist2 of q is >= diff*diff. Hence skipping a far side when
 * diff*diff >= bound never skips a photon with kd_dist2 < bound: the queries
 * return exactly the photons a brute-force loop over kd_dist2 returns (the
 * tests check this index for index). Bit agreement between host and device
 * needs both to evaluate kd_dist2 without fused multiply-add: qcompat.h turns
 * FP_CONTRACT off in OpenCL; the host must not be built with -ffp-contract=fast
 * on an FMA-capable -march.
 *
 * Stack bound. The tree is balanced: with count < 2^31 it has at most 31
 * levels. The traversal pushes at most one far child per level of the current
 * root-to-node path, and a popped node's remaining stack entries all lie above
 * it, so the stack never holds more than 31 entries. KD_STACK = 64 leaves a
 * margin; the host build asserts it. */
#ifndef QUASAR_KDTREE_H
#define QUASAR_KDTREE_H
#include "qcompat.h"
#include "types.h"
#include "photon_nrm.h"
#ifndef __OPENCL_VERSION__
#include <assert.h>
#define KD_ASSERT(c) assert(c)
#else
#define KD_ASSERT(c)
#endif

#define KD_STACK 64
/* Largest k kd_knn accepts (callers size their idx/d2 arrays with it). */
#define KD_KNN_MAX 64
/* kd_photon_accept: least cosine between the photon's stored surface normal
 * and the query normal (60 degrees). */
#define KD_ACCEPT_COS 0.5f

/* Squared distance from a photon to x, the one formula every query and test uses. */
QFN float kd_dist2(QG const Photon* p, vec3 x) {
  float dx = p->pos[0] - x.x;
  float dy = p->pos[1] - x.y;
  float dz = p->pos[2] - x.z;
  return dx * dx + dy * dy + dz * dz;
}

/* ---- Fixed radius: every photon with kd_dist2 < r2 ------------------------- */

typedef struct {
  vec3 pos;
  float r2;
  int node; /* next node to visit; >= count means "pop" */
  int sp;
  int stack[KD_STACK];
} KdIter;

QFN void kd_iter_init(KdIter* it, vec3 pos, float r2) {
  it->pos = pos;
  it->r2 = r2;
  it->node = 0;
  it->sp = 0;
}

/* The next photon index with kd_dist2 < r2, or -1 when there are no more (and
 * -1 again on every later call). Photons come in tree order, not by distance.
 * Usage:
 *   KdIter it; kd_iter_init(&it, x, r * r);
 *   for (int i = kd_iter_next(&it, ph, n); i >= 0; i = kd_iter_next(&it, ph, n)) ... */
QFN int kd_iter_next(KdIter* it, QG const Photon* ph, int count) {
  for (;;) {
    int i = it->node;
    if (i >= count) {
      if (it->sp == 0) {
        it->node = 0x7fffffff;
        return -1;
      }
      it->sp -= 1;
      it->node = it->stack[it->sp];
      continue;
    }
    QG const Photon* p = ph + i;
    int axis = p->flags & PHOTON_AXIS_MASK;
    float diff = vget(it->pos, axis) - p->pos[axis];
    int near_child = diff <= 0.0f ? 2 * i + 1 : 2 * i + 2;
    int far_child = diff <= 0.0f ? 2 * i + 2 : 2 * i + 1;
    if (far_child < count && diff * diff < it->r2) {
      KD_ASSERT(it->sp < KD_STACK);
      it->stack[it->sp] = far_child;
      it->sp += 1;
    }
    it->node = near_child;
    if (kd_dist2(p, it->pos) < it->r2) return i;
  }
}

/* ---- k nearest ------------------------------------------------------------- */

/* Max-heap on d2 in (idx, d2)[0, n): restore the heap property after a new
 * element was written at position j (sift up) ... */
QFN void kd_heap_up(int* idx, float* d2, int j) {
  while (j > 0) {
    int parent = (j - 1) >> 1;
    if (!(d2[parent] < d2[j])) break;
    int ti = idx[parent]; idx[parent] = idx[j]; idx[j] = ti;
    float td = d2[parent]; d2[parent] = d2[j]; d2[j] = td;
    j = parent;
  }
}

/* ... or after the root was replaced (sift down). */
QFN void kd_heap_down(int* idx, float* d2, int n) {
  int j = 0;
  for (;;) {
    int l = 2 * j + 1;
    if (l >= n) break;
    int c = (l + 1 < n && d2[l + 1] > d2[l]) ? l + 1 : l;
    if (!(d2[c] > d2[j])) break;
    int ti = idx[c]; idx[c] = idx[j]; idx[j] = ti;
    float td = d2[c]; d2[c] = d2[j]; d2[j] = td;
    j = c;
  }
}

/* The min(k, KD_KNN_MAX) photons nearest to pos among those with
 * kd_dist2 < max_r2 (pass Q_BIG for no limit). Returns how many were found
 * (n <= k) and fills idx[0..n) with photon indices and d2[0..n) with their
 * kd_dist2. The arrays are a max-heap: d2[0] is the largest, i.e. the squared
 * gather radius of a k-nearest estimate when n == k; the other entries are in
 * no useful order. Ties at the k-th distance are broken by traversal order
 * (deterministic, the same on host and device). idx and d2 must hold k
 * entries; they are private memory on a device. */
QFN int kd_knn(QG const Photon* ph, int count, vec3 pos, float max_r2, int k, int* idx, float* d2) {
  if (k > KD_KNN_MAX) k = KD_KNN_MAX;
  if (k <= 0 || count <= 0) return 0;
  int stack_node[KD_STACK];
  float stack_d2[KD_STACK];
  int sp = 0;
  int n = 0;
  float bound = max_r2; /* accept kd_dist2 < bound; the heap maximum once full */
  int i = 0;
  for (;;) {
    if (i >= count) {
      /* Pop the next far side still closer than the (shrunken) bound. */
      while (sp > 0 && !(stack_d2[sp - 1] < bound)) sp -= 1;
      if (sp == 0) break;
      sp -= 1;
      i = stack_node[sp];
      continue;
    }
    QG const Photon* p = ph + i;
    int axis = p->flags & PHOTON_AXIS_MASK;
    float diff = vget(pos, axis) - p->pos[axis];
    int near_child = diff <= 0.0f ? 2 * i + 1 : 2 * i + 2;
    int far_child = diff <= 0.0f ? 2 * i + 2 : 2 * i + 1;
    float plane2 = diff * diff;
    if (far_child < count && plane2 < bound) {
      KD_ASSERT(sp < KD_STACK);
      stack_node[sp] = far_child;
      stack_d2[sp] = plane2;
      sp += 1;
    }
    float dist2 = kd_dist2(p, pos);
    if (dist2 < bound) {
      if (n < k) {
        idx[n] = i;
        d2[n] = dist2;
        kd_heap_up(idx, d2, n);
        n += 1;
        if (n == k) bound = d2[0];
      } else {
        idx[0] = i;
        d2[0] = dist2;
        kd_heap_down(idx, d2, n);
        bound = d2[0];
      }
    }
    i = near_child;
  }
  return n;
}

/* ---- Gather filter ---------------------------------------------------------- */

/* 1 if photon p may contribute to a surface estimate at pos with unit shading
 * normal n: the photon must carry a surface normal (not PHOTON_NRM_NONE) whose
 * cosine with n is at least cos_min (KD_ACCEPT_COS is the default, 60
 * degrees). This rejects photons from the other side of a thin surface and
 * from surfaces at a sharp angle (corners, creases), whose density is not the
 * irradiance at pos. Photons farther than max_plane_dist from the tangent
 * plane at pos are also rejected (a disc-shaped gather region as in Jensen
 * 2001, ch. 7; pass Q_BIG to disable). Which side of the surface the light came
 * from is not tested here: wi is the BSDF's business. */
QFN int kd_photon_accept(QG const Photon* p, vec3 pos, vec3 n, float cos_min, float max_plane_dist) {
  if (p->nrm == PHOTON_NRM_NONE) return 0;
  vec3 pn = photon_nrm_decode(p->nrm);
  if (!(vdot(pn, n) >= cos_min)) return 0;
  vec3 d = vsub(v3(p->pos[0], p->pos[1], p->pos[2]), pos);
  return fabs(vdot(d, n)) <= max_plane_dist;
}

/* ---- Density-estimation kernels ---------------------------------------------
 * K(d2; r2) for a photon at squared distance d2 from the query, gather radius
 * r = sqrt(r2); each is 0 for d2 >= r2 and integrates to 1 over the disc of
 * radius r (tests/cpu/test_kdtree.cpp checks this by quadrature), so the
 * irradiance estimate is E = sum_p power_p K(d2_p; r2).
 *
 * The k-th photon has weight zero. A k-nearest gather (kd_knn, photon_integrator.h)
 * takes r2 = d2 of the k-th nearest photon, and K(r2; r2) = 0 because every
 * kernel tests d2 < r2. That is the estimate wanted: the k-th photon only
 * marks where the disc ends, it is on its boundary by construction, not a
 * sample of the density inside it. For photons of density lambda (a Poisson
 * process) the area A = pi r_k^2 of the disc reaching the k-th nearest one is
 * Gamma(k, lambda) distributed, so E[(k - 1) / A] = lambda, while counting
 * the k-th as well gives E[k / A] = lambda k / (k - 1), biased high (twice
 * the density at k = 2). With the constant kernel the k - 1 photons strictly
 * inside give exactly (k - 1) / (pi r^2) times their mean power. */

#define KD_KERNEL_CONSTANT 0
#define KD_KERNEL_CONE 1
#define KD_KERNEL_EPANECHNIKOV 2

/* K = 1 / (pi r^2). */
QFN float kd_kernel_constant(float d2, float r2) {
  return d2 < r2 ? 1.0f / (M_PI_F * r2) : 0.0f;
}

/* Jensen's cone filter (Jensen, Realistic Image Synthesis Using Photon
 * Mapping, 2001, ch. 7, filtering) with k = 1: weight 1 - d/(k r),
 * normalised by 1 / ((1 - 2/(3k)) pi r^2) = 3 / (pi r^2). */
QFN float kd_kernel_cone(float d2, float r2) {
  if (!(d2 < r2)) return 0.0f;
  return (3.0f / (M_PI_F * r2)) * (1.0f - sqrt(d2 / r2));
}

/* Epanechnikov (Silverman 1986, 2-D): K = 2 / (pi r^2) (1 - d^2/r^2). */
QFN float kd_kernel_epanechnikov(float d2, float r2) {
  if (!(d2 < r2)) return 0.0f;
  return (2.0f / (M_PI_F * r2)) * (1.0f - d2 / r2);
}

/* kind is a KD_KERNEL_* value taken from the render parameters at run time. */
QFN float kd_kernel(int kind, float d2, float r2) {
  if (kind == KD_KERNEL_CONE) return kd_kernel_cone(d2, r2);
  if (kind == KD_KERNEL_EPANECHNIKOV) return kd_kernel_epanechnikov(d2, r2);
  return kd_kernel_constant(d2, r2);
}

#endif
