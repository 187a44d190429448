// kernels/shared/layout_fields.h lists every struct of kernels/shared/types.h
// and every field but the padding, in declaration order: the host/device
// layout test (tests/device/test_layout.cpp) compares only what the list
// names, so a field added to types.h and forgotten here would go unchecked.
// The structs and fields are read from types.h itself.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "kernels/shared/types.h"
#include "kernels/shared/layout_fields.h"

namespace quasar {
namespace {

std::string read_text(const std::string& path) {
  std::ifstream f(path);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// "T" for a size entry, "T.f" for a field, in the order of types.h.
std::vector<std::string> fields_of_types_h(const std::string& text) {
  std::string s = std::regex_replace(text, std::regex(R"(/\*[\s\S]*?\*/)"), " ");
  s = std::regex_replace(s, std::regex(R"(//[^\n]*)"), " ");
  std::vector<std::string> out;
  std::regex strct(R"(typedef\s+struct\s*\{([^}]*)\}\s*(\w+)\s*;)");
  for (std::sregex_iterator it(s.begin(), s.end(), strct), end; it != end; ++it) {
    const std::string body = (*it)[1], name = (*it)[2];
    out.push_back(name);
    std::stringstream decls(body);
    std::string decl;
    while (std::getline(decls, decl, ';')) {
      // "type a[3], b" -> a, b (the first word is the type)
      std::smatch m;
      if (!std::regex_search(decl, m, std::regex(R"(^\s*\w+\s+([\s\S]*\S)\s*$)"))) continue;
      std::stringstream names(m[1].str());
      std::string n;
      while (std::getline(names, n, ',')) {
        std::smatch id;
        if (!std::regex_search(n, id, std::regex(R"(\w+)"))) continue;
        if (id[0].str().rfind("pad", 0) == 0) continue;
        out.push_back(name + "." + id[0].str());
      }
    }
  }
  return out;
}

std::vector<std::string> listed() {
  std::vector<std::string> v;
#define QL_SIZE(T) v.push_back(#T);
#define QL_FIELD(T, f) v.push_back(std::string(#T) + "." + #f);
  QUASAR_LAYOUT_FIELDS
#undef QL_SIZE
#undef QL_FIELD
  return v;
}

TEST(LayoutFields, ListsEveryStructAndFieldOfTypesH) {
  const std::string text = read_text(std::string(QUASAR_SOURCE_DIR) + "/kernels/shared/types.h");
  ASSERT_FALSE(text.empty()) << QUASAR_SOURCE_DIR "/kernels/shared/types.h: cannot read";
  const std::vector<std::string> want = fields_of_types_h(text), got = listed();
  // The parser itself must see the structs (a broken regex would find none).
  ASSERT_GE(want.size(), 80u) << "parsed only " << want.size() << " entries from types.h";
  for (const char* must : {"BvhNode", "RenderParams.tag_start", "Photon.nrm", "Material.qs_mask"})
    EXPECT_NE(std::find(want.begin(), want.end(), must), want.end()) << "parser missed " << must;
  for (const std::string& w : want)
    EXPECT_NE(std::find(got.begin(), got.end(), w), got.end())
        << w << " (kernels/shared/types.h) is missing from kernels/shared/layout_fields.h";
  for (const std::string& g : got)
    EXPECT_NE(std::find(want.begin(), want.end(), g), want.end())
        << g << " in layout_fields.h is not a struct or non-padding field of types.h";
  EXPECT_EQ(got, want) << "layout_fields.h should follow the declaration order of types.h";
}

}  // namespace
}  // namespace quasar
