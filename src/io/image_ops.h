// Small pixel operations for viewing camera images: tiling the two views and upscaling.
#pragma once

#include <string_view>
#include <vector>

#include "core/image.h"

namespace lcagent {

// Throws lcagent::Error naming `what` unless width, height > 0 and pixels.size() == width * height * 3.
void CheckImage(const RgbImage& image, std::string_view what);

// Places images left to right, top-aligned, in one image as wide as their sum and as tall as the
// tallest (shorter ones are padded with black below); throws lcagent::Error if the list is empty
// or an image's pixel buffer does not match its size.
RgbImage TileHorizontally(const std::vector<RgbImage>& images);

// Places images top to bottom, left-aligned (narrower ones padded with black on the right);
// throws lcagent::Error if the list is empty or an image is inconsistent.
RgbImage TileVertically(const std::vector<RgbImage>& images);

// Cuts an image into `parts` equal side-by-side pieces (the inverse of TileHorizontally for
// equal widths); throws lcagent::Error when the width is not a multiple of `parts`.
std::vector<RgbImage> SplitHorizontally(const RgbImage& image, int parts);

// Nearest-neighbour upscale by an integer `factor` >= 1 (each pixel becomes factor x factor);
// throws lcagent::Error on factor < 1 or an inconsistent image.
RgbImage Upscale(const RgbImage& image, int factor);

}  // namespace lcagent
