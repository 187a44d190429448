/* bvh_width.h: which BVH a program traverses, from -DQUASAR_BVH_WIDTH=4|8.
 *
 * A render program compiles one traversal (intersect.h's bvh_intersect and
 * bvh_occluded, on BvhTreeNode) and its scene buffers hold only that tree
 * (host/device/device_scene.cpp, program_options). The width is code shape,
 * not a tuned value (style.md, pattern 3): it is in the program options, so
 * in the program cache key. Without the define (the host build of the shared
 * maths, the test kernels) it is 4. */
#ifndef QUASAR_BVH_WIDTH_H
#define QUASAR_BVH_WIDTH_H
#include "types.h"

#ifndef QUASAR_BVH_WIDTH
#define QUASAR_BVH_WIDTH 4
#endif
#if QUASAR_BVH_WIDTH == 8
typedef BvhNode8 BvhTreeNode;
#elif QUASAR_BVH_WIDTH == 4
typedef BvhNode BvhTreeNode;
#else
#error "QUASAR_BVH_WIDTH must be 4 or 8"
#endif

#endif
