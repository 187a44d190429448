// chi2.h: a chi-square goodness-of-fit test for samplers, after Mitsuba 3's
// src/python/python/chi2.py, shared by test_bsdf.cpp and test_hg.cpp.
//
// A sampler is run N times; its outcomes are binned on a 2-D grid of a chart
// (x, y) of the sphere, plus one "rest" cell for everything the grid does not
// hold (absorbed samples, samples outside the grid). Expected counts are N
// times the integral of the pdf over each cell, by composite Simpson
// quadrature in the chart's coordinates (the pdf passed in is per unit x * y:
// the caller includes the Jacobian), and the rest cell gets N minus their sum.
// Cells with expected count below 5 are pooled (sorted by expectation, as
// Mitsuba does). The p-value is compared with a Sidak-corrected level.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <numeric>
#include <string>
#include <vector>

namespace chi2 {

// Every chi-square test of tests/cpu, for the Sidak correction: Lambert (1),
// Phong lobe at n = 1 .. 1e6 (7), Lambert + lobe (2), HG at seven g (7), GGX
// conductor at alpha 1e-3 .. 1, isotropic and anisotropic (6), plastic (3),
// sphere light cones (2), rough dielectric on the sphere (8) and around its lobes (8),
// quad lights by spherical rectangle and by area (7), a triangle light both ways (2).
constexpr int kTestCount = 53;
constexpr double kAlpha = 0.01;
inline double sidak_level() { return 1.0 - std::pow(1.0 - kAlpha, 1.0 / kTestCount); }

// The test seed: fixed, QUASAR_TEST_SEED overrides it to reproduce or explore.
inline unsigned seed(unsigned fallback) {
  const char* s = std::getenv("QUASAR_TEST_SEED");
  return s && *s ? (unsigned)std::strtoul(s, nullptr, 0) : fallback;
}

// Regularised upper incomplete gamma Q(a, x) (Numerical Recipes 6.2: series
// below a + 1, Lentz's continued fraction above).
inline double gamma_q(double a, double x) {
  if (x <= 0.0) return 1.0;
  double gln = std::lgamma(a);
  if (x < a + 1.0) {
    double ap = a, sum = 1.0 / a, del = sum;
    for (int i = 0; i < 100000; ++i) {
      ap += 1.0;
      del *= x / ap;
      sum += del;
      if (std::fabs(del) < std::fabs(sum) * 1e-15) break;
    }
    return 1.0 - sum * std::exp(-x + a * std::log(x) - gln);
  }
  const double tiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 100000; ++i) {
    double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::fabs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::fabs(c) < tiny) c = tiny;
    d = 1.0 / d;
    double del = d * c;
    h *= del;
    if (std::fabs(del - 1.0) < 1e-15) break;
  }
  return std::exp(-x + a * std::log(x) - gln) * h;
}

struct Result {
  double chi2 = 0.0;
  int dof = 0;
  double p = 0.0;
  int pooled = 0;     // cells merged into the pooled cell
  std::string error;  // non-empty: the test failed before a p-value (a sample where none may fall)
};

// Mitsuba's pooling: walk cells by increasing expectation; those below 5 go
// into one pooled cell, which keeps absorbing cells until it reaches 5.
inline Result test(const std::vector<double>& obs, const std::vector<double>& expd) {
  Result r;
  std::vector<size_t> idx(obs.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::sort(idx.begin(), idx.end(), [&](size_t a, size_t b) { return expd[a] < expd[b]; });
  double pool_o = 0.0, pool_e = 0.0;
  for (size_t i : idx) {
    if (expd[i] <= 0.0) {
      if (obs[i] > 0.0) {
        r.error = "samples in cell " + std::to_string(i) + " whose expected count is " + std::to_string(expd[i]);
        return r;
      }
      continue;
    }
    if (expd[i] < 5.0 || (r.pooled > 0 && pool_e < 5.0)) {
      pool_o += obs[i];
      pool_e += expd[i];
      r.pooled += 1;
    } else {
      double d = obs[i] - expd[i];
      r.chi2 += d * d / expd[i];
      r.dof += 1;
    }
  }
  if (r.pooled > 0) {
    double d = pool_o - pool_e;
    r.chi2 += d * d / pool_e;
    r.dof += 1;
  }
  r.dof -= 1;
  if (r.dof < 1) {
    r.error = "fewer than two cells";
    return r;
  }
  r.p = gamma_q(0.5 * r.dof, 0.5 * r.chi2);
  return r;
}

// Composite Simpson over [x0, x1] x [y0, y1] with m (even) panels per axis.
inline double simpson2(const std::function<double(double, double)>& f, double x0, double x1, double y0, double y1,
                       int m) {
  double hx = (x1 - x0) / m, hy = (y1 - y0) / m, sum = 0.0;
  for (int i = 0; i <= m; ++i) {
    double wx = (i == 0 || i == m) ? 1.0 : (i % 2 ? 4.0 : 2.0);
    for (int j = 0; j <= m; ++j) {
      double wy = (j == 0 || j == m) ? 1.0 : (j % 2 ? 4.0 : 2.0);
      sum += wx * wy * f(x0 + i * hx, y0 + j * hy);
    }
  }
  return sum * hx * hy / 9.0;
}

// A grid of nx * ny cells on [x0, x1] x [y0, y1], plus the rest cell.
struct Grid {
  int nx, ny;
  double x0, x1, y0, y1;
  std::vector<double> obs;
  double n_total = 0.0;
  Grid(int nx_, int ny_, double x0_, double x1_, double y0_, double y1_)
      : nx(nx_), ny(ny_), x0(x0_), x1(x1_), y0(y0_), y1(y1_), obs(nx_ * ny_ + 1, 0.0) {}
  // One sampler outcome; ok = 0 for an absorbed sample (it goes to the rest cell).
  void add(int ok, double x, double y) {
    n_total += 1.0;
    int ix = (int)std::floor((x - x0) / (x1 - x0) * nx);
    int iy = (int)std::floor((y - y0) / (y1 - y0) * ny);
    // The grid is closed at its upper edges: mu = 1 exactly is in the last cell.
    if (x == x1) ix = nx - 1;
    if (y == y1) iy = ny - 1;
    if (!ok || !(ix >= 0 && ix < nx && iy >= 0 && iy < ny)) {
      obs[nx * ny] += 1.0;
      return;
    }
    obs[iy * nx + ix] += 1.0;
  }
  // pdf per unit x * y; m Simpson panels per axis in each cell.
  Result run(const std::function<double(double, double)>& pdf, int m, const char* name) const {
    std::vector<double> expd(nx * ny + 1, 0.0);
    double in_grid = 0.0;
    for (int iy = 0; iy < ny; ++iy)
      for (int ix = 0; ix < nx; ++ix) {
        double xa = x0 + (x1 - x0) * ix / nx, xb = x0 + (x1 - x0) * (ix + 1) / nx;
        double ya = y0 + (y1 - y0) * iy / ny, yb = y0 + (y1 - y0) * (iy + 1) / ny;
        double e = n_total * simpson2(pdf, xa, xb, ya, yb, m);
        expd[iy * nx + ix] = e;
        in_grid += e;
      }
    // The rest cell: absorbed or outside the grid. Quadrature error could make
    // this a tiny negative number when (almost) nothing is outside; clamp.
    expd[nx * ny] = std::max(0.0, n_total - in_grid);
    Result r = test(obs, expd);
    std::printf("[chi2] %-34s chi2 = %10.2f  dof = %5d  pooled = %4d  rest obs/exp = %.0f/%.1f  p = %.4g  (level %.3g)%s%s\n",
                name, r.chi2, r.dof, r.pooled, obs[nx * ny], expd[nx * ny], r.p, sidak_level(),
                r.error.empty() ? "" : "  ERROR: ", r.error.c_str());
    return r;
  }
};

}  // namespace chi2
