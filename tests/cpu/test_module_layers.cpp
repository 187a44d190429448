// The host's modules (host/<module>/) use one another one way only
// (README "Layout"): no module includes, directly or through others, a
// module that includes it. Reads the #include lines of the sources.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <string>
#include <vector>

namespace {
namespace fs = std::filesystem;

using Graph = std::map<std::string, std::set<std::string>>;

// module -> the host modules its files include ("render/film.h" -> render).
Graph include_graph(const fs::path& host) {
  Graph g;
  const std::regex inc("^\\s*#\\s*include\\s+\"([a-z_]+)/[^\"]+\"");
  for (const auto& dir : fs::directory_iterator(host)) {
    if (!dir.is_directory()) continue;
    const std::string mod = dir.path().filename().string();
    g[mod];
    for (const auto& f : fs::directory_iterator(dir.path())) {
      std::ifstream in(f.path());
      std::string line;
      std::smatch m;
      while (std::getline(in, line))
        if (std::regex_search(line, m, inc) && m[1] != mod && fs::is_directory(host / m[1].str()))
          g[mod].insert(m[1]);
    }
  }
  return g;
}

// A cycle through the graph as "a -> b -> a", or "" when there is none.
std::string find_cycle(const Graph& g) {
  std::map<std::string, int> state;  // 0 unseen, 1 on the path, 2 done
  std::vector<std::string> path;
  std::string cycle;
  std::function<bool(const std::string&)> visit = [&](const std::string& m) {
    state[m] = 1;
    path.push_back(m);
    for (const std::string& n : g.at(m)) {
      if (state[n] == 1) {
        auto it = std::find(path.begin(), path.end(), n);
        for (; it != path.end(); ++it) cycle += *it + " -> ";
        cycle += n;
        return true;
      }
      if (state[n] == 0 && visit(n)) return true;
    }
    path.pop_back();
    state[m] = 2;
    return false;
  };
  for (const auto& [m, deps] : g)
    if (state[m] == 0 && visit(m)) return cycle;
  return "";
}

TEST(ModuleLayers, HostModulesIncludeOneWay) {
  const fs::path host = fs::path(QUASAR_SOURCE_DIR) / "host";
  Graph g = include_graph(host);
  ASSERT_GE(g.size(), 8u) << "read too few modules under " << host;
  ASSERT_TRUE(g.count("render") && g["render"].count("photon")) << "the reader misses includes";
  EXPECT_EQ(find_cycle(g), "");
}

TEST(ModuleLayers, FindsACycle) {
  Graph g = {{"a", {"b"}}, {"b", {"c"}}, {"c", {"a"}}, {"d", {"a"}}};
  EXPECT_EQ(find_cycle(g), "a -> b -> c -> a");
  g["c"].clear();
  EXPECT_EQ(find_cycle(g), "");
}

}  // namespace
