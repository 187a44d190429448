// mesh_io.cpp: OBJ and PLY meshes (mesh_io.h).
#include "scene/mesh_io.h"

#include <cctype>
#include <cerrno>
#include <cfloat>
#include <climits>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <cstdio>
#include <vector>
#include <fstream>
#include <sstream>

#include <assimp/Importer.hpp>
#include <assimp/scene.h>
#include <tiny_obj_loader.h>

#include "io/files.h"

namespace quasar {
namespace {

std::string lower_ext(const std::string& path) {
  size_t dot = path.find_last_of('.');
  size_t slash = path.find_last_of('/');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string e = path.substr(dot + 1);
  for (char& c : e) c = char(std::tolower((unsigned char)c));
  return e;
}

bool finite_float(double x) { return std::isfinite(x) && std::fabs(x) <= double(FLT_MAX); }

std::string read_file(const std::string& path, const std::string& shown) {
  // Before opening: a FIFO would block, /dev/zero would be read forever.
  const std::string problem = input_file_problem(path);
  if (!problem.empty()) throw MeshFileError(shown + ": " + problem);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw MeshFileError(shown + ": cannot open mesh file (looked for \"" + path + "\")");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// The lines of an OBJ file as tinyobjloader splits them (safeGetline): at
// "\n", "\r\n" or a lone "\r", so that the checks below see the lines it sees.
std::vector<std::string> obj_lines(const std::string& text) {
  std::vector<std::string> lines;
  size_t pos = 0;
  while (pos < text.size()) {
    size_t end = text.find_first_of("\r\n", pos);
    if (end == std::string::npos) {
      lines.push_back(text.substr(pos));
      break;
    }
    lines.push_back(text.substr(pos, end - pos));
    pos = end + (text[end] == '\r' && end + 1 < text.size() && text[end + 1] == '\n' ? 2 : 1);
  }
  return lines;
}

// tinyobjloader's tag test: leading spaces and tabs skipped, then `tag` and a
// space or tab.
bool obj_tag_is(const std::string& line, const char* tag) {
  size_t i = line.find_first_not_of(" \t");
  if (i == std::string::npos) return false;
  size_t n = std::strlen(tag);
  return line.compare(i, n, tag) == 0 && i + n < line.size() && (line[i + n] == ' ' || line[i + n] == '\t');
}

// tinyobjloader reads face indices ("v/vt/vn", 1-based, negative = relative)
// into int without an overflow check, so an index that does not fit an int
// is refused here, as the file has it (4294967297 would wrap to 1).
void check_obj_face_indices(const std::string& l, const std::string& where) {
  static const char* kinds[3] = {"vertex", "texture coordinate", "normal"};
  size_t pos = l.find_first_not_of(" \t");
  pos = l.find_first_of(" \t", pos);  // past the tag
  while ((pos = l.find_first_not_of(" \t", pos)) != std::string::npos) {
    const size_t end = std::min(l.find_first_of(" \t", pos), l.size());
    int part = 0;
    for (size_t b = pos; b < end && part < 3; ++part) {
      const size_t e = std::min(l.find('/', b), end);
      const std::string tok = l.substr(b, e - b);
      char* stop = nullptr;
      errno = 0;
      const long long x = std::strtoll(tok.c_str(), &stop, 10);
      if (!tok.empty() && stop != tok.c_str() && (errno == ERANGE || x > INT_MAX || x < -INT_MAX))
        throw MeshFileError(where + ": " + kinds[part] + " index " + tok + " out of range (at most " +
                            std::to_string(INT_MAX) + ")");
      b = e + 1;
    }
    pos = end;
  }
}

// Prepares OBJ text for tinyobjloader and checks its numbers first.
//
// tinyobjloader reads "nan" as 0 and says nothing, so the numbers of every
// v/vn/vt line are checked here first, which also gives line numbers. Tokens
// are split at spaces and tabs only, as tinyobjloader splits them.
//
// `vw` (skin weight) lines are dropped: Quasar has no use for them, and
// tinyobjloader converts their joint ids to int unchecked (1e39 is undefined
// behaviour, tests/data/fuzz_regressions/obj-vw-inf-joint.obj). Dropping them
// removes that parser from the attack surface instead of re-validating its
// input. The text returned has the same lines, each ended by "\n" (a dropped
// line is left empty, so tinyobjloader's line numbers stay the file's).
std::string prepare_obj_text(const std::string& text, const std::string& shown) {
  size_t v = 0, vn = 0, vt = 0, f = 0, line = 0;
  std::string out;
  out.reserve(text.size() + 1);
  for (const std::string& l : obj_lines(text)) {
    ++line;
    if (obj_tag_is(l, "vw")) {
      out += '\n';
      continue;
    }
    out += l;
    out += '\n';
    if (obj_tag_is(l, "f")) {
      check_obj_face_indices(l, shown + ":" + std::to_string(line) + ": face " + std::to_string(++f) + " (1-based)");
      continue;
    }
    size_t need;
    const char* what;
    size_t number;
    bool is_vn = false;
    if (obj_tag_is(l, "v")) { need = 3; what = "vertex"; number = ++v; }
    else if (obj_tag_is(l, "vn")) { need = 3; what = "normal"; number = ++vn; is_vn = true; }
    else if (obj_tag_is(l, "vt")) { need = 1; what = "texture coordinate"; number = ++vt; }
    else continue;
    std::string where = shown + ":" + std::to_string(line) + ": " + what + " " + std::to_string(number) + " (1-based)";
    size_t pos = l.find_first_not_of(" \t");
    pos = l.find_first_of(" \t", pos);  // past the tag
    for (size_t k = 0; k < need || (!is_vn && k < 3); ++k) {
      size_t b = l.find_first_not_of(" \t", pos);
      if (b == std::string::npos) {
        if (k < need) throw MeshFileError(where + ": expected " + std::to_string(need) + " numbers");
        break;
      }
      size_t e = l.find_first_of(" \t", b);
      if (e == std::string::npos) e = l.size();
      pos = e;
      std::string tok = l.substr(b, e - b);
      char* stop = nullptr;
      double x = std::strtod(tok.c_str(), &stop);
      if (stop == tok.c_str() || *stop != '\0') throw MeshFileError(where + ": \"" + tok + "\" is not a number");
      if (!finite_float(x)) throw MeshFileError(where + ": coordinate \"" + tok + "\" is not a finite number");
    }
  }
  return out;
}

// tinyobjloader's own number parser differs from strtod (e.g. "0e500" is
// 0 * inf = NaN there), so what it stored is checked too.
void check_obj_finite(const std::vector<float>& xs, size_t per, const char* what, const std::string& shown) {
  for (size_t i = 0; i < xs.size(); ++i)
    if (!std::isfinite(xs[i]))
      throw MeshFileError(shown + ": " + what + " " + std::to_string(i / per + 1) +
                          " (1-based) is not finite as tinyobjloader reads it");
}

TriMesh load_obj(const std::string& path, const std::string& shown, size_t max_triangles) {
  std::string text = read_file(path, shown);
  text = prepare_obj_text(text, shown);
  tinyobj::ObjReaderConfig config;
  config.triangulate = false;  // fans below, so that face numbers stay the file's
  config.vertex_color = false;
  tinyobj::ObjReader reader;
  if (!reader.ParseFromString(text, "", config)) throw MeshFileError(shown + ": " + reader.Error());
  const tinyobj::attrib_t& a = reader.GetAttrib();
  const size_t nv = a.vertices.size() / 3, nn = a.normals.size() / 3, nt = a.texcoords.size() / 2;
  check_obj_finite(a.vertices, 3, "vertex", shown);
  check_obj_finite(a.normals, 3, "normal", shown);
  check_obj_finite(a.texcoords, 2, "texture coordinate", shown);

  // One output vertex per face corner (OBJ indexes positions, normals and
  // texture coordinates separately); normals and uvs are kept only when every
  // corner of the file has them.
  bool all_n = true, all_t = true;
  size_t tris = 0;
  for (const auto& s : reader.GetShapes()) {
    for (const auto& ix : s.mesh.indices) {
      all_n = all_n && ix.normal_index >= 0;
      all_t = all_t && ix.texcoord_index >= 0;
    }
    for (unsigned char fv : s.mesh.num_face_vertices) tris += fv >= 3 ? fv - 2 : 0;
  }
  if (tris > max_triangles)
    throw MeshFileError(shown + ": " + std::to_string(tris) + " triangles, more than the scene's limit");
  TriMesh m;
  size_t face = 0;
  for (const auto& s : reader.GetShapes()) {
    size_t base = 0;
    for (unsigned char fv : s.mesh.num_face_vertices) {
      ++face;
      if (base + fv > s.mesh.indices.size()) throw MeshFileError(shown + ": malformed face " + std::to_string(face));
      if (fv < 3) { base += fv; continue; }
      uint32_t first = uint32_t(m.p.size());
      for (unsigned k = 0; k < fv; ++k) {
        const tinyobj::index_t& ix = s.mesh.indices[base + k];
        if (ix.vertex_index < 0 || size_t(ix.vertex_index) >= nv)
          throw MeshFileError(shown + ": face " + std::to_string(face) + " (1-based): vertex index " +
                              std::to_string(ix.vertex_index + 1) + " out of range (" + std::to_string(nv) + " vertices)");
        if (all_n && size_t(ix.normal_index) >= nn)
          throw MeshFileError(shown + ": face " + std::to_string(face) + " (1-based): normal index " +
                              std::to_string(ix.normal_index + 1) + " out of range (" + std::to_string(nn) + " normals)");
        if (all_t && size_t(ix.texcoord_index) >= nt)
          throw MeshFileError(shown + ": face " + std::to_string(face) + " (1-based): texture coordinate index " +
                              std::to_string(ix.texcoord_index + 1) + " out of range (" + std::to_string(nt) + ")");
        const float* p = &a.vertices[3 * size_t(ix.vertex_index)];
        m.p.push_back(v3(p[0], p[1], p[2]));
        if (all_n) {
          const float* n = &a.normals[3 * size_t(ix.normal_index)];
          m.n.push_back(v3(n[0], n[1], n[2]));
        }
        if (all_t) {
          m.uv.push_back(a.texcoords[2 * size_t(ix.texcoord_index)]);
          m.uv.push_back(a.texcoords[2 * size_t(ix.texcoord_index) + 1]);
        }
      }
      for (unsigned k = 1; k + 1 < fv; ++k) {
        m.idx.push_back(first);
        m.idx.push_back(first + k);
        m.idx.push_back(first + k + 1);
      }
      base += fv;
    }
  }
  return m;
}

// ---- PLY ----------------------------------------------------------------
//
// Assimp 5.2 trusts a PLY file: with no end_header line it never returns
// (tests/data/fuzz_regressions/ply-no-end-header.ply), it allocates whatever an
// element or list count asks for, its line reader treats \0, \f and a lone \r
// as line ends (and then skips to the next \n), and its header tokenizer
// consumes exactly one separator after a keyword. So the whole file is checked
// here first, against the subset of PLY on which Assimp and this check agree:
//   - "ply", then "format ascii|binary_little_endian|binary_big_endian 1.0",
//     then "element NAME COUNT", "property TYPE NAME",
//     "property list COUNTTYPE TYPE NAME", "comment ..." and "obj_info ..."
//     lines (no comment right after an element line), then "end_header", all within the first 64 KiB; fields separated
//     by single spaces; lines end in \n, not \r\n (Assimp 5.2 misreads those:
//     no triangles); no control characters but tabs in comments;
//   - element counts the file size can hold (at least 2 bytes a property in
//     ASCII, the size of the scalar properties and list counts in binary);
//   - the data itself: in binary, every instance and every list inside the
//     file, no negative list count; in ASCII, one line per instance with every
//     value a number Assimp reads whole, and no list longer than its line.
constexpr size_t kPlyHeaderMax = 64 * 1024;

struct PlyType {
  const char* name;
  unsigned size;
  bool is_signed, is_float;
};
const PlyType kPlyTypes[] = {
    {"char", 1, true, false},   {"int8", 1, true, false},    {"uchar", 1, false, false},   {"uint8", 1, false, false},
    {"short", 2, true, false},  {"int16", 2, true, false},   {"ushort", 2, false, false},  {"uint16", 2, false, false},
    {"int", 4, true, false},    {"int32", 4, true, false},   {"uint", 4, false, false},    {"uint32", 4, false, false},
    {"float", 4, true, true},   {"float32", 4, true, true},  {"double", 8, true, true},    {"float64", 8, true, true},
};

const PlyType* ply_type(const std::string& s) {
  for (const PlyType& t : kPlyTypes)
    if (s == t.name) return &t;
  return nullptr;
}

struct PlyProperty {
  bool list = false;
  const PlyType* count = nullptr;  // lists only
  const PlyType* type = nullptr;
};
struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> props;
};
struct PlyHeader {
  bool ascii = true, big_endian = false;
  size_t data_begin = 0;  // byte offset of the first byte after end_header's line
  size_t lines = 0;       // header lines
  std::vector<PlyElement> elements;
};

bool all_digits(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (c < '0' || c > '9') return false;
  return true;
}

// A decimal count below 2^32 (Assimp keeps counts in 32 bits, wrapping).
bool parse_count(const std::string& s, uint64_t& out) {
  if (!all_digits(s) || s.size() > 10) return false;
  out = std::strtoull(s.c_str(), nullptr, 10);
  return out <= 0xffffffffull;
}

bool plain_name(const std::string& s) {
  if (s.empty()) return false;
  for (unsigned char c : s)
    if (c <= 0x20 || c >= 0x7f) return false;
  return true;
}

std::vector<std::string> split_spaces(const std::string& l) {
  std::vector<std::string> out;
  size_t pos = 0;
  while (true) {
    size_t sp = l.find(' ', pos);
    out.push_back(l.substr(pos, sp == std::string::npos ? std::string::npos : sp - pos));
    if (sp == std::string::npos) break;
    pos = sp + 1;
  }
  return out;
}

PlyHeader parse_ply_header(const std::string& data, const std::string& shown) {
  PlyHeader h;
  size_t pos = 0, line = 0;
  bool after_element = false;
  auto fail = [&](const std::string& what) {
    throw MeshFileError(shown + ":" + std::to_string(line) + ": " + what + " (PLY header)");
  };
  if (data.compare(0, 3, "ply") != 0) throw MeshFileError(shown + ": not a PLY file (no \"ply\" header)");
  for (;;) {
    size_t nl = data.find('\n', pos);
    if (nl == std::string::npos || nl >= kPlyHeaderMax)
      throw MeshFileError(shown + ": no end_header line in the first 64 KiB (PLY header)");
    ++line;
    std::string l = data.substr(pos, nl - pos);
    pos = nl + 1;
    const size_t sp = l.find_first_of(" \t");
    const std::string key = l.substr(0, sp);
    const bool free_text = key == "comment" || key == "obj_info";
    for (unsigned char c : l)
      if ((c < 0x20 && !(c == '\t' && free_text)) || c == 0x7f) {
        char hex[8];
        std::snprintf(hex, sizeof hex, "0x%02x", unsigned(c));
        fail(std::string("control character ") + hex + " in a header line");
      }
    if (line == 1) {
      if (l != "ply") fail("the first line must be \"ply\"");
      continue;
    }
    if (line == 2) {
      if (l == "format ascii 1.0") h.ascii = true;
      else if (l == "format binary_little_endian 1.0") h.ascii = false;
      else if (l == "format binary_big_endian 1.0") h.ascii = false, h.big_endian = true;
      else fail("expected \"format ascii 1.0\", \"format binary_little_endian 1.0\" or \"format binary_big_endian 1.0\"");
      continue;
    }
    if (free_text) {
      // Assimp 5.2 loses the properties of an element whose line is followed
      // by a comment (its data would then be read as the next element's).
      if (after_element) fail(key + " right after an element line (Assimp would drop the element's properties)");
      if (h.elements.empty() && key == "comment" && sp != std::string::npos) {
        // Assimp reads a comment before the first element as an element
        // ("comment vertex 8" declares 8 vertices), so those are refused.
        size_t b = l.find_first_not_of(" \t", sp);
        std::string word = b == std::string::npos ? "" : l.substr(b, l.find_first_of(" \t", b) - b);
        if (!word.empty() && ((word[0] >= '0' && word[0] <= '9') || word == "vertex" || word == "face" ||
                              word == "tristrips" || word == "edge" || word == "material" || word == "TextureFile"))
          fail("a comment before the first element must not begin with a number or an element name (\"" + word + "\")");
      }
      if (key == "obj_info" && !h.elements.empty())
        fail("obj_info after the first element (Assimp would drop the properties after it)");
      continue;
    }
    std::vector<std::string> t = split_spaces(l);
    after_element = t[0] == "element";
    for (const std::string& w : t)
      if (w.empty()) fail("header fields must be separated by single spaces: \"" + l + "\"");
    if (t[0] == "element") {
      if (t.size() != 3) fail("expected \"element NAME COUNT\": \"" + l + "\"");
      if (!plain_name(t[1]) || t[1] == "TextureFile") fail("bad element name \"" + t[1] + "\"");
      for (const PlyElement& e : h.elements)
        if (e.name == t[1]) fail("element \"" + t[1] + "\" declared twice");
      PlyElement e;
      e.name = t[1];
      if (!parse_count(t[2], e.count)) fail("element count \"" + t[2] + "\" is not an integer in [0, 2^32)");
      h.elements.push_back(e);
    } else if (t[0] == "property") {
      if (h.elements.empty()) fail("property before the first element");
      PlyProperty p;
      if (t.size() == 3) {
        p.type = ply_type(t[1]);
        if (!p.type) fail("unknown property type \"" + t[1] + "\"");
        if (!plain_name(t[2])) fail("bad property name");
      } else if (t.size() == 5 && t[1] == "list") {
        p.list = true;
        p.count = ply_type(t[2]);
        p.type = ply_type(t[3]);
        if (!p.count || p.count->is_float) fail("list count type \"" + t[2] + "\" is not an integer type");
        if (!p.type) fail("unknown property type \"" + t[3] + "\"");
        if (!plain_name(t[4])) fail("bad property name");
      } else {
        fail("expected \"property TYPE NAME\" or \"property list COUNTTYPE TYPE NAME\": \"" + l + "\"");
      }
      h.elements.back().props.push_back(p);
    } else if (t[0] == "end_header") {
      if (t.size() != 1) fail("expected \"end_header\"");
      break;
    } else {
      fail("unknown header line \"" + l.substr(0, 40) + "\"");
    }
  }
  h.data_begin = pos;
  h.lines = line;
  // Plausible counts: every instance needs bytes of the file.
  size_t left = data.size() - pos;
  for (const PlyElement& e : h.elements) {
    if (e.count == 0) continue;
    if (e.props.empty())
      throw MeshFileError(shown + ": element \"" + e.name + "\" has " + std::to_string(e.count) +
                          " instances but no properties (PLY header)");
    size_t min = 0;
    for (const PlyProperty& p : e.props) min += h.ascii ? 2 : (p.list ? p.count->size : p.type->size);
    if (e.count > left / min)
      throw MeshFileError(shown + ": element \"" + e.name + "\" declares " + std::to_string(e.count) +
                          " instances of at least " + std::to_string(min) + " bytes, more than the " +
                          std::to_string(data.size() - pos) + " bytes after the header can hold (PLY header)");
    left -= size_t(e.count) * min;
  }
  return h;
}

uint64_t read_uint(const std::string& d, size_t off, unsigned size, bool big_endian) {
  uint64_t v = 0;
  for (unsigned k = 0; k < size; ++k) {
    unsigned char b = (unsigned char)d[off + (big_endian ? k : size - 1 - k)];
    v = (v << 8) | b;
  }
  return v;
}

void check_ply_binary(const std::string& d, const PlyHeader& h, const std::string& shown) {
  size_t off = h.data_begin;
  for (const PlyElement& e : h.elements) {
    for (uint64_t i = 0; i < e.count; ++i) {
      auto where = [&] { return shown + ": element \"" + e.name + "\" " + std::to_string(i) + " (0-based)"; };
      for (const PlyProperty& p : e.props) {
        if (!p.list) {
          if (d.size() - off < p.type->size) throw MeshFileError(where() + ": the file ends inside it (truncated PLY data)");
          off += p.type->size;
          continue;
        }
        if (d.size() - off < p.count->size) throw MeshFileError(where() + ": the file ends inside it (truncated PLY data)");
        uint64_t n = read_uint(d, off, p.count->size, h.big_endian);
        off += p.count->size;
        if (p.count->is_signed && (n >> (8 * p.count->size - 1)) != 0)
          throw MeshFileError(where() + ": negative list length");
        if (n > (d.size() - off) / p.type->size)
          throw MeshFileError(where() + ": a list of " + std::to_string(n) + " values, more than the rest of the file holds");
        off += size_t(n) * p.type->size;
      }
    }
  }
}

// Whether Assimp's ASCII reader (strtoul10, strtol10, fast_atoreal_move)
// consumes all of `s` as a value of type t. A value it reads only in part
// would shift every later value of the line, and a list count so shifted can
// be any number.
bool ascii_value_ok(const std::string& s, const PlyType& t) {
  size_t i = 0;
  if (!t.is_float) {
    if (t.is_signed && i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    return all_digits(s.substr(i));
  }
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
  std::string rest = s.substr(i);
  for (char& c : rest) c = char(std::tolower((unsigned char)c));
  if (rest == "nan" || rest == "inf" || rest == "infinity") return true;
  auto digits = [&](size_t max) {
    size_t b = i;
    while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i;
    return i > b && i - b <= max;
  };
  if (i < s.size() && s[i] == '.') {
    ++i;
    if (!digits(SIZE_MAX)) return false;
  } else {
    if (!digits(19)) return false;  // strtoul10_64 gives up, unmoved, past 2^64
    if (i < s.size() && s[i] == '.') {
      ++i;
      while (i < s.size() && s[i] >= '0' && s[i] <= '9') ++i;
    }
  }
  if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
    ++i;
    if (i < s.size() && (s[i] == '+' || s[i] == '-')) ++i;
    if (!digits(19)) return false;
  }
  return i == s.size();
}

void check_ply_ascii(const std::string& d, const PlyHeader& h, const std::string& shown) {
  for (size_t k = h.data_begin; k < d.size(); ++k) {
    unsigned char c = (unsigned char)d[k];
    if (c < 0x20 && c != '\t' && c != '\n') {
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02x", unsigned(c));
      throw MeshFileError(shown + ": control character " + hex + " at byte " + std::to_string(k) + " of an ASCII PLY");
    }
  }
  size_t pos = h.data_begin, line = h.lines;
  std::vector<std::string> tok;
  for (const PlyElement& e : h.elements) {
    for (uint64_t i = 0; i < e.count; ++i) {
      ++line;
      auto where = [&] {
        return shown + ":" + std::to_string(line) + ": element \"" + e.name + "\" " + std::to_string(i) + " (0-based)";
      };
      if (pos >= d.size()) throw MeshFileError(where() + ": the file ends before it (truncated PLY data)");
      size_t nl = d.find('\n', pos);
      if (nl == std::string::npos) nl = d.size();
      tok.clear();
      for (size_t b = pos; b < nl;) {
        while (b < nl && (d[b] == ' ' || d[b] == '\t')) ++b;
        size_t en = b;
        while (en < nl && d[en] != ' ' && d[en] != '\t') ++en;
        if (en > b) tok.push_back(d.substr(b, en - b));
        b = en;
      }
      pos = nl + 1;
      size_t k = 0;
      for (const PlyProperty& p : e.props) {
        uint64_t n = 1;
        if (p.list) {
          if (k >= tok.size()) throw MeshFileError(where() + ": too few values on the line");
          if (!parse_count(tok[k], n))
            throw MeshFileError(where() + ": list length \"" + tok[k] + "\" is not an integer in [0, 2^32)");
          ++k;
        }
        if (n > tok.size() - k) throw MeshFileError(where() + ": too few values on the line");
        for (uint64_t j = 0; j < n; ++j, ++k)
          if (!ascii_value_ok(tok[k], *p.type))
            throw MeshFileError(where() + ": \"" + tok[k] + "\" is not a " + p.type->name + " value");
      }
    }
  }
}

TriMesh load_ply(const std::string& path, const std::string& shown, size_t max_triangles) {
  {
    const std::string data = read_file(path, shown);
    const PlyHeader h = parse_ply_header(data, shown);
    if (h.ascii) check_ply_ascii(data, h, shown);
    else check_ply_binary(data, h, shown);
  }
  Assimp::Importer importer;
  // No post-processing: fans are made below, so face numbers are the file's.
  const aiScene* scene = importer.ReadFile(path, 0);
  if (!scene) throw MeshFileError(shown + ": " + importer.GetErrorString());
  TriMesh m;
  size_t tris = 0;
  for (unsigned mi = 0; mi < scene->mNumMeshes; ++mi) {
    const aiMesh* am = scene->mMeshes[mi];
    for (unsigned f = 0; f < am->mNumFaces; ++f) tris += am->mFaces[f].mNumIndices >= 3 ? am->mFaces[f].mNumIndices - 2 : 0;
  }
  if (tris > max_triangles)
    throw MeshFileError(shown + ": " + std::to_string(tris) + " triangles, more than the scene's limit");
  bool all_n = scene->mNumMeshes > 0, all_t = scene->mNumMeshes > 0;
  for (unsigned mi = 0; mi < scene->mNumMeshes; ++mi) {
    all_n = all_n && scene->mMeshes[mi]->mNormals != nullptr;
    all_t = all_t && scene->mMeshes[mi]->mTextureCoords[0] != nullptr;
  }
  size_t face_base = 0;
  for (unsigned mi = 0; mi < scene->mNumMeshes; ++mi) {
    const aiMesh* am = scene->mMeshes[mi];
    const uint32_t vbase = uint32_t(m.p.size());
    for (unsigned i = 0; i < am->mNumVertices; ++i) {
      const aiVector3D& p = am->mVertices[i];
      if (!finite_float(p.x) || !finite_float(p.y) || !finite_float(p.z))
        throw MeshFileError(shown + ": vertex " + std::to_string(vbase + i) + " (0-based) is not finite: (" +
                            std::to_string(p.x) + ", " + std::to_string(p.y) + ", " + std::to_string(p.z) + ")");
      m.p.push_back(v3(p.x, p.y, p.z));
      if (all_n) {
        const aiVector3D& n = am->mNormals[i];
        if (!finite_float(n.x) || !finite_float(n.y) || !finite_float(n.z))
          throw MeshFileError(shown + ": normal of vertex " + std::to_string(vbase + i) + " (0-based) is not finite");
        m.n.push_back(v3(n.x, n.y, n.z));
      }
      if (all_t) {
        const aiVector3D& t = am->mTextureCoords[0][i];
        if (!finite_float(t.x) || !finite_float(t.y))
          throw MeshFileError(shown + ": texture coordinate of vertex " + std::to_string(vbase + i) + " (0-based) is not finite");
        m.uv.push_back(t.x);
        m.uv.push_back(t.y);
      }
    }
    for (unsigned f = 0; f < am->mNumFaces; ++f) {
      const aiFace& af = am->mFaces[f];
      for (unsigned k = 0; k < af.mNumIndices; ++k) {
        if (af.mIndices[k] >= am->mNumVertices)
          throw MeshFileError(shown + ": face " + std::to_string(face_base + f) + " (0-based): vertex index " +
                              std::to_string(af.mIndices[k]) + " out of range (" + std::to_string(am->mNumVertices) +
                              " vertices)");
      }
      for (unsigned k = 1; k + 1 < af.mNumIndices; ++k) {
        m.idx.push_back(vbase + af.mIndices[0]);
        m.idx.push_back(vbase + af.mIndices[k]);
        m.idx.push_back(vbase + af.mIndices[k + 1]);
      }
    }
    face_base += am->mNumFaces;
  }
  return m;
}

}  // namespace

TriMesh load_mesh_file(const std::string& path, const std::string& shown, size_t max_triangles) {
  std::string ext = lower_ext(path);
  TriMesh m;
  if (ext == "obj") m = load_obj(path, shown, max_triangles);
  else if (ext == "ply") m = load_ply(path, shown, max_triangles);
  else throw MeshFileError(shown + ": unsupported mesh format \"." + ext + "\" (expected .obj or .ply)");
  if (m.idx.empty()) throw MeshFileError(shown + ": the mesh has no triangles");
  return m;
}

}  // namespace quasar
