#include "device/device_scene.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

namespace quasar {

std::string program_options(uint32_t features, bool fast_math, int bvh_width) {
  if (bvh_width != 4 && bvh_width != 8) throw std::invalid_argument("BVH width " + std::to_string(bvh_width) + ": 4 or 8");
  char buf[80];
  std::snprintf(buf, sizeof buf, "-DQUASAR_FEATURES=0x%xu -DQUASAR_BVH_WIDTH=%d", features, bvh_width);
  std::string o = buf;
  if (fast_math) o += " -cl-fast-relaxed-math";
  return o;
}

void set_analytic_record(const TriShade& sh, TriVerts* tv) {
  if (!(sh.flags & (TRI_SPHERE | TRI_DISK))) return;
  const bool sphere = (sh.flags & TRI_SPHERE) != 0;
  tv->kind = sphere ? PRIM_SPHERE : PRIM_DISK;
  for (int a = 0; a < 3; ++a) {
    tv->p0[a] = sh.n0[a];
    tv->p1[a] = sphere ? (a == 0 ? sh.uv[0] : 0.0f) : sh.n1[a];
    tv->p2[a] = !sphere && a == 0 ? sh.uv[0] : 0.0f;
  }
  tv->pad1 = 0;
}

DeviceScene::DeviceScene(const Scene& scene, ClContext& cl, int width) : features(scene.features), bvh_width(width) {
  BvhBuildOptions bo;
  bo.width = width;
  bvh = build_bvh(scene.tri_pos.data(), scene.triangle_count(), bo);
  // Shading data follows the traversal order, and `prim` becomes the leaf
  // index, so that one index serves TriVerts and TriShade (surface.h).
  shade.resize(bvh.tris.size());
  leaf_to_scene.resize(bvh.tris.size());
  std::vector<char> is_sensor(scene.triangle_count(), 0);
  for (const SensorMesh& sm : scene.sensors)
    for (int t = sm.first_prim; t < sm.first_prim + sm.prim_count; ++t) is_sensor[t] = 1;
  for (size_t i = 0; i < bvh.tris.size(); ++i) {
    leaf_to_scene[i] = bvh.tris[i].prim;
    shade[i] = scene.shade[bvh.tris[i].prim];
    if (is_sensor[bvh.tris[i].prim]) shade[i].flags |= TRI_SENSOR;
    bvh.tris[i].prim = (int)i;
    set_analytic_record(shade[i], &bvh.tris[i]);
  }
  for (int a = 0; a < 3; ++a) center[a] = scene.bound_center[a];
  radius = (float)std::max(scene.bound_radius, 1e-6);

  // Only the chosen tree exists (build_bvh fills one node array).
  nodes = width == 8 ? cl.buffer_from("BVH nodes (8-wide)", bvh.nodes8) : cl.buffer_from("BVH nodes (4-wide)", bvh.nodes);
  tris = cl.buffer_from("BVH triangles", bvh.tris);
  shade_buf = cl.buffer_from("triangle shading data", shade);
  mats = cl.buffer_from("materials", scene.materials);
  lights = cl.buffer_from("lights", scene.lights);
  emit = cl.buffer_from("emitter triangles", scene.emit_tris);
  tex = cl.buffer_from("texture table", scene.tex_info);
  texels = cl.buffer_from("texels", scene.texels);
  // A scene without media allocates no medium storage: the kernels get NULL.
  if (!scene.media.empty()) media = cl.buffer_from("media", scene.media);
}

int DeviceScene::set_args(cl::Kernel& k, cl::Buffer& params) const {
  k.setArg(0, params);
  k.setArg(1, nodes);
  k.setArg(2, tris);
  k.setArg(3, shade_buf);
  k.setArg(4, mats);
  k.setArg(5, lights);
  k.setArg(6, emit);
  k.setArg(7, tex);
  k.setArg(8, texels);
  if (media()) k.setArg(9, media);
  else k.setArg(9, sizeof(cl_mem), nullptr);  // OpenCL 1.2: a NULL __global pointer
  return 10;
}

size_t work_group_size(const cl::Kernel& k, const ClContext& cl) {
  return std::min<size_t>(kMaxWorkGroup, k.getWorkGroupInfo<CL_KERNEL_WORK_GROUP_SIZE>(cl.info().device));
}

}  // namespace quasar
