// Image files through OpenImageIO: linear EXR (one or several layers in one
// file), sRGB PNG for viewing, and reading EXR back for comparisons.
#pragma once
#include <string>
#include <vector>

namespace quasar {

class OutputSet;  // io/files.h

struct ImageLayer {
  std::string name;         // "" for the beauty layer (channels R,G,B), else "name.R" ...
  const std::vector<float>* rgb;  // width*height*3, linear
};

// Writes every layer into one EXR (float, zip). Throws std::runtime_error
// naming the file on failure. The file is written to a unique temporary file
// beside PATH and renamed (io/files.h), so an interrupted write never leaves a
// truncated image under the final name; with `set` the rename waits for
// set->commit(), together with the set's other files.
void write_exr(const std::string& path, int width, int height, const std::vector<ImageLayer>& layers,
               OutputSet* set = nullptr);

// An 8-bit sRGB PNG of linear RGB: exposure scale, clamp to [0,1], sRGB curve.
// Written as write_exr is.
void write_png(const std::string& path, int width, int height, const std::vector<float>& rgb, float exposure = 1.0f,
               OutputSet* set = nullptr);

// The sRGB transfer curve undone: an 8-bit sRGB value / 255 to linear.
float srgb_to_linear(float c);
// Whether pixels of this kind hold sRGB-encoded values: integer pixels (PNG,
// JPEG, 8- or 16-bit TIFF) unless OpenImageIO's "oiio:ColorSpace" says linear.
bool is_srgb_encoded(bool floating_point, std::string color_space);

struct LoadedImage {
  int width = 0, height = 0, channels = 0;
  std::vector<std::string> channel_names;
  std::vector<float> pixels;  // width*height*channels, as stored (an 8-bit PNG: sRGB-encoded, in [0, 1])
  bool srgb = false;          // integer pixels not tagged linear: sRGB-encoded
};
LoadedImage read_image(const std::string& path);

// The RGB of one layer of a loaded image ("" = R,G,B), or throws naming what is missing.
std::vector<float> image_layer(const LoadedImage& img, const std::string& layer);

// Creates the folder that will hold `path`, if missing.
void ensure_parent_dir(const std::string& path);

}  // namespace quasar
