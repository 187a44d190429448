#include "image/image_io.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "io/files.h"

namespace quasar {

using OIIO::ImageInput;
using OIIO::ImageOutput;
using OIIO::ImageSpec;
using OIIO::TypeDesc;

void ensure_parent_dir(const std::string& path) {
  std::filesystem::path p(path);
  if (p.has_parent_path()) {
    std::error_code ec;
    std::filesystem::create_directories(p.parent_path(), ec);
  }
}

// Into a temporary file of `set` (renamed when the caller commits the set), or
// of a set of its own committed here.
static void write_pixels(const std::string& path, const std::string& format, const ImageSpec& spec,
                         TypeDesc type, const void* data, OutputSet* set) {
  OutputSet own;
  OutputSet& files = set ? *set : own;
  auto out = ImageOutput::create(format);
  if (!out) throw std::runtime_error(path + ": cannot create a " + format + " writer: " + OIIO::geterror());
  const std::string tmp = files.stage(path);
  if (!out->open(tmp, spec) || !out->write_image(type, data) || !out->close())
    throw std::runtime_error(path + ": writing failed: " + out->geterror());
  if (!set) own.commit();
}

void write_exr(const std::string& path, int width, int height, const std::vector<ImageLayer>& layers, OutputSet* set) {
  const int nch = 3 * (int)layers.size();
  ImageSpec spec(width, height, nch, TypeDesc::FLOAT);
  spec.channelnames.clear();
  for (auto& l : layers)
    for (const char* c : {"R", "G", "B"}) spec.channelnames.push_back(l.name.empty() ? c : l.name + "." + c);
  spec.attribute("compression", "zip");
  std::vector<float> px((size_t)width * height * nch);
  for (size_t p = 0; p < (size_t)width * height; ++p)
    for (size_t l = 0; l < layers.size(); ++l)
      for (int c = 0; c < 3; ++c) px[p * nch + l * 3 + c] = (*layers[l].rgb)[p * 3 + c];
  write_pixels(path, "openexr", spec, TypeDesc::FLOAT, px.data(), set);
}

float srgb_to_linear(float c) {
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

bool is_srgb_encoded(bool floating_point, std::string color_space) {
  for (char& c : color_space) c = char(std::tolower((unsigned char)c));
  return !floating_point && color_space.find("linear") == std::string::npos;
}

static float srgb_encode(float x) {
  x = std::clamp(x, 0.0f, 1.0f);
  return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
}

void write_png(const std::string& path, int width, int height, const std::vector<float>& rgb, float exposure,
               OutputSet* set) {
  std::vector<unsigned char> px(rgb.size());
  for (size_t i = 0; i < rgb.size(); ++i) {
    float v = std::isfinite(rgb[i]) ? rgb[i] * exposure : 0.0f;
    px[i] = (unsigned char)std::lround(srgb_encode(v) * 255.0f);
  }
  ImageSpec spec(width, height, 3, TypeDesc::UINT8);
  write_pixels(path, "png", spec, TypeDesc::UINT8, px.data(), set);
}

LoadedImage read_image(const std::string& path) {
  auto in = ImageInput::open(path);
  if (!in) throw std::runtime_error(path + ": cannot open image: " + OIIO::geterror());
  const ImageSpec& spec = in->spec();
  LoadedImage img;
  img.width = spec.width;
  img.height = spec.height;
  img.channels = spec.nchannels;
  img.channel_names = spec.channelnames;
  img.srgb = is_srgb_encoded(spec.format.is_floating_point(), spec.get_string_attribute("oiio:ColorSpace"));
  img.pixels.resize((size_t)img.width * img.height * img.channels);
  if (!in->read_image(0, 0, 0, img.channels, TypeDesc::FLOAT, img.pixels.data()))
    throw std::runtime_error(path + ": cannot read pixels: " + in->geterror());
  return img;
}

std::vector<float> image_layer(const LoadedImage& img, const std::string& layer) {
  int idx[3];
  const char* cs[3] = {"R", "G", "B"};
  for (int c = 0; c < 3; ++c) {
    std::string want = layer.empty() ? cs[c] : layer + "." + cs[c];
    auto it = std::find(img.channel_names.begin(), img.channel_names.end(), want);
    if (it == img.channel_names.end()) {
      if (layer.empty() && img.channels >= 3) {
        idx[c] = c;  // unnamed RGB
        continue;
      }
      throw std::runtime_error("image has no channel " + want);
    }
    idx[c] = (int)(it - img.channel_names.begin());
  }
  std::vector<float> out((size_t)img.width * img.height * 3);
  for (size_t p = 0; p < (size_t)img.width * img.height; ++p)
    for (int c = 0; c < 3; ++c) out[p * 3 + c] = img.pixels[p * img.channels + idx[c]];
  return out;
}

}  // namespace quasar
