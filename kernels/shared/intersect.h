/* intersect.h: ray/triangle and ray/BVH queries, one source for host and device.
 *
 * Two BVH layouts of kernels/shared/types.h, built by host/bvh/bvh_build.cpp:
 * the depth-first 4-wide tree (BvhNode, bvh4_intersect / bvh4_occluded) and
 * the 8-wide compressed one (BvhNode8, bvh8_*), with the same TriVerts
 * leaves, tested by one leaf_intersect / leaf_occluded. bvh_intersect and
 * bvh_occluded, the entry points of every render kernel, traverse the tree
 * -DQUASAR_BVH_WIDTH selects (bvh_width.h; end of this file). Compiled by g++ this header is the
 * CPU reference that tests/device/test_bvh_device.cpp compares every OpenCL
 * device against bit for bit; tests/cpu/test_bvh.cpp compares it with Embree.
 *
 * Numerical contract
 *  - Triangles: the watertight test of Woop, Benthin and Wald, "Watertight
 *    Ray/Triangle Intersection", JCGT 2(1), 2013. A ray through a shared edge or
 *    vertex of a mesh whose neighbouring triangles use bit-identical vertex
 *    coordinates hits at least one of them. Neither side is culled. The paper's
 *    double-precision re-evaluation of edge functions that come out exactly zero
 *    is left out (no double on the device); it only sharpens which triangle wins
 *    a tie, the edge functions of a shared edge are still exact negatives of each
 *    other, so watertightness holds without it. A triangle flat along a coordinate
 *    axis (box faces, quads, ground planes) has its distance t from that axis
 *    alone, not from Woop's T / det (tri_intersect_pre): good to ulps of t,
 *    where T / det errs by ulps of the vertices' coordinates relative to the
 *    origin, 1 m for a ground quad of half-size 1e7 m.
 *  - Boxes: the slab test with the exit distance scaled up (pbrt-v4,
 *    Bounds3::IntersectP, uses 1 + 2 gamma(3)), which makes it conservative
 *    against the rounding of t = (b - o) * (1/d): with eps = 2^-24, the
 *    subtraction and the product err by eps each and the reciprocal by up to
 *    2.5 ulp = 5 eps (what OpenCL 1.2 allows for division; PoCL's rcp-based
 *    division under -cl-fast-relaxed-math measured 2e-7 = 3.3 eps), so each
 *    distance is off by < 7 eps and entry and exit together by < 14 eps:
 *    RAY_BOX_ROBUST = 1 + 16 eps. A ray aimed exactly at a box corner or edge
 *    therefore never misses the box.
 *    Direction components below RAY_INV_SMALL (exact zeros of axis-parallel
 *    rays included) use the finite reciprocal +-RAY_INV_BIG. The builder pads
 *    every node box outward by about 8 ulps plus an absolute 1e-10
 *    (bvh_build.cpp, pad_down and pad_up), so a ray lying exactly in a box's face plane
 *    still sees a slab of width >= 1e-10 and so an exit distance >= 1e10; the
 *    same 1e-10 covers the drift (< 1e-20 t) of replacing a tiny component.
 *  - Ranges: hits have 0 < t <= tmax. No INFINITY anywhere: kernels may be built
 *    with -cl-fast-relaxed-math (finite-only maths); callers pass a finite tmax
 *    such as Q_BIG.
 *  - Scale: products (b - o) * RAY_INV_BIG stay finite while scene coordinates
 *    stay below about 1e18 in magnitude; the triangle test's n . a, of size
 *    |p - o|^3, while they stay below about 1e12.
 *  - Hit points: tri_hit_point (the barycentric point, or o + t d with an
 *    error bound where the vertices are far from the hit), spawned rays from
 *    offset_ray_origin_err.
 *  - Spheres and disks (FEAT_ANALYTIC, PRIM_SPHERE / PRIM_DISK records in the
 *    same leaves, prim_intersect): see "Analytic primitives" below. A root is
 *    accepted only if it exceeds a bound on its own rounding error, so a ray
 *    spawned off the surface (sphere_hit_point's error, then
 *    offset_ray_origin_err) does not find its own surface again.
 *
 * Stack bound (BVH_STACK_SIZE): at each node the closest-hit traversal
 * pushes the (at most four) children the ray enters, inner nodes and leaves
 * alike, and pops the nearest; entries above an inner child are popped (and
 * their subtrees finished) before it, so every ancestor of the current node
 * leaves at most three entries behind: at a node of depth k (edges from the
 * root) the stack holds at most 3 k entries before its own pushes, 3 k + 4
 * after. A tree of depth D (the deepest node) so needs 3 D + 4 entries:
 * BVH_STACK_SIZE = 3 BVH_MAX_DEPTH + 4. (Until the 8-wide tree came this read
 * 3 D + 1, counting only inner children; that holds for bvh4_occluded, which
 * tests leaves at once, but not for bvh4_intersect, which pushes them.)
 * build_bvh() guarantees depth <= BVH_MAX_DEPTH: it asks Embree for that
 * maxDepth, checks the depth of the flattened tree, and falls back to a
 * median-split build (depth about log4(triangles / leaf size)) if Embree cannot
 * meet it.
 *
 * The 8-wide compressed tree (BvhNode8, bvh8_intersect, bvh8_occluded)
 *  - Compressed boxes: child c's plane on axis a is b = org[a] + q * s[a],
 *    q = 0..255, s[a] = 2^e[a]. The builder picks e[a] and org[a] = k 2^e[a]
 *    (k an integer) with |k| + 255 < 2^24, so b = (k + q) 2^e[a] is a float;
 *    q * s[a] (a power-of-two scaling of an integer below 2^8) and the sum
 *    are then exact in float arithmetic, fused or not, on every device: the
 *    traversal sees the box [org + qlo s, org + qhi s] itself, no rounding.
 *    The builder rounds outward: qlo = the largest q with org + q s <= the
 *    (padded) child bound below, qhi = the smallest with org + q s >= the
 *    bound above, both checked in exact (double) arithmetic. So the box
 *    traversal tests contains the padded child box, which contains every
 *    primitive of the child's subtree. The slab test on it is the 4-wide
 *    one, t = (b - o) * (1/d) with the exit scaled by RAY_BOX_ROBUST, whose
 *    guarantee (a ray that meets a box in exact arithmetic is not reported
 *    to miss it) holds for any box with float planes: it holds for the
 *    quantised box, and a ray that meets a primitive meets the padded
 *    child box, hence the larger quantised box, hence is not culled.
 *    Quantisation only adds false positives (boxes at most one step s[a]
 *    larger per side; s[a] <= the node's extent / 255 except where the
 *    24-bit bound on k forces s[a] up to about one ulp of org[a]).
 *  - Child order: slots are in octant order (types.h); the ray's octant o
 *    (sign bits of its direction) gives the visiting rank k of slot k ^ o.
 *    Closest hit pushes the entered children farthest rank first, each by
 *    insertion on its entry distance, as the 4-wide traversal does; the
 *    octant order makes the pushes arrive almost sorted.
 *  - Stack bound (BVH8_STACK_SIZE): as above with eight lanes: each ancestor
 *    leaves at most seven entries, a node pushes at most eight, so a tree of
 *    depth D needs 7 D + 8 entries (closest hit pushes leaves too; the
 *    deepest nodes push only leaves); bvh8_occluded pushes inner children
 *    only, 7 (D - 1) + 8 <= 7 D + 8. build_bvh() keeps D <= BVH8_MAX_DEPTH
 *    for the 8-wide tree as for the 4-wide one (Embree's maxDepth, a check,
 *    an 8-way median-split fallback).
 *  - Leaves: the triangle range [tri_base + first, + count) of the 4-wide
 *    tree's format; every traversal tests a leaf's primitives through
 *    prim_intersect. */
#ifndef QUASAR_INTERSECT_H
#define QUASAR_INTERSECT_H
#include "qcompat.h"
#include "types.h"
#include "features.h"
#include "bvh_width.h"

#define BVH_STACK_SIZE (3 * BVH_MAX_DEPTH + 4)
#define BVH8_STACK_SIZE (7 * BVH8_MAX_DEPTH + 8)
#ifndef BVH8_SORT
#define BVH8_SORT 1
#endif
/* A test may define BVH_STACK_PROBE(sp) before including this header to see
 * the stack's fill after each node's pushes (tests/cpu/test_bvh_stack.cpp). */
#ifndef BVH_STACK_PROBE
#define BVH_STACK_PROBE(sp)
#endif

/* 1 + 16 eps = 1 + 2^-20, exactly representable (see "Boxes" above). */
#define RAY_BOX_ROBUST 1.00000095367431640625f
/* Direction components below RAY_INV_SMALL in magnitude get the reciprocal
 * +-RAY_INV_BIG (a finite stand-in for 1/0, as Embree's rcp_safe does). */
#define RAY_INV_SMALL 1.0e-20f
#define RAY_INV_BIG 1.0e20f

typedef struct {
  float t, u, v; /* p = (1-u-v) p0 + u p1 + v p2 */
  int prim;      /* TriVerts.prim of the closest hit; -1: miss */
} Hit;
QSTATIC_ASSERT(hit_size, sizeof(Hit) == 16); /* kernels write Hit arrays the host reads */

/* Per-ray constants of the box and triangle tests, computed once per ray. */
typedef struct {
  float ox, oy, oz;
  float ix, iy, iz;    /* safe reciprocal direction */
  int nx, ny, nz;      /* BvhNode.box row of each axis's near plane: 2 a, or 2 a + 1
                          (the upper bound) where the direction is negative */
  int kx, ky, kz;      /* Woop et al. 2013, section 3: kz = dominant axis of d */
  float sx, sy, sz;    /* shear constants (eq. 4-5) */
  float okx, oky, okz; /* origin permuted by (kx, ky, kz) */
  float ikx, iky;      /* safe reciprocals of d[kx], d[ky] (triangles flat along kx, ky) */
} RayPre;

QFN float ray_safe_inv(float d) {
  if (d < RAY_INV_SMALL && d > -RAY_INV_SMALL) return d < 0.0f ? -RAY_INV_BIG : RAY_INV_BIG;
  return 1.0f / d;
}

QFN RayPre ray_prepare(vec3 o, vec3 d) {
  RayPre r;
  r.ox = o.x;
  r.oy = o.y;
  r.oz = o.z;
  r.ix = ray_safe_inv(d.x);
  r.iy = ray_safe_inv(d.y);
  r.iz = ray_safe_inv(d.z);
  r.nx = r.ix < 0.0f;
  r.ny = 2 + (r.iy < 0.0f);
  r.nz = 4 + (r.iz < 0.0f);
  /* Dominant axis kz; kx, ky follow cyclically, swapped if d[kz] < 0 to keep
   * the winding (and so the sign of the edge functions) consistent. */
  float ax = fabs(d.x), ay = fabs(d.y), az = fabs(d.z);
  int kz = (ax > ay) ? (ax > az ? 0 : 2) : (ay > az ? 1 : 2);
  int kx = kz == 2 ? 0 : kz + 1;
  int ky = kx == 2 ? 0 : kx + 1;
  float dz = vget(d, kz);
  if (dz < 0.0f) {
    int tmp = kx;
    kx = ky;
    ky = tmp;
  }
  r.kx = kx;
  r.ky = ky;
  r.kz = kz;
  /* The reciprocals above, permuted, instead of more divisions: ikx, iky are
   * ray_safe_inv(d[kx]), ray_safe_inv(d[ky]), and 1 / dz is ray_safe_inv(dz)
   * unless dz is tiny (a direction of length below about RAY_INV_SMALL: dz
   * is its largest component). */
  vec3 inv = v3(r.ix, r.iy, r.iz);
  r.sz = dz < RAY_INV_SMALL && dz > -RAY_INV_SMALL ? 1.0f / dz : vget(inv, kz);
  /* The shear d[kx] / dz as d[kx] * (1 / dz): a ray's constants, so any
   * rounding of them is the same for every triangle it meets (the shared
   * edges still agree). */
  r.sx = vget(d, kx) * r.sz;
  r.sy = vget(d, ky) * r.sz;
  r.okx = vget(o, kx);
  r.oky = vget(o, ky);
  r.okz = vget(o, kz);
  r.ikx = vget(inv, kx);
  r.iky = vget(inv, ky);
  return r;
}

/* Woop et al. 2013, fig. 1 (without the double fallback, see above), with the
 * ray constants precomputed. On a hit with 0 < t <= tmax, writes t and the
 * barycentrics of p1 (u) and p2 (v) and returns 1. */
QFN int tri_intersect_pre(const RayPre* r, QG const TriVerts* tri, float tmax, float* t_out, float* u_out,
                          float* v_out) {
  /* Vertices relative to the origin (computed per vertex, independent of the
   * triangle: this is what makes shared edges agree bit for bit). */
  float p0x = tri->p0[r->kx], p0y = tri->p0[r->ky], p0z = tri->p0[r->kz];
  float p1x = tri->p1[r->kx], p1y = tri->p1[r->ky], p1z = tri->p1[r->kz];
  float p2x = tri->p2[r->kx], p2y = tri->p2[r->ky], p2z = tri->p2[r->kz];
  float akx = p0x - r->okx, aky = p0y - r->oky, akz = p0z - r->okz;
  float bkx = p1x - r->okx, bky = p1y - r->oky, bkz = p1z - r->okz;
  float ckx = p2x - r->okx, cky = p2y - r->oky, ckz = p2z - r->okz;
  /* Shear and scale into ray space (eq. 6). */
  float Ax = akx - r->sx * akz, Ay = aky - r->sy * akz;
  float Bx = bkx - r->sx * bkz, By = bky - r->sy * bkz;
  float Cx = ckx - r->sx * ckz, Cy = cky - r->sy * ckz;
  /* Scaled barycentrics: 2D edge functions (eq. 7). */
  float U = Cx * By - Cy * Bx;
  float V = Ax * Cy - Ay * Cx;
  float W = Bx * Ay - By * Ax;
  if ((U < 0.0f || V < 0.0f || W < 0.0f) && (U > 0.0f || V > 0.0f || W > 0.0f)) return 0;
  float det = U + V + W;
  if (det == 0.0f) return 0;
  /* The distance t. Woop et al.'s T / det interpolates the vertices' sheared
   * z with the barycentrics: it errs by ulps of the largest coordinate of the
   * translated vertices, whatever the hit. For a triangle whose vertices lie
   * far from the ray origin compared with the hit (a ground quad of half-size
   * 1e7 m seen from 5 m) that is far too much: 1 m at 1e7 m, and a shadow ray
   * leaving the quad hits it again (the shear A = a - s a_z mixes the large
   * in-plane coordinates into the other two). A triangle flat along a
   * coordinate axis (its three vertices share that coordinate exactly, as
   * the faces of boxes, quads and ground planes do) has t from that axis
   * alone, (p0 - o)[axis] / d[axis]: two roundings of t itself, however far
   * its vertices reach. Only the comparisons are added to the traversal, and
   * only for rays inside the triangle; the edge functions still decide hit or
   * miss, so watertightness is unchanged. */
  float t;
  if (p0z == p1z && p0z == p2z) {
    t = akz * r->sz;
  } else if (p0x == p1x && p0x == p2x) {
    t = akx * r->ikx;
  } else if (p0y == p1y && p0y == p2y) {
    t = aky * r->iky;
  } else {
    float T = U * (r->sz * akz) + V * (r->sz * bkz) + W * (r->sz * ckz);
    /* Sign test on T before the division (t must be > 0). */
    if (det < 0.0f ? (T >= 0.0f) : (T <= 0.0f)) return 0;
    t = T * (1.0f / det);
  }
  if (!(t > 0.0f && t <= tmax)) return 0;
  float rcp = 1.0f / det;
  *t_out = t;
  *u_out = V * rcp;
  *v_out = W * rcp;
  return 1;
}

QFN int tri_intersect_watertight(vec3 o, vec3 d, QG const TriVerts* tri, float tmax, float* t, float* u,
                                 float* v) {
  RayPre r = ray_prepare(o, d);
  return tri_intersect_pre(&r, tri, tmax, t, u, v);
}

/* ---- Analytic primitives (FEAT_ANALYTIC) ----------------------------------
 *
 * Sphere (centre c, radius r): the quadratic as pbrt-v4 (Sphere::BasicIntersect,
 * book 6.8.4) forms it, with b halved: a t^2 + 2 b t + cc = 0, oc = o - c,
 * a = d.d, b = oc.d, cc = oc.oc - r^2. The discriminant b^2 - a cc is formed
 * as a (r - l)(r + l), l = |oc - (b / a) d| the distance from the centre to
 * the line: its error is ulps of r |oc| instead of ulps of b^2 ~ |oc|^2 (the
 * classic form loses every digit for a small sphere seen from afar). The
 * roots are q / a and cc / q, q = -(b + sign(b) sqrt(disc)) (no cancellation).
 * pbrt carries interval bounds through every step; here the same steps carry
 * a scalar bound on each quantity's absolute error (sphere_roots), in units of
 * gamma(n) = n eps / (1 - n eps), eps = 2^-24, with the slack of OpenCL 1.2's
 * 3-ulp sqrt and 2.5-ulp division folded into the counts. A root t is a hit
 * only if t > its error bound (and t <= tmax): the root that a spawned ray
 * (whose origin moved off the surface by more than the hit point's error)
 * finds at ~0 is never taken, wherever the sphere is. oc = o - c is exact
 * (Sterbenz) for an origin on or near the surface of a sphere away from the
 * origin, which keeps a sphere at 1e5 as sharp as one at 0.
 * Disk (centre c, unit normal n, radius R): t = ((c - o).n) / (d.n), accepted
 * if t exceeds its error bound (ulps of sum |(c - o)_i n_i| / |d.n|), then
 * |o + t d - c|^2 <= R^2. */
#define RAY_EPS_F 5.9604645e-8f
#define RAY_GAMMA(n) ((float)(n) * RAY_EPS_F / (1.0f - (float)(n) * RAY_EPS_F))
#define RAY_ANALYTIC_OFFSET 4.0f

#if QF_ANALYTIC

/* Both roots of the ray (o, d) against the sphere (c, r), t0 <= t1, with
 * error bounds e0, e1, and in *side -1 when the origin is inside the sphere
 * beyond rounding (cc < -its error: then t0 < 0 < t1 for certain), +1 outside,
 * 0 within rounding of the surface; 0 when the line misses (or grazes within
 * rounding). */
QFN int sphere_roots(vec3 o, vec3 d, vec3 c, float r, float* t0, float* e0, float* t1, float* e1, int* side) {
  vec3 oc = vsub(o, c);
  float a = vdot(d, d);
  float b = vdot(oc, d);
  float oc2 = vdot(oc, oc);
  float cc = oc2 - r * r;
  float f = b / a;
  vec3 fp = vsub(oc, vscale(d, f));
  float l = sqrt(vdot(fp, fp));
  float disc = a * (r - l) * (r + l);
  float ec = RAY_GAMMA(7) * (oc2 + r * r);
  *side = cc < -ec ? -1 : (cc > ec ? 1 : 0);
  if (!(disc >= 0.0f)) {
    if (*side >= 0) return 0;
    disc = 0.0f; /* certainly inside: the line meets the sphere whatever the rounding */
  }
  float sq = sqrt(disc);
  float q = b < 0.0f ? sq - b : -(b + sq);
  if (q == 0.0f) return 0; /* tangent at the origin: both roots 0 */
  float loc = sqrt(oc2), la = sqrt(a);
  /* Error bounds, each a sum of what the inputs carry and the roundings of the step. */
  float eb = RAY_GAMMA(5) * loc * la;               /* b: oc rounded, a dot of 3 */
  float el = RAY_GAMMA(12) * loc + RAY_GAMMA(4) * l; /* l: oc, f (from b), f d, oc - f d, the norm */
  float ed = a * (r + l) * (el + RAY_GAMMA(5) * (r + l)); /* disc */
  float esq = 2.0f * ed / qmax(sq + sqrt(ed), 1e-30f) + RAY_GAMMA(4) * sq; /* |sqrt(x') - sqrt(x)| <= min(e / sqrt x', sqrt e) */
  float eq = eb + esq + RAY_GAMMA(1) * fabs(q);
  float ta = q / a, tb = cc / q;
  float ea = eq / a + RAY_GAMMA(6) * fabs(ta);
  float eb2 = (ec + fabs(tb) * eq) / fabs(q) + RAY_GAMMA(4) * fabs(tb);
  if (ta <= tb) {
    *t0 = ta, *e0 = ea, *t1 = tb, *e1 = eb2;
  } else {
    *t0 = tb, *e0 = eb2, *t1 = ta, *e1 = ea;
  }
  return 1;
}

/* The nearest root in (its error bound, tmax]; from an origin certainly
 * inside, the far root whenever it is positive (a ray entering the sphere at
 * a grazing angle has a far root within its own error of 0, and must still
 * leave: the spawn offset puts the origin inside beyond rounding). */
QFN int sphere_intersect(vec3 o, vec3 d, QG const TriVerts* pr, float tmax, float* t_out) {
  float t0, e0, t1, e1;
  int side;
  if (!sphere_roots(o, d, v3ga(pr->p0), pr->p1[0], &t0, &e0, &t1, &e1, &side)) return 0;
  if (side < 0) {
    if (!(t1 > 0.0f && t1 <= tmax)) return 0;
    *t_out = t1;
    return 1;
  }
  if (t0 > e0 && t0 <= tmax) {
    *t_out = t0;
    return 1;
  }
  if (t1 > e1 && t1 <= tmax) {
    *t_out = t1;
    return 1;
  }
  return 0;
}

/* The hit point of a sphere hit at t, pushed onto the sphere (pbrt-v4's
 * refinement: oc + t d scaled to length r), its unit outward normal, and in
 * *err a bound on its distance from the sphere: pbrt's gamma(5) |p - c| per
 * coordinate plus the rounding of c + (p - c), taken along the normal. */
QFN vec3 sphere_hit_point(QG const TriVerts* pr, vec3 o, vec3 d, float t, vec3* n, float* err) {
  vec3 c = v3ga(pr->p0);
  float r = pr->p1[0];
  vec3 pc = vmadd(vsub(o, c), d, t);
  float len = vlen(pc);
  if (!(len > 0.0f)) pc = v3(0.0f, 1.0f, 0.0f), len = 1.0f;
  vec3 nn = vscale(pc, 1.0f / len);
  pc = vscale(nn, r);
  vec3 p = vadd(c, pc);
  vec3 an = vabs(nn);
  *n = nn;
  *err = RAY_GAMMA(6) * vdot(an, vabs(pc)) + RAY_GAMMA(2) * vdot(an, vabs(p));
  return p;
}

/* The spawn point of a ray leaving an analytic primitive (pbrt-v4,
 * OffsetRayOrigin): p moved by RAY_ANALYTIC_OFFSET times its error bound err
 * along the normal, to the side dir points into, then each coordinate rounded
 * one float away. The factor 4 (pbrt: 1) puts the origin beyond the rounding
 * of sphere_roots' cc, so that an inward ray knows it starts inside (err is
 * about 6 eps r, cc's error bound 14 eps r^2, a depth h gives cc = -2 r h). Not the
 * triangles' 256-ulp integer step (offset_ray_origin): at coordinates of 1e5
 * that step is 2 m, which crosses a 1 m sphere. */
QFN vec3 offset_ray_origin_analytic(vec3 p, float err, vec3 n, vec3 dir) {
  if (vdot(n, dir) < 0.0f) n = vneg(n);
  vec3 off = vscale(n, RAY_ANALYTIC_OFFSET * err);
  vec3 po = vadd(p, off);
  po.x = off.x > 0.0f ? nextafter(po.x, Q_BIG) : (off.x < 0.0f ? nextafter(po.x, -Q_BIG) : po.x);
  po.y = off.y > 0.0f ? nextafter(po.y, Q_BIG) : (off.y < 0.0f ? nextafter(po.y, -Q_BIG) : po.y);
  po.z = off.z > 0.0f ? nextafter(po.z, Q_BIG) : (off.z < 0.0f ? nextafter(po.z, -Q_BIG) : po.z);
  return po;
}

/* Disk: the plane distance with its error bound, then the radius test. */
QFN int disk_intersect(vec3 o, vec3 d, QG const TriVerts* pr, float tmax, float* t_out) {
  vec3 c = v3ga(pr->p0), n = v3ga(pr->p1);
  float R = pr->p2[0];
  float dn = vdot(d, n);
  if (!(fabs(dn) > 1e-30f)) return 0;
  vec3 co = vsub(c, o);
  float t = vdot(co, n) / dn;
  float et = RAY_GAMMA(6) * vdot(vabs(co), vabs(n)) / fabs(dn) + RAY_GAMMA(3) * fabs(t);
  if (!(t > et && t <= tmax)) return 0;
  vec3 pc = vsub(vscale(d, t), co);
  if (!(vlen2(pc) <= R * R)) return 0;
  *t_out = t;
  return 1;
}

/* The hit point of a disk hit: o + t d moved onto the plane, and a bound on
 * its remaining distance from the plane (the rounding of o + t d and of the
 * projection, gamma(8) of the magnitudes along the normal, as tri_hit_point). */
QFN vec3 disk_hit_point(QG const TriVerts* pr, vec3 o, vec3 d, float t, float* err) {
  vec3 c = v3ga(pr->p0), n = v3ga(pr->p1);
  vec3 p = vmadd(o, d, t);
  float h = vdot(vsub(p, c), n);
  vec3 q = vmadd(p, n, -h);
  vec3 an = vabs(n);
  *err = RAY_GAMMA(8) * (vdot(an, vadd(vadd(vabs(o), vabs(vscale(d, t))), vabs(c))) + fabs(h));
  return q;
}
#endif

/* The one primitive test of the BVH leaves: a triangle (Woop et al.), or with
 * FEAT_ANALYTIC a sphere or disk by the record's kind (u = v = 0 for those:
 * surface.h computes their parameters at the hit). */
QFN int prim_intersect(const RayPre* r, vec3 o, vec3 d, QG const TriVerts* tv, float tmax, float* t, float* u,
                       float* v) {
#if QF_ANALYTIC
  if (tv->kind != PRIM_TRIANGLE) {
    *u = 0.0f;
    *v = 0.0f;
    if (tv->kind == PRIM_SPHERE) return sphere_intersect(o, d, tv, tmax, t);
    return disk_intersect(o, d, tv, tmax, t);
  }
#endif
  (void)o;
  (void)d;
  return tri_intersect_pre(r, tv, tmax, t, u, v);
}

/* Entry distances into the four child boxes of node n; lanes the ray does
 * not enter within (0, tmax] get -1. */
QFN qf4 ray_box4(const RayPre* r, QG const BvhNode* n, float tmax) {
  qf4 ox = qf4_splat(r->ox), oy = qf4_splat(r->oy), oz = qf4_splat(r->oz);
  qf4 ix = qf4_splat(r->ix), iy = qf4_splat(r->iy), iz = qf4_splat(r->iz);
  qf4 t0x = qf4_mul(qf4_sub(qf4_load(n->box[r->nx]), ox), ix);
  qf4 t1x = qf4_mul(qf4_sub(qf4_load(n->box[r->nx ^ 1]), ox), ix);
  qf4 t0y = qf4_mul(qf4_sub(qf4_load(n->box[r->ny]), oy), iy);
  qf4 t1y = qf4_mul(qf4_sub(qf4_load(n->box[r->ny ^ 1]), oy), iy);
  qf4 t0z = qf4_mul(qf4_sub(qf4_load(n->box[r->nz]), oz), iz);
  qf4 t1z = qf4_mul(qf4_sub(qf4_load(n->box[r->nz ^ 1]), oz), iz);
  qf4 tn = qf4_max(qf4_max(t0x, t0y), qf4_max(t0z, qf4_splat(0.0f)));
  qf4 tf = qf4_mul(qf4_min(qf4_min(t1x, t1y), qf4_min(t1z, qf4_splat(tmax))), qf4_splat(RAY_BOX_ROBUST));
  return qf4_le_else(tn, tf, -1.0f);
}

/* ---- Traversal pieces both widths share ----------------------------------- */

/* The closest hit among the primitives [first, first + count) of a leaf:
 * each one closer than hit->t replaces it. Both trees call this (and
 * leaf_occluded), so a leaf is tested the same way at either width. */
QFN void leaf_intersect(const RayPre* r, vec3 o, vec3 d, QG const TriVerts* tris, int first, int count, Hit* hit) {
  for (int i = first; i < first + count; ++i) {
    float t, u, v;
    if (prim_intersect(r, o, d, tris + i, hit->t, &t, &u, &v)) {
      hit->t = t;
      hit->u = u;
      hit->v = v;
      hit->prim = tris[i].prim;
    }
  }
}

/* Whether any primitive of [first, first + count) is hit within (0, tmax]. */
QFN int leaf_occluded(const RayPre* r, vec3 o, vec3 d, QG const TriVerts* tris, int first, int count, float tmax) {
  for (int i = first; i < first + count; ++i) {
    float t, u, v;
    if (prim_intersect(r, o, d, tris + i, tmax, &t, &u, &v)) return 1;
  }
  return 0;
}

/* The closest-hit traversal stack, arrays the caller sizes for its width:
 * child (node index or first primitive), count (0: inner node, else the
 * leaf's primitives) and entry distance t; sp entries in use. */
typedef struct {
  int* child;
  int* count;
  float* t;
  int sp;
} TraversalStack;

/* Push a child entered at distance t, keeping the entries above `base` (this
 * node's pushes) sorted farthest first when `sorted` (insertion). */
QFN void stack_push(TraversalStack* s, int base, int child, int count, float t, int sorted) {
  int j = s->sp++;
  if (sorted) {
    for (; j > base && s->t[j - 1] < t; --j) {
      s->child[j] = s->child[j - 1];
      s->count[j] = s->count[j - 1];
      s->t[j] = s->t[j - 1];
    }
  }
  s->child[j] = child;
  s->count[j] = count;
  s->t[j] = t;
}

/* Pop until an inner node that can still hold a closer hit, testing the
 * leaves popped on the way (a popped entry farther than the current closest
 * t is culled). Returns the node, or -1 when the stack is empty. */
QFN int stack_pop_node(TraversalStack* s, const RayPre* r, vec3 o, vec3 d, QG const TriVerts* tris, Hit* hit) {
  for (;;) {
    if (s->sp == 0) return -1;
    int k = --s->sp;
    if (s->t[k] > hit->t * RAY_BOX_ROBUST) continue;
    if (s->count[k] == 0) return s->child[k];
    leaf_intersect(r, o, d, tris, s->child[k], s->count[k], hit);
  }
}

QFN void hit_clear(Hit* hit, float tmax) {
  hit->prim = -1;
  hit->t = tmax;
  hit->u = 0.0f;
  hit->v = 0.0f;
}

/* ---- 4-wide tree ---------------------------------------------------------- */

/* Closest hit. At each node the four child boxes are tested together and
 * the children the ray enters, leaves and inner nodes alike, are pushed with
 * their entry distances, farthest first; the nearest is popped next, and a
 * popped child is culled against the current closest t. */
QFN int bvh4_intersect(QG const BvhNode* nodes, QG const TriVerts* tris, vec3 o, vec3 d, float tmax, Hit* hit) {
  RayPre r = ray_prepare(o, d);
  int child[BVH_STACK_SIZE], count[BVH_STACK_SIZE];
  float te_stack[BVH_STACK_SIZE];
  TraversalStack st = {child, count, te_stack, 0};
  hit_clear(hit, tmax);
  int ni = 0;
  do {
    QG const BvhNode* n = nodes + ni;
    float te[4];
    qf4_store(ray_box4(&r, n, hit->t), te);
    int base = st.sp;
    for (int c = 0; c < 4; ++c)
      if (te[c] >= 0.0f) stack_push(&st, base, n->child[c], n->count[c], te[c], 1);
    BVH_STACK_PROBE(st.sp);
    ni = stack_pop_node(&st, &r, o, d, tris, hit);
  } while (ni >= 0);
  return hit->prim >= 0;
}

/* Any hit with 0 < t <= tmax (shadow rays). */
QFN int bvh4_occluded(QG const BvhNode* nodes, QG const TriVerts* tris, vec3 o, vec3 d, float tmax) {
  RayPre r = ray_prepare(o, d);
  int stack[BVH_STACK_SIZE];
  int sp = 0;
  int ni = 0;
  for (;;) {
    QG const BvhNode* n = nodes + ni;
    float te[4];
    qf4_store(ray_box4(&r, n, tmax), te);
    for (int c = 0; c < 4; ++c) {
      if (te[c] < 0.0f) continue;
      int count = n->count[c];
      if (count == 0) stack[sp++] = n->child[c];
      else if (leaf_occluded(&r, o, d, tris, n->child[c], count, tmax)) return 1;
    }
    BVH_STACK_PROBE(sp);
    if (sp == 0) return 0;
    ni = stack[--sp];
  }
}

/* ---- 8-wide compressed tree ---------------------------------------------- */

/* The scale 2^e of axis a (0..2) of node n, from its biased exponent byte. */
QFN float bvh8_scale(QG const BvhNode8* n, int a) { return as_float(((n->exps >> (8 * a)) & 0xffu) << 23); }

/* The octant of a ray: bit a set where its direction is negative on axis a. */
QFN int ray_octant(const RayPre* r) { return (r->ix < 0.0f) | ((r->iy < 0.0f) << 1) | ((r->iz < 0.0f) << 2); }

/* One axis of the slab test on eight quantised boxes: the planes
 * org + q s (exact, see "Compressed boxes") minus the origin, times 1/d. */
QFN qf8 ray_plane8(QG const uchar* q, float org, float s, float o, float inv) {
  qf8 b = qf8_madd_exact(qf8_bytes(q), qf8_splat(s), qf8_splat(org));
  return qf8_mul(qf8_sub(b, qf8_splat(o)), qf8_splat(inv));
}

/* Entry distances into the eight child boxes of node n; slots the ray does
 * not enter within (0, tmax] get -1. The same slab test as ray_box4. */
QFN qf8 ray_box8(const RayPre* r, QG const BvhNode8* n, float tmax) {
  QG const uchar* q = (QG const uchar*)n->q;
  float sx = bvh8_scale(n, 0), sy = bvh8_scale(n, 1), sz = bvh8_scale(n, 2);
  qf8 t0x = ray_plane8(q + 8 * r->nx, n->org[0], sx, r->ox, r->ix);
  qf8 t1x = ray_plane8(q + 8 * (r->nx ^ 1), n->org[0], sx, r->ox, r->ix);
  qf8 t0y = ray_plane8(q + 8 * r->ny, n->org[1], sy, r->oy, r->iy);
  qf8 t1y = ray_plane8(q + 8 * (r->ny ^ 1), n->org[1], sy, r->oy, r->iy);
  qf8 t0z = ray_plane8(q + 8 * r->nz, n->org[2], sz, r->oz, r->iz);
  qf8 t1z = ray_plane8(q + 8 * (r->nz ^ 1), n->org[2], sz, r->oz, r->iz);
  qf8 tn = qf8_max(qf8_max(t0x, t0y), qf8_max(t0z, qf8_splat(0.0f)));
  qf8 tf = qf8_mul(qf8_min(qf8_min(t1x, t1y), qf8_min(t1z, qf8_splat(tmax))), qf8_splat(RAY_BOX_ROBUST));
  return qf8_le_else(tn, tf, -1.0f);
}

/* Closest hit on the 8-wide tree: as bvh4_intersect, with the slots taken in
 * the ray's octant order (farthest rank pushed first). */
QFN int bvh8_intersect(QG const BvhNode8* nodes, QG const TriVerts* tris, vec3 o, vec3 d, float tmax, Hit* hit) {
  RayPre r = ray_prepare(o, d);
  const int far_first = ray_octant(&r) ^ 7;
  int child[BVH8_STACK_SIZE], count[BVH8_STACK_SIZE];
  float te_stack[BVH8_STACK_SIZE];
  TraversalStack st = {child, count, te_stack, 0};
  hit_clear(hit, tmax);
  int ni = 0;
  do {
    QG const BvhNode8* n = nodes + ni;
    QG const uchar* first = (QG const uchar*)n->lane;
    QG const uchar* cnt = first + 8;
    float te[8];
    qf8_store(ray_box8(&r, n, hit->t), te);
    int base = st.sp;
    for (int k = 0; k < 8; ++k) {
      int c = k ^ far_first;
      int cn = cnt[c];
      if (te[c] < 0.0f || cn == BVH8_COUNT_EMPTY) continue;
      stack_push(&st, base, (cn == BVH8_COUNT_INNER ? n->child_base : n->tri_base) + first[c], cn, te[c], BVH8_SORT);
    }
    BVH_STACK_PROBE(st.sp);
    ni = stack_pop_node(&st, &r, o, d, tris, hit);
  } while (ni >= 0);
  return hit->prim >= 0;
}

/* Any hit with 0 < t <= tmax on the 8-wide tree. */
QFN int bvh8_occluded(QG const BvhNode8* nodes, QG const TriVerts* tris, vec3 o, vec3 d, float tmax) {
  RayPre r = ray_prepare(o, d);
  const int far_first = ray_octant(&r) ^ 7;
  int stack[BVH8_STACK_SIZE];
  int sp = 0;
  int ni = 0;
  for (;;) {
    QG const BvhNode8* n = nodes + ni;
    QG const uchar* first = (QG const uchar*)n->lane;
    QG const uchar* cnt = first + 8;
    float te[8];
    qf8_store(ray_box8(&r, n, tmax), te);
    for (int k = 0; k < 8; ++k) {
      int c = k ^ far_first;
      int cn = cnt[c];
      if (te[c] < 0.0f || cn == BVH8_COUNT_EMPTY) continue;
      if (cn == BVH8_COUNT_INNER) stack[sp++] = n->child_base + first[c];
      else if (leaf_occluded(&r, o, d, tris, n->tri_base + first[c], cn, tmax)) return 1;
    }
    BVH_STACK_PROBE(sp);
    if (sp == 0) return 0;
    ni = stack[--sp];
  }
}

/* ---- The tree the program uses (QUASAR_BVH_WIDTH) --------------------------
 *
 * Render programs are built with -DQUASAR_BVH_WIDTH=4 or 8 (host/device,
 * program_options; the program cache key holds the options), and the scene
 * buffers hold only that tree. BvhTreeNode is its node type, and
 * bvh_intersect / bvh_occluded, the entry points every kernel calls, traverse
 * it. Without the define (the host build of the shared maths, test kernels)
 * it is the 4-wide tree. */
#if QUASAR_BVH_WIDTH == 8
QFN int bvh_intersect(QG const BvhTreeNode* nodes, QG const TriVerts* tris, vec3 o, vec3 d, float tmax, Hit* hit) {
  return bvh8_intersect(nodes, tris, o, d, tmax, hit);
}
QFN int bvh_occluded(QG const BvhTreeNode* nodes, QG const TriVerts* tris, vec3 o, vec3 d, float tmax) {
  return bvh8_occluded(nodes, tris, o, d, tmax);
}
#else
QFN int bvh_intersect(QG const BvhTreeNode* nodes, QG const TriVerts* tris, vec3 o, vec3 d, float tmax, Hit* hit) {
  return bvh4_intersect(nodes, tris, o, d, tmax, hit);
}
QFN int bvh_occluded(QG const BvhTreeNode* nodes, QG const TriVerts* tris, vec3 o, vec3 d, float tmax) {
  return bvh4_occluded(nodes, tris, o, d, tmax);
}
#endif

/* Robust spawn point: Waechter and Binder, "A Fast and Robust Method for
 * Avoiding Self-Intersection", Ray Tracing Gems (2019), ch. 6, listing 6-1.
 * p must be the hit point interpolated from the triangle's vertices with the
 * barycentrics (p = (1-u-v) p0 + u p1 + v p2), not o + t d, whose error grows
 * with the distance travelled; a point o + t d goes through
 * offset_ray_origin_err with its error bound (tri_hit_point). ng is the geometric normal (any length, either
 * orientation); the point moves to the side of the surface dir points into:
 * by 256 ulps per unit of normal component in integer steps, or, for
 * coordinates within 1/32 of zero where ulps become too small, by a fixed
 * 2^-16 per unit of normal. These constants assume scene coordinates of order
 * 1e-3 and more: for a model much smaller than that near the origin, the fixed
 * offset is a noticeable fraction of the model. */
#define RAY_OFFSET_ORIGIN (1.0f / 32.0f)
#define RAY_OFFSET_FLOAT_SCALE (1.0f / 65536.0f)
#define RAY_OFFSET_INT_SCALE 256.0f
QFN float offset_coord_scaled(float p, float n, float scale) {
  int of = (int)(RAY_OFFSET_INT_SCALE * n);
  uint step = (uint)(p < 0.0f ? -of : of);
  float pi = as_float(as_uint(p) + step);
  return fabs(p) < RAY_OFFSET_ORIGIN * scale ? p + RAY_OFFSET_FLOAT_SCALE * scale * n : pi;
}
QFN float offset_coord(float p, float n) { return offset_coord_scaled(p, n, 1.0f); }

/* `scale` shrinks the near-zero region and its fixed offset for small
 * scenes: the renderer passes min(1, scene radius), so a model 1e-3 across
 * gets offsets of 1e-3 * 2^-16 near the origin (tests/render/test_extremes.cpp). */
QFN vec3 offset_ray_origin_scaled(vec3 p, vec3 ng, vec3 dir, float scale) {
  vec3 n = vnormalize(ng);
  if (vdot(n, dir) < 0.0f) n = vneg(n);
  return v3(offset_coord_scaled(p.x, n.x, scale), offset_coord_scaled(p.y, n.y, scale),
            offset_coord_scaled(p.z, n.z, scale));
}
QFN vec3 offset_ray_origin(vec3 p, vec3 ng, vec3 dir) { return offset_ray_origin_scaled(p, ng, dir, 1.0f); }

/* A spawn point for a hit point p that may lie up to `err` off its surface's
 * plane (tri_hit_point): p first moves err along the normal, to the side dir
 * points into, then as offset_ray_origin_scaled. err = 0 is exactly
 * offset_ray_origin_scaled. */
QFN vec3 offset_ray_origin_err(vec3 p, float err, vec3 ng, vec3 dir, float scale) {
  if (err > 0.0f) {
    vec3 n = vnormalize(ng);
    p = vmadd(p, n, vdot(n, dir) < 0.0f ? -err : err);
  }
  return offset_ray_origin_scaled(p, ng, dir, scale);
}

/* The hit point of a hit at (t, u, v) of the ray (o, d) on triangle tv, and in
 * *plane_err a bound on its distance from the triangle's plane beyond the
 * rounding offset_ray_origin covers.
 *  - Usually from the barycentrics (plane_err = 0): on the triangle to a few
 *    ulps of its coordinates, as offset_ray_origin requires.
 *  - From o + t d where the vertices lie much farther from the origin than the
 *    hit (HIT_POINT_FAR_RATIO): there the barycentrics, ratios of edge
 *    functions of size |p_i - o|^2, err by ulps of |p_i - o|, and the
 *    interpolated point moves along the surface by as much (1 m on a ground
 *    quad of half-size 1e7 m: a 1 m sphere's shadow is lost), while o + t d
 *    errs by ulps of |o| + t. Its distance from the plane is bounded as in
 *    pbrt-v4 (book, 6.8.5-6.8.6): the rounding of o + t d (gamma(2) per
 *    coordinate) and that of t (tri_intersect_pre: ulps of (p0 - o)[axis] for a
 *    triangle flat along that axis, of the translated vertices' largest
 *    coordinate otherwise; both within gamma(8) sum |n_i a_i| / |n|), summed
 *    along the normal; with margin, gamma(8) on every term. */
#define HIT_POINT_FAR_RATIO 16.0f
#define HIT_POINT_GAMMA8 (8.0f * 5.9604645e-8f / (1.0f - 8.0f * 5.9604645e-8f))
QFN vec3 tri_hit_point(QG const TriVerts* tv, vec3 o, vec3 d, float t, float u, float v, float* plane_err) {
  vec3 p0 = v3ga(tv->p0), p1 = v3ga(tv->p1), p2 = v3ga(tv->p2);
  vec3 a = vsub(p0, o), b = vsub(p1, o), c = vsub(p2, o);
  float far = qmax(qmax(vmaxc(vabs(a)), vmaxc(vabs(b))), vmaxc(vabs(c)));
  vec3 td = vscale(d, t);
  *plane_err = 0.0f;
  if (!(HIT_POINT_FAR_RATIO * vmaxc(vabs(td)) < far))
    return vadd(vadd(vscale(p0, 1.0f - u - v), vscale(p1, u)), vscale(p2, v));
  vec3 n = vcross(vsub(p1, p0), vsub(p2, p0));
  float len = vlen(n);
  vec3 an = vabs(n);
  vec3 sum = vadd(vadd(vabs(o), vabs(td)), vabs(a));
  if (len > 0.0f) *plane_err = HIT_POINT_GAMMA8 * vdot(an, sum) / len;
  return vadd(o, td);
}

#endif
