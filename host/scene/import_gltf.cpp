// import_gltf.cpp: glTF 2.0 to a Quasar scene document (import_gltf.h).
//
// The order: read the file with tinygltf (Debian's libtinygltf-dev header), refuse
// required extensions we cannot honour, walk the node tree of the scene from
// its roots composing the transforms, turn each mesh primitive into an inline
// "mesh" object (world transform baked into the vertices), each
// KHR_lights_punctual light into a light, pick the camera; materials are
// converted once each, as they are used. What is approximated or ignored is
// collected by kind and reported as one warning per kind, with the places.
#include "scene/import_gltf.h"

// tinygltf's implementation lives in this file (its only user), without
// stb_image: textures by URI are read by the scene loader, embedded ones
// (a bufferView or a data: URI) decoded here with OpenImageIO
// (texture_io.cpp) and handed to the loader with the scene.
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <map>
#include <set>

#include "io/files.h"
#include "scene/json_node.h"
#include "scene/materials.h"
#include "scene/scene.h"

namespace quasar {
namespace {

using json = nlohmann::json;

// glTF photometric units to Quasar's radiometric ones: Blender's exporter
// writes candela = (W/sr) * 683 and lux = (W/m^2) * 683 (its default
// "Standard" lighting mode), so dividing by 683 gives back Blender's watts.
constexpr double kLumensPerWatt = 683.0;

struct Mat4 {
  double m[16];  // column-major, as glTF: m[col * 4 + row]
  static Mat4 identity() {
    Mat4 r{};
    r.m[0] = r.m[5] = r.m[10] = r.m[15] = 1.0;
    return r;
  }
  double at(int row, int col) const { return m[col * 4 + row]; }
  Mat4 operator*(const Mat4& b) const {
    Mat4 r{};
    for (int c = 0; c < 4; ++c)
      for (int rr = 0; rr < 4; ++rr) {
        double s = 0;
        for (int k = 0; k < 4; ++k) s += at(rr, k) * b.at(k, c);
        r.m[c * 4 + rr] = s;
      }
    return r;
  }
};

struct D3 {
  double x, y, z;
};

D3 transform_point(const Mat4& a, D3 p) {
  return {a.at(0, 0) * p.x + a.at(0, 1) * p.y + a.at(0, 2) * p.z + a.at(0, 3),
          a.at(1, 0) * p.x + a.at(1, 1) * p.y + a.at(1, 2) * p.z + a.at(1, 3),
          a.at(2, 0) * p.x + a.at(2, 1) * p.y + a.at(2, 2) * p.z + a.at(2, 3)};
}
D3 transform_dir(const Mat4& a, D3 d) {
  return {a.at(0, 0) * d.x + a.at(0, 1) * d.y + a.at(0, 2) * d.z,
          a.at(1, 0) * d.x + a.at(1, 1) * d.y + a.at(1, 2) * d.z,
          a.at(2, 0) * d.x + a.at(2, 1) * d.y + a.at(2, 2) * d.z};
}
double length(D3 d) { return std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z); }
D3 normalized(D3 d) {
  double l = length(d);
  return l > 0 ? D3{d.x / l, d.y / l, d.z / l} : d;
}
json arr(D3 d) { return json::array({d.x, d.y, d.z}); }

double det3(const Mat4& a) {
  return a.at(0, 0) * (a.at(1, 1) * a.at(2, 2) - a.at(1, 2) * a.at(2, 1)) -
         a.at(0, 1) * (a.at(1, 0) * a.at(2, 2) - a.at(1, 2) * a.at(2, 0)) +
         a.at(0, 2) * (a.at(1, 0) * a.at(2, 1) - a.at(1, 1) * a.at(2, 0));
}

// The normal matrix (inverse transpose of the upper 3x3) up to a positive
// factor: the cofactor matrix times the sign of the determinant.
Mat4 normal_matrix(const Mat4& a) {
  Mat4 r = Mat4::identity();
  auto A = [&](int i, int j) { return a.at(i % 3, j % 3); };
  const double s = det3(a) < 0 ? -1.0 : 1.0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      r.m[j * 4 + i] = s * (A(i + 1, j + 1) * A(i + 2, j + 2) - A(i + 1, j + 2) * A(i + 2, j + 1));
  return r;
}

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower((unsigned char)c));
  return s;
}

// Percent-decoding of a relative URI (glTF image and buffer URIs).
std::string uri_decode(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit((unsigned char)s[i + 1]) &&
        std::isxdigit((unsigned char)s[i + 2])) {
      out += char(std::stoi(s.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += s[i];
    }
  }
  return out;
}

// Reads the external files of a glTF (its buffers) as tinygltf's default
// does, refusing what is not a regular file (a FIFO would block) and, under
// confine_paths, what lies outside the glTF file's folder.
struct FileGuard {
  std::string dir;
  bool confine = false;
};

bool guarded_read(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  const FileGuard& g = *static_cast<const FileGuard*>(user);
  const std::string problem = input_file_problem(path);
  if (!problem.empty()) {
    if (err) *err += path + " " + problem + "\n";
    return false;
  }
  if (g.confine && !path_is_inside(path, g.dir.empty() ? "." : g.dir)) {
    if (err) *err += path + " lies outside the scene's folder, refused under --confine-paths\n";
    return false;
  }
  return tinygltf::ReadWholeFile(out, err, path, nullptr);
}

bool guarded_exists(const std::string& path, void*) { return tinygltf::FileExists(path, nullptr); }
std::string guarded_expand(const std::string& path, void*) { return tinygltf::ExpandFilePath(path, nullptr); }
bool refuse_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "the importer writes no files\n";
  return false;
}

// Leaves images undecoded (Quasar decodes the ones it uses), keeping the
// bytes of a data: URI (tinygltf has decoded its base64); a bufferView's are
// read from the buffer by Importer::embedded_image, with bounds checks.
bool keep_image_encoded(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                        const unsigned char* bytes, int size, void*) {
  if (image->bufferView < 0 && bytes && size > 0) {
    image->image.assign(bytes, bytes + size);
    image->as_is = true;
  }
  return true;
}

class Importer {
 public:
  Importer(const tinygltf::Model& model, const std::string& file, const GltfImportOptions& opt)
      : g_(model), file_(file), opt_(opt) {}

  GltfImport run();

 private:
  [[noreturn]] void fail(const std::string& where, const std::string& msg) const { throw SceneError(file_, where, msg); }
  // Something approximated or left out: `kind` says what, `where` the glTF place.
  void note(const std::string& kind, const std::string& where) {
    auto& places = notes_[kind];
    if (std::find(places.begin(), places.end(), where) == places.end()) places.push_back(where);
  }

  void check_required_extensions();
  void walk_nodes(int scene_index);
  void add_mesh(int node, int mesh, const Mat4& world);
  void add_light(int node, int light, const Mat4& world);
  std::string material_name(int material);  // converts on first use
  json convert_material(int index, const std::string& where, json* emission, json* medium);
  int embedded_image(int image);  // decodes on first use; the index in GltfImport::images
  void choose_camera();
  void default_camera();

  // Reads accessor `index` as `comps` doubles per element (normalized
  // integers scaled to [0, 1] or [-1, 1]); `where` names the referring place.
  std::vector<double> read_accessor(int index, int comps, const std::string& where, bool integer_only = false);

  const tinygltf::Model& g_;
  std::string file_;
  GltfImportOptions opt_;
  GltfImport out_;
  json objects_ = json::array(), lights_ = json::array(), materials_ = json::object();
  std::map<int, std::string> mat_names_;
  std::map<int, json> mat_emission_, mat_medium_;
  std::map<int, int> embedded_;  // glTF image -> GltfImport::images
  struct CameraUse {
    int node, camera;
    Mat4 world;
  };
  std::vector<CameraUse> cameras_;
  std::map<std::string, std::vector<std::string>> notes_;
  D3 lo_{1e300, 1e300, 1e300}, hi_{-1e300, -1e300, -1e300};
  size_t triangles_ = 0;
};

void Importer::check_required_extensions() {
  static const std::set<std::string> known = {
      "KHR_lights_punctual",      "KHR_materials_emissive_strength", "KHR_materials_transmission",
      "KHR_materials_ior",        "KHR_materials_volume",            "KHR_materials_specular",
      "KHR_mesh_quantization"};
  for (size_t i = 0; i < g_.extensionsRequired.size(); ++i)
    if (!known.count(g_.extensionsRequired[i]))
      fail("/extensionsRequired/" + std::to_string(i),
           "required extension " + g_.extensionsRequired[i] + " is not supported by the importer");
  for (size_t i = 0; i < g_.extensionsUsed.size(); ++i)
    if (!known.count(g_.extensionsUsed[i])) note("extension " + g_.extensionsUsed[i] + " ignored", "/extensionsUsed/" + std::to_string(i));
}

std::vector<double> Importer::read_accessor(int index, int comps, const std::string& where, bool integer_only) {
  const std::string ap = "/accessors/" + std::to_string(index);
  if (index < 0 || size_t(index) >= g_.accessors.size()) fail(where, "accessor " + std::to_string(index) + " does not exist");
  const tinygltf::Accessor& a = g_.accessors[size_t(index)];
  if (a.sparse.isSparse) fail(ap, "sparse accessors are not supported");
  if (tinygltf::GetNumComponentsInType(uint32_t(a.type)) != comps)
    fail(ap, "expected " + std::to_string(comps) + " components per element (referred to by " + where + ")");
  const int csize = tinygltf::GetComponentSizeInBytes(uint32_t(a.componentType));
  if (csize <= 0) fail(ap, "unknown componentType " + std::to_string(a.componentType));
  if (integer_only && a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT) fail(ap, "indices must be integers");
  if (a.bufferView < 0 || size_t(a.bufferView) >= g_.bufferViews.size())
    fail(ap, "has no valid bufferView (accessors without data are not supported)");
  const tinygltf::BufferView& bv = g_.bufferViews[size_t(a.bufferView)];
  const std::string bvp = "/bufferViews/" + std::to_string(a.bufferView);
  if (bv.buffer < 0 || size_t(bv.buffer) >= g_.buffers.size()) fail(bvp, "refers to a missing buffer");
  const std::vector<unsigned char>& data = g_.buffers[size_t(bv.buffer)].data;
  const size_t elem = size_t(csize) * size_t(comps);
  const size_t stride = bv.byteStride ? bv.byteStride : elem;
  if (stride < elem) fail(bvp, "byteStride " + std::to_string(bv.byteStride) + " is smaller than an element");
  if (bv.byteOffset > data.size() || bv.byteLength > data.size() - bv.byteOffset)
    fail(bvp, "lies outside its buffer (" + std::to_string(data.size()) + " bytes)");
  if (a.count == 0) return {};
  if (a.count > (size_t(1) << 28)) fail(ap, "count " + std::to_string(a.count) + " is too large");
  const size_t need = a.byteOffset + stride * (a.count - 1) + elem;
  if (need > bv.byteLength)
    fail(ap, "reads " + std::to_string(need) + " bytes of a bufferView of " + std::to_string(bv.byteLength));
  std::vector<double> out(a.count * size_t(comps));
  const unsigned char* base = data.data() + bv.byteOffset + a.byteOffset;
  for (size_t i = 0; i < a.count; ++i)
    for (int c = 0; c < comps; ++c) {
      const unsigned char* p = base + i * stride + size_t(c * csize);
      double v = 0;
      switch (a.componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: {
          float f;
          std::memcpy(&f, p, 4);
          v = f;
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: v = *p; if (a.normalized) v /= 255.0; break;
        case TINYGLTF_COMPONENT_TYPE_BYTE: v = double(int8_t(*p)); if (a.normalized) v = std::max(v / 127.0, -1.0); break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
          uint16_t u;
          std::memcpy(&u, p, 2);
          v = a.normalized ? u / 65535.0 : u;
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_SHORT: {
          int16_t s;
          std::memcpy(&s, p, 2);
          v = a.normalized ? std::max(s / 32767.0, -1.0) : s;
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
          uint32_t u;
          std::memcpy(&u, p, 4);
          v = u;
          break;
        }
        default: fail(ap, "unsupported componentType " + std::to_string(a.componentType));
      }
      if (!std::isfinite(v)) fail(ap, "element " + std::to_string(i) + " is not a finite number");
      out[i * size_t(comps) + size_t(c)] = v;
    }
  return out;
}

Mat4 local_matrix(const tinygltf::Node& n) {
  Mat4 m = Mat4::identity();
  if (n.matrix.size() == 16) {
    for (int i = 0; i < 16; ++i) m.m[i] = n.matrix[size_t(i)];
    return m;
  }
  // T * R * S
  double s[3] = {1, 1, 1}, t[3] = {0, 0, 0}, q[4] = {0, 0, 0, 1};
  if (n.scale.size() == 3) for (int i = 0; i < 3; ++i) s[i] = n.scale[size_t(i)];
  if (n.translation.size() == 3) for (int i = 0; i < 3; ++i) t[i] = n.translation[size_t(i)];
  if (n.rotation.size() == 4) {
    double l = 0;
    for (int i = 0; i < 4; ++i) l += n.rotation[size_t(i)] * n.rotation[size_t(i)];
    l = std::sqrt(l);
    if (l > 0) for (int i = 0; i < 4; ++i) q[i] = n.rotation[size_t(i)] / l;
  }
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  const double r[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)},
                          {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)},
                          {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)}};
  for (int row = 0; row < 3; ++row) {
    for (int col = 0; col < 3; ++col) m.m[col * 4 + row] = r[row][col] * s[col];
    m.m[12 + row] = t[row];
  }
  return m;
}

void Importer::walk_nodes(int scene_index) {
  std::vector<int> roots;
  if (scene_index >= 0) {
    roots = g_.scenes[size_t(scene_index)].nodes;
  } else {  // no scene: every node that is nobody's child
    std::vector<char> child(g_.nodes.size(), 0);
    for (const tinygltf::Node& n : g_.nodes)
      for (int c : n.children)
        if (c >= 0 && size_t(c) < g_.nodes.size()) child[size_t(c)] = 1;
    for (size_t i = 0; i < g_.nodes.size(); ++i)
      if (!child[i]) roots.push_back(int(i));
  }
  // Depth-first with an explicit stack; a node met twice (a cycle, or a node
  // in two places, which glTF forbids) is an error.
  std::vector<char> seen(g_.nodes.size(), 0);
  std::vector<std::pair<int, Mat4>> stack;
  const std::string sp = scene_index >= 0 ? "/scenes/" + std::to_string(scene_index) + "/nodes" : "/nodes";
  for (size_t i = roots.size(); i-- > 0;) {
    if (roots[i] < 0 || size_t(roots[i]) >= g_.nodes.size())
      fail(sp + "/" + std::to_string(i), "node " + std::to_string(roots[i]) + " does not exist");
    stack.push_back({roots[i], Mat4::identity()});
  }
  while (!stack.empty()) {
    auto [ni, parent] = stack.back();
    stack.pop_back();
    const std::string np = "/nodes/" + std::to_string(ni);
    if (seen[size_t(ni)]++) fail(np, "the node is reached twice in the node tree (a cycle or a shared child)");
    const tinygltf::Node& n = g_.nodes[size_t(ni)];
    const Mat4 world = parent * local_matrix(n);
    if (n.skin >= 0) note("skins ignored (the bind pose is used)", np);
    if (!n.weights.empty()) note("morph target weights ignored", np + "/weights");
    if (n.mesh >= 0) add_mesh(ni, n.mesh, world);
    if (n.camera >= 0) {
      if (size_t(n.camera) >= g_.cameras.size()) fail(np + "/camera", "camera " + std::to_string(n.camera) + " does not exist");
      cameras_.push_back({ni, n.camera, world});
    }
    for (const auto& e : n.extensions) {
      if (e.first == "KHR_lights_punctual") {
        const tinygltf::Value& v = e.second;
        if (!v.Has("light") || !v.Get("light").IsNumber())
          fail(np + "/extensions/KHR_lights_punctual", "expected {\"light\": index}");
        add_light(ni, v.Get("light").GetNumberAsInt(), world);
      } else {
        note("extension " + e.first + " ignored", np + "/extensions");
      }
    }
    for (size_t c = n.children.size(); c-- > 0;) {
      const int ci = n.children[c];
      if (ci < 0 || size_t(ci) >= g_.nodes.size())
        fail(np + "/children/" + std::to_string(c), "node " + std::to_string(ci) + " does not exist");
      stack.push_back({ci, world});
    }
  }
}

void Importer::add_mesh(int node, int mesh, const Mat4& world) {
  const std::string np = "/nodes/" + std::to_string(node);
  if (size_t(mesh) >= g_.meshes.size()) fail(np + "/mesh", "mesh " + std::to_string(mesh) + " does not exist");
  const tinygltf::Mesh& m = g_.meshes[size_t(mesh)];
  const Mat4 nm = normal_matrix(world);
  const bool flip = det3(world) < 0;  // a mirroring transform: keep the front side
  if (det3(world) == 0) {
    note("meshes under a singular transform (zero scale) skipped", np);
    return;
  }
  for (size_t pi = 0; pi < m.primitives.size(); ++pi) {
    const tinygltf::Primitive& p = m.primitives[pi];
    const std::string pp = "/meshes/" + std::to_string(mesh) + "/primitives/" + std::to_string(pi);
    if (p.mode != -1 && p.mode != TINYGLTF_MODE_TRIANGLES) {
      note("primitives not in TRIANGLES mode skipped", pp + "/mode");
      continue;
    }
    if (!p.targets.empty()) note("morph targets ignored", pp + "/targets");
    auto pos_it = p.attributes.find("POSITION");
    if (pos_it == p.attributes.end()) fail(pp + "/attributes", "no POSITION attribute");
    std::vector<double> pos = read_accessor(pos_it->second, 3, pp + "/attributes/POSITION");
    const size_t nv = pos.size() / 3;
    std::vector<double> nrm, uv;
    if (p.attributes.count("NORMAL")) {
      nrm = read_accessor(p.attributes.at("NORMAL"), 3, pp + "/attributes/NORMAL");
      if (nrm.size() != pos.size()) fail(pp + "/attributes/NORMAL", "count differs from POSITION's");
    }
    if (p.attributes.count("TEXCOORD_0")) {
      uv = read_accessor(p.attributes.at("TEXCOORD_0"), 2, pp + "/attributes/TEXCOORD_0");
      if (uv.size() / 2 != nv) fail(pp + "/attributes/TEXCOORD_0", "count differs from POSITION's");
    }
    for (const auto& a : p.attributes)
      if (a.first != "POSITION" && a.first != "NORMAL" && a.first != "TEXCOORD_0")
        note("vertex attributes other than POSITION, NORMAL, TEXCOORD_0 ignored", pp + "/attributes/" + a.first);
    std::vector<double> idx;
    if (p.indices >= 0) {
      idx = read_accessor(p.indices, 1, pp + "/indices", true);
    } else {
      idx.resize(nv);
      for (size_t i = 0; i < nv; ++i) idx[i] = double(i);
    }
    if (idx.size() % 3 != 0)
      fail(p.indices >= 0 ? pp + "/indices" : pp, std::to_string(idx.size()) + " indices are not a multiple of 3");
    if (idx.empty()) {
      note("empty primitives skipped", pp);
      continue;
    }
    triangles_ += idx.size() / 3;
    if (triangles_ > opt_.max_triangles)
      fail(pp, "the scene has more than " + std::to_string(opt_.max_triangles) + " triangles");
    json verts = json::array(), normals = json::array(), uvs = json::array(), tris = json::array();
    for (size_t i = 0; i < nv; ++i) {
      D3 w = transform_point(world, {pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]});
      verts.push_back(arr(w));
      lo_ = {std::min(lo_.x, w.x), std::min(lo_.y, w.y), std::min(lo_.z, w.z)};
      hi_ = {std::max(hi_.x, w.x), std::max(hi_.y, w.y), std::max(hi_.z, w.z)};
      if (!nrm.empty()) {
        D3 n = normalized(transform_dir(nm, {nrm[3 * i], nrm[3 * i + 1], nrm[3 * i + 2]}));
        if (!(length(n) > 0)) fail(pp + "/attributes/NORMAL", "normal " + std::to_string(i) + " is zero");
        normals.push_back(arr(n));
      }
      // glTF's v runs down the image, Quasar's up (v = 0 is the bottom row).
      if (!uv.empty()) uvs.push_back(json::array({uv[2 * i], 1.0 - uv[2 * i + 1]}));
    }
    for (size_t t = 0; t < idx.size(); t += 3) {
      for (int k = 0; k < 3; ++k)
        if (idx[t + size_t(k)] >= double(nv))
          fail(pp + "/indices", "index " + std::to_string(size_t(idx[t + size_t(k)])) + " (element " +
                                    std::to_string(t + size_t(k)) + ") is out of range: " + std::to_string(nv) +
                                    " vertices");
      if (flip)
        tris.push_back(json::array({idx[t], idx[t + 2], idx[t + 1]}));
      else
        tris.push_back(json::array({idx[t], idx[t + 1], idx[t + 2]}));
    }
    json o = {{"shape", "mesh"}, {"vertices", std::move(verts)}, {"indices", std::move(tris)}};
    if (!nrm.empty()) o["normals"] = std::move(normals);
    if (!uv.empty()) o["uvs"] = std::move(uvs);
    const std::string nname = g_.nodes[size_t(node)].name.empty() ? "node" + std::to_string(node) : g_.nodes[size_t(node)].name;
    o["name"] = m.primitives.size() > 1 ? nname + "." + std::to_string(pi) : nname;
    const std::string mname = material_name(p.material);
    o["material"] = mname;
    if (mat_emission_.count(p.material)) o["emission"] = mat_emission_[p.material];
    if (mat_medium_.count(p.material)) o["medium"] = mat_medium_[p.material];
    out_.origins.push_back({"/objects/" + std::to_string(objects_.size()), np + "/mesh -> " + pp});
    objects_.push_back(std::move(o));
  }
}

double number_or(const tinygltf::Value& v, const char* key, double dflt) {
  return v.Has(key) && v.Get(key).IsNumber() ? v.Get(key).GetNumberAsDouble() : dflt;
}

std::string Importer::material_name(int material) {
  auto it = mat_names_.find(material);
  if (it != mat_names_.end()) return it->second;
  std::string name, where;
  if (material < 0) {
    name = "(glTF default material)";
    where = "(default material)";
  } else {
    if (size_t(material) >= g_.materials.size()) fail("/materials", "material " + std::to_string(material) + " does not exist");
    name = g_.materials[size_t(material)].name;
    if (name.empty()) name = "material" + std::to_string(material);
    where = "/materials/" + std::to_string(material);
  }
  while (materials_.contains(name)) name += "_" + std::to_string(material);
  json emission, medium;
  materials_[name] = convert_material(material, where, &emission, &medium);
  out_.origins.push_back({"/materials/" + json_pointer_token(name), where});
  if (!emission.is_null()) mat_emission_[material] = emission;
  if (!medium.is_null()) mat_medium_[material] = medium;
  mat_names_[material] = name;
  return name;
}

json Importer::convert_material(int index, const std::string& where, json* emission, json* medium) {
  static const tinygltf::Material kDefault;  // the glTF default: white, metallic 1, roughness 1
  const tinygltf::Material& m = index < 0 ? kDefault : g_.materials[size_t(index)];
  const tinygltf::PbrMetallicRoughness& pbr = m.pbrMetallicRoughness;
  const std::string pp = where + "/pbrMetallicRoughness";
  double base[3] = {1, 1, 1};
  if (pbr.baseColorFactor.size() == 4)
    for (int c = 0; c < 3; ++c) base[c] = pbr.baseColorFactor[size_t(c)];
  auto clamp01 = [](double v) { return std::min(std::max(v, 0.0), 1.0); };
  for (double& b : base) b = clamp01(b);
  const double metallic = clamp01(pbr.metallicFactor), roughness = clamp01(pbr.roughnessFactor);
  const double alpha = roughness * roughness;  // the GGX alpha of glTF's BRDF
  json basecol = json::array({base[0], base[1], base[2]});

  const auto& ext = m.extensions;
  auto has_ext = [&](const char* k) { return ext.count(k) > 0; };
  for (const auto& e : ext)
    if (e.first != "KHR_materials_emissive_strength" && e.first != "KHR_materials_transmission" &&
        e.first != "KHR_materials_ior" && e.first != "KHR_materials_volume" && e.first != "KHR_materials_specular")
      note("material extension " + e.first + " ignored", where + "/extensions/" + e.first);
  if (m.alphaMode != "OPAQUE") note("alphaMode " + m.alphaMode + " ignored (opaque)", where + "/alphaMode");
  if (m.normalTexture.index >= 0) note("normal textures ignored", where + "/normalTexture");
  if (m.occlusionTexture.index >= 0) note("occlusion textures ignored", where + "/occlusionTexture");
  if (m.emissiveTexture.index >= 0) note("emissive textures ignored (emissiveFactor used)", where + "/emissiveTexture");
  if (pbr.metallicRoughnessTexture.index >= 0)
    note("metallic-roughness textures ignored (the factors used)", pp + "/metallicRoughnessTexture");

  double ior = 1.5;
  if (has_ext("KHR_materials_ior")) {
    ior = number_or(ext.at("KHR_materials_ior"), "ior", 1.5);
    if (!(ior > 1.0 && ior <= 10.0))
      fail(where + "/extensions/KHR_materials_ior/ior", "ior " + std::to_string(ior) + " is not in (1, 10]");
  }

  // Emission: radiance W/(sr m^2) = emissiveFactor x emissiveStrength (scale 1:
  // Blender's exporter writes its emission colour x strength this way).
  double strength = 1.0;
  if (has_ext("KHR_materials_emissive_strength"))
    strength = number_or(ext.at("KHR_materials_emissive_strength"), "emissiveStrength", 1.0);
  if (!(strength >= 0.0 && std::isfinite(strength)))
    fail(where + "/extensions/KHR_materials_emissive_strength/emissiveStrength", "must be a finite number >= 0");
  if (m.emissiveFactor.size() == 3) {
    double e[3];
    for (int c = 0; c < 3; ++c) e[c] = std::max(0.0, m.emissiveFactor[size_t(c)]) * strength;
    if (e[0] > 0 || e[1] > 0 || e[2] > 0) {
      *emission = {{"radiance", json::array({e[0], e[1], e[2]})}};
      if (m.doubleSided) (*emission)["two_sided"] = true;
    }
  }

  json q = json::object();
  if (!m.doubleSided) q["two_sided"] = false;

  double transmission = 0.0;
  if (has_ext("KHR_materials_transmission")) {
    transmission = clamp01(number_or(ext.at("KHR_materials_transmission"), "transmissionFactor", 0.0));
    if (ext.at("KHR_materials_transmission").Has("transmissionTexture"))
      note("transmission textures ignored", where + "/extensions/KHR_materials_transmission/transmissionTexture");
  }
  if (transmission > 0.0) {
    // A dielectric: Quasar's is colourless and transmits fully. glTF's
    // transmission is thin-walled (no refraction, KHR_materials_transmission)
    // unless KHR_materials_volume gives it a thicknessFactor > 0 (its default
    // is 0): that is Quasar's thin dielectric, which is smooth.
    const bool solid = has_ext("KHR_materials_volume") &&
                       number_or(ext.at("KHR_materials_volume"), "thicknessFactor", 0.0) > 0.0;
    json d = {{"ior", ior}};
    if (solid && alpha > 0) d["alpha"] = alpha;
    if (!solid) d["thin"] = true;
    if (!solid && alpha > 0) note("roughness of thin-walled transmission ignored (a smooth thin dielectric)", pp + "/roughnessFactor");
    q["dielectric"] = d;
    q.erase("two_sided");
    if (transmission < 1.0) note("transmissionFactor below 1 taken as 1", where + "/extensions/KHR_materials_transmission");
    if (metallic > 0.0) note("metallic on a transmitting material ignored", pp + "/metallicFactor");
    if (pbr.baseColorTexture.index >= 0) note("base colour textures on transmitting materials ignored", pp + "/baseColorTexture");
    if (solid) {
      const tinygltf::Value& v = ext.at("KHR_materials_volume");
      const double dist = number_or(v, "attenuationDistance", 0.0);  // absent = infinite
      double col[3] = {1, 1, 1};
      if (v.Has("attenuationColor") && v.Get("attenuationColor").IsArray() && v.Get("attenuationColor").ArrayLen() == 3)
        for (int c = 0; c < 3; ++c) col[c] = clamp01(v.Get("attenuationColor").Get(c).GetNumberAsDouble());
      if (dist > 0 && (col[0] < 1 || col[1] < 1 || col[2] < 1)) {
        // Beer-Lambert: attenuationColor is the transmittance over attenuationDistance.
        double sa[3];
        for (int c = 0; c < 3; ++c) sa[c] = -std::log(std::max(col[c], 1e-6)) / dist;
        *medium = {{"sigma_s", json::array({0.0, 0.0, 0.0})}, {"sigma_a", json::array({sa[0], sa[1], sa[2]})}};
      }
      if (v.Has("thicknessTexture")) note("thickness textures ignored", where + "/extensions/KHR_materials_volume");
    } else {
      note("transmission without KHR_materials_volume thicknessFactor > 0 is thin-walled in glTF: imported as a thin "
           "dielectric, which does not refract (for solid glass give the volume a thickness; Blender: the glTF "
           "Material Output's Thickness)", where);
    }
    if (base[0] < 1 || base[1] < 1 || base[2] < 1) note("base colour tint of transmitting materials ignored", pp + "/baseColorFactor");
    return q;
  }

  if (metallic > 0.0 && metallic < 1.0)
    note("metallicFactor between 0 and 1 rounded to the nearer of 0 and 1", pp + "/metallicFactor");
  if (metallic >= 0.5) {
    json c = {{"f0", basecol}, {"alpha", alpha}};
    q["conductor"] = c;
    if (pbr.baseColorTexture.index >= 0) note("base colour textures on metals ignored (baseColorFactor used)", pp + "/baseColorTexture");
    return q;
  }

  // A dielectric base: KHR_materials_specular with specularFactor 0 (or a
  // black specularColorFactor) removes the coat (a Lambertian surface);
  // otherwise a plastic.
  json diffuse = basecol;
  if (pbr.baseColorTexture.index >= 0) {
    const int ti = pbr.baseColorTexture.index;
    const std::string tp = pp + "/baseColorTexture";
    if (size_t(ti) >= g_.textures.size()) fail(tp + "/index", "texture " + std::to_string(ti) + " does not exist");
    const int src = g_.textures[size_t(ti)].source;
    if (src < 0 || size_t(src) >= g_.images.size()) fail("/textures/" + std::to_string(ti) + "/source", "no image");
    const tinygltf::Image& img = g_.images[size_t(src)];
    if (pbr.baseColorTexture.texCoord != 0) note("texture coordinate sets other than 0 taken as set 0", tp + "/texCoord");
    if (img.uri.empty() || img.uri.rfind("data:", 0) == 0)
      diffuse = {{"texture", {{"embedded", embedded_image(src)}}}};  // in a bufferView or a data: URI
    else
      diffuse = {{"texture", uri_decode(img.uri)}};
    if (base[0] != 1 || base[1] != 1 || base[2] != 1)
      note("baseColorFactor multiplying a base colour texture ignored", pp + "/baseColorFactor");
    if (pbr.baseColorTexture.extensions.count("KHR_texture_transform"))
      note("KHR_texture_transform ignored", tp + "/extensions");
  }
  bool coat = true;
  if (has_ext("KHR_materials_specular")) {
    const tinygltf::Value& s = ext.at("KHR_materials_specular");
    const double f = number_or(s, "specularFactor", 1.0);
    bool black = false;  // Blender writes specularColorFactor [0, 0, 0] for its Specular 0
    if (s.Has("specularColorFactor") && s.Get("specularColorFactor").IsArray() && s.Get("specularColorFactor").ArrayLen() == 3) {
      black = true;
      for (int c = 0; c < 3; ++c) black = black && s.Get("specularColorFactor").Get(c).GetNumberAsDouble() == 0.0;
    }
    if (f == 0.0 || black)
      coat = false;
    else if (f != 1.0 || s.Has("specularColorFactor") || s.Has("specularTexture") || s.Has("specularColorTexture"))
      note("KHR_materials_specular other than specularFactor 0 ignored", where + "/extensions/KHR_materials_specular");
  }
  if (!coat) {
    q["diffuse"] = diffuse;
    return q;
  }
  q["plastic"] = {{"diffuse", diffuse}, {"ior", ior}, {"alpha", alpha}, {"nonlinear", false}};
  return q;
}

// An embedded image's encoded bytes (PNG or JPEG) decoded as the loader
// decodes texture files (texture_io.cpp); errors name the image's place.
int Importer::embedded_image(int image) {
  auto it = embedded_.find(image);
  if (it != embedded_.end()) return it->second;
  const std::string ip = "/images/" + std::to_string(image);
  const tinygltf::Image& img = g_.images[size_t(image)];
  const unsigned char* bytes = nullptr;
  size_t size = 0;
  std::string from;
  if (img.bufferView >= 0) {
    const std::string bp = "/bufferViews/" + std::to_string(img.bufferView);
    if (size_t(img.bufferView) >= g_.bufferViews.size())
      fail(ip + "/bufferView", "bufferView " + std::to_string(img.bufferView) + " does not exist");
    const tinygltf::BufferView& bv = g_.bufferViews[size_t(img.bufferView)];
    if (bv.buffer < 0 || size_t(bv.buffer) >= g_.buffers.size()) fail(bp + "/buffer", "buffer " + std::to_string(bv.buffer) + " does not exist");
    const std::vector<unsigned char>& data = g_.buffers[size_t(bv.buffer)].data;
    if (bv.byteOffset > data.size() || bv.byteLength > data.size() - bv.byteOffset)
      fail(bp, "bytes " + std::to_string(bv.byteOffset) + " + " + std::to_string(bv.byteLength) +
                   " run past the end of buffer " + std::to_string(bv.buffer) + " (" + std::to_string(data.size()) +
                   " bytes)");
    bytes = data.data() + bv.byteOffset;
    size = bv.byteLength;
    from = "in bufferView " + std::to_string(img.bufferView);
  } else {
    bytes = img.image.data();
    size = img.image.size();
    from = "in a data: URI";
  }
  if (size == 0) fail(ip, "the embedded image (" + from + ") is empty");
  ImageTexture t;
  try {
    t = decode_image_texture(bytes, size, file_ + " " + ip, opt_.max_texels);
  } catch (const std::runtime_error& e) {
    fail(ip, std::string("embedded image (") + from + "): " + e.what());
  }
  out_.images.push_back(std::move(t));
  const int k = int(out_.images.size() - 1);
  embedded_[image] = k;
  return k;
}

void Importer::add_light(int node, int light, const Mat4& world) {
  const std::string lp = "/extensions/KHR_lights_punctual/lights/" + std::to_string(light);
  if (light < 0 || size_t(light) >= g_.lights.size())
    fail("/nodes/" + std::to_string(node) + "/extensions/KHR_lights_punctual/light",
         "light " + std::to_string(light) + " does not exist");
  const tinygltf::Light& l = g_.lights[size_t(light)];
  double col[3] = {1, 1, 1};
  if (l.color.size() == 3)
    for (int c = 0; c < 3; ++c) col[c] = l.color[size_t(c)];
  if (!(l.intensity >= 0) || !std::isfinite(l.intensity)) fail(lp + "/intensity", "must be a finite number >= 0");
  for (double c : col)
    if (!(c >= 0)) fail(lp + "/color", "components must be >= 0");
  const double k = l.intensity / kLumensPerWatt;
  json power = json::array({col[0] * k, col[1] * k, col[2] * k});
  const D3 pos = transform_point(world, {0, 0, 0});
  const D3 dir = normalized(transform_dir(world, {0, 0, -1}));  // lights shine along their -z
  if (l.range > 0) note("light range ignored (inverse-square falloff to infinity)", lp + "/range");
  json o;
  if (l.type == "point") {
    o = {{"type", "point"}, {"position", arr(pos)}, {"intensity", power}};
  } else if (l.type == "spot") {
    const double inner = l.spot.innerConeAngle * 180.0 / M_PI, outer = l.spot.outerConeAngle * 180.0 / M_PI;
    if (!(outer > 0 && outer <= 90)) fail(lp + "/spot/outerConeAngle", "must be in (0, pi/2]");
    if (!(inner >= 0 && inner < outer)) fail(lp + "/spot/innerConeAngle", "must be in [0, outerConeAngle)");
    // glTF's smooth falloff between the cones becomes Mitsuba's linear one in angle.
    o = {{"type", "spot"},          {"position", arr(pos)},   {"direction", arr(dir)}, {"intensity", power},
         {"cutoff_angle", outer}, {"beam_width", inner}};
  } else if (l.type == "directional") {
    o = {{"type", "directional"}, {"direction", arr(dir)}, {"irradiance", power}};
  } else {
    fail(lp + "/type", "unknown light type \"" + l.type + "\"");
  }
  out_.origins.push_back({"/lights/" + std::to_string(lights_.size()), lp});
  lights_.push_back(std::move(o));
}

void Importer::choose_camera() {
  const CameraUse* use = nullptr;
  if (opt_.camera.empty()) {
    if (!cameras_.empty()) use = &cameras_[0];
  } else {
    for (const CameraUse& c : cameras_)
      if (g_.nodes[size_t(c.node)].name == opt_.camera || g_.cameras[size_t(c.camera)].name == opt_.camera) {
        use = &c;
        break;
      }
    if (!use) {
      std::string names;
      for (const CameraUse& c : cameras_) {
        const std::string& nn = g_.nodes[size_t(c.node)].name;
        names += (names.empty() ? "" : ", ") + (nn.empty() ? "/nodes/" + std::to_string(c.node) : "\"" + nn + "\"");
      }
      fail("/cameras", "no camera named \"" + opt_.camera + "\" (camera nodes: " + (names.empty() ? "none" : names) + ")");
    }
  }
  if (!use) return default_camera();
  const tinygltf::Camera& cam = g_.cameras[size_t(use->camera)];
  const std::string cp = "/cameras/" + std::to_string(use->camera);
  if (cam.type != "perspective") fail(cp + "/type", "only perspective cameras are supported, not \"" + cam.type + "\"");
  const double yfov = cam.perspective.yfov * 180.0 / M_PI;
  if (!(yfov >= 0.01 && yfov <= 179)) fail(cp + "/perspective/yfov", "must be in [0.01, 179] degrees");
  // glTF cameras look along their -z with +y up and +x right: Quasar's right
  // is (look_at - position) x up, which is that +x.
  const D3 pos = transform_point(use->world, {0, 0, 0});
  const D3 dir = normalized(transform_dir(use->world, {0, 0, -1}));
  const D3 up = normalized(transform_dir(use->world, {0, 1, 0}));
  int h = 256, w = 256;
  if (cam.perspective.aspectRatio > 0) w = std::max(1, std::min(16384, int(std::lround(h * cam.perspective.aspectRatio))));
  out_.scene["camera"] = {{"position", arr(pos)},
                          {"look_at", arr({pos.x + dir.x, pos.y + dir.y, pos.z + dir.z})},
                          {"up", arr(up)},
                          {"fov", yfov},
                          {"resolution", {w, h}}};
  out_.origins.push_back({"/camera", "/nodes/" + std::to_string(use->node) + "/camera -> " + cp});
  if (cameras_.size() > 1 && opt_.camera.empty())
    note("cameras after the first unused (choose one with --camera NAME)", "/nodes/" + std::to_string(cameras_[1].node));
}

// No camera in the file: look at the scene's bounds along -z, as a glTF
// viewer would, so that the file renders at all (reported as a warning).
void Importer::default_camera() {
  D3 c{0, 0, 0};
  double r = 1;
  if (lo_.x <= hi_.x) {
    c = {(lo_.x + hi_.x) / 2, (lo_.y + hi_.y) / 2, (lo_.z + hi_.z) / 2};
    r = std::max(1e-3, 0.5 * length({hi_.x - lo_.x, hi_.y - lo_.y, hi_.z - lo_.z}));
  }
  const double fov = 40, dist = r / std::tan(fov / 2 * M_PI / 180) * 1.1;
  out_.scene["camera"] = {{"position", arr({c.x, c.y, c.z + dist})}, {"look_at", arr(c)}, {"fov", fov},
                          {"resolution", {256, 256}}};
  note("no camera: one looking along -z at the scene's bounds was made", "/cameras");
}

GltfImport Importer::run() {
  check_required_extensions();
  int scene = g_.defaultScene;
  if (scene < 0 && !g_.scenes.empty()) scene = 0;
  if (scene >= int(g_.scenes.size())) fail("/scene", "scene " + std::to_string(scene) + " does not exist");
  if (g_.scenes.size() > 1) note("scenes other than the default ignored", "/scenes");
  if (!g_.animations.empty()) note("animations ignored", "/animations");
  walk_nodes(scene);
  choose_camera();
  out_.scene["description"] = "imported from " + file_ + " (glTF 2.0)";
  out_.scene["materials"] = std::move(materials_);
  out_.scene["objects"] = std::move(objects_);
  out_.scene["lights"] = std::move(lights_);
  for (const auto& n : notes_) {
    std::string w = "not supported: " + n.first + " (";
    for (size_t i = 0; i < n.second.size() && i < 8; ++i) w += (i ? ", " : "") + n.second[i];
    if (n.second.size() > 8) w += ", and " + std::to_string(n.second.size() - 8) + " more";
    out_.warnings.push_back(w + ")");
  }
  return std::move(out_);
}

GltfImport import_model(bool ok, const std::string& err, const std::string& warn, const tinygltf::Model& model,
                        const std::string& file, const GltfImportOptions& opt) {
  if (!ok) {
    std::string e = err.empty() ? warn : err;
    while (!e.empty() && (e.back() == '\n' || e.back() == ' ')) e.pop_back();
    throw SceneError(file, "", "cannot read the glTF file: " + (e.empty() ? std::string("unknown error") : e));
  }
  GltfImport imp = Importer(model, file, opt).run();
  if (!warn.empty()) {
    std::string w = warn;
    while (!w.empty() && w.back() == '\n') w.pop_back();
    imp.warnings.insert(imp.warnings.begin(), "glTF reader: " + w);
  }
  return imp;
}

}  // namespace

bool is_gltf_path(const std::string& path) {
  const std::string p = lower(path);
  auto ends = [&](const char* s) { return p.size() >= std::strlen(s) && p.compare(p.size() - std::strlen(s), std::string::npos, s) == 0; };
  return ends(".gltf") || ends(".glb");
}

GltfImport import_gltf(const std::string& path, const GltfImportOptions& opt) {
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(keep_image_encoded, nullptr);
  const size_t slash = path.find_last_of('/');
  FileGuard guard{slash == std::string::npos ? "" : path.substr(0, slash + 1), opt.confine_paths};
  loader.SetFsCallbacks({guarded_exists, guarded_expand, guarded_read, refuse_write, &guard});
  tinygltf::Model model;
  std::string err, warn;
  const bool binary = lower(path).size() >= 4 && lower(path).substr(lower(path).size() - 4) == ".glb";
  const bool ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                         : loader.LoadASCIIFromFile(&model, &err, &warn, path);
  return import_model(ok, err, warn, model, path, opt);
}

GltfImport import_gltf_from_string(const std::string& text, const std::string& virtual_path,
                                   const std::string& base_dir, const GltfImportOptions& opt) {
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(keep_image_encoded, nullptr);
  FileGuard guard{base_dir, opt.confine_paths};
  loader.SetFsCallbacks({guarded_exists, guarded_expand, guarded_read, refuse_write, &guard});
  tinygltf::Model model;
  std::string err, warn;
  const bool ok = loader.LoadASCIIFromString(&model, &err, &warn, text.data(), unsigned(text.size()), base_dir);
  return import_model(ok, err, warn, model, virtual_path, opt);
}

std::string gltf_origin(const GltfImport& imp, const std::string& quasar_pointer) {
  size_t best = 0;
  std::string out;
  for (const auto& o : imp.origins) {
    const std::string& q = o.first;
    const bool prefix = quasar_pointer.compare(0, q.size(), q) == 0 &&
                        (quasar_pointer.size() == q.size() || quasar_pointer[q.size()] == '/');
    if (prefix && q.size() > best) {
      best = q.size();
      out = o.second;
    }
  }
  return out;
}

}  // namespace quasar
