#include "render/checkpoint.h"

#include <openssl/evp.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

#include "io/files.h"

namespace quasar {
namespace {

const char kMagic[8] = {'Q', 'S', 'R', 'C', 'K', 'P', 'T', '1'};
constexpr size_t kDigestBytes = 32;
constexpr uint32_t kMaxHeader = 1 << 20;
constexpr int kMaxSide = 1 << 16;

std::string sha256(const void* data, size_t n) {
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int len = 0;
  EVP_Digest(data, n, md, &len, EVP_sha256(), nullptr);
  return std::string(reinterpret_cast<char*>(md), len);
}

std::string hex(const std::string& bytes) {
  static const char* d = "0123456789abcdef";
  std::string s;
  for (unsigned char c : bytes) {
    s += d[c >> 4];
    s += d[c & 15];
  }
  return s;
}

template <class T>
void put(std::string& out, T v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof v);
}

// Reads fixed-size fields from the file's bytes, with a clear error at the end.
struct Reader {
  const std::string& data;
  const std::string& path;
  size_t pos = 0;
  template <class T>
  T get(const char* what) {
    T v;
    if (data.size() - pos < sizeof v)
      throw CheckpointError(path + ": truncated checkpoint (ends inside the " + std::string(what) + ")");
    std::memcpy(&v, data.data() + pos, sizeof v);
    pos += sizeof v;
    return v;
  }
};

}  // namespace

nlohmann::json checkpoint_header(const RenderOptions& opt, int width, int height) {
  std::ifstream f(opt.scene, std::ios::binary);
  if (!f) throw CheckpointError(opt.scene + ": cannot read the scene file to hash it for the checkpoint");
  std::ostringstream ss;
  ss << f.rdbuf();
  const std::string text = ss.str();
  nlohmann::json h;
  h["quasar_version"] = QUASAR_VERSION;
  h["scene"] = opt.scene;
  h["scene_sha256"] = hex(sha256(text.data(), text.size()));
  if (!opt.camera.empty()) h["camera"] = opt.camera;  // glTF scenes: which camera
  if (!opt.defines.empty()) h["defines"] = opt.defines;  // Mitsuba scenes: the $NAME values
  h["method"] = method_name(opt.method);
  h["bdd"] = opt.bdd;
  h["variant"] = opt.variant == Variant::Alt ? "alt" : "main";
  h["seed"] = opt.seed;
  h["width"] = width;
  h["height"] = height;
  h["layers"] = FILM_LAYERS;
  h["spp_per_pass"] = opt.spp_per_pass;
  h["photons"] = opt.photons;
  h["knn"] = opt.knn;
  h["radius"] = opt.radius;
  h["alpha"] = opt.alpha;
  h["gather_kernel"] = opt.gather_kernel;
  h["max_depth"] = opt.max_depth;
  h["cut_probe"] = opt.cut_probe;
  h["photon_direct"] = opt.photon_direct;
  h["fast_math"] = opt.fast_math;
  return h;
}

void write_checkpoint(const std::string& path, const nlohmann::json& header, const Film& film) {
  const std::string head = header.dump();
  std::string out;
  out.reserve(64 + head.size() + film.sum.size() * sizeof(double));
  out.append(kMagic, 8);
  put<uint32_t>(out, kCheckpointVersion);
  put<uint32_t>(out, (uint32_t)head.size());
  out += head;
  put<int32_t>(out, film.width);
  put<int32_t>(out, film.height);
  put<int64_t>(out, film.samples);
  put<int64_t>(out, film.passes);
  put<int64_t>(out, film.bad_samples);
  put<int64_t>(out, film.next_pass);
  put<uint64_t>(out, film.sum.size());
  out.append(reinterpret_cast<const char*>(film.sum.data()), film.sum.size() * sizeof(double));
  out += sha256(out.data(), out.size());

  try {
    write_file_atomically(path, out);
  } catch (const std::runtime_error& e) {
    throw CheckpointError(e.what());
  }
}

Checkpoint read_checkpoint(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw CheckpointError(path + ": cannot open checkpoint");
  std::ostringstream ss;
  ss << f.rdbuf();
  const std::string data = ss.str();
  if (data.size() < 8 || std::memcmp(data.data(), kMagic, 8) != 0)
    throw CheckpointError(path + ": not a quasar checkpoint (wrong magic)");
  Reader r{data, path, 8};
  const uint32_t version = r.get<uint32_t>("format version");
  if (version < 1 || version > kCheckpointVersion)
    throw CheckpointError(path + ": checkpoint format version " + std::to_string(version) + ", this quasar reads 1 to " +
                          std::to_string(kCheckpointVersion));
  const uint32_t hlen = r.get<uint32_t>("header length");
  if (hlen > kMaxHeader || hlen > data.size() - r.pos)
    throw CheckpointError(path + ": truncated or corrupt checkpoint (header of " + std::to_string(hlen) +
                          " bytes does not fit the file)");
  Checkpoint ck;
  try {
    ck.header = nlohmann::json::parse(data.substr(r.pos, hlen));
  } catch (const nlohmann::json::exception& e) {
    throw CheckpointError(path + ": corrupt checkpoint header: " + e.what());
  }
  if (!ck.header.is_object()) throw CheckpointError(path + ": corrupt checkpoint header (not an object)");
  r.pos += hlen;
  Film& film = ck.film;
  film.width = r.get<int32_t>("film width");
  film.height = r.get<int32_t>("film height");
  film.samples = r.get<int64_t>("sample count");
  film.passes = r.get<int64_t>("pass count");
  film.bad_samples = r.get<int64_t>("bad-sample count");
  film.next_pass = version >= 2 ? r.get<int64_t>("next pass index") : film.passes;
  const uint64_t n = r.get<uint64_t>("sum count");
  if (film.width <= 0 || film.height <= 0 || film.width > kMaxSide || film.height > kMaxSide ||
      n != (uint64_t)film.width * film.height * FILM_LAYERS * 3 || film.samples < 0 || film.passes < 0 ||
      film.bad_samples < 0 || film.next_pass < film.passes)
    throw CheckpointError(path + ": corrupt checkpoint (film " + std::to_string(film.width) + " x " +
                          std::to_string(film.height) + ", " + std::to_string(n) + " sums, " +
                          std::to_string(film.samples) + " samples, " + std::to_string(film.passes) +
                          " passes, next pass " + std::to_string(film.next_pass) + ")");
  const size_t need = n * sizeof(double) + kDigestBytes;
  if (data.size() - r.pos != need)
    throw CheckpointError(path + ": truncated checkpoint (" + std::to_string(data.size()) + " bytes, expected " +
                          std::to_string(r.pos + need) + ")");
  if (sha256(data.data(), data.size() - kDigestBytes) != data.substr(data.size() - kDigestBytes))
    throw CheckpointError(path + ": corrupt checkpoint (SHA-256 does not match its contents)");
  film.sum.resize(n);
  std::memcpy(film.sum.data(), data.data() + r.pos, n * sizeof(double));
  return ck;
}

std::vector<std::string> checkpoint_mismatches(const nlohmann::json& saved, const nlohmann::json& current) {
  std::vector<std::string> out;
  for (auto it = current.begin(); it != current.end(); ++it) {
    if (it.key() == "scene") continue;
    auto s = saved.find(it.key());
    if (s == saved.end())
      out.push_back(it.key() + ": missing from the checkpoint, this render " + it.value().dump());
    else if (*s != it.value())
      // The default pass size depends on --spp (render_job.h, default_spp_per_pass), so a resume with
      // another --spp can differ in it alone: say how to continue the checkpoint's passes.
      out.push_back(it.key() + ": checkpoint " + s->dump() + ", this render " + it.value().dump() +
                    (it.key() == "spp_per_pass" ? " (give --spp-per-pass " + s->dump() + " to continue it)" : ""));
  }
  for (auto it = saved.begin(); it != saved.end(); ++it)
    if (!current.contains(it.key())) out.push_back(it.key() + ": checkpoint " + it.value().dump() + ", unknown here");
  return out;
}

}  // namespace quasar
