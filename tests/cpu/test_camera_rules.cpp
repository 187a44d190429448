// The camera-rule table (kernels/shared/camera_rules.h) against method.md
// section 3: first, the table written out for BDD 0..3 and both variants;
// then the rules driven as a walk over random finite operators (as in
// ../shared/tools/check_camera_rules.py) must reproduce the exact solution
// L = F (1 - T F)^-1 E0 for BDD 0..4.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <vector>

#include "kernels/shared/bsdf.h"
#include "kernels/shared/camera_rules.h"

namespace {

struct Expect {
  int e0, eqc, ed;
};

// method.md section 3, written independently of the implementation.
Expect table(int variant, int bdd, bool first, int nd) {
  if (variant == VARIANT_MAIN) {
    if (first) return {RULE_FULL, RULE_FULL, bdd == 0 ? RULE_FD : RULE_NONE};
    if (nd < bdd) return {RULE_FD, RULE_FD, RULE_NONE};
    return {RULE_FD, RULE_FD, RULE_FD};
  }
  if (nd == 0) return {RULE_FULL, RULE_FD, bdd == 0 ? RULE_FD : RULE_NONE};
  if (nd < bdd) return {RULE_FD, RULE_FD, RULE_NONE};
  return {RULE_FD, RULE_FD, RULE_FD};
}

TEST(CameraRules, TableForBdd0To3) {
  for (int variant : {VARIANT_MAIN, VARIANT_ALT})
    for (int bdd = 0; bdd <= 3; ++bdd)
      for (int first = 0; first <= 1; ++first)
        for (int nd = 0; nd <= bdd; ++nd) {
          if (first && nd != 0) continue;  // the first vertex has no diffuse scattering before it
          VertexRule r = camera_rule(variant, bdd, first, nd);
          Expect e = table(variant, bdd, first, nd);
          EXPECT_EQ(r.e0, e.e0) << "variant " << variant << " bdd " << bdd << " first " << first << " nd " << nd;
          EXPECT_EQ(r.eqc, e.eqc) << "variant " << variant << " bdd " << bdd << " first " << first << " nd " << nd;
          EXPECT_EQ(r.ed, e.ed) << "variant " << variant << " bdd " << bdd << " first " << first << " nd " << nd;
        }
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
