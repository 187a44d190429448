// texture_io.cpp: image textures through OpenImageIO (materials.h).
#include <cmath>
#include <memory>
#include <stdexcept>

#include <OpenImageIO/imageio.h>

#include "image/image_io.h"
#include "io/files.h"
#include "scene/materials.h"

namespace quasar {
ImageTexture load_image_texture(const std::string& path, size_t max_texels) {
  // Before OpenImageIO opens it: /dev/zero would be read forever, a FIFO blocks.
  const std::string problem = input_file_problem(path);
  if (!problem.empty()) throw std::runtime_error("image \"" + path + "\" " + problem);
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    std::string e = OIIO::geterror();
    throw std::runtime_error("cannot read image \"" + path + "\"" + (e.empty() ? "" : ": " + e));
  }
  const OIIO::ImageSpec spec = in->spec();
  const int w = spec.width, h = spec.height, nch = spec.nchannels;
  if (w <= 0 || h <= 0 || nch <= 0 || spec.depth > 1) throw std::runtime_error("image \"" + path + "\" has no 2D pixels");
  if (size_t(w) * size_t(h) > max_texels)
    throw std::runtime_error("image \"" + path + "\" is " + std::to_string(w) + "x" + std::to_string(h) +
                             ", more texels than the scene's limit");
  std::vector<float> px(size_t(w) * size_t(h) * size_t(nch));
  if (!in->read_image(0, 0, 0, nch, OIIO::TypeDesc::FLOAT, px.data()))
    throw std::runtime_error("cannot read image \"" + path + "\": " + in->geterror());
  in->close();

  const bool srgb = is_srgb_encoded(spec.format.is_floating_point(), spec.get_string_attribute("oiio:ColorSpace"));

  ImageTexture t;
  t.path = path;
  t.width = w;
  t.height = h;
  t.rgb.resize(size_t(w) * size_t(h) * 3);
  for (size_t i = 0; i < size_t(w) * size_t(h); ++i) {
    for (int c = 0; c < 3; ++c) {
      // Grey (1 or 2 channels) repeats the first channel; alpha is dropped.
      float v = px[i * nch + (nch >= 3 ? c : 0)];
      if (!std::isfinite(v) || v < 0.0f || v > 1.0f)
        throw std::runtime_error("image \"" + path + "\": texel (" + std::to_string(i % w) + ", " +
                                 std::to_string(i / w) + ") channel " + std::to_string(c) +
                                 " is not an albedo in [0, 1]");
      t.rgb[i * 3 + c] = srgb ? srgb_to_linear(v) : v;
    }
  }
  return t;
}

}  // namespace quasar
