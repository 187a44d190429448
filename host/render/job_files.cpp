// job_files.cpp: output checks, film memory estimate, rescue checkpoint (job_files.h).
#include "render/job_files.h"

#include "render/film.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "io/files.h"
#include "render/checkpoint.h"
#include "render/job_output.h"
#include "scene/scene.h"

namespace quasar {
namespace fs = std::filesystem;

namespace {

bool ends_with_exr(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  for (char& c : ext) c = char(std::tolower((unsigned char)c));
  return ext == ".exr";
}

fs::path identity(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::weakly_canonical(fs::absolute(path, ec), ec);
  return ec ? fs::path(path) : p;
}

std::string gib(double bytes) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.1f GiB", bytes / (1024.0 * 1024.0 * 1024.0));
  return buf;
}

// The bytes this process can still allocate, and what limits it.
std::pair<double, std::string> memory_limit() {
  double avail = double(sysconf(_SC_PHYS_PAGES)) * double(sysconf(_SC_PAGE_SIZE));
  std::string what = "physical memory";
  std::ifstream meminfo("/proc/meminfo");
  for (std::string key; meminfo >> key;) {
    double kib = 0;
    meminfo >> kib;
    if (key == "MemAvailable:") {
      avail = kib * 1024.0;
      what = "available memory";
      break;
    }
    meminfo.ignore(256, '\n');
  }
  std::ifstream cgroup("/sys/fs/cgroup/memory.max");
  double cg = 0;
  if (cgroup >> cg && cg > 0 && cg < avail) {
    avail = cg;
    what = "the cgroup's memory.max";
  }
  rlimit rl{};
  if (getrlimit(RLIMIT_AS, &rl) == 0 && rl.rlim_cur != RLIM_INFINITY && double(rl.rlim_cur) < avail) {
    avail = double(rl.rlim_cur);
    what = "the address-space limit (ulimit -v)";
  }
  return {avail, what};
}

}  // namespace

void check_output_files(const RenderOptions& opt) {
  check_output_path(opt.out, "--out");  // first: "dir/" is a folder before it is not an .exr
  if (!ends_with_exr(opt.out)) {
    const std::string png = png_path_for(opt.out), stem = png.substr(0, png.size() - 4);
    throw std::runtime_error("--out " + opt.out + ": must name an .exr file, such as " + stem +
                             ".exr (its PNG is written beside it, as " + png + ")");
  }
  std::vector<std::pair<std::string, std::string>> files = {{"--out", opt.out}};
  if (opt.png) files.push_back({"the PNG of --out", png_path_for(opt.out)});
  {  // every method writes a layers file (render_job.cpp, write_outputs)
    if (!opt.layers.empty() && !ends_with_exr(opt.layers))
      throw std::runtime_error("--layers " + opt.layers + ": must name an .exr file");
    files.push_back({opt.layers.empty() ? "the layers of --out" : "--layers",
                     opt.layers.empty() ? layers_path_for(opt.out) : opt.layers});
  }
  if (!opt.checkpoint.empty()) {
    std::error_code ec;
    if (fs::exists(opt.checkpoint, ec) && (opt.resume.empty() || identity(opt.resume) != identity(opt.checkpoint)))
      throw std::runtime_error("--checkpoint " + opt.checkpoint +
                               ": the file exists; to continue that render give --resume " + opt.checkpoint +
                               ", else remove it or choose another name");
    files.push_back({"--checkpoint", opt.checkpoint});
  }
  for (size_t i = 0; i < files.size(); ++i) {
    check_output_path(files[i].second, files[i].first);
    for (size_t k = 0; k < i; ++k)
      if (identity(files[i].second) == identity(files[k].second))
        throw std::runtime_error(files[i].first + " " + files[i].second + ": the same file as " + files[k].first);
  }
}

size_t film_host_bytes(int width, int height) {
  // Per pixel and layer channel: the film, a pass's film and the copy returned
  // at the end (double each), the layer images and the EXR's buffer (float).
  return size_t(width) * size_t(height) * FILM_LAYERS * 3 * (3 * sizeof(double) + 2 * sizeof(float));
}

void check_film_fits(const RenderOptions& opt, int width, int height) {
  const std::string req = std::to_string(width) + " x " + std::to_string(height);
  if (size_t(width) * size_t(height) > kMaxImagePixels)
    throw std::runtime_error("--width/--height: " + req + " is more than 2^26 pixels (the limit of the scene format)");
  const double need = double(film_host_bytes(width, height));
  auto [avail, what] = memory_limit();
  if (need > avail)
    throw std::runtime_error("the film of " + req + " pixels needs about " + gib(need) + " of host memory; " + what +
                             " is " + gib(avail) + " (choose a smaller --width/--height)");
}

std::string write_rescue_checkpoint(const RenderOptions& opt, const nlohmann::json& header, const Film& film) {
  std::vector<std::string> tries;
  if (!opt.checkpoint.empty()) tries.push_back(opt.checkpoint);
  const std::string png = png_path_for(opt.out);
  tries.push_back(png.substr(0, png.size() - 4) + ".rescue.ckpt");
  std::error_code ec;
  tries.push_back((fs::temp_directory_path(ec) / ("quasar-" + std::to_string(getpid()) + ".rescue.ckpt")).string());
  for (const std::string& path : tries) {
    try {
      write_checkpoint(path, header, film);
      return path;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "warning: %s\n", e.what());
    }
  }
  return "";
}

}  // namespace quasar
