// Image comparison for `quasar compare` and for tests and tools that judge a
// render against a reference (docs/production.md, "quasar compare").
//
// Images are linear RGB float, width*height*3, row 0 at the top. Every
// statistic is a mean over the pixels inside the mask (or all pixels) that are
// finite in both images, and over the three channels:
//   mse        = mean (a - r)^2
//   rel_mse    = mean (a - r)^2 / (r^2 + eps), eps = kRelMseEps = 1e-2 (the
//                eps keeps black reference pixels from dominating; it is the
//                value used by the denoising literature for relMSE)
//   psnr       = 10 log10(peak^2 / mse) with peak = kPsnrPeak = 1 (OIIO's
//                idiff convention); +inf when mse = 0
//   mean_ratio = mean(a) / mean(r), the ratio of the means (energy check);
//                NaN when mean(r) = 0
// Pixels with a NaN or Inf in either image are left out of every statistic
// and counted in `nonfinite`: a comparison never accepts them silently.
// The arithmetic is OpenImageIO's ImageBufAlgo (sub, mul, div, absdiff,
// computePixelStats, fixNonFinite, color_map) on images that wrap the vectors.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace quasar {

constexpr double kRelMseEps = 1e-2;
constexpr double kPsnrPeak = 1.0;

struct ImageStats {
  long long pixels = 0;     // pixels that entered the statistics
  long long nonfinite = 0;  // pixels inside the mask left out: NaN/Inf in either image
  double mse = 0.0, rel_mse = 0.0, psnr = 0.0, mean_ratio = 0.0;
  double mean = 0.0, mean_ref = 0.0;  // means of a and of the reference
  double max_abs = 0.0;               // largest |a - r| of any channel
};

// `mask`: width*height bytes, nonzero = inside; nullptr = every pixel.
// Throws std::invalid_argument when a size does not match width*height.
ImageStats compare_images(const std::vector<float>& a, const std::vector<float>& ref, int width, int height,
                          const std::vector<uint8_t>* mask = nullptr);

// The part of A's relMSE against `ref` that A's own noise explains: mean over
// the mask of var / (ref^2 + kRelMseEps), var the per-pixel variance of A's
// mean (the "variance" layer of a render's layers file,
// render/error_budget.h). rel_mse minus this is A's bias^2 part (plus the
// reference's own noise). NaN when no pixel is finite in both.
double noise_rel_mse(const std::vector<float>& var, const std::vector<float>& ref, int width, int height,
                     const std::vector<uint8_t>* mask = nullptr);

// Pixels of an RGB image with a NaN or Inf in any channel.
long long count_nonfinite(const std::vector<float>& rgb, int width, int height);

// A rectangle in pixel coordinates, half-open: x0 <= x < x1, y0 <= y < y1,
// (0, 0) the top-left pixel (OpenImageIO's ROI convention).
struct Region {
  std::string name;
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

// Regions from JSON text {"name": [x0, y0, x1, y1], ...}, in file order.
// Throws std::runtime_error naming `file` and the region for a malformed
// entry or a rectangle that is empty or outside width x height.
std::vector<Region> parse_regions(const std::string& json_text, const std::string& file, int width, int height);
std::vector<Region> load_regions(const std::string& path, int width, int height);

std::vector<uint8_t> region_mask(const Region& r, int width, int height);

// A mask image (PNG, EXR, anything OpenImageIO reads) of the given size:
// a pixel is inside when any of its channels is nonzero.
std::vector<uint8_t> load_mask(const std::string& path, int width, int height);

// A false-colour PNG of |a - r| averaged over the channels, divided by
// `scale` (<= 0: the largest value, so the worst pixel is the top of the
// map), through OpenImageIO's "inferno" map; pixels non-finite in either
// image are magenta. Returns the scale used.
double write_diff_image(const std::string& path, const std::vector<float>& a, const std::vector<float>& ref,
                        int width, int height, double scale = 0.0);

// The stats as a JSON object (docs/production.md): a non-finite value (psnr
// of identical images, any statistic of an empty region) is null.
nlohmann::ordered_json stats_to_json(const ImageStats& s);

}  // namespace quasar
