// texture_io.cpp: image textures through OpenImageIO (materials.h), from
// files and, for glTF's embedded images, from memory (an IOMemReader proxy).
#include <cmath>
#include <cstring>
#include <memory>
#include <stdexcept>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include "image/image_io.h"
#include "io/files.h"
#include "scene/materials.h"

namespace quasar {
namespace {

// The pixels of an opened image as linear RGB albedos; `what` names the
// image in messages ("image \"x.png\"").
ImageTexture read_texture(OIIO::ImageInput& in, const std::string& what, size_t max_texels) {
  const OIIO::ImageSpec spec = in.spec();
  const int w = spec.width, h = spec.height, nch = spec.nchannels;
  if (w <= 0 || h <= 0 || nch <= 0 || spec.depth > 1) throw std::runtime_error(what + " has no 2D pixels");
  if (size_t(w) * size_t(h) > max_texels)
    throw std::runtime_error(what + " is " + std::to_string(w) + "x" + std::to_string(h) +
                             ", more texels than the scene's limit");
  std::vector<float> px(size_t(w) * size_t(h) * size_t(nch));
  if (!in.read_image(0, 0, 0, nch, OIIO::TypeDesc::FLOAT, px.data()))
    throw std::runtime_error("cannot read " + what + ": " + in.geterror());
  in.close();

  const bool srgb = is_srgb_encoded(spec.format.is_floating_point(), spec.get_string_attribute("oiio:ColorSpace"));

  ImageTexture t;
  t.width = w;
  t.height = h;
  t.rgb.resize(size_t(w) * size_t(h) * 3);
  for (size_t i = 0; i < size_t(w) * size_t(h); ++i) {
    for (int c = 0; c < 3; ++c) {
      // Grey (1 or 2 channels) repeats the first channel; alpha is dropped.
      float v = px[i * nch + (nch >= 3 ? c : 0)];
      if (!std::isfinite(v) || v < 0.0f || v > 1.0f)
        throw std::runtime_error(what + ": texel (" + std::to_string(i % w) + ", " + std::to_string(i / w) +
                                 ") channel " + std::to_string(c) + " is not an albedo in [0, 1]");
      t.rgb[i * 3 + c] = srgb ? srgb_to_linear(v) : v;
    }
  }
  return t;
}

}  // namespace

ImageTexture load_image_texture(const std::string& path, size_t max_texels) {
  // Before OpenImageIO opens it: /dev/zero would be read forever, a FIFO blocks.
  const std::string problem = input_file_problem(path);
  if (!problem.empty()) throw std::runtime_error("image \"" + path + "\" " + problem);
  auto in = OIIO::ImageInput::open(path);
  if (!in) {
    std::string e = OIIO::geterror();
    throw std::runtime_error("cannot read image \"" + path + "\"" + (e.empty() ? "" : ": " + e));
  }
  ImageTexture t = read_texture(*in, "image \"" + path + "\"", max_texels);
  t.path = path;
  return t;
}

ImageTexture decode_image_texture(const unsigned char* data, size_t size, const std::string& name, size_t max_texels) {
  // The format by its signature, not by a claimed MIME type: PNG and JPEG,
  // the two glTF allows.
  static const unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  const char* format = nullptr;
  if (size >= 8 && std::memcmp(data, kPng, 8) == 0) format = "png";
  else if (size >= 3 && data[0] == 0xff && data[1] == 0xd8 && data[2] == 0xff) format = "jpeg";
  if (!format) throw std::runtime_error("not a PNG or JPEG image (" + std::to_string(size) + " bytes)");
  // Made for the format and opened only through the memory proxy: an
  // ImageInput::open(name) could fall back to a file of that name.
  auto in = OIIO::ImageInput::create(format);
  if (!in) throw std::runtime_error(std::string("OpenImageIO has no ") + format + " reader: " + OIIO::geterror());
  if (!in->supports("ioproxy"))
    throw std::runtime_error(std::string("OpenImageIO's ") + format + " reader cannot read from memory");
  OIIO::Filesystem::IOMemReader mem(data, size);
  if (!in->set_ioproxy(&mem)) throw std::runtime_error("cannot read the image from memory: " + in->geterror());
  OIIO::ImageSpec spec;
  if (!in->open(name, spec)) {
    const std::string e = in->geterror();
    throw std::runtime_error(std::string("cannot decode the ") + format + " image" + (e.empty() ? "" : ": " + e));
  }
  ImageTexture t = read_texture(*in, std::string("the ") + format + " image", max_texels);
  t.path = name;
  return t;
}

}  // namespace quasar
