#include "io/image_ops.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <string>

#include "core/error.h"

namespace lcagent {

void CheckImage(const RgbImage& image, std::string_view what) {
  if (image.width <= 0 || image.height <= 0) {
    throw Error(std::string(what) + ": image is empty (" + std::to_string(image.width) + "x" +
                std::to_string(image.height) + ")");
  }
  const size_t expected = static_cast<size_t>(image.width) * image.height * 3;
  if (image.pixels.size() != expected) {
    throw Error(std::string(what) + ": image " + std::to_string(image.width) + "x" +
                std::to_string(image.height) + " needs " + std::to_string(expected) +
                " RGB bytes but holds " + std::to_string(image.pixels.size()));
  }
}

RgbImage TileHorizontally(const std::vector<RgbImage>& images) {
  if (images.empty()) throw Error("TileHorizontally: no images to tile");
  long width = 0;
  int height = 0;
  for (size_t i = 0; i < images.size(); ++i) {
    CheckImage(images[i], "TileHorizontally: image " + std::to_string(i));
    width += images[i].width;
    height = std::max(height, images[i].height);
  }
  if (width > std::numeric_limits<int>::max()) throw Error("TileHorizontally: total width overflows int");
  RgbImage out(static_cast<int>(width), height);  // zero-initialised: black padding
  int x0 = 0;
  for (const RgbImage& img : images) {
    const size_t row_bytes = static_cast<size_t>(img.width) * 3;
    for (int y = 0; y < img.height; ++y) std::memcpy(out.at(x0, y), img.at(0, y), row_bytes);
    x0 += img.width;
  }
  return out;
}

RgbImage TileVertically(const std::vector<RgbImage>& images) {
  if (images.empty()) throw Error("TileVertically: no images to tile");
  int width = 0, height = 0;
  for (size_t i = 0; i < images.size(); ++i) {
    CheckImage(images[i], "TileVertically: image " + std::to_string(i));
    width = std::max(width, images[i].width);
    height += images[i].height;
  }
  RgbImage out(width, height);
  int y0 = 0;
  for (const RgbImage& im : images) {
    for (int y = 0; y < im.height; ++y) std::copy_n(im.at(0, y), 3 * im.width, out.at(0, y0 + y));
    y0 += im.height;
  }
  return out;
}

std::vector<RgbImage> SplitHorizontally(const RgbImage& image, int parts) {
  CheckImage(image, "SplitHorizontally");
  if (parts < 1 || image.width % parts != 0) {
    throw Error("SplitHorizontally: width " + std::to_string(image.width) + " is not a multiple of " +
                std::to_string(parts));
  }
  const int w = image.width / parts;
  std::vector<RgbImage> out;
  for (int p = 0; p < parts; ++p) {
    RgbImage piece(w, image.height);
    for (int y = 0; y < image.height; ++y) std::copy_n(image.at(p * w, y), 3 * w, piece.at(0, y));
    out.push_back(std::move(piece));
  }
  return out;
}

RgbImage Upscale(const RgbImage& image, int factor) {
  CheckImage(image, "Upscale");
  if (factor < 1) throw Error("Upscale: factor must be >= 1, got " + std::to_string(factor));
  if (static_cast<long>(image.width) * factor > std::numeric_limits<int>::max() ||
      static_cast<long>(image.height) * factor > std::numeric_limits<int>::max()) {
    throw Error("Upscale: " + std::to_string(image.width) + "x" + std::to_string(image.height) + " x" +
                std::to_string(factor) + " overflows int");
  }
  RgbImage out(image.width * factor, image.height * factor);
  for (int y = 0; y < image.height; ++y) {
    // Build one output row by repeating each source pixel, then copy it to the other factor-1 rows.
    uint8_t* row = out.at(0, y * factor);
    for (int x = 0; x < image.width; ++x) {
      for (int k = 0; k < factor; ++k) std::memcpy(row + (static_cast<size_t>(x) * factor + k) * 3, image.at(x, y), 3);
    }
    for (int k = 1; k < factor; ++k) std::memcpy(out.at(0, y * factor + k), row, static_cast<size_t>(out.width) * 3);
  }
  return out;
}

}  // namespace lcagent
