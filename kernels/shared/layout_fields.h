/* layout_fields.h: the list of struct fields whose offsets host and device
 * must agree on. kernels/probe.cl writes the device's sizeof/offset for each
 * entry, tests/device/test_layout.cpp compares with the host's. One list,
 * used by both sides (X-macro): add a field here when a struct grows.
 * QL_SIZE(T) is an entry for sizeof(T); QL_FIELD(T, f) for the offset of f. */
#define QUASAR_LAYOUT_FIELDS \
  QL_SIZE(BvhNode) QL_FIELD(BvhNode, child) QL_FIELD(BvhNode, count) \
  QL_SIZE(TriVerts) QL_FIELD(TriVerts, prim) QL_FIELD(TriVerts, p1) QL_FIELD(TriVerts, p2) \
  QL_SIZE(TriShade) QL_FIELD(TriShade, material) QL_FIELD(TriShade, light) QL_FIELD(TriShade, flags) \
  QL_FIELD(TriShade, uv) QL_FIELD(TriShade, area) QL_FIELD(TriShade, medium) \
  QL_SIZE(Material) QL_FIELD(Material, spec_kind) QL_FIELD(Material, ks) QL_FIELD(Material, phong_n) \
  QL_FIELD(Material, km) QL_FIELD(Material, ior) QL_FIELD(Material, kd2) QL_FIELD(Material, tex_scale) \
  QL_FIELD(Material, tex_kind) QL_FIELD(Material, tex_index) QL_FIELD(Material, two_sided) QL_FIELD(Material, qs_mask) \
  QL_SIZE(TextureInfo) QL_FIELD(TextureInfo, width) QL_FIELD(TextureInfo, height) \
  QL_SIZE(Medium) QL_FIELD(Medium, g) QL_FIELD(Medium, sigma_a) QL_FIELD(Medium, phase) QL_FIELD(Medium, sigma_t) \
  QL_SIZE(Light) QL_FIELD(Light, tri_count) QL_FIELD(Light, flags) QL_FIELD(Light, value) QL_FIELD(Light, power) \
  QL_FIELD(Light, pos) QL_FIELD(Light, area) QL_FIELD(Light, select_cdf) QL_FIELD(Light, select_pdf) \
  QL_FIELD(Light, cos_cutoff) QL_FIELD(Light, cutoff) QL_FIELD(Light, dir) QL_FIELD(Light, inv_transition) \
  QL_SIZE(EmitTri) QL_FIELD(EmitTri, light) QL_FIELD(EmitTri, e1) QL_FIELD(EmitTri, cdf) QL_FIELD(EmitTri, e2) QL_FIELD(EmitTri, area) \
  QL_SIZE(RenderParams) QL_FIELD(RenderParams, width) QL_FIELD(RenderParams, cam_dir) QL_FIELD(RenderParams, height) \
  QL_FIELD(RenderParams, cam_right) QL_FIELD(RenderParams, seed) QL_FIELD(RenderParams, cam_up) QL_FIELD(RenderParams, pass) \
  QL_FIELD(RenderParams, method) QL_FIELD(RenderParams, bdd) QL_FIELD(RenderParams, variant) QL_FIELD(RenderParams, max_depth) \
  QL_FIELD(RenderParams, light_count) QL_FIELD(RenderParams, photon_count) QL_FIELD(RenderParams, radius) \
  QL_FIELD(RenderParams, photon_scale) QL_FIELD(RenderParams, scene_radius) QL_FIELD(RenderParams, ray_eps) \
  QL_FIELD(RenderParams, scene_center) QL_FIELD(RenderParams, flags) QL_FIELD(RenderParams, spp) \
  QL_FIELD(RenderParams, max_photons) QL_FIELD(RenderParams, cut_probe) QL_FIELD(RenderParams, tile_offset) \
  QL_FIELD(RenderParams, tile_count) QL_FIELD(RenderParams, camera_medium) \
  QL_SIZE(Photon) QL_FIELD(Photon, tag) QL_FIELD(Photon, power) QL_FIELD(Photon, flags) QL_FIELD(Photon, wi) QL_FIELD(Photon, nrm)
