// PNG files for camera images (stb_image / stb_image_write): exact 8-bit RGB round trips.
#pragma once

#include <string>

#include "core/image.h"

namespace lcagent {

// Writes `image` as an 8-bit RGB PNG at `path` (overwriting it); throws lcagent::Error naming the
// path and the reason (empty or inconsistent image, missing or unwritable directory, disk full).
void WritePng(const std::string& path, const RgbImage& image);

// Reads a PNG (any bit depth or channel count; converted to 8-bit RGB, alpha dropped); throws
// lcagent::Error naming the path and the reason (missing, not a PNG, truncated, corrupt chunk).
RgbImage ReadPng(const std::string& path);

}  // namespace lcagent
