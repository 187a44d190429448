#include "check/block_compare.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "render/renderer.h"

namespace quasar {

std::vector<double> PassSet::mean() const {
  std::vector<double> m((size_t)w * h * 3, 0.0);
  for (auto& p : passes)
    for (size_t i = 0; i < m.size(); ++i) m[i] += p[i] / passes.size();
  return m;
}

PassSet render_pass_set(Scene scene, ClContext& cl, const RenderOptions& opt, int passes, int w, int h, int layer,
                        std::vector<PassSet>* all_layers, long long* bad_samples) {
  scene.camera.width = w;
  scene.camera.height = h;
  Renderer r(scene, cl, opt);
  PassSet out;
  out.w = w;
  out.h = h;
  if (all_layers) all_layers->assign(LAYER_COUNT, out);
  std::vector<double> prev = r.film().sum;
  const int stride = FILM_LAYERS * 3;
  for (int k = 0; k < passes; ++k) {
    PassStats st = r.run_pass(k, k + 1 < passes ? k + 1 : -1);  // the next pass announced: the photon pipeline
    out.seconds += st.seconds;
    const auto& sum = r.film().sum;
    auto pass_layer = [&](int l) {
      std::vector<double> img((size_t)w * h * 3);
      for (size_t p = 0; p < (size_t)w * h; ++p)
        for (int c = 0; c < 3; ++c) {
          size_t i = p * stride + l * 3 + c;
          img[p * 3 + c] = (sum[i] - prev[i]) / opt.spp_per_pass;
        }
      return img;
    };
    if (all_layers)
      for (int l = 0; l < LAYER_COUNT; ++l) (*all_layers)[l].passes.push_back(pass_layer(l));
    if (layer == kLayerReflected) {
      std::vector<double> img = pass_layer(LAYER_BEAUTY), e = pass_layer(LAYER_EMIT);
      for (size_t i = 0; i < img.size(); ++i) img[i] -= e[i];
      out.passes.push_back(std::move(img));
    } else {
      out.passes.push_back(pass_layer(layer));
    }
    prev = sum;
  }
  if (bad_samples) *bad_samples = r.film().bad_samples;
  return out;
}

long long count_non_finite(const PassSet& s) {
  long long bad = 0;
  for (auto& p : s.passes)
    for (double v : p) bad += !std::isfinite(v);
  return bad;
}

std::vector<std::vector<double>> block_means(const PassSet& s, int block) {
  int bw = s.w / block, bh = s.h / block;
  std::vector<std::vector<double>> out;
  for (auto& p : s.passes) {
    std::vector<double> b((size_t)bw * bh, 0.0);
    for (int y = 0; y < bh * block; ++y)
      for (int x = 0; x < bw * block; ++x)
        for (int c = 0; c < 3; ++c) b[(y / block) * bw + x / block] += p[((size_t)y * s.w + x) * 3 + c];
    for (double& v : b) v /= (double)block * block * 3;
    out.push_back(b);
  }
  return out;
}

BlockComparison compare_blocks(const PassSet& a, const PassSet& b, int block, double min_signal) {
  auto A = block_means(a, block), B = block_means(b, block);
  size_t nb = A[0].size();
  BlockComparison r;
  double sa = 0, sb = 0;
  std::vector<double> ma(nb, 0), mb(nb, 0), va(nb, 0), vb(nb, 0);
  for (auto& p : A)
    for (size_t i = 0; i < nb; ++i) ma[i] += p[i] / A.size();
  for (auto& p : B)
    for (size_t i = 0; i < nb; ++i) mb[i] += p[i] / B.size();
  for (auto& p : A)
    for (size_t i = 0; i < nb; ++i) va[i] += (p[i] - ma[i]) * (p[i] - ma[i]) / ((A.size() - 1.0) * A.size());
  for (auto& p : B)
    for (size_t i = 0; i < nb; ++i) vb[i] += (p[i] - mb[i]) * (p[i] - mb[i]) / ((B.size() - 1.0) * B.size());
  double img_mean = 0;
  for (size_t i = 0; i < nb; ++i) img_mean += mb[i] / nb;
  for (size_t i = 0; i < nb; ++i) {
    sa += ma[i];
    sb += mb[i];
    // A non-finite block mean (a NaN or Inf in either image) fails the
    // comparison outright rather than dropping out of it.
    if (!std::isfinite(ma[i]) || !std::isfinite(mb[i])) {
      r.max_abs_z = INFINITY;
      r.blocks++;
      continue;
    }
    if (!(mb[i] > min_signal * img_mean)) continue;
    // A block whose passes all agree (sky of a constant environment, say)
    // has no variance: its images still differ by float rounding, so the
    // variance is floored at that of a relative 1e-6 (16 ulps of a float).
    const double floor_sd = 1e-6 * std::max(std::fabs(ma[i]), std::fabs(mb[i]));
    double z = (ma[i] - mb[i]) / std::sqrt(std::max(va[i] + vb[i], std::max(floor_sd * floor_sd, 1e-30)));
    r.max_abs_z = std::max(r.max_abs_z, std::fabs(z));
    r.rel_mse += (ma[i] - mb[i]) * (ma[i] - mb[i]) / (mb[i] * mb[i]);
    r.noise_rel_mse += (va[i] + vb[i]) / (mb[i] * mb[i]);
    r.blocks++;
  }
  if (r.blocks) {
    r.rel_mse /= r.blocks;
    r.noise_rel_mse /= r.blocks;
  }
  r.mean_ratio = sa / sb;
  std::vector<std::pair<double, size_t>> contrib;
  for (size_t i = 0; i < nb; ++i)
    if (mb[i] > min_signal * img_mean) contrib.push_back({(ma[i] - mb[i]) * (ma[i] - mb[i]) / (mb[i] * mb[i]), i});
  std::sort(contrib.rbegin(), contrib.rend());
  int bw = a.w / block;
  for (size_t k = 0; k < std::min<size_t>(4, contrib.size()); ++k) {
    size_t i = contrib[k].second;
    char buf[160];
    std::snprintf(buf, sizeof buf, " [block %zu,%zu: %.4g vs %.4g, z %.1f]", i % bw, i / bw, ma[i], mb[i],
                  (ma[i] - mb[i]) / std::sqrt(std::max(va[i] + vb[i], 1e-30)));
    r.worst += buf;
  }
  return r;
}

double z_bound(int n, double alpha) {
  double p = alpha / (2.0 * std::max(n, 1));
  // Inverse of the upper normal tail by bisection on erfc.
  double lo = 0, hi = 10;
  for (int i = 0; i < 100; ++i) {
    double m = 0.5 * (lo + hi);
    if (0.5 * std::erfc(m / std::sqrt(2.0)) > p) lo = m; else hi = m;
  }
  return hi;
}

}  // namespace quasar
