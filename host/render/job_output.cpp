#include "render/job_output.h"

#include <cstdio>
#include <stdexcept>
#include <vector>

#include "image/image_io.h"
#include "io/files.h"
#include "render/checkpoint.h"
#include "render/error_budget.h"
#include "render/job_files.h"

namespace quasar {

std::string png_path_for(const std::string& exr) {
  auto dot = exr.rfind('.');
  auto slash = exr.rfind('/');
  std::string stem = (dot != std::string::npos && (slash == std::string::npos || dot > slash)) ? exr.substr(0, dot) : exr;
  return stem + ".png";
}

std::string layers_path_for(const std::string& exr) {
  std::string png = png_path_for(exr);
  return png.substr(0, png.size() - 4) + ".layers.exr";
}

JobCheckpoints::JobCheckpoints(const RenderOptions& o, const nlohmann::json& header)
    : path_(o.checkpoint), header_(header), every_(o.checkpoint_every) {}

void JobCheckpoints::save(const Film& f, double t) {
  last_ = t;
  if (path_.empty() || busy_.load()) return;
  wait();  // the previous writer has finished: join it
  busy_.store(true);
  writer_ = std::thread([this, film = f] {
    try {
      write_checkpoint(path_, header_, film);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "\nwarning: %s\n", e.what());
    }
    busy_.store(false);
  });
}

void JobCheckpoints::wait() {
  if (writer_.joinable()) writer_.join();
}

// The image, its PNG, and the layers file, into `files`, renamed together
// by the caller. The layers: for the photon methods the components (emit,
// direct, E0, Eqc, Ed: they sum to the image) and the bias indicator
// (render/error_budget.h); for every method the variance of the image's
// mean, and with a user max_depth the light it cut.
static void write_images(const RenderOptions& opt, const Film& film, OutputSet& files) {
  static const char* names[LAYER_SUMMED] = {"", "emit", "direct", "E0", "Eqc", "Ed"};
  std::vector<float> beauty = film.layer(LAYER_BEAUTY);
  write_exr(opt.out, film.width, film.height, {{"", &beauty}}, &files);
  if (opt.png) write_png(png_path_for(opt.out), film.width, film.height, beauty, 1.0f, &files);
  const bool photons = uses_photons(opt.method);
  std::vector<std::vector<float>> ls(LAYER_COUNT);
  std::vector<ImageLayer> layers;
  for (int l = 0; l < LAYER_SUMMED && photons; ++l) {
    ls[l] = film.layer(l);
    layers.push_back({names[l], &ls[l]});
  }
  std::vector<float> var = variance_layer(film);
  layers.push_back({"variance", &var});
  if (photons && opt.knn == 0) {
    ls[LAYER_BIAS] = film.layer(LAYER_BIAS);
    layers.push_back({"bias_half_radius", &ls[LAYER_BIAS]});
  }
  if (opt.max_depth > 0) {
    ls[LAYER_CUT] = film.layer(LAYER_CUT);
    layers.push_back({"cut", &ls[LAYER_CUT]});
  }
  write_exr(opt.layers.empty() ? layers_path_for(opt.out) : opt.layers, film.width, film.height, layers, &files);
}

std::exception_ptr write_job_files(const RenderOptions& o, const nlohmann::json& header, const Film& film,
                                   double seconds, const IlluminanceMaps* illum, bool failed, bool interrupted) {
  // Whatever stopped the loop, the passes done are kept: the checkpoint
  // first (the work itself), then the images.
  std::exception_ptr checkpoint_failure;
  if (!o.checkpoint.empty() && film.passes > 0) {
    try {
      write_checkpoint(o.checkpoint, header, film);
      if (!o.quiet || failed) std::fprintf(stderr, "checkpoint %s (pass %lld)\n", o.checkpoint.c_str(), film.passes);
    } catch (const CheckpointError& e) {
      std::fprintf(stderr, "warning: %s\n", e.what());
      checkpoint_failure = std::current_exception();
    }
  }
  try {
    if (film.samples > 0) {
      OutputSet files;
      write_images(o, film, files);
      const std::string png = png_path_for(o.out), stem = png.substr(0, png.size() - 4);
      if (illum) illum->write(stem, &files);
      files.commit();
      if (illum)
        for (size_t i = 0; i < illum->sensors().size(); ++i)
          std::fprintf(stderr, "illuminance map %s.%s.illuminance.csv: mean %.6g W/m^2\n", stem.c_str(),
                       illum->sensors()[i].name.c_str(), illum->mean_luminance(i));
      if (!o.quiet || failed)
        std::fprintf(stderr, "wrote %s (%lld spp in %.2f s)%s\n", o.out.c_str(), film.samples, seconds,
                     failed ? ", the image so far" : "");
    } else if (failed || interrupted) {
      std::fprintf(stderr, "no pass completed: no image written\n");
    }
  } catch (const std::exception& e) {
    const std::string kept = write_rescue_checkpoint(o, header, film);
    const std::string where =
        kept.empty() ? "no checkpoint could be written either: the render is lost"
                     : "the render (" + std::to_string(film.samples) + " spp) is kept in checkpoint " + kept +
                           "; the same command with --resume " + kept + " --spp " + std::to_string(film.samples) +
                           " writes the image without rendering again";
    if (!failed) throw std::runtime_error(std::string(e.what()) + "; " + where);
    std::fprintf(stderr, "error: could not save the image so far: %s; %s\n", e.what(), where.c_str());
  }
  return checkpoint_failure;
}

}  // namespace quasar
