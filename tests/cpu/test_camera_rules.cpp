// The camera-rule table (kernels/shared/camera_rules.h) against method.md
// section 3: first, camera_rule against the section's two tables as data,
// parsed from a verbatim copy of the section (tests/data/camera_rules.md;
// compared with ../shared/method.md where that file is present), for BDD
// 0..4 and both variants; then the rules driven as a walk over random finite
// operators (as in ../shared/tools/check_camera_rules.py) must reproduce the
// exact solution L = F (1 - T F)^-1 E0 for BDD 0..4.
#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "kernels/shared/bsdf.h"
#include "kernels/shared/camera_rules.h"

namespace {

// ---- The tables of method.md section 3, as data ----------------------------

std::string read_text(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot read");
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

std::string trim(const std::string& s) {
  size_t a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

// The `code spans` of a cell, in order.
std::vector<std::string> code_spans(const std::string& s) {
  std::vector<std::string> out;
  for (size_t a = s.find('`'); a != std::string::npos; a = s.find('`', a + 1)) {
    size_t b = s.find('`', a + 1);
    if (b == std::string::npos) throw std::runtime_error("unbalanced ` in: " + s);
    out.push_back(s.substr(a + 1, b - a - 1));
    a = b;
  }
  return out;
}

std::vector<std::string> tokens(const std::string& s) {
  std::vector<std::string> t;
  for (size_t i = 0; i < s.size();) {
    if (std::isspace((unsigned char)s[i])) {
      ++i;
    } else if (std::isalnum((unsigned char)s[i])) {
      size_t j = i;
      while (j < s.size() && std::isalnum((unsigned char)s[j])) ++j;
      t.push_back(s.substr(i, j - i));
      i = j;
    } else if (s.compare(i, 2, "==") == 0 || s.compare(i, 2, "<=") == 0) {
      t.push_back(s.substr(i, 2));
      i += 2;
    } else {
      t.push_back(std::string(1, s[i]));
      ++i;
    }
  }
  return t;
}

struct State {
  int bdd, first, nd;
};

// A chained comparison over nd, BDD and integers ("0 < nd < BDD", "nd == BDD").
bool eval_comparison(const std::string& expr, const State& st) {
  std::vector<std::string> t = tokens(expr);
  auto value = [&](const std::string& x) -> int {
    if (x == "nd") return st.nd;
    if (x == "BDD") return st.bdd;
    if (!x.empty() && std::isdigit((unsigned char)x[0])) return std::stoi(x);
    throw std::runtime_error("unknown operand '" + x + "' in condition `" + expr + "`");
  };
  if (t.size() < 3 || t.size() % 2 == 0) throw std::runtime_error("cannot read condition `" + expr + "`");
  bool ok = true;
  for (size_t i = 1; i + 1 < t.size(); i += 2) {
    int a = value(t[i - 1]), b = value(t[i + 1]);
    if (t[i] == "<") ok = ok && a < b;
    else if (t[i] == "<=") ok = ok && a <= b;
    else if (t[i] == "==") ok = ok && a == b;
    else throw std::runtime_error("unknown operator '" + t[i] + "' in condition `" + expr + "`");
  }
  return ok;
}

// A row's "vertex" cell: "first vertex (`first`)", "later, `nd < BDD`", "`0 < nd < BDD`".
bool row_applies(const std::string& cell, const State& st) {
  bool ok = true;
  if (cell.find("first vertex") != std::string::npos) ok = ok && st.first;
  if (cell.rfind("later", 0) == 0) ok = ok && !st.first;
  for (const std::string& c : code_spans(cell)) {
    if (c == "first") ok = ok && st.first;
    else ok = ok && eval_comparison(c, st);
  }
  return ok;
}

// An "adds" expression: a sum of terms "Op component" or "Op (c + c ...)",
// Op in F (the full non-specular scatterer), Fd; E = E0 + Eqc + Ed.
// Sets rule[0..2] (E0, Eqc, Ed) to RULE_FULL / RULE_FD.
void add_terms(const std::string& expr, int rule[3]) {
  std::vector<std::string> t = tokens(expr);
  size_t i = 0;
  auto component = [&](const std::string& c, int r) {
    std::vector<int> idx = c == "E0" ? std::vector<int>{0}
                           : c == "Eqc" ? std::vector<int>{1}
                           : c == "Ed"  ? std::vector<int>{2}
                           : c == "E"   ? std::vector<int>{0, 1, 2}
                                        : std::vector<int>{};
    if (idx.empty()) throw std::runtime_error("unknown component '" + c + "' in `" + expr + "`");
    for (int k : idx) {
      if (rule[k] != RULE_NONE) throw std::runtime_error("component given twice in `" + expr + "`");
      rule[k] = r;
    }
  };
  while (i < t.size()) {
    const std::string op = t[i++];
    int r = op == "F" ? RULE_FULL : op == "Fd" ? RULE_FD : -1;
    if (r < 0) throw std::runtime_error("unknown scatterer '" + op + "' in `" + expr + "`");
    if (i < t.size() && t[i] == "(") {
      ++i;
      for (;;) {
        if (i >= t.size()) throw std::runtime_error("unclosed ( in `" + expr + "`");
        component(t[i++], r);
        if (i < t.size() && t[i] == "+") {
          ++i;
          continue;
        }
        if (i < t.size() && t[i] == ")") {
          ++i;
          break;
        }
        throw std::runtime_error("cannot read `" + expr + "`");
      }
    } else if (i < t.size()) {
      component(t[i++], r);
    } else {
      throw std::runtime_error("a scatterer without a component in `" + expr + "`");
    }
    if (i < t.size()) {
      if (t[i] != "+") throw std::runtime_error("cannot read `" + expr + "`");
      ++i;
    }
  }
}

// A row's "adds" cell: clauses separated by ';'. A clause is one expression,
// or several equal ones joined by '=' (each is read and must agree), and
// "plus `...` if <condition>" adds its terms only where the condition holds.
VertexRule row_rule(const std::string& cell, const State& st) {
  int rule[3] = {RULE_NONE, RULE_NONE, RULE_NONE};
  std::stringstream in(cell);
  for (std::string clause; std::getline(in, clause, ';');) {
    clause = trim(clause);
    std::vector<std::string> spans = code_spans(clause);
    if (spans.empty()) throw std::runtime_error("no expression in: " + clause);
    size_t cond = clause.find(" if ");
    if (cond != std::string::npos && !eval_comparison(clause.substr(cond + 4), st)) continue;
    int first[3] = {RULE_NONE, RULE_NONE, RULE_NONE};
    add_terms(spans[0], first);
    for (size_t k = 1; k < spans.size(); ++k) {
      int other[3] = {RULE_NONE, RULE_NONE, RULE_NONE};
      add_terms(spans[k], other);
      for (int c = 0; c < 3; ++c)
        if (other[c] != first[c]) throw std::runtime_error("`" + spans[0] + "` and `" + spans[k] + "` differ");
    }
    for (int c = 0; c < 3; ++c) {
      if (first[c] == RULE_NONE) continue;
      if (rule[c] != RULE_NONE) throw std::runtime_error("a component added twice in: " + cell);
      rule[c] = first[c];
    }
  }
  return VertexRule{rule[0], rule[1], rule[2]};
}

struct Row {
  std::string vertex, adds;
};

// The rows of the markdown table that follows the line starting with `title`.
std::vector<Row> table_rows(const std::vector<std::string>& lines, const std::string& title) {
  size_t i = 0;
  while (i < lines.size() && lines[i].rfind(title, 0) != 0) ++i;
  if (i == lines.size()) throw std::runtime_error("no line starting with \"" + title + "\"");
  while (i < lines.size() && lines[i].rfind("|", 0) != 0) ++i;
  std::vector<Row> rows;
  for (i += 2; i < lines.size() && lines[i].rfind("|", 0) == 0; ++i) {  // after the header and | --- |
    std::vector<std::string> cells;
    std::stringstream in(lines[i].substr(1));
    for (std::string c; std::getline(in, c, '|');) cells.push_back(trim(c));
    while (!cells.empty() && cells.back().empty()) cells.pop_back();
    if (cells.size() != 2) throw std::runtime_error("a row without two cells: " + lines[i]);
    rows.push_back({cells[0], cells[1]});
  }
  if (rows.empty()) throw std::runtime_error("no rows under \"" + title + "\"");
  return rows;
}

// The rule the table gives for a state: the first row that applies.
VertexRule table_rule(const std::vector<Row>& rows, const State& st, std::string* row_text) {
  for (const Row& r : rows)
    if (row_applies(r.vertex, st)) {
      *row_text = r.vertex;
      return row_rule(r.adds, st);
    }
  throw std::runtime_error("no row applies to bdd " + std::to_string(st.bdd) + ", first " +
                           std::to_string(st.first) + ", nd " + std::to_string(st.nd));
}

const std::string kTableCopy = std::string(QUASAR_SOURCE_DIR) + "/tests/data/camera_rules.md";

// The section of the copy, without its leading <!-- ... --> comment.
std::string copied_section() {
  std::string t = read_text(kTableCopy);
  size_t end = t.find("-->");
  if (t.rfind("<!--", 0) == 0 && end != std::string::npos) t = t.substr(t.find('\n', end) + 1);
  return t;
}

TEST(CameraRules, MatchMethodTables) {
  const std::vector<std::string> lines = split_lines(copied_section());
  int checked = 0;
  for (int variant : {VARIANT_MAIN, VARIANT_ALT}) {
    std::vector<Row> rows = table_rows(lines, variant == VARIANT_MAIN ? "Main variant" : "Alternative variant");
    for (int bdd = 0; bdd <= 4; ++bdd)
      for (int first = 0; first <= 1; ++first)
        for (int nd = 0; nd <= bdd; ++nd) {
          if (first && nd != 0) continue;  // the first vertex has no diffuse scattering before it
          State st{bdd, first, nd};
          std::string row;
          VertexRule want = table_rule(rows, st, &row);
          VertexRule got = camera_rule(variant, bdd, first, nd);
          std::string where = std::string(variant == VARIANT_MAIN ? "main" : "alt") + " bdd " +
                              std::to_string(bdd) + " first " + std::to_string(first) + " nd " +
                              std::to_string(nd) + " (row \"" + row + "\")";
          EXPECT_EQ(got.e0, want.e0) << "E0, " << where;
          EXPECT_EQ(got.eqc, want.eqc) << "Eqc, " << where;
          EXPECT_EQ(got.ed, want.ed) << "Ed, " << where;
          ++checked;
        }
  }
  std::printf("camera rules: %d states checked against %s\n", checked, kTableCopy.c_str());
  EXPECT_EQ(checked, 2 * (5 + 15));  // per variant: first (5 BDDs) + later (nd 0..bdd: 15)
}

// The copy is method.md's section 3, as long as method.md is beside the repository.
TEST(CameraRules, TableCopyIsMethodSection3) {
  const std::string method = std::string(QUASAR_SOURCE_DIR) + "/../shared/method.md";
  if (!std::ifstream(method).good()) GTEST_SKIP() << method << " is not present (CI): the copy is not compared";
  std::string text = read_text(method);
  size_t a = text.find("## 3. "), b = text.find("\n## 4. ");
  ASSERT_NE(a, std::string::npos);
  ASSERT_NE(b, std::string::npos);
  EXPECT_EQ(text.substr(a, b + 1 - a), copied_section())
      << kTableCopy << " differs from section 3 of " << method << ": copy the section again";
}

TEST(CameraRules, QuasiSpecularPartNeverMeetsEd) {
  for (int variant : {VARIANT_MAIN, VARIANT_ALT})
    for (int bdd = 0; bdd <= 8; ++bdd)
      for (int first = 0; first <= 1; ++first)
        for (int nd = 0; nd <= bdd; ++nd) EXPECT_NE(camera_rule(variant, bdd, first, nd).ed, RULE_FULL);
}

TEST(CameraRules, PartsSelection) {
  EXPECT_EQ(rule_parts(RULE_FULL, PART_DIFFUSE, PART_LOBE), PART_DIFFUSE | PART_LOBE);
  EXPECT_EQ(rule_parts(RULE_FD, PART_DIFFUSE, PART_LOBE), PART_DIFFUSE);
  EXPECT_EQ(rule_parts(RULE_NONE, PART_DIFFUSE, PART_LOBE), 0);
}

// ---- The walk over random operators ----------------------------------------

using Mat = std::vector<std::vector<double>>;
using Vec = std::vector<double>;
constexpr int kN = 7;

Mat zeros() { return Mat(kN, Vec(kN, 0.0)); }
Mat eye() {
  Mat m = zeros();
  for (int i = 0; i < kN; ++i) m[i][i] = 1.0;
  return m;
}
Mat mul(const Mat& a, const Mat& b) {
  Mat c = zeros();
  for (int i = 0; i < kN; ++i)
    for (int k = 0; k < kN; ++k)
      for (int j = 0; j < kN; ++j) c[i][j] += a[i][k] * b[k][j];
  return c;
}
Vec mul(const Mat& a, const Vec& v) {
  Vec r(kN, 0.0);
  for (int i = 0; i < kN; ++i)
    for (int j = 0; j < kN; ++j) r[i] += a[i][j] * v[j];
  return r;
}
Mat add(const Mat& a, const Mat& b) {
  Mat c = a;
  for (int i = 0; i < kN; ++i)
    for (int j = 0; j < kN; ++j) c[i][j] += b[i][j];
  return c;
}
Vec addv(const Vec& a, const Vec& b) {
  Vec c = a;
  for (int i = 0; i < kN; ++i) c[i] += b[i];
  return c;
}
// Solves (I - A) x = b by Gaussian elimination with partial pivoting.
Vec solve_one_minus(const Mat& A, Vec b) {
  Mat m = eye();
  for (int i = 0; i < kN; ++i)
    for (int j = 0; j < kN; ++j) m[i][j] -= A[i][j];
  for (int c = 0; c < kN; ++c) {
    int p = c;
    for (int r = c + 1; r < kN; ++r)
      if (std::fabs(m[r][c]) > std::fabs(m[p][c])) p = r;
    std::swap(m[c], m[p]);
    std::swap(b[c], b[p]);
    for (int r = c + 1; r < kN; ++r) {
      double f = m[r][c] / m[c][c];
      for (int k = c; k < kN; ++k) m[r][k] -= f * m[c][k];
      b[r] -= f * b[c];
    }
  }
  Vec x(kN);
  for (int r = kN - 1; r >= 0; --r) {
    double s = b[r];
    for (int k = r + 1; k < kN; ++k) s -= m[r][k] * x[k];
    x[r] = s / m[r][r];
  }
  return x;
}
// A random non-negative operator with row sums `scale` (spectral radius <= scale).
Mat rand_op(std::mt19937& g, double scale) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Mat m = zeros();
  for (int i = 0; i < kN; ++i) {
    double s = 0;
    for (int j = 0; j < kN; ++j) s += (m[i][j] = u(g));
    for (int j = 0; j < kN; ++j) m[i][j] *= scale / s;
  }
  return m;
}

TEST(CameraRules, WalkReproducesExactSolution) {
  std::mt19937 g(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  double worst = 0.0;
  for (int trial = 0; trial < 10; ++trial) {
    Mat T = rand_op(g, 0.95), Fd = rand_op(g, 0.1 + 0.5 * u(g)), Fs = rand_op(g, 0.1 + 0.3 * u(g));
    Mat F = add(Fd, Fs);
    Vec E0(kN);
    for (double& x : E0) x = u(g);
    Vec E = solve_one_minus(mul(T, F), E0);                  // E = T F E + E0
    Vec Eqc = solve_one_minus(mul(T, Fs), mul(mul(T, Fs), E0));  // (1 - T Fs)^-1 T Fs E0
    Vec Ed(kN);
    for (int i = 0; i < kN; ++i) Ed[i] = E[i] - E0[i] - Eqc[i];
    Vec exact = mul(F, E);
    double norm = 0;
    for (double x : exact) norm = std::max(norm, std::fabs(x));
    for (int variant : {VARIANT_MAIN, VARIANT_ALT}) {
      for (int bdd = 0; bdd <= 4; ++bdd) {
        // State: (first, nd) -> operator from the pixel to the vertex.
        std::map<std::pair<int, int>, Mat> states;
        states[{1, 0}] = eye();
        Vec L(kN, 0.0);
        auto part = [&](int rule) { return rule == RULE_FULL ? F : (rule == RULE_FD ? Fd : zeros()); };
        for (int step = 0; step < 300 && !states.empty(); ++step) {
          std::map<std::pair<int, int>, Mat> next;
          for (auto& [key, A] : states) {
            VertexRule r = camera_rule(variant, bdd, key.first, key.second);
            Vec c = addv(addv(mul(part(r.e0), E0), mul(part(r.eqc), Eqc)), mul(part(r.ed), Ed));
            L = addv(L, mul(A, c));
            // Fs keeps nd; Fd spends one; nd > bdd ends the path.
            std::pair<int, int> ks{0, key.second}, kd{0, key.second + 1};
            Mat as = mul(A, mul(Fs, T)), ad = mul(A, mul(Fd, T));
            next[ks] = next.count(ks) ? add(next[ks], as) : as;
            if (kd.second <= bdd) next[kd] = next.count(kd) ? add(next[kd], ad) : ad;
          }
          states.swap(next);
        }
        double err = 0;
        for (int i = 0; i < kN; ++i) err = std::max(err, std::fabs(L[i] - exact[i]) / norm);
        worst = std::max(worst, err);
        EXPECT_LT(err, 1e-9) << "variant " << variant << " bdd " << bdd << " trial " << trial;
      }
    }
  }
  std::printf("camera rules: worst relative error %.2e\n", worst);
}

}  // namespace
