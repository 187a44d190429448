#include "image/compare.h"

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "image/image_io.h"

namespace quasar {

using OIIO::ImageBuf;
using OIIO::ImageSpec;
using OIIO::TypeDesc;
namespace IBA = OIIO::ImageBufAlgo;

namespace {

void check_size(const std::vector<float>& v, int w, int h, const char* what) {
  if (w <= 0 || h <= 0 || v.size() != (size_t)w * h * 3)
    throw std::invalid_argument(std::string("compare_images: ") + what + " has " + std::to_string(v.size()) +
                                " floats, expected " + std::to_string(w) + " x " + std::to_string(h) + " x 3");
}

// An ImageBuf over the vector's memory (no copy); only read from.
ImageBuf wrap(const std::vector<float>& rgb, int w, int h) {
  return ImageBuf(ImageSpec(w, h, 3, TypeDesc::FLOAT), const_cast<float*>(rgb.data()));
}

bool pixel_finite(const float* p) { return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]); }

// The sum over every pixel and channel, from OIIO's pixel statistics.
double total(const ImageBuf& img) {
  IBA::PixelStats st = IBA::computePixelStats(img);
  if (st.sum.empty()) throw std::runtime_error("computePixelStats: " + img.geterror());
  double s = 0.0;
  for (double c : st.sum) s += c;
  return s;
}

void check(bool ok, const ImageBuf& dst, const char* op) {
  if (!ok || dst.has_error()) throw std::runtime_error(std::string("ImageBufAlgo::") + op + ": " + dst.geterror());
}

}  // namespace

long long count_nonfinite(const std::vector<float>& rgb, int width, int height) {
  check_size(rgb, width, height, "image");
  ImageBuf fixed;
  int n = 0;
  check(IBA::fixNonFinite(fixed, wrap(rgb, width, height), IBA::NONFINITE_BLACK, &n), fixed, "fixNonFinite");
  return n;
}

ImageStats compare_images(const std::vector<float>& a, const std::vector<float>& ref, int w, int h,
                          const std::vector<uint8_t>* mask) {
  check_size(a, w, h, "image");
  check_size(ref, w, h, "reference");
  if (mask && mask->size() != (size_t)w * h)
    throw std::invalid_argument("compare_images: mask has " + std::to_string(mask->size()) + " pixels, expected " +
                                std::to_string((size_t)w * h));
  ImageStats s;
  // The weight image (3 channels, 0 or 1): inside the mask and finite in
  // both. OIIO has no per-pixel finiteness predicate, so this one loop is ours.
  std::vector<float> weight((size_t)w * h * 3, 0.0f);
  for (size_t p = 0; p < (size_t)w * h; ++p) {
    if (mask && !(*mask)[p]) continue;
    if (!pixel_finite(&a[p * 3]) || !pixel_finite(&ref[p * 3])) {
      ++s.nonfinite;
      continue;
    }
    weight[p * 3] = weight[p * 3 + 1] = weight[p * 3 + 2] = 1.0f;
    ++s.pixels;
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (s.pixels == 0) {
    s.mse = s.rel_mse = s.psnr = s.mean_ratio = s.mean = s.mean_ref = s.max_abs = nan;
    return s;
  }
  ImageBuf W = wrap(weight, w, h);
  // Non-finite values become 0 so that a weight of 0 really removes them (0 * NaN = NaN).
  ImageBuf A, R, D, D2, R2, Q, tmp;
  check(IBA::fixNonFinite(A, wrap(a, w, h), IBA::NONFINITE_BLACK), A, "fixNonFinite");
  check(IBA::fixNonFinite(R, wrap(ref, w, h), IBA::NONFINITE_BLACK), R, "fixNonFinite");
  check(IBA::sub(D, A, R), D, "sub");
  check(IBA::mul(D2, D, D), D2, "mul");
  check(IBA::mul(R2, R, R), R2, "mul");
  check(IBA::add(R2, R2, (float)kRelMseEps), R2, "add");
  check(IBA::div(Q, D2, R2), Q, "div");

  const double n = 3.0 * (double)s.pixels;
  check(IBA::mul(tmp, D2, W), tmp, "mul");
  s.mse = total(tmp) / n;
  check(IBA::mul(tmp, Q, W), tmp, "mul");
  s.rel_mse = total(tmp) / n;
  check(IBA::mul(tmp, A, W), tmp, "mul");
  s.mean = total(tmp) / n;
  check(IBA::mul(tmp, R, W), tmp, "mul");
  s.mean_ref = total(tmp) / n;
  s.mean_ratio = s.mean_ref != 0.0 ? s.mean / s.mean_ref : nan;
  ImageBuf AD;
  check(IBA::absdiff(AD, A, R), AD, "absdiff");
  check(IBA::mul(tmp, AD, W), tmp, "mul");
  IBA::PixelStats st = IBA::computePixelStats(tmp);
  s.max_abs = 0.0;
  for (float m : st.max) s.max_abs = std::max(s.max_abs, (double)m);
  s.psnr = s.mse > 0.0 ? 10.0 * std::log10(kPsnrPeak * kPsnrPeak / s.mse) : std::numeric_limits<double>::infinity();
  return s;
}

std::vector<Region> parse_regions(const std::string& text, const std::string& file, int w, int h) {
  nlohmann::ordered_json j;
  try {
    j = nlohmann::ordered_json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(file + ": not valid JSON: " + e.what());
  }
  if (!j.is_object())
    throw std::runtime_error(file + ": expected an object {\"name\": [x0, y0, x1, y1], ...}");
  std::vector<Region> out;
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string where = file + ": region \"" + it.key() + "\"";
    const auto& v = it.value();
    if (!v.is_array() || v.size() != 4)
      throw std::runtime_error(where + ": expected [x0, y0, x1, y1]");
    int c[4];
    for (int k = 0; k < 4; ++k) {
      if (!v[k].is_number_integer()) throw std::runtime_error(where + ": coordinates must be integers (pixels)");
      long long x = v[k].get<long long>();
      if (x < 0 || x > (k % 2 ? h : w))
        throw std::runtime_error(where + ": coordinate " + std::to_string(x) + " is outside the " +
                                 std::to_string(w) + " x " + std::to_string(h) + " image");
      c[k] = (int)x;
    }
    if (c[2] <= c[0] || c[3] <= c[1])
      throw std::runtime_error(where + ": empty rectangle (x0 < x1 and y0 < y1 are required; x1, y1 exclusive)");
    out.push_back({it.key(), c[0], c[1], c[2], c[3]});
  }
  return out;
}

std::vector<Region> load_regions(const std::string& path, int w, int h) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error(path + ": cannot open regions file");
  std::ostringstream ss;
  ss << f.rdbuf();
  return parse_regions(ss.str(), path, w, h);
}

std::vector<uint8_t> region_mask(const Region& r, int w, int h) {
  std::vector<uint8_t> m((size_t)w * h, 0);
  for (int y = std::max(0, r.y0); y < std::min(h, r.y1); ++y)
    for (int x = std::max(0, r.x0); x < std::min(w, r.x1); ++x) m[(size_t)y * w + x] = 1;
  return m;
}

std::vector<uint8_t> load_mask(const std::string& path, int w, int h) {
  LoadedImage img = read_image(path);
  if (img.width != w || img.height != h)
    throw std::runtime_error(path + ": mask is " + std::to_string(img.width) + " x " + std::to_string(img.height) +
                             ", the images are " + std::to_string(w) + " x " + std::to_string(h));
  std::vector<uint8_t> m((size_t)w * h, 0);
  for (size_t p = 0; p < m.size(); ++p)
    for (int c = 0; c < img.channels; ++c)
      if (img.pixels[p * img.channels + c] != 0.0f) m[p] = 1;
  return m;
}

double write_diff_image(const std::string& path, const std::vector<float>& a, const std::vector<float>& ref, int w,
                        int h, double scale) {
  check_size(a, w, h, "image");
  check_size(ref, w, h, "reference");
  ImageBuf A, R, AD, G, M;
  check(IBA::fixNonFinite(A, wrap(a, w, h), IBA::NONFINITE_BLACK), A, "fixNonFinite");
  check(IBA::fixNonFinite(R, wrap(ref, w, h), IBA::NONFINITE_BLACK), R, "fixNonFinite");
  check(IBA::absdiff(AD, A, R), AD, "absdiff");
  const float third = 1.0f / 3.0f;
  check(IBA::channel_sum(G, AD, {third, third, third}), G, "channel_sum");
  if (!(scale > 0.0)) {
    IBA::PixelStats st = IBA::computePixelStats(G);
    scale = st.max.empty() ? 0.0 : st.max[0];
    if (!(scale > 0.0)) scale = 1.0;  // identical images: all black
  }
  check(IBA::mul(G, G, (float)(1.0 / scale)), G, "mul");
  check(IBA::clamp(G, G, 0.0f, 1.0f), G, "clamp");
  check(IBA::color_map(M, G, 0, "inferno"), M, "color_map");
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      size_t p = (size_t)y * w + x;
      if (!pixel_finite(&a[p * 3]) || !pixel_finite(&ref[p * 3])) {
        const float magenta[3] = {1.0f, 0.0f, 1.0f};
        M.setpixel(x, y, magenta, 3);
      }
    }
  ensure_parent_dir(path);
  M.set_write_format(TypeDesc::UINT8);
  if (!M.write(path)) throw std::runtime_error(path + ": cannot write difference image: " + M.geterror());
  return scale;
}

nlohmann::ordered_json stats_to_json(const ImageStats& s) {
  auto num = [](double x) { return std::isfinite(x) ? nlohmann::ordered_json(x) : nlohmann::ordered_json(nullptr); };
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  j["pixels"] = s.pixels;
  j["nonfinite"] = s.nonfinite;
  j["mse"] = num(s.mse);
  j["rel_mse"] = num(s.rel_mse);
  j["psnr"] = num(s.psnr);
  j["mean_ratio"] = num(s.mean_ratio);
  j["mean"] = num(s.mean);
  j["mean_reference"] = num(s.mean_ref);
  j["max_abs_error"] = num(s.max_abs);
  return j;
}

double noise_rel_mse(const std::vector<float>& var, const std::vector<float>& ref, int width, int height,
                     const std::vector<uint8_t>* mask) {
  check_size(var, width, height, "variance");
  check_size(ref, width, height, "reference");
  double sum = 0.0;
  long long n = 0;
  for (size_t p = 0; p < (size_t)width * height; ++p) {
    if ((mask && !(*mask)[p]) || !pixel_finite(&var[p * 3]) || !pixel_finite(&ref[p * 3])) continue;
    for (int c = 0; c < 3; ++c) sum += var[p * 3 + c] / ((double)ref[p * 3 + c] * ref[p * 3 + c] + kRelMseEps);
    n += 3;
  }
  return n > 0 ? sum / (double)n : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace quasar
