// Checkpoints: the film of a render in progress, on disk, so that a render can
// stop (crash, interrupt, time limit) and `--resume` continue it to the same
// image an uninterrupted run gives (docs/production.md, "Checkpoints").
//
// The file (little-endian):
//   8 bytes   magic "QSRCKPT1"
//   u32       format version (kCheckpointVersion)
//   u32       header length H, then H bytes of JSON: what the film depends on
//             (scene path and SHA-256 of its contents, method, bdd, variant,
//             seed, resolution, spp per pass, photons per pass, radius
//             settings, ..., quasar version)
//   i32 x2    width, height
//   i64 x3    samples, passes, bad_samples
//   i64       next_pass (format 2 on; a format-1 file's is its pass count)
//   u64       N = width * height * FILM_LAYERS * 3, then N doubles: Film::sum
//   32 bytes  SHA-256 of every byte before it
// It is written to PATH.tmp, fsync'ed, renamed over PATH and the folder
// fsync'ed: a crash mid-write leaves the previous checkpoint intact.
#pragma once
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "render/film.h"
#include "render/render_options.h"

namespace quasar {

constexpr unsigned kCheckpointVersion = 2;  // written; 1 and 2 are read

// A checkpoint that cannot be read or does not fit the render: what() names
// the file and what is wrong.
class CheckpointError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The header of a render of `opt` with a film of width x height. Reads the
// scene file to hash it (throws CheckpointError when it cannot).
nlohmann::json checkpoint_header(const RenderOptions& opt, int width, int height);

void write_checkpoint(const std::string& path, const nlohmann::json& header, const Film& film);

struct Checkpoint {
  nlohmann::json header;
  Film film;
};
Checkpoint read_checkpoint(const std::string& path);

// The fields of `current` that differ from `saved`, one line each
// ("bdd: checkpoint 1, this render 2"); empty when the render may resume.
// The scene path is not compared (a moved scene with the same contents
// resumes); its hash is.
std::vector<std::string> checkpoint_mismatches(const nlohmann::json& saved, const nlohmann::json& current);

}  // namespace quasar
