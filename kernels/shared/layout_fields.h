/* layout_fields.h: the list of struct fields whose offsets host and device
 * must agree on: every struct of types.h, its size and every field but the
 * padding (pad*), in declaration order. kernels/probe.cl writes the device's
 * sizeof/offset for each entry, tests/device/test_layout.cpp compares with the
 * host's, and tests/cpu/test_layout_fields.cpp checks against types.h that
 * no struct or field is missing. One list, used by both sides (X-macro): add
 * a field here when a struct grows. QL_SIZE(T) is an entry for sizeof(T);
 * QL_FIELD(T, f) for the offset of f. */
#define QUASAR_LAYOUT_FIELDS \
  QL_SIZE(BvhNode) QL_FIELD(BvhNode, box) QL_FIELD(BvhNode, child) QL_FIELD(BvhNode, count) \
  QL_SIZE(BvhNode8) QL_FIELD(BvhNode8, org) QL_FIELD(BvhNode8, exps) QL_FIELD(BvhNode8, child_base) \
  QL_FIELD(BvhNode8, tri_base) QL_FIELD(BvhNode8, lane) QL_FIELD(BvhNode8, q) \
  QL_SIZE(TriVerts) QL_FIELD(TriVerts, p0) QL_FIELD(TriVerts, prim) QL_FIELD(TriVerts, p1) QL_FIELD(TriVerts, kind) \
  QL_FIELD(TriVerts, p2) \
  QL_SIZE(TriShade) QL_FIELD(TriShade, n0) QL_FIELD(TriShade, material) QL_FIELD(TriShade, n1) \
  QL_FIELD(TriShade, light) QL_FIELD(TriShade, n2) QL_FIELD(TriShade, flags) QL_FIELD(TriShade, uv) \
  QL_FIELD(TriShade, area) QL_FIELD(TriShade, medium) \
  QL_SIZE(Material) QL_FIELD(Material, kd) QL_FIELD(Material, spec_kind) QL_FIELD(Material, ks) \
  QL_FIELD(Material, phong_n) QL_FIELD(Material, km) QL_FIELD(Material, ior) QL_FIELD(Material, kd2) \
  QL_FIELD(Material, tex_scale) QL_FIELD(Material, tex_kind) QL_FIELD(Material, tex_index) \
  QL_FIELD(Material, two_sided) QL_FIELD(Material, qs_mask) \
  QL_FIELD(Material, mf_eta) QL_FIELD(Material, mf_kind) QL_FIELD(Material, mf_k) QL_FIELD(Material, alpha_u) \
  QL_FIELD(Material, alpha_v) QL_FIELD(Material, mf_fdr) QL_FIELD(Material, mf_table) QL_FIELD(Material, mf_nonlinear) \
  QL_FIELD(Material, mf_dsel) \
  QL_SIZE(TextureInfo) QL_FIELD(TextureInfo, offset) QL_FIELD(TextureInfo, width) QL_FIELD(TextureInfo, height) \
  QL_SIZE(Medium) QL_FIELD(Medium, sigma_s) QL_FIELD(Medium, g) QL_FIELD(Medium, sigma_a) \
  QL_FIELD(Medium, phase) QL_FIELD(Medium, sigma_t) \
  QL_SIZE(Light) QL_FIELD(Light, kind) QL_FIELD(Light, first_tri) QL_FIELD(Light, tri_count) \
  QL_FIELD(Light, flags) QL_FIELD(Light, value) QL_FIELD(Light, power) QL_FIELD(Light, pos) \
  QL_FIELD(Light, area) QL_FIELD(Light, select_pdf) \
  QL_FIELD(Light, cos_cutoff) QL_FIELD(Light, cutoff) QL_FIELD(Light, dir) QL_FIELD(Light, inv_transition) \
  QL_FIELD(Light, radius) QL_FIELD(Light, prim) QL_FIELD(Light, alias_q) QL_FIELD(Light, alias) \
  QL_SIZE(EmitTri) QL_FIELD(EmitTri, p0) QL_FIELD(EmitTri, light) QL_FIELD(EmitTri, e1) QL_FIELD(EmitTri, cdf) \
  QL_FIELD(EmitTri, e2) QL_FIELD(EmitTri, area) \
  QL_SIZE(RenderParams) QL_FIELD(RenderParams, cam_pos) QL_FIELD(RenderParams, width) \
  QL_FIELD(RenderParams, cam_dir) QL_FIELD(RenderParams, height) QL_FIELD(RenderParams, cam_right) \
  QL_FIELD(RenderParams, seed) QL_FIELD(RenderParams, cam_up) QL_FIELD(RenderParams, pass) \
  QL_FIELD(RenderParams, method) QL_FIELD(RenderParams, bdd) QL_FIELD(RenderParams, variant) \
  QL_FIELD(RenderParams, max_depth) QL_FIELD(RenderParams, light_count) QL_FIELD(RenderParams, emit_tri_count) \
  QL_FIELD(RenderParams, photon_count) QL_FIELD(RenderParams, knn) QL_FIELD(RenderParams, radius) \
  QL_FIELD(RenderParams, photon_scale) QL_FIELD(RenderParams, scene_radius) QL_FIELD(RenderParams, ray_eps) \
  QL_FIELD(RenderParams, scene_center) QL_FIELD(RenderParams, flags) QL_FIELD(RenderParams, spp) \
  QL_FIELD(RenderParams, max_photons) QL_FIELD(RenderParams, cut_probe) QL_FIELD(RenderParams, gather_kernel) \
  QL_FIELD(RenderParams, tile_offset) QL_FIELD(RenderParams, tile_count) QL_FIELD(RenderParams, camera_medium) \
  QL_FIELD(RenderParams, tag_start) \
  QL_SIZE(Photon) QL_FIELD(Photon, pos) QL_FIELD(Photon, tag) QL_FIELD(Photon, power) QL_FIELD(Photon, flags) \
  QL_FIELD(Photon, wi) QL_FIELD(Photon, nrm)
