// job_files.h: the files of one `quasar render`, checked before any work and
// kept after a failure (docs/production.md, "Files").
//
// Before the scene is read, rank 0 checks every file the render will write:
// --out names an .exr file (the PNG beside it is STEM.png, so the two never
// coincide), each can be created, no two are the same file, and an existing
// --checkpoint is not overwritten unless it is the one resumed. After the
// render, an image that cannot be written leaves the work in a checkpoint.
#pragma once
#include <string>

#include <nlohmann/json.hpp>

#include "render/film.h"
#include "render/render_options.h"

namespace quasar {

// Throws std::runtime_error naming the option and the path.
void check_output_files(const RenderOptions& opt);

// Throws std::runtime_error, before any film is allocated, when a film of
// width x height is more than kMaxImagePixels or its host memory (estimated
// by film_host_bytes) exceeds what this process can get: memory available,
// its address-space limit, its cgroup's limit. The message says how much.
void check_film_fits(const RenderOptions& opt, int width, int height);
size_t film_host_bytes(int width, int height);

// Writes `film` as a checkpoint after its image could not be written: to
// --checkpoint when given, else to STEM.rescue.ckpt beside --out, else to the
// temporary folder. Returns the file written, "" when none could be.
std::string write_rescue_checkpoint(const RenderOptions& opt, const nlohmann::json& header, const Film& film);

}  // namespace quasar
