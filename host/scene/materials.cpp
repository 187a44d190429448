// materials.cpp: the "materials" block (materials.h, docs/scene-format.md).
#include "scene/materials.h"

#include "scene/plastic_tables.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace quasar {
namespace {

// Sums of albedos may exceed 1 by this much (decimal rounding in files).
constexpr float kAlbedoSlack = 1e-6f;

void set3(float* dst, vec3 v) {
  dst[0] = v.x;
  dst[1] = v.y;
  dst[2] = v.z;
}

int add_texture(const JNode& node, Scene& scene, const SceneLimits& limits) {
  const size_t used = scene.texels.size() / 3;
  const size_t room = limits.max_texels > used ? limits.max_texels - used : 0;
  ImageTexture t;
  if (node.json().is_object()) {
    // {"embedded": k}: image k embedded in an imported glTF, decoded by the importer.
    node.allow_keys({"embedded"});
    const std::vector<ImageTexture>* images = node.ctx().embedded_images;
    if (!images || images->empty())
      node.fail("{\"embedded\": k} names an image embedded in an imported glTF file; this scene has none");
    const ImageTexture& src = (*images)[size_t(node.at("embedded").integer(0, int(images->size()) - 1))];
    for (size_t i = 0; i < scene.textures.size(); ++i)
      if (scene.textures[i].path == src.path) return int(i);
    if (size_t(src.width) * size_t(src.height) > room)
      node.fail("the embedded image " + src.path + " is " + std::to_string(src.width) + "x" +
                std::to_string(src.height) + ", more texels than the scene's limit");
    t = src;
  } else {
    const std::string path = resolve_scene_file(node);
    for (size_t i = 0; i < scene.textures.size(); ++i)
      if (scene.textures[i].path == path) return int(i);
    try {
      t = load_image_texture(path, room);
    } catch (const std::runtime_error& e) {
      node.fail(e.what());
    }
  }
  TextureInfo info{};
  info.offset = int(scene.texels.size());
  info.width = t.width;
  info.height = t.height;
  scene.texels.insert(scene.texels.end(), t.rgb.begin(), t.rgb.end());
  scene.tex_info.push_back(info);
  scene.textures.push_back(std::move(t));
  return int(scene.textures.size() - 1);
}

// The "diffuse" part; returns the largest albedo it can take per channel.
vec3 parse_diffuse(const JNode& d, Material& m, Scene& scene, const SceneLimits& limits) {
  if (d.is_array()) {
    set3(m.kd, d.color());
    set3(m.kd2, d.color());
    return d.color();
  }
  if (!d.json().is_object())
    d.fail("expected [r, g, b], {\"checker\": ...} or {\"texture\": ...}, got " + d.type_name());
  d.allow_keys({"checker", "texture"});
  if (d.has("checker") == d.has("texture")) d.fail("expected exactly one of \"checker\" or \"texture\"");
  if (d.has("checker")) {
    JNode c = d.at("checker");
    c.allow_keys({"a", "b", "size"});
    vec3 a = c.at("a").color(), b = c.at("b").color();
    m.tex_kind = TEX_CHECKER;
    set3(m.kd, a);
    set3(m.kd2, b);
    m.tex_scale = float(c.at("size").number(1e-6, 1e15));
    return v3(qmax(a.x, b.x), qmax(a.y, b.y), qmax(a.z, b.z));
  }
  int ti = add_texture(d.at("texture"), scene, limits);
  const ImageTexture& t = scene.textures[size_t(ti)];
  double sum[3] = {0, 0, 0};
  vec3 mx = v3s(0.0f);
  for (size_t i = 0; i < t.rgb.size(); i += 3) {
    for (int c = 0; c < 3; ++c) sum[c] += t.rgb[i + c];
    mx = v3(qmax(mx.x, t.rgb[i]), qmax(mx.y, t.rgb[i + 1]), qmax(mx.z, t.rgb[i + 2]));
  }
  const double n = double(t.rgb.size() / 3);
  m.tex_kind = TEX_IMAGE;
  m.tex_index = ti;
  // kd holds the mean albedo (for estimates); the kernels read the texel itself.
  set3(m.kd, v3(float(sum[0] / n), float(sum[1] / n), float(sum[2] / n)));
  set3(m.kd2, v3a(m.kd));
  return mx;
}

namespace {

// A material that scatters nothing: no diffuse part, no lobe, no specular
// part, untextured, two-sided; callers fill in what they need.
Material blank_material() {
  Material m;
  std::memset(&m, 0, sizeof m);
  m.spec_kind = SPEC_NONE;
  m.phong_n = 1.0f;
  m.ior = 1.0f;
  m.tex_scale = 1.0f;
  m.tex_kind = TEX_CONST;
  m.tex_index = -1;
  m.two_sided = 1;
  m.mf_kind = MF_NONE;
  m.mf_table = -1;
  return m;
}

}  // namespace

// GGX roughness: "alpha": a, or "alpha_u" and "alpha_v" (each in [0, 1]; both
// 0, or both positive). Absent: 0 (smooth).
void parse_alpha(const JNode& c, Material& m) {
  if (c.has("alpha") && (c.has("alpha_u") || c.has("alpha_v")))
    c.at("alpha").fail("give either \"alpha\" or \"alpha_u\" and \"alpha_v\", not both");
  if (c.has("alpha_u") != c.has("alpha_v"))
    c.at(c.has("alpha_u") ? "alpha_u" : "alpha_v").fail("\"alpha_u\" and \"alpha_v\" go together");
  if (c.has("alpha")) {
    m.alpha_u = m.alpha_v = float(c.at("alpha").number(0.0, 1.0));
  } else if (c.has("alpha_u")) {
    m.alpha_u = float(c.at("alpha_u").number(0.0, 1.0));
    m.alpha_v = float(c.at("alpha_v").number(0.0, 1.0));
    if ((m.alpha_u == 0.0f) != (m.alpha_v == 0.0f))
      c.at("alpha_u").fail("a surface is smooth (both alphas 0) or rough (both > 0)");
  }
}

// The class of a GGX lobe part from the material's "split" (key `part`):
// "auto" (the global criterion on ggx_half_angle_deg), "Fd" or "Fs".
bool ggx_lobe_is_fs(const JNode& j, const char* part, const Material& m, double max_lobe_angle_deg) {
  std::string cls = "auto";
  if (j.has("split")) {
    JNode s = j.at("split");
    s.allow_keys({part});
    if (s.has(part)) {
      JNode sp = s.at(part);
      cls = sp.string();
      if (cls != "auto" && cls != "Fd" && cls != "Fs") sp.fail("expected \"auto\", \"Fd\" or \"Fs\", got \"" + cls + "\"");
      if (m.alpha_u == 0.0f) sp.fail("a smooth (alpha 0) surface is purely specular and takes no split");
    }
  }
  return cls == "Fs" || (cls == "auto" && ggx_half_angle_deg(std::max(m.alpha_u, m.alpha_v)) < max_lobe_angle_deg);
}

// "conductor": {"f0": c} or {"eta": [..], "k": [..]}, "specular", roughness.
Material parse_conductor(const JNode& j, double max_lobe_angle_deg, Material m) {
  JNode c = j.at("conductor");
  if (j.has("diffuse") || j.has("lobe") || j.has("mirror") || j.has("dielectric") || j.has("plastic"))
    c.fail("a conductor is a material on its own: no \"diffuse\", \"lobe\", \"mirror\" or \"dielectric\" beside it");
  c.allow_keys({"f0", "eta", "k", "specular", "alpha", "alpha_u", "alpha_v"});
  if (c.has("f0") == (c.has("eta") || c.has("k")))
    c.fail("expected either \"f0\" or \"eta\" and \"k\"");
  if (c.has("f0")) {
    m.mf_kind = MF_CONDUCTOR_F0;
    set3(m.mf_eta, c.at("f0").color());
  } else {
    if (c.has("eta") != c.has("k")) c.fail("\"eta\" and \"k\" go together");
    m.mf_kind = MF_CONDUCTOR;
    set3(m.mf_eta, c.at("eta").vec(0.0, 100.0));
    set3(m.mf_k, c.at("k").vec(0.0, 100.0));
  }
  vec3 spec = c.has("specular") ? c.at("specular").color() : v3s(1.0f);
  parse_alpha(c, m);
  const bool fs = ggx_lobe_is_fs(j, "conductor", m, max_lobe_angle_deg);  // also checks "split"
  if (m.alpha_u == 0.0f) {
    m.spec_kind = SPEC_MIRROR;  // a smooth conductor: the mirror with the conductor's Fresnel
    set3(m.km, spec);
  } else {
    set3(m.ks, spec);  // the lobe part is the GGX conductor
    if (fs) m.qs_mask |= QS_LOBE;
  }
  return m;
}

// "plastic": {"diffuse": ..., "ior": n, "alpha": a, "nonlinear": b}: Mitsuba's
// plastic (alpha 0) or roughplastic, with the coat's tables (plastic_tables.h).
Material parse_plastic(const JNode& j, double max_lobe_angle_deg, Material m, Scene& scene,
                       const SceneLimits& limits) {
  JNode p = j.at("plastic");
  if (j.has("diffuse") || j.has("lobe") || j.has("mirror") || j.has("dielectric"))
    p.fail("a plastic is a material on its own: its base is the plastic's \"diffuse\"; no \"diffuse\", \"lobe\", "
           "\"mirror\" or \"dielectric\" beside it");
  p.allow_keys({"diffuse", "ior", "alpha", "nonlinear"});
  if (p.has("diffuse")) {
    parse_diffuse(p.at("diffuse"), m, scene, limits);
  } else {
    set3(m.kd, v3s(0.5f));  // Mitsuba's default diffuse_reflectance
    set3(m.kd2, v3s(0.5f));
  }
  double eta = 1.49;  // Mitsuba's polypropylene; the importer passes int_ior / ext_ior
  if (p.has("ior")) {
    JNode ior = p.at("ior");
    eta = ior.number(1.0, 10.0);
    if (!(eta > 1.0)) ior.fail("ior must exceed 1");
  }
  m.mf_kind = MF_PLASTIC;
  m.ior = float(eta);
  m.mf_nonlinear = p.boolean_or("nonlinear", false) ? 1 : 0;
  m.alpha_u = m.alpha_v = float(p.number_or("alpha", 0.0, 0.0, 1.0));
  // Mitsuba's specular_sampling_weight w = s_mean / (d_mean + s_mean), s_mean = 1:
  // the diffuse part's selection factor is (1 - w) / w = d_mean.
  vec3 dm = m.tex_kind == TEX_CHECKER ? vscale(vadd(v3a(m.kd), v3a(m.kd2)), 0.5f) : v3a(m.kd);
  m.mf_dsel = (dm.x + dm.y + dm.z) / 3.0f;
  const bool fs = ggx_lobe_is_fs(j, "coat", m, max_lobe_angle_deg);  // also checks "split"
  if (m.alpha_u == 0.0f) {
    m.spec_kind = SPEC_MIRROR;  // the smooth coat: the mirror with the dielectric's Fresnel
    set3(m.km, v3s(1.0f));
    m.mf_table = -1;
    m.mf_fdr = float(fresnel_diffuse_reflectance_fit(1.0 / eta));
  } else {
    set3(m.ks, v3s(1.0f));  // the rough coat is the lobe part
    float t[PLASTIC_TABLE_RES];
    rough_plastic_tables(m.alpha_u, eta, t, &m.mf_fdr);
    m.mf_table = int(scene.texels.size());
    scene.texels.insert(scene.texels.end(), t, t + PLASTIC_TABLE_RES);
    if (fs) m.qs_mask |= QS_LOBE;
  }
  return m;
}

Material parse_material(const JNode& j, double max_lobe_angle_deg, Scene& scene, const SceneLimits& limits) {
  j.allow_keys({"diffuse", "lobe", "mirror", "dielectric", "conductor", "plastic", "index_matched", "two_sided", "split"});
  Material m = blank_material();
  m.two_sided = j.boolean_or("two_sided", true) ? 1 : 0;

  const bool has_d = j.has("diffuse"), has_l = j.has("lobe"), has_m = j.has("mirror");
  if (j.boolean_or("index_matched", false)) {
    // The boundary of a medium that light crosses unchanged (a null interface).
    if (has_d || has_l || has_m || j.has("dielectric") || j.has("conductor") || j.has("plastic") || j.has("split"))
      j.at("index_matched").fail("an index-matched boundary is a material on its own: no \"diffuse\", \"lobe\", "
                                 "\"mirror\", \"dielectric\" or \"split\" beside it");
    m.spec_kind = SPEC_NULL;
    return m;
  }
  if (j.has("conductor")) return parse_conductor(j, max_lobe_angle_deg, m);
  if (j.has("plastic")) return parse_plastic(j, max_lobe_angle_deg, m, scene, limits);
  if (j.has("dielectric")) {
    JNode d = j.at("dielectric");
    if (has_d || has_l || has_m)
      d.fail("a dielectric is a material on its own: no \"diffuse\", \"lobe\" or \"mirror\" beside it");
    d.allow_keys({"ior", "alpha", "alpha_u", "alpha_v", "thin"});
    JNode ior = d.at("ior");
    double eta = ior.number(1.0, 10.0);
    if (!(eta > 1.0) || !(float(eta) > 1.0f)) ior.fail("ior must exceed 1");
    m.spec_kind = SPEC_DIELECTRIC;
    m.ior = float(eta);
    if (d.boolean_or("thin", false)) {
      // A thin sheet (Mitsuba's thindielectric, bsdf.h): smooth, the same from
      // both sides, purely specular.
      for (const char* k : {"alpha", "alpha_u", "alpha_v"})
        if (d.has(k)) d.at(k).fail("a thin dielectric is smooth: no roughness");
      if (j.has("split")) j.at("split").fail("a thin dielectric is purely specular and takes no split");
      if (j.has("two_sided") && !m.two_sided) j.at("two_sided").fail("a thin dielectric scatters on both sides");
      set3(m.km, v3s(1.0f));
      m.spec_kind = SPEC_THIN_DIELECTRIC;
      m.two_sided = 1;
      return m;
    }
    parse_alpha(d, m);
    // A rough dielectric (alpha > 0) is one GGX lobe that reflects and
    // transmits, classified Fd or Fs by the conductor's width criterion;
    // "split": {"dielectric": ...} as for a conductor. A smooth one is purely
    // specular and takes no split.
    const bool fs = ggx_lobe_is_fs(j, "dielectric", m, max_lobe_angle_deg);  // also checks "split"
    if (m.alpha_u == 0.0f) {
      set3(m.km, v3s(1.0f));
    } else {
      m.mf_kind = MF_DIELECTRIC;
      if (fs) m.qs_mask |= QS_LOBE;
    }
    return m;
  }

  vec3 dmax = v3s(0.0f), ks = v3s(0.0f), km = v3s(0.0f);
  if (has_d) dmax = parse_diffuse(j.at("diffuse"), m, scene, limits);
  if (has_l) {
    JNode l = j.at("lobe");
    l.allow_keys({"albedo", "exponent"});
    ks = l.at("albedo").color();
    set3(m.ks, ks);
    m.phong_n = float(l.at("exponent").number(1.0, 1e6));
  }
  if (has_m) {
    km = j.at("mirror").color();
    m.spec_kind = SPEC_MIRROR;
    set3(m.km, km);
  }
  vec3 sum = vadd(vadd(dmax, ks), km);
  for (int c = 0; c < 3; ++c)
    if (vget(sum, c) > 1.0f + kAlbedoSlack)
      j.fail(std::string("the parts reflect more than they receive: albedo sum ") + fmt_num(vget(sum, c)) +
             " > 1 in channel " + "RGB"[c]);

  // Quasi-specular split: the diffuse part is Fd unless declared Fs; the lobe
  // follows the global angle criterion unless declared (method.md eq. 6).
  std::string split_d = "Fd", split_l = "auto";
  if (j.has("split")) {
    JNode s = j.at("split");
    s.allow_keys({"diffuse", "lobe"});
    if (s.has("diffuse")) {
      JNode sd = s.at("diffuse");
      split_d = sd.string();
      if (split_d != "Fd" && split_d != "Fs") sd.fail("expected \"Fd\" or \"Fs\", got \"" + split_d + "\"");
      if (!has_d) sd.fail("the material has no diffuse part to split");
    }
    if (s.has("lobe")) {
      JNode sl = s.at("lobe");
      split_l = sl.string();
      if (split_l != "auto" && split_l != "Fd" && split_l != "Fs")
        sl.fail("expected \"auto\", \"Fd\" or \"Fs\", got \"" + split_l + "\"");
      if (!has_l) sl.fail("the material has no lobe part to split");
    }
  }
  if (has_d && split_d == "Fs") m.qs_mask |= QS_DIFFUSE;
  if (has_l && (split_l == "Fs" || (split_l == "auto" && lobe_half_angle_deg(m.phong_n) < max_lobe_angle_deg)))
    m.qs_mask |= QS_LOBE;
  return m;
}

}  // namespace

double ggx_half_angle_deg(double alpha) {
  // At normal incidence f cos = F D(h) G / 4 with h at half the angle of wi:
  // with F and G taken as constant near the peak, f cos halves where
  // D(h) = D(0) / 2, i.e. cos^2 (alpha^2 + tan^2) = sqrt(2) alpha^2, so
  // sin^2(theta_h) = (sqrt(2) - 1) alpha^2 / (1 - alpha^2); the lobe's
  // half-width is theta = 2 theta_h (about 1.287 alpha rad for small alpha),
  // 90 degrees where that passes the horizon (alpha >= 0.74).
  const double a2 = alpha * alpha;
  if (a2 >= 1.0) return 90.0;
  const double s2 = (std::sqrt(2.0) - 1.0) * a2 / (1.0 - a2);
  if (s2 >= 0.5) return 90.0;
  return 2.0 * std::asin(std::sqrt(s2)) * 180.0 / M_PI;
}

double lobe_half_angle_deg(double exponent) {
  return std::acos(std::pow(2.0, -1.0 / exponent)) * 180.0 / M_PI;
}

void parse_materials(const JNode& materials, double max_lobe_angle_deg, Scene& scene, const SceneLimits& limits) {
  materials.require_object();
  for (auto it = materials.json().begin(); it != materials.json().end(); ++it) {
    JNode j(it.value(), materials.path() + "/" + json_pointer_token(it.key()), materials.ctx());
    if (it.key().empty()) j.fail("empty material name");
    scene.materials.push_back(parse_material(j, max_lobe_angle_deg, scene, limits));
    scene.material_names.push_back(it.key());
  }
}

int transparent_sensor_material(Scene& scene) {
  static const char* kName = "(transparent sensor)";
  for (size_t i = 0; i < scene.material_names.size(); ++i)
    if (scene.material_names[i] == kName && scene.materials[i].spec_kind == SPEC_NULL) return int(i);
  Material m = blank_material();
  m.spec_kind = SPEC_NULL;
  scene.materials.push_back(m);
  scene.material_names.push_back(kName);
  return int(scene.materials.size() - 1);
}

int find_material(const Scene& scene, const JNode& name_node) {
  std::string name = name_node.string();
  for (size_t i = 0; i < scene.material_names.size(); ++i)
    if (scene.material_names[i] == name) return int(i);
  std::string known;
  for (size_t i = 0; i < scene.material_names.size() && i < 12; ++i)
    known += (i ? ", " : "") + scene.material_names[i];
  if (scene.material_names.size() > 12) known += ", ...";
  name_node.fail("unknown material \"" + name + "\"" + (known.empty() ? " (no materials defined)" : " (defined: " + known + ")"));
}

}  // namespace quasar
