// The scene on a device: the BVH built and flattened, shading data in leaf
// order, every buffer a kernel's SCENE_VIEW_ARGS names, and the program
// options (feature mask) the scene needs.
#pragma once
#include <string>
#include <vector>

#include "bvh/bvh_build.h"
#include "cl/runtime.h"
#include "scene/scene.h"

namespace quasar {

struct DeviceScene {
  // Host copies in the order the device sees them (leaf order for triangles).
  FlatBvh bvh;
  std::vector<TriShade> shade;  // shade[i] belongs to bvh.tris[i]; bvh.tris[i].prim == i
  std::vector<int> leaf_to_scene;  // bvh.tris[i] was scene triangle leaf_to_scene[i]
  float center[3] = {0, 0, 0};
  float radius = 1.0f;
  uint32_t features = 0;
  int bvh_width = 4;  // the tree built and uploaded (bvh.width): programs need -DQUASAR_BVH_WIDTH of it

  cl::Buffer nodes, tris, shade_buf, mats, lights, emit, tex, texels;
  cl::Buffer media;  // empty (no allocation) when the scene has no media

  // Builds the BVH of width 4 or 8 (only that one) and uploads everything;
  // `features` is the scene's mask.
  DeviceScene(const Scene& scene, ClContext& cl, int bvh_width = 4);

  // Sets kernel arguments 1..9 (SCENE_VIEW_ARGS after params) and returns 10,
  // the index of the first kernel-specific argument. Argument 0 is params.
  int set_args(cl::Kernel& k, cl::Buffer& params) const;
};

// The traversal record of an exact sphere or disk (TriShade flags TRI_SPHERE,
// TRI_DISK) from its shading data (types.h, TriVerts); triangles unchanged.
void set_analytic_record(const TriShade& sh, TriVerts* tv);

// The work-group size for a kernel of the render: at most kMaxWorkGroup.
// Left to itself PoCL picks 4096 work-items, and their private arrays
// (traversal and kNN stacks) overflow its thread stack.
constexpr size_t kMaxWorkGroup = 64;
size_t work_group_size(const cl::Kernel& k, const ClContext& cl);
// n work-items rounded up to whole work-groups of `local`.
inline cl::NDRange global_size(long long n, size_t local) {
  return cl::NDRange((size_t)((n + (long long)local - 1) / (long long)local * (long long)local));
}

// The program options for a scene's feature mask and tree:
// "-DQUASAR_FEATURES=0x.. -DQUASAR_BVH_WIDTH=4|8 [-cl-fast-relaxed-math]".
// bvh_width has no default on purpose: a program that reads a DeviceScene's
// buffers must be built for its DeviceScene::bvh_width.
std::string program_options(uint32_t features, bool fast_math, int bvh_width);

}  // namespace quasar
