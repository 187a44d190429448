// `quasar compare A.exr B.exr [--reference R.exr] [--mask M] [--regions F.json]
// [--diff D.png] [--variance A.layers.exr] [--json]`: statistics of A against B, or of A and of B against
// R (host/image/compare.h; the output is specified in docs/production.md).
// Exit status: 0 compared, every input finite; 1 compared, but an input holds
// NaN or Inf (counted in the output); 2 nothing compared (a file is missing or
// unreadable, sizes differ, a region is malformed).
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <exception>
#include <memory>

#include <nlohmann/json.hpp>

#include "cli/cli_common.h"
#include "image/compare.h"
#include "image/image_io.h"

namespace quasar {
namespace {

struct CompareArgs {
  std::string a, b, reference, mask, regions, diff, layer, variance;
  double diff_scale = 0.0;
  bool json = false;
};

struct Input {
  std::string key, path;
  std::vector<float> rgb;
  int width = 0, height = 0;
  long long nonfinite = 0;
};

Input load_input(const std::string& key, const std::string& path, const std::string& layer) {
  Input in;
  in.key = key;
  in.path = path;
  LoadedImage img = read_image(path);
  try {
    in.rgb = image_layer(img, layer);
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  // An 8-bit PNG (say the one written beside a render's EXR) holds sRGB
  // values: compared as they are with a linear EXR they would be wrong by
  // the sRGB curve, so they are decoded to linear first (clamped to [0, 1]
  // and quantised, the PNG remains an approximation of the EXR).
  if (img.srgb) {
    for (float& v : in.rgb) v = srgb_to_linear(v);
    std::fprintf(stderr, "compare: %s holds sRGB values: decoded to linear\n", path.c_str());
  }
  in.width = img.width;
  in.height = img.height;
  in.nonfinite = count_nonfinite(in.rgb, in.width, in.height);
  return in;
}

void print_stats(const char* name, const ImageStats& s) {
  std::printf("  %-16s pixels %9lld  MSE %-11.5g relMSE %-11.5g PSNR %-8.3g mean ratio %-9.6g (%.5g / %.5g)", name,
              s.pixels, s.mse, s.rel_mse, s.psnr, s.mean_ratio, s.mean, s.mean_ref);
  if (s.nonfinite) std::printf("  %lld non-finite pixels left out", s.nonfinite);
  std::printf("\n");
}

int run_compare(const CompareArgs& args) {
  std::vector<Input> in;
  in.push_back(load_input("a", args.a, args.layer));
  in.push_back(load_input("b", args.b, args.layer));
  if (!args.reference.empty()) in.push_back(load_input("reference", args.reference, args.layer));
  const int w = in[0].width, h = in[0].height;
  for (const Input& i : in)
    if (i.width != w || i.height != h)
      throw std::runtime_error("sizes differ: " + in[0].path + " is " + std::to_string(w) + " x " +
                               std::to_string(h) + ", " + i.path + " is " + std::to_string(i.width) + " x " +
                               std::to_string(i.height));

  // Regions: the whole image, then the regions file in its order, then the mask.
  std::vector<Region> regions;
  if (!args.regions.empty()) regions = load_regions(args.regions, w, h);
  std::vector<std::pair<std::string, std::vector<uint8_t>>> masks;
  for (const Region& r : regions) masks.emplace_back(r.name, region_mask(r, w, h));
  if (!args.mask.empty()) masks.emplace_back("mask", load_mask(args.mask, w, h));

  // Without a reference A is compared with B; with one, A and B with R.
  const Input& ref = args.reference.empty() ? in[1] : in[2];
  // A's own noise (its render's variance layer): splits A's relMSE into noise and the rest.
  std::vector<float> var_a;
  if (!args.variance.empty()) {
    Input v = load_input("variance", args.variance, "variance");
    if (v.width != w || v.height != h)
      throw std::runtime_error("sizes differ: " + args.variance + " is " + std::to_string(v.width) + " x " +
                               std::to_string(v.height) + ", " + in[0].path + " is " + std::to_string(w) + " x " +
                               std::to_string(h));
    var_a = std::move(v.rgb);
  }
  auto add_noise = [&](const Input* j, const std::vector<uint8_t>* m, const ImageStats& st,
                       nlohmann::ordered_json& js) {
    if (var_a.empty() || j != &in[0]) return;
    double nz = noise_rel_mse(var_a, ref.rgb, w, h, m);
    js["noise_rel_mse"] = std::isfinite(nz) ? nlohmann::ordered_json(nz) : nlohmann::ordered_json(nullptr);
    js["rest_rel_mse"] = std::isfinite(nz) ? nlohmann::ordered_json(st.rel_mse - nz) : nlohmann::ordered_json(nullptr);
    if (!args.json) std::printf("  %-16s of which A's own noise %.5g, the rest (bias^2 + reference noise) %.5g\n", "", nz,
                                st.rel_mse - nz);
  };
  std::vector<const Input*> judged = {&in[0]};
  if (!args.reference.empty()) judged.push_back(&in[1]);

  long long nonfinite = 0;
  nlohmann::ordered_json out;
  out["format"] = "quasar-compare/1";
  out["eps"] = kRelMseEps;
  out["psnr_peak"] = kPsnrPeak;
  out["width"] = w;
  out["height"] = h;
  out["layer"] = args.layer;
  out["inputs"] = nlohmann::ordered_json::object();
  for (const Input& i : in) {
    out["inputs"][i.key] = {{"path", i.path}, {"nonfinite", i.nonfinite}};
    nonfinite += i.nonfinite;
  }
  out["results"] = nlohmann::ordered_json::object();
  if (!args.json) {
    std::printf("compare %d x %d%s%s, relMSE eps %g, PSNR peak %g\n", w, h, args.layer.empty() ? "" : ", layer ",
                args.layer.c_str(), kRelMseEps, kPsnrPeak);
    for (const Input& i : in)
      if (i.nonfinite) std::printf("  %s has %lld non-finite pixels\n", i.path.c_str(), i.nonfinite);
  }
  for (const Input* j : judged) {
    nlohmann::ordered_json r;
    r["against"] = ref.key;
    ImageStats all = compare_images(j->rgb, ref.rgb, w, h);
    r["all"] = stats_to_json(all);
    r["regions"] = nlohmann::ordered_json::object();
    if (!args.json) {
      std::printf("%s against %s\n", j->path.c_str(), ref.path.c_str());
      print_stats("all", all);
    }
    add_noise(j, nullptr, all, r["all"]);
    for (const auto& m : masks) {
      ImageStats s = compare_images(j->rgb, ref.rgb, w, h, &m.second);
      r["regions"][m.first] = stats_to_json(s);
      if (!args.json) print_stats(m.first.c_str(), s);
      add_noise(j, &m.second, s, r["regions"][m.first]);
    }
    out["results"][j->key] = r;
  }
  if (!args.diff.empty()) {
    double scale = write_diff_image(args.diff, in[0].rgb, ref.rgb, w, h, args.diff_scale);
    out["diff"] = {{"path", args.diff}, {"scale", scale}};
    if (!args.json) std::printf("wrote %s (|A - %s| / %g, inferno)\n", args.diff.c_str(), ref.key.c_str(), scale);
  }
  out["nonfinite"] = nonfinite;
  out["ok"] = nonfinite == 0;
  if (args.json) std::printf("%s\n", out.dump(2).c_str());
  if (nonfinite) {
    std::fprintf(stderr, "compare: %lld non-finite pixels in the inputs (left out of the statistics)\n", nonfinite);
    return 1;
  }
  return 0;
}

}  // namespace

Subcommand register_compare(CLI::App& app) {
  auto args = std::make_shared<CompareArgs>();
  Subcommand s;
  s.app = app.add_subcommand("compare", "compare images: MSE, relMSE, PSNR, mean ratio, per-region statistics");
  s.app->add_option("a", args->a, "image (EXR, or anything OpenImageIO reads)")->required();
  s.app->add_option("b", args->b, "second image: the reference unless --reference is given")->required();
  s.app->add_option("--reference", args->reference, "reference: compare A and B against it");
  s.app->add_option("--mask", args->mask, "mask image (PNG/EXR): nonzero = inside; reported as region \"mask\"");
  s.app->add_option("--regions", args->regions, "JSON file {\"name\": [x0, y0, x1, y1], ...}, pixels, x1/y1 exclusive");
  s.app->add_option("--diff", args->diff, "write a false-colour PNG of |A - reference|");
  s.app->add_option("--diff-scale", args->diff_scale, "difference mapped to the top of the colour map (default: max)")
      ->check(finite_range(0.0, 1e38));
  s.app->add_option("--layer", args->layer, "layer of a layers EXR (emit, direct, E0, Eqc, Ed); default beauty");
  s.app->add_option("--variance", args->variance,
                    "A's layers EXR (its \"variance\" layer): also report the part of A's relMSE its own noise "
                    "explains, and the rest");
  s.app->add_flag("--json", args->json, "machine-readable output on stdout (docs/production.md)");
  s.run = [args] {
    try {
      return run_compare(*args);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "compare: %s\n", e.what());
      return 2;
    }
  };
  return s;
}

}  // namespace quasar
